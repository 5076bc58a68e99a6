"""The one builder of a refit parameter entry of the coefficient JSON (walking and running alike).

Every refit parameter is a polynomial in dimensionless speed ``v / sqrt(g L)`` (Hof 1996); its
unit, scaling and definition come from `gaitdata.parameters`, its statistics from the fit. What
is particular to a data set (how the points were made, an unwrapped timing, a foot-strike origin)
goes in the entry's ``data`` text.
"""

from __future__ import annotations

import math

from ...parameters import definition, scaling_of, unit_of
from ...scaling import G_MPS2
from ..fitting import PolynomialFit, PredictionInterval
from . import published

__all__ = [
    "DIMENSIONLESS_DESCRIPTION", "fit_unit", "statistics", "parameter_spec", "published_beside", "speed_domains",
]

#: What the coefficients of a scaled quantity give (the dimensionless value, Hof 1996).
DIMENSIONLESS_DESCRIPTION = {
    "length": "dimensionless step length s / L",
    "frequency": "dimensionless step frequency f sqrt(L / g)",
}


def fit_unit(name: str) -> str:
    """Unit of the fitted y of a parameter: ``dimensionless`` for a length or frequency, else its unit."""
    return "dimensionless" if scaling_of(name) in DIMENSIONLESS_DESCRIPTION else unit_of(name)


def _number_or_none(value: float) -> float | None:
    return float(value) if math.isfinite(value) else None


def statistics(fit: PolynomialFit, *, name: str) -> dict:
    """The ``statistics`` of an entry: n, R², residual standard error (and its unit), covariance.

    Parameters
    ----------
    fit : PolynomialFit
    name : str
        Parameter name: the residual unit is `fit_unit` (``dimensionless`` for a quantity fitted
        as s / L or f sqrt(L / g), deg or %cycle otherwise).

    Returns
    -------
    dict
    """
    return {
        "n": int(fit.n),
        # A constant explains no variance: R² is 0 by definition (the arithmetic leaves +-1e-16, which
        # would make the file's bytes depend on the machine); None where y does not vary at all.
        "r_squared": 0.0 if fit.degree == 0 and math.isfinite(fit.r_squared) else _number_or_none(fit.r_squared),
        "residual_standard_error": _number_or_none(fit.residual_se),
        "covariance": fit.covariance.tolist(),
        "residual_standard_error_unit": fit_unit(name),
    }


def parameter_spec(name: str, fit: PolynomialFit, *, sources, data: str, prediction: PredictionInterval,
                   selection: str | None = None) -> dict:
    """A refit parameter entry: the fit in dimensionless speed with its domain and statistics.

    Parameters
    ----------
    name : str
        Parameter name of `gaitdata.parameters.DEFINITIONS` (``step_length_m``, ``hip_flexion_pct``, ...).
    fit : PolynomialFit
        Fit against dimensionless speed; its y is dimensionless for a length or frequency.
    sources : sequence of str
        Source ids of the data.
    data : str
        What the points are and how they were made.
    prediction : PredictionInterval
        Where a new subject's value lies (counting subjects or groups): the entry's ``prediction``.
    selection : str, optional
        How the form was chosen (cross-validation evidence): the entry's ``selection``.

    Returns
    -------
    dict
        ``form, variable, variable_unit, unit, scaling, definition, coefficient_order,
        coefficients, domain`` (the fit's dimensionless speed range), ``statistics`` (point-level:
        every point taken as independent), ``prediction``, ``sources, data``, ``selection`` where
        given and, for a length or frequency, ``coefficients_describe``.
    """
    kind = scaling_of(name)
    spec = {
        "form": "polynomial",
        "variable": "dimensionless_speed",
        "variable_unit": "1 (v / sqrt(g L))",
        "unit": unit_of(name),
        "scaling": kind,
        "definition": definition(name),
        "coefficient_order": "ascending",
        "coefficients": [float(c) for c in fit.coefficients],
        "domain": [fit.x_min, fit.x_max],
        "statistics": statistics(fit, name=name),
        "prediction": prediction.to_json(),
        "sources": list(sources),
        "data": data,
    }
    if selection:
        spec["selection"] = selection
    if kind in DIMENSIONLESS_DESCRIPTION:
        spec["coefficients_describe"] = DIMENSIONLESS_DESCRIPTION[kind]
    return spec


def published_beside(gait: str, name: str, *, published_set: dict | None = None) -> dict | None:
    """The adult yi2013 equation of the same parameter (variable, coefficients, as printed), or None.

    Parameters
    ----------
    gait : {"walk", "run"}
    name : str
        Parameter name.
    published_set : dict, optional
        `gaitdata.pipeline.models.published.model_set`, made once by a caller that asks for every
        parameter of a block (it reads and parses Yi et al.'s transcription); default: made here.
    """
    published_set = published.model_set() if published_set is None else published_set
    spec = published_set["populations"]["adult"].get(gait, {}).get("parameters", {}).get(name)
    if spec is None:
        return None
    return {"variable": spec["variable"], "coefficients": spec["coefficients"],
            "printed": spec["printed"]["equation"]}


def speed_domains(lo_hat: float, hi_hat: float, leg_length_m: float) -> dict:
    """A gait block's ``speed_domain_dimensionless`` and ``speed_domain_mps`` at its reference leg length.

    Parameters
    ----------
    lo_hat, hi_hat : float
        Dimensionless speed range the data cover.
    leg_length_m : float
        Reference leg length L, m; the m/s domain is ``v_hat x sqrt(g L)``.
    """
    scale = math.sqrt(G_MPS2 * leg_length_m)
    return {"speed_domain_mps": [lo_hat * scale, hi_hat * scale], "speed_domain_dimensionless": [lo_hat, hi_hat]}
