"""What the children notebook (Figures 11 and 12) computes: children's legs, curves and tables.

The paper's children data ([14], 20 Brazilian children aged 3-6) are missing. Walking is shown
with the Schwartz 2008 group means, fitted in dimensionless form and scaled to a 108 cm and a
115 cm child by dynamic similarity (Hof 1996); running with what the coefficient JSON offers
for children and the published adult running equations scaled to the children. Every scaled
value is DERIVED. A child's leg length is its height times the children's trochanteric height /
stature at that stature (Snyder 1977, `gaitdata.pipeline.sources.anthropometry`), the ratio the
coefficient JSON's child blocks carry and the runtime applies to a child's height.

Units: speeds m/s, leg lengths and step lengths m, step frequency steps/s.
"""

from __future__ import annotations

import inspect
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...model import GaitModel
from ...scaling import G_MPS2, from_dimensionless
from ..models import running
from ..sources import anthropometry
from .tables import dimensional_coefficients, step_params

__all__ = [
    "CHILD_HEIGHTS_CM", "CURVE_POINTS", "ChildrenRunning", "child_leg_lengths_m", "leg_length_assumption",
    "child_gaits_offered", "model_curve", "child_walking_curves", "children_walking_fits_table",
    "children_walking_scaled_table",
    "running_offer_statement", "DEFAULT_MODEL_SET", "ADVICE_SPEED_MPS", "running_advice", "children_running",
]

#: Body heights of the two children shown (cm): the paper's average six-year-old and a 115 cm child.
CHILD_HEIGHTS_CM = (108, 115)

#: Speeds at which each curve from the coefficient JSON is evaluated over its domain.
CURVE_POINTS = 60

#: Dimensionless speeds at which `children_walking_scaled_table` tabulates the scaled fits.
TABLE_POINTS = 5

#: The step parameters of Figure 11 and how each scales with leg length.
_STEP_KINDS = {"step_length_m": "length", "step_frequency_steps_per_s": "frequency"}


def child_leg_lengths_m(heights_cm=CHILD_HEIGHTS_CM) -> dict[str, float]:
    """Leg length (m, DERIVED: the children's ratio at that stature x height), keyed like "108 cm child".

    Parameters
    ----------
    heights_cm : sequence of int or float
        Body heights, cm.

    Returns
    -------
    dict of str to float
    """
    return {f"{h} cm child": anthropometry.leg_length_from_height(
        h / 100.0, anthropometry.child_leg_length_to_height_ratio(h / 100.0).ratio) for h in heights_cm}


def leg_length_assumption() -> str:
    """One line: the leg-length ratio used for the children and where it comes from."""
    ratios = {h: anthropometry.child_leg_length_to_height_ratio(h / 100.0) for h in CHILD_HEIGHTS_CM}
    provenance = next(iter(ratios.values())).provenance
    return ("leg length = height x the children's trochanteric height / stature at that stature ("
            + ", ".join(f"{r.ratio:.4f} at {h} cm" for h, r in ratios.items())
            + f"; DERIVED: {provenance['derivation']})")


def child_gaits_offered(model) -> dict[str, tuple[str, ...]]:
    """Gaits each model set of the coefficient JSON offers for children.

    Parameters
    ----------
    model : gaitdata.GaitModel

    Returns
    -------
    dict of str to tuple of str
        Model set name to its child gaits (empty: no child model).
    """
    return {name: model.gaits(population="child", model_set=name) for name in model.model_sets}


def model_curve(model, *, population: str, gait: str, leg_length_m: float, model_set: str = "refit",
                points: int = CURVE_POINTS) -> tuple[pd.DataFrame, dict]:
    """Return a gait's parameters over its whole speed domain for a leg length, as the JSON gives them.

    Parameters
    ----------
    model : gaitdata.GaitModel
    population : {"adult", "child"}
    gait : {"walk", "run"}
    leg_length_m : float
        Leg length, m.
    model_set : str
        Model set of the JSON (``"refit"`` or ``"yi2013"``).
    points : int
        Speeds, evenly spaced over the domain (m/s) for that leg length.

    Returns
    -------
    tuple of (pandas.DataFrame, dict)
        `gaitdata.GaitParameters.to_frame` (``speed_mps``, ``step_length_m``, ...) and the
        parameters' provenance (name to text).
    """
    lo, hi = model.speed_domain_mps(population=population, gait=gait, model_set=model_set,
                                    leg_length_m=leg_length_m)
    params = step_params(model, np.linspace(lo, hi, points), population=population, gait=gait,
                         model_set=model_set, leg_length_m=leg_length_m)
    return params.to_frame(), params.provenance


