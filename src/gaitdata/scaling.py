"""Body-size scaling by dynamic similarity (Hof 1996).

Hof AL (1996) Scaling gait data to body size. Gait Posture 4:222-223: with leg length L and
gravity g, the dimensionless speed is ``v / sqrt(g L)``, the dimensionless step frequency
``f sqrt(L / g)`` and the dimensionless step length ``s / L``. Joint angles and % gait cycle
are dimensionless already.
"""

from __future__ import annotations

import math
from typing import NamedTuple

import numpy as np

__all__ = [
    "G_MPS2", "SCALING_KINDS", "dimensionless_speed", "to_dimensionless", "from_dimensionless",
    "polyval", "Polynomials", "evaluate_spec", "trapezoid",
]

#: The trapezoidal rule, ``numpy.trapezoid`` (numpy 2; ``numpy.trapz`` before, the same sums): the
#: runtime supports numpy >= 1.26.
trapezoid = np.trapezoid if hasattr(np, "trapezoid") else np.trapz  # type: ignore[attr-defined]

#: Standard gravity, m/s^2 (the conventional value, ISO 80000-3).
G_MPS2 = 9.80665

#: How each kind of quantity scales with leg length.
SCALING_KINDS = ("length", "frequency", "none")


def dimensionless_speed(speed_mps, leg_length_m):
    """Dimensionless speed ``v / sqrt(g L)`` of a speed in m/s for a leg length in m."""
    return np.asarray(speed_mps, dtype=float) / np.sqrt(G_MPS2 * leg_length_m)


def to_dimensionless(value, kind: str, leg_length_m):
    """Make a length (m) or a frequency (1/s) dimensionless for leg length L (m); other kinds pass through.

    Parameters
    ----------
    value : float or array_like
        Length in m (``kind="length"``), frequency in 1/s (``"frequency"``) or anything else (``"none"``).
    kind : {"length", "frequency", "none"}
    leg_length_m : float
        Leg length L, m.

    Returns
    -------
    ndarray
        ``s / L``, ``f sqrt(L / g)`` or the value unchanged.
    """
    value = np.asarray(value, dtype=float)
    if kind == "length":
        return value / leg_length_m
    if kind == "frequency":
        return value * np.sqrt(leg_length_m / G_MPS2)
    if kind == "none":
        return value
    raise ValueError(f"unknown scaling kind {kind!r}; expected one of {SCALING_KINDS}")


def from_dimensionless(value_hat, kind: str, leg_length_m):
    """Inverse of `to_dimensionless`: a dimensionless value in m or 1/s for leg length L (m)."""
    value_hat = np.asarray(value_hat, dtype=float)
    if kind == "length":
        return value_hat * leg_length_m
    if kind == "frequency":
        return value_hat * np.sqrt(G_MPS2 / leg_length_m)
    if kind == "none":
        return value_hat
    raise ValueError(f"unknown scaling kind {kind!r}; expected one of {SCALING_KINDS}")


def polyval(coefficients, x):
    """Polynomial with ``coefficients`` in ascending power at ``x`` (Horner's rule).

    The one polynomial evaluator of gaitdata: model values (`Polynomials`), audit curves and
    figures all use it.

    Parameters
    ----------
    coefficients : sequence of float
        ``c_0, c_1, ...`` of ``c_0 + c_1 x + c_2 x^2 + ...``.
    x : float or array_like

    Returns
    -------
    float or ndarray
        A Python float for a Python or numpy scalar ``x``, else an array of ``x``'s shape.
    """
    if type(x) is float or np.ndim(x) == 0:
        x = float(x)
        value = 0.0
        for c in reversed(coefficients):
            value = value * x + c
        return float(value)
    x = np.asarray(x, dtype=float)
    out = np.full(x.shape, float(coefficients[-1]))
    for c in reversed(coefficients[:-1]):
        out *= x
        out += c
    return out


class _Term(NamedTuple):
    """One compiled parameter: coefficients, its speed variable, scaling, reference body, prediction, domain."""

    coefficients: tuple
    on_hat: bool
    kind: str
    reference_leg_length_m: float
    prediction: tuple | None      # (t quantile, residual SD^2, coefficients of v(x)^T C v(x)) or None
    domain: tuple | None          # in the spec's own variable


def _prediction_terms(spec: dict) -> tuple | None:
    """(t, s^2, d) with d_k = sum over i + j = k of C_ij, so that v(x)^T C v(x) = polyval(d, x)."""
    prediction = spec.get("prediction")
    if not prediction:
        return None
    covariance = prediction["covariance"]
    size = len(covariance)
    diagonal_sums = [0.0] * (2 * size - 1)
    for i in range(size):
        for j in range(size):
            diagonal_sums[i + j] += float(covariance[i][j])
    return float(prediction["t_quantile"]), float(prediction["residual_sd"]) ** 2, tuple(diagonal_sums)


