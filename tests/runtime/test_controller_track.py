"""`GaitController` on the track (issue 15 items 1-6, issue 16 items 7, 14): it starts, stops and stands."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest
import ruckig
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController, StandstillThresholds, build_table
from gaitdata.controller.limits import follow
from gaitdata.errors import InputValueError
from gaitdata.scenarios import presets
from gaitdata.trajectory.output import JOINTS
from gaitdata.trajectory.scurves import motion_profile
from gaitdata.trajectory.stop import shortest_stop_s, stop_profile

DT = 0.001
KMH = {5: 5 / 3.6, 8: 8 / 3.6}


@pytest.fixture(scope="module")
def tables(lookup_adult, lookup_child):
    return {"adult": lookup_adult, "child": lookup_child}


def _feed(controller, speeds=None, distances=None):
    if speeds is not None:
        return [controller.update(DT, speed_mps=float(v)) for v in speeds]
    return [controller.update(DT, distance_m=float(d)) for d in distances]


def _angles(ticks) -> np.ndarray:
    return np.array([t[3:9] for t in ticks])


def _legs_distance(reader, ticks) -> np.ndarray:
    """The legs' distance from the setpoints alone: the integral of stride length (at the shape speed) over phase, m."""
    phase = np.array([t.phase for t in ticks])
    length = np.array([reader.stride_length_m(t.speed_mps) for t in ticks])
    steps = np.diff(phase, prepend=phase[0]) * 0.5 * (length + np.concatenate([[length[0]], length[:-1]]))
    return np.cumsum(steps)


# -- item 1: the phase is locked to the carrier's distance ----------------------------------------
@pytest.mark.parametrize("population", ["adult", "child"])
@pytest.mark.parametrize("kmh, start_m", [(5, 1.0), (8, 1.5)])
@pytest.mark.parametrize("sensor", ["speed", "encoder"])
def test_legs_distance_equals_the_carriers_through_every_start(tables, population, kmh, start_m, sensor):
    """0 -> 5 km/h within 1 m, 0 -> 8 km/h within 1.5 m: legs and carrier within 0.05 m, steady within 1 % of a stride.

    The legs' distance is computed from the setpoints (stride length at the shape speed over phase);
    the encoder counts whole millimetres. (Main: the carrier ran 0.28-0.51 m ahead.)
    """
    table = tables[population]
    reader = table.reader()
    speed = KMH[kmh]
    profile, phases = motion_profile(speed, duration_s=8.0, start_distance_m=start_m, stand_before_s=0.5)
    times = np.arange(1, 8001) * DT
    carrier = profile.distance_at(times)
    controller = GaitController(table=table)
    if sensor == "speed":
        ticks = _feed(controller, speeds=profile.speed_at(times))
    else:
        ticks = _feed(controller, distances=np.floor(carrier * 1000.0) / 1000.0)
    legs = _legs_distance(reader, ticks)
    start = times <= phases["steady_s"][0] + 1.0
    steady = times > phases["steady_s"][0] + 2.0
    stride_m = reader.stride_length_m(speed)
    assert np.abs(carrier - legs)[start].max() <= 0.05
    assert np.abs(carrier - legs)[steady].max() <= 0.01 * stride_m
    assert controller.legs_distance_m == pytest.approx(legs[-1], abs=2e-3)


# -- item 2: the legs stop with the carrier ------------------------------------------------------------
@pytest.mark.parametrize("population", ["adult", "child"])
@pytest.mark.parametrize("kmh", [5, 8])
def test_legs_stand_within_0_1_s_of_the_carrier_stopping_at_every_phase(tables, population, kmh):
    """Braking at 1-8 m/s^2 at 16 phases: 0.1 s after the carrier stops every joint is within 0.5 deg of
    standing and slower than 5 deg/s, and once standing the legs never move while the carrier stands.

    (Main: the last leg motion 1.19 s after the carrier stopped at 6 m/s^2.)
    """
    table = tables[population]
    speed = KMH[kmh]
    # each phase's 0.2 s of steady walking (after the reset there) is run once and copied for the five
    # brakings: the controller is deterministic, and the copy shares only the table and its reader, which
    # hold no state (`LookupTable.reader`)
    walking = []
    for phase in np.arange(16) / 16:
        controller = GaitController(table=table, start_phase=float(phase))
        controller.reset(speed_mps=speed)
        _feed(controller, speeds=np.full(200, speed))
        walking.append(controller)
    shared = {id(table): table, id(table.reader()): table.reader()}
    worst_deviation = worst_velocity = 0.0
    for decel in (1.0, 2.0, 4.0, 6.0, 8.0):
        braking = np.maximum(0.0, speed - decel * DT * np.arange(1, int(speed / decel / DT) + 700))
        stopped = int(np.argmax(braking == 0.0))
        for warm in walking:
            ticks = _feed(copy.deepcopy(warm, dict(shared)), speeds=braking)
            rows = _angles(ticks)
            after = rows[stopped + 100:]
            velocity = np.abs(np.diff(rows[stopped + 99:], axis=0)) / DT
            worst_deviation = max(worst_deviation, np.abs(after).max())
            worst_velocity = max(worst_velocity, velocity.max())
            first = next(k for k, t in enumerate(ticks) if t.standing)
            assert all(t.standing for t in ticks[first:]) and (rows[first:] == 0.0).all()
    assert worst_deviation <= 0.5 and worst_velocity < 5.0, (worst_deviation, worst_velocity)


