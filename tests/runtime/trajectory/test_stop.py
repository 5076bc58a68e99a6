"""The safe stop lets a swinging leg finish its whole swing before the legs blend toward standing."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import stop as stopping
from gaitdata.trajectory.shapes import blend_weight
from gaitdata.trajectory.stop import EASING_JERK_MPS3, falling_easing_fits, stop_profile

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
    the standing amplitude (the planner's quintic blend_weight of speed / lowest walking speed) is still >= 90 %
    of the command's.

    Slow walking is where this, not the motors' limits, sets the stop's length (at 5 km/h the limits do). The
    amplitude was the cubic smoothstep here, 1 % below the planner's near the end of a swing (0.890 against 0.9
    from 0.9 m/s at phase 0.1 once the default limits no longer lengthened that stop).
    """
    lowest = model.speed_domain_mps(population="adult", gait="walk")[0]
    checked = 0
    for phase in np.arange(0.0, 1.0, 0.1):
        stop = tr.plan_safe_stop(model, speed_mps=speed, phase=float(phase), rate_hz=1000)
        run = stop.trajectory
        amplitude = np.where(run.speed_mps < lowest, blend_weight(run.speed_mps / lowest), 1.0)
        swings = _swings(model, speed, float(phase))
        assert set(swings) == set(stop.swing), phase
        for leg, end in swings.items():
            reached = int(np.searchsorted(run.phase, end))
            assert reached < run.phase.size, (phase, leg)    # the swing ends before the trajectory does
            assert amplitude[reached] >= AMPLITUDE_KEPT * amplitude[0] - 2e-3, (phase, leg, amplitude[reached])
            checked += 1
    assert checked >= 5


def test_with_no_leg_in_swing_every_stop_length_finishes_the_swing(model):
    """No swing left at the command (a gait with a moment of both legs in stance): the swing test passes at any length.

    The packaged gaits always have one leg in swing, so this is the case of another coefficient file.
    """
    from gaitdata.trajectory import stop as stopping

    plan = tr.plan_speed_grid(model, [0.0, 1.0], intervals=[(0.0, 1.0)])
    for length in (0.2, 3.0):
        profile = stopping.stop_profile(1.0, 0.0, length)
        assert stopping._swing_finished(plan, profile, length, {})
        assert not stopping._swing_finished(plan, profile, length, {"right": 50.0})   # 50 cycles: never


def test_a_rising_speed_levels_off_at_the_easing_jerk():
    """From 1 m/s at +3 m/s^2 the acceleration falls to 0 at 10 m/s^3: over 0.3 s, to a top of 1 + 3 x 0.3 / 2 m/s."""
    from gaitdata.trajectory import stop as stopping

    profile = stopping.stop_profile(1.0, 3.0, 2.0)
    assert stopping.stop_top_mps(1.0, 3.0) == pytest.approx(1.45, rel=1e-12)
    assert float(profile.speed_at(0.3)) == pytest.approx(1.45, rel=1e-12)
    assert float(profile.acceleration_at(0.3)) == pytest.approx(0.0, abs=1e-12)
    assert float(profile.speed_at(0.2)) < 1.45


@pytest.mark.parametrize("v0", [1.39, 2.22])
def test_the_stop_is_continuous_in_the_acceleration_at_its_command(v0):
    """shortest_stop_s and stop_profile hardly move between a0 = 0 and a tiny a0 > 0; the easing's jerk <= 10 m/s^3.

    (Before, any a0 > 0 added an easing of at least 0.1 s: the stop jumped by 0.1 s at a0 = 0.)
    """
    from gaitdata.trajectory.stop import EASING_JERK_MPS3, shortest_stop_s, stop_profile

    at_rest = shortest_stop_s(v0, 0.0)
    for a0 in (1e-12, 1e-6, 1e-3):
        easing = np.sqrt(a0 / EASING_JERK_MPS3 * 0.1)
        assert shortest_stop_s(v0, a0) - at_rest <= 2 * easing + 1e-12
        times = np.linspace(0.0, at_rest, 2001)
        gap = stop_profile(v0, a0, at_rest).speed_at(times) - stop_profile(v0, 0.0, at_rest).speed_at(times)
        assert np.abs(gap).max() <= 11.0 * easing + 1e-9      # the S-curve starts later by the easing, <= 10 m/s^2
    for a0 in (1e-3, 0.1, 1.0, 2.0, 8.0):
        profile = stop_profile(v0, a0, shortest_stop_s(v0, a0))
        easing = profile.time_s[1]
        assert a0 / easing <= EASING_JERK_MPS3 * (1 + 1e-12)       # the acceleration falls at most at J
    lengths = [shortest_stop_s(v0, a0) for a0 in np.linspace(0.0, 3.0, 3001)]
    assert np.abs(np.diff(lengths)).max() <= 0.01                   # no step anywhere


def test_a_stop_from_a_decelerating_state_stays_at_or_above_zero_speed(model):
    """A stop from (0.9 m/s, -1.5 m/s^2) stays >= 0 and never speeds up: met now by easing the deceleration off first.

    The single cubic cannot finish the swing within 3 v0 / -a0 = 1.8 s (longer, it dips below 0: its curvature
    at the end has the sign of 3 v0 + a0 T); before, the search stopped at that bound, NOT met. The stop that
    levels the deceleration off first (over 0.15 s, at 10 m/s^3) and then takes the S-curve down finishes it.
    """
    v0, a0 = 0.9, -1.5
    stop = tr.plan_safe_stop(model, speed_mps=v0, acceleration_mps2=a0, phase=0.0, rate_hz=200)
    assert stop.ok, stop.note
    assert "eased off over 0.150 s" in stop.note
    times = np.linspace(0.0, stop.stop_time_s, 4001)
    speeds = stop.profile.speed_at(times)
    assert speeds.min() >= 0.0 and np.diff(speeds).max() <= 0.0
    assert stop.trajectory.speed_mps.min() >= 0.0 and stop.trajectory.speed_mps[-1] == 0.0


