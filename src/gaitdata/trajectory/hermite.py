"""Monotone piecewise-cubic Hermite interpolation: slopes, coefficients, values, derivatives, integrals.

One rule serves two axes: speed against time in a speed profile (`gaitdata.trajectory.profiles`)
and the planner's tables against speed (`gaitdata.trajectory.layout`). Both need the same two
properties: the interpolant is C1 (continuous first derivative, so that a joint's angular
velocity has no step where the speed profile has a corner, or where a sample crosses a grid
node), and it never overshoots the data (no speed below 0 or above the rows' speeds; no control
point moving outside its neighbours' range), which the Fritsch-Butland slopes guarantee.
"""

from __future__ import annotations

import numpy as np

__all__ = ["monotone_slopes", "centred_slopes", "cubic_coefficients", "hermite_value", "hermite_value_in_interval",
           "hermite_derivatives", "hermite_integral"]


def monotone_slopes(x, y) -> np.ndarray:
    """Node slopes of the monotone C1 cubic through ``(x, y)``, zero at both ends.

    Inside, the weighted harmonic mean of the two neighbouring secants (Fritsch and Butland 1984,
    the rule of SciPy's ``PchipInterpolator``), zero where the secants differ in sign or one of
    them is zero (a turning or flat point stays a turning or flat point); at both ends zero, so
    that the curve joins a constant continuation (a profile held before its first and after its
    last row) without a corner.

    Parameters
    ----------
    x : array_like, shape (n,)
        Strictly increasing abscissae.
    y : array_like, shape (..., n)
        Values (the last axis runs along ``x``).

    Returns
    -------
    ndarray, shape (..., n)
        dy/dx at the nodes.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    slopes = np.zeros(y.shape)
    if x.size < 3:
        return slopes
    h = np.diff(x)
    secant = np.diff(y, axis=-1) / h
    left, right = secant[..., :-1], secant[..., 1:]
    w1 = 2.0 * h[1:] + h[:-1]
    w2 = h[1:] + 2.0 * h[:-1]
    same_sign = (left * right) > 0
    with np.errstate(divide="ignore", invalid="ignore"):
        harmonic = (w1 + w2) / (w1 / left + w2 / right)
    slopes[..., 1:-1] = np.where(same_sign, harmonic, 0.0)
    return slopes


def centred_slopes(x, y, breaks=()) -> np.ndarray:
    """Node slopes of the C1 cubic through ``(x, y)``: the three-point derivative, one-sided at the ends.

    Unlike `monotone_slopes` these are *linear* in ``y``: the interpolant of a difference of two
    tables is the difference of their interpolants, which the planner's tables need (a segment's
    start plus its length is the next segment's start, exactly). The grid is fine enough that
    the overshoot this allows is far below the values' own precision.

    Parameters
    ----------
    x : array_like, shape (n,), n >= 2
        Strictly increasing abscissae.
    y : array_like, shape (..., n)
    breaks : sequence of int
        Nodes where the data's curvature may step (where a rule changes: the lowest speed, the
        ends of a domain or of the walk -> run band): the slope there is the mean of the two
        one-sided three-point derivatives, so that each side's curvature is its own and the step
        stays at the node instead of being spread over the intervals either side.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    h = np.diff(x)
    secant = np.diff(y, axis=-1) / h
    slopes = np.empty(y.shape)
    slopes[..., 0], slopes[..., -1] = secant[..., 0], secant[..., -1]
    if x.size > 2:
        left, right = h[:-1], h[1:]
        # The derivative of the parabola through three nodes, at the middle one.
        slopes[..., 1:-1] = (secant[..., :-1] * right + secant[..., 1:] * left) / (left + right)
    for i in breaks:
        if 2 <= i <= x.size - 3:
            # one-sided: the parabola through i - 2, i - 1, i (and through i, i + 1, i + 2) at node i
            curvature_left = (secant[..., i - 1] - secant[..., i - 2]) / (h[i - 1] + h[i - 2])
            from_left = secant[..., i - 1] + curvature_left * h[i - 1]
            from_right = secant[..., i] - (secant[..., i + 1] - secant[..., i]) * h[i] / (h[i] + h[i + 1])
            slopes[..., i] = 0.5 * (from_left + from_right)
    return slopes