def test_the_legs_never_move_while_the_carrier_stands(tables):
    """Standing from the reset, then a stop: not a single setpoint changes while the speed is 0."""
    controller = GaitController(table=tables["adult"], start_phase=0.3)
    ticks = _feed(controller, speeds=np.zeros(2000))
    assert all(t.standing for t in ticks) and (_angles(ticks) == 0.0).all()
    assert controller.phase_fraction == pytest.approx(0.3)


# -- item 3: standing still on a noisy sensor -------------------------------------------------------------
@pytest.mark.parametrize("seed", [1, 2, 3])
def test_stands_still_for_a_minute_on_white_speed_noise(tables, seed):
    """Zero-mean speed noise of sigma 0.1 m/s at 1 kHz for 60 s: every setpoint exactly standing, standing True.

    (Main: the knee reached 3.55 deg at sigma 0.05 and `standing` was never True.)
    """
    rng = np.random.default_rng(seed)
    controller = GaitController(table=tables["adult"])
    ticks = _feed(controller, speeds=rng.normal(0.0, 0.1, 60_000))
    assert all(t.standing for t in ticks) and (_angles(ticks) == 0.0).all()


@pytest.mark.parametrize("seed", [1, 2])
def test_stands_still_for_a_minute_on_encoder_jitter(tables, seed):
    """A distance jittering +-2 counts of 1 mm for 60 s: every setpoint exactly standing."""
    rng = np.random.default_rng(seed)
    controller = GaitController(table=tables["adult"])
    ticks = _feed(controller, distances=12.345 + rng.integers(-2, 3, 60_000) * 1e-3)
    assert all(t.standing for t in ticks) and (_angles(ticks) == 0.0).all()


def _start_latency(controller, ramp_offset_s, noise, rng):
    """(s, m) from the carrier's start (0.5 m/s^2 ramp after 1 s) until the legs move."""
    times = np.arange(1, 3001) * DT
    moving = np.maximum(0.0, times - 1.0)
    if noise == "encoder":
        distance = np.floor((0.25 * moving ** 2 + rng.integers(-2, 3, times.size) * 1e-3) * 1000) / 1000
        ticks = _feed(controller, distances=distance)
    else:
        sigma = 0.0 if noise == "clean" else 0.1
        ticks = _feed(controller, speeds=0.5 * moving + rng.normal(0.0, sigma, times.size) * (sigma > 0))
    k = next(k for k, t in enumerate(ticks) if t.speed_mps > 0.0)
    late = times[k] - 1.0 - ramp_offset_s
    return late, 0.25 * late ** 2


@pytest.mark.parametrize("noise, seconds", [("clean", 0.1), ("white", 0.25), ("encoder", 0.3)])
def test_a_real_start_is_taken_within_2_cm(tables, noise, seconds):
    """A 0.5 m/s^2 ramp is taken within 2 cm; a clean sensor within 0.1 s too.

    The strict reading (within 0.1 s whatever the noise) is not met with the noise of the test
    above: at sigma 0.1 m/s the carrier has covered 2.5 mm after 0.1 s, within the noise of 0.1 s
    of integrated speed (1 mm rms), and any test that rejects a minute of that noise needs about
    0.19 s (8 mm); the encoder's +-2 mm needs 4 mm more than it can jitter. Measured bounds here.
    """
    rng = np.random.default_rng(7)
    late, distance = _start_latency(GaitController(table=tables["adult"]), 0.0, noise, rng)
    assert late <= seconds and distance <= 0.02


