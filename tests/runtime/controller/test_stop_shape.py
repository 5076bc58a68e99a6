"""`GaitController.stop` from a slowing state: the shape `plan_safe_stop` plans, its slope continuous at the command."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController
from gaitdata.errors import InputValueError
from gaitdata.trajectory.scurves import cubic_lasts, stop_profile

DT = 0.001


def _slow_down(controller, *, to_mps: float, accel_mps2: float):
    """Reset to 1.4 m/s, steady for 1 s, then slowing at ``accel_mps2`` to ``to_mps``: the last tick."""
    controller.reset(speed_mps=1.4)
    ticks = round((1.4 - to_mps) / -accel_mps2 / DT)
    speeds = np.concatenate([np.full(1000, 1.4), 1.4 + accel_mps2 * DT * np.arange(1, ticks + 1)])
    for speed in speeds:
        tick = controller.update(DT, speed_mps=float(speed))
    return tick


def _follow(controller, carrier_mps) -> tuple[np.ndarray, float]:
    """The setpoints (nine columns) while the carrier follows ``carrier_mps`` (m/s); how far the legs fell behind, m."""
    behind = controller.carrier_distance_m - controller.legs_distance_m
    rows = np.array([controller.update(DT, speed_mps=float(v))[:9] for v in carrier_mps])
    return rows, controller.carrier_distance_m - controller.legs_distance_m - behind


def test_beyond_the_cubics_bound_the_stop_eases_the_deceleration_off_and_keeps_with_the_carrier(lookup_adult):
    """Stopping over 12 s from 0.9 m/s at -0.5 m/s^2 (the cubic lasts 5.4 s), the carrier easing off as planned.

    The legs keep to the carrier (speed within 0.02 m/s, the tracker's lag; 1 cm of distance). Before, the
    controller's profile was the cubic from ``a0 = -3 v0 / T`` (-0.225 m/s^2), below the carrier's: the legs
    followed it, 0.39 m/s slower and 2.63 m behind at standing.
    """
    controller = GaitController(table=lookup_adult)
    tick = _slow_down(controller, to_mps=0.9, accel_mps2=-0.5)
    v0, a0 = tick.speed_mps, controller.acceleration_mps2
    assert a0 == pytest.approx(-0.5, abs=0.02) and not cubic_lasts(v0, a0, 12.0)
    assert controller.stop(stop_time_s=12.0) == 12.0
    carrier = stop_profile(v0, a0, 12.0, eased=True).speed_at(DT * np.arange(1, 12_500))
    rows, behind_m = _follow(controller, carrier)
    assert np.abs(rows[:, 2] - carrier).max() < 0.02 and abs(behind_m) < 0.01
    assert rows[-1, 2] == 0.0 and controller.standing


def test_stop_with_the_planned_shape_follows_plan_safe_stop_from_a_slowing_state(model, lookup_adult):
    """A fall at the bottom of walking (0.5 m/s at -0.25 m/s^2): `stop(stop_time_s=, eased=)` gives the planned stop.

    `plan_safe_stop` from the controller's speed, phase and `acceleration_mps2` eases the deceleration off first;
    the carrier stopping so, the controller given its length and shape keeps to the planned angles within 0.1 deg
    (the 5 Hz tracker's lag: 0.06 deg) and to the carrier within 5 mm. Given the length alone it takes the cubic,
    which lasts that long: 21 deg from the planned angles, 0.18 m behind.
    """
    controller = GaitController(table=lookup_adult)
    tick = _slow_down(controller, to_mps=0.5, accel_mps2=-0.25)
    planned = tr.plan_safe_stop(model, speed_mps=tick.speed_mps, phase=tick.phase,
                                acceleration_mps2=controller.acceleration_mps2, rate_hz=1.0 / DT)
    assert planned.ok and planned.eased is True
    controller.stop(stop_time_s=planned.stop_time_s, eased=planned.eased)
    expected = planned.trajectory.to_numpy()[1:]
    rows, behind_m = _follow(controller, expected[:, 2])
    assert np.abs(rows[:, 2] - expected[:, 2]).max() < 0.01 and abs(behind_m) < 0.005
    assert np.abs(rows[:, 3:] - expected[:, 3:]).max() < 0.1
    assert controller.standing


def test_stop_with_the_planned_hold_follows_plan_safe_stops_held_stop(model, lookup_adult):
    """A steep fall below walking (0.4 m/s at -1 m/s^2): `stop(stop_time_s=, eased=, hold_s=)` gives the held stop.

    `plan_safe_stop` meets it only by holding the speed while the swing ends (`SafeStop.hold_s`); the carrier
    stopping so, the controller given the length, shape and hold keeps to the planned angles within 1 deg (the 5 Hz
    tracker's lag at -1 m/s^2: 0.56 deg) and to the carrier within 5 mm. Without the hold: 21 deg away, 0.29 m behind.
    """
    controller = GaitController(table=lookup_adult)
    tick = _slow_down(controller, to_mps=0.4, accel_mps2=-1.0)
    planned = tr.plan_safe_stop(model, speed_mps=tick.speed_mps, phase=tick.phase,
                                acceleration_mps2=controller.acceleration_mps2, rate_hz=1.0 / DT)
    assert planned.ok and planned.hold_s > 0.0
    controller.stop(stop_time_s=planned.stop_time_s, eased=planned.eased, hold_s=planned.hold_s)
    expected = planned.trajectory.to_numpy()[1:]
    rows, behind_m = _follow(controller, expected[:, 2])
    assert np.abs(rows[:, 2] - expected[:, 2]).max() < 0.02 and abs(behind_m) < 0.005
    assert np.abs(rows[:, 3:] - expected[:, 3:]).max() < 1.0
    assert controller.standing


@pytest.mark.parametrize("hold_s", [-0.1, float("nan"), float("inf"), True, "0.5"])
def test_the_hold_must_be_a_time_of_at_least_0_s(lookup_adult, hold_s):
    """`stop(hold_s=...)` names the value and what is valid."""
    controller = GaitController(table=lookup_adult)
    controller.reset(speed_mps=1.4)
    with pytest.raises(InputValueError, match=rf"hold_s {hold_s!r} is not a time >= 0 s"):
        controller.stop(hold_s=hold_s)


def test_a_hold_that_does_not_fit_is_no_hold(lookup_adult):
    """A hold that leaves the S-curve too short (`held_stop_fits` False) gives the stop without it, as ``hold_s=0``."""
    stops = []
    for hold_s in (0.0, 1.9):
        controller = GaitController(table=lookup_adult)
        _slow_down(controller, to_mps=0.4, accel_mps2=-1.0)
        controller.stop(stop_time_s=2.0, eased=True, hold_s=hold_s)
        stops.append([controller.update(DT)[:9] for _ in range(300)])
    assert stops[0] == stops[1]


def test_a_rising_or_steady_stop_has_no_slowing_shape(model):
    """`SafeStop.eased` is None where the speed was not falling, and the controller's stop ignores ``eased`` there."""
    assert tr.plan_safe_stop(model, speed_mps=1.4, rate_hz=50.0).eased is None


@pytest.mark.parametrize("eased", ["yes", 1, 0.0])
def test_the_shape_must_be_a_bool_or_none(lookup_adult, eased):
    """`stop(eased=...)` names the value and what is valid."""
    controller = GaitController(table=lookup_adult)
    controller.reset(speed_mps=1.4)
    with pytest.raises(InputValueError, match=rf"eased {eased!r} is not a bool; give True, False or None"):
        controller.stop(eased=eased)
