"""`GaitController` and its `LookupTable`: the offline planner's angles, tick by tick, from a measured speed."""

from __future__ import annotations

import doctest
import math

import numpy as np
import pytest

import gaitdata.controller
from gaitdata import trajectory as tr
from gaitdata.controller import STANDSTILL_MPS, GaitController, Setpoints, build_table
from gaitdata.errors import InputValueError

ANGLES = tr.COLUMNS[3:]


@pytest.fixture(scope="module")
def table(lookup_adult):
    return lookup_adult


def _run(controller, speeds, dt, *, first_dt=None):
    """Feed one speed per tick (the first with ``first_dt``, default ``dt``); return (n, 9) rows and the ticks."""
    ticks = [controller.update(dt if first_dt is None or k else first_dt, speed_mps=float(v))
             for k, v in enumerate(speeds)]
    return np.array([t[:9] for t in ticks]), ticks


def _peak_accel(rows, dt):
    """Peak |acceleration| per joint, deg/s^2, as `motor_requirements` computes it (np.gradient twice)."""
    return np.abs(np.gradient(np.gradient(rows[:, 3:], dt, axis=0), dt, axis=0)).max(axis=0)


def _peak_velocity(rows, dt):
    return np.abs(np.gradient(rows[:, 3:], dt, axis=0)).max(axis=0)


def test_docstring_example_runs():
    assert doctest.testmod(gaitdata.controller, optionflags=doctest.ELLIPSIS).failed == 0


def test_table_samples_the_planner(model, table):
    """Nodes at the kinks; interpolation within 0.01 deg of the planner at random speeds and phases."""
    plan = table.plan
    for mark in (0.0, plan.lowest_speed_mps, *plan.transition_mps, table.top_speed_mps):
        assert np.isclose(table.speeds_mps, mark, rtol=0, atol=1e-12).any(), mark
    assert table.speeds_mps[0] == 0.0 and np.all(np.diff(table.speeds_mps) > 0)
    # The walk -> run band is sampled more densely than the running range above it.
    band = (table.speeds_mps >= plan.transition_mps[0]) & (table.speeds_mps <= plan.transition_mps[1])
    assert np.diff(table.speeds_mps[band]).max() < np.diff(table.speeds_mps[table.speeds_mps > 2.5]).min()
    controller = GaitController(table=table, speed_filter_hz=None)
    rng = np.random.default_rng(3)
    speeds = np.concatenate([rng.uniform(0, table.top_speed_mps, 300), rng.uniform(*plan.transition_mps, 100)])
    phases = rng.uniform(-3, 5, speeds.size)
    exact = tr.plan_angles(plan, phases, speeds)
    for k, (v, p) in enumerate(zip(speeds, phases)):
        got = controller.angles_at(v, p)
        for name in ANGLES:
            assert got[name] == pytest.approx(exact[name][k], abs=0.01), (name, v, p)
        assert controller.stride_frequency_hz(v) == pytest.approx(
            np.interp(v, plan.grid_mps, plan.stride_frequency_hz), rel=1e-12)


def test_the_table_is_the_plan_of_every_option(model):
    """A child of 115 cm: the table's plan is plan_speed_grid with the same options.

    With the paper's shoulder rule (one more option; the measured arm's centre tables were ~90 % of this test's
    CPU, and the default tables check that rule against the planner: test_table_samples_the_planner).
    """
    table = build_table(model, population="child", height_cm=115, shoulder_factor=0.5, shoulder="paper",
                        phase_points=64)
    plan = tr.plan_speed_grid(model, [0.0, table.top_speed_mps], population="child", height_cm=115,
                              intervals=[(0.0, table.top_speed_mps)])
    assert table.phase_points == 64 and table.shoulder_factor == 0.5 and table.info["shoulder"] == "paper"
    assert table.info["leg_length_m"] == plan.info["leg_length_m"]
    assert table.info["coefficients"]["values_version"] == model.values_version
    assert table.info["coefficients"]["content_sha256"] == model.content_sha256
    exact = tr.plan_angles(plan, [0.3, 0.3], [1.1, 1.1], shoulder_factor=0.5, shoulder="paper")
    got = GaitController(table=table).angles_at(1.1, 0.3)
    for name in ANGLES:
        assert got[name] == pytest.approx(exact[name][0], abs=0.01)


