"""The compact table: within 0.1 deg of the planner everywhere, read alike by its reader, driving GaitController."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import GaitController, build_compact_table
from gaitdata.controller.compact import ENVELOPE_STEP_DEG, compact_error_deg
from gaitdata.errors import InputValueError
from gaitdata.trajectory import plan_angles
from gaitdata.trajectory.output import JOINTS

#: The issue's budget: the compact table's largest error against the planner, deg.
BUDGET_DEG = 0.1


def _random_error(table, rng, count=6000) -> tuple[float, dict]:
    """Largest error (deg) against the planner at random speeds and phases, and how many fell in each regime."""
    plan = table.plan
    lo, hi = plan.transition_mps
    speeds = np.concatenate([rng.uniform(0.0, table.top_speed_mps, count), rng.uniform(lo, hi, count // 4),
                             rng.uniform(0.0, plan.lowest_speed_mps, count // 4)])
    phases = rng.uniform(-2.0, 3.0, speeds.size)
    exact = plan_angles(plan, phases, speeds)
    reader = table.reader()
    mine = np.array([reader.angles(v, p) for v, p in zip(speeds.tolist(), phases.tolist())])
    error = max(float(np.abs(mine[:, k] - exact[f"{j}_deg"]).max()) for k, j in enumerate(JOINTS))
    regimes = {"standing blend": int((speeds < plan.lowest_speed_mps).sum()),
               "walk": int(((speeds >= plan.lowest_speed_mps) & (speeds < lo)).sum()),
               "walk/run blend": int(((speeds >= lo) & (speeds <= hi)).sum()), "run": int((speeds > hi).sum())}
    return error, regimes


@pytest.mark.parametrize("which", ["compact_adult", "compact_child"])
def test_default_compact_table_is_within_a_tenth_of_a_degree_of_the_planner(which, request):
    """Default adult and child: the dense measurement and an independent random check are both <= 0.1 deg."""
    table = request.getfixturevalue(which)
    assert table.info["max_error_deg"] <= BUDGET_DEG
    error, regimes = _random_error(table, np.random.default_rng(11))
    assert error <= BUDGET_DEG, error
    assert min(regimes.values()) > 500, regimes     # every regime was sampled: standing blend, walk, band, run


@pytest.mark.parametrize("population, height_cm", [("adult", 180.0), ("child", 115.4)])
def test_compact_table_at_the_mannequin_heights(request, population, height_cm):
    """The 1.80 m adult and 1.154 m child mannequins: within 0.1 deg, and about 10 KB of data.

    The tables are the session's (tests/runtime/conftest.py: ``build_compact_table(model, population=...,
    height_cm=...)``, which the C tests compile too), not built again here.
    """
    table = request.getfixturevalue(f"compact_{population}_{height_cm:.0f}cm")
    assert (table.info["population"], table.info["height_cm"]) == (population, height_cm)
    assert table.info["max_error_deg"] <= BUDGET_DEG
    assert table.data_bytes <= 14_000
    error, _ = _random_error(table, np.random.default_rng(3), count=2000)
    assert error <= BUDGET_DEG


def test_too_few_harmonics_miss_the_budget(model, compact_adult):
    """The measurement can fail: the knee with 6 harmonics is far from the planner."""
    table = build_compact_table(model, population="adult", harmonics={"hip": 12, "knee": 6, "shoulder": 12},
                                tolerance_deg=5.0)
    # the build's own dense measurement (info["max_error_deg"] is `compact_error_deg(table)`, 2.8 CPU-s to repeat);
    # the function itself, called coarsely (64 phases, the mid-points, 50 even speeds), finds the miss too
    assert table.info["max_error_deg"] > 0.3 > compact_adult.info["max_error_deg"]
    assert compact_error_deg(table, phase_points=64, inside=1, even_speeds=50) > 0.3


def test_reader_equals_the_vectorised_evaluation_and_stands_exactly(compact_adult):
    """The per-tick reader and the array evaluation agree; speed 0 is exactly the standing pose."""
    table = compact_adult
    reader = table.reader()
    rng = np.random.default_rng(2)
    speeds, phases = rng.uniform(0.0, table.top_speed_mps, 300), rng.uniform(0.0, 1.0, 300)
    grid = table.evaluate(speeds, phases)
    for n, (v, p) in enumerate(zip(speeds.tolist(), phases.tolist())):
        values = reader.angles(v, p)
        assert values == pytest.approx([grid[f"{j}_deg"][n, n] for j in JOINTS], abs=1e-9)
    for phase in np.linspace(0.0, 1.0, 17).tolist():
        assert reader.angles(0.0, phase) == [0.0] * 6
    assert reader.stride_frequency_hz(0.0) == 0.0
    assert reader.top_speed_mps == table.top_speed_mps


def test_stride_frequency_and_length_follow_the_planner(compact_adult, compact_child):
    """Stride frequency within 1e-4 (relative) of the planner's; length = v / f, its v_lo value below v_lo."""
    for table in (compact_adult, compact_child):
        plan, reader = table.plan, table.reader()
        speeds = np.linspace(0.0, table.top_speed_mps, 3001)
        exact = np.interp(speeds, plan.grid_mps, plan.stride_frequency_hz)
        mine = np.array([reader.stride_frequency_hz(v) for v in speeds.tolist()])
        assert np.abs(mine - exact).max() <= 1e-4 * exact.max()
        lowest = table.lowest_speed_mps
        rest = reader.stride_length_m(0.0)
        assert rest == pytest.approx(lowest / reader.stride_frequency_hz(lowest), rel=1e-12)
        assert reader.stride_length_m(0.5 * lowest) == rest
        assert reader.stride_length_m(1.39) == pytest.approx(1.39 / reader.stride_frequency_hz(1.39), rel=1e-12)


