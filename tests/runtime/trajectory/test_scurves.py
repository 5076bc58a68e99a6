"""Made speed profiles (`gaitdata.trajectory.scurves`): behaviour the mutation check found untested."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.trajectory.profiles import MAX_ACCEL_MPS2
from gaitdata.trajectory.scurves import (
    easing_s,
    falling_easing_fits,
    held_level_mps,
    held_stop_fits,
    motion_profile,
    ramp_profile,
    shortest_stop_s,
    stop_profile,
)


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


@pytest.mark.parametrize("hold_s", [0.0, 0.3])
def test_an_eased_or_held_stop_fits_where_its_s_curve_keeps_within_the_largest_acceleration(hold_s):
    """From 2 m/s at -2 m/s^2: the eased (or held) stop fits at the length where the S-curve after the easing (and
    the hold) peaks at 90 % of `MAX_ACCEL_MPS2`, not where it would peak at 110 % (the profile's own peak says which).
    """
    v0, a0 = 2.0, -2.0
    tau = easing_s(-a0)
    level = held_level_mps(v0, a0) if hold_s else v0 + 0.5 * a0 * tau
    fits = held_stop_fits if hold_s else falling_easing_fits
    for share, expected in ((0.9, True), (1.1, False)):
        length = tau + hold_s + 1.5 * level / (share * MAX_ACCEL_MPS2)
        profile = stop_profile(v0, a0, length, eased=True, hold_s=hold_s)
        assert (profile.peak_acceleration()[0] <= MAX_ACCEL_MPS2) == expected
        assert (fits(v0, a0, length, hold_s) if hold_s else fits(v0, a0, length)) == expected


def test_a_motion_profiles_phases_follow_each_other_over_its_duration():
    """Standing 0.5 s, a start over 1 m, steady, a stop over 1.5 m, standing 0.5 s: each phase begins where the one
    before ends, and the standing after the stop fills the duration.
    """
    _, phases = motion_profile(1.2, duration_s=8.0, start_distance_m=1.0, stop_distance_m=1.5, stand_before_s=0.5,
                               stand_after_s=0.5)
    assert phases["start_s"][0] == 0.5 and phases["steady_s"][0] == phases["start_s"][1]
    assert phases["steady_s"][1] == phases["stop_s"][0] and phases["stop_s"][1] == pytest.approx(7.5, abs=1e-12)


def test_eased_is_ignored_for_a_stop_from_a_steady_speed():
    """``stop_profile(v0, 0, T, eased=True)`` is the S-curve from the steady speed (its rows: the command, 0 at T,
    standing): nothing to ease off.
    """
    profile = stop_profile(1.0, 0.0, 2.0, eased=True)
    assert np.array_equal(profile.time_s, [0.0, 2.0, 2.5]) and np.array_equal(profile.speed_mps, [1.0, 0.0, 0.0])


def test_a_motion_profile_may_hold_its_speed_for_less_than_a_second():
    """A start over 1 m at 2 m/s (1 s), 0.4 s steady, a stop over 1 m (1 s): made, steady from 1 s to 1.4 s."""
    _, phases = motion_profile(2.0, duration_s=2.4, start_distance_m=1.0, stop_distance_m=1.0)
    assert phases["steady_s"] == pytest.approx((1.0, 1.4), abs=1e-12)


def test_the_shortest_stop_from_a_fast_run_peaks_at_the_largest_acceleration():
    """From 5 m/s (steady): the shortest stop's S-curve peaks within `MAX_ACCEL_MPS2`, one 1 % shorter beyond it."""
    length = shortest_stop_s(5.0)
    assert stop_profile(5.0, 0.0, length).peak_acceleration()[0] <= MAX_ACCEL_MPS2
    assert stop_profile(5.0, 0.0, 0.99 * length).peak_acceleration()[0] > MAX_ACCEL_MPS2
