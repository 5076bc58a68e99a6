"""`GaitController.resume` after `stop`, the carrier going on: the gait eased back in as a start eases it in.

The rule is `gaitdata.controller.resume`'s. The reference of "a start" is the controller's own start
from standing with the carrier reaching the speed within 1 m (5 km/h) or 1.5 m (8 km/h), the
profiles of `test_controller_track.py`, and a stride of steady gait after it, from four start phases;
the resumes are at four phases too. Peaks are of the setpoints' own tick-to-tick steps, per joint
pair (hip, knee, shoulder), at 1 kHz. (Main: the shape speed jumped to the carrier's in one tick,
61,000-99,000 deg/s.)
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import RESUME_ACCEL_MPS2, GaitController
from gaitdata.controller.resume import inverse_smoothstep, smoothstep
from gaitdata.trajectory.profiles import MAX_ACCEL_MPS2
from gaitdata.trajectory.scurves import motion_profile

DT = 0.001
KMH = {5: 5 / 3.6, 8: 8 / 3.6}
START_M = {5: 1.0, 8: 1.5}
PHASES = (0.0, 0.25, 0.5, 0.75)
CASES = [(population, kmh) for population in ("adult", "child") for kmh in (5, 8)]


@pytest.fixture(scope="module")
def tables(lookup_adult, lookup_child):
    return {"adult": lookup_adult, "child": lookup_child}


def _pair_peaks(angles: np.ndarray) -> np.ndarray:
    """Largest |step| / dt of the hip, knee and shoulder pairs, deg/s."""
    return (np.abs(np.diff(angles, axis=0)).max(axis=0) / DT).reshape(3, 2).max(axis=1)


def _record(controller, speed: float, count: int, rows: list) -> None:
    for _ in range(count):
        s = controller.update(DT, speed_mps=speed)
        rows.append((*s[3:9], s.speed_mps, s.phase, controller.legs_distance_m, controller.carrier_distance_m,
                     *s.velocity_dps))


def _start_peaks(table, kmh: int) -> np.ndarray:
    """A start from standing to the speed (within START_M) and a stride of steady gait: the pairs' peaks, deg/s."""
    speed = KMH[kmh]
    stride_s = 1.0 / GaitController(table=table).stride_frequency_hz(speed)
    profile, phases = motion_profile(speed, duration_s=8.0, start_distance_m=START_M[kmh], stand_before_s=0.05)
    times = np.arange(1, int((phases["steady_s"][0] + stride_s + 0.05) / DT)) * DT
    peaks = []
    for phase in PHASES:
        controller = GaitController(table=table, start_phase=phase)
        peaks.append(_pair_peaks(np.array([controller.update(DT, speed_mps=float(v))[3:9]
                                           for v in profile.speed_at(times)])))
    return np.max(peaks, axis=0)


def _resumed_after_standing(table, speed: float) -> GaitController:
    """A controller stopped to standing with the carrier at ``speed`` (m/s) going on, then resumed."""
    controller = GaitController(table=table)
    controller.reset(speed_mps=speed)
    controller.stop(stop_time_s=0.3)
    while not controller.standing:
        controller.update(DT, speed_mps=speed)
    controller.resume()
    return controller


def _resume(table, kmh: int, phase: float, *, during_stop_s: float | None = None,
            band_slew: bool = True) -> tuple[np.ndarray, int]:
    """A carrier steady at the speed, stop(), resume() once standing (or ``during_stop_s`` into the stop).

    Returns every tick's row (angles, shape speed, phase, legs' and carrier's distance, feed-forward
    velocities) and the index of the first tick after the resume.
    """
    speed = KMH[kmh]
    controller = GaitController(table=table, start_phase=phase, band_slew=band_slew)
    controller.reset(speed_mps=speed)
    rows: list = []
    _record(controller, speed, 50, rows)
    if during_stop_s is None:
        controller.stop(stop_time_s=0.3)          # clamped to the shortest stop
        while not controller.standing:
            _record(controller, speed, 1, rows)
        _record(controller, speed, 20, rows)
    else:
        controller.stop()
        _record(controller, speed, int(round(during_stop_s / DT)), rows)
    resumed = len(rows)
    controller.resume()
    _record(controller, speed, int(speed / RESUME_ACCEL_MPS2 / DT) + 100, rows)
    return np.array(rows), resumed


@pytest.fixture(scope="module")
def runs(tables):
    """``runs(population, kmh)``: the start's peaks, the resumes after the stop and during it (each run once)."""
    kept = {}

    def run(population: str, kmh: int):
        if (population, kmh) not in kept:
            table = tables[population]
            kept[population, kmh] = (_start_peaks(table, kmh), [_resume(table, kmh, p) for p in PHASES],
                                     [_resume(table, kmh, p, during_stop_s=d) for p, d in ((0.0, 0.05), (0.5, 0.15))])
        return kept[population, kmh]
    return run


