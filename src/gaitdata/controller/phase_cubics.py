"""A lookup table's cubics in phase as arrays: their coefficients, their extrema, and reading many points at once.

Between two phase nodes a `LookupTable` is the cubic Hermite through the nodes' values and slopes,
linear in speed between two speed nodes (`gaitdata.controller.table`). `TableReader` reads one point
a tick in plain floats; these functions hold the same cubics as one (S, J, P, 4) array (speed node,
joint, phase interval, power coefficient on t in [0, 1)) and read them with the same products in
the same order, elementwise, so every value is the reader's to the bit.
"""

from __future__ import annotations

import numpy as np

from ..trajectory.hermite import cubic_coefficients

__all__ = ["hermite_cubics", "cubic_angles", "node_extrema"]


def hermite_cubics(angles_deg: dict, slopes_dpc: dict, joints, phase_points: int) -> np.ndarray:
    """(S, J, P, 4) power coefficients of each phase interval's cubic Hermite on t in [0, 1), read-only.

    ``y0 + m0 t + (3 dy - 2 m0 - m1) t^2 + (m0 + m1 - 2 dy) t^3``, the slopes ``m`` in deg per phase
    interval (deg per cycle / P), the last interval ending at the first node; ``angles_deg`` and
    ``slopes_dpc`` map each of ``joints`` to (S, P) arrays (deg, deg per cycle).
    """
    width = 1.0 / phase_points
    first = np.asarray(angles_deg[joints[0]])
    out = np.empty((first.shape[0], len(joints), phase_points, 4))
    for k, joint in enumerate(joints):
        y = np.asarray(angles_deg[joint], dtype=float)
        m = np.asarray(np.asarray(slopes_dpc[joint]) * width, dtype=float)   # in the slopes' dtype, as before
        # the cycle closed (the last interval ends at the first node); the slopes already per interval: h = 1
        closed_y, closed_m = (np.concatenate([a, a[:, :1]], axis=1) for a in (y, m))
        out[:, k, :, 0] = y
        out[:, k, :, 1], out[:, k, :, 2], out[:, k, :, 3] = cubic_coefficients(closed_y, closed_m, 1.0)
    out.flags.writeable = False
    return out


def cubic_angles(cubics: np.ndarray, speed_nodes: np.ndarray, speeds_mps: np.ndarray,
                 phases: np.ndarray) -> np.ndarray:
    """(N, 2 J) angles (deg) at N speeds (m/s, in [0, top]) and right-leg phases (cycles): each joint's left, right.

    `TableReader.angles` elementwise: the speed interval (``bisect_right``, the last for the top), the
    phase cell of the right leg and of the left (half a cycle on; a phase a hair below a whole
    cycle stays in the last cell), the cubic at both speed nodes by Horner's rule, then linear in speed.
    """
    points = cubics.shape[2]
    i = np.minimum(np.searchsorted(speed_nodes, speeds_mps, side="right") - 1, speed_nodes.size - 2)
    w = (speeds_mps - speed_nodes[i]) * (1.0 / (speed_nodes[1:] - speed_nodes[:-1]))[i]
    right = (phases - np.floor(phases)) * points
    j = right.astype(np.int64)
    whole = j >= points
    j, right = np.where(whole, points - 1, j), np.where(whole, float(points), right)
    left = right + 0.5 * points
    left = np.where(left >= points, left - points, left)
    jl = left.astype(np.int64)
    out = np.empty((speeds_mps.size, 2 * cubics.shape[1]))
    for k in range(cubics.shape[1]):
        for side, (cell, x) in enumerate(((jl, left - jl), (j, right - j))):    # the left side first
            a, b = (_horner(cubics[node, k, cell], x) for node in (i, i + 1))
            out[:, 2 * k + side] = a + w * (b - a)
    return out


def _horner(c: np.ndarray, x: np.ndarray) -> np.ndarray:
    """``c0 + x (c1 + x (c2 + x c3))`` of (N, 4) coefficients at (N,) points: `TableReader.angles`' rounding."""
    return c[:, 0] + x * (c[:, 1] + x * (c[:, 2] + x * c[:, 3]))


def node_extrema(cubics: np.ndarray) -> tuple[list, list]:
    """Per speed node and table joint, the lowest and highest value of the cyclic Hermite cubics (deg).

    ``cubics`` is (S, J, P, 4): the power coefficients of each phase interval on t in [0, 1]; the
    extrema are at the interval ends or where the derivative ``c1 + 2 c2 t + 3 c3 t^2`` vanishes.
    """
    c0, c1, c2, c3 = (cubics[..., k] for k in range(4))
    candidates = [np.zeros_like(c0), np.ones_like(c0)]
    with np.errstate(divide="ignore", invalid="ignore"):
        disc = np.sqrt(np.maximum(c2 * c2 - 3.0 * c1 * c3, 0.0))
        for sign in (1.0, -1.0):
            quadratic = (-c2 + sign * disc) / (3.0 * c3)
            linear = -c1 / (2.0 * c2)
            candidates.append(np.where(np.abs(c3) > 1e-300, quadratic, linear))
    values = []
    for t in candidates:
        t = np.where(np.isfinite(t), np.clip(t, 0.0, 1.0), 0.0)
        values.append(c0 + t * (c1 + t * (c2 + t * c3)))
    stacked = np.stack(values)
    return stacked.min(axis=(0, 3)).tolist(), stacked.max(axis=(0, 3)).tolist()