def test_a_held_10_hz_gnss_speed_needs_the_thresholds_its_correlation_asks(tables):
    """A 10 Hz speed (sigma 0.1 m/s) held for 100 ms: the defaults start falsely; the scaled thresholds stand a minute.

    The false-start exponent is ``2 delta h / (sigma^2 T)`` with ``T`` the noise's correlation
    time (the hold, not the tick): scaled by 100 (``h`` 0.25 m, ``delta`` 0.04 m/s) it is back at 20.
    """
    rng = np.random.default_rng(4)
    held = np.repeat(rng.normal(0.0, 0.1, 600), 100)
    defaults = GaitController(table=tables["adult"])
    # fed tick by tick until the first that does not stand (all() stops there): the later ticks cannot undo it
    assert not all(defaults.update(DT, speed_mps=float(v)).standing for v in held)
    # the preset by name is the very thresholds of the instance (frozen dataclass: equal fields, equal runs),
    # so the minute is run once, by name
    by_instance = GaitController(table=tables["adult"], standstill=StandstillThresholds.gnss_10hz())
    by_name = GaitController(table=tables["adult"], standstill="gnss-10hz")
    assert by_name._thresholds == by_instance._thresholds == StandstillThresholds.gnss_10hz()
    ticks = _feed(by_name, speeds=held)
    assert all(t.standing for t in ticks)
    start = _feed(GaitController(table=tables["adult"], standstill="gnss-10hz"),
                  speeds=np.repeat(0.5 * np.arange(1, 31) * 0.1, 100)[:1500])   # a 0.5 m/s^2 ramp, held at 10 Hz
    assert any(t.speed_mps > 0.0 for t in start[:1500])                          # taken within 1.5 s
    with pytest.raises(InputValueError, match="gnss-10hz"):
        StandstillThresholds.of("gnss-1hz")


# -- item 4: emergency stop and faults -------------------------------------------------------------------
def _running(table, **options):
    controller = GaitController(table=table, **options)
    controller.reset(speed_mps=KMH[5], phase=0.37)
    _feed(controller, speeds=np.full(300, KMH[5]))
    return controller


def test_hold_brakes_every_joint_at_the_emergency_limit_without_overshoot(tables):
    """hold: each joint's velocity to 0 at the emergency acceleration, position monotone meanwhile, then still."""
    accel = 5000.0
    controller = _running(tables["adult"], emergency_accel_dps2=accel)
    velocity0 = np.array(controller._last[3:9]) - np.array(controller.update(DT, speed_mps=KMH[5])[3:9])
    expected_s = controller.emergency_stop("hold")
    rows = np.vstack([np.array(controller._last[3:9]), _angles([controller.update(DT) for _ in range(300)])])
    velocity = np.diff(rows, axis=0) / DT
    assert np.abs(np.diff(velocity, axis=0)).max() / DT <= accel * (1 + 1e-9)
    for k in range(6):
        moving = velocity[:, k][np.abs(velocity[:, k]) > 0]
        assert (np.sign(moving) == np.sign(moving[0])).all()         # no overshoot: one direction, then still
    still = int(round(expected_s / DT)) + 2
    assert (np.abs(velocity[still:]) == 0.0).all() and np.isfinite(rows).all()
    assert expected_s == pytest.approx(np.abs(velocity0 / DT).max() / accel, rel=0.05)


def test_hold_without_limits_freezes_at_once(tables):
    controller = _running(tables["adult"])
    controller.emergency_stop()
    held = controller._last[3:9]
    ticks = [controller.update(DT, speed_mps=KMH[5]) for _ in range(50)]
    assert all(t[3:9] == held and t.emergency for t in ticks) and controller.emergency == "hold"


def test_a_gentle_hold_from_a_fast_swing_stops_each_joint_at_its_range(tables):
    """A hold braking at 20 deg/s^2 from an 8 km/h swing: every setpoint stays in JOINT_RANGE_DEG, as the C's do.

    (Before, the Python hold carried the knee past its 160 deg for seconds while the C twin clamped it.)
    """
    controller = GaitController(table=tables["adult"], emergency_accel_dps2=20.0, emergency_velocity_dps=1e6)
    controller.reset(speed_mps=KMH[8], phase=0.1)
    _feed(controller, speeds=np.full(300, KMH[8]))
    controller.emergency_stop("hold")
    rows = _angles([controller.update(DT) for _ in range(20_000)])
    for k, joint in enumerate(JOINTS):
        low, high = tr.JOINT_RANGE_DEG[joint.split("_")[0]]
        assert low <= rows[:, k].min() and rows[:, k].max() <= high, joint
    ends = [k for k, joint in enumerate(JOINTS) if rows[-1, k] in tr.JOINT_RANGE_DEG[joint.split("_")[0]]]
    assert ends and all(rows[-1, k] == rows[-2, k] for k in ends)     # a joint held at its end stands there