def test_controller_equals_offline_planning_on_a_smooth_profile(model, table):
    """The same speed history, fed tick by tick at 1 kHz unfiltered, gives the planned angles within 0.01 deg.

    (It stands 0.5 s first: the standstill detector then knows the sensor is clean and starts at once.)
    """
    profile = (np.array([0.0, 0.5, 2.0, 6.0, 10.0, 20.0]), np.array([0.0, 0.0, 0.8, 1.4, 1.4, 0.9]))
    rate = 1000.0
    planned = tr.plan_trajectory(model, profile, rate, duration_s=20.0)
    controller = GaitController(table=table, speed_filter_hz=None)
    rows, _ = _run(controller, planned.speed_mps, 1.0 / rate, first_dt=0.0)
    np.testing.assert_allclose(rows[:, 0], planned.time_s, atol=1e-9)
    # Phase: the planner's stride table for this profile (0-1.4 m/s) has finer nodes than the controller's
    # (0-5 m/s); linear interpolation on the two differs by < 1e-6 relative, i.e. microcycles after 20 s. At
    # the start the legs wait for the detector's 0.1 mm (1.1e-4 cycles), made up at once.
    np.testing.assert_allclose(rows[:, 1], planned.phase, rtol=1e-6, atol=1.2e-4)
    np.testing.assert_allclose(rows[1000:, 1], planned.phase[1000:], rtol=1e-6, atol=1e-6)
    assert np.abs(rows[:, 3:] - planned.to_numpy()[:, 3:]).max() < 0.01


def test_tracked_controller_equals_the_plan_on_a_ramp_without_lag(model, table):
    """The default tracker follows a speed ramp without lag (the old filter lagged 0.21 s): within 0.25 deg of the plan.

    (The ramp's corners are steps of acceleration: the tracker needs a few time constants there.)
    """
    rate = 500.0
    t = np.arange(0, 12.0, 1 / rate)
    measured = np.interp(t, [0, 0.5, 3.5, 12], [0, 0, 1.5, 1.5])     # standing 0.5 s, then the ramp
    controller = GaitController(table=table)
    rows, _ = _run(controller, measured, 1 / rate, first_dt=0.0)
    ramp = (t > 1.5) & (t < 3.4)
    assert np.abs(rows[ramp, 2] - measured[ramp]).max() < 1e-3     # no lag on the ramp (0.21 s x 0.5 m/s^2 before)
    assert controller.delay_s == pytest.approx(1 / (2 * math.pi * 5.0))
    planned = tr.plan_trajectory(model, (t, measured), rate, duration_s=t.size / rate)
    assert np.abs(rows[:, 3:] - planned.to_numpy()[:, 3:]).max() < 0.25


def test_walk_run_band_is_blended_as_the_planner_does(model, table):
    """A crossing of the walk -> run band slower than two strides: controller and planner agree within 0.01 deg.

    (A faster crossing the planner spreads over a centred stride, which a causal controller cannot.)
    """
    rate = 200.0
    band = table.plan.transition_mps
    profile = (np.array([0.0, 20.0]), np.array([band[0] - 0.3, band[1] + 0.4]))
    planned = tr.plan_trajectory(model, profile, rate, duration_s=20.0)
    assert planned.plan["gaits_used"] == ["walk", "run"]
    controller = GaitController(table=table, speed_filter_hz=None)
    controller.reset(speed_mps=profile[1][0])
    rows, _ = _run(controller, planned.speed_mps, 1.0 / rate, first_dt=0.0)
    assert np.abs(rows[:, 3:] - planned.to_numpy()[:, 3:]).max() < 0.01


