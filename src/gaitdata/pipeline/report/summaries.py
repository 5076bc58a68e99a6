"""Short summaries the walking notebooks show beside their tables, computed from those tables.

One function per summary, so that a notebook cell is a call and the numbers can be tested:
the step rows against the refit's band (``figures1_2_table1_steps``), the slope verdicts
(``slope_check``), the timing differences and the knee stance label check
(``table1_joint_rows``), and the extrema table, segment lengths and cycle events of Figures
3-5 (``figures3_4_5_extrema_on_curves``).
"""

from __future__ import annotations

import pandas as pd

from ...parameters import scaling_of, unit_of
from ..models import published
from ..sources import anthropometry, schwartz2008
from .tables import PUBLISHED_SLOPE, TIMING_ROWS, dimensional_coefficients, step_params

__all__ = [
    "refit_band_agreement", "slope_verdicts", "timing_differences", "stance_label_check",
    "extrema_table", "leg_segment_lengths_m", "cycle_events_table", "SEVERITY_ORDER", "fitted_speed_ranges_mps",
    "timing_ranges_mps", "findings_by_severity", "coefficients_in_mps", "model_step_curves",
    "subjects_at_reference_leg",
    "running_refit_coefficients",
]

#: The audit's severities, most serious first.
SEVERITY_ORDER = ("error", "warning", "info")


def refit_band_agreement(table: pd.DataFrame) -> pd.DataFrame:
    """Where the published step curves lie inside the refit's confidence band, per parameter.

    Parameters
    ----------
    table : pandas.DataFrame
        `gaitdata.pipeline.report.tables.steps_published_vs_refit()`.

    Returns
    -------
    pandas.DataFrame
        Index ``parameter``; ``speeds_in_refit_domain`` (count of tabulated speeds inside the
        refit's data domain), ``published_in_refit_ci`` (of those, how many have the published
        value inside the 95 % confidence band) and ``max_abs_published_minus_refit`` (in the
        parameter's unit: m or steps/s).
    """
    inside = table[table["in_refit_domain"].astype(bool)]
    return inside.groupby("parameter").agg(
        speeds_in_refit_domain=("speed_mps", "size"),
        published_in_refit_ci=("published_in_refit_ci", "sum"),
        max_abs_published_minus_refit=("published_minus_refit", lambda d: d.abs().max()),
    )


def slope_verdicts(table: pd.DataFrame) -> list[str]:
    """One line per data set of the product check: its slope and whether 1.06 is inside its CI.

    Parameters
    ----------
    table : pandas.DataFrame
        `gaitdata.pipeline.report.tables.slope_check_table()`.

    Returns
    -------
    list of str
        The first line states the paper's slope; published curves (no CI) say how far the
        product departs from a line (m/s).
    """
    lines = [f"The paper reports slope {PUBLISHED_SLOPE}."]
    for row in table.itertuples(index=False):
        if row.is_data:
            verdict = "inside" if row.published_slope_in_ci else "outside"
            lines.append(f"{row.dataset:28s} n={row.n:3d}  slope {row.slope:.3f} "
                         f"[{row.slope_ci_low:.3f}, {row.slope_ci_high:.3f}]  intercept {row.intercept:+.3f} "
                         f"{row.units}; {PUBLISHED_SLOPE} is {verdict} the 95 % CI")
        else:
            lines.append(f"{row.dataset:28s} n={row.n:3d}  slope {row.slope:.3f} (curve samples, no CI); "
                         f"the product departs from a line by up to {row.max_abs_residual:.3f} m/s")
    return lines


def timing_differences(table: pd.DataFrame) -> pd.DataFrame:
    """Mean and mean absolute published - measured % cycle of each Table 1 timing row.

    Parameters
    ----------
    table : pandas.DataFrame
        `gaitdata.pipeline.report.tables.joint_rows_table()`.

    Returns
    -------
    pandas.DataFrame
        Index ``quantity``; ``mean_difference``, ``mean_abs_difference`` (% gait cycle, the
        short way round the cycle), over the five Schwartz 2008 groups.
    """
    timing = table[table["unit"] == "%cycle"]
    return timing.groupby("quantity")["published_minus_measured"].agg(
        mean_difference="mean", mean_abs_difference=lambda d: d.abs().mean())


def stance_label_check(table: pd.DataFrame) -> pd.Series:
    """Mean |published - measured| (% cycle) of the knee stance timing rows, as labelled and swapped.

    Table 1's knee stance 'Flexion' and 'Extension' % rows match the measured timing only with
    their labels swapped; this is the number behind that finding (the audit checks it formally).

    Parameters
    ----------
    table : pandas.DataFrame
        `gaitdata.pipeline.report.tables.joint_rows_table()`.

    Returns
    -------
    pandas.Series
        Four readings (published row vs measured extremum) to the mean absolute difference,
        % gait cycle, over the five Schwartz 2008 groups (plain difference, not wrapped).
    """
    timing = table[table["unit"] == "%cycle"]
    measured = timing.pivot(index="group", columns="quantity", values="measured")
    published = timing.pivot(index="group", columns="quantity", values="published")

    def mean_abs(row: str, extremum: str) -> float:
        difference = published[f"knee_stance_{row}_pct"] - measured[f"knee_stance_{extremum}_pct"]
        return float(difference.abs().mean())

    return pd.Series({
        "knee_stance_flexion_pct as labelled": mean_abs("flexion", "flexion"),
        "knee_stance_flexion_pct vs measured stance EXTENSION": mean_abs("flexion", "extension"),
        "knee_stance_extension_pct as labelled": mean_abs("extension", "extension"),
        "knee_stance_extension_pct vs measured stance FLEXION": mean_abs("extension", "flexion"),
    }, name="mean_abs_difference_pct")


