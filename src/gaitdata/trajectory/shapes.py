"""Normalised segment shapes of measured curves, and their evaluation as monotone C2 cubic pieces.

A template is one measured mean cycle: for each joint its extrema and, between consecutive
extrema, the normalised shape ``u(s)`` (0 -> 1) of the curve. `ShapeChain` holds one gait's
templates ordered by dimensionless speed; `TemplateLibrary` the chains of a coefficient file.

Smooth to the jerk (C2). Each shape is the cubic spline through its samples with zero slope at
both ends (`c2_shapes`: C2 inside the segment), after `JERK_SMOOTHING_PASSES` binomial passes that
take the measurement's sample-to-sample noise out of its third derivative, and smoothed further
only where the spline would not be monotone. Where two segments meet at a control point the
velocity is zero on both sides, but their accelerations ``rise x u'' / width^2`` differ once the
shapes are warped onto other control points: `curvature_corrections` adds to each segment
``A0 p(s) + A1 q(s)``, two fixed C2 pieces (`correction_basis`: p''(0) = 1, q''(1) = 1, both zero
with zero slope at the segment's ends), so that both sides reach one acceleration (between their
own, `_joint_targets`), and so the cycle is C2 with the extrema, periodicity and (guarded: `_monotone_scale`)
the monotone segments kept.
"""

from __future__ import annotations

import functools
import math
from dataclasses import dataclass, field

import numpy as np

from ..document import SEGMENT_POINTS, TEMPLATES_FORMAT, TEMPLATES_KEY, TEMPLATES_VERSION
from ..errors import InputValueError
from ..parameters import JOINT_EXTREMA

__all__ = [
    "TEMPLATES_KEY", "TEMPLATES_FORMAT", "TEMPLATES_VERSION", "SEGMENT_POINTS", "CURVE_POINTS",
    "JERK_SMOOTHING_PASSES", "CORRECTION_SUPPORT",
    "smootherstep", "smoothstep", "blend_weight", "monotone_segment", "c2_shapes", "correction_basis", "end_curvatures",
    "curvature_corrections", "corrected_pieces", "chain_pieces", "frac", "horner", "cubic_in_place",
    "ShapeChain", "TemplateLibrary", "load_templates",
]

#: Points of the resampled template curve shipped for plotting and audit (0, 1, ..., 99 % cycle).
CURVE_POINTS = 100
#: Binomial [1 4 6 4 1] / 16 passes over every shape's samples before its spline: the samples of a
#: measured curve are smooth in value and slope, not in their third differences, whose noise would
#: make the jerk jump from one cubic piece to the next (gaitdata's choice; each pass moves a shape
#: by well under 1 % of its rise, `benchmarks/fidelity.py`).
JERK_SMOOTHING_PASSES = 2
#: Fraction of a segment over which a curvature correction acts from its end (`correction_basis`).
CORRECTION_SUPPORT = 0.5
#: A control point whose one side rises this share (about) of the other's fades its acceleration target
#: to 0 (`_joint_targets`): a vanishing extremum (very slow walking's knee loading response) stays smooth.
DEGENERATE_FADE = 0.02
#: Least slope du/ds inside a shape (its mean slope is 1): a measured plateau (the thigh around heel
#: contact) keeps this much, so that the curvature corrections never make it turn back (gaitdata's
#: choice; it moves a shape by about this fraction of its plateau's length, `_slope_floor`).
SLOPE_FLOOR = 0.1


def smoothstep(x):
    """Cubic ``3 x^2 - 2 x^3`` of ``x`` clipped to [0, 1] (0 -> 1 with zero slope at both ends)."""
    x = np.clip(x, 0.0, 1.0)
    return x * x * (3.0 - 2.0 * x)


def blend_weight(x):
    """Quintic ``6 x^5 - 15 x^4 + 10 x^3`` of ``x`` clipped to [0, 1]: the weight of every blend in speed.

    The standing amplitude below the lowest walking speed, the walk -> run weight across its band
    and the position between two templates all follow it: zero slope AND curvature at both ends,
    so that a changing speed puts no step into a joint's acceleration where a blend begins or ends
    (a cubic's curvature steps there).
    """
    x = np.clip(x, 0.0, 1.0)
    return x * x * x * (x * (6.0 * x - 15.0) + 10.0)