@pytest.fixture(scope="module")
def rule_runs(tables, runs):
    """``rule_runs(population, kmh)``: as `runs`, the table read at the shape speed (``band_slew=False``).

    The resume's own rule (its shape speed, the legs' gain, its slope's fade): at 8 km/h the easing crosses the
    walk -> run band, where the read speed slews (`gaitdata.controller.band`, tests/runtime/controller/test_band.py);
    at 5 km/h the band is far and the runs are `runs`' bit for bit (benchmarks/band_digests.py).
    """
    kept = {}

    def run(population: str, kmh: int):
        if kmh == 5:
            return runs(population, kmh)
        if (population, kmh) not in kept:
            table = tables[population]
            kept[population, kmh] = (None, [_resume(table, kmh, p, band_slew=False) for p in PHASES],
                                     [_resume(table, kmh, p, during_stop_s=d, band_slew=False)
                                      for p, d in ((0.0, 0.05), (0.5, 0.15))])
        return kept[population, kmh]
    return run


@pytest.mark.parametrize("population, kmh", CASES)
def test_a_resume_after_the_stop_moves_the_joints_no_faster_than_a_start(runs, population, kmh):
    """Stood after stop(), the carrier at 5 or 8 km/h: resume()'s peak joint velocities within a start's (+1 %)."""
    start, after_stop, _ = runs(population, kmh)
    for rows, resumed in after_stop:
        peaks = _pair_peaks(rows[resumed - 1:, :6])
        assert (peaks <= 1.01 * start).all(), (peaks, start)


@pytest.mark.parametrize("population, kmh", CASES)
def test_a_resume_during_the_stop_is_continuous(runs, rule_runs, population, kmh):
    """resume() 0.05 / 0.15 s into a stop: the shape speed moves <= MAX_ACCEL_MPS2 dt a tick, joints within a start's.

    The feed-forward velocity changes across the resume by at most 1.5x its largest tick-to-tick
    change before it (steady gait and stop): the slope of the shape speed is continuous too. (Without
    the slope's fade, `SLOPE_FADE_S`, it stepped by up to 201 deg/s, 11x, in the resume's tick.) The rule's
    runs (`rule_runs`); the peaks against a start's with the band's slew as well (within 1.05x: at 8 km/h the stop
    and the easing cross the walk -> run band, where the adult's shoulder peaks at 1.03x a start's; without the slew
    both were 2-3x higher, the start's 471-615 deg/s).
    """
    start, _, slewed = runs(population, kmh)
    for rows, resumed in slewed:
        assert (_pair_peaks(rows[resumed - 1:, :6]) <= (1.01 if kmh == 5 else 1.05) * start).all()
    _, _, during = rule_runs(population, kmh)
    for rows, resumed in during:
        shape = rows[:, 6]
        assert shape[resumed - 1] > 0.5 * KMH[kmh]               # the stop was under way
        assert np.abs(np.diff(shape)).max() <= MAX_ACCEL_MPS2 * DT
        velocity_steps = np.abs(np.diff(rows[:, 10:16], axis=0)).max(axis=1)
        assert velocity_steps[resumed - 2:resumed + 3].max() <= 1.5 * velocity_steps[:resumed - 2].max()


@pytest.mark.parametrize("population, kmh", CASES)
def test_the_legs_walk_at_the_shape_speed_while_it_eases_then_follow_the_carrier(rule_runs, population, kmh):
    """While easing, the legs' distance gains the shape speed's trapezoid; after it, the carrier's (gap within 1 mm)."""
    speed = KMH[kmh]
    _, after_stop, during = rule_runs(population, kmh)
    for rows, resumed in after_stop + during:
        shape, legs, carrier = rows[:, 6], rows[:, 8], rows[:, 9]
        eased = resumed + np.flatnonzero(shape[resumed:] < speed - 1e-9)
        assert eased.size > 0.9 * (speed - shape[resumed - 1]) / RESUME_ACCEL_MPS2 / DT
        gains = legs[eased] - legs[eased - 1]
        np.testing.assert_allclose(gains, 0.5 * (shape[eased] + shape[eased - 1]) * DT, rtol=0, atol=1e-12)
        after = slice(eased[-1] + 2, None)
        gap = carrier[after] - legs[after]
        assert len(gap) >= 90 and np.ptp(gap) <= 1e-3


