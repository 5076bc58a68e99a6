"""A plan's cycles at constant speeds, many speeds at once: their cubic pieces and the hip's cycle means.

`PlanEvaluator` evaluates a constant-speed chunk from the cycle at that speed as one periodic
piecewise cubic in phase (`NodeCycles.pieces_at`), and the measured arm (`gaitdata.trajectory.arm`)
centres the shoulder on the hip's mean over a cycle, at one speed or at every grid node
(`NodeCycles.node_hip_cycle_means_deg`; a lookup table's plan has thousands of nodes, evaluated
together in blocks of `NODE_BLOCK`). Each speed's numbers are those of that speed alone: the same
element-wise operations, whatever the others evaluated with it.
"""

from __future__ import annotations

import numpy as np

from .control_points import segment_bounds_pct
from .corrections import ChainSteps
from .grid import lerp
from .layout import PIECES, SpeedIndex
from .shapes import corrected_pieces, curvature_corrections

__all__ = ["NODE_BLOCK", "NodeCycles"]

#: Grid nodes whose cycles are evaluated together (`NodeCycles.node_hip_cycle_means_deg`): 4 x 512 x K x 50 floats.
NODE_BLOCK = 512


class NodeCycles:
    """The cycles of one `SpeedPlan` at constant speeds given by grid intervals, weights and run weights.

    Parameters
    ----------
    plan : SpeedPlan
    """

    def __init__(self, plan):
        self.plan = plan
        self._chain_steps: dict = {}   # (gait, joint) -> `ChainSteps` (`blended_pieces_at`)

    def hip_cycle_mean_deg(self, located: SpeedIndex, gait: str | None = None, *, raw: bool = False) -> float:
        """The right hip's mean over one cycle (deg) at one speed (a constant-speed `SpeedIndex`).

        The plan's hip as evaluated there; ``raw``: before the standing amplitude; ``gait``: that
        gait's own hip (two-gait plans; before the amplitude).
        """
        index, weight, run_weight = (np.array([value]) for value in (located.index, located.weight,
                                                                      located.run_weight))
        return float(self.hip_cycle_means_deg(index, weight, run_weight, gait, raw=raw)[0])

    def node_hip_cycle_means_deg(self, gait: str | None = None) -> np.ndarray:
        """The right hip's cycle mean before the standing amplitude (deg) at every grid node, (G,).

        `hip_cycle_mean_deg` (``raw``) at each node's constant-speed `SpeedIndex` (the last node is
        the end of the last interval), the nodes evaluated together in blocks of `NODE_BLOCK`.
        """
        grid = self.plan.grid_mps
        nodes = np.arange(grid.size)
        index = np.minimum(nodes, grid.size - 2)
        weight = (nodes - index).astype(float)
        run_weight = np.asarray(self.plan.run_weight, dtype=float)
        means = [self.hip_cycle_means_deg(index[part], weight[part], run_weight[part], gait, raw=True)
                 for part in (slice(start, start + NODE_BLOCK) for start in range(0, grid.size, NODE_BLOCK))]
        return np.concatenate(means)

    def hip_cycle_means_deg(self, index, weight, run_weight, gait, *, raw: bool) -> np.ndarray:
        """`hip_cycle_mean_deg` at N constant speeds (grid intervals, weights, run weights: (N,) each)."""
        plan = self.plan
        if gait is not None:
            run_weight = np.full(index.shape, 1.0 if gait == "run" else 0.0)
            pct, deg = plan.gait_pct[gait]["hip"], plan.gait_deg[gait]["hip"]
        else:
            pct, deg = plan.pct["hip"], (plan.raw_deg if raw else plan.deg)["hip"]
        if plan.method == "template":
            breaks, coefficients, _ = self.pieces_at("hip", index, weight, run_weight, (pct, deg))
            a, b, c, d = coefficients
            widths, values = np.diff(breaks, axis=-1), a + b / 2 + c / 3 + d / 4
        else:
            # straight lines and the smootherstep both average half the rise over a segment
            pct, deg = lerp(pct, index, weight).T, lerp(deg, index, weight).T
            widths = np.diff(segment_bounds_pct(pct), axis=-1) * 0.01
            values = 0.5 * (deg + np.roll(deg, -1, axis=-1))
        # one dot product per speed, as a single speed's (a matrix product may sum in another order)
        return np.array([np.dot(width, value) for width, value in zip(widths, values)])

    def pieces_at(self, joint: str, index, weight, run_weight, points=None):
        """The cycle at N constant speeds (grid intervals, weights, run weights: (N,) each), piecewise cubic.

        Returns break points (N, K * m + 1: cycles after the first control point), the cubic
        coefficients in deg of each piece (4, N, K * m) and the first control point's phase (N,
        cycles). ``points``: (pct, deg) (K, G) control points instead of the plan's ``pct``, ``deg``.
        """
        plan = self.plan
        pct, deg = points if points is not None else (plan.pct[joint], plan.deg[joint])
        pct, deg = lerp(pct, index, weight).T, lerp(deg, index, weight).T     # (N, K)
        n, count = pct.shape
        bounds = segment_bounds_pct(pct) * 0.01
        steps = np.arange(PIECES) / PIECES
        widths = np.diff(bounds, axis=-1)
        starts = (bounds[:, :-1, None] + widths[:, :, None] * steps).reshape(n, -1)
        breaks = np.concatenate([starts, np.ones((n, 1))], axis=1)
        pieces = self.blended_pieces_at(joint, index, weight, run_weight)           # (4, N, K, m)
        level, rise = deg[..., None], (np.roll(deg, -1, axis=-1) - deg)[..., None]
        coefficients = np.stack([level + rise * pieces[0], rise * pieces[1], rise * pieces[2],
                                 rise * pieces[3]])
        # C2: each side of a control point reaches the same acceleration (`shapes.curvature_corrections`)
        coefficients = corrected_pieces(coefficients, *curvature_corrections(pieces, widths, rise[..., 0]))
        return breaks, coefficients.reshape(4, n, -1), pct[:, 0] * 0.01

    def blended_pieces_at(self, joint: str, index, weight, run_weight) -> np.ndarray:
        """Cubic pieces (4, N, K, m) of the shapes at N constant speeds, blended over the gaits, target order.

        A gait of weight 0 at a speed adds nothing there (not even a 0 x its pieces).
        """
        plan = self.plan
        total = np.zeros((4, index.size, len(plan.order[joint]), PIECES))
        for g, w_g in (("walk", 1.0 - run_weight), ("run", run_weight)):
            reached = w_g > 0.0
            if g not in plan.gaits or not reached.any():
                continue
            chain = self._chain_steps.get((g, joint))
            if chain is None:
                chain = self._chain_steps[g, joint] = ChainSteps(plan.gaits[g], joint)
            pieces = chain.pieces(lerp(plan.gaits[g].coordinate, index, weight))   # target segment order
            pieces *= w_g[:, None, None]
            np.add(total, pieces, out=total, where=reached[:, None, None])
        return total
