"""Adult running refit from the measured running curves of Hamner & Delp 2013 (original IK).

The data base is thin and this module says so wherever its numbers appear: **five adult men
running at four treadmill speeds (2, 3, 4 and 5 m/s)**, one mean curve of 9-16 strides per
subject x speed from the study's own inverse kinematics (`hamner2013_ik`), so every fit rests on
20 points from 5 people. The AddBiomechanics processing of two of them (`hamner2013`, the same
people, knee 3-7 deg different) is not fitted: one processing, the study's own.

What is fitted. The measured table `gaitdata.pipeline.measured.running_extrema` (extrema of
the thigh-to-vertical and knee flexion curves, found as for walking; step frequency
``2 / stride time`` and step length ``speed x stride time / 2``), and the arm swing
(`gaitdata.pipeline.models.arm`). Each quantity is a polynomial in **dimensionless speed**
``v / sqrt(g L)`` (Hof 1996); step length and step frequency dimensionless (``s / L`` and
``f sqrt(L / g)``).

Leg length (`LEG_LENGTH_ASSUMPTION`): each runner's L = the adult rule x his measured height
(1.70-1.82 m; `gaitdata.pipeline.sources.anthropometry`), the rule the runtime applies to a caller's
height, so a given height gets the cadence those runners had.

Degree (`fit_running`): 0, 1 or 2, the one with the lowest leave-one-SUBJECT-out error (a higher
degree must be better by 2 %). Uncertainty: every entry's ``prediction`` counts the five
runners (cluster-robust covariance by runner, t with 5 - p degrees of freedom).

Published Table 2 against the data (`compare_with_published`, `contradiction_summary`). These
live here, not in the audit, because each refit entry's ``reason`` in the JSON quotes the
verdict; the audit (`gaitdata.pipeline.audit.running`) turns the same tables into findings.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...parameters import EXTREMA_PARAMETERS, STEP_PARAMETERS, scaling_of, unit_of
from ...scaling import evaluate_spec, polyval
from ..extrema import unwrap_note
from ..fitting import CrossValidatedFit, SelectedFit, fit_by_cross_validation, fit_line_or_quadratic
from ..measured import RUNNING_THIN_BASE, fit_column, running_extrema
from ..sources import hamner2013_ik
from . import arm, published
from .reference import adult_leg_length_m, adult_reference_leg_length_m
from .specs import fit_unit, parameter_spec, published_beside, speed_domains

__all__ = [
    "PARAMETERS", "QUADRATIC_ALPHA", "THIN_BASE", "LEG_LENGTH_ASSUMPTION", "TOLERANCE", "CHECK_SPEEDS_MPS",
    "VERDICT_SEVERITY", "reference_leg_length_m", "measured_extrema", "RunningFit", "fit_running",
    "running_speed_domain", "refit_value_mps", "tolerance_text", "compare_with_published",
    "contradiction_summary", "running_refit_parameters", "running_refit_block", "fit_table",
]

#: Step and angle/timing parameters, in the order of Table 2.
PARAMETERS: tuple[str, ...] = STEP_PARAMETERS + EXTREMA_PARAMETERS

#: Significance level of the partial F-test reported beside the cross-validated choice.
QUADRATIC_ALPHA = 0.05
#: Degrees tried by leave-one-subject-out cross-validation.
RUNNING_DEGREES = (0, 1, 2)

THIN_BASE = RUNNING_THIN_BASE

LEG_LENGTH_ASSUMPTION = (
    "each runner's leg length L = the adult rule (trochanteric height / stature of Snyder 1977's 17.5-19 y group) "
    "x his measured height (1.70-1.82 m; no leg length was measured), "
    "the rule the runtime applies to a caller's height"
)

#: Tolerances below which a published value counts as agreeing with the measured range.
TOLERANCE = {"deg": 5.0, "%cycle": 4.0, "m": 0.10, "steps/s": 0.10}  # m and steps/s: relative
_RELATIVE_TOLERANCE_UNITS = ("m", "steps/s")

#: Speeds (m/s) where published Table 2 is compared with the data: inside both the Table 2
#: domain (3.2-9 m/s, the reads of [18]) and the measured range (2-5 m/s).
CHECK_SPEEDS_MPS = (3.2, 4.0, 5.0)

#: Severity of each `contradiction_summary` verdict (as in `gaitdata.pipeline.audit`).
VERDICT_SEVERITY = {"contradicted": "error", "outside_range": "warning", "consistent": "info"}


def reference_leg_length_m() -> float:
    """Leg length (m) of the running block's reference body: the adult reference (169 cm x the adult rule).

    The fits use each runner's own leg length (`LEG_LENGTH_ASSUMPTION`); this is the body the
    block's m/s speed domain and `refit_value_mps` are given for.
    """
    return adult_leg_length_m()


def measured_extrema(measured: pd.DataFrame | None = None) -> pd.DataFrame:
    """``measured``, or `gaitdata.pipeline.measured.running_extrema` (each runner's own leg length)."""
    return measured if measured is not None else running_extrema()


@dataclass(frozen=True)
class RunningFit(SelectedFit):
    """The chosen fit of one parameter and the evidence for its degree.

    ``fit`` is in dimensionless speed; its y is dimensionless for step length (s / L) and
    step frequency (f sqrt(L / g)), degrees or % cycle otherwise; its degree is chosen by
    leave-one-subject-out error (``cv``). ``linear`` and ``quadratic`` are both candidate fits;
    ``p_quadratic`` the partial-F p-value of the x² term (reported, not used to choose).
    """

    parameter: str = ""
    cv: CrossValidatedFit | None = None


def fit_running(measured: pd.DataFrame | None = None) -> dict[str, RunningFit]:
    """Fit every running parameter against dimensionless speed (degree by leave-one-subject-out error).

    Parameters
    ----------
    measured : pandas.DataFrame, optional
        A `gaitdata.pipeline.measured.running_extrema` table; default at the reference leg length.

    Returns
    -------
    dict
        Parameter name -> `RunningFit`.
    """
    data = measured_extrema(measured)
    x, units = data["speed_hat"].to_numpy(float), data["subject"].to_numpy()
    out = {}
    for name in PARAMETERS:
        y = data[fit_column(name)].to_numpy(float)
        selected = fit_line_or_quadratic(x, y, alpha=QUADRATIC_ALPHA)
        cv = fit_by_cross_validation(x, y, units, degrees=RUNNING_DEGREES)
        out[name] = RunningFit(cv.fit, selected.linear, selected.quadratic, selected.p_quadratic,
                               parameter=name, cv=cv)
    return out


def running_speed_domain(measured: pd.DataFrame | None = None) -> tuple[float, float]:
    """Dimensionless speed range (lo, hi) the running data cover."""
    data = measured_extrema(measured)
    return float(data["speed_hat"].min()), float(data["speed_hat"].max())


def refit_value_mps(fits: dict[str, RunningFit], parameter: str, speed_mps, *,
                    leg_length_m: float | None = None) -> np.ndarray:
    """The running refit of one parameter at speeds (m/s) for a leg length (m; default the reference).

    Returns
    -------
    ndarray
        In the parameter's unit (m, steps/s, deg, %cycle), via `gaitdata.scaling.evaluate_spec`.
    """
    leg = leg_length_m or reference_leg_length_m()
    spec = {"variable": "dimensionless_speed", "coefficients": fits[parameter].fit.coefficients,
            "scaling": scaling_of(parameter)}
    return evaluate_spec(spec, np.asarray(speed_mps, dtype=float), leg, leg)


def tolerance_text(unit: str) -> str:
    """`TOLERANCE` of a unit as a reader sees it (``10 %`` for a relative one, ``5 deg`` otherwise)."""
    tol = TOLERANCE[unit]
    return f"{tol * 100:.0f} %" if unit in _RELATIVE_TOLERANCE_UNITS else f"{tol:g} {unit}"


def _published_run() -> dict:
    return published.model_set()["populations"]["adult"]["run"]["parameters"]


def _subject_values(data: pd.DataFrame, name: str, speed: float) -> np.ndarray:
    """Each subject's value at ``speed``, linearly interpolated between its measured speeds."""
    values = []
    for _, d in data.groupby("subject", sort=True):
        d = d.sort_values("speed_mps")
        values.append(float(np.interp(speed, d["speed_mps"], d[name])))
    return np.array(values)


def _comparison_row(name: str, reading: str, speed: float, published_value: float, values: np.ndarray) -> dict:
    unit = unit_of(name)
    lo, hi, mean = float(values.min()), float(values.max()), float(values.mean())
    tol = TOLERANCE[unit] * (abs(mean) if unit in _RELATIVE_TOLERANCE_UNITS else 1.0)
    (data_lo, data_hi), _ = published.equation_domain(2, name)
    return {
        "parameter": name, "reading": reading, "unit": unit, "speed_mps": float(speed),
        "published": published_value, "measured_mean": mean, "measured_min": lo, "measured_max": hi,
        "difference": published_value - mean, "tolerance": tol,
        "outside_range": bool(published_value < lo or published_value > hi),
        "outside": bool(published_value < lo - tol or published_value > hi + tol),
        "inside_equation_data": bool(data_lo <= speed <= data_hi),
    }


def compare_with_published(measured: pd.DataFrame | None = None,
                           check_speeds=CHECK_SPEEDS_MPS) -> pd.DataFrame:
    """Table 2 against the measured running extrema, per parameter and check speed.

    Per subject the measured value at a check speed is linearly interpolated between its two
    neighbouring measured speeds (3.2 m/s between 3 and 4 m/s; 4 and 5 m/s are measured).
    ``hip_extension_deg`` is compared in two readings of the printed value: ``signed`` (the
    thigh angle itself, negative behind the vertical, as the data) and ``magnitude``
    (the printed value as the size of the extension, compared with ``-measured``).

    Two tests are reported separately: the **range test** (is the published value outside
    both measured subjects, i.e. outside [min, max]?) and the **tolerance test** (is it
    outside the range widened by `TOLERANCE`, [min - tol, max + tol]?). With two subjects the
    range is narrow, so the tolerance keeps a small miss from counting as a contradiction; it
    must not hide a value that misses both subjects at every speed (see
    `contradiction_summary`).

    Returns
    -------
    pandas.DataFrame
        ``parameter, reading, unit, speed_mps, published, measured_mean, measured_min,
        measured_max, difference`` (published - mean), ``tolerance`` (absolute, in the unit),
        ``outside_range`` (published outside [min, max]: beyond all measured subjects),
        ``outside`` (published outside [min - tol, max + tol]: beyond the tolerance too) and
        ``inside_equation_data`` (the check speed lies within the speeds of the reads the
        equation was fitted to, `gaitdata.pipeline.models.published.equation_domain`).
    """
    data = measured_extrema(measured)
    published_specs = _published_run()
    rows = []
    for name in PARAMETERS:
        readings = [("signed", 1.0)] + ([("magnitude", -1.0)] if name == "hip_extension_deg" else [])
        for speed in check_speeds:
            per_subject = _subject_values(data, name, speed)
            value = float(polyval(published_specs[name]["coefficients"], float(speed)))
            rows.extend(_comparison_row(name, reading, speed, value, sign * per_subject) for reading, sign in readings)
    return pd.DataFrame(rows)


def contradiction_summary(comparison: pd.DataFrame | None = None) -> pd.DataFrame:
    """One row per parameter and reading: whether the running data contradict Table 2.

    Judged only at the check speeds INSIDE the equation's own data (``inside_equation_data``; the
    knee stance equations rest on reads at 1.2, 3.2 and 3.9 m/s, so only 3.2 m/s counts for them):
    beyond its data an equation is extrapolated, and a miss there says where it may be used, not
    whether it was right (``beyond_data_outside`` counts those; the audit reports them apart).

    ``verdict`` (and its ``severity``), over the judged speeds:

    * ``'contradicted'`` (error): the published value lies outside the measured subject range
      widened by the tolerance at the majority of them (``contradicted`` True);
    * ``'outside_range'`` (warning): not contradicted, but outside all measured subjects at every one;
    * ``'consistent'`` (info): otherwise.

    ``n_outside`` counts judged speeds beyond the tolerance, ``n_outside_range`` those beyond all
    subjects (tolerance not applied). ``evidence`` lists published, mean and subject range per check
    speed, marking those beyond the equation's data (it is quoted in the refit's ``reason``).
    """
    comp = comparison if comparison is not None else compare_with_published()
    rows = []
    for (name, reading), d in comp.groupby(["parameter", "reading"], sort=False):
        judged = d[d["inside_equation_data"]]
        beyond = d[~d["inside_equation_data"]]
        n_out, n_range = int(judged["outside"].sum()), int(judged["outside_range"].sum())
        contradicted = n_out * 2 > len(judged)
        everywhere = n_range == len(judged)
        verdict = "contradicted" if contradicted else ("outside_range" if everywhere else "consistent")
        rows.append({
            "parameter": name, "reading": reading, "unit": d["unit"].iloc[0],
            "n_check_speeds": len(judged), "n_outside": n_out, "n_outside_range": n_range,
            "contradicted": contradicted, "outside_range_everywhere": everywhere,
            "verdict": verdict, "severity": VERDICT_SEVERITY[verdict],
            "n_beyond_data": len(beyond), "beyond_data_outside": int(beyond["outside"].sum()),
            "mean_difference": float(judged["difference"].mean()),
            "max_abs_difference": float(judged["difference"].abs().max()),
            "evidence": "; ".join(
                f"{r.speed_mps:g} m/s{'' if r.inside_equation_data else ' (beyond its data)'}: published "
                f"{r.published:.3g} vs measured {r.measured_mean:.3g} "
                f"(subjects {r.measured_min:.3g}..{r.measured_max:.3g})"
                for r in d.itertuples(index=False)
            ),
        })
    return pd.DataFrame(rows)


_VERDICT_WORDS = {"contradicted": "contradicted by",
                  "outside_range": "outside both subjects' range (within the tolerance) of",
                  "consistent": "consistent with"}


def _reason(name: str, summary: pd.DataFrame, fit: RunningFit) -> str:
    """Why the refit replaces the published Table 2 equation (quoted in the JSON entry)."""
    rows = summary[summary["parameter"] == name]
    tol_text = tolerance_text(unit_of(name))
    parts = []
    for r in rows.itertuples(index=False):
        label = "" if r.reading == "signed" else f" (printed value read as a {r.reading})"
        parts.append(
            f"Table 2{label} is {_VERDICT_WORDS[r.verdict]} the measured running data: outside the subjects' range "
            f"at {r.n_outside_range} and beyond it +- {tol_text} at {r.n_outside} of "
            f"{r.n_check_speeds} check speeds ({r.evidence})"
        )
    # hip extension: contradicted only if both readings of the unsigned print are
    contradicted = bool(rows["contradicted"].all() if name == "hip_extension_deg" else rows["contradicted"].any())
    lead = ("Replaces the published equation: " if contradicted else
            "Replaces the published equation for a fit with stated statistics and domain "
            "(the published value is not contradicted beyond the tolerance): ")
    if name in ("knee_stance_flexion_pct", "knee_stance_extension_pct"):
        lead += ("Table 1/2 stance labels are swapped (the audit's knee label finding); this fit "
                 "uses the measured event the name says. ")
    return (lead + "; ".join(parts) + f". {fit.cv.selection_text()} (x² partial F p = {fit.p_quadratic:.3g}). "
            + THIN_BASE + ".")


def _data_text(name: str) -> str:
    """How the points of one running parameter were made (the entry's ``data``)."""
    how = {
        "step_length_m": "step length = speed / step frequency (one foot's strike to the other foot's next), "
                         "made dimensionless s / L",
        "step_frequency_steps_per_s": "step frequency = 2 / stride time, made dimensionless f sqrt(L / g)",
    }.get(name, "extremum found on each subject x speed mean curve by gaitdata.pipeline.extrema"
               + (" (thigh to vertical = hip flexion + pelvis tilt)" if name.startswith("hip") else "")
               + ("; % cycle from foot strike (0) to the same foot's next strike" if name.endswith("_pct") else "")
               + (f"; {unwrap_note(name)}" if unwrap_note(name) else ""))
    return (f"{THIN_BASE}; {how}; {LEG_LENGTH_ASSUMPTION}; unweighted, one point per subject x speed; extremum "
            "of each subject's own mean curve (a fit of per-subject extrema)")


def running_refit_parameters(measured: pd.DataFrame | None = None) -> dict:
    """The running refit as JSON-ready parameter entries, ``{parameter_name: entry}``.

    Each entry is `gaitdata.pipeline.models.specs.parameter_spec` (the keys of the walking
    refit) plus ``published_yi2013`` (Table 2 beside it) and ``reason`` (why it replaces the
    published equation).
    """
    data = measured_extrema(measured)
    fits = fit_running(data)
    summary = contradiction_summary(compare_with_published(data))
    published_set = published.model_set()  # once for every entry's published_yi2013
    out = {}
    for name in PARAMETERS:
        cv = fits[name].cv
        spec = parameter_spec(name, cv.fit, sources=[hamner2013_ik.SOURCE_ID], data=_data_text(name),
                              prediction=cv.prediction, selection=cv.selection_text())
        spec["published_yi2013"] = published_beside("run", name, published_set=published_set)
        spec["reason"] = _reason(name, summary, fits[name])
        out[name] = spec
    out.update(arm.arm_parameter_specs("run"))
    return out


def running_refit_block(measured: pd.DataFrame | None = None) -> dict:
    """The whole ``adult.run`` gait block of the refit set."""
    data = measured_extrema(measured)
    reference = adult_reference_leg_length_m()
    leg = float(reference["leg_length_m"])
    return {
        **speed_domains(*running_speed_domain(data), leg),
        "reference_leg_length_m": leg,
        "reference_leg_length_source": reference["source"] + "; " + LEG_LENGTH_ASSUMPTION,
        # The base is thin and every user of the block must be able to read so (issue 17 item 9).
        "thin_base": THIN_BASE,
        "parameters": running_refit_parameters(data),
    }


def fit_table(fits: dict[str, RunningFit] | None = None) -> pd.DataFrame:
    """One row per parameter: degree, coefficients, n, R², residual SE, p of the x² term."""
    fits = fits or fit_running()
    rows = []
    for name, f in fits.items():
        rows.append({
            "parameter": name, "unit_of_fit": fit_unit(name),
            "degree": f.degree, "coefficients": [float(c) for c in f.fit.coefficients],
            "n": f.fit.n, "r_squared": f.fit.r_squared, "residual_se": f.fit.residual_se,
            "r_squared_linear": f.linear.r_squared, "r_squared_quadratic": f.quadratic.r_squared,
            "p_quadratic": f.p_quadratic,
        })
    return pd.DataFrame(rows)