@pytest.mark.parametrize("limits", [{}, {"emergency_accel_dps2": 3000.0, "emergency_velocity_dps": 400.0}])
def test_stand_reaches_standing_within_its_time_monotone_never_past_it(tables, limits):
    """stand: every joint at standing within 0.3 s, moving toward it monotonically, never past it, within its limits."""
    unavoidable = 0.0
    for phase in np.arange(8) / 8:
        controller = _running(tables["adult"], **limits)
        controller.reset(speed_mps=KMH[5], phase=float(phase))
        _feed(controller, speeds=np.full(300, KMH[5]))
        start = np.array(controller._last[3:9])
        predicted = controller.emergency_stop("stand")
        ticks = [controller.update(DT) for _ in range(400)]
        rows = np.vstack([start, _angles(ticks)])
        first = next(k for k, t in enumerate(ticks) if t.standing)
        # within 0.3 s; with emergency limits too tight for that, within the time the stop predicted and said
        assert (first + 1) * DT <= max(0.3, predicted + 2 * DT) and (limits or predicted <= 0.3 + 1e-9)
        assert all(t.standing for t in ticks[first:])
        velocity = np.diff(rows, axis=0) / DT
        # never past standing, but for what the emergency acceleration cannot stop (none without limits)
        # (u^2 / (2 A) - distance, plus the discrete braking's u dt)
        toward = -np.sign(start) * velocity[0]
        allowed = np.where(toward > 0, toward ** 2 / (2 * limits.get("emergency_accel_dps2", np.inf)) - np.abs(start)
                           + toward * DT, 0.0)
        past = np.max(-np.sign(start) * rows, axis=0)
        assert (past <= np.maximum(allowed, 0.0) + 1e-9).all(), (past, allowed)
        unavoidable = max(unavoidable, allowed.max())
        if limits:
            assert np.abs(velocity).max() <= 400.0 * (1 + 1e-9)
            assert np.abs(np.diff(velocity, axis=0)).max() / DT <= 3000.0 * (1 + 1e-6)
    assert (unavoidable > 0) == bool(limits)          # the tight limits do meet a joint too fast to stop in time


FAULTS = {
    "speed NaN": lambda c: c.update(DT, speed_mps=math.nan),
    "speed inf": lambda c: c.update(DT, speed_mps=math.inf),
    "speed -inf": lambda c: c.update(DT, speed_mps=-math.inf),
    "speed jump": lambda c: c.update(DT, speed_mps=KMH[5] + 2.0),
    "dt NaN": lambda c: c.update(math.nan, speed_mps=KMH[5]),
    "dt negative": lambda c: c.update(-DT, speed_mps=KMH[5]),
    "dt huge": lambda c: c.update(1e15, speed_mps=KMH[5]),
    "dt inf": lambda c: c.update(math.inf, speed_mps=KMH[5]),
    "dt 1 s": lambda c: c.update(1.0, speed_mps=KMH[5]),
}


@pytest.mark.parametrize("name", sorted(FAULTS))
def test_a_fault_input_holds_and_flags_never_a_nan_or_a_jump(tables, name):
    """NaN, infinite, negative or huge dt, a speed jump beyond physics: hold, fault flag; reset() clears it.

    (Main: NaN and negative dt raised InputValueError in the loop; NaN speed gave NaN setpoints in C.)
    """
    controller = _running(tables["adult"])
    last = np.array(controller._last[3:9])
    step = np.abs(last - np.array(controller.update(DT, speed_mps=KMH[5])[3:9])).max()
    tick = FAULTS[name](controller)
    assert tick.fault and tick.emergency and controller.fault and controller.emergency == "hold"
    ticks = [tick] + [controller.update(DT, speed_mps=KMH[5]) for _ in range(200)]   # good input is ignored now
    rows = np.vstack([np.array(controller._last[3:9]), _angles(ticks)])
    assert np.isfinite(rows).all() and all(t.fault for t in ticks)
    assert np.abs(np.diff(rows, axis=0)).max() <= step + 1e-9                 # no jump: at most a walking tick
    assert (np.diff(rows[-10:], axis=0) == 0).all()
    controller.reset(speed_mps=KMH[5])
    assert not controller.fault and not controller.update(DT, speed_mps=KMH[5]).fault


