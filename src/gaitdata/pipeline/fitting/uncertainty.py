"""Prediction intervals that count subjects (or groups), not strides or speeds.

A new subject's value at x lies in ``fit(x) +- t sqrt(residual_sd^2 + v(x)^T C v(x))`` with
``v(x) = (1, x, x^2, ...)``; ``C`` is the covariance of the coefficients with the units as the
independent observations (cluster-robust where a unit has several points), ``residual_sd`` the SD
of one subject about the curve, and ``t`` has the degrees of freedom of the units.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .polynomial import PolynomialFit, t_quantile

__all__ = ["PREDICTION_LEVEL", "PredictionInterval", "design_matrix", "cluster_covariance", "unit_covariance",
           "prediction_interval", "MIN_CONDITIONAL_SD_SHARE", "person_sd_at_speed", "pooled_person_sd"]


def design_matrix(x, degree: int, other=None) -> np.ndarray:
    """Columns ``1, x, ..., x^degree`` (and ``other`` as one more column where given)."""
    columns = np.vander(np.asarray(x, dtype=float), degree + 1, increasing=True)
    return columns if other is None else np.column_stack([columns, np.asarray(other, dtype=float)])


def cluster_covariance(design: np.ndarray, residuals: np.ndarray, units) -> np.ndarray:
    """CR1 cluster-robust covariance of least-squares coefficients (see `unit_covariance`)."""
    labels = np.asarray(units).astype(str)
    groups = np.unique(labels)
    n, p = design.shape
    bread = np.linalg.inv(design.T @ design)
    if groups.size == n:
        return bread * float(residuals @ residuals) / (n - p)
    meat = np.zeros((p, p))
    for g in groups:
        score = design[labels == g].T @ residuals[labels == g]
        meat += np.outer(score, score)
    return groups.size / (groups.size - 1) * (n - 1) / (n - p) * bread @ meat @ bread


#: Level of the prediction intervals written to the coefficient JSON.
PREDICTION_LEVEL = 0.95


@dataclass(frozen=True)
class PredictionInterval:
    """Where a new subject's value lies: ``fit(x) +- t sqrt(residual_sd^2 + v(x)^T C v(x))``.

    ``v(x) = (1, x, x^2, ...)``. Counts independent units (subjects, or groups for group-mean data),
    never strides or speeds: ``covariance`` is that of the coefficients with the units as the
    independent observations, ``residual_sd`` the SD of one subject's value about the curve, and
    ``dof`` (of ``t_quantile``) comes from the number of units.

    Attributes
    ----------
    level : float
        Two-sided coverage (0.95).
    t_quantile : float
        Student-t quantile for ``dof``.
    dof : int
        Degrees of freedom of the t quantile.
    residual_sd : float
        Between-subject SD about the curve, in the fit's y unit.
    covariance : ndarray
        Covariance of the coefficients, units as independent observations.
    n_units : int
        Independent units the fit rests on.
    units : str
        ``"subjects"`` or ``"groups"``.
    method : str
        One line: how ``covariance`` and ``residual_sd`` were had.
    interval_for : str
        What the interval is for: ``"a new person"`` (``residual_sd`` is a between-person SD).
    """

    level: float
    t_quantile: float
    dof: int
    residual_sd: float
    covariance: np.ndarray
    n_units: int
    units: str
    method: str
    interval_for: str = "a new person"

    def half_width(self, x) -> np.ndarray:
        """Half width of the interval at x, in the fit's y unit."""
        design = np.vander(np.atleast_1d(np.asarray(x, dtype=float)), self.covariance.shape[0], increasing=True)
        var = np.einsum("ij,jk,ik->i", design, self.covariance, design) + self.residual_sd**2
        return self.t_quantile * np.sqrt(var)

    def to_json(self) -> dict:
        """The ``prediction`` entry of a refit parameter in the coefficient JSON."""
        return {"level": self.level, "t_quantile": self.t_quantile, "dof": self.dof,
                "residual_sd": self.residual_sd, "covariance": self.covariance.tolist(),
                "n_units": self.n_units, "units": self.units, "method": self.method,
                "interval_for": self.interval_for}