def test_noisy_measured_speed_keeps_joint_acceleration_near_the_smooth_value(table):
    """A 100 Hz speed log with 0.03 m/s noise: peak joint acceleration within 1.5x of the noise-free run.

    Without the filter the same log is far beyond that (so the test can fail).
    """
    rng = np.random.default_rng(11)
    dt = 0.01
    t = np.arange(0, 30.0, dt)
    smooth = np.interp(t, [0, 3, 30], [0, 1.4, 1.4])
    noisy = smooth + rng.normal(0.0, 0.03, t.size)
    for hz, bound in ((1.5, 1.5), (None, None)):
        rows_smooth, _ = _run(GaitController(table=table, speed_filter_hz=hz), smooth, dt)
        rows_noisy, ticks = _run(GaitController(table=table, speed_filter_hz=hz), noisy, dt)
        ratio = _peak_accel(rows_noisy, dt) / _peak_accel(rows_smooth, dt)
        if bound is not None:
            assert ratio.max() <= bound, ratio
        else:
            assert ratio.max() > 1.5, ratio
        assert any(tick.clipped for tick in ticks[:50])   # negative noisy speeds near 0 were clipped to 0


def test_zero_speed_stands(table):
    controller = GaitController(table=table)
    for _ in range(100):
        tick = controller.update(0.001, speed_mps=0.0)
    assert tick.speed_mps == 0.0 and tick.phase == 0.0 and tick[3:9] == (0.0,) * 6
    assert controller.standing


def test_hard_braking_is_smooth_and_ends_standing_within_the_limits(table):
    """Braking at 8 m/s^2 from 1.4 m/s: standing soon after; with motor limits, never over them, and said."""
    dt = 0.001
    speeds = np.minimum(1.4, np.maximum(0.0, 1.4 - 8.0 * dt * (np.arange(1, 20001) - 10000)))
    controller = GaitController(table=table)
    controller.reset(speed_mps=1.4)
    rows, ticks = _run(controller, speeds, dt)
    stopped = int(np.argmax(speeds == 0.0))
    standing = next(k for k in range(10000, 20000) if ticks[k].standing)
    assert (standing - stopped) * dt <= 0.1
    assert rows[standing:, 3:].max() == 0.0 and rows[standing:, 3:].min() == 0.0
    assert (np.diff(rows[:, 1]) >= 0).all()
    velocity = np.diff(rows[:, 3:], axis=0) / dt
    accel = np.diff(velocity, axis=0) / dt
    pairs = {"hip": [0, 1], "knee": [2, 3], "shoulder": [4, 5]}
    v_limit = {p: 1.1 * np.abs(velocity[5000:9999, c]).max() for p, c in pairs.items()}
    a_limit = {p: 1.1 * np.abs(accel[5000:9998, c]).max() for p, c in pairs.items()}
    controller = GaitController(table=table, max_velocity_dps=v_limit, max_accel_dps2=a_limit)
    controller.reset(speed_mps=1.4)
    rows, ticks = _run(controller, speeds, dt)
    velocity = np.diff(rows[:, 3:], axis=0) / dt
    accel = np.diff(velocity, axis=0) / dt
    for p, c in pairs.items():
        assert np.abs(velocity[:, c]).max() <= v_limit[p] * (1 + 1e-9)
        assert np.abs(accel[:, c]).max() <= a_limit[p] * (1 + 1e-6)
    assert not any(t.limited for t in ticks[5000:10000])
    assert controller.standing
    limited_standing = next(k for k in range(10000, 20000) if ticks[k].standing)
    assert controller.limits_delay_s == pytest.approx((limited_standing - standing) * dt, abs=1.5 * dt)


