"""Model selection by cross-validation over units: the degree, and pooling versus a population term.

With a handful of units (5 speed groups, 5 runners, 9 walkers) a partial F-test on the points
keeps a line whose residuals are systematic, or a quadratic that bends just outside the data;
leave-one-unit-out error asks the question that matters: how well is a new subject predicted.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polynomial import PolynomialFit, fit_polynomial, t_quantile
from .uncertainty import (
    PREDICTION_LEVEL,
    PredictionInterval,
    cluster_covariance,
    design_matrix,
    prediction_interval,
)

__all__ = ["leave_one_unit_out_rmse", "CrossValidatedFit", "fit_by_cross_validation", "CANDIDATE_FORMS",
           "OFFSET_ALPHA", "OffsetTest", "population_offset_test", "PopulationFit", "fit_pooled_or_population_term"]


def leave_one_unit_out_rmse(x, y, units, *, degree: int) -> float:
    """RMS error of predicting every unit's points from a fit to the other units (leave one unit out).

    Parameters
    ----------
    x, y : array_like
    units : array_like
        Unit label (subject, group) of each point; all points of a unit are left out together.
    degree : int
        Polynomial degree.

    Returns
    -------
    float
        In y's unit; NaN when some training set has too few points or distinct x for the degree.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    labels = np.asarray(units).astype(str)
    errors = []
    for unit in np.unique(labels):
        train = labels != unit
        if np.unique(x[train]).size < degree + 1:
            return float("nan")
        fit = fit_polynomial(x[train], y[train], degree=degree)
        errors.extend(fit(x[~train]) - y[~train])
    return float(np.sqrt(np.mean(np.square(errors))))


@dataclass(frozen=True)
class CrossValidatedFit:
    """The fit of the degree with the lowest leave-one-unit-out error, and the evidence.

    Attributes
    ----------
    fit : PolynomialFit
        Fit of the chosen degree to all points.
    cv_rmse : dict
        Degree -> leave-one-unit-out RMS error (y's unit).
    prediction : PredictionInterval
        For a new unit (subject or group), counting units.
    """

    fit: PolynomialFit
    cv_rmse: dict
    prediction: PredictionInterval

    @property
    def degree(self) -> int:
        """Degree of the chosen fit."""
        return self.fit.degree

    def selection_text(self) -> str:
        """One line: the candidates' leave-one-out errors and the choice."""
        errors = ", ".join(f"degree {d}: {e:.4g}" for d, e in sorted(self.cv_rmse.items()))
        return f"degree {self.degree} by leave-one-{self.prediction.units[:-1]}-out RMS error ({errors})"


def fit_by_cross_validation(x, y, units, *, degrees=(0, 1, 2), unit_kind: str = "subjects",
                            residual_sd: float | None = None, residual_dof: int | None = None,
                            tolerance: float = 0.02) -> CrossValidatedFit:
    """Choose the degree by leave-one-unit-out error; a higher degree must be better by ``tolerance``.

    A higher degree is kept only when its leave-one-unit-out RMS error is lower than the best lower
    degree's by more than the fraction ``tolerance`` (2 %): with a handful of units a quadratic
    that is better by a hair is noise, not curvature. Degrees the data cannot support (too few
    distinct x in some training set) are skipped.

    Parameters
    ----------
    x, y, units : array_like
        Points and the unit (subject, group) of each.
    degrees : sequence of int
        Candidates.
    unit_kind : {"subjects", "groups"}
    residual_sd, residual_dof : optional
        Passed to `prediction_interval` (e.g. published SDs when the points are group means).
    """
    errors = {d: leave_one_unit_out_rmse(x, y, units, degree=d) for d in degrees}
    errors = {d: e for d, e in errors.items() if np.isfinite(e)}
    if not errors:
        raise ValueError("no candidate degree can be cross-validated on these points")
    chosen = min(errors)
    for d in sorted(errors):
        if errors[d] < errors[chosen] * (1.0 - tolerance):
            chosen = d
    fit = fit_polynomial(x, y, degree=chosen)
    prediction = prediction_interval(fit, x, units, unit_kind=unit_kind, residual_sd=residual_sd,
                                     residual_dof=residual_dof)
    return CrossValidatedFit(fit, errors, prediction)


#: Candidate forms of `fit_pooled_or_population_term`, simplest first: (form, degree).
CANDIDATE_FORMS = (("pooled", 1), ("pooled", 2), ("population term", 1), ("population term", 2))
#: Two-sided level of the test of the other population's offset: where it is significant the
#: populations are not pooled.
OFFSET_ALPHA = 0.05


