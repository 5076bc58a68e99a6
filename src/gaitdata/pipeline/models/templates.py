"""Trajectory templates from the measured curves: the shapes the planner warps onto the control points."""

from __future__ import annotations

import numpy as np
from scipy.interpolate import CubicSpline

from ...errors import InputValueError
from ...parameters import JOINT_EXTREMA
from ...trajectory.shapes import (
    CURVE_POINTS,
    SEGMENT_POINTS,
    TEMPLATES_FORMAT,
    TEMPLATES_VERSION,
    monotone_segment,
)
from ..extrema import hip_extrema, knee_extrema
from ..measured import subject_curves
from ..sources import schwartz2008
from .reference import adult_leg_length_m

__all__ = ["template_from_curve", "template_shapes"]


# ---------------------------------------------------------------------------------------------
# Building templates from the measured curves
# ---------------------------------------------------------------------------------------------
def _periodic_curve(cycle_pct, angle_deg):
    """Periodic cubic spline through a measured mean curve (0..100 %, closing sample included).

    A mean curve does not close exactly (its 100 % sample differs from 0 % by up to 0.7 deg in
    Schwartz 2008); the difference is removed as a linear drift over the cycle, half at each end.
    """
    pct = np.asarray(cycle_pct, dtype=float)
    y = np.asarray(angle_deg, dtype=float)
    if not np.isclose(pct[-1] - pct[0], 100.0):
        raise InputValueError("template curves must include the closing sample at 100 %")
    drift = y[-1] - y[0]
    y = y - drift * ((pct - pct[0]) / 100.0 - 0.5)
    y[-1] = y[0]
    return CubicSpline(pct - pct[0], y, bc_type="periodic")


def _spline_extremum(spline, guess_pct: float, find_max: bool) -> tuple[float, float]:
    """Refine an extremum of a periodic spline near ``guess_pct`` (+-3 %): (pct in [0, 100), deg)."""
    grid = np.linspace(guess_pct - 3.0, guess_pct + 3.0, 1201)
    values = spline(grid % 100.0)
    i = int(np.argmax(values) if find_max else np.argmin(values))
    return float(grid[i] % 100.0), float(values[i])


def template_from_curve(cycle_pct, hip_deg, knee_deg, *, stance_search_pct=(0.0, 35.0)) -> dict:
    """Normalised template of one measured cycle (hip = thigh to vertical, knee flexion).

    Parameters
    ----------
    cycle_pct : array_like
        0..100 % in uniform steps, closing sample included.
    hip_deg, knee_deg : array_like
        Mean angle curves, deg, flexion positive; hip as thigh angle to the vertical.
    stance_search_pct : tuple of float
        Where to look for the knee's stance flexion (passed to `gaitdata.extrema.knee_extrema`).

    Returns
    -------
    dict
        ``{"hip": {...}, "knee": {...}}``, each with ``extrema`` (list of ``{"name", "pct",
        "deg"}`` in canonical order), ``segments`` (K lists of `SEGMENT_POINTS` values of the
        normalised shape ``u``, segment k from extremum k to k + 1) and ``curve_deg``
        (`CURVE_POINTS` values at 0, 1, ..., 99 %).
    """
    out = {}
    for joint, curve in (("hip", hip_deg), ("knee", knee_deg)):
        spline = _periodic_curve(cycle_pct, curve)
        if joint == "hip":
            found = hip_extrema(cycle_pct, curve)
        else:
            found = knee_extrema(cycle_pct, curve, stance_search_pct=stance_search_pct)
        extrema = []
        for name in JOINT_EXTREMA[joint]:
            find_max = name.endswith("flexion")
            pct, deg = _spline_extremum(spline, found[f"{name}_pct"], find_max)
            extrema.append({"name": name, "pct": round(pct, 4), "deg": round(deg, 4)})
        segments = []
        k_count = len(extrema)
        s = np.linspace(0.0, 1.0, SEGMENT_POINTS)
        for k in range(k_count):
            start, end = extrema[k], extrema[(k + 1) % k_count]
            span = (end["pct"] - start["pct"]) % 100.0
            y = spline((start["pct"] + s * span) % 100.0)
            u = (y - start["deg"]) / (end["deg"] - start["deg"])
            segments.append([round(float(v), 6) for v in monotone_segment(u)])
        grid = np.arange(CURVE_POINTS) * (100.0 / CURVE_POINTS)
        out[joint] = {
            "extrema": extrema,
            "segments": segments,
            "curve_deg": [round(float(v), 4) for v in spline(grid)],
        }
    return out


