"""The walk -> run blend of a changing speed follows time (one stride), not speed (issue 10 item 5)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory.transition import RunWeightSchedule


def _accel(trajectory, joint):
    dt = float(trajectory.time_s[1] - trajectory.time_s[0])
    return np.gradient(np.gradient(trajectory[f"{joint}_deg"], dt), dt)


def test_band_acceleration_is_bounded_by_the_steady_gait(model):
    """Accelerating through the band (1.5 -> 2.5 m/s in 2 s): before, the blend made the acceleration
    chatter from sample to sample (a 10 ms high-pass of it reached 17,554 deg/s^2 in the band at
    10 kHz against 450 at 1 kHz, 1,978 elsewhere) and peak at 19,660 deg/s^2, twice the steady gait's.
    Now the band's peak is at most a quarter above the rest of the run (walking and running differ
    most there), its chatter stays under 15 % of the run's peak acceleration, and neither grows with
    the sample rate.
    """
    chatter_by_rate = {}
    for rate in (1000, 10000):
        trajectory = tr.plan_trajectory(model, ([0.0, 2.0], [1.5, 2.5]), rate, duration_s=2.0)
        band = trajectory.plan["transition_band_mps"]
        inside = (trajectory.speed_mps > band[0]) & (trajectory.speed_mps < band[1])
        k = int(0.01 * rate)
        keep = np.zeros(inside.size, dtype=bool)
        keep[k:-k] = True
        for joint in ("hip_right", "knee_left"):
            a = _accel(trajectory, joint)
            chatter = np.abs(a - np.convolve(a, np.ones(k) / k, mode="same"))
            elsewhere = np.abs(a[~inside & keep]).max()
            assert np.abs(a[inside & keep]).max() <= 1.25 * elsewhere
            assert chatter[inside & keep].max() <= 0.15 * elsewhere
            chatter_by_rate[joint, rate] = chatter[inside & keep].max()
    for joint in ("hip_right", "knee_left"):
        assert chatter_by_rate[joint, 10000] <= 2.0 * chatter_by_rate[joint, 1000]


def test_run_weight_changes_over_one_stride_and_equals_the_static_weight_elsewhere(model):
    profile = tr.as_speed_profile(([0.0, 3.0, 3.2, 8.0], [1.5, 1.5, 2.5, 2.5]))
    plan = tr.plan_speed_grid(model, [1.5, 2.5], intervals=[(1.5, 2.5)])
    schedule = RunWeightSchedule(plan, profile, 8.0)
    assert len(schedule.windows) == 1
    stride_s = 1.0 / np.interp(plan.transition_mps[1], plan.grid_mps, plan.stride_frequency_hz)
    assert schedule.half_width_s == pytest.approx(0.5 * stride_s)
    t = np.linspace(0.0, 8.0, 80001)
    speeds = profile.speed_at(t)
    weight = schedule.run_weight_at(t, speeds)
    static = schedule.static(speeds)
    changing = (weight > 0) & (weight < 1)
    # the change takes about a stride, though the speed crosses the band in about 0.03 s
    assert t[changing][-1] - t[changing][0] == pytest.approx(stride_s, rel=0.25)
    far = (t < 2.0) | (t > 5.0)
    np.testing.assert_array_equal(weight[far], static[far])
    assert weight.min() >= 0.0 and weight.max() <= 1.0
    second = np.diff(weight, 2) / (t[1] - t[0]) ** 2
    assert np.abs(second).max() <= 4.0 / stride_s ** 2 * 1.2   # 4 / T^2, the fine grid adds a few %


def test_a_constant_speed_in_the_band_keeps_its_blend(model):
    """No window at a constant speed: the static blend w(v), as `plan_cycle` shows it."""
    band = tr.plan_speed_grid(model, [1.0], intervals=[(0.0, 3.0)]).transition_mps
    speed = 0.5 * (band[0] + band[1])
    held = tr.plan_trajectory(model, speed, 400, duration_s=2.0)
    assert held.plan["gaits_used"] == ["walk", "run"]
    plan = tr.plan_speed_grid(model, [speed])
    np.testing.assert_allclose(held["knee_right_deg"], tr.plan_angles(plan, held.phase, speed)["knee_right_deg"],
                               atol=1e-9)


def test_walk_run_windows_that_overlap_within_the_margin_are_merged():
    """Intervals (0-1), (1.5-3), (2-2.5) and (5-6) with a margin of 0.3: the first three become one (0-3)."""
    from gaitdata.trajectory.transition import _merge

    assert _merge([(5.0, 6.0), (1.5, 3.0), (0.0, 1.0), (2.0, 2.5)], 0.3) == [(0.0, 3.0), (5.0, 6.0)]
    assert _merge([(0.0, 1.0), (1.7, 2.0)], 0.3) == [(0.0, 1.0), (1.7, 2.0)]     # 0.7 apart > 2 x 0.3


def test_a_band_crossing_after_the_run_ends_gets_no_window(model):
    """The speed enters the band only after the last sample (and half a window): no window; to its end, one."""
    profile = tr.as_speed_profile((np.array([0.0, 10.0, 20.0]), np.array([1.7, 1.7, 2.5])))
    plan = tr.plan_speed_grid(model, [1.7, 2.5], intervals=[(1.7, 2.5)])
    assert RunWeightSchedule(plan, profile, 5.0).windows == []
    assert len(RunWeightSchedule(plan, profile, 20.0).windows) == 1


def test_chunks_of_samples_get_the_run_weight_of_all_samples_at_once(model):
    """Samples asked for in chunks (which visit only the windows they overlap) get the weights of one call over all
    of them, bit for bit: chunks inside a window, across its ends, between windows, and past the last one.
    """
    t = np.linspace(0.0, 60.0, 61)
    profile = tr.as_speed_profile((t, 2.1 + 0.4 * np.sin(t)))   # in and out of the band every few seconds
    plan = tr.plan_speed_grid(model, [1.7, 2.5], intervals=[(1.7, 2.5)])
    schedule = RunWeightSchedule(plan, profile, 60.0)
    assert len(schedule.windows) > 5
    time_s = np.linspace(0.0, 60.0, 60001)
    speeds = profile.speed_at(time_s)
    whole = schedule.run_weight_at(time_s, speeds)
    cuts = np.unique(np.concatenate([[0, time_s.size], np.random.default_rng(5).integers(1, time_s.size, 40),
                                     np.searchsorted(time_s, schedule.windows[2][0][[0, -1]])]))
    parts = [schedule.run_weight_at(time_s[a:b], speeds[a:b]) for a, b in zip(cuts[:-1], cuts[1:])]
    chunked = np.concatenate([schedule.static(speeds[a:b]) if part is None else part
                              for part, a, b in zip(parts, cuts[:-1], cuts[1:])])
    assert any(part is None for part in parts) and np.array_equal(chunked, whole)
    assert not np.array_equal(whole, schedule.static(speeds))
