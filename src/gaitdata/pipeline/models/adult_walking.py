"""Adult walking fitted to adults, with the children's shape only where the choice says so.

Points (`step_points`, `extrema_points`): one row per unit x speed. Adults: Schreiber 2019
subjects (individuals, two self-selected speeds each, each made dimensionless with the landmark's
leg length from his own height), and for the steps the Öberg 1993 and Hollman 2011 group means
(made dimensionless with the 169 cm reference leg length: their heights are not in the data).
Children: Schwartz 2008's five speed-group means (dimensionless as published; hip = thigh to the vertical, derived).

Each parameter is fitted by `gaitdata.pipeline.fitting.fit_pooled_or_population_term`: pooled
(children's points on the adults' curve) or with a population term (children offset), degree 1 or
2, the candidate with the lowest leave-one-ADULT-unit-out error. Adults cover dimensionless speeds
`adult_speed_range` (0.31-0.75); below it the curve rests on the children's points alone.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pandas as pd

from ...parameters import EXTREMA_PARAMETERS, STEP_PARAMETERS, scaling_of
from ...scaling import dimensionless_speed, to_dimensionless
from ..extrema import unwrap_note
from ..fitting import CANDIDATE_FORMS, PopulationFit, fit_pooled_or_population_term
from ..measured import ADULT_LEG_RULE, WALKING_SUBJECTS_BASE, fit_column, subject_extrema, walking_extrema
from ..sources import hollman2011, oberg1993, schwartz2008
from . import arm, published
from .published import REFERENCE_HEIGHT_M
from .reference import adult_leg_length_m
from .specs import fit_unit, parameter_spec, published_beside

__all__ = ["step_points", "extrema_points", "walking_points", "adult_speed_range", "fit_adult_walking",
           "children_support_text", "adult_walk_parameters", "SENSITIVITY_BODIES", "landmark_sensitivity",
           "at_landmark"]


def _schwartz_points(columns: dict) -> pd.DataFrame:
    dims = schwartz2008.dimensionless_parameters().pivot(index="speed_group", columns="quantity", values="mean")
    order = list(schwartz2008.SPEED_GROUPS)
    return pd.DataFrame({"source": "schwartz2008", "unit": [f"schwartz2008 {g}" for g in order],
                         "child": True, "individual": False,
                         "speed_hat": dims.loc[order, "dimensionless_speed"].to_numpy(float),
                         **{k: dims.loc[order, v].to_numpy(float) for k, v in columns.items()}})


def step_points() -> pd.DataFrame:
    """Every point of the adult walking step fits (dimensionless, Hof 1996).

    Returns
    -------
    pandas.DataFrame
        ``source``, ``unit`` (subject or group), ``child`` (bool), ``individual`` (a single
        subject's point, not a group mean), ``speed_hat``, ``step_length_hat``, ``step_frequency_hat``,
        and for the adults ``height_m`` and the ``leg_length_m`` the point was made dimensionless with
        (groups: the 169 cm reference body; NaN for the children, published dimensionless).
    """
    subjects = subject_extrema("schreiber2019")
    frames = [pd.DataFrame({"source": "schreiber2019", "unit": "schreiber2019 " + subjects["subject"],
                            "child": False, "individual": True, "speed_hat": subjects["speed_hat"],
                            "step_length_hat": subjects["step_length_hat"],
                            "step_frequency_hat": subjects["step_frequency_hat"],
                            "height_m": subjects["height_m"], "leg_length_m": subjects["leg_length_m"]})]
    leg = adult_leg_length_m()
    for loader, source in ((oberg1993.normal_speed_groups, "oberg1993"),
                           (hollman2011.usual_speed_groups, "hollman2011")):
        table = loader()
        frames.append(pd.DataFrame({
            "source": source, "unit": source + " " + table["sex"] + " " + table["age_group"], "child": False,
            "individual": False, "speed_hat": dimensionless_speed(table["speed_mps"].to_numpy(float), leg),
            **{fit_column(n): to_dimensionless(table[n].to_numpy(float), scaling_of(n), leg)
               for n in STEP_PARAMETERS}, "height_m": REFERENCE_HEIGHT_M, "leg_length_m": leg}))
    frames.append(_schwartz_points({"step_length_hat": "dimensionless_step_length",
                                    "step_frequency_hat": "dimensionless_cadence"}))
    return pd.concat(frames, ignore_index=True)


def extrema_points() -> pd.DataFrame:
    """Every point of the adult walking extrema fits: Schreiber subjects x speeds and Schwartz groups.

    Returns
    -------
    pandas.DataFrame
        ``source``, ``unit``, ``child``, ``individual``, ``speed_hat``, every
        `gaitdata.parameters.EXTREMA_PARAMETERS` (timings unwrapped), and ``height_m``,
        ``leg_length_m`` as in `step_points`.
    """
    subjects = subject_extrema("schreiber2019")
    adults = pd.DataFrame({"source": "schreiber2019", "unit": "schreiber2019 " + subjects["subject"],
                           "child": False, "individual": True, "speed_hat": subjects["speed_hat"],
                           **{n: subjects[n] for n in EXTREMA_PARAMETERS}, "height_m": subjects["height_m"],
                           "leg_length_m": subjects["leg_length_m"]})
    groups = walking_extrema(leg_length_m=adult_leg_length_m())
    children = pd.DataFrame({"source": "schwartz2008", "unit": "schwartz2008 " + groups["speed_group"],
                             "child": True, "individual": False, "speed_hat": groups["speed_hat"],
                             **{n: groups[n] for n in EXTREMA_PARAMETERS}})
    return pd.concat([adults, children], ignore_index=True)


def adult_speed_range(points: pd.DataFrame) -> tuple[float, float]:
    """Dimensionless speed range of the adults' points."""
    adults = points.loc[~points["child"], "speed_hat"]
    return float(adults.min()), float(adults.max())


def _fit(points: pd.DataFrame, column: str, forms=CANDIDATE_FORMS) -> PopulationFit:
    return fit_pooled_or_population_term(points["speed_hat"], points[column], points["unit"], points["child"],
                                         individual=points["individual"], forms=forms)


#: Step forms tried: those of the extrema and cubics (steps span the widest speed range, children's
#: very slow to adults' fast walking).
STEP_FORMS = CANDIDATE_FORMS + (("pooled", 3), ("population term", 3))
#: Largest |step length x step frequency / speed - 1| (dimensionless) a pair of step fits may have
#: over its domain: in steady gait the product IS the speed.
PRODUCT_TOLERANCE = 0.03


def _product_error(fits: dict) -> float:
    lo = max(f.fit.x_min for f in fits.values())
    hi = min(f.fit.x_max for f in fits.values())
    x = np.linspace(lo, hi, 200)
    product = fits["step_length_m"].fit(x) * fits["step_frequency_steps_per_s"].fit(x)
    return float(np.max(np.abs(product / x - 1.0)))


def _step_fits(points: pd.DataFrame) -> dict[str, PopulationFit]:
    """Step length and frequency with ONE form for both.

    The form is chosen by summed relative leave-one-out error (each error over its best) among the
    forms whose length x frequency stays within
    `PRODUCT_TOLERANCE` of the speed over the domain (the one closest to it if none does): two
    independent fits can bend apart where only the children walked.
    """
    free = {name: _fit(points, fit_column(name), forms=STEP_FORMS) for name in STEP_PARAMETERS}
    common = [k for k in STEP_FORMS if all(k in f.cv_rmse for f in free.values())]
    pairs = {k: {name: _fit(points, fit_column(name), forms=(k,)) for name in STEP_PARAMETERS} for k in common}
    # Pooling is tested: a pooled pair only where neither parameter's child offset is significant.
    common = [k for k in common if not (k[0] == "pooled" and any(f.offset_test.significant
                                                                  for f in pairs[k].values()))] or common
    error = {k: _product_error(pairs[k]) for k in common}
    feasible = [k for k in common if error[k] <= PRODUCT_TOLERANCE] or [min(common, key=error.get)]
    score = {k: sum(f.cv_rmse[k] / min(f.cv_rmse.values()) for f in free.values()) for k in feasible}
    chosen = feasible[0]
    for key in feasible:
        if score[key] < score[chosen] * (1.0 - 0.02):
            chosen = key
    return {name: dataclasses.replace(fit, cv_rmse=free[name].cv_rmse, prediction=_person_prediction(fit, name))
            for name, fit in pairs[chosen].items()}


#: How the adult step parameters' between-person SD is had (the entry's ``prediction.method`` says it too).
STEP_PERSON_SD_RULE = (
    "residual_sd = RMS of the between-person SD estimates of every adult sample: the Schreiber walkers' SD about "
    "the curve and each Öberg 1993 / Hollman 2011 group's published SD at its mean speed (sqrt(sd^2 - (slope x "
    "speed sd)^2), the slope the curve's there, at least a quarter of sd; dimensionless with the 169 cm reference "
    "body): a new adult of any of these samples (21-90 y)"
)


def _group_person_sds(fit: PopulationFit, name: str) -> list[float]:
    """Each adult group's between-person SD at its mean speed, dimensionless (`STEP_PERSON_SD_RULE`)."""
    from ...scaling import G_MPS2
    from ..fitting import person_sd_at_speed

    leg = adult_leg_length_m()
    slope = np.polynomial.polynomial.polyder(fit.fit.coefficients)
    out = []
    for table in (oberg1993.normal_speed_groups(), hollman2011.usual_speed_groups()):
        column = "step_length_sd_m" if name == "step_length_m" else "step_frequency_sd_steps_per_s"
        sd = to_dimensionless(table[column].to_numpy(float), scaling_of(name), leg)
        hat = dimensionless_speed(table["speed_mps"].to_numpy(float), leg)
        speed_sd = table["speed_sd_mps"].to_numpy(float) / np.sqrt(G_MPS2 * leg)
        out += [person_sd_at_speed(s, float(np.polynomial.polynomial.polyval(h, slope)), v)
                for s, h, v in zip(sd, hat, speed_sd)]
    return out


def _person_prediction(fit: PopulationFit, name: str):
    """The step fit's prediction with the between-person SD of every adult sample (`STEP_PERSON_SD_RULE`)."""
    from ..fitting import pooled_person_sd

    estimates = [fit.prediction.residual_sd] + _group_person_sds(fit, name)
    return dataclasses.replace(fit.prediction, residual_sd=pooled_person_sd(estimates),
                               method=f"{fit.prediction.method}; {STEP_PERSON_SD_RULE} ({len(estimates)} estimates)")


def fit_adult_walking(points: dict | None = None) -> dict[str, PopulationFit]:
    """Step length, step frequency (dimensionless) and every extremum of adult walking.

    ``points``: ``{"steps": step_points(), "extrema": extrema_points()}`` if already made.

    Returns
    -------
    dict
        Parameter name -> `gaitdata.pipeline.fitting.PopulationFit` (the adult curve; ``form``,
        ``cv_rmse`` the evidence of the choice, ``prediction`` counting subjects). The two step
        parameters share one form (`_step_fits`).
    """
    points = points or walking_points()
    steps, extrema = points["steps"], points["extrema"]
    out = _step_fits(steps)
    out.update({name: _fit(extrema, name) for name in EXTREMA_PARAMETERS})
    return out


def children_support_text(fit: PopulationFit, adult_range: tuple[float, float], unit: str = "") -> str:
    """Where the children's points carry an adult curve, and the test of pooling (the entry's ``children_support``).

    The offset test (`gaitdata.pipeline.fitting.population_offset_test`, at the chosen degree) is
    quoted either way: pooled only where the children's offset is not significant.
    """
    lo, hi = adult_range
    test = fit.offset_test.text(unit) if fit.offset_test is not None else "offset not tested"
    if fit.form == "pooled":
        return (f"pooled: the offset of the Schwartz 2008 children's group means from the adults' curve is not "
                f"significant ({test}), and one curve through both predicts a left-out adult best; the children "
                f"carry the curve below dimensionless speed {lo:.3f} (adults measured at {lo:.3f}-{hi:.3f})")
    reason = ("the children's offset is significant" if fit.offset_test is not None and fit.offset_test.significant
              else "a population term predicts a left-out adult best")
    return (f"population term: {reason} ({test}), so the children's level is removed (fitted offset "
            f"{fit.other_offset:+.4g} at equal dimensionless speed); their shape alone carries the curve below "
            f"{lo:.3f} (adults measured at {lo:.3f}-{hi:.3f})")


_STEP_DATA = (WALKING_SUBJECTS_BASE + "; Öberg 1993 (12 adult groups, normal speed) and Hollman 2011 (8 groups "
              "aged 70+, usual speed), group means made dimensionless with the 169 cm reference leg length (their "
              "heights are not in the data); Schwartz 2008 children's 5 group means (see children_support); "
              + ADULT_LEG_RULE)
_EXTREMA_DATA = (WALKING_SUBJECTS_BASE + "; extremum of each subject's own mean curve (thigh to the vertical from "
                 "the hip joint centre, 3-D knee flexion); Schwartz 2008 children's 5 group-mean curves (hip = "
                 "hip flexion - pelvic tilt, derived; see children_support); " + ADULT_LEG_RULE)


def walking_points() -> dict:
    """``{"steps": step_points(), "extrema": extrema_points()}``: every point of the adult walking fits."""
    return {"steps": step_points(), "extrema": extrema_points()}


def adult_walk_parameters(arm_specs: dict | None = None, *, sensitivity: dict | None = None
                          ) -> tuple[dict, tuple[float, float]]:
    """The adult walking entries (steps, extrema, arm) and the dimensionless speed range of all their points.

    ``arm_specs``: the walking arm entries (`gaitdata.pipeline.models.arm.arm_parameter_specs`), made here
    if not given. ``sensitivity``: a dict to fill with `landmark_sensitivity` of these fits.
    """
    points = walking_points()
    fits = fit_adult_walking(points)
    if sensitivity is not None:
        sensitivity.update(landmark_sensitivity(fits, points))
    adult_range = adult_speed_range(points["steps"])
    published_set = published.model_set()  # once for every entry's published_yi2013
    parameters = {}
    for name, fit in fits.items():
        data = _STEP_DATA if name in STEP_PARAMETERS else _EXTREMA_DATA
        if unwrap_note(name):
            data += f"; {unwrap_note(name)}"
        sources = (["schreiber2019", "oberg1993", "hollman2011", "schwartz2008"] if name in STEP_PARAMETERS
                   else ["schreiber2019", "schwartz2008"])
        selection = fit.selection_text()
        if name in STEP_PARAMETERS:
            selection += (f"; one form for both step parameters, among those whose length x frequency stays within "
                          f"{PRODUCT_TOLERANCE:.0%} of the speed over the domain")
        spec = parameter_spec(name, fit.fit, sources=sources, data=data, prediction=fit.prediction,
                              selection=selection)
        spec["children_support"] = children_support_text(fit, adult_range, fit_unit(name))
        if fit.offset_test is not None:
            spec["children_offset"] = fit.offset_test.to_json()
        beside = published_beside("walk", name, published_set=published_set)
        if beside is not None:
            spec["published_yi2013"] = beside
        parameters[name] = spec
    parameters.update(arm_specs if arm_specs is not None else arm.arm_parameter_specs("walk"))
    lo = min(float(np.min(f.fit.x_min)) for f in fits.values())
    hi = max(float(np.max(f.fit.x_max)) for f in fits.values())
    return parameters, (lo, hi)


#: Bodies and speeds the landmark sensitivity is shown at: the presets' adult at 5 and 8 km/h.
SENSITIVITY_BODIES = (("adult", 1.80, 5.0 / 3.6), ("adult", 1.80, 8.0 / 3.6))
#: Parameters the sensitivity shows.
SENSITIVITY_PARAMETERS = ("step_length_m", "step_frequency_steps_per_s", "hip_flexion_deg", "knee_swing_flexion_deg",
                          "knee_swing_flexion_pct")


def _refit_same_form(points: pd.DataFrame, column: str, fit: PopulationFit) -> tuple:
    """(coefficients of the adults' curve, offset test) with the chosen form and degree, refitted on ``points``."""
    from ..fitting import design_matrix, population_offset_test

    other = points["child"].to_numpy(float)
    x, y = points["speed_hat"].to_numpy(float), points[column].to_numpy(float)
    design = design_matrix(x, fit.degree, other if fit.form == "population term" else None)
    coefficients, *_ = np.linalg.lstsq(design, y, rcond=None)
    test = population_offset_test(x, y, points["unit"], other, degree=fit.degree)
    return coefficients[:fit.degree + 1], test


def at_landmark(points: pd.DataFrame, ratio: float) -> pd.DataFrame:
    """``points`` with every adult made dimensionless with leg length = ``ratio`` x height (another landmark).

    Speeds scale with ``sqrt(L_old / L_new)``, step lengths with ``L_old / L_new``, step frequencies
    with ``sqrt(L_new / L_old)`` (Hof 1996); angles and timings do not; the children (published
    dimensionless) are left as they are.
    """
    out = points.copy()
    adults = ~out["child"].to_numpy(bool)
    old = out.loc[adults, "leg_length_m"].to_numpy(float)
    new = ratio * out.loc[adults, "height_m"].to_numpy(float)
    out.loc[adults, "speed_hat"] = out.loc[adults, "speed_hat"].to_numpy(float) * np.sqrt(old / new)
    if "step_length_hat" in out:
        out.loc[adults, "step_length_hat"] = out.loc[adults, "step_length_hat"].to_numpy(float) * old / new
        frequency = out.loc[adults, "step_frequency_hat"].to_numpy(float)
        out.loc[adults, "step_frequency_hat"] = frequency * np.sqrt(new / old)
    out.loc[adults, "leg_length_m"] = new
    return out


def landmark_sensitivity(fits: dict[str, PopulationFit] | None = None, points: dict | None = None) -> dict:
    """How the adult walking refit moves with the leg-length landmark: the ``leg_length_landmark.sensitivity`` block.

    For each landmark of `gaitdata.pipeline.sources.anthropometry.landmark_alternatives` (adult
    leg length = ratio x height for every adult, `at_landmark`), each shown parameter is refitted
    in the rule's form and degree (not re-chosen): the children's offset and its test, and the
    values for `SENSITIVITY_BODIES` (leg length by the same landmark), with their change from the
    rule's in per cent.
    """
    from ...scaling import G_MPS2, from_dimensionless
    from ..sources import anthropometry

    rule = points or walking_points()
    fits = fits or fit_adult_walking(rule)
    rows, base = [], {}
    for landmark, (ratio, _) in anthropometry.landmark_alternatives().items():
        points = rule if landmark == "trochanteric_height" else {k: at_landmark(v, ratio) for k, v in rule.items()}
        for name in SENSITIVITY_PARAMETERS:
            table = points["steps" if name in STEP_PARAMETERS else "extrema"]
            coefficients, test = _refit_same_form(table, fit_column(name), fits[name])
            for population, height, speed in SENSITIVITY_BODIES:
                leg = ratio * height
                hat = speed / np.sqrt(G_MPS2 * leg)
                value = float(from_dimensionless(np.polyval(coefficients[::-1], hat), scaling_of(name), leg))
                key = (name, height, speed)
                base.setdefault(key, value)
                rows.append({"landmark": landmark, "leg_length_to_height_ratio": ratio, "parameter": name,
                             "population": population, "height_m": height, "speed_mps": speed, "value": value,
                             "change_pct": 100.0 * (value / base[key] - 1.0),
                             "children_offset": test.offset, "children_offset_t": test.t,
                             "children_offset_p": test.p_value})
    return {"method": ("adult points made dimensionless with each landmark (leg length = ratio x height for every "
                       "adult; the rule is trochanteric_height), each "
                       "parameter refitted in the rule's form and degree; values for the body at the speed with "
                       "the same landmark; change_pct against the rule"),
            "landmarks": {name: {"leg_length_to_height_ratio": ratio, "what": what}
                          for name, (ratio, what) in anthropometry.landmark_alternatives().items()},
            "rows": rows}
