"""Body checks of the planned cycle: whether the stance foot stays put and the angles give the step.

`body_checks` plans one cycle for every population at 0.8, 1.39 and 2.0 m/s and follows the
ankles with thigh 0.245 H and shank 0.246 H (Winter's adult proportions, as the issue asks, for
children too): the stance-foot drift during foot flat (its speed over the ground as % of the walking
speed; the mannequin's hip moves at the speed), the step length the angles imply (ankle to ankle at
heel contact) against the model's, and the swing ankle's lowest height above the stance ankle in
mid swing (the middle half of swing). Running: the step length implied at foot strike is not
computed (the other foot is in the air then, so the ankles' distance is not a step).

`measured_body_checks` applies the same geometry to the MEASURED curves (each subject's own
height, speed, step length and stride time; Schwartz's groups in dimensionless form with the
children's leg ratio): what the same check gives for real people, the reference a model can be
held to.
"""

from __future__ import annotations

import numpy as np
import pandas as pd

from ...model import GaitModel
from ...scaling import G_MPS2
from ..sources import schwartz2008
from .compare import leg_length_for, model_without, periodic_interp, quiet_plan
from .units import foot_flat_window

__all__ = ["BODY_CHECK_SPEEDS_MPS", "BODY_CHECK_HEIGHTS_M", "THIGH_TO_HEIGHT", "SHANK_TO_HEIGHT", "body_checks",
           "cycle_body_check", "measured_body_checks", "PHYSICAL_PRODUCT_TOLERANCE", "physical_checks"]

BODY_CHECK_SPEEDS_MPS = (0.8, 1.39, 2.0)
#: Heights of the body checks: the paper's adult (169 cm) and six-year-old child (108 cm).
BODY_CHECK_HEIGHTS_M = {"adult": 1.69, "child": 1.08}
#: Thigh and shank lengths / height for the ankle path (Winter's adult ratios 0.530 - 0.285 and
#: 0.285 - 0.039 of `gaitdata.pipeline.sources.anthropometry`; the issue's choice, also for children).
THIGH_TO_HEIGHT = 0.245
SHANK_TO_HEIGHT = 0.246


def _ankle(hip_deg, knee_deg, height_m: float) -> tuple[np.ndarray, np.ndarray]:
    """Ankle position relative to the hip (forward, up), m, from thigh and knee angles."""
    hip, shank = np.radians(hip_deg), np.radians(np.asarray(hip_deg) - np.asarray(knee_deg))
    thigh, lower = THIGH_TO_HEIGHT * height_m, SHANK_TO_HEIGHT * height_m
    return thigh * np.sin(hip) + lower * np.sin(shank), -(thigh * np.cos(hip) + lower * np.cos(shank))


def cycle_body_check(pct, hip_deg, knee_deg, *, height_m: float, speed_mps: float, step_length_m: float,
                     stride_time_s: float, gait: str, speed_hat: float) -> dict:
    """Drift (% of the speed), implied / given step length and mid-swing clearance (mm) of one cycle.

    Parameters
    ----------
    pct, hip_deg, knee_deg : array_like
        One cycle (closing sample dropped if present), thigh to the vertical and knee flexion.
    height_m, speed_mps, step_length_m, stride_time_s : float
        The body, its speed, its step length and stride time (model or measured).
    gait : {"walk", "run"}
    speed_hat : float
        Dimensionless speed (for the foot-flat window).
    """
    pct, hip, knee = (np.asarray(a, dtype=float) for a in (pct, hip_deg, knee_deg))
    if np.isclose(pct[-1] - pct[0], 100.0):
        pct, hip, knee = pct[:-1], hip[:-1], knee[:-1]
    x, y = _ankle(hip, knee, height_m)
    window, stance = foot_flat_window(gait, speed_hat)
    inside = (pct >= window[0]) & (pct <= window[1])
    slope = np.polyfit(pct[inside] * stride_time_s / 100.0, x[inside], 1)[0]
    other_x = periodic_interp(pct, x, pct + 50.0)
    other_y = periodic_interp(pct, y, pct + 50.0)
    swing = stance + (100.0 - stance) * np.array([0.25, 0.75])
    mid_swing = (pct >= swing[0]) & (pct <= swing[1])
    implied = float(x[0] - other_x[0]) if gait == "walk" else float("nan")
    return {"foot_flat_pct": f"{window[0]:.0f}-{window[1]:.0f}",
            "drift_pct_of_speed": 100.0 * (speed_mps + slope) / speed_mps,
            "implied_step_m": implied, "implied_to_model": implied / step_length_m,
            "min_swing_ankle_above_stance_ankle_mm": 1000.0 * float(np.min((y - other_y)[mid_swing]))}


def _body_check(model: GaitModel, population: str, height_m: float, speed: float) -> dict:
    gait = str(model.choose_gait([speed], population=population)[0])
    leg = leg_length_for(model, population, gait, height_m)
    params, cycle = quiet_plan(model, speed, population=population, gait=gait, leg_length_m=leg, extrapolate=True)
    step = float(params["step_length_m"])
    check = cycle_body_check(cycle["cycle_pct"], cycle["hip_deg"], cycle["knee_deg"], height_m=height_m,
                             speed_mps=speed, step_length_m=step,
                             stride_time_s=2.0 / float(params["step_frequency_steps_per_s"]), gait=gait,
                             speed_hat=speed / np.sqrt(G_MPS2 * leg))
    return {"population": population, "height_m": height_m, "speed_mps": speed, "gait": gait,
            "leg_length_m": leg, **check, "model_step_m": step, "extrapolated": bool(np.any(params.extrapolated))}


