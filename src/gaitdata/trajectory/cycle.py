"""One gait cycle of one joint through its control points (`cycle_angles`)."""

from __future__ import annotations

from collections.abc import Mapping

import numpy as np

from ..errors import InputValueError
from .control_points import control_points, cyclic_order
from .shapes import (
    ShapeChain,
    chain_pieces,
    correction_basis,
    curvature_corrections,
    frac,
    horner,
    load_templates,
    smootherstep,
)

__all__ = ["METHODS", "MIN_SEGMENT_PCT", "cycle_angles", "check_separation", "template_rotation"]

METHODS = ("template", "smootherstep", "linear")
#: Closest two control points of one joint may come, % cycle.
MIN_SEGMENT_PCT = 0.5


# One cycle from control points
# ---------------------------------------------------------------------------------------------
def _segment_lookup(phase_pct, pct_sorted, deg_sorted):
    """Segment index, position ``s`` in it, and its start and end levels, per sample.

    ``pct_sorted``/``deg_sorted`` have shape (K, n) (or (K, 1)) in cyclic order.
    """
    first = pct_sorted[0]
    offsets = frac((pct_sorted[1:] - first) * 0.01) * 100.0  # (K-1, n)
    rel = frac((phase_pct - first) * 0.01) * 100.0
    k_count = pct_sorted.shape[0]
    shape = np.broadcast(rel, first).shape
    n = int(np.prod(shape))
    segment = np.zeros(shape, dtype=np.int64)
    for j in range(k_count - 1):
        segment += rel >= offsets[j]
    columns = np.broadcast_to(np.arange(n).reshape(shape), shape) if pct_sorted.shape[1] > 1 else 0
    bounds = np.empty((k_count + 1,) + pct_sorted.shape[1:])
    bounds[0] = 0.0
    bounds[1:k_count] = offsets
    bounds[k_count] = 100.0
    levels = np.concatenate([deg_sorted, deg_sorted[:1]])
    width = pct_sorted.shape[1]
    flat = segment * width + columns
    start = np.take(bounds, flat)
    end = np.take(bounds, flat + width)
    y0 = np.take(levels, flat)
    y1 = np.take(levels, flat + width)
    s = (rel - start) / (end - start)
    return segment, s, y0, y1


def check_separation(pct_sorted, joint, speeds=None) -> None:
    """Refuse control points closer than `MIN_SEGMENT_PCT` or out of order round the cycle.

    Parameters
    ----------
    pct_sorted : ndarray
        (K,) or (K, G) % cycle in cyclic order.
    joint : str
        For the message.
    speeds : array_like, optional
        (G,) speeds, m/s, to name the first bad one.

    Raises
    ------
    InputValueError
    """
    gaps = np.diff(np.concatenate([pct_sorted, pct_sorted[:1] + 100.0]), axis=0) % 100.0
    if np.isclose(np.asarray(gaps.sum(axis=0)), 100.0).all() and (gaps >= MIN_SEGMENT_PCT).all():
        return
    bad = np.argwhere(~((gaps >= MIN_SEGMENT_PCT) & np.isclose(gaps.sum(axis=0), 100.0)))
    where = ""
    if speeds is not None and bad.size and pct_sorted.ndim > 1:
        where = f" at speed {np.asarray(speeds).ravel()[bad[0][-1]]:.4g} m/s"
    raise InputValueError(
        f"{joint} control points come closer than {MIN_SEGMENT_PCT} % cycle or change their order "
        f"round the cycle{where}; the planner needs them distinct and in a fixed order"
    )


def template_rotation(order, pct_ref, chain: ShapeChain | None, joint: str) -> int:
    """Which template segment the first target segment uses (cyclic shift by time proximity)."""
    if chain is None:
        return 0
    k_count = len(order)
    target = np.asarray(pct_ref, dtype=float)[order] % 100.0
    template = chain.mean_pct(joint)
    costs = []
    for r in range(k_count):
        diff = (target - template[(np.arange(k_count) + r) % k_count] + 50.0) % 100.0 - 50.0
        costs.append(float((diff ** 2).sum()))
    return int(np.argmin(costs))


def cycle_angles(params: Mapping, cycle_pct, *, joint: str, method: str = "template",
                 chain: ShapeChain | None = None, speed_hat: float | None = None,
                 hip_flexion_share: float | None = None) -> np.ndarray:
    """Angle of one joint over one gait cycle through the control points in ``params``.

    Parameters
    ----------
    params : mapping
        Control-point names of one speed (scalars): ``<extremum>_deg``, ``<extremum>_pct`` (see
        `control_points`), e.g. ``GaitModel.params(1.2)``.
    cycle_pct : array_like
        Where to evaluate, % gait cycle (any real; taken modulo 100).
    joint : {"hip", "knee"}
    method : {"template", "smootherstep", "linear"}
        See the module docstring.
    chain : ShapeChain, optional
        Templates for ``method="template"`` (default: the walking chain of `load_templates` of the
        packaged coefficient file, `gaitdata.GaitModel.load`).
    speed_hat : float
        Dimensionless speed v / sqrt(g L), where on the chain to take the shape (required for
        ``method="template"``).
    hip_flexion_share : float, optional
        For range-only hip parameters (default: the templates' share at ``speed_hat``, else 0.5).

    Returns
    -------
    ndarray
        Angle in degrees at each ``cycle_pct``.
    """
    if method not in METHODS:
        raise InputValueError(f"method {method!r} is not known; choose one of {', '.join(METHODS)}")
    if method == "template":
        if chain is None:
            from ..model import GaitModel  # the packaged file's templates; imported here, as only this default needs it

            chain = load_templates(GaitModel.load()).chain("walk")
        if speed_hat is None:
            raise InputValueError("method='template' needs speed_hat (dimensionless speed)")
    share = hip_flexion_share
    if share is None:
        known = chain is not None and speed_hat is not None
        share = float(chain.hip_flexion_share(speed_hat)) if known else 0.5
    pct, deg = control_points(params, joint, hip_flexion_share=share)
    order = cyclic_order(pct)
    pct_sorted = pct[order][:, None]
    deg_sorted = deg[order][:, None]
    check_separation(pct_sorted, joint)
    phase = np.asarray(cycle_pct, dtype=float)
    segment, s, y0, y1 = _segment_lookup(phase.ravel(), pct_sorted, deg_sorted)
    if method == "linear":
        u = s
    elif method == "smootherstep":
        u = smootherstep(s)
    else:
        rotation = template_rotation(order, pct, chain, joint)
        template_segment = (segment + rotation) % len(order)
        coordinate = float(chain.coordinate(speed_hat))
        u = chain.evaluate(joint, template_segment, s, coordinate)
        # C2: the planner's curvature corrections of these segments (`shapes.curvature_corrections`)
        widths = np.diff(np.concatenate([[0.0], frac((pct_sorted[1:, 0] - pct_sorted[0, 0]) * 0.01), [1.0]]))
        rises = np.roll(deg_sorted[:, 0], -1) - deg_sorted[:, 0]
        pieces = chain_pieces(chain, joint, [coordinate], rotation)[:, 0]
        a0, a1 = curvature_corrections(pieces, widths, rises)
        p, q = (horner(basis, np.zeros_like(segment), s) for basis in correction_basis())
        return (y0 + (y1 - y0) * u + a0[segment] * p + a1[segment] * q).reshape(phase.shape)
    return (y0 + (y1 - y0) * u).reshape(phase.shape)
