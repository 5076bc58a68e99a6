"""The read speed through the walk -> run band (`gaitdata.controller.band`): bounded peaks, the old bits elsewhere."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitdata.controller import GaitController, build_table
from gaitdata.errors import InputValueError
from gaitdata.trajectory.scurves import motion_profile
from gaitdata.trajectory.shapes import blend_weight

DT = 0.001
KMH8 = 8 / 3.6
PHASES = (0.0, 0.25, 0.5, 0.75)
SHOULDERS, KNEES = [4, 5], [2, 3]
#: Bounds through the band, as multiples of the same run's steady-gait peak at 8 km/h (joint pair), the default adult,
#: the 1.154 m child and the 1.80 m adult (whose 8 km/h lies inside its band): measured with the slew up to 1.32
#: (velocity) and 4.9 (acceleration, the default adult's compact shoulder in the catch-up below the band); read at the
#: tracked speed (``band_slew=False``) 2.2-9.8 and 9.2-87 (the shoulder braking at up to 2,017 deg/s and
#: 2.4e5 deg/s^2). Before the style's even rate (`BAND_EDGE_SLOPE`), braking from inside the band was 1.84x.
VELOCITY_BOUND, ACCEL_BOUND = 1.5, 5.0


#: The tables of `tables`, by key: the session's fixtures (tests/runtime/conftest.py, `lookup_adult_180cm` here).
TABLE_FIXTURES = {("adult", "lookup"): "lookup_adult", ("child", "lookup"): "lookup_child",
                  ("adult", "compact"): "compact_adult", ("child", "compact"): "compact_child",
                  ("adult 1.80 m", "lookup"): "lookup_adult_180cm", ("adult 1.80 m", "compact"): "compact_adult_180cm"}


@pytest.fixture(scope="session")
def lookup_adult_180cm(table_once):
    """The lookup table of the 1.80 m adult (the presets' adult mannequin; the report's table of it too)."""
    return table_once(build_table, population="adult", height_cm=180.0)


@pytest.fixture
def tables(request):
    """``tables[population, kind]``: the session's table (`TABLE_FIXTURES`), set up when a test first reads it.

    Only what a test reads is built: the wheel's run on the oldest numpy runs one of these tests alone, and paid for
    all six tables (~4 CPU-s) where it reads one.
    """

    class Tables:
        def __getitem__(self, key):
            return request.getfixturevalue(TABLE_FIXTURES[key])

    return Tables()


def _braking() -> np.ndarray:
    """0.4 s steady at 8 km/h (a stride and more of the slowest body here), then braking at 4 m/s^2 to standing."""
    return np.concatenate([np.full(400, KMH8), np.maximum(0.0, KMH8 - 4.0 * DT * np.arange(1, 700))])


def _start() -> np.ndarray:
    """0 -> 8 km/h within 1.5 m (the protocols' far-side start), then 0.6 s steady."""
    profile, _ = motion_profile(KMH8, duration_s=3.0, start_distance_m=1.5, stand_before_s=0.1)
    return np.asarray(profile.speed_at(np.arange(1, 3001) * DT), dtype=float)


def _run(table, speeds, phase: float, **options) -> list:
    controller = GaitController(table=table, start_phase=phase, **options)
    if speeds[0] > 0.0:
        controller.reset(speed_mps=float(speeds[0]))
    return [controller.update(DT, speed_mps=float(v)) for v in speeds]


def _peak_ratios(ticks, steady: slice, moving: slice) -> np.ndarray:
    """(shoulder velocity, knee velocity, shoulder acceleration, knee acceleration): peak while moving / steady peak."""
    velocity = np.array([t.velocity_dps for t in ticks])
    accel = np.array([t.accel_dps2 for t in ticks])
    out = []
    for values in (velocity, accel):
        for pair in (SHOULDERS, KNEES):
            out.append(np.abs(values[moving, pair]).max() / np.abs(values[steady, pair]).max())
    return np.array(out)


@pytest.mark.parametrize("kind", ["lookup", "compact"])
@pytest.mark.parametrize("population", ["adult", "child", "adult 1.80 m"])
def test_braking_at_4_mps2_from_8_kmh_through_the_band_keeps_near_the_steady_gaits_peaks(tables, population, kind):
    """Every phase: joint velocity within 1.5x and acceleration within 5x of the steady gait's, then standing.

    Read at the tracked speed (the controller before the slew) the same braking is 2.2-9.8x and 9.2-73x: the
    test's bounds fail on it (checked here at one phase). The 1.80 m adult brakes from inside its band: its shoulder
    was 1.84x with a uniform read-speed rate through the band, 1.32x with the style's even rate.
    """
    table, speeds = tables[population, kind], _braking()
    steady, moving = slice(100, 400), slice(400, None)
    for phase in PHASES:
        ticks = _run(table, speeds, phase)
        ratios = _peak_ratios(ticks, steady, moving)
        assert (ratios[:2] <= VELOCITY_BOUND).all() and (ratios[2:] <= ACCEL_BOUND).all(), (phase, ratios)
        assert ticks[-1].standing
    old = _peak_ratios(_run(table, speeds, 0.0, band_slew=False), steady, moving)
    assert old[0] > 2.0 * VELOCITY_BOUND and old[2] > 2.0 * ACCEL_BOUND


def test_the_style_crosses_the_band_at_an_even_rate(tables):
    """Braking at 4 m/s^2 from 8 km/h: the run weight at the read speed falls at a peak rate <= 1.75x its mean.

    The read speed's rate is divided by the weight's slope (`BAND_EDGE_SLOPE`, `gaitdata.controller.band`); at a
    uniform read-speed rate the weight fell 1.9-2.6x faster at the band's middle than on average (the default adult,
    the 1.154 m child, the 1.80 m adult; measured 1.43-1.60 now).
    """
    for key in (("adult", "lookup"), ("child", "lookup"), ("adult 1.80 m", "compact")):
        table = tables[key]
        low, high = table.info["transition_band_mps"]
        read = np.array([t.speed_mps for t in _run(table, _braking(), 0.0)])
        falling = -np.diff(blend_weight((read - low) / (high - low))) / DT
        crossing = falling > 1e-3
        assert crossing.sum() > 100 and falling.max() <= 1.75 * falling[crossing].mean(), key


def test_a_start_to_8_kmh_through_the_band_keeps_near_the_steady_gaits_peaks(tables):
    """0 -> 8 km/h within 1.5 m: the default adult (crossing its band at the end) and the 1.80 m adult within 1.5x / 5x.

    The 1.80 m adult's start ends inside its band. Measured: the shoulder 1.20x and 1.35x of steady (the 1.80 m
    adult's 1.47x with the lag's faster decay of before).
    """
    speeds = _start()
    steady, moving = slice(2400, 3000), slice(100, 2400)
    for population in ("adult", "adult 1.80 m"):
        table = tables[population, "lookup"]
        for phase in (0.0, 0.5):
            ratios = _peak_ratios(_run(table, speeds, phase), steady, moving)
            assert (ratios[:2] <= VELOCITY_BOUND).all() and (ratios[2:] <= ACCEL_BOUND).all(), (phase, ratios)
        old = _peak_ratios(_run(table, speeds, 0.0, band_slew=False), steady, moving)
        assert old[0] > VELOCITY_BOUND


@pytest.mark.parametrize("population", ["adult", "child"])
def test_through_the_band_the_legs_keep_the_carriers_distance_and_the_setpoints_are_continuous(tables, population):
    """Braking and a start: legs' distance = carrier's within 0.05 m; no setpoint steps (a tick's change bounded)."""
    table = tables[population, "compact"]
    for speeds in (_braking(), _start()):
        controller = GaitController(table=table)
        if speeds[0] > 0.0:
            controller.reset(speed_mps=float(speeds[0]))
        ticks, gaps = [], []
        for v in speeds:
            ticks.append(controller.update(DT, speed_mps=float(v)))
            gaps.append(controller.carrier_distance_m - controller.legs_distance_m)
        assert np.abs(gaps).max() <= 0.05
        angles = np.array([t.angles_deg for t in ticks])
        velocity = np.array([t.velocity_dps for t in ticks])
        steps = np.abs(np.diff(angles, axis=0)) / DT
        assert (steps <= 1.5 * np.abs(velocity).max()).all()           # a step would be far above every velocity
        read = np.array([t.speed_mps for t in ticks])
        assert np.abs(np.diff(read)).max() <= 20.0 * DT                 # the read speed: no jump either


@pytest.mark.parametrize("decel", [2.0, 8.0])
def test_after_braking_through_the_band_the_legs_stand_within_0_1_s_of_the_carrier(tables, decel):
    """The stop guarantee holds through the band: every joint within 0.5 deg of standing, slower than 5 deg/s."""
    table = tables["child", "lookup"]
    braking = np.maximum(0.0, KMH8 - decel * DT * np.arange(1, int(KMH8 / decel / DT) + 300))
    stopped = int(np.argmax(braking == 0.0))
    ticks = _run(table, np.concatenate([[KMH8], braking]), 0.3)[1:]
    angles = np.array([t.angles_deg for t in ticks])
    velocity = np.abs(np.diff(angles, axis=0)) / DT
    pose = np.array(ticks[-1].angles_deg)
    unsettled = np.nonzero((np.abs(angles[1:] - pose).max(axis=1) > 0.5) | (velocity.max(axis=1) > 5.0))[0]
    assert ticks[-1].standing and (unsettled.max() + 2 - stopped) * DT <= 0.1


def _band_free_histories() -> list:
    """Histories whose shape speed keeps `BAND_APPROACH_MPS` from the band or nears it slowly: 5 km/h and below."""
    rng = np.random.default_rng(3)
    profile, _ = motion_profile(5 / 3.6, duration_s=4.0, start_distance_m=1.0, stand_before_s=0.1)
    walk = np.asarray(profile.speed_at(np.arange(1, 2201) * DT), dtype=float)       # at 5 km/h from 1.5 s on
    braking = np.concatenate([walk[:1800], np.maximum(0.0, walk[1799] - 4.0 * DT * np.arange(1, 400))])
    # (an unfiltered noisy speed moves at ~50 m/s^2 a tick: within BAND_APPROACH_MPS of the band, 1.02 m/s for the
    # child, its rate is capped; at 0.8 m/s with sigma 0.03 it stays below)
    return [("start, steady, braking", {}, braking),
            ("speed noise 0.03 m/s at 0.8 m/s, unfiltered", {"speed_filter_hz": None},
             0.8 + rng.normal(0.0, 0.03, 1500)),
            ("motor limits 300 deg/s, 4000 deg/s^2", {"max_velocity_dps": 300.0, "max_accel_dps2": 4000.0}, walk)]


@pytest.mark.parametrize("kind", ["lookup", "compact"])
@pytest.mark.parametrize("population", ["adult", "child"])
def test_histories_that_never_come_near_the_band_give_the_old_setpoints_bit_for_bit(tables, population, kind):
    """With and without the slew, every field of every tick identical (and a stop, a resume, an emergency stop)."""
    table = tables[population, kind]
    for name, options, speeds in _band_free_histories():
        runs = [_run(table, speeds, 0.1, band_slew=slew, **options) for slew in (True, False)]
        assert runs[0] == runs[1], name
    runs = []
    for slew in (True, False):
        controller = GaitController(table=table, band_slew=slew)
        ticks = [controller.update(DT, speed_mps=min(1.2, 0.002 * k)) for k in range(1, 1000)]
        controller.stop()
        ticks += [controller.update(DT, speed_mps=1.2) for _ in range(300)]
        controller.resume()
        ticks += [controller.update(DT, speed_mps=1.2) for _ in range(1000)]
        controller.emergency_stop("stand")
        ticks += [controller.update(DT) for _ in range(350)]
        runs.append(ticks)
    assert runs[0] == runs[1]


def test_the_option_is_checked_and_said(tables):
    """``band_slew`` True by default, False on request; anything else one error naming it; a table without a band."""
    table = tables["adult", "lookup"]
    assert GaitController(table=table).band_slew and not GaitController(table=table, band_slew=False).band_slew
    with pytest.raises(InputValueError, match=r"^band_slew must be True or False, not 'yes'$"):
        GaitController(table=table, band_slew="yes")
    walk_only = dataclasses.replace(table, info={**table.info, "transition_band_mps": None})
    assert not GaitController(table=walk_only).band_slew