def body_checks(model: GaitModel | None = None) -> pd.DataFrame:
    """Stance-foot drift, implied/model step length and swing clearance per population and speed."""
    model = model or model_without(None)
    return pd.DataFrame([_body_check(model, population, height, speed)
                         for population, height in BODY_CHECK_HEIGHTS_M.items()
                         for speed in BODY_CHECK_SPEEDS_MPS])


def _schwartz_rows() -> list[dict]:
    """Schwartz's group means made dimensional for the 108 cm reference child (L = the children's ratio x H)."""
    # Imported here, like subject_curves below, so that `body_checks` also runs against the pipeline
    # before issue 9 (the "before" table of the validation), which has neither.
    from ..measured import walking_curves
    from ..models.reference import child_reference_leg_length_m

    reference = child_reference_leg_length_m()
    height, leg = reference["height_m"], reference["leg_length_m"]
    dims = schwartz2008.dimensionless_parameters().pivot(index="speed_group", columns="quantity", values="mean")
    rows = []
    for curves in walking_curves():
        d = dims.loc[curves.speed_group]
        speed = d["dimensionless_speed"] * np.sqrt(G_MPS2 * leg)
        frequency = d["dimensionless_cadence"] * np.sqrt(G_MPS2 / leg)
        rows.append({"dataset": "schwartz2008", "unit": curves.speed_group, "speed_mps": speed,
                     "speed_hat": d["dimensionless_speed"],
                     **cycle_body_check(curves.cycle_pct, curves.thigh_deg, curves.knee_deg, height_m=height,
                                        speed_mps=speed, step_length_m=d["dimensionless_step_length"] * leg,
                                        stride_time_s=2.0 / frequency, gait="walk",
                                        speed_hat=d["dimensionless_speed"])})
    return rows


def measured_body_checks() -> pd.DataFrame:
    """The body checks on the measured curves: Schreiber (walk) and Hamner IK (run) subjects, Schwartz groups.

    Returns
    -------
    pandas.DataFrame
        ``dataset``, ``unit``, ``speed_mps`` (Schwartz: for the 108 cm reference child), ``speed_hat``
        and the columns of `cycle_body_check` (implied / MEASURED step length in ``implied_to_model``).
    """
    from ..measured import subject_curves

    rows = []
    for source, gait in (("schreiber2019", "walk"), ("hamner2013_ik", "run")):
        for c in subject_curves(source):
            rows.append({"dataset": source, "unit": f"{c.subject} {c.condition}", "speed_mps": c.speed_mps,
                         "speed_hat": c.speed_hat,
                         **cycle_body_check(c.cycle_pct, c.thigh_deg, c.knee_deg, height_m=c.height_m,
                                            speed_mps=c.speed_mps, step_length_m=c.steps["step_length_m"],
                                            stride_time_s=2.0 / c.steps["step_frequency_steps_per_s"], gait=gait,
                                            speed_hat=c.speed_hat)})
    return pd.DataFrame(rows + _schwartz_rows())


#: Largest |step length x step frequency / speed - 1| of steady gait the physical checks accept.
PHYSICAL_PRODUCT_TOLERANCE = 0.03


def physical_checks(model: GaitModel | None = None, *, points: int = 41) -> pd.DataFrame:
    """The physical relations of the refit over each gait's whole domain (reference bodies), one row per gait.

    ``product_error_max``: the largest |step length x step frequency / speed - 1|; ``knee_order``:
    swing flexion above stance flexion above stance extension, and swing flexion above swing
    extension, at every speed; ``hip_order``: thigh flexion above extension; ``timing_order``:
    the knee's four timings and the hip's two in their cyclic order (a cycle of less than 100 %).
    """
    model = model or model_without(None)
    rows = []
    for population in model.document["models"]["refit"]["populations"]:
        for gait in model.gaits(population=population):
            lo, hi = model.speed_domain_mps(population=population, gait=gait)
            speeds = np.linspace(lo, hi, points)
            p = quiet_plan_params(model, speeds, population=population, gait=gait)
            product = p["step_length_m"] * p["step_frequency_steps_per_s"] / speeds - 1.0
            k = {n: np.asarray(p[f"knee_{n}_deg"]) for n in ("stance_flexion", "stance_extension", "swing_flexion",
                                                              "swing_extension")}
            t = [np.asarray(p[f"knee_{n}_pct"]) for n in ("stance_flexion", "stance_extension", "swing_flexion",
                                                           "swing_extension")]
            rows.append({
                "population": population, "gait": gait, "speeds_mps": f"{lo:.3g}-{hi:.3g}",
                "product_error_max": float(np.max(np.abs(product))),
                "product_within": bool(np.max(np.abs(product)) <= PHYSICAL_PRODUCT_TOLERANCE),
                "knee_order": bool(((k["swing_flexion"] > k["stance_flexion"]) & (k["stance_flexion"] >
                                    k["stance_extension"]) & (k["swing_flexion"] > k["swing_extension"])).all()),
                "hip_order": bool((np.asarray(p["hip_flexion_deg"]) > np.asarray(p["hip_extension_deg"])).all()),
                "timing_order": bool(((t[0] < t[1]) & (t[1] < t[2]) & (t[2] < t[3]) & (t[3] - t[0] < 100)).all()
                                     and (np.asarray(p["hip_extension_pct"]) < np.asarray(p["hip_flexion_pct"])).all()),
            })
    return pd.DataFrame(rows)


def quiet_plan_params(model: GaitModel, speeds, **options):
    """`GaitModel.params` at an array of speeds without extrapolation warnings (the rows say where)."""
    import warnings

    from ...errors import ExtrapolationWarning

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        return model.params(speeds, **options)
