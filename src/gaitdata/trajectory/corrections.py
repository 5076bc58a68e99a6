"""The C2 curvature corrections of a plan on its speed grid, computed block by block when first reached.

`PlanEvaluator` adds to each sample of a varying-speed chunk the corrections ``A0 p(s) + A1 q(s)``
of its segment (`gaitdata.trajectory.shapes.curvature_corrections`), interpolated in speed as the
control points are (`Interpolant`, cubic in speed). Their tables cover every node of the grid,
but a chunk reaches only the nodes of the speeds it passes through, and each gait (and the walk
-> run blend) only those of the samples that use it: `CorrectionBlocks` computes the nodes in
blocks of `BLOCK_NODES`, when a chunk first reaches one. Each node's corrections depend on that
node alone and an interval's cubic on the nodes within three of it (`centred_slopes`), so a
block is computed from a window three nodes wider on each side: the same numbers, in the same
order of operations, as the whole table at once.
"""

from __future__ import annotations

import numpy as np

from .control_points import segment_bounds_pct
from .layout import PIECES, FusedInterpolant, Interpolant, Workspace
from .shapes import correction_basis, cubic_in_place, curvature_corrections

__all__ = ["BLOCK_NODES", "CORRECTION_BASIS_ROWS", "CorrectionBlocks", "ChainSteps", "correction_amplitudes",
           "add_corrections"]

#: Grid nodes computed at once (the memory of one block's pieces: 4 x 512 x K x 50 floats).
BLOCK_NODES = 512
#: Nodes on each side of a block that its cubic in speed depends on (`centred_slopes`: the slope at a
#: node takes two neighbours each side at a break, an interval the slopes at both its ends).
_MARGIN = 3
#: `correction_basis` as rows (p's four coefficients, then q's) of the pieces, for one look-up per sample.
CORRECTION_BASIS_ROWS = np.ascontiguousarray(correction_basis().reshape(8, PIECES))


