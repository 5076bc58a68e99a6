"""Monotone and centred cubic Hermite interpolation: no overshoot, C1, exact integrals, linearity."""

from __future__ import annotations

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitdata.scaling import trapezoid
from gaitdata.trajectory import hermite


@settings(max_examples=50, deadline=None)
@given(st.lists(st.floats(0.0, 10.0), min_size=2, max_size=12),
       st.lists(st.floats(0.01, 5.0), min_size=11, max_size=11))
def test_monotone_interpolant_stays_between_neighbouring_rows(values, steps):
    """Fritsch-Butland slopes: between two rows the curve never leaves their range (no speed < 0)."""
    y = np.asarray(values)
    x = np.concatenate([[0.0], np.cumsum(steps[: y.size - 1])])
    slopes = hermite.monotone_slopes(x, y)
    fine = np.linspace(x[0], x[-1], 4001)
    v = hermite.hermite_value(x, y, slopes, fine)
    k = np.clip(np.searchsorted(x, fine, side="right") - 1, 0, x.size - 2)
    lo, hi = np.minimum(y[k], y[k + 1]), np.maximum(y[k], y[k + 1])
    assert (v >= lo - 1e-12).all() and (v <= hi + 1e-12).all()
    assert slopes[0] == 0.0 and slopes[-1] == 0.0  # held before the first and after the last row


def test_c1_at_the_rows_and_exact_at_them():
    """Values at the rows are the rows'; the first derivative is continuous across every row."""
    x = np.array([0.0, 0.5, 1.9, 6.0])
    y = np.array([0.0, 0.0, 1.389, 1.389])
    slopes = hermite.monotone_slopes(x, y)
    np.testing.assert_allclose(hermite.hermite_value(x, y, slopes, x), y, atol=1e-15)
    eps = 1e-9
    for row in x[1:-1]:
        left, _ = hermite.hermite_derivatives(x, y, slopes, np.array([row - eps]))
        right, _ = hermite.hermite_derivatives(x, y, slopes, np.array([row + eps]))
        assert left[0] == pytest.approx(right[0], abs=1e-6)
    # Flat neighbours: the S-curve 3 s^2 - 2 s^3 between the two middle rows (peak slope 1.5 x mean).
    first, _ = hermite.hermite_derivatives(x, y, slopes, np.array([1.2]))
    assert first[0] == pytest.approx(1.5 * 1.389 / 1.4, rel=1e-12)


def test_integral_is_exact_for_the_cubic():
    """The integral of a cubic with zero end slopes is the trapezoid of its ends; held ends add v x t."""
    x = np.array([1.0, 3.0])
    y = np.array([2.0, 4.0])
    slopes = np.zeros(2)
    assert hermite.hermite_integral(x, y, slopes, np.array([3.0]))[0] == pytest.approx(6.0, rel=1e-14)
    assert hermite.hermite_integral(x, y, slopes, np.array([5.0]))[0] == pytest.approx(6.0 + 8.0, rel=1e-14)
    assert hermite.hermite_integral(x, y, slopes, np.array([0.0]))[0] == pytest.approx(-2.0, rel=1e-14)
    fine = np.linspace(1.0, 2.3, 200001)
    numeric = trapezoid(hermite.hermite_value(x, y, slopes, fine), fine)
    assert hermite.hermite_integral(x, y, slopes, np.array([2.3]))[0] == pytest.approx(numeric, rel=1e-9)


def test_centred_slopes_are_linear_in_the_values_and_exact_for_parabolas():
    """The planner's tables need interp(a - b) = interp(a) - interp(b); a parabola's slopes are exact
    at every inner node, and at a break node each side keeps its own curvature.
    """
    rng = np.random.default_rng(3)
    x = np.sort(rng.uniform(0.0, 3.0, 30))
    a, b = rng.normal(size=(2, 30))
    np.testing.assert_allclose(hermite.centred_slopes(x, a - b),
                               hermite.centred_slopes(x, a) - hermite.centred_slopes(x, b), atol=1e-12)
    parabola = 2.0 * x ** 2 - x
    np.testing.assert_allclose(hermite.centred_slopes(x, parabola)[1:-1], 4.0 * x[1:-1] - 1.0, rtol=1e-9, atol=1e-9)
    # A C1 function whose curvature steps at x = 1 (0 left, 2 right): the break node gets the exact slope.
    grid = np.linspace(0.0, 2.0, 21)
    kinked = np.where(grid < 1.0, grid, grid + (grid - 1.0) ** 2)
    at_one = int(np.argmin(np.abs(grid - 1.0)))
    assert hermite.centred_slopes(grid, kinked, breaks=[at_one])[at_one] == pytest.approx(1.0, abs=1e-12)
    assert hermite.centred_slopes(grid, kinked)[at_one] != pytest.approx(1.0, abs=1e-3)


def test_the_derivatives_outside_the_nodes_are_zero():
    """Outside its first and last node the Hermite curve is held flat: first and second derivatives 0."""
    x = np.array([0.0, 1.0, 2.0])
    first, second = hermite.hermite_derivatives(x, np.array([0.0, 1.0, 0.0]), np.array([1.0, 0.0, -1.0]),
                                                np.array([-0.5, 0.5, 2.5]))
    assert first[0] == first[2] == second[0] == second[2] == 0.0 and second[1] != 0.0


def _searchsorted_interval(x_nodes, x):
    """The interval a time lies in by bisection: the last node at or before it, clipped to 0 .. n - 2."""
    return np.clip(np.searchsorted(x_nodes, x, side="right") - 1, 0, x_nodes.size - 2)


@settings(max_examples=40, deadline=None)
@given(st.lists(st.floats(0.001, 5.0), min_size=1, max_size=10), st.floats(-3.0, 3.0),
       st.lists(st.floats(0.0, 4.0), min_size=11, max_size=11))
def test_the_interval_evaluated_in_is_the_bisection_s_or_the_next_at_its_node(steps, origin, values):
    """The interval is searchsorted's, or the next one where x rounds onto its first node (value: that node's)."""
    x = origin + np.concatenate([[0.0], np.cumsum(steps)])
    y = np.asarray(values[: x.size])
    slopes = hermite.monotone_slopes(x, y)
    probes = np.concatenate([np.linspace(x[0] - 1.0, x[-1] + 1.0, 301), x, np.nextafter(x, -np.inf),
                             np.nextafter(x, np.inf)])
    value, interval = hermite.hermite_value_in_interval(x, y, slopes, probes)
    assert np.array_equal(value, hermite.hermite_value(x, y, slopes, probes))
    bisection = _searchsorted_interval(x, probes)
    moved = interval != bisection
    assert (interval[moved] == bisection[moved] + 1).all()
    assert np.array_equal(value[moved], y[interval[moved]])


def test_one_node_has_no_interval():
    """A single node: the value held everywhere, and no interval."""
    value, interval = hermite.hermite_value_in_interval(np.array([2.0]), np.array([1.5]), np.zeros(1),
                                                        np.array([0.0, 5.0]))
    assert interval is None and np.array_equal(value, [1.5, 1.5])
