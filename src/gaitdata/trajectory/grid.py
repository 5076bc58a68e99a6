"""The speed grid the planner evaluates the model on (`speed_grid`), and interpolation along it (`lerp`)."""

from __future__ import annotations

import math

import numpy as np

__all__ = ["merge_intervals", "speed_grid", "unwrap_pct", "lerp"]

#: Smallest distance between two grid nodes, m/s.
_MIN_NODE_SPACING_MPS = 1e-9


def merge_intervals(intervals) -> list[tuple[float, float]]:
    """Overlapping or touching speed intervals (m/s, either order) merged, sorted.

    ``intervals``: pairs, or an (n, 2) array (a profile of a million rows gives a million pairs:
    they are merged with arrays, not one Python tuple each).
    """
    pairs = np.asarray(intervals if len(intervals) else np.empty((0, 2)), dtype=float).reshape(-1, 2)
    if not pairs.size:
        return []
    lo, hi = pairs.min(axis=1), pairs.max(axis=1)
    order = np.argsort(lo, kind="stable")
    lo, hi = lo[order], hi[order]
    reach = np.maximum.accumulate(hi)
    starts = np.flatnonzero(np.concatenate([[True], lo[1:] > reach[:-1]]))
    return list(zip(lo[starts].tolist(), np.maximum.reduceat(hi, starts).tolist()))


def speed_grid(intervals, points, v_lo: float, marks=()) -> np.ndarray:
    """Speed nodes covering the speeds a profile reaches (union of ``intervals``), plus ``points``.

    Nodes are spaced at most ``max speed / 2048`` apart above ``v_lo`` and ``v_lo / 1024`` below
    it, so that linear interpolation between nodes is accurate to well under 0.001 deg and the
    slope steps it makes at the nodes are small (under 0.5 deg/s at 1 m/s^2); 0 is always a node
    (standing). Speeds the profile never reaches get no node, so that a gap between two
    gait models (e.g. yi2013 walking <= 2.4 m/s, running >= 3.2 m/s) is only an error when the
    profile passes through it.
    """
    points = np.asarray(points, dtype=float).ravel()
    intervals = merge_intervals(np.concatenate([np.asarray(intervals, dtype=float).reshape(-1, 2),
                                                np.column_stack([points, points])]))
    top = max([hi for _, hi in intervals] + [v_lo])
    nodes = [np.array([0.0]), np.asarray(points, dtype=float)]
    for lo, hi in intervals:
        for a, b, step in ((lo, min(hi, v_lo), v_lo / 1024.0), (max(lo, v_lo), hi, top / 2048.0)):
            if b > a:
                nodes.append(np.linspace(a, b, int(math.ceil((b - a) / step)) + 1))
        inside = [m for m in marks if lo <= m <= hi]
        nodes.append(np.asarray([lo, hi] + inside, dtype=float))
    grid = np.unique(np.concatenate(nodes))
    # Nodes closer than a nanometre per second (a profile row of 1e-309 m/s) would make interpolation
    # weights overflow; between such nodes the values are the same anyway.
    grid = grid[np.concatenate([[True], np.diff(grid) > _MIN_NODE_SPACING_MPS])]
    if grid.size < 2:
        grid = np.array([0.0, v_lo])
    return grid


def unwrap_pct(pct: np.ndarray, reference=None) -> np.ndarray:
    """Unwrap % cycle along the speed axis (period 100), optionally aligned to a reference row."""
    out = np.unwrap(pct, period=100.0, axis=-1)
    if reference is not None:
        out = out + 100.0 * np.round((np.asarray(reference)[..., :1] - out[..., :1]) / 100.0)
    return out


def lerp(table, index, weight):
    """Linear interpolation on the speed grid: ``table[..., index] + weight * (next - it)``.

    Parameters
    ----------
    table : ndarray
        (..., G) values at the grid nodes.
    index : int or ndarray of int
        Grid interval of each sample (``0 .. G - 2``).
    weight : float or ndarray
        Fraction of the way through the interval (0-1).

    Returns
    -------
    ndarray
        (..., n) (or (...) for a scalar index).
    """
    if np.ndim(index) == 0 or table.ndim == 1:
        low = table[..., index]
        return low + weight * (table[..., index + 1] - low)
    out = np.empty(table.shape[:-1] + np.shape(index))
    for row, source in zip(out, table):
        low = np.take(source, index)
        np.subtract(np.take(source, index + 1), low, out=row)
        row *= weight
        row += low
    return out
