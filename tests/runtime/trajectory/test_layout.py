"""The fused look-up tables of the per-sample kernels give the very numbers of the separate ones."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory.layout import FusedInterpolant, Interpolant, JointLayout, JointLookup, ShapeLayout, Workspace

RNG = np.random.default_rng(20)


def _interpolants(count: int, nodes: int, *, cubic: bool) -> list[Interpolant]:
    grid = np.cumsum(RNG.uniform(0.05, 0.2, nodes))
    return [Interpolant.of(RNG.normal(0.0, 30.0, (3, nodes)), grid if cubic else None) for _ in range(count)]


def _samples(interpolant: Interpolant, n: int = 5000) -> tuple[np.ndarray, np.ndarray]:
    flat = np.sort(RNG.integers(0, interpolant.low.size - 3, n))
    return flat, RNG.uniform(0.0, 1.0, n)


@pytest.mark.parametrize("cubic", [True, False], ids=["cubic", "linear"])
def test_one_fused_look_up_gives_each_interpolant_bit_for_bit(cubic):
    """`FusedInterpolant.at` is `Interpolant.at` of every part, to the last bit (the same operations in order)."""
    parts = _interpolants(5, 40, cubic=cubic)
    flat, weight = _samples(parts[0])
    fused = FusedInterpolant(parts).at(flat, weight, Workspace(), "values")
    separate = np.array([p.at(flat, weight, np.empty(flat.size), np.empty(flat.size)) for p in parts])
    assert fused.shape == (5, flat.size)
    np.testing.assert_array_equal(fused, separate)


def test_a_fused_table_refuses_linear_and_cubic_parts_together():
    """Linear and cubic interpolants have different terms: one table holds one kind."""
    with pytest.raises(ValueError, match="one kind"):
        FusedInterpolant(_interpolants(1, 20, cubic=True) + _interpolants(1, 20, cubic=False))


def _joint(count: int, nodes: int) -> tuple[JointLayout, np.ndarray]:
    grid = np.linspace(0.5, 4.0, nodes)
    pct = np.sort(RNG.uniform(0.0, 95.0, (count, 1)), axis=0) + np.linspace(0.0, 3.0, nodes)
    deg = RNG.normal(10.0, 20.0, (count, nodes))
    return JointLayout.of(pct, deg, "knee", grid), grid


def test_mixed_look_up_is_walking_plus_the_run_weight_times_the_difference():
    """Both gaits' geometry from one look-up, mixed as walk + w (run - walk), bit for bit."""
    (walk, _), (run, _) = _joint(4, 30), _joint(4, 30)
    work = Workspace()
    index = np.sort(RNG.integers(0, 28, 3000))
    weight, run_weight = RNG.uniform(0, 1, 3000), RNG.uniform(0, 1, 3000)
    mixed = JointLookup.mixed(walk, run).with_run_weight(run_weight)

    def separate(tables: JointLayout, parts, flat):
        return np.array([p.at(flat, weight, np.empty(flat.size), np.empty(flat.size)) for p in parts])

    def expected(parts_of, flat):
        w, r = separate(walk, parts_of(walk), flat), separate(run, parts_of(run), flat)
        return w + run_weight * (r - w)

    np.testing.assert_array_equal(mixed.bounds_at(index, weight, work),
                                  expected(lambda t: (t.first, *t.offsets), index))
    flat = index * 4 + RNG.integers(0, 4, index.size)
    np.testing.assert_array_equal(mixed.segment_at(flat, weight, work, "segment"),
                                  expected(lambda t: (t.level, t.rise), flat))
    alone = JointLookup.of(walk)
    np.testing.assert_array_equal(alone.segment_at(flat, weight, work, "segment"),
                                  separate(walk, (walk.level, walk.rise), flat))


@pytest.mark.parametrize("templates", [1, 3])
def test_fused_shape_rows_hold_each_pieces_coefficients_and_steps(templates):
    """Row r of `ShapeLayout.fused` is ``pieces[r]``; rows 4-7 ``steps[r]`` (0 after the last template)."""
    coefficients = RNG.normal(0.0, 1.0, (4, templates, 3, tr.shapes.SEGMENT_POINTS - 1))
    shapes = ShapeLayout.of(coefficients, rotation=1)
    assert shapes.fused.shape == (8 if templates > 1 else 4, templates * shapes.stride)
    for r in range(4):
        np.testing.assert_array_equal(shapes.fused[r], shapes.pieces[r])
        if templates > 1:
            steps = shapes.fused[4 + r]
            np.testing.assert_array_equal(steps[: (templates - 1) * shapes.stride], shapes.steps[r])
            assert not steps[(templates - 1) * shapes.stride:].any()


@pytest.mark.parametrize("population, speeds", [
    ("adult", (0.3, 0.9, 1.39, 2.0, 2.2, 3.0, 4.5)),   # standing blend, walking, the walk -> run band, running
    ("child", (0.2, 0.8, 1.5, 2.5)),
])
@pytest.mark.parametrize("shoulder", ["data", "paper"])
def test_the_varying_kernel_is_the_constant_kernel_at_every_held_speed(model, population, speeds, shoulder):
    """Per-sample interpolation in speed (the fused tables) against one periodic cubic per speed, within 1e-9 deg.

    The two kernels share no look-up: the constant one builds the cycle at the speed once.
    """
    plan = tr.plan_speed_grid(model, list(speeds), population=population)
    phase = np.linspace(0.0, 2.0, 801)
    for speed in speeds:
        held = tr.plan_angles(plan, phase, np.full(phase.size, speed), shoulder=shoulder)
        # one sample at another speed makes the chunk a varying one: every sample goes through the fused tables
        varying = tr.plan_angles(plan, np.append(phase, 0.3), np.append(np.full(phase.size, speed), speeds[0]),
                                 shoulder=shoulder)
        for name, values in held.items():
            np.testing.assert_allclose(varying[name][:-1], values, rtol=0, atol=1e-9, err_msg=f"{name} {speed}")


def test_the_old_names_still_import():
    """The old module `trajectory.tables` and names ``JointTables``, ``ShapeTables``, ``GaitTables`` are the new."""
    from gaitdata import trajectory
    from gaitdata.trajectory import layout, tables

    assert tables.JointTables is layout.JointLayout and tables.ShapeTables is layout.ShapeLayout
    assert tables.FusedInterpolant is layout.FusedInterpolant
    assert trajectory.GaitTables is trajectory.GaitPlan


def test_three_nodes_with_a_grid_make_a_cubic_interpolant_two_a_linear_one():
    """With y = v^2 at speeds 0, 1, 2 the cubic (3 nodes) keeps the nodes and bends between them; 2 nodes are linear."""
    grid = np.array([0.0, 1.0, 2.0])
    cubic = Interpolant.of(grid ** 2, grid)
    assert cubic.c2 is not None and cubic.c3 is not None
    flat, weight = np.array([0, 0, 1, 1]), np.array([0.0, 0.5, 0.0, 1.0])
    at = cubic.at(flat, weight, np.empty(4), np.empty(4))
    assert at[[0, 2, 3]] == pytest.approx([0.0, 1.0, 4.0]) and at[1] < 0.5 - 0.1   # below the chord: curved
    linear = Interpolant.of(grid[:2] ** 2, grid[:2])
    assert linear.c2 is None
    np.testing.assert_allclose(linear.at(np.array([0]), np.array([0.5]), np.empty(1), np.empty(1)), [0.5])