class Polynomials:
    """Parameters of the coefficient file compiled once and evaluated at speeds for a leg length.

    A parameter in ``dimensionless_speed`` is evaluated at ``v / sqrt(g L)`` and its dimensionless
    value given the units of L. A parameter in ``speed_mps`` (the published equations) holds for
    its gait block's reference leg length: the speed is first taken to the reference body at equal
    dimensionless speed, and the value scaled back to L (Hof 1996).

    Parameters
    ----------
    specs : sequence of dict
        ``parameters.<name>`` entries: ``variable``, ``coefficients`` (ascending), ``scaling``, and
        optionally ``domain`` (data range in the variable) and ``prediction`` (see `half_widths`).
    reference_leg_lengths_m : sequence of float
        Reference leg length of the gait block each spec belongs to, m.
    """

    def __init__(self, specs, reference_leg_lengths_m):
        self._terms = [
            _Term(tuple(float(c) for c in spec["coefficients"]), spec["variable"] == "dimensionless_speed",
                  spec["scaling"], float(reference), _prediction_terms(spec),
                  tuple(float(v) for v in spec["domain"]) if spec.get("domain") else None)
            for spec, reference in zip(specs, reference_leg_lengths_m)
        ]

    def _arguments(self, speed_mps, leg_length_m: float):
        """Per term: the polynomial's argument and the factor that gives its value the units of L."""
        hat = speed_mps / math.sqrt(G_MPS2 * leg_length_m)
        on_hat_factors = {"length": leg_length_m, "frequency": math.sqrt(G_MPS2 / leg_length_m)}
        for term in self._terms:
            if term.on_hat:
                yield term, hat, on_hat_factors.get(term.kind)
            else:
                ratio = math.sqrt(term.reference_leg_length_m / leg_length_m)
                yield term, speed_mps * ratio, {"length": 1.0 / (ratio * ratio), "frequency": ratio}.get(term.kind)

    def evaluate(self, speed_mps, leg_length_m: float) -> list:
        """Values at ``speed_mps`` (float or ndarray, m/s) for leg length ``leg_length_m`` (m), in spec order."""
        values = []
        for term, x, factor in self._arguments(speed_mps, leg_length_m):
            value = polyval(term.coefficients, x)
            if factor is not None:
                value = value * factor if isinstance(value, float) else _scale(value, factor)
            values.append(value)
        return values

    def half_widths(self, speed_mps, leg_length_m: float) -> list:
        """Half widths of the prediction intervals (None where a spec has none), in the values' units.

        ``t * sqrt(s^2 + v(x)^T C v(x))`` with ``v(x) = (1, x, x^2, ...)``, ``s`` the between-unit
        residual SD and ``C`` the coefficients' covariance of the spec's ``prediction`` block, scaled
        to leg length L like the value.
        """
        widths: list = []
        for term, x, factor in self._arguments(speed_mps, leg_length_m):
            if term.prediction is None:
                widths.append(None)
                continue
            t, residual_variance, diagonal_sums = term.prediction
            width = t * np.sqrt(residual_variance + polyval(diagonal_sums, x))
            widths.append(width * (1.0 if factor is None else factor))
        return widths

    def domains_mps(self, leg_length_m: float) -> list:
        """Each spec's own data domain in m/s for leg length L (None where the spec gives none)."""
        out: list[tuple | None] = []
        for term in self._terms:
            if term.domain is None:
                out.append(None)
            elif term.on_hat:
                out.append(tuple(v * math.sqrt(G_MPS2 * leg_length_m) for v in term.domain))
            else:
                out.append(tuple(v * math.sqrt(leg_length_m / term.reference_leg_length_m) for v in term.domain))
        return out


def _scale(values: np.ndarray, factor: float) -> np.ndarray:
    values *= factor
    return values


def evaluate_spec(spec: dict, speed_mps, leg_length_m: float, reference_leg_length_m: float):
    """Value of one parameter of the coefficient file at speeds (m/s) for a leg length (m).

    See `Polynomials` for the rules.

    Parameters
    ----------
    spec : dict
        A ``parameters.<name>`` entry.
    speed_mps : float or ndarray
        Speed(s), m/s.
    leg_length_m : float
        Leg length L of the body the values are for, m.
    reference_leg_length_m : float
        Reference leg length of the gait block the spec belongs to, m.

    Returns
    -------
    float or ndarray
        In the parameter's unit.
    """
    return Polynomials([spec], [reference_leg_length_m]).evaluate(speed_mps, leg_length_m)[0]
