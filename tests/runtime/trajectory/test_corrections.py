"""The curvature corrections computed block by block give the very numbers of the whole table at once."""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory.corrections import (
    BLOCK_NODES,
    ChainSteps,
    CorrectionBlocks,
    add_corrections,
    correction_amplitudes,
)
from gaitdata.trajectory.kernels import PlanEvaluator
from gaitdata.trajectory.layout import Interpolant, Workspace
from gaitdata.trajectory.shapes import chain_pieces, correction_basis, cubic_in_place, curvature_corrections

RNG = np.random.default_rng(21)


@pytest.fixture(scope="module")
def plan(model):
    """A walk -> run plan over 0-4.5 m/s: a grid of several blocks, both gaits and the band."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return tr.plan_speed_grid(model, [0.0, 4.5], intervals=[(0.0, 4.5)])


def _whole_table(plan, joint: str, gait):
    """(A0, A1) `Interpolant` of every node at once: how the evaluator built them before the blocks."""
    weights = {gait: 1.0} if gait is not None else {
        g: (plan.run_weight if g == "run" else 1.0 - plan.run_weight) for g in plan.gaits}
    pct = plan.pct[joint] if gait is None else plan.gait_pct[gait][joint]
    deg = plan.raw_deg[joint] if gait is None else plan.gait_deg[gait][joint]
    bounds = np.concatenate([np.zeros((1, pct.shape[1])), (pct[1:] - pct[0]) % 100.0,
                             np.full((1, pct.shape[1]), 100.0)]) * 0.01
    widths, rises = np.diff(bounds, axis=0).T, (np.roll(deg, -1, axis=0) - deg).T
    pieces = 0.0
    for g, weight in weights.items():
        tables = plan.gaits[g]
        w = weight if np.ndim(weight) == 0 else np.asarray(weight)[None, :, None, None]
        pieces = pieces + w * chain_pieces(tables.chain, joint, tables.coordinate, tables.rotation[joint])
    a0, a1 = curvature_corrections(pieces, widths, rises)
    return tuple(Interpolant.of(a.T, plan.grid_mps, plan.break_nodes) for a in (a0, a1))


@pytest.mark.parametrize("gait", [None, "walk", "run"])
@pytest.mark.parametrize("joint", ["hip", "knee"])
def test_blocks_in_any_order_equal_the_whole_table_bit_for_bit(plan, joint, gait):
    """Every coefficient of every node, whichever block is reached first, is the whole table's."""
    assert plan.grid_mps.size > 3 * BLOCK_NODES   # several blocks, with neighbours on both sides
    blocks = CorrectionBlocks(plan, joint, gait)
    last = plan.grid_mps.size - 2
    for index in (last, BLOCK_NODES + 7, np.arange(0, last + 1)):   # the end, one inside, then all
        fused = blocks.covering(index)
    assert blocks.done.all()
    whole = _whole_table(plan, joint, gait)
    for value, interpolant in enumerate(whole):
        for term, name in enumerate(("low", "c1", "c2", "c3")):
            assert np.array_equal(fused.table[term * 2 + value], getattr(interpolant, name)), (value, name)


def test_only_the_blocks_reached_are_computed(plan):
    """A run of samples in the first block computes that block (and no other)."""
    blocks = CorrectionBlocks(plan, "knee", "walk")
    blocks.covering(np.array([3, 40, BLOCK_NODES - 1]))
    assert blocks.done[0] and not blocks.done[1:].any()
    assert not blocks.table[:, (BLOCK_NODES + 3) * blocks.count:].any()   # nothing computed beyond


def test_the_fused_corrections_add_the_separate_look_ups_bit_for_bit(plan):
    """`add_corrections` (one look-up for A0, A1, one for p, q; pieces by `_pieces`) adds A0 p(s) + A1 q(s) exactly."""
    evaluator = PlanEvaluator(plan, 1.0)
    n = 20_000
    index = np.sort(RNG.integers(0, plan.grid_mps.size - 1, n))
    weight, segment = RNG.uniform(0.0, 1.0, n), RNG.integers(0, 4, n)
    flat = index * 4 + segment
    position = RNG.uniform(0.0, 50.0, n)
    amplitude = RNG.uniform(0.0, 1.0, n)
    start = RNG.normal(0.0, 20.0, n)
    target = np.empty(n)
    _, piece, tau = evaluator._pieces(position[None, :].copy())    # one target: a (1, n) stack
    work = Workspace()
    amplitudes = correction_amplitudes(evaluator._corrections_for("knee", "walk", index), index * 4,
                                       segment[None, :], weight, work, two=False)
    add_corrections(amplitudes, (piece, tau), amplitude, start[None, :].copy(), [target], work)
    expected = start.copy()
    piece = np.clip(position.astype(np.int64), 0, 49)
    tau = position - piece
    scratch = np.empty(n)
    for interpolant, basis in zip(_whole_table(plan, "knee", "walk"), correction_basis()):
        amplitude_deg = interpolant.at(flat, weight, np.empty(n), scratch) * amplitude
        a, b, c, d = (np.take(row, piece) for row in basis)
        expected += cubic_in_place(a, b, c, d, tau) * amplitude_deg
    assert np.array_equal(target, expected)


@pytest.mark.parametrize("gait", ["walk", "run"])
def test_the_hip_s_amplitudes_taken_from_both_segments_are_each_target_s_own(plan, gait):
    """The hip's A0, A1 interpolated for both segments once and taken per target are those at each target's segment."""
    evaluator = PlanEvaluator(plan, 1.0)
    n = 5_000
    index = np.sort(RNG.integers(0, plan.grid_mps.size - 1, n))
    weight, segment = RNG.uniform(0.0, 1.0, n), RNG.integers(0, 2, (4, n))    # four targets
    corrections = evaluator._corrections_for("hip", gait, index)
    work = Workspace()
    expected = correction_amplitudes(corrections, index * 2, segment, weight, work, two=False).copy()
    taken = correction_amplitudes(corrections, index * 2, segment, weight, work, two=True).copy()
    assert taken.shape == (2, 4, n) and np.array_equal(taken, expected)
    other = correction_amplitudes(corrections, index * 2, 1 - segment, weight, work, two=True)
    assert not np.array_equal(taken, other)   # the segment decides


@pytest.mark.parametrize("gait", ["walk", "run"])
@pytest.mark.parametrize("joint", ["hip", "knee"])
def test_the_chain_s_table_and_steps_give_chain_pieces_bit_for_bit(plan, joint, gait):
    """`ChainSteps.pieces` (gathered from a table and its steps made once) is `chain_pieces` at every node."""
    tables = plan.gaits[gait]
    coordinate = np.concatenate([tables.coordinate, [0.0, 0.5, tables.chain.speed_hat.size - 1.0]])
    expected = chain_pieces(tables.chain, joint, coordinate, tables.rotation[joint])
    assert np.array_equal(ChainSteps(tables, joint).pieces(coordinate), expected)