# Segment shapes
# ---------------------------------------------------------------------------------------------
def smootherstep(s):
    """Quintic 'smootherstep' ``6 s^5 - 15 s^4 + 10 s^3`` on [0, 1] (0 -> 1, flat to 2nd order at ends)."""
    s = np.asarray(s, dtype=float)
    return s * s * s * (s * (6.0 * s - 15.0) + 10.0)


@functools.lru_cache(maxsize=4)
def _clamped_spline_operator(points: int) -> np.ndarray:
    """Matrix taking samples (uniform grid, step 1) to the interior node slopes of their spline.

    The cubic spline through the samples with zero slope at both ends:
    ``m_{j-1} + 4 m_j + m_{j+1} = 3 (u_{j+1} - u_{j-1})``.
    """
    n = points - 2
    system = 4.0 * np.eye(n) + np.eye(n, k=1) + np.eye(n, k=-1)
    difference = np.zeros((n, points))
    difference[np.arange(n), np.arange(n) + 2] = 3.0
    difference[np.arange(n), np.arange(n)] = -3.0
    return np.linalg.solve(system, difference)


def _spline_slopes(values: np.ndarray) -> np.ndarray:
    """Node slopes (per grid step) of the C2 cubic spline through the samples with zero end slopes."""
    values = np.asarray(values, dtype=float)
    interior = values @ _clamped_spline_operator(values.shape[-1]).T
    zeros = np.zeros(values.shape[:-1] + (1,))
    return np.concatenate([zeros, interior, zeros], axis=-1)


def _smooth_samples(values: np.ndarray) -> np.ndarray:
    """One binomial pass over sampled 0 -> 1 shapes, ends mirrored (zero end slopes kept), renormalised to 0 and 1."""
    kernel = np.array([1.0, 4.0, 6.0, 4.0, 1.0]) / 16.0
    padded = np.pad(values, [(0, 0)] * (values.ndim - 1) + [(2, 2)], mode="reflect")
    out = np.apply_along_axis(lambda row: np.convolve(row, kernel, mode="valid"), -1, padded)
    first, last = out[..., :1], out[..., -1:]
    return (out - first) / (last - first)


def _pieces_decrease(coefficients: np.ndarray, tolerance: float = 0.0) -> np.ndarray:
    """Per shape (all axes but the coefficient and piece axes), whether some cubic piece decreases somewhere."""
    _, b, c, d = coefficients
    low = np.minimum(b, b + 2.0 * c + 3.0 * d)                 # the derivative at both ends of a piece
    with np.errstate(divide="ignore", invalid="ignore"):
        vertex = np.where(d != 0, -c / (3.0 * d), -1.0)
    inside = (vertex > 0) & (vertex < 1)
    at_vertex = np.where(inside, b + 2.0 * c * vertex + 3.0 * d * vertex * vertex, np.inf)
    return (np.minimum(low, at_vertex) < -tolerance).any(axis=-1)


def _slope_floor(values: np.ndarray, floor: float = SLOPE_FLOOR, edge: int = 3) -> np.ndarray:
    """Sampled 0 -> 1 shapes whose steps are at least ``floor`` / (points - 1) away from their ends, renormalised.

    The ``edge`` first and last steps keep theirs (the shape must start and end flat); a plateau
    elsewhere gets the floor's slope, and the shape is rescaled to end at 1 again.
    """
    steps = np.diff(values, axis=-1)
    least = floor / steps.shape[-1]
    inner = np.zeros(steps.shape[-1], dtype=bool)
    inner[edge:-edge] = True
    raised = np.where(inner & (steps < least), least, steps)
    out = np.concatenate([np.zeros(values.shape[:-1] + (1,)), np.cumsum(raised, axis=-1)], axis=-1)
    return out / out[..., -1:]