def test_a_distance_jump_or_nan_is_a_fault(tables):
    controller = GaitController(table=tables["adult"])
    _feed(controller, distances=np.arange(100) * 1.4e-3)
    assert controller.update(DT, distance_m=0.5).fault
    controller.reset()
    assert controller.update(DT, distance_m=math.nan).fault


# -- item 5: the limiter never overshoots, and catches up time-optimally ----------------------------------------
#: The unlimited runs' peaks per joint pair, by (table id, speed history bytes): each run is made once, however
#: many shares and cases ask for it (the run is deterministic; the tables are the session's).
_PEAKS: dict = {}


def _peaks(table, speeds) -> tuple[dict, dict]:
    """The unlimited run's own peak velocity and acceleration per joint pair (deg/s, deg/s^2)."""
    key = (id(table), np.asarray(speeds, dtype=float).tobytes())
    if key not in _PEAKS:
        rows = _angles(_feed(GaitController(table=table), speeds=speeds))
        velocity = np.abs(np.diff(rows, axis=0)) / DT
        accel = np.abs(np.diff(rows, 2, axis=0)) / DT ** 2
        pairs = {"hip": [0, 1], "knee": [2, 3], "shoulder": [4, 5]}
        _PEAKS[key] = ({p: velocity[:, c].max() for p, c in pairs.items()},
                       {p: accel[:, c].max() for p, c in pairs.items()})
    return _PEAKS[key]


def _feasible(table, speeds, share):
    """Limits per joint pair at ``share`` x the unlimited run's own peaks (deg/s, deg/s^2)."""
    velocity, accel = _peaks(table, speeds)
    return {p: share * v for p, v in velocity.items()}, {p: share * a for p, a in accel.items()}


LIMITS = [(300.0, 4000.0), (200.0, 2000.0), (400.0, 8000.0), (100.0, 1000.0),
          ({"knee": 250.0, "hip": 500.0}, {"knee": 3000.0, "hip": 10000.0})]
SHARES = [(1.0, 1.0), (1.0, 0.7)]


@pytest.mark.parametrize("kmh, velocity, accel",
                         [(5, v, a) for v, a in LIMITS + SHARES] + [(8, v, a) for v, a in SHARES])
def test_limited_setpoints_stay_in_the_gaits_envelope(tables, kmh, velocity, accel):
    """Feasible limits, a start and a steady run: every setpoint within the envelope at its speed +-0.5 deg, in range.

    Feasible: any numbers at 5 km/h (the walking envelope barely moves with speed), and at 8 km/h
    limits at 100 % of the run's own peak velocity and 100 % or 70 % of its peak acceleration (the
    limiter then acts through the start and the walk -> run crossing). Far tighter limits at 8 km/h
    cannot follow the envelope's move from walking to running (benchmarks/track.py gives how far).
    (Main, 300 deg/s and 4,000 deg/s^2: the knee at -4.5 deg, its gait's minimum +1.6 deg; 64.4 against 61.4.)
    """
    table = tables["adult"]
    reader = table.reader()
    speed = KMH[kmh]
    speeds = np.minimum(speed, np.maximum(0.0, (np.arange(1, 8001) * DT - 0.5) * 1.5))
    if (velocity, accel) in SHARES:
        velocity, accel = _feasible(table, speeds, velocity)[0], _feasible(table, speeds, accel)[1]
    controller = GaitController(table=table, max_velocity_dps=velocity, max_accel_dps2=accel)
    ticks = _feed(controller, speeds=speeds)
    rows = _angles(ticks)
    envelope = np.array([reader.envelope_deg(tick.speed_mps) for tick in ticks])     # tick, (low, high), joint
    worst = max(0.0, float((envelope[:, 0] - rows).max()), float((rows - envelope[:, 1]).max()))
    for k, joint in enumerate(JOINTS):    # every tick's setpoint in range, checked per joint over the whole run
        low, high = tr.JOINT_RANGE_DEG[joint.split("_")[0]]
        assert ((low <= rows[:, k]) & (rows[:, k] <= high)).all(), joint
    assert worst <= 0.5