def test_stop_stands_while_the_carrier_goes_on_then_resume_follows_again(table):
    """stop() with the carrier still moving: the legs stand after the profile (never faster than the carrier)."""
    dt = 0.001
    controller = GaitController(table=table)
    controller.reset(speed_mps=1.3)
    controller.update(dt, speed_mps=1.3)
    length = controller.stop()
    ticks = [controller.update(dt, speed_mps=1.3) for _ in range(3000)]
    assert all(t.stopping for t in ticks) and max(t.speed_mps for t in ticks) <= 1.3 + 1e-9
    assert controller.standing and ticks[-1][3:9] == (0.0,) * 6
    assert next(k for k, t in enumerate(ticks) if t.speed_mps == 0.0) * dt == pytest.approx(length, abs=2 * dt)
    assert controller.update(dt).stopping            # no input needed while stopping
    controller.resume()
    after = [controller.update(dt, speed_mps=1.3) for _ in range(2000)]
    assert not after[-1].stopping and after[-1].speed_mps > 1.0 and after[-1].phase > ticks[-1].phase


def test_stop_ends_when_the_carrier_stops_first(table):
    """A long stop() profile, the carrier braking hard: the legs stand with the carrier, not with the profile."""
    dt = 0.001
    controller = GaitController(table=table)
    controller.reset(speed_mps=1.4)
    assert controller.stop(stop_time_s=5.0) == 5.0
    speeds = np.maximum(0.0, 1.4 - 6.0 * dt * np.arange(1, 1500))
    ticks = [controller.update(dt, speed_mps=float(v)) for v in speeds]
    stopped = int(np.argmax(speeds == 0.0))
    standing = next(k for k, t in enumerate(ticks) if t.standing)
    assert (standing - stopped) * dt <= 0.1 and all(t.standing for t in ticks[standing:])


def test_stop_follows_the_safe_stop_the_planner_plans(model, table):
    """stop(stop_time_s=plan_safe_stop(...).stop_time_s), the carrier stopping so: planned angles within 0.01 deg."""
    dt = 0.001
    controller = GaitController(table=table, speed_filter_hz=None)
    controller.reset(speed_mps=1.4)
    for _ in range(700):
        tick = controller.update(dt, speed_mps=1.4)
    planned = tr.plan_safe_stop(model, speed_mps=1.4, phase=tick.phase, rate_hz=1.0 / dt)
    controller.stop(stop_time_s=planned.stop_time_s)
    expected = planned.trajectory.to_numpy()
    rows, _ = _run(controller, expected[1:, 2], dt)        # the carrier stops as planned
    assert np.abs(rows[:, 2] - expected[1:, 2]).max() < 1e-9                    # the same speed profile
    assert np.abs(rows[:, 3:] - expected[1:, 3:]).max() < 0.01
    assert controller.standing


def test_default_stop_is_the_safe_stop_profile_over_one_stride(table):
    """Without a stop time the stop takes one stride at the current speed, and velocity stays continuous."""
    dt = 0.001
    controller = GaitController(table=table)
    controller.reset(speed_mps=1.4)
    rows_run, _ = _run(controller, np.full(3000, 1.4), dt)
    stride_s = 1.0 / np.interp(1.4, table.stride_speeds_mps, table.stride_frequency_hz)
    controller.stop()
    rows, ticks = _run(controller, np.full(3000, 1.4), dt)
    at_zero = next(k for k, t in enumerate(ticks) if t.speed_mps == 0.0)
    assert abs((at_zero + 1) * dt - stride_s) <= 2 * dt
    # the steady peaks over more than a whole stride (each joint's peak is in it)
    steady = int(1.3 * stride_s / dt)
    both = np.vstack([rows_run[-steady:], rows])
    assert (_peak_velocity(both[steady:], dt) <= 1.1 * _peak_velocity(both[:steady], dt)).all()
    assert controller.standing