def extrema_table(hip_extrema: pd.DataFrame, thigh_extrema: pd.DataFrame) -> pd.DataFrame:
    """Put the extrema of the Schwartz 2008 mean curves of both hip curves in one table (Figures 3-5).

    Parameters
    ----------
    hip_extrema, thigh_extrema : pandas.DataFrame
        `gaitdata.pipeline.report.tables.schwartz_extrema` of the hip flexion curve (as
        measured, ``"hip"``) and of the thigh-to-vertical curve (DERIVED, ``"thigh"``).

    Returns
    -------
    pandas.DataFrame
        The two one below the other; column ``hip_curve`` says which curve ("hip flexion
        (measured)" or "thigh to vertical (derived)"). Angles deg, timing % cycle.
    """
    return pd.concat([hip_extrema.assign(hip_curve="hip flexion (measured)"),
                      thigh_extrema.assign(hip_curve="thigh to vertical (derived)")], ignore_index=True)


def leg_segment_lengths_m(height_m: float) -> dict[str, float]:
    """Thigh and shank length (m, DERIVED from standing-height ratios) of a body of height ``height_m``.

    Thigh = hip height - knee height; shank = knee height - ankle height
    (`gaitdata.pipeline.sources.anthropometry.segment_length_ratios`).

    Parameters
    ----------
    height_m : float
        Body height, m.

    Returns
    -------
    dict
        ``thigh_length_m`` and ``shank_length_m``.
    """
    ratios = anthropometry.segment_length_ratios().set_index("segment")["ratio_to_height"]
    return {"thigh_length_m": float((ratios["hip_height"] - ratios["knee_height"]) * height_m),
            "shank_length_m": float((ratios["knee_height"] - ratios["ankle_height"]) * height_m)}


def cycle_events_table() -> pd.DataFrame:
    """Mean % cycle of each Schwartz 2008 gait event (columns) per speed group (rows, slowest first)."""
    events = schwartz2008.cycle_events()
    table = events.pivot(index="speed_group", columns="event", values="mean_pct")
    return table.loc[list(schwartz2008.SPEED_GROUPS)]


def fitted_speed_ranges_mps(recovered: pd.DataFrame, *, table: int = 1, column: str = "cycle_pct") -> dict:
    """The speeds (m/s) each published equation of one column was fitted to, from the recovered reads.

    Parameters
    ----------
    recovered : pandas.DataFrame
        `gaitdata.pipeline.audit.recovery.recover_all()` (or the audit's ``recovery`` table):
        ``table``, ``column``, ``parameter``, ``speed_mps``.
    table : int
        1 (walking) or 2 (running).
    column : str
        ``"cycle_pct"`` (the % cycle column) or ``"equation"``.

    Returns
    -------
    dict of str to (float, float)
        Per parameter, the lowest and highest speed of its reads of [18]. A parameter without
        recovered reads is absent here: its equation's fitted range is unknown.
    """
    rows = recovered[(recovered["table"] == table) & (recovered["column"] == column) & recovered["speed_mps"].notna()]
    spans = rows.groupby("parameter")["speed_mps"].agg(["min", "max"])
    return {name: (float(row["min"]), float(row["max"])) for name, row in spans.iterrows()}


def timing_ranges_mps(recovered: pd.DataFrame) -> dict:
    """`fitted_speed_ranges_mps` of Table 1's % cycle column, every timing row present.

    A row without recovered reads gets Table 1's printed range (the paper's walking domain).
    """
    ranges = fitted_speed_ranges_mps(recovered)
    printed = published.SPEED_DOMAINS_MPS["walk"]
    return {name: ranges.get(name, printed) for name in TIMING_ROWS}


def findings_by_severity(findings: pd.DataFrame) -> pd.DataFrame:
    """The audit's findings, errors first, then warnings, then information (stable within each).

    Parameters
    ----------
    findings : pandas.DataFrame
        `gaitdata.pipeline.audit.findings.AuditResult.findings_frame()` (a ``severity`` column).

    Returns
    -------
    pandas.DataFrame
        The same rows, re-ordered, with a fresh index.
    """
    rank = {name: i for i, name in enumerate(SEVERITY_ORDER)}
    order = findings["severity"].map(lambda s: rank.get(s, len(rank)))
    return findings.iloc[order.argsort(kind="stable")].reset_index(drop=True)


