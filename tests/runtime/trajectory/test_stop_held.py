"""The held stop: from a steep fall below walking the deceleration eases off, the speed holds, the swing ends.

From 0.4 m/s at -1 m/s^2 (`benchmarks/safe_stop_grid.py`'s one unmet cell before) neither the cubic nor the
eased stop of any length lets a swing end at >= 90 % of the command's amplitude: the eased stop's constant
10 m/s^3 loses 0.05 m/s before its deceleration is gone (0.350 m/s: 88.9 % of the amplitude; 90 % needs
0.354 m/s), and the cubic loses more. The held stop (`stop_profile`'s ``hold_s``) eases off over the same 0.1 s
with its jerk falling to 0 (a third of ``-a0 tau`` lost: 0.367 m/s), holds that speed while the swing ends, then
takes the S-curve down; the swing rule and the limits are the same.
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import stop as stopping
from gaitdata.trajectory.scurves import easing_s, held_level_mps, held_stop_fits, stop_profile
from gaitdata.trajectory.shapes import blend_weight

from .test_stop import AMPLITUDE_KEPT

V0_MPS, A0_MPS2 = 0.4, -1.0


def _amplitude(model, speeds):
    """The standing amplitude (the planner's quintic of speed / lowest walking speed, 1 above it)."""
    lowest = model.speed_domain_mps(population="adult", gait="walk")[0]
    return np.where(speeds < lowest, blend_weight(speeds / lowest), 1.0)


def test_the_held_profile_eases_off_with_a_falling_jerk_then_holds():
    """The easing is ``a0 (1 - t / tau)^2`` to ``v0 + a0 tau / 3``, the hold flat, the S-curve to 0 at the length.

    Speed and acceleration continuous, the jerk 2 -a0 / tau at the command and 0 where the hold begins (no step
    there), the speed never rising and never below 0.
    """
    tau, hold, length = easing_s(-A0_MPS2), 0.7, 2.0
    profile = stop_profile(V0_MPS, A0_MPS2, length, hold_s=hold)
    assert held_level_mps(V0_MPS, A0_MPS2) == pytest.approx(V0_MPS + A0_MPS2 * tau / 3.0, rel=1e-15)
    easing = np.linspace(0.0, tau, 11)
    assert profile.acceleration_at(easing) == pytest.approx(A0_MPS2 * (1.0 - easing / tau) ** 2, abs=1e-12)
    level = float(profile.speed_at(tau))
    assert level == pytest.approx(V0_MPS + A0_MPS2 * tau / 3.0, abs=1e-15)
    assert profile.speed_at(np.linspace(tau, tau + hold, 50)) == pytest.approx(level, abs=1e-15)
    step = 1e-6
    jerk_in = (float(profile.acceleration_at(tau)) - float(profile.acceleration_at(tau - step))) / step
    jerk_start = (float(profile.acceleration_at(step)) - A0_MPS2) / step
    assert jerk_start == pytest.approx(-2.0 * A0_MPS2 / tau, rel=1e-4) and abs(jerk_in) < 1e-3
    times = np.linspace(0.0, length + 0.5, 20001)
    speeds = profile.speed_at(times)
    assert np.diff(speeds).max() <= 1e-15 and speeds.min() >= 0.0 and float(profile.speed_at(length)) == 0.0
    assert float(profile.acceleration_at(length)) == 0.0
    assert not held_stop_fits(V0_MPS, A0_MPS2, tau + hold, hold)          # no time left for the S-curve
    assert held_stop_fits(V0_MPS, A0_MPS2, length, hold)
    assert not held_stop_fits(V0_MPS, 0.5, length, hold) and not held_stop_fits(V0_MPS, A0_MPS2, length, 0.0)


def test_no_eased_stop_keeps_the_amplitude_from_a_steep_fall_below_walking(model):
    """The eased stop's easing alone takes 0.4 m/s at -1 m/s^2 to 0.350 m/s and the amplitude to 88.9 % (< 90 %).

    So its swing ends at no length (the number behind the held stop); the held stop's 0.367 m/s keeps > 90 %.
    """
    eased_level = float(stop_profile(V0_MPS, A0_MPS2, 3.0, eased=True).speed_at(easing_s(-A0_MPS2)))
    kept = _amplitude(model, np.array([eased_level, held_level_mps(V0_MPS, A0_MPS2)])) / _amplitude(model, V0_MPS)
    assert eased_level == pytest.approx(0.35, abs=1e-12)
    assert kept[0] == pytest.approx(0.889, abs=1e-3) and kept[0] < AMPLITUDE_KEPT < kept[1]
    plan = stopping._stop_plan(model, V0_MPS, A0_MPS2, tr.PlanRequest())
    swing = stopping._swing_left(plan, V0_MPS, 0.0)
    for length in (0.5, 2.0, 10.0, 50.0):
        assert not stopping._swing_finished(plan, stop_profile(V0_MPS, A0_MPS2, length, eased=True), length, swing)


@pytest.mark.parametrize("phase", [0.0, 0.25])
def test_a_steep_fall_below_walking_is_met_by_the_held_stop(model, phase):
    """From 0.4 m/s at -1 m/s^2 the stop is met: held (``hold_s``, the note says so), the swing ending at >= 90 %
    of the amplitude (checked on the 1 kHz setpoints where their phase reaches the swing's end), within its limits.
    """
    stop = tr.plan_safe_stop(model, speed_mps=V0_MPS, acceleration_mps2=A0_MPS2, phase=phase, rate_hz=1000)
    assert stop.ok, stop.note
    assert stop.hold_s > 0.0 and stop.eased is True and "then the speed held" in stop.note
    assert stop.stop_time_s < 2.5
    run = stop.trajectory
    amplitude = _amplitude(model, run.speed_mps)
    assert len(stop.swing) == 1       # one leg swings at either phase (0.46 and 0.21 cycle left)
    for leg, left in stop.swing.items():
        end = phase + left
        reached = int(np.searchsorted(run.phase, end))
        assert reached < run.phase.size, leg
        assert amplitude[reached] >= AMPLITUDE_KEPT * amplitude[0], (leg, amplitude[reached] / amplitude[0])
    sized = tr.motor_sizing(model, stop.profile, start_phase=phase)
    for quantity in ("velocity_dps", "accel_dps2"):
        for joint, limit in stop.limits[quantity].items():
            assert sized.row(joint)[f"peak_{quantity}"] <= limit, (quantity, joint)
    assert stop.stop_distance_m == pytest.approx(float(stop.profile.distance_at(stop.stop_time_s)), rel=1e-12)


def test_a_held_stop_during_a_run_joins_the_run(model):
    """`safe_stop_at` where a run's fall reaches 0.4 m/s at -1 m/s^2 takes the held stop (met within the run's own
    peaks), continuous in speed and acceleration where it joins, the hold in the joined profile.
    """
    run = tr.SpeedProfile([0.0, 2.0, 2.1], [0.45, 0.45, V0_MPS], [0.0, 0.0, A0_MPS2])
    t_s = 2.1
    stop = tr.safe_stop_at(model, run, t_s, 200)
    assert stop.ok and stop.hold_s > 0.0 and "the run's own peaks" in stop.note, stop.note
    joined = stop.profile
    for side in (-1e-9, 1e-9):
        assert float(joined.speed_at(t_s + side)) == pytest.approx(V0_MPS, abs=1e-6)
        assert float(joined.acceleration_at(t_s + side)) == pytest.approx(A0_MPS2, abs=1e-5)
    tau = easing_s(-A0_MPS2)
    hold = np.linspace(t_s + tau, t_s + tau + stop.hold_s, 20)
    assert joined.speed_at(hold) == pytest.approx(held_level_mps(V0_MPS, A0_MPS2), abs=1e-12)
    assert float(joined.speed_at(t_s + stop.stop_time_s)) == 0.0