def _catch_up(step, y, u, r0, w, v_max, a_max):
    """Seconds until the follower is on a target moving at ``w`` (within 1e-3 deg and 0.1 deg/s)."""
    for k in range(1, 20000):
        r = r0 + w * k * DT
        y, u = step(y, u, r, w)
        if abs(y - r) < 1e-3 and abs(u - w) < 0.1:
            return k * DT
    raise AssertionError("never caught up")


CATCH_UP_CASES = [(0.0, 0.0, 30.0, 0.0, 300.0, 4000.0), (0.0, 0.0, 5.0, 0.0, 300.0, 4000.0),
                  (0.0, 0.0, 30.0, 100.0, 300.0, 4000.0), (0.0, -100.0, 20.0, 50.0, 400.0, 8000.0),
                  (10.0, 0.0, 0.0, -150.0, 300.0, 4000.0), (0.0, 200.0, -10.0, 0.0, 300.0, 4000.0)]


@pytest.mark.parametrize("case", CATCH_UP_CASES)
def test_catch_up_is_as_fast_as_ruckig_within_10_percent(case):
    """Step and moving targets: the follower's catch-up time against ruckig's (online, jerk unlimited), <= 1.1x.

    ruckig replans each tick to the target's state; on a static target the two are the same bang-bang
    (ours takes a tick or three more, the discrete braking), on a moving one ours is faster.
    """
    y0, u0, r0, w, v_max, a_max = case
    otg, given, out = ruckig.Ruckig(1, DT), ruckig.InputParameter(1), ruckig.OutputParameter(1)
    given.current_position, given.current_velocity, given.current_acceleration = [y0], [u0], [0.0]
    given.max_velocity, given.max_acceleration, given.max_jerk = [v_max], [a_max], [math.inf]

    def reference(y, u, r, w_now):
        given.target_position, given.target_velocity, given.target_acceleration = [r], [w_now], [0.0]
        otg.update(given, out)
        out.pass_to_input(given)
        return out.new_position[0], out.new_velocity[0]

    velocities = []

    def ours(y, u, r, w_now):
        y, u, _ = follow(y, u, r, w_now, v_max, a_max, DT, -1e9, 1e9)
        velocities.append(u)
        return y, u

    theirs = _catch_up(reference, y0, u0, r0, w, v_max, a_max)
    mine = _catch_up(ours, y0, u0, r0, w, v_max, a_max)
    assert mine <= 1.1 * theirs, (mine, theirs)
    assert np.abs(velocities).max() <= v_max and np.abs(np.diff([u0] + velocities)).max() <= a_max * DT * (1 + 1e-9)


# -- item 6: offline and online agree -------------------------------------------------------------------------
@pytest.fixture(scope="module")
def preset_table(model, built_once):
    """``preset_table(options)``: ``build_table(model, **options)``, built once per distinct request in the run.

    The 11 moving presets ask for 4 distinct tables (adult or child, the shoulder rule); both tests
    below read them and never change them; the run-check tests' controllers ask for the same ones
    (`built_once`). No test here counts the builds' warnings.
    """
    build = built_once(build_table)
    return lambda options: build(model, **options)


@pytest.mark.parametrize("name", [p.name for p in presets() if p.moving])
def test_offline_and_online_agree_through_every_presets_start_and_stop(model, preset_table, name):
    """The preset's speed history at 1 kHz: within 1 deg through start and stop and 0.05 deg in steady gait.

    Where the offline planner looks ahead (a crossing of the walk -> run band faster than two
    strides, the 8 km/h presets) the two must differ: there the online legs are checked against
    the planner's angles at the online phase (only the phase differs in steady gait).
    """
    preset = next(p for p in presets() if p.name == name)
    profile, phases = preset.profile()
    options = preset.plan_options()
    table = preset_table(options)
    planned = tr.plan_trajectory(model, profile, 1000.0, duration_s=phases["duration_s"], **options)
    controller = GaitController(table=table)
    ticks = [controller.update(DT if k else 0.0, speed_mps=float(v)) for k, v in enumerate(planned.speed_mps)]
    rows, offline = _angles(ticks), planned.to_numpy()[:, 3:]
    time_s, steady = planned.time_s, phases["steady_s"]
    in_steady = (time_s > steady[0] + 2.0) & (time_s < steady[1])
    difference = np.abs(rows - offline).max(axis=1)
    if not table.plan.transition_mps or preset.speed_mps < table.plan.transition_mps[0]:
        assert difference[~in_steady].max() <= 1.0 and difference[in_steady].max() <= 0.05
    else:
        online_phase = np.array([t.phase for t in ticks])
        at_phase = tr.plan_angles(table.plan, online_phase[in_steady], planned.speed_mps[in_steady],
                                  shoulder_factor=options["shoulder_factor"], shoulder=options["shoulder"])
        same_phase = np.column_stack([at_phase[c] for c in tr.COLUMNS[3:]])
        assert np.abs(rows[in_steady] - same_phase).max() <= 0.05