def coefficients_in_mps(coefficients, scaling: str, leg_length_m: float):
    """A polynomial in dimensionless speed rewritten with the speed in m/s, at one leg length (DERIVED, exact).

    Parameters
    ----------
    coefficients : array_like
        Ascending, of ``v / sqrt(g L)``.
    scaling : str
        How the value scales: ``"length"`` (s / L), ``"frequency"`` (f sqrt(L / g)) or
        ``"none"`` (an angle or a % cycle: only the speed is dimensionless).
    leg_length_m : float

    Returns
    -------
    numpy.ndarray
        Ascending coefficients of ``v`` in m/s giving the value in its unit.
    """
    if scaling == "none":
        return dimensional_coefficients(coefficients, "length", leg_length_m) / leg_length_m
    return dimensional_coefficients(coefficients, scaling, leg_length_m)


def running_refit_coefficients(fits: dict, leg_length_m: float) -> pd.DataFrame:
    """The running refit, one coefficient per row, in dimensionless speed and (DERIVED) in m/s.

    Parameters
    ----------
    fits : dict
        `gaitdata.pipeline.models.running.fit_running()`: per parameter a fit in dimensionless
        speed (dimensionless output for step length and frequency, deg or % cycle otherwise).
    leg_length_m : float
        The leg length the m/s form is written at (the adult reference, m).

    Returns
    -------
    pandas.DataFrame
        ``parameter``, ``unit`` (of the parameter), ``degree``, ``power`` (k),
        ``coefficient_speed_hat`` (of the dimensionless speed to the k; the polynomial gives
        ``unit_speed_hat_form``: dimensionless for step length and frequency), and
        ``coefficient_speed_mps`` (of the speed in m/s to the k; gives ``unit``; DERIVED, exact),
        then the fit's ``n``, ``r_squared``, ``residual_se`` (in ``unit_speed_hat_form``),
        ``r_squared_linear``, ``r_squared_quadratic``, ``p_quadratic`` and ``leg_length_m``.
    """
    rows = []
    for name, selected in fits.items():
        fit, kind = selected.fit, scaling_of(name)
        per_mps = coefficients_in_mps(fit.coefficients, kind, leg_length_m)
        unit = unit_of(name)
        for k, c in enumerate(fit.coefficients):
            rows.append({
                "parameter": name, "unit": unit, "degree": selected.degree, "power": k,
                "coefficient_speed_hat": float(c), "unit_speed_hat_form": "dimensionless" if kind != "none" else unit,
                "coefficient_speed_mps": float(per_mps[k]), "n": fit.n, "r_squared": fit.r_squared,
                "residual_se": fit.residual_se, "r_squared_linear": selected.linear.r_squared,
                "r_squared_quadratic": selected.quadratic.r_squared, "p_quadratic": selected.p_quadratic,
                "leg_length_m": leg_length_m,
            })
    return pd.DataFrame(rows)


def model_step_curves(model, *, points: int = 120) -> pd.DataFrame:
    """The coefficient JSON's adult walking step refit at its reference leg, with 95 % prediction bands.

    What ``gaitdata params`` gives for the reference adult (169 cm), over the refit's walking domain.

    Parameters
    ----------
    model : gaitdata.GaitModel
    points : int
        Speeds over the domain.

    Returns
    -------
    pandas.DataFrame
        ``speed_mps`` and, per step parameter (``step_length_m``, ``step_frequency_steps_per_s``),
        the value and ``<name>_pi_low`` / ``<name>_pi_high`` (95 % prediction interval of a new
        person's value, `gaitdata.GaitParameters.prediction_intervals`).
    """
    import numpy as np

    lo, hi = model.speed_domain_mps(population="adult", gait="walk")
    speeds = np.linspace(lo, hi, points)
    p = step_params(model, speeds, population="adult", gait="walk")
    frame = {"speed_mps": speeds}
    for name in ("step_length_m", "step_frequency_steps_per_s"):
        frame[name] = np.asarray(p[name], dtype=float)
        band = p.prediction_intervals.get(name)
        if band is not None:
            frame[f"{name}_pi_low"], frame[f"{name}_pi_high"] = (np.asarray(b, dtype=float) for b in band)
    return pd.DataFrame(frame)


def subjects_at_reference_leg(subjects: pd.DataFrame, leg_length_m: float) -> pd.DataFrame:
    """Per-subject step values moved to one leg length at equal dimensionless speed (DERIVED).

    Parameters
    ----------
    subjects : pandas.DataFrame
        `gaitdata.pipeline.measured.subject_extrema` rows: ``speed_hat``, ``step_length_hat``,
        ``step_frequency_hat``.
    leg_length_m : float

    Returns
    -------
    pandas.DataFrame
        ``speed_mps``, ``step_length_m``, ``step_frequency_steps_per_s`` at that leg length.
    """
    import numpy as np

    from ...scaling import G_MPS2, from_dimensionless

    return pd.DataFrame({
        "speed_mps": subjects["speed_hat"].to_numpy(float) * np.sqrt(G_MPS2 * leg_length_m),
        "step_length_m": from_dimensionless(subjects["step_length_hat"].to_numpy(float), "length", leg_length_m),
        "step_frequency_steps_per_s": from_dimensionless(subjects["step_frequency_hat"].to_numpy(float),
                                                         "frequency", leg_length_m),
    })
