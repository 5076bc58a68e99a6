"""The ``refit`` model set: this package's fits to the measured data it has.

Adult walking is fitted to adults where adults were measured. Step length and step frequency:
Schreiber 2019 (9 adults, preferred and fast speed, 18 points of single subjects, each made
dimensionless with the subject's measured leg length), Öberg 1993 (12 adult groups, normal speed) and
Hollman 2011 (8 groups aged 70+, usual speed), both made dimensionless with the 169 cm reference
leg length (their heights are not in the data). Hip, knee and shoulder: the 18 Schreiber curves.
The adults cover dimensionless speeds 0.31-0.75 (0.9-2.2 m/s at 169 cm); below that only
Schwartz 2008's children walked, so the children's five group means enter every adult fit either
pooled with the adults or with a population term (the children's level removed, their shape
kept), whichever predicts a left-out ADULT better (`fitting.fit_pooled_or_population_term`; the
degree, 1 or 2, is chosen the same way). Each entry's ``children_support`` says which, and where.

Children walking: Schwartz 2008's five speed groups alone (degree by leave-one-group-out error);
their arm is the adults' at equal dimensionless speed (labelled). Children running: adult running
scaled by dynamic similarity. Extrema: per subject, those of the subject's own mean curve
(Schreiber, Hamner: fits of per-subject extrema); Schwartz: of the group-mean curves (only means
were published; `gaitdata.pipeline.measured.mean_curve_versus_subject_extrema` shows the two
differ by 0.1-1 deg for Schreiber's adults).

Every entry has a ``prediction`` (`gaitdata.pipeline.fitting.PredictionInterval`) that counts
subjects (or groups): where a new subject's value lies.

Reference bodies (`gaitdata.pipeline.models.reference`): the paper's 169 cm adult (L = the adult rule x H)
and 108 cm child (L = the children's ratio of Snyder 1977, derived).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ...parameters import ARM_PARAMETERS, EXTREMA_PARAMETERS, STEP_PARAMETERS, scaling_of
from ...scaling import G_MPS2, dimensionless_speed, from_dimensionless, to_dimensionless
from ..extrema import unwrap_note
from ..fitting import CrossValidatedFit, PolynomialFit, fit_by_cross_validation, fit_polynomial
from ..measured import fit_column, walking_extrema
from ..sources import anthropometry, hollman2011, oberg1993, schwartz2008
from . import arm
from .adult_walking import adult_walk_parameters
from .reference import (
    adult_leg_length_m,
    adult_reference_leg_length_m,
    child_reference_leg_length_m,
    leg_ratio_entry,
)
from .running import running_refit_block
from .specs import parameter_spec, speed_domains

__all__ = [
    "STEP_FIT_DEGREE", "EXTREMA_QUADRATIC_ALPHA", "CHILD_DEGREES", "adult_reference_leg_length_m",
    "adult_walking_step_groups", "children_step_groups", "fit_steps", "overlap_agreement", "fit_walking_extrema",
    "fit_child_walking_extrema", "fit_child_steps", "model_set",
]

#: Degree of `fit_steps` (the group-mean step curves the report shows; the paper's quadratics).
STEP_FIT_DEGREE = 2
#: Significance level of the partial F-test some reports still show beside the cross-validated choice.
EXTREMA_QUADRATIC_ALPHA = 0.05
#: Degrees tried for the children's fits by leave-one-group-out error (five groups).
CHILD_DEGREES = (1, 2)


def adult_walking_step_groups(*, leg_length_m: float | None = None) -> pd.DataFrame:
    """Every group mean of speed, step length and step frequency, dimensional and dimensionless.

    Returns
    -------
    pandas.DataFrame
        One row per group: ``source``, ``group``, ``population`` (adult or child), ``n``
        (group size where the source gives it, else NaN), ``speed_hat``,
        ``step_length_hat``, ``step_frequency_hat`` (dimensionless, Hof 1996), and
        ``speed_mps``, ``step_length_m``, ``step_frequency_steps_per_s`` at the adult
        reference leg length (for Schwartz 2008 these are DERIVED by scaling; column
        ``scaled`` says so).
    """
    leg = leg_length_m or adult_leg_length_m()
    frames = []
    for loader, source in ((oberg1993.normal_speed_groups, "oberg1993"),
                           (hollman2011.usual_speed_groups, "hollman2011")):
        table = loader()
        frames.append(pd.DataFrame({
            "source": source,
            "group": table["sex"] + " " + table["age_group"],
            "population": "adult",
            "n": float("nan"),
            "speed_mps": table["speed_mps"],
            "step_length_m": table["step_length_m"],
            "step_frequency_steps_per_s": table["step_frequency_steps_per_s"],
            "scaled": False,
        }))
    adults = pd.concat(frames, ignore_index=True)
    adults["speed_hat"] = dimensionless_speed(adults["speed_mps"].to_numpy(float), leg)
    for name in STEP_PARAMETERS:
        adults[fit_column(name)] = to_dimensionless(adults[name].to_numpy(float), scaling_of(name), leg)

    children = children_step_groups()
    children = children.assign(
        speed_mps=children["speed_hat"] * math.sqrt(G_MPS2 * leg),
        scaled=True,
        **{name: from_dimensionless(children[fit_column(name)].to_numpy(float), scaling_of(name), leg)
           for name in STEP_PARAMETERS},
    )
    columns = ["source", "group", "population", "n", "speed_hat", "step_length_hat",
               "step_frequency_hat", "speed_mps", "step_length_m", "step_frequency_steps_per_s", "scaled"]
    return pd.concat([adults[columns], children[columns]], ignore_index=True)


def children_step_groups() -> pd.DataFrame:
    """Schwartz 2008 group means of dimensionless speed, step length and cadence."""
    table = schwartz2008.dimensionless_parameters()
    wide = table.pivot(index="speed_group", columns="quantity", values="mean")
    n = table[table["quantity"] == "dimensionless_speed"].set_index("speed_group")["n"]
    wide = wide.loc[list(schwartz2008.SPEED_GROUPS)]
    return pd.DataFrame({
        "source": "schwartz2008",
        "group": wide.index,
        "population": "child",
        "n": n.loc[wide.index].to_numpy(dtype=float),
        "speed_hat": wide["dimensionless_speed"].to_numpy(),
        "step_length_hat": wide["dimensionless_step_length"].to_numpy(),
        "step_frequency_hat": wide["dimensionless_cadence"].to_numpy(),
    }).reset_index(drop=True)


def fit_steps(groups: pd.DataFrame, *, degree: int = STEP_FIT_DEGREE) -> dict[str, PolynomialFit]:
    """Quadratic fits of dimensionless step length and step frequency against dimensionless speed."""
    return {name: fit_polynomial(groups["speed_hat"], groups[fit_column(name)], degree=degree)
            for name in STEP_PARAMETERS}


def overlap_agreement() -> pd.DataFrame:
    """Adult group means against the children-only (Schwartz 2008) curve at the same speed.

    Returns one row per adult group and parameter with the dimensionless value, the children's
    curve there, and the relative difference (adult / children - 1).
    """
    groups = adult_walking_step_groups()
    children = groups[groups["source"] == "schwartz2008"]
    adults = groups[groups["population"] == "adult"]
    fits = fit_steps(children)
    rows = []
    for name, fit in fits.items():
        predicted = fit(adults["speed_hat"])
        observed = adults[fit_column(name)].to_numpy()
        for (source, group, x), obs, pred in zip(adults[["source", "group", "speed_hat"]].itertuples(index=False),
                                                 observed, predicted):
            rows.append({"parameter": name, "source": source, "group": group, "speed_hat": x,
                         "adult_hat": obs, "children_curve_hat": pred,
                         "relative_difference": obs / pred - 1.0})
    return pd.DataFrame(rows)


def fit_walking_extrema(groups: pd.DataFrame | None = None, *, degree: int | None = None) -> dict[str, PolynomialFit]:
    """Fit every extremum angle and % cycle of the children against dimensionless speed (one point per group).

    Parameters
    ----------
    groups : pandas.DataFrame, optional
        A `gaitdata.pipeline.measured.walking_extrema` table (default: at the reference leg length).
    degree : int, optional
        ``None`` (the refit's rule): degree 1 or 2 by leave-one-group-out error
        (`fit_child_walking_extrema`); an integer forces that degree (for comparisons).

    Returns
    -------
    dict
        ``<extremum>_deg`` / ``_pct`` -> `PolynomialFit` in dimensionless speed.
    """
    if groups is None:
        groups = walking_extrema(leg_length_m=adult_leg_length_m())
    if degree is not None:
        return {name: fit_polynomial(groups["speed_hat"], groups[name], degree=degree) for name in EXTREMA_PARAMETERS}
    return {name: cv.fit for name, cv in fit_child_walking_extrema(groups).items()}


def _pooled_sd(sds, ns) -> tuple[float, int]:
    """Pooled SD of groups (sum (n-1) sd^2 / sum (n-1)) and its degrees of freedom."""
    sds, ns = np.asarray(sds, dtype=float), np.asarray(ns, dtype=float)
    dof = float(np.sum(ns - 1))
    return float(np.sqrt(np.sum((ns - 1) * sds**2) / dof)), int(dof)


def _group_sizes(groups=None) -> np.ndarray:
    """Children per speed group, in the order of ``groups`` (default every group)."""
    dims = schwartz2008.dimensionless_parameters()
    n = dims[dims["quantity"] == "dimensionless_speed"].set_index("speed_group")["n"]
    return n.loc[list(schwartz2008.SPEED_GROUPS if groups is None else groups)].to_numpy(float)


def _extremum_sd(groups: pd.DataFrame, name: str) -> np.ndarray:
    """Per group, the published between-child SD of the curve at the extremum (the hip JOINT's for the thigh)."""
    joints = schwartz2008.joint_curves(("hip", "knee"))
    joint = "hip" if name.startswith("hip") else "knee"
    out = []
    for group, pct in zip(groups["speed_group"], groups[name.replace("_deg", "_pct")]):
        curve = joints[(joints["speed_group"] == group) & (joints["joint"] == joint)].sort_values("cycle_pct")
        out.append(float(np.interp(pct % 100.0, curve["cycle_pct"], curve["sd_deg"])))
    return np.array(out)


#: Schwartz 2008 gait events whose published between-child SD stands for that of an extremum's timing.
TIMING_SD_EVENTS = ("opposite_foot_off", "opposite_foot_contact", "foot_off")
#: How the children's timing SD is had (quoted in the JSON).
TIMING_SD_RULE = (
    "between-child SD of an extremum's timing = the pooled published SD of Schwartz 2008's gait events "
    "(opposite foot off, opposite foot contact, foot off; pooled over events and groups, weights n - 1): no "
    "per-child timing of an extremum is published, so the children are taken to vary in an extremum's timing as "
    "much as in their gait events' (an assumption)"
)


def _timing_sd(groups) -> tuple[float, int]:
    """Pooled published SD (% cycle) of the children's gait events (`TIMING_SD_RULE`) and its dof."""
    events = schwartz2008.cycle_events().set_index(["speed_group", "event"])
    order = list(groups)
    sizes = _group_sizes(order)
    sds = [float(events.loc[(g, e), "sd_pct"]) for g in order for e in TIMING_SD_EVENTS]
    ns = [n for n in sizes for _ in TIMING_SD_EVENTS]
    sd, _ = _pooled_sd(sds, ns)
    return sd, int(np.sum(sizes - 1))


def fit_child_walking_extrema(groups: pd.DataFrame | None = None) -> dict[str, CrossValidatedFit]:
    """Children's extrema.

    Degree 1 or 2 by leave-one-group-out error; every prediction for a new child: angles with the
    pooled published SD of the curve at the extremum, timings with the pooled published SD of the
    gait events (`TIMING_SD_RULE`).
    """
    groups = groups if groups is not None else walking_extrema(leg_length_m=adult_leg_length_m())
    n = _group_sizes(groups["speed_group"])
    timing_sd = _timing_sd(groups["speed_group"])
    out = {}
    for name in EXTREMA_PARAMETERS:
        sd, dof = timing_sd
        if name.endswith("_deg"):
            sd, dof = _pooled_sd(_extremum_sd(groups, name), n)
        out[name] = fit_by_cross_validation(groups["speed_hat"], groups[name], groups["speed_group"],
                                            degrees=CHILD_DEGREES, unit_kind="groups", residual_sd=sd, residual_dof=dof)
    return out


def fit_child_steps(groups: pd.DataFrame | None = None) -> dict[str, CrossValidatedFit]:
    """Children's dimensionless step length and frequency.

    Degree by leave-one-group-out error, prediction for a new child (residual SD = the pooled
    published between-child SD).
    """
    groups = groups if groups is not None else children_step_groups()
    dims = schwartz2008.dimensionless_parameters().set_index(["quantity", "speed_group"])
    order = list(groups["group"])
    out = {}
    for name, quantity in (("step_length_m", "dimensionless_step_length"),
                           ("step_frequency_steps_per_s", "dimensionless_cadence")):
        sd, dof = _pooled_sd([dims.loc[(quantity, g), "sd"] for g in order],
                             [dims.loc[(quantity, g), "n"] for g in order])
        out[name] = fit_by_cross_validation(groups["speed_hat"], groups[fit_column(name)], groups["group"],
                                            degrees=CHILD_DEGREES, unit_kind="groups", residual_sd=sd, residual_dof=dof)
    return out


_CHILD_STEP_DATA = ("Schwartz 2008 five speed groups of typically developing children (group means of dimensionless "
                    "speed, step length, cadence); prediction residual_sd = the pooled published between-child SD")
_CHILD_EXTREMA_DATA = (
    "extrema of the mean curves of Schwartz 2008's five speed groups (children; hip as thigh to the vertical = hip "
    "flexion - pelvic tilt, derived), one point per group, against the group mean dimensionless speed; prediction: "
    "angles for a new child (residual_sd = pooled published SD of the curve at the extremum, the hip JOINT's for the "
    "thigh), % cycle for a new child too (" + TIMING_SD_RULE + ")"
)


def _adult_walk(arm_specs: dict) -> tuple[dict, dict]:
    """The adult walking block and the landmark sensitivity of its fits (`landmark_sensitivity`).

    Both returned, the arguments left as they are: the validation's rebuilds reuse the pair while
    no walking study has a unit held out (`gaitdata.pipeline.validation.incremental.BY_CONTENT`).
    """
    reference = adult_reference_leg_length_m()
    leg = reference["leg_length_m"]
    sensitivity: dict = {}
    parameters, (lo, hi) = adult_walk_parameters(arm_specs, sensitivity=sensitivity)
    block = {
        **speed_domains(lo, hi, leg),
        "reference_leg_length_m": leg,
        "reference_leg_length_source": reference["source"],
        "leg_length_to_height_ratio": leg_ratio_entry("adult"),
        "parameters": parameters,
    }
    return block, sensitivity


def landmark_block(sensitivity: dict) -> dict:
    """The refit's ``leg_length_landmark``: the one landmark, the rules, each data set's leg length, the sensitivity."""
    return {
        "landmark": anthropometry.LEG_LANDMARK,
        "adult_rule": {"ratio": anthropometry.leg_length_to_height_ratio().ratio,
                       "derivation": anthropometry.leg_length_to_height_ratio().provenance["derivation"]},
        "child_rule": {"derivation": anthropometry.CHILD_RATIO_DERIVATION,
                       "meets_the_adult_rule_at_height_m": float(anthropometry.child_ratio_table()["stature_cm"].max())
                       / 100.0},
        "data_sets": {
            "schreiber2019": ("the adult rule x each walker's measured height; the data set's own measured leg "
                              "lengths (another landmark, protocol not read) are kept in data/raw but not used: they "
                              "predict the walkers' own held-out steps worse than their heights do "
                              "(benchmarks/validation.py); the sensitivity below shows that landmark"),
            "hamner2013_ik": "the adult rule x each runner's measured height (no leg length was measured)",
            "oberg1993": "the adult rule x the 169 cm reference height (the groups' heights are not in the data)",
            "hollman2011": "the adult rule x the 169 cm reference height (the groups' heights are not in the data)",
            "schwartz2008": "published dimensionless with its own leg length: " + anthropometry.LEG_LANDMARK_ASSUMPTION,
        },
        "sensitivity": sensitivity,
    }


def _child_walk(arm_specs: dict) -> dict:
    reference = child_reference_leg_length_m()
    leg = reference["leg_length_m"]
    groups = children_step_groups()
    parameters = {}
    for name, cv in fit_child_steps(groups).items():
        parameters[name] = parameter_spec(name, cv.fit, sources=["schwartz2008"], data=_CHILD_STEP_DATA,
                                          prediction=cv.prediction, selection=cv.selection_text())
    for name, cv in fit_child_walking_extrema().items():  # the paper has no child equations
        data = _CHILD_EXTREMA_DATA + (f"; {unwrap_note(name)}" if unwrap_note(name) else "")
        parameters[name] = parameter_spec(name, cv.fit, sources=["schwartz2008"], data=data,
                                          prediction=cv.prediction, selection=cv.selection_text())
    parameters.update(arm.as_child(arm_specs))
    return {
        **speed_domains(float(groups["speed_hat"].min()), float(groups["speed_hat"].max()), leg),
        "reference_leg_length_m": leg,
        "reference_leg_length_source": reference["source"],
        "leg_length_to_height_ratio": leg_ratio_entry("child"),
        "parameters": parameters,
    }


def _child_run_scaled(adult_run: dict, child_walk: dict) -> dict:
    """Adult running made a child's by dynamic similarity: there are no children's running data.

    The parameters are the adult running fits in dimensionless form, unchanged (the arm labelled as
    the adults'); only the reference leg length is the child's. Labelled as such in the block and
    in every value's provenance (`GaitModel.params`).
    """
    leg = child_walk["reference_leg_length_m"]
    parameters = dict(adult_run["parameters"])
    parameters.update(arm.as_child({name: parameters[name] for name in ARM_PARAMETERS}))
    return {
        **speed_domains(*adult_run["speed_domain_dimensionless"], leg),
        "reference_leg_length_m": leg,
        "reference_leg_length_source": child_walk["reference_leg_length_source"],
        "leg_length_to_height_ratio": child_walk["leg_length_to_height_ratio"],
        "thin_base": adult_run["thin_base"],
        "scaled_from": {
            "population": "adult",
            "gait": "run",
            "rule": "dynamic similarity (Hof 1996): same dimensionless values at the same v / sqrt(g L)",
            "label": "adult running scaled to the child by dynamic similarity; no child running data",
        },
        "parameters": parameters,
    }


def model_set() -> dict:
    """Return the ``refit`` model set as a JSON-ready dictionary."""
    adult_run = running_refit_block()
    adult_run["leg_length_to_height_ratio"] = leg_ratio_entry("adult")
    walk_arm = arm.arm_parameter_specs("walk")
    child_walk = _child_walk(walk_arm)
    ratio, provenance = anthropometry.leg_length_to_height_ratio()
    adult_walk, sensitivity = _adult_walk(walk_arm)
    return {
        "description": (
            "Fits by gaitdata to the measured data in data/raw. Parameters are polynomials in "
            "dimensionless speed v / sqrt(g L) (Hof 1996) giving dimensionless values, scaled to "
            "the caller's leg length. Every parameter has a prediction interval that counts subjects "
            "(or groups). Parameters this set lacks are answered from the yi2013 set and flagged as "
            "such by GaitModel.params. A body's leg length from its height: the ratio of its own "
            "population block (leg_length_to_height_ratio; the top-level ratio is the adult one)."
        ),
        "leg_length_to_height_ratio": {"ratio": ratio, "landmark": provenance["landmark"],
                                       "source": f"{provenance['derivation']}; read from {provenance['read_from']}"},
        "leg_length_landmark": landmark_block(sensitivity),
        "populations": {
            "adult": {"walk": adult_walk, "run": adult_run},
            "child": {"walk": child_walk, "run": _child_run_scaled(adult_run, child_walk)},
        },
    }
