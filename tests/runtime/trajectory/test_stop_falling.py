"""A safe stop from a slowing state: the deceleration eased off first where the single cubic cannot finish the swing."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import stop as stopping
from gaitdata.trajectory.shapes import blend_weight
from gaitdata.trajectory.stop import EASING_JERK_MPS3, falling_easing_fits, stop_profile

#: What the safe stop promises (trajectory/stop.py's docstring): the swing ends at >= 90 % of the amplitude.
AMPLITUDE_KEPT = 0.9


def _swing_ends(model, speed: float, phase: float) -> dict:
    """Leg -> the right-leg phase (cycles, cumulative) where its swing ends, for the legs in swing at ``phase``."""
    p = model.params(speed)
    begin = float(p["knee_stance_extension_pct"]) / 100.0 % 1.0
    span = (float(p["knee_swing_extension_pct"]) / 100.0 % 1.0 - begin) % 1.0
    ends = {}
    for leg, shift in (("right", 0.0), ("left", 0.5)):
        into = (phase + shift - begin) % 1.0
        if into < span:
            ends[leg] = phase + span - into
    return ends


@pytest.mark.parametrize(("speed", "accel", "phase"), [(0.5, -0.25, 0.0), (0.6, -0.5, 0.0), (0.7, -0.5, 0.5)])
def test_a_fall_at_the_bottom_of_walking_finishes_the_swing_at_the_amplitude_kept(model, speed, accel, phase):
    """From a slowing speed at the bottom of walking, a swing just begun ends while the amplitude is >= 90 %.

    The single cubic keeps slowing at about a0 at first (the longest, 3 v0 / -a0, is v0 (1 - t / T)^3): the speed
    fell below the lowest walking speed and the amplitude below 90 % before the swing's 0.46 cycle ended, so no stop
    was met (NOT met before); easing the deceleration off first keeps the speed up while the swing ends.
    """
    stop = tr.plan_safe_stop(model, speed_mps=speed, acceleration_mps2=accel, phase=phase, rate_hz=1000)
    assert stop.ok, stop.note
    assert "eased off" in stop.note
    run = stop.trajectory
    lowest = model.speed_domain_mps(population="adult", gait="walk")[0]
    amplitude = np.where(run.speed_mps < lowest, blend_weight(run.speed_mps / lowest), 1.0)
    ends = _swing_ends(model, speed, phase)
    assert ends and set(ends) == set(stop.swing)
    for leg, end in ends.items():
        reached = int(np.searchsorted(run.phase, end))
        assert reached < run.phase.size, leg
        assert amplitude[reached] >= AMPLITUDE_KEPT * amplitude[0] - 2e-3, (leg, amplitude[reached])


def test_a_steep_fall_near_the_top_of_walking_is_met_within_limits_that_bound_its_command(model):
    """From 2.05 m/s at -1 m/s^2 (phase 0.25) the default stop is met and sized again within its limits.

    The limits were the steady gait's peaks + 3 % alone: the gait at the command already moved the hip at 265 deg/s
    (257 allowed; d theta / dv x a0 on top of the steady gait's), in the first ms of every stop from that state,
    so no stop was met (NOT met before). The limits now include that state's own easing, as from a rising speed.
    """
    speed, accel, phase = 2.05, -1.0, 0.25
    stop = tr.plan_safe_stop(model, speed_mps=speed, acceleration_mps2=accel, phase=phase, rate_hz=50)
    assert stop.ok, stop.note
    sized = tr.motor_sizing(model, stop.profile, start_phase=phase)
    for quantity in ("velocity_dps", "accel_dps2"):
        for joint, limit in stop.limits[quantity].items():
            assert sized.row(joint)[f"peak_{quantity}"] <= limit, (quantity, joint)
    steady = tr.motor_sizing(model, speed, duration_s=2.0).row("hip_right")["peak_velocity_dps"]
    command = tr.motor_sizing(model, stop.profile, start_phase=phase, duration_s=0.002).row("hip_right")
    assert command["peak_velocity_dps"] > steady * (1.0 + stopping.SLOWING_SHARE)   # what the state itself asks
    assert stop.limits["velocity_dps"]["hip_right"] >= command["peak_velocity_dps"]


def test_the_eased_profile_of_a_falling_speed_levels_off_then_takes_the_s_curve():
    """From (1.0 m/s, -2 m/s^2) the easing lasts 0.2 s at 10 m/s^3 to 0.8 m/s; the default keeps the cubic within
    3 v0 / -a0 (the controller's clamp a0 = -3 v0 / T too), the easing beyond; speed monotone and >= 0 throughout.
    """
    v0, a0 = 1.0, -2.0
    eased = stop_profile(v0, a0, 4.0, eased=True)
    assert eased.time_s[1] == pytest.approx(0.2, rel=1e-12)
    assert float(eased.speed_at(0.2)) == pytest.approx(0.8, rel=1e-12)
    assert float(eased.acceleration_at(0.2)) == pytest.approx(0.0, abs=1e-12)
    assert -a0 / eased.time_s[1] <= EASING_JERK_MPS3 * (1 + 1e-12)
    assert float(eased.acceleration_at(0.0)) == pytest.approx(a0, rel=1e-12)
    assert len(stop_profile(v0, a0, 1.5)) == len(stop_profile(v0, a0, 1.5, eased=False)) == 3   # the cubic
    assert len(stop_profile(v0, a0, 4.0)) == 4                                              # beyond 1.5 s: eased
    for length in (0.3, 0.7, 1.1, 1.5):
        assert len(stop_profile(v0, -3.0 * v0 / length, length)) == 3                       # GaitController.stop
    times = np.linspace(0.0, 4.5, 9001)
    speeds = eased.speed_at(times)
    assert speeds.min() >= 0.0 and np.diff(speeds).max() <= 0.0 and speeds[-1] == 0.0


def test_a_fall_too_steep_to_ease_off_ends_at_the_cubic_s_bound(model):
    """From (0.3 m/s, -3 m/s^2) the easing (0.3 s) would cross standing: the cubic alone, up to 3 v0 / -a0 = 0.3 s.

    Its swing cannot finish there: NOT met, said, and the speed never below 0.
    """
    v0, a0 = 0.3, -3.0
    assert not falling_easing_fits(v0, a0, 60.0)
    assert falling_easing_fits(0.9, -1.5, 1.2) and not falling_easing_fits(0.9, -1.5, 0.2)
    stop = tr.plan_safe_stop(model, speed_mps=v0, acceleration_mps2=a0, phase=0.0, rate_hz=200)
    assert not stop.ok and "NOT met" in stop.note and "eased" not in stop.note
    assert 0.0 < stop.stop_time_s <= 3.0 * v0 / -a0
    assert stop.profile.speed_at(np.linspace(0.0, stop.stop_time_s, 2001)).min() >= 0.0


def test_a_stop_during_a_slowing_run_eases_its_deceleration_off(model):
    """safe_stop_at 0.2 s into a run's S-curve from 0.6 m/s to standing (-0.58 m/s^2): met, eased, continuous.

    The run's own peaks bound it; its swing (0.41 cycle left) did not end within the cubic's 3 v0 / -a0 (NOT met).
    """
    profile = tr.SpeedProfile([0.0, 3.0, 4.0], [0.6, 0.6, 0.0])     # held, then the S-curve to standing over 1 s
    t_s = 3.2
    v0, a0 = float(profile.speed_at(t_s)), float(profile.acceleration_at(t_s))
    stop = tr.safe_stop_at(model, profile, t_s, 200)
    assert stop.ok and "eased off" in stop.note, stop.note
    joined = stop.profile
    assert float(joined.speed_at(t_s + 1e-9)) == pytest.approx(v0, abs=1e-6)
    assert float(joined.acceleration_at(t_s + 1e-9)) == pytest.approx(a0, abs=1e-6)
    assert float(joined.acceleration_at(t_s - 1e-9)) == pytest.approx(a0, abs=1e-6)
    assert joined.speed_at(np.linspace(t_s, t_s + stop.stop_time_s, 2001)).min() >= 0.0