@dataclass(frozen=True)
class OffsetTest:
    """The other population's offset from the main one's curve (same degree), and its test.

    ``offset`` (other - main at equal x, in y's unit) with ``se`` its CR1 cluster-robust standard
    error by unit (subject or group), ``t = offset / se`` with ``dof`` = units - 1, two-sided
    ``p_value``; ``significant`` at ``alpha``.
    """

    degree: int
    offset: float
    se: float
    t: float
    dof: int
    p_value: float
    alpha: float
    n_units: int

    @property
    def significant(self) -> bool:
        """Whether the offset differs from 0 at ``alpha`` (two-sided)."""
        return bool(self.p_value < self.alpha)

    def text(self, unit: str = "") -> str:
        """One line: offset, SE, t, dof, p and the verdict."""
        unit = f" {unit}" if unit else ""
        verdict = "significant" if self.significant else "not significant"
        return (f"children - adults = {self.offset:+.4g}{unit} (SE {self.se:.3g}, cluster-robust CR1 by subject/group "
                f"over {self.n_units} units; t = {self.t:+.2f} with {self.dof} dof, p = {self.p_value:.3g}: "
                f"{verdict} at {self.alpha:g}; same degree {self.degree} with a population term)")

    def to_json(self) -> dict:
        """The entry's ``children_offset``."""
        return {"degree": self.degree, "offset": self.offset, "se": self.se, "t": self.t, "dof": self.dof,
                "p_value": self.p_value, "alpha": self.alpha, "significant": self.significant,
                "n_units": self.n_units,
                "test": "two-sided t of the population term, CR1 cluster-robust SE by unit, dof = units - 1"}


def population_offset_test(x, y, units, other, *, degree: int, alpha: float = OFFSET_ALPHA) -> OffsetTest:
    """Test the other population's offset: the curve of ``degree`` plus a population term, cluster-robust by unit.

    Parameters
    ----------
    x, y : array_like
        Points of both populations.
    units : array_like
        Unit (subject or group) of each point: the clusters.
    other : array_like of bool
        True for the other population's points.
    degree : int
    alpha : float
        Two-sided level.
    """
    from scipy import stats

    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    other = np.asarray(other, dtype=float)
    design, coefficients = _solve(x, y, degree, other, "population term")
    covariance = cluster_covariance(design, y - design @ coefficients, units)
    offset, se = float(coefficients[-1]), float(np.sqrt(covariance[-1, -1]))
    n_units = int(np.unique(np.asarray(units).astype(str)).size)
    dof = max(n_units - 1, 1)
    t = offset / se if se > 0 else float("inf") * np.sign(offset)
    p_value = float(2.0 * stats.t.sf(abs(t), dof)) if np.isfinite(t) else 0.0
    return OffsetTest(degree, offset, se, float(t), dof, p_value, alpha, n_units)


@dataclass(frozen=True)
class PopulationFit:
    """A curve of the main population fitted with, or with a term for, another population's points.

    ``form``: ``"pooled"`` (one curve through both populations' points) or ``"population term"``
    (one curve shape, the other population offset by ``other_offset``: its level does not enter the
    main population's curve, its shape does where the main population has no points). ``fit`` is the
    main population's curve (coefficients and their covariance; residuals of all points).
    ``cv_rmse``: (form, degree) -> leave-one-unit-out RMS error over the MAIN population's units.
    ``offset_test``: the other population's offset at the chosen degree (`population_offset_test`);
    a pooled form is a candidate only where that test is not significant.
    """

    fit: PolynomialFit
    form: str
    other_offset: float
    cv_rmse: dict
    prediction: PredictionInterval
    main_range: tuple
    offset_test: OffsetTest | None = None

    @property
    def degree(self) -> int:
        """Degree of the chosen curve."""
        return self.fit.degree

    def selection_text(self) -> str:
        """One line: every candidate's leave-one-out error and the choice."""
        errors = ", ".join(f"{f} {d}: {e:.4g}" for (f, d), e in self.cv_rmse.items())
        return (f"{self.form}, degree {self.degree}, chosen by leave-one-unit-out RMS error over the main "
                f"population's units ({errors}) among the forms the offset test allows (pooled only where the "
                f"other population's offset is not significant at {OFFSET_ALPHA:g})")


def _solve(x, y, degree: int, other, form: str):
    design = design_matrix(x, degree, other if form == "population term" else None)
    coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
    return design, coefficients