def template_shapes() -> dict:
    """Normalised template shapes from the measured curves, as a JSON-ready dict.

    Walking: the five Schwartz 2008 speed groups (thigh to vertical = hip flexion - pelvic tilt,
    DERIVED; knee flexion), placed at each group's mean dimensionless speed. Running: Hamner &
    Delp 2013 from the study's original IK at 2, 3, 4, 5 m/s, the mean of the five runners' mean
    curves, placed at the mean of their dimensionless speeds ``v / sqrt(g L)``, each runner's
    L = the adult rule x his measured height (as the running refit).

    Returns
    -------
    dict
        To be embedded under `TEMPLATES_KEY` in the coefficient JSON::

            {"format": "gaitdata-trajectory-templates", "version": "1.0.0",
             "segment_points": 51, "curve_points": 100, "description": ...,
             "gaits": {"walk": {"speed_variable": "dimensionless_speed", "source": ...,
                                "templates": [TEMPLATE, ...]},
                       "run":  {...}}}
            TEMPLATE = {"id": "schwartz2008/free", "source": "schwartz2008", "group": "free",
                        "dimensionless_speed": 0.4294, "speed_mps": null, "n": 82,
                        "joints": {"hip": {"angle": ..., "extrema": [{"name", "pct", "deg"}, ...],
                                           "segments": [[51 floats], ...], "curve_deg": [100 floats]},
                                   "knee": {...}}}
    """
    thigh = schwartz2008.thigh_to_vertical_curves()
    knee = schwartz2008.joint_curves(("knee",))
    dimensionless = schwartz2008.dimensionless_parameters()
    speed = dimensionless[dimensionless["quantity"] == "dimensionless_speed"].set_index("speed_group")
    walk = []
    for group in schwartz2008.SPEED_GROUPS:
        t = thigh[thigh["speed_group"] == group]
        k = knee[knee["speed_group"] == group]
        joints = template_from_curve(t["cycle_pct"].to_numpy(), t["thigh_to_vertical_deg"].to_numpy(),
                                     k["mean_deg"].to_numpy())
        joints["hip"]["angle"] = ("thigh to vertical, deg, flexion positive "
                                  "(DERIVED: hip flexion - pelvic tilt, group mean)")
        joints["knee"]["angle"] = "knee flexion, deg, flexion positive (group mean as read)"
        walk.append({
            "id": f"schwartz2008/{group}", "source": "schwartz2008", "group": group,
            "dimensionless_speed": float(speed.loc[group, "mean"]), "speed_mps": None,
            "n": int(speed.loc[group, "n"]), "joints": joints,
        })
    leg = adult_leg_length_m()
    runners = subject_curves("hamner2013_ik")
    run = []
    for speed_mps in sorted({c.speed_mps for c in runners}):
        chosen = [c for c in runners if c.speed_mps == speed_mps]
        pct = chosen[0].cycle_pct
        joints = template_from_curve(pct, np.mean([c.thigh_deg for c in chosen], axis=0),
                                     np.mean([c.knee_deg for c in chosen], axis=0))
        joints["hip"]["angle"] = ("thigh to vertical, deg, flexion positive "
                                  f"(mean of {len(chosen)} runners' mean curves)")
        joints["knee"]["angle"] = f"knee flexion, deg, flexion positive (mean of {len(chosen)} runners' mean curves)"
        run.append({
            "id": f"hamner2013_ik/{speed_mps:.1f}", "source": "hamner2013_ik", "group": f"{speed_mps:.1f} m/s",
            "dimensionless_speed": float(np.mean([c.speed_hat for c in chosen])), "speed_mps": float(speed_mps),
            "n": len(chosen), "joints": joints,
        })
    return {
        "format": TEMPLATES_FORMAT,
        "version": TEMPLATES_VERSION,
        "segment_points": SEGMENT_POINTS,
        "curve_points": CURVE_POINTS,
        "description": (
            "Normalised shapes of measured mean joint curves for gaitdata.trajectory: for each "
            "template and joint, the extrema (control points, canonical order) and, per segment "
            "between consecutive extrema, u(s) = (angle - start) / (end - start) at s = 0, 1/50, "
            "..., 1 of the segment's duration, made monotone; curve_deg is the periodic cubic "
            "spline of the curve at 0, 1, ..., 99 % cycle. Hip = thigh angle to the vertical."
        ),
        "gaits": {
            "walk": {
                "speed_variable": "dimensionless_speed",
                "source": "schwartz2008 (typically developing children, 5 speed groups)",
                "templates": walk,
            },
            "run": {
                "speed_variable": "dimensionless_speed",
                "source": "hamner2013_ik (5 adult men, 2-5 m/s, the study's original inverse kinematics)",
                "reference_leg_length_m": leg,
                "assumption": (
                    "dimensionless speed of a running template: the mean over its runners of v / sqrt(g L), "
                    "each runner's L = the adult rule x his measured height (no leg length was measured)"
                ),
                "templates": run,
            },
        },
    }


