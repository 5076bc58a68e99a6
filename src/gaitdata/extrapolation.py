"""Speeds outside a gait model's data: the domain check, the extrapolation bounds and the physical relations.

`GaitModel.params` refuses a speed outside a gait model's domain unless asked to extrapolate;
extrapolating, it refuses speeds beyond `MAX_EXTRAPOLATION_FACTOR` and values that break a physical
relation (`gaitdata.parameters.physical_problems`), and it flags (and warns about) speeds inside the
domain but outside the data of some parameter. The functions take the model first (they are its
methods ``_check_domain``, ``_check_physical``, ``_physical_extrapolation_mps``, ``_outside_own_data``).
"""

from __future__ import annotations

import warnings

import numpy as np

from .document import PHYSICALLY_CHECKED_SETS
from .errors import ExtrapolationWarning, SpeedDomainError
from .parameters import KMH_PER_MPS, physical_problems

__all__ = ["MAX_EXTRAPOLATION_FACTOR", "check_domain", "check_physical", "physical_extrapolation_mps",
           "outside_own_data"]

#: With ``extrapolate=True``, speeds from the bottom of a model's domain divided by this factor up to
#: the top times it are evaluated (with a warning); slower and faster ones are refused: a polynomial
#: fitted to walking or running data says nothing about speeds far beyond them (gaitdata's stated
#: limit, not from a source). The bound is a ratio of dimensionless speeds v / sqrt(g L), the same
#: for every body: domains scale with sqrt(L), so in m/s it is [low / 1.5, 1.5 high] of the body's
#: own domain. And every extrapolated value must keep the physical relations of
#: `gaitdata.parameters.physical_problems` (ranges, step length x frequency = speed within 3 %, the
#: order of the extrema and of their timing), or the speed is refused.
MAX_EXTRAPOLATION_FACTOR = 1.5


def check_domain(model, speeds, gait: str, population: str, model_set: str, leg: float, extrapolate: bool):
    """Boolean mask of speeds outside the gait's domain; raise unless extrapolating."""
    lo, hi = model.speed_domain_mps(population=population, gait=gait, model_set=model_set, leg_length_m=leg)
    outside = (speeds < lo * (1 - 1e-12)) | (speeds > hi * (1 + 1e-12))
    if not np.any(outside):
        return outside
    bad = float(np.asarray(speeds)[outside].ravel()[0]) if np.ndim(speeds) else float(speeds)
    message = (f"speed {bad:.6g} m/s ({bad * KMH_PER_MPS:.6g} km/h) is outside the {model_set} {population} "
               f"{gait} model's domain {lo:.6g}-{hi:.6g} m/s (leg length {leg:.4g} m)")
    if not extrapolate:
        raise SpeedDomainError(
            message + "; the fits are not supported by data there. Pass extrapolate=True (--extrapolate) "
            "to evaluate anyway" + ("" if model_set == "yi2013" else ", or try model_set='yi2013'")
        )
    fastest, slowest = float(np.max(speeds)), float(np.min(speeds))
    if fastest > hi * MAX_EXTRAPOLATION_FACTOR:
        raise SpeedDomainError(
            f"speed {fastest:.6g} m/s is beyond what gaitdata extrapolates: at most {MAX_EXTRAPOLATION_FACTOR:g} x "
            f"the top of the {model_set} {population} {gait} model's domain "
            f"({hi * MAX_EXTRAPOLATION_FACTOR:.6g} m/s)"
        )
    if slowest < lo / MAX_EXTRAPOLATION_FACTOR:
        raise SpeedDomainError(
            f"speed {slowest:.6g} m/s is below what gaitdata extrapolates: at least the bottom of the {model_set} "
            f"{population} {gait} model's domain / {MAX_EXTRAPOLATION_FACTOR:g} "
            f"({lo / MAX_EXTRAPOLATION_FACTOR:.6g} m/s; the same factor in dimensionless speed as at the top)"
        )
    warnings.warn(message + "; extrapolating", ExtrapolationWarning, stacklevel=4)
    return outside