def child_walking_curves(model, children: dict[str, float]) -> dict[str, pd.DataFrame]:
    """Return the refit child walking model of the JSON for each child, labelled with its provenance.

    Parameters
    ----------
    model : gaitdata.GaitModel
    children : dict of str to float
        Label to leg length, m (`child_leg_lengths_m`).

    Returns
    -------
    dict of str to pandas.DataFrame
        Label (says the model and the provenance of the step length) to `model_curve`'s frame.
    """
    curves = {}
    for label, leg in children.items():
        frame, origin = model_curve(model, population="child", gait="walk", leg_length_m=leg)
        curves[f"coefficient JSON child walk, {label} ({origin.get('step_length_m')})"] = frame
    return curves


def _column_label(child_label: str) -> str:
    """``"108 cm child"`` -> ``"108cm_child"`` (for a column name)."""
    return child_label.replace(" cm", "cm").replace(" ", "_")


def children_walking_fits_table(fits: dict, children: dict[str, float]) -> pd.DataFrame:
    """Figure 11's fits: one row per coefficient, dimensionless and (DERIVED) per child in m/s.

    Parameters
    ----------
    fits : dict
        `gaitdata.pipeline.models.walking.fit_steps` of the Schwartz 2008 group means.
    children : dict of str to float
        Label to leg length, m.

    Returns
    -------
    pandas.DataFrame
        ``parameter`` (``step_length_m`` or ``step_frequency_steps_per_s``), ``power`` (k),
        ``coefficient_dimensionless`` (of the dimensionless speed to the k), its 95 %
        ``ci_low_dimensionless`` and ``ci_high_dimensionless``, ``n_groups``, ``r_squared``, and
        per child ``coefficient_mps_<child>``: the same polynomial with the speed in m/s, giving
        m or steps/s at that child's leg length (DERIVED, exact; `tables.dimensional_coefficients`).
    """
    rows = []
    for name, fit in fits.items():
        interval = fit.coefficient_interval(0.95)
        per_child = {label: dimensional_coefficients(fit.coefficients, _STEP_KINDS[name], leg)
                     for label, leg in children.items()}
        for k, c in enumerate(fit.coefficients):
            row = {"parameter": name, "power": k, "coefficient_dimensionless": c,
                   "ci_low_dimensionless": interval[k, 0], "ci_high_dimensionless": interval[k, 1],
                   "n_groups": fit.n, "r_squared": fit.r_squared}
            row.update({f"coefficient_mps_{_column_label(label)}": values[k] for label, values in per_child.items()})
            rows.append(row)
    return pd.DataFrame(rows)


def children_walking_scaled_table(fits: dict, children: dict[str, float]) -> pd.DataFrame:
    """Figure 11's fits scaled to each child (DERIVED), at `TABLE_POINTS` speeds over the data's domain.

    Parameters
    ----------
    fits : dict
        `gaitdata.pipeline.models.walking.fit_steps` of the Schwartz 2008 group means.
    children : dict of str to float
        Label to leg length, m.

    Returns
    -------
    pandas.DataFrame
        One row per child and dimensionless speed: ``child``, ``leg_length_m``, ``speed_hat``
        (dimensionless), ``speed_mps``, ``step_length_m``, ``step_frequency_steps_per_s``. Every
        value is DERIVED (the fit scaled by dynamic similarity).
    """
    rows = []
    for label, leg in children.items():
        for speed_hat in np.linspace(fits["step_length_m"].x_min, fits["step_length_m"].x_max, TABLE_POINTS):
            row = {"child": label, "leg_length_m": leg, "speed_hat": speed_hat,
                   "speed_mps": speed_hat * np.sqrt(G_MPS2 * leg)}
            row.update({name: float(from_dimensionless(fits[name](speed_hat), kind, leg))
                        for name, kind in _STEP_KINDS.items()})
            rows.append(row)
    return pd.DataFrame(rows)


def running_offer_statement(offer: pd.DataFrame) -> str:
    """One sentence: what the package offers for children running (from `children_running`'s table).

    Parameters
    ----------
    offer : pandas.DataFrame
        ``child_run_offered`` (bool) and ``provenance_step_length`` (str or None) per row.

    Returns
    -------
    str
    """
    offered = offer[offer["child_run_offered"].astype(bool)]
    if offered.empty:
        return ("The package offers NO child running model (not at all). Shown for illustration only: "
                "adult running (Yi 2013 Table 2) scaled by dynamic similarity, not offered by the model.")
    return ("The package offers child running only as what its coefficient JSON labels it: "
            + "; ".join(sorted({str(p) for p in offered["provenance_step_length"]})))


#: The model set `gaitdata.GaitModel.params` uses unless told otherwise (its signature's default).
DEFAULT_MODEL_SET = inspect.signature(GaitModel.params).parameters["model_set"].default

#: Speed (m/s) at which `running_advice` compares the two child running options.
ADVICE_SPEED_MPS = 3.0