@pytest.mark.parametrize("name", ["euroncap-cpfa", "fmvss127-crossing-left"])
def test_at_8_kmh_only_the_look_ahead_and_the_filter_separate_offline_and_online(model, preset_table, name,
                                                                                   monkeypatch):
    """The 8 km/h presets (0 -> 8 km/h within 1.5 m, ending inside the walk -> run band): 0.05 deg everywhere.

    With the planner's constant-speed run weight w(v) (its time window, which looks half a stride
    ahead, switched off) and the controller unfiltered (``speed_filter_hz=None``) the two agree
    through start, steady gait and stop: the table, the phase from distance and the stride rule are
    the planner's inside the band. What separates them by default is those two alone (measured:
    8.28 deg / 0.69 deg steady as they are; 2.73 / 0.185 with w(v) and the 5 Hz tracker, whose
    32 ms transient at each change of jerk the band's steep blend magnifies; 0.009 / 0.006 here). The controller
    reads the table at the tracked speed here (``band_slew=False``): its default slew through the band is causal,
    the planner's window is not (`gaitdata.controller.band`).
    """
    preset = next(p for p in presets() if p.name == name)
    profile, phases = preset.profile()
    options = preset.plan_options()
    table = preset_table(options)
    monkeypatch.setattr(tr.RunWeightSchedule, "run_weight_at", lambda self, time_s, speeds: None)
    planned = tr.plan_trajectory(model, profile, 1000.0, duration_s=phases["duration_s"], **options)
    assert table.plan.transition_mps[0] < preset.speed_mps < table.plan.transition_mps[1]
    controller = GaitController(table=table, speed_filter_hz=None, band_slew=False)
    ticks = [controller.update(DT if k else 0.0, speed_mps=float(v)) for k, v in enumerate(planned.speed_mps)]
    assert np.abs(_angles(ticks) - planned.to_numpy()[:, 3:]).max() <= 0.05
    assert np.abs(planned.phase - np.array([t.phase for t in ticks])).max() <= 2e-4      # cycles


def test_a_causal_band_window_plans_what_the_controller_does_through_the_band(model, preset_table):
    """CPFA planned with ``band_window="causal"``: the unfiltered controller fed its speeds within 0.05 deg throughout.

    0 -> 8 km/h within 1.5 m, ending inside the 1.80 m adult's band: with the default centred window the two differ
    by 12.9 deg (unfiltered; docs/driving.md); with the controller's own slew and stride rule offline, by 0.007 deg
    and 1e-4 cycles (the start detector's first ticks, as band-free presets). With the 5 Hz tracker only its
    transient stays (measured 0.26 deg, 0.11 in steady gait).
    """
    preset = next(p for p in presets() if p.name == "euroncap-cpfa")
    profile, phases = preset.profile()
    options = preset.plan_options()
    table = preset_table(options)
    planned = tr.plan_trajectory(model, profile, 1000.0, duration_s=phases["duration_s"], band_window="causal",
                                 **options)
    assert planned.plan["band_window"] == "causal"
    for filter_hz, bound_deg in ((None, 0.05), (5.0, 1.0)):
        controller = GaitController(table=table, speed_filter_hz=filter_hz)
        ticks = [controller.update(DT if k else 0.0, speed_mps=float(v)) for k, v in enumerate(planned.speed_mps)]
        assert np.abs(_angles(ticks) - planned.to_numpy()[:, 3:]).max() <= bound_deg, filter_hz
        if filter_hz is None:
            assert np.abs(planned.phase - np.array([t.phase for t in ticks])).max() <= 2e-4      # cycles


@pytest.mark.parametrize("speed", [0.8, KMH[5], KMH[8], 3.0])
def test_steady_gait_agrees_with_the_plan_within_0_05_deg(model, tables, speed):
    """At a constant speed (reset there) for 10 s: the controller within 0.05 deg of plan_trajectory."""
    planned = tr.plan_trajectory(model, speed, 1000.0, duration_s=10.0)
    controller = GaitController(table=tables["adult"])
    controller.reset(speed_mps=speed)
    rows = _angles(_feed(controller, speeds=np.full(planned.time_s.size - 1, speed)))
    assert np.abs(rows - planned.to_numpy()[1:, 3:]).max() <= 0.05


