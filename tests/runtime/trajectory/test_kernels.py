"""The evaluator (`gaitdata.trajectory.kernels`): its per-node hip cycle means (the measured arm's centres), every
grid node at once, in blocks; a joint's targets evaluated as one stack.
"""

from __future__ import annotations

import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import kernels, node_cycles
from gaitdata.trajectory.layout import SpeedIndex

#: Phases a cycle mean is checked by, and the rectangle rule's error there (deg): about 1e-13 on the template
#: method's periodic C2 curve, about 1e-6 on the straight lines' kinks.
_PHASES = np.arange(4096) / 4096.0
_MEAN_TOLERANCE_DEG = {"template": 1e-9, "linear": 1e-5}


def _plan(model, method: str):
    """A plan across the walk -> run band (two gaits, both blended), or a one-gait walking plan."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the arm parameters are extrapolated at some of these speeds
        if method == "template":
            return tr.plan_speed_grid(model, [1.6, 2.6], intervals=[(1.6, 2.6)])
        return tr.plan_speed_grid(model, [1.0, 1.5], intervals=[(1.0, 1.5)], method=method, gait="walk")


def _one_node(evaluator, plan, node: int, gait):
    """`hip_cycle_mean_deg` (raw) at one grid node's constant-speed index."""
    index = min(node, plan.grid_mps.size - 2)
    located = SpeedIndex(index, float(node - index), float(plan.run_weight[node]), True)
    return evaluator.hip_cycle_mean_deg(located, gait, raw=True)


@pytest.mark.parametrize("method", ["template", "linear"])
def test_node_means_are_each_nodes_own_cycle_mean(model, method, monkeypatch):
    """Blocks of nodes give each node's one-speed mean bit for bit, at every block size and block edge, and
    the plan's mean is the mean of the hip the planner evaluates at that node's speed (walking or faster: the
    raw mean is before the standing amplitude).
    """
    plan = _plan(model, method)
    evaluator = tr.PlanEvaluator(plan, 0.5)
    gaits = [None] + sorted(plan.gait_pct)
    assert method != "template" or gaits == [None, "run", "walk"]
    whole = {g: evaluator.node_hip_cycle_means_deg(g) for g in gaits}
    monkeypatch.setattr(node_cycles, "NODE_BLOCK", 7)
    nodes = sorted({0, 6, 7, 8, plan.grid_mps.size // 2, plan.grid_mps.size - 2, plan.grid_mps.size - 1})
    for g in gaits:
        blocks = evaluator.node_hip_cycle_means_deg(g)
        assert whole[g].shape == plan.grid_mps.shape and np.array_equal(blocks, whole[g]), g
        assert [whole[g][i] for i in nodes] == [_one_node(evaluator, plan, i, g) for i in nodes], g
    for node in (i for i in nodes if plan.grid_mps[i] >= plan.lowest_speed_mps):   # 0 m/s: standing, not raw
        hip = tr.plan_angles(plan, _PHASES, np.full(_PHASES.shape, plan.grid_mps[node]))["hip_right_deg"]
        assert whole[None][node] == pytest.approx(hip.mean(), abs=_MEAN_TOLERANCE_DEG[method]), node
    if method == "template":   # inside the band the two gaits' own means differ (both are evaluated)
        inside = (plan.run_weight > 0) & (plan.run_weight < 1)
        assert inside.any() and not np.allclose(whole["walk"][inside], whole["run"][inside], atol=1e-3)


def test_a_joint_s_targets_stacked_give_each_target_beside_the_right_leg_alone_bit_for_bit(model, monkeypatch):
    """A joint's targets in one (T, n) stack (both legs; for the hip also the lagged hips of the measured arm) give
    the values each target gets in a stack of two (the right leg and it), bit for bit: from below the lowest
    walking speed (the standing amplitude) through walking, the walk -> run band and running.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the arm parameters are extrapolated at some of these speeds
        plan = tr.plan_speed_grid(model, [0.2, 2.6], intervals=[(0.2, 2.6)])
    evaluator = tr.PlanEvaluator(plan, 0.7)
    rng = np.random.default_rng(3)
    n = 3000
    speeds, phase = np.sort(rng.uniform(0.2, 2.6, n)), rng.uniform(-2.0, 2.0, n)
    located = evaluator.locate(speeds)
    assert speeds.min() < plan.lowest_speed_mps and ((located.run_weight > 0) & (located.run_weight < 1)).any()
    stacked = np.zeros((9, n))
    evaluator.fill(located, phase, stacked)
    fill_varying, sizes = kernels.PlanEvaluator._fill_varying, []

    def in_pairs(self, joint, chunk, phase, targets, *args):
        sizes.append(len(targets))
        for target in targets[1:]:
            fill_varying(self, joint, chunk, phase, [targets[0], target], *args)

    monkeypatch.setattr(kernels.PlanEvaluator, "_fill_varying", in_pairs)
    pairs = np.zeros((9, n))
    evaluator.fill(located, phase, pairs)
    assert 4 in sizes and 2 in sizes and evaluator.shoulder_rule == "data"
    assert np.isfinite(stacked[3:]).all() and np.array_equal(pairs, stacked)


def test_runs_cut_into_stacks_of_a_few_samples_give_the_whole_run_s_values_bit_for_bit(model, monkeypatch):
    """A chunk's runs evaluated in parts of at most `_STACK_SAMPLES` (here 257) give the values of whole runs."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the arm parameters are extrapolated at some of these speeds
        plan = tr.plan_speed_grid(model, [1.6, 2.6], intervals=[(1.6, 2.6)])
    rng = np.random.default_rng(4)
    n = 4000
    speeds, phase = np.sort(rng.uniform(1.6, 2.6, n)), rng.uniform(-2.0, 2.0, n)
    whole, parts = np.zeros((9, n)), np.zeros((9, n))
    evaluator = tr.PlanEvaluator(plan, 1.0)
    located = evaluator.locate(speeds)
    evaluator.fill(located, phase, whole)
    runs = evaluator._chunk(located, n).runs
    assert any(run[0].stop - run[0].start > 257 for run in runs) and any(run[1] is None for run in runs)
    monkeypatch.setattr(kernels, "_STACK_SAMPLES", 257)
    evaluator.fill(located, phase, parts)
    assert np.isfinite(whole[3:]).all() and np.array_equal(parts, whole)