def test_envelope_holds_every_curve(compact_adult):
    """At every speed the table's angles over a cycle lie inside its envelope there."""
    table = compact_adult
    reader = table.reader()
    speeds = np.linspace(0.0, table.top_speed_mps, 701)
    phases = np.arange(720) / 720
    grid = table.evaluate(speeds, phases)
    for n, v in enumerate(speeds.tolist()):
        low, high = reader.envelope_deg(v)
        for k, joint in enumerate(JOINTS):
            curve = grid[f"{joint}_deg"][n]
            assert low[k] <= curve.min() and curve.max() <= high[k], (v, joint)
    low, high = reader.envelope_deg(1.39)
    assert high[3] - low[3] > 40.0      # a real envelope, not -inf .. inf


def test_envelope_is_stored_as_16_bit_counts_of_its_step(compact_adult):
    """The envelope is whole 1/128 deg (int16 counts, 2 B each in data_bytes), outside the curves and close to them."""
    table = compact_adult
    low_codes, high_codes = table.envelope_codes()
    assert low_codes.dtype == np.int16 and high_codes.dtype == np.int16
    assert np.array_equal(low_codes * ENVELOPE_STEP_DEG, table.envelope_low_deg)
    assert np.array_equal(high_codes * ENVELOPE_STEP_DEG, table.envelope_high_deg)
    assert (high_codes > low_codes).all()
    floats = (table.speeds_mps.size + table.stride_frequency_hz.size + sum(v.size for v in table.scales.values()) + 1)
    codes = sum(v.size for v in table.codes.values()) + 2 * low_codes.size
    assert table.data_bytes == 2 * codes + 4 * floats + len(table.break_nodes)
    # rounded outward by less than a step from the bound `_envelope` describes: the extreme of 17 speeds x 512
    # phases per interval, widened by the largest change between neighbouring samples
    nodes = table.speeds_mps
    speeds = (nodes[:-1, None] + np.linspace(0.0, 1.0, 17) * np.diff(nodes)[:, None]).ravel()
    grid = table.evaluate(speeds, np.arange(512) / 512)["knee_right_deg"].reshape(nodes.size - 1, 17, 512)
    widen = np.maximum(np.abs(np.diff(grid, axis=2, append=grid[..., :1])).max(axis=(1, 2)),
                       np.abs(np.diff(grid, axis=1)).max(axis=(1, 2)))
    low, high = grid.min(axis=(1, 2)) - widen, grid.max(axis=(1, 2)) + widen
    assert (0.0 <= low - table.envelope_low_deg[:, 1]).all()
    assert (low - table.envelope_low_deg[:, 1] < ENVELOPE_STEP_DEG).all()
    assert (0.0 <= table.envelope_high_deg[:, 1] - high).all()
    assert (table.envelope_high_deg[:, 1] - high < ENVELOPE_STEP_DEG).all()


def test_gait_controller_runs_on_the_compact_table(compact_adult, lookup_adult):
    """GaitController(table=compact) gives the table's angles at its phase, close to the accurate table's run.

    The carrier speeds up at 2 m/s^2 to 5 km/h (a jump from standing to 1.39 m/s is a fault: both
    controllers held the standing pose the whole run, and the comparison compared standing poses).
    """
    compact = GaitController(table=compact_adult, speed_filter_hz=None)
    accurate = GaitController(table=lookup_adult, speed_filter_hz=None)     # the session's build_table(model)
    reader = compact_adult.reader()
    worst = 0.0
    for n in range(1, 3001):     # 3 s at 1 kHz, 5 km/h after 0.7 s
        speed = min(1.39, 0.002 * n)
        a = compact.update(0.001, speed_mps=speed)
        b = accurate.update(0.001, speed_mps=speed)
        worst = max(worst, max(abs(x - y) for x, y in zip(a[3:9], b[3:9])))
    assert a.speed_mps == b.speed_mps == 1.39 and a.phase > 2.0 and not (a.emergency or b.emergency)
    assert list(a[3:9]) == pytest.approx(reader.angles(a.speed_mps, a.phase), abs=1e-9)
    assert abs(a.phase - b.phase) < 1e-4
    assert worst <= BUDGET_DEG


def test_compact_table_refuses_bad_options(model):
    """Harmonics and tolerances are checked first, with one line naming the value."""
    with pytest.raises(InputValueError, match="harmonics of knee 0"):
        build_compact_table(model, harmonics={"hip": 12, "knee": 0, "shoulder": 12})
    with pytest.raises(InputValueError, match="harmonics must give each of hip, knee, shoulder"):
        build_compact_table(model, harmonics={"hip": 12})
    with pytest.raises(InputValueError, match="tolerance"):
        build_compact_table(model, tolerance_deg=-1.0)