def cubic_coefficients(y, slopes, h) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Per interval, ``c1, c2, c3`` of ``y_i + c1 s + c2 s^2 + c3 s^3`` in the interval's fraction ``s``.

    Parameters
    ----------
    y, slopes : ndarray, shape (..., n)
        Values and slopes (per unit of x) at the nodes.
    h : ndarray, shape (n - 1,)
        Interval lengths.
    """
    delta = np.diff(y, axis=-1)
    m0 = slopes[..., :-1] * h
    m1 = slopes[..., 1:] * h
    return m0, 3.0 * delta - 2.0 * m0 - m1, m0 + m1 - 2.0 * delta


def hermite_value(x_nodes, y, slopes, x, coefficients=None) -> np.ndarray:
    """The cubic Hermite interpolant at ``x``; held at the end values outside ``x_nodes``.

    Parameters
    ----------
    x_nodes, y, slopes : ndarray, shape (n,)
    x : array_like
    coefficients : tuple of ndarray, optional
        `cubic_coefficients` of the nodes, if already computed.
    """
    return hermite_value_in_interval(x_nodes, y, slopes, x, coefficients)[0]


def hermite_value_in_interval(x_nodes, y, slopes, x, coefficients=None) -> tuple[np.ndarray, np.ndarray | None]:
    """`hermite_value` at ``x`` and the interval of each ``x`` it was evaluated in (None for one node).

    The interval is ``searchsorted(x_nodes, x, side="right") - 1`` clipped to ``0 .. n - 2``, or the
    next one where ``x`` lies within rounding below its node (the fraction rounds up to 1).
    """
    x = np.asarray(x, dtype=float)
    if x_nodes.size == 1:
        return np.full(x.shape, float(y[0])), None
    index, s = _position(x_nodes, x)
    if coefficients is None:
        coefficients = cubic_coefficients(y, slopes, np.diff(x_nodes))
    c1, c2, c3 = coefficients
    # y + s (c1 + s (c2 + s c3)), in place (the same products and sums)
    value = c3.take(index)
    value *= s
    value += c2.take(index)
    value *= s
    value += c1.take(index)
    value *= s
    value += y.take(index)
    return value, index


def hermite_derivatives(x_nodes, y, slopes, x) -> tuple[np.ndarray, np.ndarray]:
    """First and second derivatives (per unit of x) of the interpolant at ``x`` (0 outside the nodes)."""
    x = np.asarray(x, dtype=float)
    if x_nodes.size == 1:
        return np.zeros(x.shape), np.zeros(x.shape)
    index, s, h = _locate(x_nodes, x)
    c1, c2, c3 = (c[index] for c in cubic_coefficients(y, slopes, np.diff(x_nodes)))
    inside = (x >= x_nodes[0]) & (x <= x_nodes[-1])
    first = np.where(inside, (c1 + s * (2.0 * c2 + 3.0 * s * c3)) / h, 0.0)
    second = np.where(inside, (2.0 * c2 + 6.0 * s * c3) / (h * h), 0.0)
    return first, second


def hermite_integral(x_nodes, y, slopes, x) -> np.ndarray:
    """Integral of the interpolant from ``x_nodes[0]`` to ``x`` (the held ends included)."""
    x = np.asarray(x, dtype=float)
    if x_nodes.size == 1:
        return float(y[0]) * (x - x_nodes[0])
    h_all = np.diff(x_nodes)
    c1, c2, c3 = cubic_coefficients(y, slopes, h_all)
    whole = h_all * (y[:-1] + c1 / 2.0 + c2 / 3.0 + c3 / 4.0)
    before = np.concatenate([[0.0], np.cumsum(whole)])
    index, s, h = _locate(x_nodes, x)
    part = h * s * (y[index] + s * (c1[index] / 2.0 + s * (c2[index] / 3.0 + s * c3[index] / 4.0)))
    below = np.minimum(x - x_nodes[0], 0.0) * y[0]
    above = np.maximum(x - x_nodes[-1], 0.0) * y[-1]
    return before[index] + part + below + above


def _locate(x_nodes: np.ndarray, x: np.ndarray):
    """Interval of each ``x`` (clipped to the first and last), its fraction in it (clipped to 0-1), length."""
    index, s = _position(x_nodes, x)
    return index, s, x_nodes[index + 1] - x_nodes[index]


def _position(x_nodes: np.ndarray, x: np.ndarray):
    """Interval of each ``x`` (clipped to the first and last) and its fraction in it (clipped to 0-1)."""
    # The fractional node number by linear interpolation: interval and fraction in one pass.
    position = np.interp(x, x_nodes, np.arange(x_nodes.size, dtype=float))
    index = np.minimum(position.astype(np.int64), x_nodes.size - 2)
    position -= index
    return index, position
