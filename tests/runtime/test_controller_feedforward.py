"""`GaitController`'s feed-forward (issue 19 item 6): each setpoint's velocity and acceleration, consistent with it."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController, Setpoints
from gaitdata.trajectory.differences import derivatives
from gaitdata.trajectory.output import JOINTS
from gaitdata.trajectory.scurves import motion_profile

DT = 0.001
KMH = {5: 5 / 3.6, 8: 8 / 3.6}
#: Steady gait's length in the steady test, s: at least three strides at 0.8 m/s (the slowest: 0.77 Hz), so every
#: phase node of the tables is passed more than twice; at a constant speed nothing else changes with the length (it
#: was 10 s: 80,000 controller ticks, ~60 % of this file's CPU).
STEADY_S = 4.0


@pytest.fixture(scope="module")
def lookup(lookup_adult, lookup_child):
    """The default lookup tables (what `GaitController` reads by default) of the adult and the 1.154 m child."""
    return {"adult": lookup_adult, "child": lookup_child}


@pytest.fixture(scope="module")
def tables(lookup, compact_adult, compact_child):
    return {("adult", "lookup"): lookup["adult"], ("child", "lookup"): lookup["child"],
            ("adult", "compact"): compact_adult, ("child", "compact"): compact_child}


def _start_steady_stop(kmh: int) -> np.ndarray:
    """0 -> speed within 1 m (5 km/h) or 1.5 m (8 km/h) after 0.5 s standing, steady to 4 s, braking at 4 m/s^2."""
    profile, _ = motion_profile(KMH[kmh], duration_s=6.0, start_distance_m=1.0 if kmh == 5 else 1.5,
                                stand_before_s=0.5)
    times = np.arange(1, 6001) * DT
    speeds = np.asarray(profile.speed_at(times), dtype=float)
    speeds[4000:] = np.maximum(0.0, speeds[3999] - 4.0 * (times[4000:] - 4.0))
    return speeds


def _run(controller, speeds) -> tuple[np.ndarray, np.ndarray, np.ndarray, list]:
    ticks = [controller.update(DT, speed_mps=float(v)) for v in speeds]
    return (np.array([t.angles_deg for t in ticks]), np.array([t.velocity_dps for t in ticks]),
            np.array([t.accel_dps2 for t in ticks]), ticks)


@pytest.fixture(scope="module")
def start_steady_stop_runs(tables):
    """``runs[population, kind, kmh]``: `_run` of a default controller on that table through `_start_steady_stop`.

    The velocity and the acceleration tests check the same runs (the compact table's are both's): each is
    made once, on first use, and read by both (the tests only read the arrays).
    """
    made = {}

    def run(population, kind, kmh):
        if (population, kind, kmh) not in made:
            made[population, kind, kmh] = _run(GaitController(table=tables[population, kind]), _start_steady_stop(kmh))
        return made[population, kind, kmh]

    return run


@pytest.fixture(scope="module")
def steady_plans(model):
    """``steady_plans(speed)``: ``plan_trajectory(model, speed, 1000.0, duration_s=STEADY_S)``, once per speed."""
    made = {}

    def plan(speed):
        if speed not in made:
            made[speed] = tr.plan_trajectory(model, speed, 1000.0, duration_s=STEADY_S)
        return made[speed]

    return plan


@pytest.mark.parametrize("kind", ["lookup", "compact"])
@pytest.mark.parametrize("population", ["adult", "child"])
@pytest.mark.parametrize("kmh", [5, 8])
def test_feed_forward_velocity_is_the_setpoints_derivative_through_start_steady_and_stop(start_steady_stop_runs, kind,
                                                                                         population, kmh):
    """The velocity within one tick's acceleration of the setpoints' central difference, every tick, every joint.

    (The rates are a tick's: a half-tick lag of the speed's rate costs at most ``|accel| dt / 2``; the
    8 km/h stop crosses the walk -> run band, where the shoulder moves at ~1,700 deg/s and its
    acceleration changes by 1e5 deg/s^2 within 5 ms.) At 5 km/h the acceleration integrates to the
    velocity within 2 % of the peak velocity (in the band at 8 km/h a causal acceleration lags a tick
    behind a jerk of ~1e8 deg/s^3: up to 16 % over 50 ms, which the next tests bound pointwise).
    """
    angles, velocity, accel, ticks = start_steady_stop_runs(population, kind, kmh)
    central = (angles[2:] - angles[:-2]) / (2 * DT)
    bound = 1.5 * np.abs(accel).max() * DT
    assert np.abs(velocity[1:-1] - central).max() <= bound
    assert np.abs(velocity).max() > 100.0         # it walked
    if kmh == 5:
        integrated = velocity[0] + np.cumsum(accel[1:] * DT, axis=0)
        assert np.abs(integrated - velocity[1:]).max() <= 0.02 * np.abs(velocity).max()
    assert ticks[-1].standing and velocity[-1].tolist() == [0.0] * 6 and accel[-1].tolist() == [0.0] * 6


@pytest.mark.parametrize("population", ["adult", "child"])
@pytest.mark.parametrize("kmh", [5, 8])
def test_feed_forward_acceleration_is_the_setpoints_second_difference_on_the_compact_table(start_steady_stop_runs,
                                                                                          population, kmh):
    """Compact table (C1 in speed, the C controller's): the acceleration within 2 % of its peak of the setpoints'
    central second difference, beyond the tick-to-tick change of the feed-forward itself (where a rate steps, the
    central difference spreads the step over its three samples). At 8 km/h the stop crosses the walk -> run band,
    where the read speed's slew (`gaitdata.controller.band`) bends its rate where an easing begins or ends (its
    second derivative steps there: the setpoints' second difference shows a one-tick spike the causal feed-forward
    shows a tick later): within 5 % there (measured 4.9 %, the default adult's hip as the read speed leaves the band).
    """
    angles, _, accel, _ = start_steady_stop_runs(population, "compact", kmh)
    second = (angles[2:] - 2 * angles[1:-1] + angles[:-2]) / DT ** 2
    change = np.abs(np.diff(accel, axis=0))
    local = np.maximum(change[:-1], change[1:])
    excess = np.abs(accel[1:-1] - second) - local
    assert excess.max() <= (0.02 if kmh == 5 else 0.05) * np.abs(accel).max()
    assert np.median(np.abs(accel[1:-1] - second)) <= 1e-3 * np.abs(accel).max()


@pytest.mark.parametrize("kind", ["lookup", "compact"])
@pytest.mark.parametrize("speed", [0.8, KMH[5], KMH[8], 3.0])
def test_steady_feed_forward_equals_the_planners_derivatives(steady_plans, tables, kind, speed):
    """Steady gait (reset at the speed, `STEADY_S`): velocity and acceleration as ``trajectory --derivatives`` has them.

    Of the setpoints themselves: within 1e-4 of the peak velocity and 1 % of the peak acceleration
    (the lookup table's cubic in phase has a curvature that steps at its phase nodes; the compact
    table's series agree to rounding). Of the planner's trajectory: within what the table's own
    error allows (lookup 0.003 deg: 0.5 % and 2 % of the peaks; compact, ``e`` = its measured error:
    ``w e`` and ``w^2 e``, ``w`` = 2 pi x its highest harmonic x the stride frequency).
    """
    planned = steady_plans(speed)
    controller = GaitController(table=tables["adult", kind])
    controller.reset(speed_mps=speed)
    angles, velocity, accel, _ = _run(controller, np.full(planned.time_s.size - 1, speed))
    inside = slice(2, -2)    # the differences' ends are second-order
    own_velocity, own_accel = (d.T for d in derivatives(angles.T, DT))
    assert np.abs(velocity - own_velocity)[inside].max() <= 1e-4 * np.abs(own_velocity).max()
    assert np.abs(accel - own_accel)[inside].max() <= 0.01 * np.abs(own_accel).max()
    planned_velocity, planned_accel = (d.T[1:] for d in derivatives(planned.to_numpy()[:, 3:].T, DT))
    table = tables["adult", kind]
    if kind == "lookup":
        bounds = 0.005 * np.abs(planned_velocity).max(), 0.02 * np.abs(planned_accel).max()
    else:
        turn = 2 * np.pi * max(table.harmonics.values()) * controller.stride_frequency_hz(speed)
        bounds = turn * table.info["max_error_deg"], turn ** 2 * table.info["max_error_deg"]
    assert np.abs(velocity - planned_velocity)[inside].max() <= bounds[0]
    assert np.abs(accel - planned_accel)[inside].max() <= bounds[1]


def test_standing_feed_forward_is_exactly_zero(tables):
    """Before the start, after the stop and on standstill noise: every velocity and acceleration is exactly 0."""
    controller = GaitController(table=tables["adult", "compact"])
    rng = np.random.default_rng(19)
    speeds = np.concatenate([rng.normal(0.0, 0.1, 2000), _start_steady_stop(5), np.zeros(1000)])
    _, velocity, accel, ticks = _run(controller, speeds)
    standing = np.array([t.standing for t in ticks])
    assert standing[:2000].all() and standing[-1000:].all()
    assert not velocity[standing].any() and not accel[standing].any()


@pytest.mark.parametrize("kmh", [5, 8])
def test_a_limited_joints_feed_forward_is_the_limited_motion(tables, kmh):
    """With motor limits: a limited joint's velocity is its setpoint's own last step / dt (never pointing away from
    where the setpoint went), within the velocity limit, and its acceleration within the acceleration limit.
    """
    speeds = _start_steady_stop(kmh)
    controller = GaitController(table=tables["adult", "compact"], max_velocity_dps=300.0, max_accel_dps2=4000.0)
    angles, velocity, accel, ticks = _run(controller, speeds)
    assert any(t.limited for t in ticks)
    steps = np.diff(angles, axis=0) / DT
    limited = np.array([t.limited for t in ticks[1:]])
    # where any joint was limited, every limited joint's velocity is its step; the others the gait's
    exact = np.isclose(velocity[1:], steps, rtol=0, atol=1e-6)
    assert exact[limited].sum() >= limited.sum()        # at least the limited joint, each limited tick
    assert np.abs(velocity[1:][exact & limited[:, None]]).max() <= 300.0 * (1 + 1e-9)
    assert np.abs(velocity).max() <= 300.0 + 4000.0 * DT     # the gait's own, where it is followed unchanged
    assert np.sign(velocity[1:][exact & (np.abs(steps) > 1.0)]).tolist() == np.sign(
        steps[exact & (np.abs(steps) > 1.0)]).tolist()
    assert np.abs(accel[1:][exact & limited[:, None]]).max() <= 4000.0 * (1 + 1e-9)


@pytest.mark.parametrize("mode", ["hold", "stand"])
def test_an_emergency_stops_feed_forward_is_the_stops_motion(tables, mode):
    """In an emergency stop every velocity is the setpoint's own step / dt (the hold's or the stand's motion), every
    acceleration within the emergency limit; standing at the end: 0.
    """
    controller = GaitController(table=tables["adult", "compact"], emergency_accel_dps2=5000.0,
                                emergency_velocity_dps=600.0)
    _run(controller, _start_steady_stop(8)[:3000])
    controller.emergency_stop(mode)
    ticks = [controller.update(DT) for _ in range(800)]
    angles = np.array([t.angles_deg for t in ticks])
    velocity = np.array([t.velocity_dps for t in ticks])
    accel = np.array([t.accel_dps2 for t in ticks])
    np.testing.assert_allclose(velocity[1:], np.diff(angles, axis=0) / DT, rtol=0, atol=1e-6)
    assert np.abs(accel).max() <= 5000.0 * (1 + 1e-9)
    assert not velocity[-1].any() and not accel[-1].any()


def test_a_hold_without_limits_freezes_with_zero_feed_forward(tables):
    """Without emergency limits the hold freezes the joints: velocity 0 from the first tick of the hold."""
    controller = GaitController(table=tables["adult", "compact"])
    _run(controller, _start_steady_stop(5)[:3000])
    controller.emergency_stop("hold")
    ticks = [controller.update(DT) for _ in range(5)]
    assert all(t.velocity_dps == (0.0,) * 6 for t in ticks)


def test_setpoints_keep_their_fields_order_and_positional_use():
    """The first 16 fields are as before (positional construction and unpacking work); the feed-forward follows."""
    before = ("time_s", "phase", "speed_mps", *(f"{j}_deg" for j in JOINTS), "measured_speed_mps", "limited",
              "clipped", "stopping", "standing", "emergency", "fault")
    assert Setpoints._fields[:16] == before
    assert Setpoints._fields[16:] == (*(f"{j}_velocity_dps" for j in JOINTS), *(f"{j}_accel_dps2" for j in JOINTS))
    old = Setpoints(0.1, 0.2, 1.0, 1.0, 2.0, 3.0, 4.0, 5.0, 6.0, 1.0, False, False, False)
    assert old.velocity_dps == (0.0,) * 6 and old.accel_dps2 == (0.0,) * 6 and old.angles_deg == (1.0, 2.0, 3.0, 4.0,
                                                                                                   5.0, 6.0)
    time_s, phase, *_ = old
    assert (time_s, phase) == (0.1, 0.2)
