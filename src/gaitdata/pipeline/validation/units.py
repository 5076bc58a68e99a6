"""The held-out units of the validation: what each measured data set says, and its between-subject SD.

One `Unit` per subject x speed (or group) of a data set: its speed and size, the measured values
(step length and frequency, hip, knee and shoulder extrema and their % cycle), its curves, and the
tolerance of each comparison, one between-subject SD of the same quantity (`DATASETS` says how
per data set). `loader_patches` lists the loader replacements that drop the unit from its study
while the coefficient document is rebuilt (`gaitdata.pipeline.validation.held_out`).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
import pandas as pd

from ...scaling import G_MPS2
from ..extrema import arm_extrema, hip_extrema, knee_extrema, unwrap_extrema
from ..sources import (
    anthropometry,
    hamner2013,
    hamner2013_ik,
    hollman2011,
    oberg1993,
    oberg1994,
    schreiber2019,
    schwartz2008,
)

__all__ = ["DATASETS", "Unit", "units", "loader_patches", "HELD_OUT_CONSTANTS", "shoulder_extrema", "foot_flat_window",
           "curve_extrema"]

#: Data set -> (population, gait, held-out unit, how the tolerance of one between-subject SD is had).
DATASETS = {
    "schreiber2019": ("adult", "walk", "subject (both speeds)",
                      "SD of the residuals about a line in speed over all subjects x conditions (ddof 2)"),
    "hamner2013_ik": ("adult", "run", "subject (4 speeds)", "SD over the 5 runners pooled within speed (ddof 4)"),
    "hamner2013": ("adult", "run", "subject (the same person dropped from hamner2013_ik too)",
                   "hamner2013_ik's SD (the same study's 5 runners; 2 people give no SD)"),
    "schwartz2008": ("child", "walk", "speed group",
                     "published SD of the group (angles: the SD curve at the extremum, the hip JOINT's for the "
                     "thigh; % cycle: the SD of the group's foot-off event, a proxy: no timing SD is published)"),
    "oberg1993": ("adult", "walk", "sex x age group", "published SD of the group"),
    "hollman2011": ("adult", "walk", "sex x age group", "published SD of the group"),
    "oberg1994": ("adult", "walk", "sex x side (pooled 10-79 y, not fitted)", "published SD"),
}

_EXTREMA = ("hip_flexion", "hip_extension", "knee_stance_flexion", "knee_stance_extension",
            "knee_swing_flexion", "knee_swing_extension", "shoulder_flexion", "shoulder_extension")


@dataclass
class Unit:
    """One held-out subject x speed (or group) of a data set, measured.

    ``speed_hat`` (dimensionless speed) replaces ``speed_mps`` for a group known only in
    dimensionless form (Schwartz 2008): the speed is then ``speed_hat x sqrt(g L)`` at the leg
    length the prediction uses, and its steps are compared dimensionless (``dimensionless_steps``).
    ``drop`` is ``{source module name: (column, values)}`` of what `loader_patches` removes.
    ``group``: the unit is a group mean, its ``tolerance`` the group's published between-person
    SD (the interval coverage counts the share of its people inside, `compare.coverage_table`).
    ``leg_length_m``: the unit's own leg length on the model's landmark where known (none here).
    ``speed_sd_mps``: a group's published SD of speed (m/s; Schwartz: of dimensionless speed, made
    m/s at the prediction's leg length), for its between-person SD at one speed; ``speed_hat_sd``
    that of dimensionless speed (Schwartz).
    """

    dataset: str
    unit_id: str
    population: str
    gait: str
    speed_mps: float | None
    height_m: float | None = None
    leg_length_m: float | None = None
    speed_hat: float | None = None
    dimensionless_steps: bool = False
    used_by_fit: bool = True
    group: bool = False
    speed_sd_mps: float | None = None
    speed_hat_sd: float | None = None
    values: dict = field(default_factory=dict)
    tolerance: dict = field(default_factory=dict)
    curves: dict = field(default_factory=dict)
    curve_sd: dict = field(default_factory=dict)
    drop: dict = field(default_factory=dict)


def curve_extrema(pct, hip=None, knee=None, arm=None) -> dict:
    """Hip (thigh), knee and arm extrema of one cycle, timings unwrapped (`unwrap_extrema`)."""
    out = {}
    if hip is not None:
        out.update(hip_extrema(pct, hip))
    if knee is not None:
        out.update(knee_extrema(pct, knee))
    if arm is not None:
        out.update(shoulder_extrema(pct, arm))
    return unwrap_extrema(out)


def shoulder_extrema(pct, arm_deg) -> dict:
    """Arm forward / back extrema of a cycle, flexion timing unwrapped after extension."""
    return unwrap_extrema(arm_extrema(pct, arm_deg))


def _names() -> list[str]:
    return [f"{e}_{u}" for e in _EXTREMA for u in ("deg", "pct")]


def _residual_sd(values: np.ndarray, speeds: np.ndarray) -> float:
    fit = np.polyfit(speeds, values, 1)
    residuals = values - np.polyval(fit, speeds)
    return float(np.sqrt(np.sum(residuals**2) / (len(values) - 2)))


def _pooled_sd(values: np.ndarray, speeds: np.ndarray) -> float:
    frame = pd.DataFrame({"v": values, "s": speeds})
    deviations = frame["v"] - frame.groupby("s")["v"].transform("mean")
    return float(np.sqrt(np.sum(deviations**2) / (len(frame) - frame["s"].nunique())))


def _subject_units(dataset, rows, keys, sd_rule, *, population, gait, drop) -> list[Unit]:
    """Units of a per-subject data set with their values, curves and tolerances (one SD by ``sd_rule``)."""
    speeds = np.array([r["speed_mps"] for r in rows])
    names = [n for n in ["step_length_m", "step_frequency_steps_per_s", *_names()] if n in rows[0]]
    tolerance = {n: sd_rule(np.array([r[n] for r in rows]), speeds) for n in names}
    curve_sd = {}
    for joint in rows[0]["curves"]:
        stack = np.array([r["curves"][joint][1] for r in rows])
        per_point = [sd_rule(stack[:, i], speeds) for i in range(stack.shape[1] - 1)]
        curve_sd[joint] = float(np.sqrt(np.mean(np.square(per_point))))
    out = []
    for r in rows:
        out.append(Unit(dataset, f"{r[keys[0]]} {r[keys[1]]}", population, gait, r["speed_mps"],
                        height_m=r["height_m"], values={n: r[n] for n in names},
                        tolerance=dict(tolerance), curves=r["curves"], curve_sd=dict(curve_sd), drop=drop(r)))
    return out


def _curve_rows(curves: pd.DataFrame, steps: pd.DataFrame, keys, arm: bool) -> list[dict]:
    rows = []
    steps = steps.set_index(keys)
    for key, d in curves.groupby(keys, sort=True):
        d = d.sort_values("cycle_pct")
        pct = d["cycle_pct"].to_numpy(float)
        joints = {"hip": d["thigh_to_vertical_deg"].to_numpy(float), "knee": d["knee_flexion_deg"].to_numpy(float)}
        if arm:
            joints["shoulder"] = d["arm_contra_to_vertical_deg"].to_numpy(float)
        s = steps.loc[key]
        speed = float(s["speed_mps"] if "speed_mps" in s else key[1])
        rows.append({keys[0]: key[0], keys[1]: key[1], "speed_mps": speed,
                     "height_m": float(s["height_m"]) if "height_m" in s else None,
                     "step_length_m": float(s["step_length_m"]),
                     "step_frequency_steps_per_s": float(s["step_frequency_steps_per_s"]),
                     **curve_extrema(pct, joints["hip"], joints["knee"], joints.get("shoulder")),
                     "curves": {j: (pct, v) for j, v in joints.items()}})
    return rows


def _hamner_person(subject: str) -> dict:
    return {"hamner2013": ("subject", (subject,)), "hamner2013_ik": ("subject", (subject,))}


def _schreiber() -> list[Unit]:
    rows = _curve_rows(schreiber2019.walking_curves(), schreiber2019.stride_parameters(), ["subject", "condition"],
                       True)
    return _subject_units("schreiber2019", rows, ["subject", "condition"], _residual_sd,
                          population="adult", gait="walk",
                          drop=lambda r: {"schreiber2019": ("subject", (r["subject"],))})


def _hamner_ik() -> list[Unit]:
    rows = _curve_rows(hamner2013_ik.running_curves(), hamner2013_ik.stride_parameters(), ["subject", "speed_mps"],
                       True)
    return _subject_units("hamner2013_ik", rows, ["subject", "speed_mps"], _pooled_sd,
                          population="adult", gait="run", drop=lambda r: _hamner_person(r["subject"]))


def _hamner_addbio() -> list[Unit]:
    heights = hamner2013_ik.subjects().set_index("subject")["height_m"]
    rows = _curve_rows(hamner2013.running_curves(), hamner2013.stride_parameters(), ["subject", "speed_mps"], False)
    reference = {(u.unit_id.split()[0], u.speed_mps): u for u in _hamner_ik()}
    out = []
    for r in rows:
        ik = reference[(r["subject"], r["speed_mps"])]
        values = {n: r[n] for n in ik.tolerance if n in r}
        out.append(Unit("hamner2013", f"{r['subject']} {r['speed_mps']:g}", "adult", "run", r["speed_mps"],
                        height_m=float(heights[r["subject"]]), values=values, tolerance=dict(ik.tolerance),
                        curves=r["curves"], curve_sd={j: ik.curve_sd[j] for j in r["curves"]},
                        drop=_hamner_person(r["subject"])))
    return out


def _schwartz() -> list[Unit]:
    dims = schwartz2008.dimensionless_parameters().set_index(["quantity", "speed_group"])
    joints = schwartz2008.joint_curves(("hip", "knee"))
    thigh = schwartz2008.thigh_to_vertical_curves()
    events = schwartz2008.cycle_events().set_index(["speed_group", "event"])
    out = []
    for group in schwartz2008.SPEED_GROUPS:
        t = thigh[thigh["speed_group"] == group].sort_values("cycle_pct")
        sd = {j: joints[(joints["speed_group"] == group) & (joints["joint"] == j)].sort_values("cycle_pct")["sd_deg"]
              .to_numpy(float) for j in ("hip", "knee")}
        knee = joints[(joints["speed_group"] == group) & (joints["joint"] == "knee")].sort_values("cycle_pct")
        pct = t["cycle_pct"].to_numpy(float)
        curves = {"hip": (pct, t["thigh_to_vertical_deg"].to_numpy(float)),
                  "knee": (pct, knee["mean_deg"].to_numpy(float))}
        values = curve_extrema(pct, curves["hip"][1], curves["knee"][1])
        timing_sd = float(events.loc[(group, "foot_off"), "sd_pct"])
        tolerance = {n: (timing_sd if n.endswith("_pct") else
                         float(np.interp(values[n.replace("_deg", "_pct")] % 100.0, pct, sd[n.split("_")[0]])))
                     for n in values}
        values["step_length_m"] = float(dims.loc[("dimensionless_step_length", group), "mean"])
        values["step_frequency_steps_per_s"] = float(dims.loc[("dimensionless_cadence", group), "mean"])
        tolerance["step_length_m"] = float(dims.loc[("dimensionless_step_length", group), "sd"])
        tolerance["step_frequency_steps_per_s"] = float(dims.loc[("dimensionless_cadence", group), "sd"])
        out.append(Unit("schwartz2008", group, "child", "walk", None, group=True,
                        speed_hat=float(dims.loc[("dimensionless_speed", group), "mean"]), dimensionless_steps=True,
                        speed_hat_sd=float(dims.loc[("dimensionless_speed", group), "sd"]),
                        values=values, tolerance=tolerance, curves=curves,
                        curve_sd={j: float(np.sqrt(np.mean(sd[j][:-1] ** 2))) for j in sd},
                        drop={"schwartz2008": ("speed_group", (group,))}))
    return out


def _adult_groups(dataset: str, table: pd.DataFrame) -> list[Unit]:
    out = []
    for r in table.itertuples(index=False):
        key = f"{r.sex} {r.age_group}"
        out.append(Unit(dataset, key, "adult", "walk", float(r.speed_mps), group=True,
                        speed_sd_mps=float(r.speed_sd_mps),
                        values={"step_length_m": float(r.step_length_m),
                                "step_frequency_steps_per_s": float(r.step_frequency_steps_per_s)},
                        tolerance={"step_length_m": float(r.step_length_sd_m),
                                   "step_frequency_steps_per_s": float(r.step_frequency_sd_steps_per_s)},
                        drop={dataset: ("group_key", (key,))}))
    return out


_OBERG1994 = {"knee_flexion_midstance": "knee_stance_flexion_deg", "knee_flexion_peak_swing": "knee_swing_flexion_deg",
              "hip_flexion_extension_excursion": "hip_range_deg"}


def _oberg1994() -> list[Unit]:
    normal = oberg1993.normal_speed_groups().groupby("sex")["speed_mps"].mean()
    out = []
    table = oberg1994.pooled_angles()
    for (sex, side), d in table.groupby(["sex", "side"], sort=True):
        d = d.set_index("variable")
        out.append(Unit("oberg1994", f"{sex} {side}", "adult", "walk", float(normal[sex]), used_by_fit=False,
                        group=True,
                        values={name: float(d.loc[v, "mean_deg"]) for v, name in _OBERG1994.items()},
                        tolerance={name: float(d.loc[v, "sd_deg"]) for v, name in _OBERG1994.items()}))
    return out


_BUILDERS = {
    "schreiber2019": _schreiber, "hamner2013_ik": _hamner_ik, "hamner2013": _hamner_addbio,
    "schwartz2008": _schwartz,
    "oberg1993": lambda: _adult_groups("oberg1993", oberg1993.normal_speed_groups()),
    "hollman2011": lambda: _adult_groups("hollman2011", hollman2011.usual_speed_groups()),
    "oberg1994": _oberg1994,
}


def units(dataset: str) -> list[Unit]:
    """The held-out units of one data set (a key of `DATASETS`)."""
    return _BUILDERS[dataset]()


#: Source module -> its public loaders that return rows of subjects or groups.
_LOADERS = {
    "schreiber2019": (schreiber2019, ("walking_curves", "stride_parameters", "walking_strides", "subjects")),
    "hamner2013_ik": (hamner2013_ik, ("running_curves", "stride_parameters", "running_strides", "subjects")),
    "hamner2013": (hamner2013, ("running_curves", "stride_parameters")),
    "schwartz2008": (schwartz2008, ("joint_curves", "thigh_to_vertical_curves", "cycle_events",
                                    "dimensionless_parameters", "kinematic_parameters")),
    "oberg1993": (oberg1993, ("normal_speed_groups",)),
    "hollman2011": (hollman2011, ("usual_speed_groups",)),
}


def _without(loader, column: str, values: tuple):
    def wrapped(*args, **kwargs):
        frame = loader(*args, **kwargs)
        key = frame["sex"] + " " + frame["age_group"] if column == "group_key" else frame[column].astype(str)
        out = frame[~key.isin([str(v) for v in values])].reset_index(drop=True)
        out.attrs = dict(frame.attrs)
        return out
    return wrapped


#: Source module -> its constants that list subjects or groups (the held-out ones are dropped from them too).
HELD_OUT_CONSTANTS = {"schwartz2008": ("SPEED_GROUPS",)}


def loader_patches(unit: Unit) -> list[tuple]:
    """``(module, attribute, replacement)`` that drop the unit's rows from every loader of its study."""
    patches = []
    for source, (column, values) in unit.drop.items():
        module, names = _LOADERS[source]
        patches.extend((module, name, _without(getattr(module, name), column, values)) for name in names)
        patches.extend((module, constant, tuple(g for g in getattr(module, constant) if g not in values))
                       for constant in HELD_OUT_CONSTANTS.get(source, ()))
    return patches


