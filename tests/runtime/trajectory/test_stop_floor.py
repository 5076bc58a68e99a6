"""The safe stop below walking: what it keeps of the amplitude, what it says when it cannot, the shortest stop.

Below the lowest walking speed the amplitude is ``blend_weight(v / v_lo)``, so a stop from a steep fall loses it
before the deceleration is gone: from 0.35 m/s at -1 m/s^2 even the held stop's easing (the least loss of the
planner's shapes) ends at 0.317 m/s, 88.3 % of the amplitude where the swing rule asks 90 %
(`benchmarks/safe_stop_grid.py`). `SafeStop.amplitude_kept_pct` says it, and a `SafeStopWarning` once.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController
from gaitdata.errors import InputValueError
from gaitdata.trajectory.scurves import easing_s
from gaitdata.trajectory.shapes import blend_weight
from gaitdata.trajectory.stop import SafeStopWarning

DT = 0.001


def _lowest(model) -> float:
    return model.speed_domain_mps(population="adult", gait="walk")[0]


def _stop_and_warnings(model, **state):
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stop = tr.plan_safe_stop(model, rate_hz=50, **state)
    return stop, [w for w in caught if issubclass(w.category, SafeStopWarning)]


def test_a_steeper_fall_below_walking_is_not_met_and_says_how_much_is_kept(model):
    """From 0.35 m/s at -1 m/s^2: not met, 88.3 % kept (the held stop's level 0.35 - 1 x 0.1 / 3 m/s), rule 90 %.

    The kept share is recomputed here from the amplitude's quintic at that level; one warning names the speed,
    the deceleration and the share, and the note says the swing cannot end.
    """
    stop, said = _stop_and_warnings(model, speed_mps=0.35, acceleration_mps2=-1.0, phase=0.0)
    lowest = _lowest(model)
    level = 0.35 - 1.0 * easing_s(1.0) / 3.0
    expected = 100.0 * blend_weight(level / lowest) / blend_weight(0.35 / lowest)
    assert not stop.ok and "swing cannot end" in stop.note
    assert stop.amplitude_kept_pct == pytest.approx(expected, rel=1e-12)
    assert stop.amplitude_kept_pct == pytest.approx(88.3, abs=0.05) and stop.amplitude_rule_pct == 90.0
    assert len(said) == 1
    message = str(said[0].message)
    assert "0.35 m/s" in message and "-1 m/s^2" in message and "88.3 %" in message


def test_a_met_stop_keeps_what_its_setpoints_keep_and_does_not_warn(model):
    """From 0.4 m/s at -1 m/s^2 (the held stop, met) the kept share is >= 90 % and is what the setpoints keep.

    Checked on the 200 Hz setpoints: the least amplitude (from their speed) up to where their phase reaches the
    swing's end, within 0.1 % of `amplitude_kept_pct`; no `SafeStopWarning`.
    """
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stop = tr.plan_safe_stop(model, speed_mps=0.4, acceleration_mps2=-1.0, phase=0.0, rate_hz=200)
    assert stop.ok and stop.hold_s > 0.0
    assert not [w for w in caught if issubclass(w.category, SafeStopWarning)]
    run = stop.trajectory
    amplitude = blend_weight(run.speed_mps / _lowest(model))
    (left,) = stop.swing.values()
    reached = int(np.searchsorted(run.phase, left))
    assert reached < run.phase.size
    kept = 100.0 * amplitude[: reached + 1].min() / amplitude[0]
    assert stop.amplitude_kept_pct >= stop.amplitude_rule_pct
    assert stop.amplitude_kept_pct == pytest.approx(kept, abs=0.1)


def test_standing_already_keeps_nothing_and_a_stop_at_walking_speed_keeps_all(model):
    """Standing (0 m/s) has no leg in swing: no kept share; from 1.4 m/s (above walking's bottom) the stop keeps
    100 % while the swing ends; the rule is 90 % in both.
    """
    standing = tr.plan_safe_stop(model, speed_mps=0.0, rate_hz=50)
    assert standing.ok and standing.amplitude_kept_pct is None and standing.amplitude_rule_pct == 90.0
    walking = tr.plan_safe_stop(model, speed_mps=1.4, phase=0.3, rate_hz=50)
    assert walking.ok and walking.swing and walking.amplitude_kept_pct == 100.0


def test_a_fall_no_stop_can_keep_returns_the_longest_cubic_not_an_error(model):
    """From 0.1 m/s at -2 m/s^2 no cubic of the shortest length (0.2 s) lasts and no easing fits: the stop is the
    cubic from -3 v0 / T (`GaitController.stop`'s rule), never below 0, not met, said once (it raised before).
    """
    stop, said = _stop_and_warnings(model, speed_mps=0.1, acceleration_mps2=-2.0, phase=0.0)
    assert not stop.ok and len(said) == 1 and stop.stop_time_s == pytest.approx(0.2)
    assert float(stop.profile.acceleration_at(0.0)) == pytest.approx(-3.0 * 0.1 / stop.stop_time_s, rel=1e-12)
    speeds = stop.profile.speed_at(np.linspace(0.0, stop.stop_time_s, 401))
    assert speeds[0] == pytest.approx(0.1) and speeds.min() >= 0.0 and speeds[-1] == 0.0
    assert stop.amplitude_kept_pct == 0.0


def test_prefer_shortest_shortens_a_long_met_stop_and_the_default_keeps_its_bytes(model):
    """From 0.4 m/s at -0.5 m/s^2, phase 0: the default eased stop takes 7.11 s; ``prefer="shortest"`` the held
    stop, 2.33 s, met within the same limits; ``prefer="default"`` is the call without it, bit for bit.
    """
    state = dict(speed_mps=0.4, acceleration_mps2=-0.5, phase=0.0, rate_hz=50)
    plain = tr.plan_safe_stop(model, **state)
    default = tr.plan_safe_stop(model, prefer="default", **state)
    shortest = tr.plan_safe_stop(model, prefer="shortest", **state)
    assert plain.hold_s == 0.0 and plain.stop_time_s == pytest.approx(7.105, abs=1e-3)
    assert default.trajectory.to_numpy().tobytes() == plain.trajectory.to_numpy().tobytes()
    assert default.note == plain.note and default.stop_time_s == plain.stop_time_s
    assert shortest.ok and shortest.hold_s > 0.0 and shortest.stop_time_s == pytest.approx(2.328, abs=1e-3)
    assert shortest.limits == plain.limits and "prefer='shortest'" in shortest.note
    assert shortest.amplitude_kept_pct >= 90.0


def test_the_controller_follows_the_shortest_stop(model, lookup_adult):
    """`GaitController.stop` given the shortest stop's length, shape and hold (0.4 m/s falling at -0.5 m/s^2) keeps
    to its angles within 1 deg (the 5 Hz tracker's lag) and its speed within 0.02 m/s, and stands at the end.
    """
    controller = GaitController(table=lookup_adult)
    controller.reset(speed_mps=1.4)
    ticks = round((1.4 - 0.4) / 0.5 / DT)
    for speed in np.concatenate([np.full(500, 1.4), 1.4 - 0.5 * DT * np.arange(1, ticks + 1)]):
        tick = controller.update(DT, speed_mps=float(speed))
    planned = tr.plan_safe_stop(model, speed_mps=tick.speed_mps, phase=tick.phase, prefer="shortest",
                                acceleration_mps2=controller.acceleration_mps2, rate_hz=1.0 / DT)
    assert planned.ok and planned.hold_s > 0.0
    controller.stop(stop_time_s=planned.stop_time_s, eased=planned.eased, hold_s=planned.hold_s)
    expected = planned.trajectory.to_numpy()[1:]
    rows = np.array([controller.update(DT, speed_mps=float(v))[:9] for v in expected[:, 2]])
    assert np.abs(rows[:, 2] - expected[:, 2]).max() < 0.02
    assert np.abs(rows[:, 3:] - expected[:, 3:]).max() < 1.0 and controller.standing


@pytest.mark.parametrize("prefer", ["fastest", "", None, 1])
def test_prefer_is_refused_naming_the_value_and_the_choices(model, prefer):
    """`plan_safe_stop` and `safe_stop_at` refuse an unknown ``prefer``, naming it and the two choices."""
    with pytest.raises(InputValueError, match="prefer .* is not known; choose one of default, shortest"):
        tr.plan_safe_stop(model, speed_mps=1.0, prefer=prefer)
    with pytest.raises(InputValueError, match="prefer .* is not known; choose one of default, shortest"):
        tr.safe_stop_at(model, 1.0, 1.0, 50, prefer=prefer)


def test_a_run_into_a_steep_fall_below_walking_warns_once(model):
    """`safe_stop_at` where a run falls through 0.35 m/s at -1 m/s^2: not met, one warning, the kept share said."""
    run = tr.SpeedProfile([0.0, 1.0, 1.05], [0.375, 0.375, 0.35], [0.0, 0.0, -1.0])
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stop = tr.safe_stop_at(model, run, 1.05, 50)
    said = [w for w in caught if issubclass(w.category, SafeStopWarning)]
    assert not stop.ok and len(said) == 1 and "0.35 m/s at -1 m/s^2" in str(said[0].message)
    assert stop.amplitude_kept_pct < stop.amplitude_rule_pct