def c2_shapes(values, *, passes: int = JERK_SMOOTHING_PASSES, max_passes: int = 40) -> tuple[np.ndarray, np.ndarray]:
    """Monotone 0 -> 1 shapes as C2 cubic splines: ``(values, slopes)`` of `_cubic_coefficients`.

    A plateau first gets the least slope `SLOPE_FLOOR` (`_slope_floor`), then ``passes`` binomial
    passes (`JERK_SMOOTHING_PASSES`) smooth it; then, shape by shape, more passes
    while the spline through the samples is not monotone (up to ``max_passes``), so that the
    cubic pieces are those of the spline: C2 inside the segment, u(0) = 0, u(1) = 1, zero end
    slopes. A shape still not monotone after that (none of the measured ones) keeps limited
    slopes (Fritsch-Carlson), monotone and C1.
    """
    values = _slope_floor(np.array(values, dtype=float, copy=True))
    for _ in range(passes):
        values = _smooth_samples(values)
    slopes = _spline_slopes(values)
    for _ in range(max_passes):
        bad = _pieces_decrease(_cubic_coefficients(values, slopes), 1e-12)
        if not bad.any():
            return values, slopes
        values[bad] = _smooth_samples(values[bad])
        slopes = _spline_slopes(values)
    bad = _pieces_decrease(_cubic_coefficients(values, slopes), 1e-12)
    delta = np.diff(values, axis=-1)
    left, right = delta[..., :-1], delta[..., 1:]
    limited = np.where((left > 0) & (right > 0), np.clip(slopes[..., 1:-1], 0.0, 3.0 * np.minimum(left, right)), 0.0)
    slopes[..., 1:-1] = np.where(bad[..., None], limited, slopes[..., 1:-1])
    return values, slopes


def monotone_segment(u: np.ndarray) -> np.ndarray:
    """Make a sampled 0 -> 1 shape monotone non-decreasing, with its ends exactly 0 and 1.

    Where the samples turn back (a measured curve with a small second bump between two
    extrema, e.g. the thigh's re-flexion after heel contact), the shape is replaced by the mean
    of its running maximum and its reversed running minimum (flat over the bump), then smoothed
    with a positive binomial kernel and mirrored ends (which keeps it monotone and its end slopes
    zero) so that the flat part joins the rest without a kink. Shapes that turn back by less than
    0.1 % of their range are only clipped to be monotone.
    """
    u = np.asarray(u, dtype=float)
    clipped = np.clip(u, 0.0, 1.0)
    up = np.maximum.accumulate(clipped)
    down = np.minimum.accumulate(clipped[::-1])[::-1]
    out = np.clip(0.5 * (up + down), 0.0, 1.0)
    out[0], out[-1] = 0.0, 1.0
    out = np.maximum.accumulate(out)
    if np.max(np.abs(out - u)) > 1e-3:
        kernel = np.array([1.0, 4.0, 6.0, 4.0, 1.0]) / 16.0
        for _ in range(3):
            # Mirror padding keeps the zero end slopes and, the shape being monotone with its
            # extremes at the ends, keeps it monotone.
            padded = np.pad(out, 2, mode="reflect")
            out = np.convolve(padded, kernel, mode="valid")
            out = (out - out[0]) / (out[-1] - out[0])
        out[0], out[-1] = 0.0, 1.0
        out = np.maximum.accumulate(np.clip(out, 0.0, 1.0))
    return out


