"""The measured extrema tables: one per data set, shared by the refit, the audit and the report.

`walking_extrema` holds the extrema of Schwartz 2008's five group-mean curves (children,
typically developing; ages not in the workbook), `subject_extrema` those of every per-subject
mean curve of Schreiber 2019 (adults walking) and Hamner 2013 (adults running, the study's
original inverse kinematics), `running_extrema` the running one. All find the extrema with
`gaitdata.pipeline.extrema` (parabolic refinement) and unwrap the timings near the end of the
cycle with `~gaitdata.pipeline.extrema.unwrap_extrema`, so that every consumer reads the same
numbers. Per subject, an extremum is that of the subject's own mean curve (1-2 strides for
Schreiber, 9-16 for Hamner); fits over subjects are therefore fits of per-subject extrema, not
of the extrema of a mean curve (`mean_curve_versus_subject_extrema` shows the difference).

Angles: ``hip_*`` is the thigh to the vertical (the mannequin's hip angle; for Schwartz 2008
DERIVED as hip flexion - pelvic tilt), ``hipjoint_*`` the hip joint (thigh to pelvis, as
Schwartz 2008 measured it), ``knee_*`` knee flexion, ``shoulder_*`` the upper arm to the
vertical of the arm opposite the stride leg. The ranges are those of
`gaitdata.parameters.RANGES` plus ``hip_range_deg``, Table 1's hip-JOINT range
(`HIP_JOINT_RANGE`): one definition of every range.

Body size (`ADULT_LEG_RULE`): one landmark for every scaling
(`gaitdata.pipeline.sources.anthropometry.LEG_LANDMARK`, trochanteric height): every adult's
L = the adult rule x his measured height (0.507), the rule the runtime applies to a caller's
height, so that a fit and a prediction for the same body use the same L. Schreiber's walkers also
have a measured leg length (another landmark, 0.466 +- 0.016 x height), kept as
``measured_leg_length_m``: put on the landmark it predicts their own held-out steps worse than their
heights do (`benchmarks/validation.py`: step length RMS error 0.041 against 0.030 m, cadence 0.145
against 0.094 steps/s), so it is not the scaling length; the coefficient JSON's landmark
sensitivity shows that landmark's effect.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
import pandas as pd

from ..parameters import EXTREMA_PARAMETERS, Range, derived_values
from ..scaling import G_MPS2
from .extrema import arm_extrema, hip_extrema, knee_extrema, unwrap_extrema
from .sources import anthropometry, hamner2013, hamner2013_ik, schreiber2019, schwartz2008

__all__ = [
    "HIP_JOINT_RANGE", "DIMENSIONLESS_COLUMNS", "RUNNING_THIN_BASE", "WALKING_SUBJECTS_BASE", "ADULT_LEG_RULE",
    "SHOULDER_EXTREMA_PARAMETERS", "fit_column", "adult_leg_length_m", "GroupCurves", "walking_curves",
    "walking_extrema", "SubjectCurves", "subject_curves", "subject_extrema", "running_extrema",
    "mean_curve_versus_subject_extrema",
]

#: Table 1's ``hip_range_deg``: hip-JOINT (thigh to pelvis) flexion minus extension (Öberg 1994),
#: not the thigh-to-vertical range (`gaitdata.parameters.RANGES["thigh_range_deg"]`).
HIP_JOINT_RANGE = Range("hipjoint_flexion_deg", "hipjoint_extension_deg")

#: Column of the dimensionless value of each step parameter (s / L and f sqrt(L / g), Hof 1996).
DIMENSIONLESS_COLUMNS = {"step_length_m": "step_length_hat", "step_frequency_steps_per_s": "step_frequency_hat"}

#: What the running data are (quoted wherever a running number appears).
RUNNING_THIN_BASE = (
    "thin base: Hamner & Delp 2013 from the study's original inverse kinematics (hamner2013_ik), "
    "5 adult men x 4 treadmill speeds (2, 3, 4, 5 m/s), one mean of 9-16 strides per subject x speed "
    "(20 points from 5 people); the AddBiomechanics processing of 2 of them (hamner2013) is not fitted"
)
#: What the adult walking subjects are.
WALKING_SUBJECTS_BASE = (
    "Schreiber & Moissenet 2019: 9 adults (1.58-1.89 m) overground at self-selected preferred and fast "
    "speed, one mean of 1-2 strides per subject x condition (18 points from 9 people)"
)
#: How every adult's leg length is had (`adult_leg_length_m`, `subject_curves`).
ADULT_LEG_RULE = (
    "leg length L: one landmark for every scaling (" + anthropometry.LEG_LANDMARK + "): L = the adult rule x the "
    "measured height (trochanteric height / stature of Snyder 1977's 17.5-19 y group, derived; the rule the runtime "
    "applies to a caller's height); Schreiber's measured leg lengths (another landmark) are kept, not used: they "
    "predict the walkers' own held-out steps worse than their heights do (benchmarks/validation.py)"
)
#: Upper-arm extrema names (`gaitdata.pipeline.extrema.arm_extrema`), angle and % cycle.
SHOULDER_EXTREMA_PARAMETERS = ("shoulder_flexion_deg", "shoulder_extension_deg",
                               "shoulder_flexion_pct", "shoulder_extension_pct")


def adult_leg_length_m(height_m) -> float:
    """An adult's leg length, m, from the height, m, by the adult rule (`ADULT_LEG_RULE`; DERIVED)."""
    return anthropometry.leg_length_from_height(float(height_m))