# -- issue 16 items 7 and 14 ----------------------------------------------------------------------------------------
def test_a_stop_faster_than_the_planner_allows_is_clamped(model, tables):
    """stop(stop_time_s=0.001) is clamped to the planner's shortest stop: its ticks are the planned stop's.

    (Main: the knee moved 5.97 deg in one 1 ms tick, 17x a walking tick.)
    """
    controller = GaitController(table=tables["adult"], speed_filter_hz=None)
    controller.reset(speed_mps=KMH[5])
    _feed(controller, speeds=np.full(1500, KMH[5]))
    phase = controller._last.phase
    used = controller.stop(stop_time_s=0.001)
    assert used == shortest_stop_s(KMH[5], 0.0) and used >= 0.2
    stopping = _angles([controller.update(DT) for _ in range(1500)])
    planned = tr.plan_trajectory(model, stop_profile(KMH[5], 0.0, used), 1000.0, start_phase=phase, duration_s=1.5)
    largest = np.abs(np.diff(planned.to_numpy()[:, 3:], axis=0)).max()
    assert np.abs(np.diff(stopping, axis=0)).max() <= 1.05 * largest and largest < 2.0
    assert controller.standing


def test_a_huge_start_phase_keeps_its_resolution(tables):
    """start_phase=1e17: the phase is whole cycles + a fraction, so the legs walk (main: frozen for good)."""
    controller = GaitController(table=tables["adult"], start_phase=1e17)
    assert controller.phase_cycles == 10 ** 17 and controller.phase_fraction == 0.0
    controller.reset(speed_mps=KMH[5])
    rows = _angles(_feed(controller, speeds=np.full(2000, KMH[5])))
    assert np.ptp(rows[:, 2]) > 40.0                                   # the knee swings
    assert controller.phase_cycles == 10 ** 17 + 2 and 0.0 <= controller.phase_fraction < 1.0


def test_one_huge_tick_is_a_fault_and_reset_walks_again(tables):
    """dt=1e15 is a fault (hold, flagged), not a phase that freezes the legs for good."""
    controller = GaitController(table=tables["adult"])
    controller.reset(speed_mps=KMH[5])
    assert controller.update(1e15, speed_mps=KMH[5]).fault
    controller.reset(speed_mps=KMH[5])
    rows = _angles(_feed(controller, speeds=np.full(2000, KMH[5])))
    assert np.ptp(rows[:, 2]) > 40.0 and not controller.fault


_FLOATS = st.one_of(st.floats(allow_nan=True, allow_infinity=True, width=64),
                    st.floats(min_value=-0.5, max_value=6.0), st.sampled_from([0.0, -0.0, 1e-300, 5e-324, 1e308]))
_DTS = st.one_of(st.sampled_from([0.001, 0.001, 0.001, 0.01, 0.0, -0.001, 1e15, math.nan, math.inf, 5e-324, 0.2]),
                 st.floats(min_value=1e-6, max_value=0.1))


@settings(max_examples=60, deadline=None)
@given(ticks=st.lists(st.tuples(_DTS, _FLOATS), min_size=1, max_size=300), distance=st.booleans(),
       limited=st.booleans(), emergency=st.sampled_from([None, "hold", "stand"]))
def test_any_input_gives_finite_setpoints_in_range(tables, ticks, distance, limited, emergency):
    """Random ticks (NaN, inf, huge, negative, denormal dt and values; speed or distance): every setpoint is
    finite and inside JOINT_RANGE_DEG, never an exception but for a non-number.
    """
    options = {"max_velocity_dps": 400.0, "max_accel_dps2": 8000.0} if limited else {}
    controller = GaitController(table=tables["adult"], **options)
    for k, (dt, value) in enumerate(ticks):
        if emergency and k == len(ticks) // 2:
            controller.emergency_stop(emergency)
        tick = controller.update(dt, distance_m=value) if distance else controller.update(dt, speed_mps=value)
        for joint, angle in zip(JOINTS, tick[3:9]):
            low, high = tr.JOINT_RANGE_DEG[joint.split("_")[0]]
            assert math.isfinite(angle) and low <= angle <= high
        assert math.isfinite(tick.phase) and math.isfinite(tick.speed_mps)