def _cadence_at(frame: pd.DataFrame, speed_mps: float) -> float | None:
    """Cadence (steps/min) of a curve at one speed, or None outside the curve's speeds."""
    v = frame["speed_mps"].to_numpy(float)
    if not v.min() <= speed_mps <= v.max():
        return None
    return float(np.interp(speed_mps, v, frame["step_frequency_steps_per_s"].to_numpy(float)) * 60.0)


def running_advice(curves: dict, default_labels, comparison: pd.DataFrame, *,
                   speed_mps: float = ADVICE_SPEED_MPS) -> str:
    """Which child running curve to use, and why, with the numbers that make the two differ.

    Parameters
    ----------
    curves : dict of str to pandas.DataFrame
        `ChildrenRunning.curves`.
    default_labels : sequence of str
        The labels of the curves `GaitModel.params` gives by default (`ChildrenRunning.default_labels`).
    comparison : pandas.DataFrame
        `gaitdata.pipeline.models.running.compare_with_published` of the measured running:
        ``parameter``, ``reading``, ``speed_mps``, ``published``, ``measured_mean``.
    speed_mps : float
        Speed (m/s) at which the two options' cadences are quoted.

    Returns
    -------
    str
    """
    if not default_labels:
        return "The package offers no child running model; every curve shown is for illustration only."
    first = next(iter(default_labels))
    other = next((label for label in curves if label not in default_labels), None)
    text = ("Use the solid curves: they are what gaitdata params --population child (and the trajectory "
            "planner) return. The dotted curves are for comparison only.")
    ours, theirs = _cadence_at(curves[first], speed_mps), (_cadence_at(curves[other], speed_mps) if other else None)
    if ours is not None and theirs is not None:
        text += (f" At {speed_mps:g} m/s the {first.rsplit(', ', 1)[-1].split(':')[0]} runs at {ours:.0f} steps/min "
                 f"(solid) against {theirs:.0f} (dotted)")
    rows = comparison[(comparison["parameter"] == "step_frequency_steps_per_s") & (comparison["reading"] == "signed")]
    if not rows.empty:
        gap = (rows["published"] - rows["measured_mean"]).to_numpy(float)
        where = "above" if (gap > 0).all() else ("below" if (gap < 0).all() else "away from")
        text += (f"; Table 2's step frequency lies {abs(gap).min():.2f}-{abs(gap).max():.2f} steps/s {where} the "
                 f"measured adults (Hamner 2013) at {', '.join(f'{v:g}' for v in rows['speed_mps'])} m/s, and the "
                 "solid curves follow the measured adults")
    return text + "."


@dataclass(frozen=True)
class ChildrenRunning:
    """What Figure 12 shows.

    Attributes
    ----------
    offer : pandas.DataFrame
        Per model set (and child, where offered): ``model_set``, ``child_run_offered``,
        ``provenance_step_length``, ``label``.
    curves : dict of str to pandas.DataFrame
        Label (says what the curve is) to ``speed_mps``, ``step_length_m``,
        ``step_frequency_steps_per_s``: the JSON's child running models, then the published
        adult running equations scaled to each child (DERIVED, not children's data).
    statement : str
        `running_offer_statement` of ``offer``.
    default_labels : tuple of str
        The labels of ``curves`` from `DEFAULT_MODEL_SET`: what `GaitModel.params` gives.
    advice : str
        `running_advice`: which curves to use and why.
    """

    offer: pd.DataFrame
    curves: dict
    statement: str
    default_labels: tuple = ()
    advice: str = ""


def children_running(model, children: dict[str, float]) -> ChildrenRunning:
    """Children running: what each model set offers, and the curves Figure 12 draws.

    Parameters
    ----------
    model : gaitdata.GaitModel
    children : dict of str to float
        Label to leg length, m.

    Returns
    -------
    ChildrenRunning
    """
    rows, curves, default_labels = [], {}, []
    for name, gaits in child_gaits_offered(model).items():
        if "run" not in gaits:
            rows.append({"model_set": name, "child_run_offered": False, "provenance_step_length": None,
                         "label": None})
            continue
        for label, leg in children.items():
            frame, origin = model_curve(model, population="child", gait="run", leg_length_m=leg,
                                        model_set=name)
            key = f"coefficient JSON ({name}) child run, {label}: {origin.get('step_length_m')}"
            curves[key] = frame
            if name == DEFAULT_MODEL_SET:
                default_labels.append(key)
            rows.append({"model_set": name, "child_run_offered": True,
                         "provenance_step_length": origin.get("step_length_m"), "label": label})
    for label, leg in children.items():
        frame, _ = model_curve(model, population="adult", gait="run", leg_length_m=leg, model_set="yi2013")
        curves[f"adult running (Yi 2013 Table 2) scaled to a {label} — DERIVED, not children's data"] = frame
    offer = pd.DataFrame(rows)
    comparison = running.compare_with_published()
    return ChildrenRunning(offer=offer, curves=curves, statement=running_offer_statement(offer),
                           default_labels=tuple(default_labels),
                           advice=running_advice(curves, default_labels, comparison))
