"""Uncertainty that counts units, and model selection by leave-one-unit-out error."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from gaitdata.pipeline.fitting import (
    fit_by_cross_validation,
    fit_polynomial,
    fit_pooled_or_population_term,
    leave_one_unit_out_rmse,
    prediction_interval,
    unit_covariance,
)


def _noisy_line(seed: int, n: int = 12):
    rng = np.random.default_rng(seed)
    x = np.linspace(0.2, 1.0, n)
    return x, 1.0 + 2.0 * x + rng.normal(0, 0.1, n)


def test_one_point_per_unit_gives_the_ordinary_covariance():
    x, y = _noisy_line(0)
    fit = fit_polynomial(x, y, degree=1)
    np.testing.assert_allclose(unit_covariance(fit, x, np.arange(x.size)), fit.covariance, rtol=1e-12)


def test_copies_of_a_subject_do_not_narrow_the_clustered_covariance():
    """With k identical copies of each subject's point, the point-level covariance shrinks about k-fold, the
    clustered one is the heteroscedasticity-robust covariance of the unique points (x the CR1 factor).
    """
    x, y = _noisy_line(1)
    k = 4
    xs, ys, units = np.repeat(x, k), np.repeat(y, k), np.repeat(np.arange(x.size), k)
    many = fit_polynomial(xs, ys, degree=1)
    single = fit_polynomial(x, y, degree=1)
    design = np.column_stack([np.ones_like(x), x])
    bread = np.linalg.inv(design.T @ design)
    hc0 = bread @ (design.T * single.residuals**2) @ design @ bread
    g, n, p = x.size, xs.size, 2
    expected = hc0 * g / (g - 1) * (n - 1) / (n - p)
    np.testing.assert_allclose(unit_covariance(many, xs, units), expected, rtol=1e-10)
    assert many.covariance[1, 1] < single.covariance[1, 1] / (k - 1)


def test_prediction_half_width_is_t_times_the_root_of_both_variances():
    x, y = _noisy_line(2)
    fit = fit_polynomial(x, y, degree=1)
    interval = prediction_interval(fit, x, np.arange(x.size))
    assert interval.dof == x.size - 2 and interval.units == "subjects"
    assert interval.t_quantile == pytest.approx(stats.t.ppf(0.975, x.size - 2))
    at = 0.7
    v = np.array([1.0, at])
    expected = interval.t_quantile * np.sqrt(interval.residual_sd**2 + v @ interval.covariance @ v)
    assert interval.half_width(at)[0] == pytest.approx(expected, rel=1e-12)
    assert interval.residual_sd == pytest.approx(fit.residual_se, rel=1e-12)
    entry = interval.to_json()
    assert set(entry) == {"level", "t_quantile", "dof", "residual_sd", "covariance", "n_units", "units", "method",
                          "interval_for"}
    assert entry["interval_for"] == "a new person"


def test_degrees_of_freedom_count_units_not_points():
    """Five subjects measured at four speeds each: t has 5 - 2 degrees of freedom, not 20 - 2."""
    rng = np.random.default_rng(3)
    x = np.tile([0.6, 0.9, 1.2, 1.5], 5)
    units = np.repeat(list("abcde"), 4)
    y = 0.5 * x + np.repeat(rng.normal(0, 0.05, 5), 4) + rng.normal(0, 0.01, x.size)
    interval = prediction_interval(fit_polynomial(x, y, degree=1), x, units)
    assert interval.dof == 3 and interval.n_units == 5
    assert interval.t_quantile == pytest.approx(stats.t.ppf(0.975, 3))


def test_leave_one_unit_out_error_by_hand():
    """Constant fit of (0, 0, 3): left-out predictions 1.5, 1.5, 0, errors 1.5, 1.5, -3."""
    rmse = leave_one_unit_out_rmse([0.0, 1.0, 2.0], [0.0, 0.0, 3.0], ["a", "b", "c"], degree=0)
    assert rmse == pytest.approx(np.sqrt((1.5**2 + 1.5**2 + 9.0) / 3))
    # all points of a unit leave together: with two units a line is predicted from one unit alone
    assert np.isnan(leave_one_unit_out_rmse([0.0, 1.0, 2.0, 3.0], [0, 1, 2, 3], ["a", "a", "b", "b"], degree=2))


def test_cross_validation_keeps_curvature_only_where_it_predicts():
    x = np.linspace(0.2, 1.0, 7)
    line = fit_by_cross_validation(x, 1.0 + 2.0 * x, np.arange(7), degrees=(1, 2))
    assert line.degree == 1  # the quadratic is no better on a straight line: the simpler form stays
    curve = fit_by_cross_validation(x, 1.0 + 2.0 * x + 3.0 * x**2, np.arange(7), degrees=(1, 2))
    assert curve.degree == 2 and curve.cv_rmse[2] < 1e-9 < curve.cv_rmse[1]


def test_population_term_removes_the_other_population_s_level():
    """Adults on y = 1 + 2x, children 0.5 higher at equal x: the term recovers the adults' line exactly."""
    xa = np.linspace(0.3, 0.8, 8)
    xc = np.linspace(0.1, 0.7, 5)
    x = np.r_[xa, xc]
    y = 1.0 + 2.0 * x + np.r_[np.zeros(8), np.full(5, 0.5)]
    units = [f"adult{i}" for i in range(8)] + [f"child{i}" for i in range(5)]
    other = np.r_[np.zeros(8), np.ones(5)]
    fit = fit_pooled_or_population_term(x, y, units, other)
    assert fit.form == "population term" and fit.degree == 1
    np.testing.assert_allclose(fit.fit.coefficients, [1.0, 2.0], atol=1e-10)
    assert fit.other_offset == pytest.approx(0.5)
    assert fit.cv_rmse[("population term", 1)] < 1e-9 < fit.cv_rmse[("pooled", 1)]
    # with no offset the simpler pooled line is kept
    same = fit_pooled_or_population_term(x, 1.0 + 2.0 * x, units, other)
    assert same.form == "pooled" and same.degree == 1