def test_a_stop_from_a_gently_rising_speed_is_planned_over_the_speeds_it_reaches(model):
    """From (1.39 m/s, +0.5 m/s^2) the stop levels off above v0 first, is planned up to that top and begins at t = 0."""
    from gaitdata.trajectory.scurves import easing_s

    v0, a0 = 1.39, 0.5
    stop = tr.plan_safe_stop(model, speed_mps=v0, acceleration_mps2=a0, phase=0.3, rate_hz=200,
                             max_velocity_dps=2000, max_accel_dps2=1e5)
    top = v0 + 0.5 * a0 * easing_s(a0)
    assert stop.ok and stop.begins_s == 0.0 and stop.trajectory.time_s[0] == 0.0
    assert stop.trajectory.speed_mps.max() == pytest.approx(top, abs=1e-4) and top > v0 + 0.01


def test_a_stop_from_a_rising_speed_meets_its_default_limits_quickly(model):
    """From (1.2 m/s, +1 m/s^2) with default limits the stop fits the gait up to its top speed and is met within 2 s."""
    # the default limits were the gait's peaks at v0, which the levelling-off above v0 exceeds: the
    # search ran to its 60 s end (50.8 s, NOT met; found by the mutation check)
    from gaitdata.trajectory.stop import stop_top_mps

    stop = tr.plan_safe_stop(model, speed_mps=1.2, acceleration_mps2=1.0, phase=0.3, rate_hz=200)
    assert stop.ok and stop.stop_time_s < 2.0
    assert f"peaks up to {stop_top_mps(1.2, 1.0):.3g} m/s" in stop.limits["source"] and stop_top_mps(1.2, 1.0) > 1.2


def test_a_stop_during_a_run_starts_from_the_run_s_phase_at_the_command(model):
    """safe_stop_at 1.6 s into a run at 1.39 m/s finds the swing of the run's phase there, not of t = 0."""
    limits = {"max_velocity_dps": 2000, "max_accel_dps2": 1e5}
    run = tr.plan_trajectory(model, 1.39, 1000, duration_s=2.0)
    phase = float(np.interp(1.6, run.time_s, run.phase)) % 1.0
    stop = tr.safe_stop_at(model, ([0.0, 10.0], [1.39, 1.39]), 1.6, 200, **limits)
    alone = tr.plan_safe_stop(model, speed_mps=1.39, phase=phase, rate_hz=200, **limits)
    assert set(stop.swing) == set(alone.swing) == {"right"}
    assert stop.swing["right"] == pytest.approx(alone.swing["right"], abs=1e-3)


def test_a_stop_during_a_run_with_one_limit_given_is_fitted_to_that_limit(model):
    """safe_stop_at with only a velocity limit: the stop is fitted to it ("given"), not to the run's own peaks."""
    stop = tr.safe_stop_at(model, ([0.0, 10.0], [1.39, 1.39]), 1.6, 200, max_velocity_dps=2000)
    assert stop.ok and stop.limits["source"] == "given"
    assert set(stop.limits["velocity_dps"].values()) == {2000.0}


def test_a_stop_commanded_while_standing_needs_no_stop(model):
    """safe_stop_at 0.5 s into a run that stands for its first second: no stop (0 s), then standing 0.5 s."""
    stop = tr.safe_stop_at(model, ([0.0, 1.0, 3.0], [0.0, 0.0, 1.2]), 0.5, 100)
    assert stop.ok and stop.stop_time_s == 0.0 and stop.stop_distance_m == 0.0 and "none needed" in stop.note
    assert stop.trajectory.time_s[-1] == pytest.approx(0.5 + tr.stop.STAND_AFTER_S, abs=0.011)
    assert (stop.trajectory.speed_mps == 0.0).all()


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
    ends = _swings(model, speed, phase)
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


def test_a_slowing_stop_that_no_length_meets_is_the_cubic_not_a_minute_of_creeping(model):
    """From 0.35 m/s at -1 m/s^2 no stop keeps 90 % of the amplitude, the held one neither (its easing alone takes
    0.35 -> 0.317 m/s, 88.3 % of the amplitude this far below walking): NOT met, said.

    The eased stops were searched up to 52.9 s (and the held ones), but the stop returned is the last cubic within
    3 v0 / -a0 = 1.05 s, as before the easing: the longest eased one would creep toward standing for almost a minute.
    (0.4 m/s at -1 m/s^2, this test's case before the held stop, is met now: trajectory/test_stop_held.py.)
    """
    stop = tr.plan_safe_stop(model, speed_mps=0.35, acceleration_mps2=-1.0, phase=0.0, rate_hz=50)
    assert not stop.ok and stop.hold_s == 0.0 and "held" not in stop.note
    assert 0.0 < stop.stop_time_s <= 1.05 and len(stop.profile) == 3          # the cubic and its standing
    assert "NOT met even by a 52.9 s stop: no swing ends while the amplitude is >= 90%" in stop.note
    assert "swing cannot end" in stop.note and "finishes its swing" not in stop.note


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
