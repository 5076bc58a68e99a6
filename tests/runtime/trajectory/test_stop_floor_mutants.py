"""The safe stop's ``prefer`` and kept share (`gaitdata.trajectory.stop`): the cases the first tests leave out."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import SafeStopWarning
from gaitdata.trajectory.shapes import blend_weight


@pytest.mark.parametrize("state", [dict(speed_mps=1.4, acceleration_mps2=-0.5, phase=0.3),
                                   dict(speed_mps=0.4, acceleration_mps2=0.0, phase=0.0)])
def test_prefer_shortest_keeps_the_first_searchs_stop_where_no_held_stop_is_shorter(model, state):
    """Slowing from walking (the cubic, 0.80 s) and steady below it: ``prefer="shortest"`` plans the default's bytes.

    A held stop is taken only where it is met at a length shorter than the first search's: one as long, or one
    found only by searching on past it, is not.
    """
    plain = tr.plan_safe_stop(model, rate_hz=50, **state)
    shortest = tr.plan_safe_stop(model, rate_hz=50, prefer="shortest", **state)
    assert plain.ok and shortest.hold_s == 0.0 and shortest.eased == plain.eased
    assert shortest.stop_time_s == plain.stop_time_s
    assert shortest.trajectory.to_numpy().tobytes() == plain.trajectory.to_numpy().tobytes()


def test_a_met_eased_stop_keeps_what_its_own_setpoints_keep(model):
    """From 0.4 m/s at -0.5 m/s^2 the default eased stop (7.1 s, met): its kept share is its own setpoints' (91.8 %).

    Not the held stop's (97.9 %, what only a fall whose swing cannot end reports).
    """
    stop = tr.plan_safe_stop(model, speed_mps=0.4, acceleration_mps2=-0.5, phase=0.0, rate_hz=50)
    assert stop.ok and stop.eased and stop.hold_s == 0.0
    run = stop.trajectory
    amplitude = blend_weight(run.speed_mps / model.speed_domain_mps(population="adult", gait="walk")[0])
    (left,) = stop.swing.values()
    reached = int(np.searchsorted(run.phase, left))
    kept = 100.0 * amplitude[: reached + 1].min() / amplitude[0]
    assert stop.amplitude_kept_pct == pytest.approx(kept, abs=0.3)
    assert stop.amplitude_kept_pct == pytest.approx(91.8, abs=0.05)


def test_the_warning_names_the_rule_and_the_note_the_command_time(model):
    """From 0.1 m/s at -2 m/s^2 (no stop keeps the swing) the warning names the 90 % rule; the note says t = 0."""
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stop = tr.plan_safe_stop(model, speed_mps=0.1, acceleration_mps2=-2.0, phase=0.0, rate_hz=50)
    (said,) = [w for w in caught if issubclass(w.category, SafeStopWarning)]
    assert "standing amplitude is >= 90 % of its value at the command" in str(said.message)
    assert stop.note.startswith("safe stop at t = 0.000 s: standing after 0.200 s")