def fit_column(name: str) -> str:
    """Column a parameter is fitted from: the dimensionless one for step length and frequency.

    Parameters
    ----------
    name : str
        Parameter name (``step_length_m``, ``hip_flexion_deg``, ...).

    Returns
    -------
    str
        ``step_length_hat`` / ``step_frequency_hat`` for the step parameters, else ``name``.
    """
    return DIMENSIONLESS_COLUMNS.get(name, name)


@dataclass(frozen=True)
class GroupCurves:
    """The mean curves of one Schwartz 2008 speed group over one cycle (0-100 %, closing sample kept).

    Attributes
    ----------
    speed_group : str
    cycle_pct : ndarray
        % gait cycle, 0 = heel contact.
    thigh_deg : ndarray
        Thigh to the vertical, deg, flexion positive (DERIVED: hip flexion - pelvic tilt).
    hipjoint_deg : ndarray
        Hip flexion (thigh to pelvis), deg, as measured.
    knee_deg : ndarray
        Knee flexion, deg.
    """

    speed_group: str
    cycle_pct: np.ndarray
    thigh_deg: np.ndarray
    hipjoint_deg: np.ndarray
    knee_deg: np.ndarray


def walking_curves() -> list[GroupCurves]:
    """The Schwartz 2008 group-mean curves the walking extrema are found on, slowest group first."""
    joints = schwartz2008.joint_curves(("hip", "knee"))
    thigh = schwartz2008.thigh_to_vertical_curves()
    out = []
    for group in schwartz2008.SPEED_GROUPS:
        hip = joints[(joints["speed_group"] == group) & (joints["joint"] == "hip")].sort_values("cycle_pct")
        knee = joints[(joints["speed_group"] == group) & (joints["joint"] == "knee")].sort_values("cycle_pct")
        t = thigh[thigh["speed_group"] == group].sort_values("cycle_pct")
        out.append(GroupCurves(group, t["cycle_pct"].to_numpy(float), t["thigh_to_vertical_deg"].to_numpy(float),
                               hip["mean_deg"].to_numpy(float), knee["mean_deg"].to_numpy(float)))
    return out


def _group_extrema(curves: GroupCurves) -> dict[str, float]:
    """Thigh (``hip_*``), hip-joint (``hipjoint_*``) and knee extrema of one group, unwrapped, with ranges."""
    row = dict(unwrap_extrema(hip_extrema(curves.cycle_pct, curves.thigh_deg)))
    row.update(unwrap_extrema(knee_extrema(curves.cycle_pct, curves.knee_deg)))
    joint = unwrap_extrema(hip_extrema(curves.cycle_pct, curves.hipjoint_deg))
    row.update({"hipjoint_" + key.removeprefix("hip_"): value for key, value in joint.items()})
    row.update(derived_values(row))
    row["hip_range_deg"] = row[HIP_JOINT_RANGE.peak] - row[HIP_JOINT_RANGE.trough]
    return row