def unit_covariance(fit: PolynomialFit, x, units) -> np.ndarray:
    """Covariance of a fit's coefficients with the units (subjects) as the independent observations.

    Cluster-robust (CR1): ``(X'X)^-1 (sum_g X_g' e_g e_g' X_g) (X'X)^-1 x G/(G-1) x (N-1)/(N-p)``
    over the G units; with one point per unit it is the ordinary least-squares covariance
    ``s^2 (X'X)^-1`` (the points are then independent already). Unweighted fits only.

    Parameters
    ----------
    fit : PolynomialFit
        An unweighted fit of the points (x, y).
    x : array_like
        The fit's x.
    units : array_like
        Unit label (subject, group) of each point.
    """
    return cluster_covariance(design_matrix(x, fit.degree), fit.residuals, units)


def prediction_interval(fit: PolynomialFit, x, units, *, unit_kind: str = "subjects",
                        residual_sd: float | None = None, residual_dof: int | None = None,
                        method: str = "", level: float = PREDICTION_LEVEL) -> PredictionInterval:
    """The prediction interval of a new unit's value, counting units (`PredictionInterval`).

    Parameters
    ----------
    fit : PolynomialFit
        Unweighted fit of one point per unit x speed.
    x, units : array_like
        The fit's x and each point's unit label.
    unit_kind : {"subjects", "groups"}
    residual_sd : float, optional
        Between-subject SD to use instead of the fit's own residuals (e.g. the pooled published SD
        of individuals when the points are group means), with ``residual_dof`` its degrees of freedom.
    method : str
        Appended to the one-line description.

    Returns
    -------
    PredictionInterval
        ``dof``: ``residual_dof`` if given, else units minus coefficients (at least 1).
    """
    n_units = int(np.unique(np.asarray(units).astype(str)).size)
    p = len(fit.coefficients)
    covariance = unit_covariance(fit, x, units)
    if residual_sd is None:
        residual_sd = float(np.sqrt(np.sum(fit.residuals**2) / max(fit.n - p, 1)))
        how = f"residual_sd from the {fit.n} points' residuals (n - {p})"
    else:
        how = "residual_sd given (see data)"
    dof = int(residual_dof) if residual_dof is not None else max(n_units - p, 1)
    kind = "cluster-robust CR1 by unit" if n_units < fit.n else "OLS (one point per unit)"
    text = f"covariance {kind} over {n_units} {unit_kind}; {how}; t with {dof} dof"
    return PredictionInterval(level, t_quantile(level, dof), dof, float(residual_sd), covariance, n_units,
                              unit_kind, text + (f"; {method}" if method else ""))


#: Smallest share of a group's published SD kept when its speed spread is taken out (`person_sd_at_speed`).
MIN_CONDITIONAL_SD_SHARE = 0.25


def person_sd_at_speed(group_sd: float, slope: float, speed_sd: float | None) -> float:
    """A group's between-person SD of a quantity at ONE speed, from its published SDs.

    A group walked at its own speeds (SD ``speed_sd``, in the unit of the slope's speed), so its
    published SD of a quantity holds the quantity's change with speed too: at the group's mean
    speed, ``sqrt(sd^2 - (slope x speed_sd)^2)`` with ``slope`` the model's d(quantity)/d(speed)
    there (an interval is for a person at a given speed); at least `MIN_CONDITIONAL_SD_SHARE` x
    ``sd``. Without a speed SD, ``sd``.
    """
    if speed_sd is None or not np.isfinite(slope):
        return float(group_sd)
    left = group_sd ** 2 - (slope * speed_sd) ** 2
    return float(max(np.sqrt(max(left, 0.0)), MIN_CONDITIONAL_SD_SHARE * group_sd))


def pooled_person_sd(estimates) -> float:
    """RMS of between-person SD estimates (each a group's or a sample's): the SD of a new person of them all."""
    values = np.asarray(list(estimates), dtype=float)
    return float(np.sqrt(np.mean(values ** 2)))