def test_distance_input_follows_the_carrier_and_holds_when_it_goes_back(table):
    """Speed from distance; a distance behind the furthest one reached is held (no walking backwards)."""
    dt = 0.001
    controller = GaitController(table=table, speed_filter_hz=None)
    distance = np.concatenate([np.arange(1001) * 1.2 * dt,                 # forward at 1.2 m/s to 1.2 m
                               1.2 - np.arange(1, 201) * 1e-3,             # back 0.2 m
                               1.0 + np.arange(1, 1001) * 1.2 * dt])       # forward again
    ticks = [controller.update(dt, distance_m=float(d)) for d in distance]
    speeds = np.array([t.speed_mps for t in ticks])
    assert (speeds >= 0).all()
    assert speeds[500] == pytest.approx(1.2)
    back = slice(1001, 1201)
    assert all(t.clipped for t in ticks[back]) and (speeds[1020:1201] == 0).all()
    phases = np.array([t.phase for t in ticks])
    assert (np.diff(phases) >= 0).all() and np.ptp(phases[back]) == 0.0
    # Moving again, the legs start only once the carrier passes the furthest point (1.2 m) again.
    regained = 1201 + int(np.argmax(distance[1201:] > distance[:1201].max()))
    assert (speeds[1201:regained] == 0).all() and np.ptp(phases[1001:regained]) < 1e-3
    assert speeds[regained + 200] == pytest.approx(1.2)
    with pytest.raises(InputValueError, match="follows the carrier's distance"):
        controller.update(dt, speed_mps=1.0)


def test_speed_outside_the_table_is_clipped_and_said(table):
    """Above the top speed (reached at 9 m/s^2) the speed is clipped to the top; a negative one is flagged.

    (The read speed slews through the walk -> run band over about a stride, then catches up: 2.5 s at the top; the
    lag's ratio, decaying at `BAND_CATCH_UP_PER_S` = 12 /s, is below 1e-9 m/s and snapped after 1.93 s.)
    """
    controller = GaitController(table=table, speed_filter_hz=None)
    for k in list(range(1, 1000)) + [1000] * 2500:
        top = controller.update(0.001, speed_mps=0.009 * k)
    assert top.clipped and top.speed_mps == table.top_speed_mps and top.measured_speed_mps == table.top_speed_mps
    assert not top.fault
    controller.reset()
    below = controller.update(0.01, speed_mps=-0.5)
    assert below.clipped and below.speed_mps == 0.0 and below.standing


@pytest.mark.parametrize("call, message", [
    (lambda c: c.update("x", speed_mps=1.0), "dt 'x' is not a number"),
    (lambda c: c.update(True, speed_mps=1.0), "dt True is not a real number"),
    (lambda c: c.update(0.001, speed_mps="fast"), "speed 'fast' is not a number"),
    (lambda c: c.update(0.001), "give exactly one of speed_mps and distance_m"),
    (lambda c: c.update(0.001, speed_mps=1.0, distance_m=1.0), "give exactly one of"),
    (lambda c: c.update(0.001, distance_m=[1.0]), "distance"),
    (lambda c: c.emergency_stop("brake"), "must be 'hold' or 'stand'"),
])
def test_bad_input_is_refused_in_one_line(table, call, message):
    """Programming errors stay refused (NaN, infinite, negative dt and jumps are faults now: test_controller_track)."""
    controller = GaitController(table=table)
    with pytest.raises(InputValueError, match=message) as error:
        call(controller)
    assert "\n" not in str(error.value)


def test_bad_options_are_refused(model, table):
    for kwargs, message in (({"speed_filter_hz": 0}, "speed filter frequency 0 Hz is not positive"),
                            ({"max_velocity_dps": -1}, "max velocity -1 deg/s is not positive"),
                            ({"max_accel_dps2": {"elbow": 1}}, "unknown joint"),
                            ({"start_phase": float("nan")}, "start phase nan is not finite"),
                            ({"start_phase": 1e19}, "beyond"),
                            ({"standstill": {"dwell": 1}}, "unknown threshold"),
                            ({"standstill": {"zero_dwell_s": 0}}, "zero dwell s 0 s is not positive")):
        with pytest.raises(InputValueError, match=message):
            GaitController(table=table, **kwargs)
    with pytest.raises(InputValueError, match="phase points 8 must be a whole number from 16"):
        build_table(model, phase_points=8)
    with pytest.raises(InputValueError, match="needs a GaitModel"):
        GaitController()


