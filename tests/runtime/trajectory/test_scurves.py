"""Made speed profiles (`gaitdata.trajectory.scurves`): behaviour the mutation check found untested."""

from __future__ import annotations

import numpy as np

from gaitdata.trajectory.scurves import motion_profile, ramp_profile


def test_a_ramp_by_default_stands_half_a_second_then_holds_its_speed_two_seconds():
    """``ramp_profile(v)``: v0 until 0.5 s, the S-curve over 2 d / v, then v for 2 s (the rows say so)."""
    profile = ramp_profile(1.0, distance_m=1.0)
    assert np.array_equal(profile.time_s, [0.0, 0.5, 2.5, 4.5])
    assert np.array_equal(profile.speed_mps, [0.0, 0.0, 1.0, 1.0])


def test_a_motion_profile_with_a_start_and_a_stop_stands_neither_before_nor_after_by_default():
    """Without ``stand_before_s`` / ``stand_after_s`` the start begins at t = 0 and the profile ends with the stop."""
    profile, phases = motion_profile(1.2, duration_s=6.0, start_distance_m=1.0, stop_distance_m=1.5)
    assert phases["start_s"][0] == 0.0 and phases["stop_s"][1] == 6.0
    assert profile.time_s[-1] == 6.0 and profile.speed_mps[0] == 0.0 and profile.speed_mps[1] == 1.2
