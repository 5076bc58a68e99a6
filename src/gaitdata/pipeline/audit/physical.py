"""Where each published polynomial leaves physical sense, and the speed domain each one is valid on.

Every equation (X in m/s, units corrected) is scanned over `SCAN_RANGE_MPS` for values no body
can have (negative % cycle, a step length that falls with speed, a thigh above the horizontal,
a flexion peak below the extension next to it, events out of their cyclic order, ...). A
violation inside the mannequin range and inside the equation's data domain is an error, unless
it is immaterial: a step length or cadence that falls with speed by less than `MATERIAL_FALL`
of its value (the audit's 10 % tolerance of a step) is a warning, its size stated (by the
severity scale of `gaitdata.pipeline.audit.findings.SEVERITY_SCALE`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
import pandas as pd

from ...parameters import KNEE_EXTREMA
from ...scaling import polyval
from ..models import published
from ._shared import KNEE_TIMINGS, UNIT_CHECK_SPEED_MPS, published_equation
from .findings import Finding

__all__ = [
    "MANNEQUIN_RANGE_MPS", "SCAN_RANGE_MPS", "SCAN_STEP_MPS", "PRODUCT_TOLERANCE", "MATERIAL_FALL",
    "intervals", "data_domain", "physical_tables", "physical_findings",
]

#: Mannequin speed range the paper asks for (Section 2: "0.5 to 4.3 m/s").
MANNEQUIN_RANGE_MPS = (0.5, 4.3)
#: Speeds scanned for physical sense (m/s), step `SCAN_STEP_MPS`.
SCAN_RANGE_MPS = (0.3, 9.0)
SCAN_STEP_MPS = 0.01
#: |step length x step frequency / speed - 1| beyond this is a physical-sense violation.
PRODUCT_TOLERANCE = 0.10
#: A fall with speed smaller than this share of the value (inside the mannequin range and the data) is
#: immaterial: the audit's tolerance of a step length or frequency (10 %).
MATERIAL_FALL = 0.10

_KNEE_ANGLES = tuple(f"{name}_deg" for name in KNEE_EXTREMA)


@dataclass(frozen=True)
class _Check:
    table: int
    parameters: tuple[str, ...]
    check: str
    description: str
    mask: np.ndarray
    affects_domain: bool = True
    values: np.ndarray | None = None   # the equation on the grid, where the size of a fall is graded


def _derivative(coefficients, grid: np.ndarray) -> np.ndarray:
    return polyval(np.polynomial.polynomial.polyder(coefficients), grid)


def _equation_checks(table: int, row, grid: np.ndarray) -> list[_Check]:
    """Checks of one equation on its own."""
    name = row.parameter
    y = polyval(row.coefficients_mps, grid)
    if row.y_unit == "%cycle":
        return [_Check(table, (name,), "negative_pct", "negative % cycle", y < 0),
                _Check(table, (name,), "pct_beyond_100", "% cycle beyond 100", y > 100)]
    if name in ("step_length_m", "step_frequency_steps_per_s"):
        what = "step length" if name == "step_length_m" else "step frequency"
        falls = "step length" if name == "step_length_m" else "cadence"
        return [_Check(table, (name,), "nonpositive", f"{what} <= 0", y <= 0),
                _Check(table, (name,), "falls_with_speed", f"{falls} falls with speed",
                       _derivative(row.coefficients_mps, grid) < 0, values=y)]
    if name.endswith("_range_deg"):
        return [_Check(table, (name,), "nonpositive", "joint range <= 0", y <= 0)]
    if name.startswith("knee") and name.endswith("_deg"):
        return [_Check(table, (name,), "hyperextension",
                       "knee flexion negative (hyperextension; the paper takes 0 as full extension)", y < 0)]
    if name == "hip_flexion_deg":
        return [_Check(table, (name,), "above_horizontal",
                       "thigh flexion beyond 90 deg (thigh above the horizontal)", y > 90)]
    return []


def _knee_angle_checks(table: int, val) -> list[_Check]:
    sf, se, wf, we = (val(n) for n in _KNEE_ANGLES)
    checks = []
    for a, b, ya, yb in (("knee_stance_flexion_deg", "knee_stance_extension_deg", sf, se),
                         ("knee_swing_flexion_deg", "knee_stance_extension_deg", wf, se),
                         ("knee_swing_flexion_deg", "knee_swing_extension_deg", wf, we),
                         ("knee_swing_flexion_deg", "knee_stance_flexion_deg", wf, sf)):
        why = ("measured swing flexion always exceeds stance flexion)" if b == "knee_stance_flexion_deg"
               else "a flexion peak must exceed the extension next to it)")
        checks.append(_Check(table, (a, b), f"order_{a[5:-4]}_vs_{b[5:-4]}", f"{a} not above {b} (" + why, ya <= yb))
    return checks


def _pair_checks(table: int, have: set, val, grid: np.ndarray) -> list[_Check]:
    """Checks between equations of one table: the step product, angle order, event order.

    ``val(name, column=None)`` gives an equation of the table on ``grid``.
    """
    checks = []
    if {"step_length_m", "step_frequency_steps_per_s"} <= have:
        product = val("step_length_m") * val("step_frequency_steps_per_s")
        checks.append(_Check(table, ("step_length_m", "step_frequency_steps_per_s"), "product_not_speed",
                             f"step length x step frequency departs from the speed by more than "
                             f"{PRODUCT_TOLERANCE:.0%}", np.abs(product / grid - 1) > PRODUCT_TOLERANCE))
    if {"hip_flexion_deg", "hip_extension_deg"} <= have:
        checks.append(_Check(table, ("hip_flexion_deg", "hip_extension_deg"), "flexion_below_extension",
                             "thigh flexion below thigh extension", val("hip_flexion_deg") <= val("hip_extension_deg")))
    if set(_KNEE_ANGLES) <= have:
        checks.extend(_knee_angle_checks(table, val))
    if set(KNEE_TIMINGS) <= have:
        t = [val(n, "cycle_pct") for n in KNEE_TIMINGS]
        for a, b, ya, yb in zip(KNEE_TIMINGS[:-1], KNEE_TIMINGS[1:], t[:-1], t[1:]):
            mask = ya >= yb
            checks.append(_Check(table, (a, b), f"timing_order_{a[5:-4]}_{b[5:-4]}",
                                 f"{a} not before {b} (cycle order of the labelled events violated)",
                                 mask, affects_domain=not bool(mask.all())))
    if {"hip_flexion_pct", "hip_extension_pct"} <= have:
        mask = val("hip_extension_pct", "cycle_pct") >= val("hip_flexion_pct", "cycle_pct")
        checks.append(_Check(table, ("hip_extension_pct", "hip_flexion_pct"), "timing_order_hip",
                             "hip extension not before hip flexion", mask, affects_domain=not bool(mask.all())))
    return checks


def _physical_checks(eqs: pd.DataFrame, grid: np.ndarray) -> list[_Check]:
    checks: list[_Check] = []
    for table in (1, 2):
        t_eqs = eqs[eqs["table"] == table]
        for row in t_eqs.itertuples(index=False):
            checks.extend(_equation_checks(table, row, grid))

        def val(name, column=None, table=table):
            return polyval(published_equation(eqs, table, name, column).coefficients_mps, grid)

        checks.extend(_pair_checks(table, set(t_eqs["parameter"]), val, grid))
    return checks


def intervals(grid: np.ndarray, mask: np.ndarray) -> list[tuple[float, float]]:
    """Contiguous runs of True in ``mask`` as (lo, hi) speeds of ``grid`` (m/s)."""
    out = []
    start = None
    for i, m in enumerate(mask):
        if m and start is None:
            start = i
        if (not m or i == len(mask) - 1) and start is not None:
            stop = i if m else i - 1
            out.append((float(grid[start]), float(grid[stop])))
            start = None
    return out


def _intervals_text(runs) -> str:
    return ", ".join(f"{lo:.2f}-{hi:.2f}" for lo, hi in runs) + " m/s"


def data_domain(table: int, name: str, column: str, recovery: pd.DataFrame | None) -> tuple[float, float, str]:
    """Speed range (m/s) of the data behind one equation, and where it comes from.

    The speeds of the reads recovered from the printed coefficients where there are any, else
    the speeds of [18] the paper fitted (Table 1 % cycle), else the published domain.
    """
    if recovery is not None:
        rec = recovery[(recovery["table"] == table) & (recovery["parameter"] == name)
                       & (recovery["column"] == column) & recovery["speed_mps"].notna()]
        if not rec.empty:
            return (float(rec["speed_mps"].min()), float(rec["speed_mps"].max()),
                    "speeds of the reads recovered from the printed coefficients "
                    f"({int(rec['n_speeds'].max())} speeds)")
    if table == 1 and column == "cycle_pct":
        return 1.2, 9.0, "speeds of [18] the paper fitted (Section 3.1)"
    lo, hi = published.SPEED_DOMAINS_MPS["walk" if table == 1 else "run"]
    return lo, hi, "published domain (gaitdata.published.SPEED_DOMAINS_MPS)"


def _fall(values: np.ndarray | None, where: np.ndarray) -> float:
    """Largest relative fall of ``values`` over ``where`` (the most it drops below an earlier value); NaN if none."""
    if values is None or not where.any():
        return float("nan")
    inside = values[where]
    peak = np.maximum.accumulate(inside)
    return float(np.max((peak - inside) / np.abs(peak)))


def _violation_rows(checks: list[_Check], grid: np.ndarray, recovery: pd.DataFrame | None) -> list[dict]:
    lo_m, hi_m = MANNEQUIN_RANGE_MPS
    in_mannequin = (grid >= lo_m) & (grid <= hi_m)
    rows = []
    for c in (c for c in checks if c.mask.any()):
        for name in c.parameters:
            dlo, dhi, _ = data_domain(c.table, name, "cycle_pct" if name.endswith("_pct") else "equation", recovery)
            in_domain = (grid >= dlo) & (grid <= dhi)
            rows.append({
                "fall_relative": _fall(c.values, in_mannequin & in_domain),
                "table": c.table, "parameter": name, "check": c.check, "description": c.description,
                "involves": ", ".join(c.parameters), "intervals_mps": _intervals_text(intervals(grid, c.mask)),
                "first_mps": float(grid[c.mask][0]), "last_mps": float(grid[c.mask][-1]),
                "inside_mannequin_range": bool((c.mask & in_mannequin).any()),
                "inside_data_domain": bool((c.mask & in_domain).any()),
                "all_speeds": bool(c.mask.all()), "affects_domain": c.affects_domain,
            })
    return rows


def _sensible_interval(bad: np.ndarray, grid: np.ndarray, anchor_mps: float) -> tuple[float, float]:
    """The run of sensible speeds around the check speed (NaN if the equation fails there)."""
    i = int(np.argmin(np.abs(grid - anchor_mps)))
    if bad[i]:
        return float("nan"), float("nan")
    j = i
    while j > 0 and not bad[j - 1]:
        j -= 1
    k = i
    while k < len(grid) - 1 and not bad[k + 1]:
        k += 1
    return float(grid[j]), float(grid[k])


def _domain_rows(eqs: pd.DataFrame, checks: list[_Check], grid: np.ndarray, recovery) -> list[dict]:
    rows = []
    for row in eqs.itertuples(index=False):
        name, table, column = row.parameter, int(row.table), row.column
        bad = np.zeros(grid.shape, dtype=bool)
        for c in checks:
            if c.table == table and name in c.parameters and c.affects_domain:
                bad |= c.mask
        slo, shi = _sensible_interval(bad, grid, UNIT_CHECK_SPEED_MPS[table])
        dlo, dhi, dsrc = data_domain(table, name, column, recovery)
        vlo, vhi = (max(dlo, slo), min(dhi, shi)) if np.isfinite(slo) else (float("nan"), float("nan"))
        if np.isfinite(vlo) and vlo > vhi:
            vlo = vhi = float("nan")
        rows.append({
            "table": table, "column": column, "parameter": name,
            "data_domain_lo_mps": dlo, "data_domain_hi_mps": dhi, "data_domain_source": dsrc,
            "sensible_lo_mps": slo, "sensible_hi_mps": shi,
            "valid_lo_mps": vlo, "valid_hi_mps": vhi,
            "scan_range_mps": f"{SCAN_RANGE_MPS[0]}-{SCAN_RANGE_MPS[1]}",
        })
    return rows


def physical_tables(eqs: pd.DataFrame, recovery: pd.DataFrame | None) -> tuple[pd.DataFrame, pd.DataFrame]:
    """(violations, domains): the physical-sense violations and each equation's domains.

    Each physical-sense violation with its speed intervals, and per equation its data domain, its
    physically sensible interval and the valid domain.
    """
    grid = np.round(np.arange(SCAN_RANGE_MPS[0], SCAN_RANGE_MPS[1] + SCAN_STEP_MPS / 2, SCAN_STEP_MPS), 6)
    checks = _physical_checks(eqs, grid)
    return (pd.DataFrame(_violation_rows(checks, grid, recovery)),
            pd.DataFrame(_domain_rows(eqs, checks, grid, recovery)))


def _immaterial(r) -> bool:
    """A fall with speed smaller than `MATERIAL_FALL` of the value where it matters (`SEVERITY_SCALE`)."""
    fall = r.get("fall_relative", float("nan"))
    return bool(np.isfinite(fall) and fall < MATERIAL_FALL)


def _severity(r) -> str:
    if r["inside_mannequin_range"] and r["inside_data_domain"]:
        return "warning" if _immaterial(r) else "error"
    return "warning" if r["inside_mannequin_range"] or r["inside_data_domain"] else "info"


def _violation_finding(table: int, check: str, involves: str, r) -> Finding:
    names = involves.split(", ")
    where = [text for flag, text in ((r["inside_mannequin_range"], "inside 0.5-4.3 m/s"),
                                     (r["inside_data_domain"], "inside its data domain")) if flag]
    fid = f"physical.table{table}.{check}" if len(names) > 1 else f"physical.table{table}.{names[0]}.{check}"
    return Finding(
        fid, _severity(r), f"Table {table} / {involves}",
        f"{r['description']} ({', '.join(where) if where else 'only outside 0.5-4.3 m/s and its data domain'})"
        + ("" if r["affects_domain"] else "; at every speed, so a labelling problem, not a speed limit"),
        f"violated at {r['intervals_mps']} (scan {SCAN_RANGE_MPS[0]}-{SCAN_RANGE_MPS[1]} m/s, step "
        f"{SCAN_STEP_MPS} m/s)" + (
            f"; inside the mannequin range and the data it falls by {100 * r['fall_relative']:.2g} % of its value at "
            f"most: immaterial (below the {MATERIAL_FALL:.0%} tolerance of a step)"
            if _immaterial(r) and r["inside_mannequin_range"] and r["inside_data_domain"] else ""),
        "yi2013 coefficients (units corrected)")


def physical_findings(violations: pd.DataFrame, domains: pd.DataFrame) -> list[Finding]:
    """Findings ``physical.*`` (one per check) and ``domains.valid``."""
    if violations.empty:
        return []
    out = [_violation_finding(table, check, involves, d.iloc[0])
           for (table, check, involves), d in violations.groupby(["table", "check", "involves"], sort=False)]
    narrowed = domains[~(np.isclose(domains["valid_lo_mps"], domains["data_domain_lo_mps"])
                         & np.isclose(domains["valid_hi_mps"], domains["data_domain_hi_mps"]))]
    out.append(Finding(
        "domains.valid", "warning" if len(narrowed) else "info", "Tables 1 and 2 / speed domains",
        f"{len(narrowed)} of {len(domains)} published equations leave physical sense inside the speed range of "
        "their data; their valid domain is narrower (see the domains table)",
        "; ".join(
            f"T{r.table} {r.parameter}: data {r.data_domain_lo_mps:g}-{r.data_domain_hi_mps:g}, valid "
            + (f"{r.valid_lo_mps:.2f}-{r.valid_hi_mps:.2f} m/s" if np.isfinite(r.valid_lo_mps) else "none")
            for r in narrowed.itertuples(index=False)) or "all valid over their data domains",
        "yi2013 coefficients"))
    return out
