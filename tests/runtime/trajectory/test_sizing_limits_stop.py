"""Motor sizing (rate-independent), limits that act (amplitude / cadence), safe stops (issue 10 items 4-6)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError


@pytest.fixture(scope="module")
def start_and_stop():
    profile, _ = tr.motion_profile(8 / 3.6, duration_s=8.0, start_distance_m=1.5, stop_distance_m=3.0,
                                   stand_before_s=0.5, stand_after_s=0.5)
    return profile


def test_sizing_does_not_depend_on_the_rate(model, start_and_stop):
    """Peak and RMS velocity and acceleration within 0.5 % from 2 kHz to 8 kHz, in every phase; the jerk
    within 5 % where the speed is steady or the gaits blend at a steady speed (the cycle is C2 there).

    The start and stop pass the slowest walking (below about 0.55 m/s for this body the knee's
    loading response vanishes and the curvature corrections change quickly with speed), where the
    jerk is not yet rate-independent: it is not asserted there.
    """
    sized = {rate: tr.motor_sizing(model, start_and_stop, rate_hz=rate, height_cm=180) for rate in (2000, 4000, 8000)}
    for phase in ("all", "steady", "stop", "blend"):
        for quantity, tolerance in (("velocity_dps", 5e-3), ("accel_dps2", 5e-3), ("jerk_dps3", 0.05)):
            if quantity == "jerk_dps3" and phase not in ("steady", "blend"):
                continue
            peaks = [sized[r].peak(quantity, phase)[1] for r in sized]
            assert max(peaks) <= (1 + tolerance) * min(peaks), (phase, quantity, peaks)
            rms = [sized[r].row("knee_right", phase)[f"rms_{quantity}"] for r in sized]
            assert max(rms) <= (1 + tolerance) * min(rms), (phase, quantity, rms)


def test_sizing_phases_torque_and_power(model, start_and_stop):
    sizing = tr.motor_sizing(model, start_and_stop, height_cm=180, inertia_kgm2=["knee=0.05"])
    phases = {row["phase"] for row in sizing.table.rows()}
    assert phases == {"all", "steady", "start", "stop", "blend", "standing"}
    row = sizing.row("knee_left", "all")
    # torque = I alpha, power = torque x omega: their peaks are bounded by the products of the peaks
    assert row["peak_torque_nm"] == pytest.approx(0.05 * math.radians(row["peak_accel_dps2"]), rel=1e-9)
    assert 0 < row["peak_power_w"] <= row["peak_torque_nm"] * math.radians(row["peak_velocity_dps"])
    assert math.isnan(sizing.row("hip_left", "all")["peak_torque_nm"])  # no inertia given
    standing = sizing.row("knee_left", "standing")
    assert standing["peak_velocity_dps"] < 1e-3 and standing["duration_s"] == pytest.approx(1.0, abs=0.01)
    assert sizing.row("knee_left", "steady")["peak_accel_dps2"] == pytest.approx(
        tr.motor_sizing(model, 8 / 3.6, duration_s=3.0, height_cm=180).peak("accel_dps2")[1], rel=5e-3)
    json_ready = sizing.to_json()
    assert json_ready["rate_hz"] == tr.SIZING_RATE_HZ and len(json_ready["rows"]) == len(sizing.table)


def test_joint_limits_forms():
    assert tr.joint_limits(["300", "knee=450"], "v", "deg/s")["knee_left"] == 450.0
    assert tr.joint_limits("300", "v", "deg/s")["shoulder_right"] == 300.0
    assert tr.joint_limits({"hip_left": 5}, "v", "deg/s") == {"hip_left": 5.0}
    with pytest.raises(InputValueError, match="joint 'elbow' is not known"):
        tr.joint_limits("elbow=3", "v", "deg/s")
    with pytest.raises(InputValueError, match="not positive"):
        tr.joint_limits("knee=0", "v", "deg/s")


def test_limit_scale_by_amplitude_meets_the_tightest_limit(model):
    """The amplitude factor is the tightest limit / peak; after it every joint fits and the tightest sits at it."""
    before = tr.motor_sizing(model, 5 / 3.6, duration_s=3.0)
    knee = max(before.row(j)["peak_accel_dps2"] for j in ("knee_left", "knee_right"))
    fit = tr.fit_to_limits(model, 5 / 3.6, duration_s=3.0, max_accel_dps2="knee=5000", max_velocity_dps=1000)
    assert fit.by == "amplitude" and fit.factor == pytest.approx(5000 / knee, rel=1e-6)
    assert fit.after.ok and fit.after.peak("accel_dps2")[1] == pytest.approx(5000, rel=1e-6)
    assert fit.options == {"amplitude_factor": fit.factor}
    assert "amplitude of every joint scaled by" in fit.note and "knee_" in fit.note and "5000 deg/s^2" in fit.note
    scaled = tr.plan_trajectory(model, 5 / 3.6, 500, duration_s=3.0, **fit.options)
    plain = tr.plan_trajectory(model, 5 / 3.6, 500, duration_s=3.0)
    np.testing.assert_allclose(scaled["knee_left_deg"], fit.factor * plain["knee_left_deg"], atol=1e-12)
    fits = tr.fit_to_limits(model, 5 / 3.6, duration_s=3.0, max_accel_dps2=1e6)
    assert fits.factor == 1.0 and fits.note == ""


def test_limit_scale_by_cadence_slows_the_stride(model):
    fit = tr.fit_to_limits(model, 5 / 3.6, duration_s=3.0, max_velocity_dps=300, by="cadence")
    assert fit.after.ok and 0.5 < fit.factor < 1.0
    assert "cadence slowed to" in fit.note
    slowed = tr.plan_trajectory(model, 5 / 3.6, 500, duration_s=3.0, **fit.options)
    plain = tr.plan_trajectory(model, 5 / 3.6, 500, duration_s=3.0)
    assert slowed.phase[-1] == pytest.approx(fit.factor * plain.phase[-1], rel=1e-9)
    with pytest.raises(InputValueError, match="needs a velocity and/or an acceleration limit"):
        tr.fit_to_limits(model, 1.2, duration_s=1.0)


def test_safe_stop_finishes_the_swing_within_the_steady_gait(model):
    """From the middle of a stride at 5 km/h, the left knee in swing: stopped within the default limits (the steady
    gait's peaks + 3 %), the swing completed before the legs fold to standing; time and distance reported.
    """
    steady = tr.motor_sizing(model, 5 / 3.6, duration_s=3.0)
    stop = tr.plan_safe_stop(model, speed_mps=5 / 3.6, phase=0.3, rate_hz=1000)
    assert stop.ok and "left" in stop.swing
    assert stop.stop_distance_m == pytest.approx(5 / 3.6 * stop.stop_time_s / 2, rel=1e-9)  # S-curve from rest of accel
    end = stop.trajectory
    assert end.speed_mps[-1] == 0.0 and all((end[c][end.speed_mps == 0] == 0).all() for c in tr.COLUMNS[3:])
    sized = tr.motor_sizing(model, stop.profile, start_phase=0.3)
    for joint in tr.MOTOR_JOINTS:       # the default limits: the steady peaks up to 5 km/h (rising with speed) + 3 %
        for quantity in ("velocity_dps", "accel_dps2"):
            limit = stop.limits[quantity][joint]
            assert sized.row(joint)[f"peak_{quantity}"] <= limit <= steady.row(joint)[f"peak_{quantity}"] * 1.035
    assert "standing after" in stop.note and "finishes its swing" in stop.note


def test_old_short_stop_dragged_the_knee_straight(model):
    """A 0.5 s stop as profile rows (5 km/h -> 0): the knee's velocity no longer jumps (it went from
    -50 deg/s to 0 within about 7 ms); a safe stop at the same moment takes longer and stays within
    the run's own peaks.
    """
    profile = ([0.0, 2.0, 2.5, 3.0], [5 / 3.6, 5 / 3.6, 0.0, 0.0])
    run = tr.plan_trajectory(model, profile, 10000)
    dt = 1e-4
    for joint in ("knee_left", "knee_right"):
        velocity = np.gradient(run[f"{joint}_deg"], dt)
        assert np.abs(np.diff(velocity)).max() < 2.0  # deg/s per 0.1 ms: no step
    stop = tr.safe_stop_at(model, ([0.0, 10.0], [5 / 3.6, 5 / 3.6]), 2.0, 1000)
    assert stop.ok and stop.begins_s == 2.0 and stop.stop_time_s > 0.5
    assert stop.trajectory.time_s[-1] == pytest.approx(2.0 + stop.stop_time_s + tr.stop.STAND_AFTER_S, abs=2e-3)


def test_safe_stop_during_the_start_does_not_overshoot(model):
    profile, _ = tr.motion_profile(5 / 3.6, duration_s=8.0, start_distance_m=1.0)
    stop = tr.safe_stop_at(model, profile, 0.6, 1000)
    assert stop.ok
    assert stop.trajectory.speed_mps.max() <= 5 / 3.6 and stop.trajectory.speed_mps[-1] == 0.0
    with pytest.raises(InputValueError, match="stop time"):
        tr.safe_stop_at(model, profile, -1.0, 1000)


def test_safe_stop_with_limits_the_gait_already_exceeds(model):
    """A knee limit below what walking at the command needs cannot be met by any stop from there:
    said so (ok False), and the stop fitted to the steady gait instead of searching for a minute.
    """
    stop = tr.plan_safe_stop(model, speed_mps=5 / 3.6, phase=0.3, max_accel_dps2="knee=4000")
    assert not stop.ok and stop.stop_time_s < 5.0
    assert "the given limits cannot be met from this state" in stop.note and "knee_" in stop.note


def test_sizing_needs_seven_samples(model):
    """Motor sizing over 6 samples (1.2 m/s, 1 kHz) is refused naming the 7 its stencils need; 7 samples are sized."""
    with pytest.raises(InputValueError, match="motor sizing needs at least 7 samples at 1000 Hz"):
        tr.motor_sizing(model, 1.2, duration_s=0.006, rate_hz=1000)
    sized = tr.motor_sizing(model, 1.2, duration_s=0.007, rate_hz=1000)
    assert sized.row("knee_left")["peak_velocity_dps"] > 0
