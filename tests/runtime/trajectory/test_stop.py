"""The safe stop lets a swinging leg finish its whole swing before the legs blend toward standing."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory.shapes import smoothstep

#: What the safe stop promises (trajectory/stop.py's docstring): the swing ends while the standing
#: amplitude is at least 90 % of its value at the command.
AMPLITUDE_KEPT = 0.9


def _swings(model, speed: float, phase: float) -> dict:
    """Leg -> the right-leg phase (cycles, cumulative) at which its swing ends, for the legs in swing at ``phase``.

    A leg swings from its knee's stance extension to its swing extension (the % cycle of
    `GaitModel.params` at the command's speed); the left leg is half a cycle from the right.
    """
    p = model.params(speed)
    begin = float(p["knee_stance_extension_pct"]) / 100.0 % 1.0
    end = float(p["knee_swing_extension_pct"]) / 100.0 % 1.0
    span = (end - begin) % 1.0
    out = {}
    for leg, shift in (("right", 0.0), ("left", 0.5)):
        into = (phase + shift - begin) % 1.0
        if into < span:
            out[leg] = phase + span - into
    return out


@pytest.mark.parametrize("speed", [0.8, 0.9])
def test_the_swing_ends_while_the_amplitude_is_kept(model, speed):
    """From every tenth of a cycle: at the sample where the swinging leg's phase reaches the end of its swing,
    the standing amplitude (smoothstep of speed / lowest walking speed) is still >= 90 % of the command's.

    Slow walking is where this, not the motors' limits, sets the stop's length (at 5 km/h the limits do).
    """
    lowest = model.speed_domain_mps(population="adult", gait="walk")[0]
    checked = 0
    for phase in np.arange(0.0, 1.0, 0.1):
        stop = tr.plan_safe_stop(model, speed_mps=speed, phase=float(phase), rate_hz=1000)
        run = stop.trajectory
        amplitude = np.where(run.speed_mps < lowest, smoothstep(run.speed_mps / lowest), 1.0)
        swings = _swings(model, speed, float(phase))
        assert set(swings) == set(stop.swing), phase
        for leg, end in swings.items():
            reached = int(np.searchsorted(run.phase, end))
            assert reached < run.phase.size, (phase, leg)    # the swing ends before the trajectory does
            assert amplitude[reached] >= AMPLITUDE_KEPT * amplitude[0] - 2e-3, (phase, leg, amplitude[reached])
            checked += 1
    assert checked >= 5