class CorrectionBlocks:
    """One joint's (A0, A1) of one gait (or of the plan's blend) as one `FusedInterpolant`, filled block by block.

    Parameters
    ----------
    plan : SpeedPlan
    joint : str
    gait : str or None
        One gait's own corrections, or (None) those of the plan's cycle: two gaits blended by the
        grid's run weight.
    """

    def __init__(self, plan, joint: str, gait: str | None):
        self.plan, self.joint = plan, joint
        self.weights = {gait: 1.0} if gait is not None else (
            {g: (plan.run_weight if g == "run" else 1.0 - plan.run_weight) for g in plan.gaits}
            if len(plan.gaits) == 2 else {next(iter(plan.gaits)): 1.0})
        pct = plan.pct[joint] if gait is None else plan.gait_pct[gait][joint]
        deg = plan.raw_deg[joint] if gait is None else plan.gait_deg[gait][joint]
        bounds = segment_bounds_pct(pct.T) * 0.01    # element-wise: the bits of the (K, G) layout's
        self.widths, self.rises = np.diff(bounds, axis=-1), (np.roll(deg, -1, axis=0) - deg).T    # (G, K)
        nodes, count = self.widths.shape
        self.count = count
        self.terms = ("low", "c1", "c2", "c3") if nodes >= 3 else ("low", "c1")  # `Interpolant.of`: linear below 3
        self.table = np.zeros((len(self.terms) * 2, nodes * count))
        self.fused = FusedInterpolant.over(self.table, len(self.terms), 2)
        self.done = np.zeros(-(-nodes // BLOCK_NODES), dtype=bool)
        self._chains = {g: ChainSteps(plan.gaits[g], joint) for g in self.weights}

    def covering(self, index) -> FusedInterpolant:
        """(A0, A1) with every node of the grid intervals ``index`` (int or array) computed."""
        low, high = (int(index), int(index)) if np.ndim(index) == 0 else (int(index.min()), int(index.max()))
        first, last = low // BLOCK_NODES, high // BLOCK_NODES
        for block in range(first, last + 1):
            if not self.done[block]:
                start = block * BLOCK_NODES
                self._fill(start, min(start + BLOCK_NODES, self.widths.shape[0]))
        return self.fused

    def _fill(self, start: int, stop: int) -> None:
        """Compute nodes ``start .. stop - 1`` from the window three nodes wider each side."""
        nodes = self.widths.shape[0]
        lo, hi = max(0, start - _MARGIN), min(nodes, stop + _MARGIN)
        window = slice(lo, hi)
        pieces = None
        for g, weight in self.weights.items():
            # 0.0 + w P_walk (+ w P_run): the same products and sums, in place in each gait's fresh pieces
            part = self._chains[g].pieces(self.plan.gaits[g].coordinate[window])
            part *= weight if np.ndim(weight) == 0 else np.asarray(weight)[window][None, :, None, None]
            if pieces is None:
                part += 0.0
                pieces = part
            else:
                pieces += part
        a0, a1 = curvature_corrections(pieces, self.widths[window], self.rises[window])
        breaks = [i - lo for i in self.plan.break_nodes if lo <= i < hi]
        for value, corrections in enumerate((a0, a1)):
            local = Interpolant.of(corrections.T, self.plan.grid_mps[window], breaks)
            keep = slice((start - lo) * self.count, (stop - lo) * self.count)
            for term, name in enumerate(self.terms):
                self.table[term * 2 + value, start * self.count:stop * self.count] = getattr(local, name)[keep]
        self.done[start // BLOCK_NODES:-(-stop // BLOCK_NODES)] = True


class ChainSteps:
    """One gait's shape pieces of one joint along its chain, rotated to the targets: `shapes.chain_pieces` by look-up.

    ``chain_pieces`` rotates the chain's table and takes the templates k and k + 1 of every node
    each time it is called; here the rotated table and its steps ``table[k + 1] - table[k]`` are
    made once, and a block's pieces are ``table[k] + w * step[k]`` gathered by `numpy.take`: the
    same subtraction, product and sum of the same numbers (bit for bit), without the fancy
    indexing of the templates' axis.
    """

    def __init__(self, gait_plan, joint: str):
        table = np.roll(gait_plan.chain.coefficients[joint], -gait_plan.rotation[joint], axis=2)  # (4, n, K, m)
        self.templates = table.shape[1]
        self.table = np.ascontiguousarray(table)
        self.steps = np.ascontiguousarray(table[:, 1:] - table[:, :-1]) if self.templates > 1 else None

    def pieces(self, coordinate: np.ndarray) -> np.ndarray:
        """Cubic pieces (4, G, K, m) at chain positions ``coordinate`` (G,), as `shapes.chain_pieces`."""
        coordinate = np.asarray(coordinate, dtype=float)
        shape = (4, coordinate.size) + self.table.shape[2:]
        if self.steps is None:
            return np.broadcast_to(self.table[:, :1], shape).copy()
        k = np.clip(np.floor(coordinate).astype(np.int64), 0, self.templates - 2)
        out = np.take(self.steps, k, axis=1)
        out *= (coordinate - k)[None, :, None, None]
        out += np.take(self.table, k, axis=1)
        return out


def correction_amplitudes(corrections: FusedInterpolant, node, segment, weight, work: Workspace, *,
                          two: bool) -> np.ndarray:
    """(2, T, n): A0 and A1 (deg) of each target's segment (flat index ``node + segment``), before the amplitude.

    ``corrections``: (A0, A1) fused (`CorrectionBlocks.covering`): one look-up gives both, at the
    samples' grid nodes ``node`` (n,) (interval x K), segments ``segment`` (T, n) and fractions
    ``weight`` (n,). With two segments (the hip, four targets) both segments' are interpolated once
    per sample and each target's taken from them: the same numbers, in half the interpolations.
    """
    shape = segment.shape
    if not two:
        flat = np.add(node, segment, out=work.ints("correction_flat", shape))
        return corrections.at(flat, weight, work, "correction_amplitudes")
    n = node.size
    pair = work.ints("correction_pair", (2, n))
    np.copyto(pair[0], node)
    np.add(node, 1, out=pair[1])
    both = corrections.at(pair, weight, work, "correction_both")     # (2 values, 2 segments, n)
    pick = np.multiply(segment, n, out=work.ints("correction_pick", shape))   # segment 1: the second half
    pick += work.counting(n)
    out = work.block("correction_amplitudes", (2,) + shape)
    both.reshape(2, 2 * n).take(pick, axis=1, out=out, mode="clip")   # every index lies in the pair
    return out


def add_corrections(amplitudes: np.ndarray, pieces: tuple, amplitude, values: np.ndarray, targets: list,
                    work: Workspace) -> None:
    """``targets`` = ``values + A0 p(s) + A1 q(s)`` (`shapes.correction_basis`), the sums in that order.

    ``amplitudes``: (2, T, n) A0, A1 (`correction_amplitudes`; scaled here by the standing
    ``amplitude``, (n,) or None); ``pieces``: each sample's piece and position in it
    (`PlanEvaluator._pieces`): one look-up gives the eight coefficients of p and q in the sample's
    piece. ``values`` (T, n) is overwritten; ``targets``: T rows of n.
    """
    piece, tau = pieces
    if amplitude is not None:
        amplitudes *= amplitude
    basis = work.block("correction_basis", (8,) + piece.shape)
    CORRECTION_BASIS_ROWS.take(piece, axis=1, out=basis, mode="clip")   # every piece lies in the basis
    for k in range(2):
        a, b, c, d = basis[4 * k:4 * k + 4]
        value = cubic_in_place(a, b, c, d, tau)
        value *= amplitudes[k]
        if k == 0:
            values += value
        else:
            for target, total, last in zip(targets, values, value):
                np.add(total, last, out=target)
