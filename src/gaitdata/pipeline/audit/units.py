"""Which speed unit each printed equation needs, and the unit of Table 1's step frequency.

Each equation is evaluated at its table's check speed under both readings of X (m/s and cm/s).
A reading must give a physically possible value; of the possible ones, the reading closer to the
measured value and slope is the unit the numbers need. The product step length x step frequency
= speed settles the unit of step frequency.
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd

from ...scaling import polyval
from ..fitting import fit_polynomial
from ..models import published
from ..models.running import PARAMETERS as RUNNING_PARAMETERS
from ..sources import oberg1994
from ._shared import (
    TIMINGS,
    UNIT_CHECK_SPEED_MPS,
    fmt,
    interp_at,
    published_equation,
    speed_hat,
)
from .findings import Finding

__all__ = ["PHYSICAL_RANGE", "unit_references", "units_table", "step_product_table", "unit_tables", "unit_findings"]

#: Values a reading must give to be physically possible, per unit of y.
PHYSICAL_RANGE = {"m": (0.0, 3.0), "steps/s": (0.0, 6.0), "deg": (-60.0, 180.0), "%cycle": (0.0, 110.0)}

#: Table 1 ranges in the measured walking table and how the reference is described.
_RANGE_REFERENCES = {
    "hip_range_deg": "Schwartz 2008 hip joint range at equal dimensionless speed",
    "knee_stance_range_deg": "Schwartz 2008 stance flexion minus the extension at contact",
    "knee_swing_range_deg": "Schwartz 2008 swing flexion minus the stance extension before it",
}


def _slope(x, y) -> float:
    """Slope of the least-squares line through (x, y) (`gaitdata.pipeline.fitting.fit_polynomial`)."""
    return float(fit_polynomial(np.asarray(x, dtype=float), np.asarray(y, dtype=float), degree=1).coefficients[1])


def _walking_references(walk: pd.DataFrame, model) -> dict:
    """Table 1 at 1.2 m/s: steps from the walking refit, ranges and timings from Schwartz 2008."""
    v1 = UNIT_CHECK_SPEED_MPS[1]
    h1 = speed_hat(v1, walk.attrs["leg_length_m"])
    refs = {}
    p = model.params(np.array([v1, v1 - 0.05, v1 + 0.05]), population="adult", gait="walk", model_set="refit")
    for name in ("step_length_m", "step_frequency_steps_per_s"):
        y = np.asarray(p[name], dtype=float)
        refs[(1, name)] = (float(y[0]), float((y[2] - y[1]) / 0.1),
                           "walking refit (Öberg 1993, Hollman 2011, Schwartz 2008 group means)")
    for name, text in _RANGE_REFERENCES.items():
        refs[(1, name)] = (interp_at(walk, name, h1), _slope(walk["speed_mps_scaled"], walk[name]), text)
    for name in TIMINGS:
        refs[(1, name)] = (interp_at(walk, name, h1), float("nan"),
                           "Schwartz 2008 event timing (events as named) at equal dimensionless speed")
    return refs


def _running_references(run: pd.DataFrame) -> dict:
    """Table 2 at 3.2 m/s: Hamner 2013, mean over the runners (value and slope of each runner's line)."""
    v2 = UNIT_CHECK_SPEED_MPS[2]
    groups = [d.sort_values("speed_mps") for _, d in run.groupby("subject")]
    refs = {}
    for name in RUNNING_PARAMETERS:
        value = float(np.mean([np.interp(v2, d["speed_mps"], d[name]) for d in groups]))
        slope = float(np.mean([_slope(d["speed_mps"], d[name]) for d in groups]))
        refs[(2, name)] = (value, slope if not name.endswith("_pct") else float("nan"),
                           f"Hamner 2013, {len(groups)} runners, interpolated at 3.2 m/s")
    return refs


def unit_references(walk: pd.DataFrame, run: pd.DataFrame, model) -> dict:
    """Measured reference ``(value, slope per m/s, source)`` at each unit-check speed.

    Table 1 at 1.2 m/s: step length and frequency from the walking refit in the coefficient
    JSON (value and local slope), joint ranges and timings from Schwartz 2008 (value
    interpolated at equal dimensionless speed, slope of a line through the five groups against
    their scaled speeds). Table 2 at 3.2 m/s: Hamner 2013, mean over the runners (value
    interpolated, slope of each runner's line through 2-5 m/s).

    Parameters
    ----------
    walk, run : pandas.DataFrame
        The measured tables (`gaitdata.pipeline.measured`), walking at the reference leg length.
    model : gaitdata.GaitModel

    Returns
    -------
    dict
        ``(table, parameter) -> (value, slope, source)``.
    """
    return {**_walking_references(walk, model), **_running_references(run)}


def _reading_score(value: float, slope: float, ref_value: float, ref_slope: float) -> float:
    """Distance of one reading from the measured reference.

    Relative level difference plus |log| of the slope ratio (when both slopes are known; +1 if their
    signs differ).
    """
    score = abs(value - ref_value) / max(abs(ref_value), 1.0) if np.isfinite(ref_value) else 0.0
    if np.isfinite(ref_slope) and ref_slope != 0 and slope != 0:
        score += abs(math.log(abs(slope) / abs(ref_slope))) + (1.0 if np.sign(slope) != np.sign(ref_slope) else 0.0)
    return score


def _units_row(row, refs: dict) -> dict:
    v = UNIT_CHECK_SPEED_MPS[int(row.table)]
    c = row.coefficients
    derivative = np.polynomial.polynomial.polyder(c)
    reading = {
        "m/s": (polyval(c, v), polyval(derivative, v)),
        "cm/s": (polyval(c, 100.0 * v), 100.0 * polyval(derivative, 100.0 * v)),
    }
    ref, ref_slope, ref_source = refs.get((int(row.table), row.parameter), (float("nan"), float("nan"), ""))
    lo, hi = PHYSICAL_RANGE[row.y_unit]
    admissible = {u: lo <= val <= hi for u, (val, _) in reading.items()}
    scores = {u: _reading_score(val, sl, ref, ref_slope) for u, (val, sl) in reading.items()}
    candidates = [u for u, ok in admissible.items() if ok]
    needed = "neither" if not candidates else min(candidates, key=scores.get)
    return {
        "table": int(row.table), "column": row.column, "parameter": row.parameter,
        "x_unit_printed": row.x_unit_printed, "y_unit_printed": row.y_unit_printed,
        "check_speed_mps": v,
        "value_if_x_mps": reading["m/s"][0], "value_if_x_cmps": reading["cm/s"][0],
        "slope_per_mps_if_x_mps": reading["m/s"][1], "slope_per_mps_if_x_cmps": reading["cm/s"][1],
        "physically_possible_mps": admissible["m/s"], "physically_possible_cmps": admissible["cm/s"],
        "measured_reference": ref, "measured_slope_per_mps": ref_slope,
        "measured_reference_source": ref_source,
        "score_mps": scores["m/s"], "score_cmps": scores["cm/s"],
        "x_unit_needed_computed": needed,
        "x_unit_needed_recorded": row.x_unit,
        "agrees_with_units_needed_csv": needed == row.x_unit,
        "x_label_correct": needed == row.x_unit_printed.replace("sec", "s"),
    }


def units_table(eqs: pd.DataFrame, refs: dict) -> pd.DataFrame:
    """Each equation under both readings of X (m/s, cm/s) at the check speed, against data.

    A reading must give a physically possible value (`PHYSICAL_RANGE`); of the possible
    ones, the reading closer to the measured value and slope is the unit the numbers need.
    """
    return pd.DataFrame([_units_row(row, refs) for row in eqs.itertuples(index=False)])


def step_product_table(eqs: pd.DataFrame) -> pd.DataFrame:
    """Step length x step frequency against speed over each table's domain (X in m/s)."""
    rows = []
    for table, gait in ((1, "walk"), (2, "run")):
        length = published_equation(eqs, table, "step_length_m")
        freq = published_equation(eqs, table, "step_frequency_steps_per_s")
        lo, hi = published.SPEED_DOMAINS_MPS[gait]
        for v in np.round(np.linspace(lo, hi, 7), 3):
            s = polyval(length.coefficients_mps, float(v))
            f = polyval(freq.coefficients_mps, float(v))
            rows.append({"table": table, "speed_mps": float(v), "step_length_m": s,
                         "step_frequency": f, "product": s * f, "product_over_speed": s * f / v,
                         "frequency_over_speed": f / v})
    return pd.DataFrame(rows)


def unit_tables(eqs: pd.DataFrame, walk: pd.DataFrame, run: pd.DataFrame, model) -> dict[str, pd.DataFrame]:
    """The audit tables ``units`` and ``step_product``."""
    return {"units": units_table(eqs, unit_references(walk, run, model)), "step_product": step_product_table(eqs)}


def _reading_text(r) -> str:
    text = (f"{r.parameter} at 1.2 m/s: X=1.2 gives {fmt(r.value_if_x_mps, 4)}, X=120 gives "
            f"{fmt(r.value_if_x_cmps, 4)} (measured {fmt(r.measured_reference, 3)}")
    if np.isfinite(r.measured_slope_per_mps):
        text += (f"; slope per m/s {fmt(r.slope_per_mps_if_x_mps, 3)} vs {fmt(r.slope_per_mps_if_x_cmps, 3)}, "
                 f"measured {fmt(r.measured_slope_per_mps, 3)}")
    return text + f") -> {r.x_unit_needed_computed}"


def _oberg_text(t1: pd.DataFrame) -> str:
    """Öberg 1994's pooled normal-speed angles beside both readings of the cm/s rows."""
    pooled = oberg1994.pooled_angles()
    parts = []
    for variable, name in (("hip_flexion_extension_excursion", "hip_range_deg"),
                           ("knee_flexion_midstance", "knee_stance_range_deg"),
                           ("knee_flexion_peak_swing", "knee_swing_range_deg")):
        v = pooled[pooled["variable"] == variable]["mean_deg"]
        r = t1[t1["parameter"] == name].iloc[0]
        parts.append(f"{name}: Öberg 1994 pooled normal-speed {v.min():.1f}-{v.max():.1f} deg vs "
                     f"X=120 {r.value_if_x_cmps:.1f}, X=1.2 {r.value_if_x_mps:.1f}")
    return "; adult check of the cm/s rows (Öberg 1994, no speed stated, normal speed): " + "; ".join(parts)


def _speed_unit_finding(t1: pd.DataFrame) -> Finding:
    need_mps = t1[t1["x_unit_needed_computed"] == "m/s"]
    need_cm = t1[t1["x_unit_needed_computed"] == "cm/s"]
    evidence = "; ".join(_reading_text(r) for r in t1.itertuples(index=False)) + _oberg_text(t1)
    return Finding(
        "units.table1.speed_unit", "error" if len(need_mps) else "info", "Table 1 / speed unit",
        f"Table 1 prints X in cm/sec for every equation; the numbers need m/s for {len(need_mps)} of {len(t1)} "
        f"({', '.join(need_mps['parameter'] + ' [' + need_mps['column'] + ']')}) and cm/s only for "
        f"{', '.join(need_cm['parameter'])}.",
        evidence, "yi2013 coefficients; refit walking steps; Schwartz 2008 at equal dimensionless speed; Öberg 1994")


def _step_frequency_unit_finding(t1: pd.DataFrame, product: pd.DataFrame) -> Finding:
    p1 = product[product["table"] == 1]
    t1f = t1[t1["parameter"] == "step_frequency_steps_per_s"].iloc[0]
    ratio, fv = p1["product_over_speed"], p1["frequency_over_speed"]
    steps_ok = bool(((ratio > 0.8) & (ratio < 1.25)).all())
    return Finding(
        "units.table1.step_frequency_unit", "error" if steps_ok else "warning",
        "Table 1 / step_frequency_steps_per_s",
        "Table 1 labels step frequency 'm/s'; with step length in m (per step) the product step length x "
        "frequency reproduces the speed, so the unit must be steps/s (as Table 2 and Figure 2 say)"
        if steps_ok else "step frequency unit could not be established from the product test",
        f"over {p1['speed_mps'].min():g}-{p1['speed_mps'].max():g} m/s, (step length x frequency) / speed = "
        f"{ratio.min():.3f}-{ratio.max():.3f} (1 for steps/s; 0.5 would mean strides/s); as a speed the "
        f"'m/s' value would equal the speed, but frequency / speed = {fv.min():.2f}-{fv.max():.2f}; at 1.2 m/s "
        f"the value is {t1f.value_if_x_mps:.3f} while 'm/s' would need 1.2",
        "yi2013 coefficients")


def _table2_units_finding(units: pd.DataFrame, product: pd.DataFrame) -> Finding:
    t2 = units[units["table"] == 2]
    p2 = product[product["table"] == 2]
    all_mps = bool((t2["x_unit_needed_computed"] == "m/s").all())
    return Finding(
        "units.table2.labels", "info" if all_mps else "error", "Table 2 / units",
        "Table 2's labels (X in m/s, step frequency in steps/s) agree with its numbers" if all_mps
        else "some Table 2 equations need another speed unit than printed",
        f"all {len(t2)} equations give physically possible values at X = 3.2 (and not at X = 320: "
        f"{int((~t2['physically_possible_cmps']).sum())} of {len(t2)} impossible); (step length x frequency) / "
        f"speed = {p2['product_over_speed'].min():.3f}-{p2['product_over_speed'].max():.3f} over "
        f"{p2['speed_mps'].min():g}-{p2['speed_mps'].max():g} m/s",
        "yi2013 coefficients; Hamner 2013")


def _units_csv_finding(units: pd.DataFrame) -> Finding:
    agree = bool(units["agrees_with_units_needed_csv"].all())
    return Finding(
        "units.units_needed_csv", "info" if agree else "error", "data/raw/yi2013/units_needed.csv",
        "the units recorded in units_needed.csv (used by the published model set) agree with the units "
        "recomputed here" if agree else "units_needed.csv disagrees with the recomputed units",
        f"{int(units['agrees_with_units_needed_csv'].sum())} of {len(units)} equations agree"
        + ("" if agree else ": " + ", ".join(units.loc[~units['agrees_with_units_needed_csv'], 'parameter'])),
        "yi2013")


def _cycle_pct_copied_findings(eqs: pd.DataFrame) -> list[Finding]:
    pct1 = eqs[(eqs["table"] == 1) & (eqs["column"] == "cycle_pct")].set_index("parameter")["coefficients"]
    pct2 = eqs[(eqs["table"] == 2) & (eqs["column"] == "cycle_pct")].set_index("parameter")["coefficients"]
    same = [n for n in pct1.index if n in pct2.index and tuple(pct1[n]) == tuple(pct2[n])]
    if not same:
        return []
    return [Finding(
        "labels.table2.cycle_pct_copied", "warning", "Table 2 / % cycle column",
        "Table 2's % cycle column is Table 1's, coefficient for coefficient: one fit through the walk, run "
        "and sprint reads of [18] (1.2-9 m/s) serves both walking and running",
        f"{len(same)} of {len(pct2)} % cycle equations identical: {', '.join(same)}", "yi2013")]


def unit_findings(tables: dict[str, pd.DataFrame], eqs: pd.DataFrame) -> list[Finding]:
    """Findings ``units.*`` and ``labels.table2.cycle_pct_copied`` from `unit_tables`."""
    units, product = tables["units"], tables["step_product"]
    t1 = units[units["table"] == 1]
    return [_speed_unit_finding(t1), _step_frequency_unit_finding(t1, product),
            _table2_units_finding(units, product), _units_csv_finding(units), *_cycle_pct_copied_findings(eqs)]