def _population_cv(x, y, units, other, form: str, degree: int) -> float:
    labels = np.asarray(units).astype(str)
    main_units = np.unique(labels[other == 0])
    errors = []
    for unit in main_units:
        train = labels != unit
        if np.unique(x[train & (other == 0)]).size < 2:
            return float("nan")
        _, coefficients = _solve(x[train], y[train], degree, other[train], form)
        test = ~train
        errors.extend(design_matrix(x[test], degree, other[test] if form == "population term" else None) @ coefficients
                      - y[test])
    return float(np.sqrt(np.mean(np.square(errors))))


def fit_pooled_or_population_term(x, y, units, other, *, individual=None, forms=CANDIDATE_FORMS,
                                  tolerance: float = 0.02, residual_dof: int | None = None,
                                  alpha: float = OFFSET_ALPHA) -> PopulationFit:
    """Choose pooling or a population term (and the degree) by leave-one-unit-out error on the main population.

    Pooling is a hypothesis, tested: a pooled form of degree d is a candidate only if the other
    population's offset at degree d (`population_offset_test`, cluster-robust by unit) is not
    significant at ``alpha``; where it is, only the population-term forms compete.

    Parameters
    ----------
    x, y : array_like
        Points of both populations.
    units : array_like
        Unit (subject or group) of each point; a unit is left out with all its points.
    other : array_like of bool
        True for the other population's points (e.g. children when fitting adults).
    individual : array_like of bool, optional
        True for points of single subjects (not group means): the prediction's ``residual_sd`` comes
        from the main population's individual points where there are any (group means spread less
        than people do).
    forms : sequence of (form, degree)
        Candidates, simplest first; a later one must beat the best earlier one by ``tolerance``.
    residual_dof : int, optional
        Degrees of freedom of the prediction's t (default: main-population units minus one).
    alpha : float
        Level of the offset test.

    Returns
    -------
    PopulationFit
        The prediction interval's ``residual_sd`` is that of the main population's points about the
        curve, ``covariance`` the CR1 cluster-robust covariance of the curve's coefficients by unit.
    """
    x, y = np.asarray(x, dtype=float), np.asarray(y, dtype=float)
    other = np.asarray(other, dtype=float)
    errors = {(f, d): _population_cv(x, y, units, other, f, d) for f, d in forms}
    errors = {k: e for k, e in errors.items() if np.isfinite(e)}
    tests = {d: population_offset_test(x, y, units, other, degree=d, alpha=alpha) for d in {d for _, d in errors}}
    allowed = [k for k in errors if not (k[0] == "pooled" and tests[k[1]].significant)] or list(errors)
    chosen = allowed[0]
    for key in allowed:
        if errors[key] < errors[chosen] * (1.0 - tolerance):
            chosen = key
    form, degree = chosen
    design, coefficients = _solve(x, y, degree, other, form)
    residuals = y - design @ coefficients
    covariance = cluster_covariance(design, residuals, units)
    p_curve = degree + 1
    main = other == 0
    labels = np.asarray(units).astype(str)
    ss_tot = float(np.sum((y - y.mean()) ** 2))
    fit = PolynomialFit(coefficients[:p_curve], covariance[:p_curve, :p_curve], int(x.size),
                        1.0 - float(residuals @ residuals) / ss_tot if ss_tot > 0 else float("nan"),
                        float(np.sqrt(residuals @ residuals / (x.size - design.shape[1]))), residuals,
                        float(x.min()), float(x.max()))
    # Between-subject SD of the main population about its curve (its individuals where it has
    # any), with that share of the fit's degrees of freedom removed.
    people = main & (np.ones(x.shape, dtype=bool) if individual is None else np.asarray(individual, dtype=bool))
    if not people.any():
        people = main
    dof_people = people.sum() - design.shape[1] * people.sum() / x.size
    residual_sd = float(np.sqrt(np.sum(residuals[people] ** 2) / dof_people))
    n_people = int(np.unique(labels[people]).size)
    dof = int(residual_dof) if residual_dof is not None else max(n_people - 1, 1)
    kind = "subjects" if individual is not None and np.asarray(individual, dtype=bool)[main].any() else "groups"
    prediction = PredictionInterval(
        PREDICTION_LEVEL, t_quantile(PREDICTION_LEVEL, dof), dof, residual_sd, fit.covariance,
        int(np.unique(labels).size), kind,
        f"covariance cluster-robust CR1 by unit over {np.unique(labels).size} units ({form}); residual_sd of the "
        f"{int(people.sum())} main-population {kind[:-1]} points ({n_people} {kind}) about the curve; "
        f"t with {dof} dof")
    offset = float(coefficients[-1]) if form == "population term" else 0.0
    return PopulationFit(fit, form, offset, errors, prediction, (float(x[main].min()), float(x[main].max())),
                         tests[degree])