def foot_flat_window(gait: str, speed_hat: float) -> tuple[tuple[float, float], float]:
    """((start, end) % cycle of foot flat, stance %) of the stance leg at a dimensionless speed.

    Walking: opposite foot off to the middle of single support, and the foot off, interpolated in
    dimensionless speed between Schwartz 2008's group events (the one data set with events at five
    speeds). Running: the middle third of stance, stance % of Hamner 2013 (original IK) by speed, made
    dimensionless with each runner's leg length by the adult rule (clamped at the ends).
    """
    if gait == "walk":
        dims = schwartz2008.dimensionless_parameters()
        hat = dims[dims["quantity"] == "dimensionless_speed"].set_index("speed_group")["mean"]
        events = schwartz2008.cycle_events().pivot(index="speed_group", columns="event", values="mean_pct")
        order = list(schwartz2008.SPEED_GROUPS)
        x = hat.loc[order].to_numpy(float)
        opposite_off = float(np.interp(speed_hat, x, events.loc[order, "opposite_foot_off"].to_numpy(float)))
        stance = float(np.interp(speed_hat, x, events.loc[order, "foot_off"].to_numpy(float)))
        return (opposite_off, 0.5 * (opposite_off + 50.0)), stance
    steps = hamner2013_ik.stride_parameters()
    ratio = anthropometry.leg_length_to_height_ratio().ratio
    steps = steps.assign(hat=steps["speed_mps"] / np.sqrt(G_MPS2 * ratio * steps["height_m"]))
    by_speed = steps.groupby("speed_mps")[["hat", "stance_pct"]].mean()
    stance = float(np.interp(speed_hat, by_speed["hat"], by_speed["stance_pct"]))
    return (stance / 3.0, 2.0 * stance / 3.0), stance