def _cubic_coefficients(values: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """Per grid interval, the coefficients (a, b, c, d) of ``u = a + b t + c t^2 + d t^3``.

    ``t`` in [0, 1] within the interval; the cubic Hermite curve with the given values and slopes
    (slopes per grid step). Shape: ``(4,) + values.shape[:-1] + (points - 1,)``.
    """
    y0, y1 = values[..., :-1], values[..., 1:]
    d0, d1 = slopes[..., :-1], slopes[..., 1:]
    return np.stack([y0, d0, 3.0 * (y1 - y0) - 2.0 * d0 - d1, 2.0 * (y0 - y1) + d0 + d1])


@functools.lru_cache(maxsize=1)
def correction_basis() -> np.ndarray:
    """The two curvature corrections as cubic pieces: array (2, 4, SEGMENT_POINTS - 1), p then q.

    ``p`` is the C2 cubic spline (on the shapes' grid, zero end slopes) through samples of
    ``(s^2 / 2) (1 - s / w)^3`` (w = `CORRECTION_SUPPORT`; 0 beyond w), scaled so that p''(0) = 1
    exactly: p(0) = p'(0) = 0, and p, p' are 0 at s = 1. ``q(s) = p(1 - s)``: q''(1) = 1.
    """
    s = np.linspace(0.0, 1.0, SEGMENT_POINTS)
    w = CORRECTION_SUPPORT
    samples = np.where(s < w, 0.5 * s * s * (1.0 - s / w) ** 3, 0.0)
    both = np.stack([samples, samples[::-1]])
    pieces = _cubic_coefficients(both, _spline_slopes(both))
    start, end = end_curvatures(pieces)
    pieces[:, 0] /= start[0]          # p''(0) = 1 (per s^2)
    pieces[:, 1] /= end[1]            # q''(1) = 1
    return np.moveaxis(pieces, 0, 1).copy()


def end_curvatures(pieces) -> tuple[np.ndarray, np.ndarray]:
    """``u''(0)`` and ``u''(1)`` (per unit s squared) of shapes given as cubic pieces (4, ..., m)."""
    pieces = np.asarray(pieces, dtype=float)
    m = pieces.shape[-1]
    return 2.0 * pieces[2, ..., 0] * m * m, (2.0 * pieces[2, ..., -1] + 6.0 * pieces[3, ..., -1]) * m * m


def _joint_targets(start: np.ndarray, end: np.ndarray, rises: np.ndarray, stiffness: np.ndarray) -> np.ndarray:
    """Acceleration at each control point (last axis): the two sides' natural ones, weighted.

    Changing a side's acceleration by ``da`` changes its shape by ``da / s`` (``s = rise / width^2``,
    the acceleration one unit of u'' gives). The target minimises the sum of the two sides' squared
    shape changes: ``(a_left s_right^2 + a_right s_left^2) / (s_left^2 + s_right^2)``. A side with a
    tiny rise (the knee's stance flexion of very slow walking, 0.01 deg) can carry almost no
    acceleration, and the target goes to its own. A monotone shape's acceleration at a control point
    has the sign of the turn there (<= 0 at a maximum: the segment before rises, the one after
    falls); the target is held to that sign (rounding can leave a flat end's curvature at -1e-12),
    and where both segments rise or both fall the point is no extremum (control points that cross at
    the very bottom of a domain) and the target is 0. It changes continuously with the control
    points, so that a changing speed adds no spike.
    """
    left, left_s = np.roll(end, 1, axis=-1), np.roll(stiffness, 1, axis=-1)   # segment k - 1 ends at point k
    left_rise = np.roll(rises, 1, axis=-1)
    wl, wr = left_s * left_s, stiffness * stiffness
    total = wl + wr
    mean = 0.5 * (left + start)
    target = np.divide(left * wr + start * wl, total, out=mean, where=total > 0)
    turn = np.sign(rises)                       # + at a minimum (the next segment rises), - at a maximum
    safe = turn * np.maximum(turn * target, 0.0)
    # Where one side's rise vanishes the target fades to 0 with its square, so that it stays smooth
    # (C1 in the rises) through an extremum that degenerates (`DEGENERATE_FADE`).
    both = left_rise * left_rise + rises * rises
    share = np.divide(np.abs(left_rise * rises), both, out=np.zeros_like(both), where=both > 0)
    return np.where(left_rise * rises > 0, 0.0, safe * share / (share + DEGENERATE_FADE))


def _monotone_scale(pieces: np.ndarray, extra: np.ndarray, steps: int = 40) -> np.ndarray:
    """Per segment (axes 1..-2), the largest scale in [0, 1] of ``extra`` keeping ``pieces + extra`` monotone."""
    bad = _pieces_decrease(pieces + extra, 1e-12)
    scale = np.ones(bad.shape)
    if not bad.any():
        return scale
    chosen_pieces, chosen_extra = pieces[:, bad], extra[:, bad]
    low, high = np.zeros(int(bad.sum())), np.ones(int(bad.sum()))
    for _ in range(steps):
        middle = 0.5 * (low + high)
        fails = _pieces_decrease(chosen_pieces + middle[None, :, None] * chosen_extra, 1e-12)
        high = np.where(fails, middle, high)
        low = np.where(fails, low, middle)
    scale[bad] = low
    return scale


def curvature_corrections(pieces, widths, rises) -> tuple[np.ndarray, np.ndarray]:
    """Amplitudes (deg) of p and q per segment that make the cycle's acceleration continuous at every control point.

    Parameters
    ----------
    pieces : array_like, shape (4, ..., K, m)
        The shapes ``u`` of the K segments in cyclic order (cubic pieces, 0 -> 1); leading axes
        (e.g. speeds) are independent cycles.
    widths : array_like, shape (..., K)
        Segment lengths (any unit of time or phase, > 0).
    rises : array_like, shape (..., K)
        Angle change over each segment, deg.

    Returns
    -------
    A0, A1 : ndarray, shape (..., K)
        With ``y = level + rise u(s) + A0 p(s) + A1 q(s)`` each side of control point k reaches one
        acceleration there, between the two sides' natural ``rise u'' / width^2`` (`_joint_targets`:
        the least change of the two shapes). Scaled down per segment where the corrected shape would turn back
        (`_monotone_scale`): then that joint keeps a (smaller) step.
    """
    pieces = np.asarray(pieces, dtype=float)
    widths, rises = np.asarray(widths, dtype=float), np.asarray(rises, dtype=float)
    u0, u1 = end_curvatures(pieces)
    squared = widths * widths
    natural_start, natural_end = rises * u0 / squared, rises * u1 / squared
    target = _joint_targets(natural_start, natural_end, rises, rises / squared)
    a0 = (target - natural_start) * squared
    a1 = (np.roll(target, -1, axis=-1) - natural_end) * squared
    basis = correction_basis()
    inverse_rise = np.divide(1.0, rises, out=np.zeros_like(rises), where=rises != 0)
    extra = ((a0 * inverse_rise)[None, ..., None] * basis[0].reshape((4,) + (1,) * a0.ndim + (-1,))
             + (a1 * inverse_rise)[None, ..., None] * basis[1].reshape((4,) + (1,) * a0.ndim + (-1,)))
    scale = _monotone_scale(pieces, extra)
    return a0 * scale, a1 * scale


def corrected_pieces(coefficients, a0, a1) -> np.ndarray:
    """Cubic pieces in deg (4, ..., K, m) with the curvature corrections ``A0 p + A1 q`` of each segment added.

    ``a0``, ``a1``: (..., K), as `curvature_corrections` gives them (leading axes: independent cycles).
    """
    a0, a1 = np.asarray(a0), np.asarray(a1)
    basis = correction_basis().reshape((2, 4) + (1,) * a0.ndim + (-1,))
    return np.asarray(coefficients, dtype=float) + a0[None, ..., None] * basis[0] + a1[None, ..., None] * basis[1]


def chain_pieces(chain: "ShapeChain", joint: str, coordinate, rotation: int) -> np.ndarray:
    """Cubic pieces (4, G, K, m) of a chain's shapes at chain positions ``coordinate`` (G,), rotated to the targets."""
    table = np.roll(chain.coefficients[joint], -rotation, axis=2)    # (4, n_templates, K, m)
    coordinate = np.asarray(coordinate, dtype=float)
    n = table.shape[1]
    if n == 1:
        return np.broadcast_to(table[:, :1], (4, coordinate.size) + table.shape[2:]).copy()
    k = np.clip(np.floor(coordinate).astype(np.int64), 0, n - 2)
    w = (coordinate - k)[None, :, None, None]
    return table[:, k] + w * (table[:, k + 1] - table[:, k])


def frac(x):
    """Fractional part ``x - floor(x)`` (faster than ``x % 1.0``)."""
    return x - np.floor(x)


def cubic_in_place(a, b, c, d, tau, out=None):
    """``a + tau (b + tau (c + tau d))`` (Horner), computed in ``d`` (no temporaries).

    Parameters
    ----------
    a, b, c, d : ndarray
        Coefficients per sample (``d`` is overwritten).
    tau : ndarray
        Position in each cubic piece, 0-1.
    out : ndarray, optional
        Where the result goes (default ``d``).

    Returns
    -------
    ndarray
        ``out`` (or ``d``).
    """
    d *= tau
    d += c
    d *= tau
    d += b
    d *= tau
    return np.add(d, a, out=d if out is None else out)


def horner(table: np.ndarray, rows, s: np.ndarray) -> np.ndarray:
    """Evaluate cubic pieces of normalised shapes at ``s`` in [0, 1].

    ``table`` is (4, shapes * (SEGMENT_POINTS - 1)); ``rows`` the first piece of each sample's
    shape.
    """
    m = SEGMENT_POINTS - 1
    x = s * m
    j = x.astype(np.int64)
    np.clip(j, 0, m - 1, out=j)
    tau = x - j
    j += rows
    a, b, c, d = (np.take(row, j) for row in table)
    return cubic_in_place(a, b, c, d, tau)


@dataclass(frozen=True)
class ShapeChain:
    """Normalised segment shapes of one gait's templates, ordered by dimensionless speed.

    Attributes
    ----------
    gait : str
    ids : tuple of str
        Template ids (``"schwartz2008/free"``, ``"hamner2013/3.0"``), slowest first.
    speed_hat : ndarray
        Dimensionless speed v / sqrt(g L) of each template.
    extrema_pct, extrema_deg : dict
        Joint -> array (n_templates, K) of the templates' own extrema, canonical order.
    values : dict
        Joint -> array (n_templates, K, SEGMENT_POINTS) of the monotone shapes ``u`` (0 -> 1), as
        smoothed by `c2_shapes`.
        Segment k runs from extremum k to extremum k + 1 (mod K).
    coefficients : dict
        Joint -> array (4, n_templates, K, SEGMENT_POINTS - 1): the cubic pieces of each shape, the
        C2 spline of `c2_shapes` (zero slope at both ends).
    """

    gait: str
    ids: tuple
    speed_hat: np.ndarray
    extrema_pct: dict
    extrema_deg: dict
    values: dict
    coefficients: dict

    @classmethod
    def from_dict(cls, gait: str, block: dict) -> "ShapeChain":
        """Build from the ``gaits -> <gait>`` block of `template_shapes` output."""
        templates = sorted(block["templates"], key=lambda t: t["dimensionless_speed"])
        if not templates:
            raise InputValueError(f"no {gait} templates")
        values, coefficients, e_pct, e_deg = {}, {}, {}, {}
        for joint, names in JOINT_EXTREMA.items():
            shapes = []
            pct, deg = [], []
            for template in templates:
                entry = template["joints"][joint]
                by_name = {e["name"]: e for e in entry["extrema"]}
                pct.append([by_name[n]["pct"] for n in names])
                deg.append([by_name[n]["deg"] for n in names])
                segments = np.asarray(entry["segments"], dtype=float)
                if segments.shape != (len(names), SEGMENT_POINTS):
                    raise InputValueError(
                        f"template {template['id']} {joint}: segments must be {len(names)} x {SEGMENT_POINTS}"
                    )
                shapes.append(np.array([monotone_segment(row) for row in segments]))
            shapes, slopes = c2_shapes(np.asarray(shapes))
            values[joint] = shapes
            coefficients[joint] = _cubic_coefficients(shapes, slopes)
            e_pct[joint] = np.asarray(pct, dtype=float)
            e_deg[joint] = np.asarray(deg, dtype=float)
        return cls(gait, tuple(t["id"] for t in templates),
                   np.asarray([t["dimensionless_speed"] for t in templates], dtype=float),
                   e_pct, e_deg, values, coefficients)

    def coordinate(self, speed_hat) -> np.ndarray:
        """Position along the chain (0 = slowest template), clamped at the ends.

        Between the templates k and k + 1 it is ``k + blend_weight(x)`` with ``x`` the fraction of
        the way in dimensionless speed: continuous with continuous slope and curvature (both zero
        at each template), so that accelerating through a template's speed makes no step in angular
        velocity or acceleration.
        """
        if self.speed_hat.size == 1:
            return np.zeros(np.shape(speed_hat))
        linear = np.interp(speed_hat, self.speed_hat, np.arange(self.speed_hat.size, dtype=float))
        k = np.minimum(np.floor(linear), self.speed_hat.size - 2)
        return k + blend_weight(linear - k)

    def hip_flexion_share(self, speed_hat) -> np.ndarray:
        """Share of the thigh range in flexion, ``flex / (flex - ext)``, blended like the shapes."""
        deg = self.extrema_deg["hip"]
        share = deg[:, 0] / (deg[:, 0] - deg[:, 1])
        return np.interp(self.coordinate(speed_hat), np.arange(share.size), share)

    def mean_pct(self, joint: str) -> np.ndarray:
        """Circular mean over the templates of each extremum's % cycle."""
        angle = self.extrema_pct[joint] * (2 * np.pi / 100.0)
        return (np.angle(np.exp(1j * angle).mean(axis=0)) * 100.0 / (2 * np.pi)) % 100.0

    def blended(self, joint: str, coord: float) -> np.ndarray:
        """Cubic pieces (4, K * (SEGMENT_POINTS - 1)) of the shapes blended at chain position ``coord``."""
        table = self.coefficients[joint]
        n = table.shape[1]
        if n == 1:
            out = table[:, 0]
        else:
            k = min(max(int(math.floor(coord)), 0), n - 2)
            w = float(coord) - k
            out = table[:, k] + w * (table[:, k + 1] - table[:, k])
        return np.ascontiguousarray(out.reshape(4, -1))

    def evaluate(self, joint: str, segment: np.ndarray, s: np.ndarray, coord) -> np.ndarray:
        """Shape ``u`` of template segment ``segment`` at ``s``, blended at chain position ``coord``.

        Arrays of one shape; ``coord`` may be a scalar.
        """
        table = self.coefficients[joint]
        n, k_count, m = table.shape[1:]
        if n == 1 or np.ndim(coord) == 0:
            return horner(self.blended(joint, float(coord)), segment * m, s)
        flat = table.reshape(4, -1)
        k = np.minimum(np.floor(coord).astype(np.int64), n - 2)
        w = coord - k
        x = s * m
        j = x.astype(np.int64)
        np.clip(j, 0, m - 1, out=j)
        tau = x - j
        j += (k * k_count + segment) * m
        upper_offset = k_count * m
        coef = []
        for row in flat:
            low = np.take(row, j)
            low += w * (np.take(row, j + upper_offset) - low)
            coef.append(low)
        return cubic_in_place(*coef, tau)

    def subset(self, exclude=()) -> "ShapeChain":
        """The chain without the templates whose ids are in ``exclude`` (for leave-one-out)."""
        keep = [i for i, t in enumerate(self.ids) if t not in set(exclude)]
        if not keep:
            raise InputValueError("no template left")
        return ShapeChain(self.gait, tuple(self.ids[i] for i in keep), self.speed_hat[keep],
                          {j: v[keep] for j, v in self.extrema_pct.items()},
                          {j: v[keep] for j, v in self.extrema_deg.items()},
                          {j: v[keep] for j, v in self.values.items()},
                          {j: v[:, keep] for j, v in self.coefficients.items()})


@dataclass(frozen=True)
class TemplateLibrary:
    """Shape chains per gait, and where they came from."""

    chains: dict
    origin: str
    document: dict = field(repr=False, default=None)

    @classmethod
    def from_dict(cls, document: dict, *, origin: str = "document") -> "TemplateLibrary":
        """Build from a `template_shapes` dict (as embedded in the coefficient JSON)."""
        if document.get("format") != TEMPLATES_FORMAT:
            raise InputValueError(f"templates: format must be {TEMPLATES_FORMAT!r}")
        if int(str(document.get("version", "0")).split(".")[0]) != int(TEMPLATES_VERSION.split(".")[0]):
            raise InputValueError(f"templates: version {document.get('version')} is not {TEMPLATES_VERSION}")
        if int(document["segment_points"]) != SEGMENT_POINTS:
            raise InputValueError(f"templates: segment_points must be {SEGMENT_POINTS}")
        chains = {gait: ShapeChain.from_dict(gait, block) for gait, block in document["gaits"].items()}
        return cls(chains, origin, document)

    def chain(self, gait: str) -> ShapeChain:
        """The chain of one gait; `InputValueError` if the library has none."""
        if gait not in self.chains:
            raise InputValueError(f"no {gait} templates; have {', '.join(self.chains)}")
        return self.chains[gait]




def load_templates(model) -> TemplateLibrary:
    """Templates from a model's coefficient document (``document[TEMPLATES_KEY]``).

    Parameters
    ----------
    model : GaitModel or dict
        A `GaitModel` or its document.

    Returns
    -------
    TemplateLibrary

    Raises
    ------
    InputValueError
        The document has no templates.
    """
    document = model if isinstance(model, dict) else getattr(model, "document", None) or {}
    if TEMPLATES_KEY not in document:
        raise InputValueError(
            f"the coefficient file has no {TEMPLATES_KEY}; the template planner needs them "
            "(use method='smootherstep', or a coefficient file written by gaitdata export)"
        )
    return _library_from_document(document)


#: Template libraries built from recently loaded documents, newest last (identity of the document).
_LIBRARIES: list[tuple[dict, TemplateLibrary]] = []


def _library_from_document(document: dict) -> TemplateLibrary:
    for known, library in _LIBRARIES:
        if known is document:
            return library
    library = TemplateLibrary.from_dict(document[TEMPLATES_KEY], origin="coefficient JSON")
    _LIBRARIES.append((document, library))
    del _LIBRARIES[:-4]
    return library