def walking_extrema(*, leg_length_m: float) -> pd.DataFrame:
    """Extrema of the Schwartz 2008 group-mean curves, one row per speed group (slowest first).

    Parameters
    ----------
    leg_length_m : float
        Leg length L, m, at which the group speeds are given in m/s (``speed_mps_scaled``);
        the refit and the audit use the adult reference leg length.

    Returns
    -------
    pandas.DataFrame
        ``speed_group``, ``speed_hat`` (group mean dimensionless speed, as published),
        ``speed_mps_scaled`` (DERIVED: ``speed_hat x sqrt(g L)``), ``<extremum>_deg`` and
        ``_pct`` for every name of `gaitdata.parameters.EXTREMA_PARAMETERS` (hip = thigh to the
        vertical), ``hipjoint_flexion_*`` / ``hipjoint_extension_*`` (hip joint), the ranges
        ``thigh_range_deg``, ``knee_stance_range_deg``, ``knee_swing_range_deg`` and
        ``hip_range_deg`` (hip joint, `HIP_JOINT_RANGE`), all deg or % cycle. Timings are unwrapped
        (`~gaitdata.pipeline.extrema.unwrap_extrema`). ``attrs``: ``leg_length_m``, ``note``.
    """
    dims = schwartz2008.dimensionless_parameters()
    speed_hat = dims[dims["quantity"] == "dimensionless_speed"].set_index("speed_group")["mean"]
    scale = math.sqrt(G_MPS2 * leg_length_m)
    rows = []
    for curves in walking_curves():
        hat = float(speed_hat[curves.speed_group])
        rows.append({"speed_group": curves.speed_group, "speed_hat": hat, "speed_mps_scaled": hat * scale,
                     **_group_extrema(curves)})
    out = pd.DataFrame(rows)
    out.attrs["leg_length_m"] = leg_length_m
    out.attrs["note"] = ("children (Schwartz 2008; ages not in the workbook) standing in for adults at equal "
                         "dimensionless speed; speed_mps_scaled is derived")
    return out


@dataclass(frozen=True)
class SubjectCurves:
    """One subject's mean curves at one speed (0-100 %, closing sample kept), with size and steps.

    Attributes
    ----------
    source, subject, condition : str
        ``condition``: Schreiber's ``C4``/``C5``, or the running speed as text (``"3"``).
    speed_mps, height_m, leg_length_m : float
        ``leg_length_m`` by `ADULT_LEG_RULE`.
    cycle_pct, thigh_deg, knee_deg, arm_deg : ndarray
        Thigh to the vertical, knee flexion, upper arm opposite the stride leg to the vertical (deg).
    steps : dict
        ``n_strides``, ``stance_pct``, ``step_length_m``, ``step_frequency_steps_per_s`` and, for
        Schreiber, ``measured_leg_length_m``.
    """

    source: str
    subject: str
    condition: str
    speed_mps: float
    height_m: float
    leg_length_m: float
    cycle_pct: np.ndarray
    thigh_deg: np.ndarray
    knee_deg: np.ndarray
    arm_deg: np.ndarray | None
    steps: dict

    @property
    def speed_hat(self) -> float:
        """Dimensionless speed v / sqrt(g L)."""
        return self.speed_mps / math.sqrt(G_MPS2 * self.leg_length_m)


#: Source -> (loader module, curves loader, steps loader, second key). The loaders are looked up
#: when called, never bound here, so that a loader replaced at run time (the validation's
#: held-out subject, `gaitdata.pipeline.validation.held_out`) is the one used.
_SUBJECT_SOURCES = {
    "schreiber2019": (schreiber2019, "walking_curves", "stride_parameters", "condition"),
    "hamner2013_ik": (hamner2013_ik, "running_curves", "stride_parameters", "speed_mps"),
    "hamner2013": (hamner2013, "running_curves", "stride_parameters", "speed_mps"),
}


def subject_curves(source: str) -> list[SubjectCurves]:
    """Every subject x speed mean curve of ``"schreiber2019"``, ``"hamner2013_ik"`` or ``"hamner2013"``.

    The AddBiomechanics processing (``"hamner2013"``) has no arm and no heights; its runners' heights
    are those of the same people in ``hamner2013_ik``.
    """
    module, curves_of, steps_of, second = _SUBJECT_SOURCES[source]
    curves, steps = getattr(module, curves_of)(), getattr(module, steps_of)().set_index(["subject", second])
    heights = (hamner2013_ik.subjects().set_index("subject")["height_m"] if source == "hamner2013" else None)
    # The adult rule once for every subject (`adult_leg_length_m` derives it from Snyder 1977 per call).
    ratio = anthropometry.leg_length_to_height_ratio().ratio
    out = []
    for (subject, key), d in curves.groupby(["subject", second], sort=True):
        d = d.sort_values("cycle_pct")
        s = steps.loc[(subject, key)]
        height = float(heights[subject]) if heights is not None else float(s["height_m"])
        speed = float(s["speed_mps"]) if "speed_mps" in s else float(key)
        extra = {"measured_leg_length_m": float(s["leg_length_m"])} if source == "schreiber2019" else {}
        arm = d["arm_contra_to_vertical_deg"].to_numpy(float) if "arm_contra_to_vertical_deg" in d else None
        out.append(SubjectCurves(
            source, str(subject), f"{key:g}" if second == "speed_mps" else str(key), speed, height,
            anthropometry.leg_length_from_height(height, ratio),
            d["cycle_pct"].to_numpy(float), d["thigh_to_vertical_deg"].to_numpy(float),
            d["knee_flexion_deg"].to_numpy(float), arm,
            {"n_strides": int(s["n_strides"]), "stance_pct": float(s["stance_pct"]),
             "step_length_m": float(s["step_length_m"]),
             "step_frequency_steps_per_s": float(s["step_frequency_steps_per_s"]), **extra}))
    return out