def test_limits_by_joint_pair_apply_to_both_sides(table):
    controller = GaitController(table=table, speed_filter_hz=None, max_velocity_dps={"knee": 50.0})
    controller.reset(speed_mps=1.4)
    rows, ticks = _run(controller, np.full(2000, 1.4), 0.001)
    velocity = np.abs(np.diff(rows[:, 3:], axis=0)) / 0.001
    knees = [tr.COLUMNS.index(c) - 3 for c in ("knee_left_deg", "knee_right_deg")]
    assert velocity[:, knees].max() <= 50.0 * (1 + 1e-9)
    assert velocity.max() > 100.0 and any(t.limited for t in ticks)   # the hips are not limited


def test_a_zero_tick_with_limits_moves_nothing(table):
    """A tick of dt = 0 reads the setpoints again; with limits, nothing moves in no time."""
    controller = GaitController(table=table, speed_filter_hz=None, max_velocity_dps=400.0)
    before = controller.update(0.0, speed_mps=0.0)
    after = controller.update(0.0, speed_mps=1.4)
    assert after == before and after[3:9] == (0.0,) * 6      # no time: nothing read, nothing moves
    controller.reset(speed_mps=1.4)
    assert controller.update(0.0, speed_mps=1.4)[3:9] == controller.update(0.0, speed_mps=1.4)[3:9]


def test_setpoints_are_the_trajectory_columns(table):
    tick = GaitController(table=table, start_phase=0.25).update(0.0, speed_mps=0.0)
    assert isinstance(tick, Setpoints) and Setpoints._fields[:9] == tr.COLUMNS
    assert tick.phase == 0.25 and STANDSTILL_MPS > 0


def test_table_reader_is_the_controllers_only_view_of_the_table(table):
    """The reader's plain-float methods: angles, stride frequency and length (limit at 0), envelope."""
    reader = table.reader()
    assert reader is table.reader() and reader.top_speed_mps == table.top_speed_mps
    controller = GaitController(table=table, speed_filter_hz=None)
    rng = np.random.default_rng(5)
    for v, p in zip(rng.uniform(0, table.top_speed_mps, 50), rng.uniform(0, 1, 50)):
        angles = reader.angles(float(v), float(p))
        assert isinstance(angles, list) and len(angles) == 6 and all(type(a) is float for a in angles)
        assert angles == list(controller.angles_at(float(v), float(p)).values())
        f = reader.stride_frequency_hz(float(v))
        assert reader.stride_length_m(float(v)) == pytest.approx(v / f, rel=1e-12)
        low, high = reader.envelope_deg(float(v))
        curve = np.array([reader.angles(float(v), q) for q in np.linspace(0, 1, 2001)])
        assert (curve.min(axis=0) >= np.array(low) - 1e-9).all() and (curve.max(axis=0) <= np.array(high) + 1e-9).all()
        assert (curve.min(axis=0) - np.array(low)).max() < 0.01 and (np.array(high) - curve.max(axis=0)).max() < 0.01
    # Below the walking domain the stride frequency is f(v_lo) v / v_lo: the stride length is constant to 0.
    v_lo = table.plan.lowest_speed_mps
    at_lo = v_lo / reader.stride_frequency_hz(v_lo)
    assert reader.stride_length_m(0.0) == pytest.approx(at_lo, rel=1e-9)
    assert reader.stride_length_m(1e-6) == pytest.approx(at_lo, rel=1e-9)
    assert reader.angles(0.0, 0.37) == [0.0] * 6 and reader.envelope_deg(0.0) == ([0.0] * 6, [0.0] * 6)
