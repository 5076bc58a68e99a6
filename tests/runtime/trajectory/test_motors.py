"""Motor requirements: against a sinusoid computed by hand, limits and their messages, a plan."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError

AMPLITUDE_DEG, FREQUENCY_HZ, RATE_HZ = 30.0, 1.25, 1000.0


@pytest.fixture(scope="module")
def sinusoid():
    """Every joint at A sin(2 pi f t), 4 s (5 periods) at 1 kHz."""
    t = np.arange(4000) / RATE_HZ
    angle = AMPLITUDE_DEG * np.sin(2 * math.pi * FREQUENCY_HZ * t)
    return {"time_s": t, **{f"{joint}_deg": angle for joint in tr.MOTOR_JOINTS}}


def _tolerance():
    """Relative error of the peaks: central differences of sin(w t) shrink the velocity by
    sin(x) / x (~ 1 - x^2 / 6, x = w dt) and, applied twice, the acceleration by (sin(x) / x)^2
    (~ 1 - x^2 / 3); the samples miss the true peak by at most dt / 2 (cos(x / 2) ~ 1 - x^2 / 8).
    Together under x^2 / 2, 3e-5 here: a halved acceleration or a wrong factor 2 pi is far out.
    """
    x = 2 * math.pi * FREQUENCY_HZ / RATE_HZ
    return x * x / 2


def test_peaks_of_a_sinusoid_are_2_pi_f_A_and_its_square(sinusoid):
    report = tr.motor_requirements(sinusoid)
    omega = 2 * math.pi * FREQUENCY_HZ
    for joint in tr.MOTOR_JOINTS:
        row = report.joint(joint)
        assert row["peak_velocity_dps"] == pytest.approx(omega * AMPLITUDE_DEG, rel=_tolerance())
        assert row["peak_accel_dps2"] == pytest.approx(omega ** 2 * AMPLITUDE_DEG, rel=_tolerance())
        # |acceleration| peaks at the quarter periods 0.2 s, 0.6 s, ... (odd multiples of 1 / 4f).
        quarter = row["peak_accel_time_s"] * 4 * FREQUENCY_HZ
        assert abs(quarter - round(quarter)) * (1 / (4 * FREQUENCY_HZ)) <= 1 / RATE_HZ and round(quarter) % 2 == 1
    assert report.ok and report.violations == []


def test_limits_against_the_sinusoid(sinusoid):
    omega = 2 * math.pi * FREQUENCY_HZ
    v_peak, a_peak = omega * AMPLITUDE_DEG, omega ** 2 * AMPLITUDE_DEG
    within = tr.motor_requirements(sinusoid, max_velocity_dps=v_peak * 1.001, max_accel_dps2=a_peak * 1.001)
    assert within.ok
    over = tr.motor_requirements(sinusoid, max_velocity_dps=v_peak * 0.999, max_accel_dps2=0.5 * a_peak)
    assert not over.ok and len(over.violations) == 2 * len(tr.MOTOR_JOINTS)
    row = over.joint("knee_right")
    # |a| = A w^2 |sin(w t)| first exceeds half its peak just after w t = pi / 6: t = 1 / (12 f).
    assert 1 / (12 * FREQUENCY_HZ) <= row["first_accel_exceedance_s"] <= 1 / (12 * FREQUENCY_HZ) + 2 / RATE_HZ
    assert row["accel_limit_dps2"] == 0.5 * a_peak
    assert any(v.startswith("knee_right: acceleration ") and "deg/s^2 at t = " in v
               and "first exceeded at t = 0.067 s" in v for v in over.violations)


def test_motor_requirements_name_joint_time_and_value(model):
    trajectory = tr.plan_trajectory(model, 1.4, 500, duration_s=3.0)
    loose = tr.motor_requirements(trajectory, max_velocity_dps=5000, max_accel_dps2=1e6)
    assert loose.ok and list(loose.table["joint"]) == list(tr.MOTOR_JOINTS)
    tight = tr.motor_requirements(trajectory, max_velocity_dps=100)
    assert not tight.ok
    assert any(v.startswith("knee_right: velocity") and "deg/s at t =" in v for v in tight.violations)
    peak = tight.joint("knee_right")["peak_velocity_dps"]
    assert 100 < peak < 2000
    assert math.isnan(tight.joint("knee_right")["accel_limit_dps2"])
    with pytest.raises(InputValueError):
        tr.motor_requirements(trajectory, max_velocity_dps=-3)
    with pytest.raises(InputValueError, match="at least 3 samples"):
        tr.motor_requirements({"time_s": [0.0, 1.0]})
    with pytest.raises(InputValueError, match="joint 'neck' is not in the report"):
        tight.joint("neck")


def test_motor_requirements_vs_speed_rise_with_speed(model):
    table = tr.motor_requirements_vs_speed(model, [0.8, 1.4], rate_hz=1000.0, population="child")
    assert table.columns == ("speed_mps", "joint", "peak_velocity_dps", "peak_accel_dps2")
    assert table["joint"] == ["hip", "knee", "shoulder"] * 2
    knee = table["peak_velocity_dps"][1::3]
    assert knee[1] > knee[0] > 0
    # The right shoulder: the measured arm, gain x the left hip (lagged), whose peak is the right hip's.
    gain = np.array([float(model.params(v, population="child")["shoulder_gain_ratio"]) for v in (0.8, 1.4)])
    np.testing.assert_allclose(table["peak_velocity_dps"][2::3], gain * table["peak_velocity_dps"][0::3], rtol=2e-3)
    # As the paper proposes, it is the left hip: the right hip's peak half a cycle later, sampled elsewhere.
    paper = tr.motor_requirements_vs_speed(model, [0.8, 1.4], rate_hz=1000.0, population="child", shoulder="paper")
    np.testing.assert_allclose(paper["peak_velocity_dps"][2::3], paper["peak_velocity_dps"][0::3], rtol=1e-4)
    assert table.attrs["notes"] == []


def test_a_joint_that_never_moves_peaks_at_the_first_sized_sample(model):
    """Standing 1 s at 200 Hz: every peak is 0, at the first sample with whole stencils (t = 3 / 200 s), not at 0."""
    sizing = tr.motor_sizing(model, ([0.0, 1.0], [0.0, 0.0]), duration_s=1.0, rate_hz=200)
    row = sizing.row("knee_right")
    assert row["peak_velocity_dps"] == 0.0 and row["peak_accel_dps2"] == 0.0
    assert row["peak_velocity_time_s"] == row["peak_accel_time_s"] == pytest.approx(3 / 200, abs=1e-12)
    assert row["duration_s"] == pytest.approx(0.97)                  # 200 samples less 3 at each end


def test_the_sized_jerk_is_the_planned_angles_third_difference(model):
    """Walking 1.2 m/s at 1 kHz (a C2 cycle, no acceleration step): the peak jerk is the largest third difference."""
    sizing = tr.motor_sizing(model, 1.2, duration_s=2.0, rate_hz=1000)
    run = tr.plan_trajectory(model, 1.2, 1000, duration_s=2.0)
    for joint in ("hip_right", "knee_right"):
        third = np.abs(np.diff(run[f"{joint}_deg"], 3)) / 1e-3 ** 3
        assert sizing.row(joint)["peak_jerk_dps3"] == pytest.approx(third.max(), rel=0.02)
        assert sizing.row(joint)["peak_jerk_dps3"] > 100.0