def check_physical(model, values: dict, speeds, gait: str, population: str, model_set: str, leg: float) -> None:
    """Refuse extrapolated values (at speeds outside the gait's domain) that break a physical relation.

    The relations are `gaitdata.parameters.physical_problems`; the orderings are checked for the
    physically checked model sets only (the published equations break them inside their own
    domain: the audit's errata), the ranges and the step product for every set.
    """
    problem = physical_problems(values, speeds, ordered=model_set in PHYSICALLY_CHECKED_SETS)
    if problem is None:
        return
    index, what = problem
    speed = float(np.atleast_1d(speeds)[index])
    lo, hi = model.speed_domain_mps(population=population, gait=gait, model_set=model_set, leg_length_m=leg)
    low, high = physical_extrapolation_mps(model, gait, population, model_set, leg)
    keeps = f"this model keeps them from {low:.4g} to {high:.4g} m/s" if (low, high) != (lo, hi) else \
        "this model keeps them nowhere outside its domain"
    raise SpeedDomainError(
        f"speed {speed:.6g} m/s is outside the {model_set} {population} {gait} model's domain "
        f"{lo:.6g}-{hi:.6g} m/s "
        f"and extrapolated there the model {what}: gaitdata refuses an extrapolation that breaks a physical "
        f"relation ({keeps})"
    )

def physical_extrapolation_mps(model, gait: str, population: str, model_set: str, leg: float) -> tuple:
    """The speeds (m/s) around the domain where extrapolated values keep the physical relations (for messages).

    Scanned outward from each end of the domain in 256 steps up to `MAX_EXTRAPOLATION_FACTOR`.
    """
    lo, hi = model.speed_domain_mps(population=population, gait=gait, model_set=model_set, leg_length_m=leg)
    compiled = model._compile(model_set, population, gait)
    ordered = model_set in PHYSICALLY_CHECKED_SETS
    ends = []
    for edge, far in ((lo, lo / MAX_EXTRAPOLATION_FACTOR), (hi, hi * MAX_EXTRAPOLATION_FACTOR)):
        speeds = np.linspace(edge, far, 257)
        problem = physical_problems(dict(zip(compiled.names, compiled.polynomials.evaluate(speeds, leg))),
                                    speeds, ordered=ordered)
        ends.append(far if problem is None else float(speeds[max(problem[0] - 1, 0)]))
    return ends[0], ends[1]

def outside_own_data(compiled, speeds, factor: float, provenance: dict, gait: str,
                      warn_for=None) -> tuple:
    """(name -> domain in m/s, mask of speeds outside some parameter's own data), with a warning and notes."""
    scalar = type(speeds) is float  # the common single-speed call: plain comparisons, no arrays
    outside, mask = {}, (False if scalar else np.zeros(np.shape(speeds), dtype=bool))
    values = speeds if scalar else np.asarray(speeds)
    for name, lo, hi in compiled.narrower:
        lo, hi = lo * factor, hi * factor
        beyond = (values < lo * (1 - 1e-12)) | (values > hi * (1 + 1e-12))
        if beyond if scalar else beyond.any():
            outside[name] = (lo, hi)
            mask |= beyond
            provenance[name] += f"; outside its data ({lo:.4g}-{hi:.4g} m/s)"
    said = {n: d for n, d in outside.items() if warn_for is None or n in warn_for}
    if said:
        listed = ", ".join(f"{n} ({lo:.4g}-{hi:.4g} m/s)" for n, (lo, hi) in said.items())
        warnings.warn(f"{listed}: the speed(s) asked for lie inside the {gait} model's domain but outside "
                      "the data of these parameters; their values are extrapolated and flagged",
                      ExtrapolationWarning, stacklevel=4)
    return outside, mask