@pytest.mark.parametrize("population, kmh", CASES)
def test_a_resume_from_standing_is_a_whole_start(rule_runs, population, kmh):
    """Stood, the carrier steady: the shape speed is v smoothstep(t A / v), reaching v after v / A (A: RESUME_ACCEL)."""
    speed = KMH[kmh]
    _, after_stop, _ = rule_runs(population, kmh)
    rows, resumed = after_stop[0]
    assert rows[resumed - 1, 6] == 0.0 and (rows[resumed - 1, :6] == 0.0).all()     # standing
    t = np.arange(1, len(rows) - resumed + 1) * DT
    expected = speed * np.array([smoothstep(x) for x in t * RESUME_ACCEL_MPS2 / speed])
    np.testing.assert_allclose(rows[resumed:, 6], expected, rtol=0, atol=1e-9)
    reached = resumed + int(np.argmax(rows[resumed:, 6] >= speed - 1e-12))
    assert (reached - resumed + 1) * DT == pytest.approx(speed / RESUME_ACCEL_MPS2, abs=1.5 * DT)


def test_inverse_smoothstep_inverts_smoothstep():
    """inverse_smoothstep(smoothstep(x)) == x on [0, 1] within 1e-12."""
    x = np.linspace(0.0, 1.0, 1001)
    back = np.array([inverse_smoothstep(smoothstep(v)) for v in x])
    assert np.abs(back - x).max() <= 1e-12


def test_resume_without_a_stop_changes_nothing(tables):
    """resume() when no stop is in force: every tick's setpoints as without it."""
    table = tables["adult"]
    plain, resumed = GaitController(table=table), GaitController(table=table)
    speeds = np.minimum(np.arange(1, 1501) * DT * 1.5, 1.4)
    for k, v in enumerate(speeds):
        if k % 100 == 0:
            resumed.resume()
        assert resumed.update(DT, speed_mps=float(v)) == plain.update(DT, speed_mps=float(v))


def test_the_carrier_stopping_during_a_resume_stands_the_legs(tables):
    """The carrier brakes to 0 during the easing: the legs stand within 0.1 s of it and stay standing."""
    controller = _resumed_after_standing(tables["child"], 1.4)
    for _ in range(500):
        controller.update(DT, speed_mps=1.4)
    assert 0.0 < controller.update(DT, speed_mps=1.4).speed_mps < 1.4        # still easing
    speeds = np.maximum(0.0, 1.4 - 4.0 * DT * np.arange(1, 1000))
    ticks = [controller.update(DT, speed_mps=float(v)) for v in speeds]
    stopped = int(np.argmax(speeds == 0.0))
    standing = next(k for k, t in enumerate(ticks) if t.standing)
    assert (standing - stopped) * DT <= 0.1 and all(t.standing for t in ticks[standing:])


def test_stop_during_a_resume_starts_from_the_eased_speed(tables):
    """stop() during the easing: the shape speed goes on from where it was (no step) and the legs stand."""
    controller = _resumed_after_standing(tables["adult"], 2.0)
    shapes = [controller.update(DT, speed_mps=2.0).speed_mps for _ in range(800)]
    controller.stop()
    ticks = [controller.update(DT, speed_mps=2.0) for _ in range(3000)]
    shapes += [t.speed_mps for t in ticks]
    assert 0.3 < shapes[799] < 1.9 and np.abs(np.diff(shapes)).max() <= MAX_ACCEL_MPS2 * DT
    assert ticks[-1].standing and ticks[-1][3:9] == (0.0,) * 6


def test_a_resume_with_the_carrier_below_the_stop_profile_follows_it_at_once(tables):
    """A long stop, the carrier braking below its profile: after resume() the shape speed is the carrier's at once.

    (The easing ends on its first tick: the stop did not hold the shape speed back.) A twin that never
    stopped, given the same speeds, has the same shape speed on every tick after the resume.
    """
    stopped, twin = GaitController(table=tables["adult"]), GaitController(table=tables["adult"])
    for controller in (stopped, twin):
        controller.reset(speed_mps=1.4)
    stopped.stop(stop_time_s=5.0)
    speeds = np.maximum(0.6, 1.4 - 4.0 * DT * np.arange(1, 400))
    for v in speeds:
        held, free = stopped.update(DT, speed_mps=float(v)), twin.update(DT, speed_mps=float(v))
    assert held.stopping and held.speed_mps == free.speed_mps == pytest.approx(0.6, abs=0.02)
    stopped.resume()
    for _ in range(50):
        after, free = stopped.update(DT, speed_mps=0.6), twin.update(DT, speed_mps=0.6)
        assert not after.stopping and after.speed_mps == free.speed_mps