def _curve_row(curve: SubjectCurves, leg: float) -> dict:
    values = {**hip_extrema(curve.cycle_pct, curve.thigh_deg), **knee_extrema(curve.cycle_pct, curve.knee_deg)}
    if curve.arm_deg is not None:
        values.update(arm_extrema(curve.cycle_pct, curve.arm_deg))
    values = unwrap_extrema(values)
    steps = curve.steps
    return {
        "subject": curve.subject, "condition": curve.condition, "speed_mps": curve.speed_mps,
        "height_m": curve.height_m, "leg_length_m": leg, "speed_hat": curve.speed_mps / math.sqrt(G_MPS2 * leg),
        **{k: v for k, v in steps.items()},
        "step_length_hat": steps["step_length_m"] / leg,
        "step_frequency_hat": steps["step_frequency_steps_per_s"] * math.sqrt(leg / G_MPS2),
        **{name: float(values[name]) for name in (*EXTREMA_PARAMETERS, *SHOULDER_EXTREMA_PARAMETERS)
           if name in values},
        "source": curve.source,
    }


def subject_extrema(source: str, *, leg_length_m: float | None = None) -> pd.DataFrame:
    """Extrema, timing and steps of every subject x speed mean curve of a per-subject data set.

    Parameters
    ----------
    source : {"schreiber2019", "hamner2013_ik", "hamner2013"}
    leg_length_m : float, optional
        One leg length for every subject (for comparisons); default each subject's own by
        `ADULT_LEG_RULE`.

    Returns
    -------
    pandas.DataFrame
        ``subject``, ``condition``, ``speed_mps``, ``height_m``, ``leg_length_m``, ``speed_hat``,
        ``n_strides``, ``stance_pct``, ``step_length_m``, ``step_frequency_steps_per_s``,
        ``step_length_hat``, ``step_frequency_hat``, every `EXTREMA_PARAMETERS` and, where the arm
        was measured, `SHOULDER_EXTREMA_PARAMETERS` (timings unwrapped), ``source``.
    """
    rows = [_curve_row(c, leg_length_m or c.leg_length_m) for c in subject_curves(source)]
    out = pd.DataFrame(rows)
    out.attrs["leg_rule"] = ADULT_LEG_RULE if leg_length_m is None else f"one leg length {leg_length_m} m"
    return out


def running_extrema(*, leg_length_m: float | None = None, source: str = "hamner2013_ik") -> pd.DataFrame:
    """Extrema, timing and step parameters of each running subject x speed (`subject_extrema`).

    Parameters
    ----------
    leg_length_m : float, optional
        One leg length for every runner; default each runner's own (0.530 x measured height).
    source : {"hamner2013_ik", "hamner2013"}
        The study's original inverse kinematics (5 runners, the one the refit uses) or the
        AddBiomechanics processing of 2 of them.

    Returns
    -------
    pandas.DataFrame
        As `subject_extrema`. ``attrs``: ``thin_base``, ``leg_length_m`` (None: per runner).
    """
    out = subject_extrema(source, leg_length_m=leg_length_m)
    out.attrs["thin_base"] = RUNNING_THIN_BASE
    out.attrs["leg_length_m"] = leg_length_m
    return out


def mean_curve_versus_subject_extrema(source: str = "schreiber2019") -> pd.DataFrame:
    """Per condition: the extrema of the mean of the subjects' curves against the mean of their extrema.

    Returns
    -------
    pandas.DataFrame
        One row per condition and extremum: ``mean_curve``, ``mean_of_subjects`` and
        ``difference`` (mean curve - mean of subjects), deg or % cycle.
    """
    curves = subject_curves(source)
    table = subject_extrema(source)
    rows = []
    for condition in sorted({c.condition for c in curves}):
        chosen = [c for c in curves if c.condition == condition]
        pct = chosen[0].cycle_pct
        mean = {**hip_extrema(pct, np.mean([c.thigh_deg for c in chosen], axis=0)),
                **knee_extrema(pct, np.mean([c.knee_deg for c in chosen], axis=0))}
        if chosen[0].arm_deg is not None:
            mean.update(arm_extrema(pct, np.mean([c.arm_deg for c in chosen], axis=0)))
        mean = unwrap_extrema(mean)
        subjects = table[table["condition"] == condition]
        for name, value in mean.items():
            rows.append({"condition": condition, "parameter": name, "mean_curve": float(value),
                         "mean_of_subjects": float(subjects[name].mean()),
                         "difference": float(value - subjects[name].mean())})
    return pd.DataFrame(rows)
