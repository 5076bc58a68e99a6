"""The table dictionary: what every CSV of ``build/tables`` holds, and every column with its unit.

`TABLES` says what each table holds (and which notebook writes it); `COLUMNS` describes a
column wherever it appears, and a table's own entry overrides it where the column means
something particular there. `describe` answers for one table and column, `missing` lists
what a written table has that the dictionary does not describe (the report test fails on it).

Units: a column's unit is in its name where the name ends in one (``_mps`` m/s, ``_m`` m,
``_deg`` deg, ``_pct`` % gait cycle, ``_steps_per_s``, ``_dps`` deg/s, ``_dps2`` deg/s²,
``_hat`` dimensionless), and said here in any case. Long tables, whose rows are different
quantities, carry the unit of each row in a ``unit`` (or ``units``, ``y_unit``) column.
"""

from __future__ import annotations

from dataclasses import dataclass

__all__ = ["Column", "Table", "COLUMNS", "TABLES", "UNIT_TOKENS", "UNITLESS", "ROW_UNIT_COLUMNS", "UNWRAPPED",
           "describe",
           "missing", "unit_problems"]

ROW_UNIT = "the row's unit (column unit)"
PARAM_UNIT = "the unit of the row's parameter (m, steps/s, deg or % gait cycle)"
TEXT, FLAG, COUNT, DIMLESS = "text", "true/false", "count", "dimensionless"
M, MPS, DEG, PCT, SPS = "m", "m/s", "deg", "% gait cycle", "steps/s"


@dataclass(frozen=True)
class Column:
    """A column: its unit and what it holds."""

    unit: str
    text: str


@dataclass(frozen=True)
class Table:
    """A table: what it holds, the notebook that writes it, and the columns that mean something particular here."""

    text: str
    notebook: str
    columns: dict


def _c(unit: str, text: str) -> Column:
    return Column(unit, text)


#: What a timing column that may pass 100 % says (an extremum or plateau followed into the next cycle).
UNWRAPPED = ("unwrapped: beyond 100 where it lies just after the next heel contact (subtract 100 for the "
             "position in the cycle)")

_EXTREMA = {
    f"{joint}_{event}_{kind}": _c(DEG if kind == "deg" else PCT,
                                  f"{joint.replace('_', ' ')} {event} "
                                  + ("(angle)" if kind == "deg" else f"(timing; {UNWRAPPED})"))
    for joint, events in (("hip", ("flexion", "extension")),
                          ("knee_stance", ("flexion", "extension")), ("knee_swing", ("flexion", "extension")))
    for event in events for kind in ("deg", "pct")
}
_PLATEAUS = {
    f"{name}_plateau_{end}_pct": _c(PCT, f"{'first' if end == 'lo' else 'last'} % cycle at which the curve is "
                                         f"within 1 deg of its {name.replace('_', ' ')} extremum ({UNWRAPPED})")
    for name in ("hip_flexion", "hip_extension", "hipjoint_flexion", "hipjoint_extension", "knee_stance_flexion",
                 "knee_stance_extension", "knee_swing_flexion", "knee_swing_extension")
    for end in ("lo", "hi")
}

#: Every column name the tables use, with its usual unit and meaning.
COLUMNS: dict[str, Column] = {
    **_EXTREMA, **_PLATEAUS,
    "parameter": _c(TEXT, "gait parameter (its name ends in its unit)"),
    "quantity": _c(TEXT, "gait parameter compared (its name ends in its unit)"),
    "speed_mps": _c(MPS, "walking or running speed"),
    "speed_hat": _c(DIMLESS, "dimensionless speed v / sqrt(g L)"),
    "speed_mps_scaled": _c(MPS, "group speed scaled to the 169 cm adult at equal dimensionless speed (DERIVED)"),
    "speed_mps_adult": _c(MPS, "group speed scaled to the 169 cm adult at equal dimensionless speed (DERIVED)"),
    "table": _c("1 or 2", "table of Yi et al. 2013 (1 walking, 2 running)"),
    "column": _c(TEXT, "column of that table: equation, or cycle_pct (the % cycle column)"),
    "source": _c(TEXT, "data set or study the row comes from"),
    "published": _c(PARAM_UNIT, "Yi et al. 2013 value (units corrected)"),
    "refit": _c(PARAM_UNIT, "this package's refit value"),
    "measured": _c(ROW_UNIT, "measured value"),
    "unit": _c(TEXT, "unit of the row's values"),
    "units": _c(TEXT, "unit of the row's speeds and products (m/s or dimensionless)"),
    "speed_group": _c(TEXT, "Schwartz 2008 speed group (very_slow, slow, free, fast, very_fast)"),
    "group": _c(TEXT, "group of the source (sex and age, or sex and side)"),
    "subject": _c(TEXT, "Hamner 2013 subject"),
    "n": _c(COUNT, "number of points fitted"),
    "n_groups": _c(COUNT, "number of group means fitted"),
    "n_strides": _c(COUNT, "strides averaged in the mean curve"),
    "r_squared": _c(DIMLESS, "coefficient of determination of the fit"),
    "residual_se": _c(PARAM_UNIT, "residual standard error of the fit (in the fitted form's unit)"),
    "degree": _c(COUNT, "polynomial degree"),
    "power": _c(COUNT, "power k of the speed the coefficient multiplies"),
    "derived": _c(FLAG, "the value is DERIVED (computed here), not read from a source"),
    "label": _c(TEXT, "label of the row"),
    "reading": _c(TEXT, "how the printed value is read: signed (an angle) or magnitude"),
    "stance_pct": _c(PCT, "stance phase of one foot (foot strike to toe off)"),
    "step_length_m": _c(M, "step length"),
    "step_frequency_steps_per_s": _c(SPS, "step frequency"),
    "step_length_hat": _c(DIMLESS, "dimensionless step length s / L"),
    "step_frequency_hat": _c(DIMLESS, "dimensionless step frequency f sqrt(L / g)"),
    "leg_length_m": _c(M, "leg length L used for scaling"),
    "reference_leg_length_m": _c(M, "leg length of the 169 cm reference adult"),
    "evidence": _c(TEXT, "the numbers behind the verdict, in full"),
    "severity": _c(TEXT, "error, warning or info"),
    "verdict": _c(TEXT, "the check's outcome"),
    "description": _c(TEXT, "what the row is"),
    "level": _c(DIMLESS, "confidence level of the intervals (0-1)"),
    "measured_mean": _c(PARAM_UNIT, "mean of the measured runners"),
    "measured_min": _c(PARAM_UNIT, "lowest of the measured runners"),
    "measured_max": _c(PARAM_UNIT, "highest of the measured runners"),
    "difference": _c(PARAM_UNIT, "published minus measured mean"),
    "tolerance": _c(PARAM_UNIT, "tolerance around the measured range"),
    "outside_range": _c(FLAG, "published value outside every measured runner"),
    "outside": _c(FLAG, "published value outside the measured range widened by the tolerance"),
    "published_pct": _c(PCT, "published % cycle"),
    "measured_pct": _c(PCT, "measured % cycle (extremum of a mean curve)"),
    "difference_pct": _c(PCT, "published minus measured, the short way round the cycle"),
    "plateau_lo_pct": _c(PCT, f"first % cycle within 1 deg of the measured extremum ({UNWRAPPED})"),
    "plateau_hi_pct": _c(PCT, f"last % cycle within 1 deg of the measured extremum ({UNWRAPPED})"),
    "y_unit": _c(TEXT, "unit of the values read"),
    "x_unit_printed": _c(TEXT, "speed unit the paper prints"),
    "refit_source": _c(TEXT, "where the refit value comes from"),
    "thigh_range_deg": _c(DEG, "thigh-to-vertical range (what the mannequin moves)"),
    "hip_range_deg": _c(DEG, "hip flexion minus hip extension"),
    "knee_stance_range_deg": _c(DEG, "knee stance flexion minus stance extension"),
    "knee_swing_range_deg": _c(DEG, "knee swing flexion minus swing extension"),
    "ci_low": _c(PARAM_UNIT, "lower end of the 95 % confidence interval"),
    "condition": _c(TEXT, "the study's speed condition (Hamner 2013: speed in m/s; Schreiber 2019: C1-C5)"),
    "height_m": _c(M, "body height of the subject"),
    "inside_equation_data": _c(FLAG, "the check speed lies within the speeds the published equation was fitted to"),
    **{f"shoulder_{event}_{kind}": _c(DEG if kind == "deg" else PCT,
                                      f"shoulder {event} ({'angle' if kind == 'deg' else 'timing'}; arm to vertical)")
       for event in ("flexion", "extension") for kind in ("deg", "pct")},
    "ci_high": _c(PARAM_UNIT, "upper end of the 95 % confidence interval"),
}


def _running_extrema(notebook: str, text: str) -> Table:
    return Table(text, notebook, {
        "speed_hat": _c(DIMLESS, "dimensionless speed, with the ASSUMED reference leg length"),
        "hip_flexion_deg": _c(DEG, "maximum thigh flexion (thigh to vertical)"),
        "hip_extension_deg": _c(DEG, "maximum thigh extension (thigh to vertical; negative = behind)"),
        "step_length_m": _c(M, "step length = speed / step frequency (DERIVED)"),
        "step_frequency_steps_per_s": _c(SPS, "step frequency = 2 / stride time (DERIVED)"),
        "source": _c(TEXT, "data set (hamner2013, hamner2013_ik)"),
        "leg_length_m": _c(M, "the subject's leg length on the landmark (trochanteric height; Schreiber: measured, "
                              "put on it)"),
    })


_AUDIT = "audit.ipynb"

#: Every table the notebooks write (``build/tables/<name>.csv``) and the missing-sources list.
TABLES: dict[str, Table] = {
    "yi2013_missing_sources": Table(
        "The sources Yi et al. 2013 used whose numbers could not be had (written from "
        "data/raw/yi2013/missing_sources.csv by gaitdata reproduce: a plain CSV, snake_case names; the raw "
        "file's comment lines are the report's text).", "(reproduce)", {
            "reference": _c(TEXT, "the paper's reference number"), "study": _c(TEXT, "the study, as far as known"),
            "used_for": _c(TEXT, "what the paper took from it"),
            "status": _c(TEXT, "what could be had instead, if anything")}),
    "table1_steps_published_vs_refit": Table(
        "Table 1's step rows against the refit of the coefficient JSON (what gaitdata params gives), at fixed "
        "speeds at its reference adult, with the refit's confidence band, prediction interval and coefficients.",
        "figures1_2_table1_steps.ipynb", {
            "refit": _c(PARAM_UNIT, "the JSON refit (GaitModel.params, walking)"),
            "refit_ci_low": _c(PARAM_UNIT, "refit 95 % confidence band of the mean curve (the entry's "
                                           "covariance), low"),
            "refit_ci_high": _c(PARAM_UNIT, "refit 95 % confidence band, high"),
            "refit_pi_low": _c(PARAM_UNIT, "refit 95 % prediction interval for a new person, low (empty outside the "
                                           "refit's domain)"),
            "refit_pi_high": _c(PARAM_UNIT, "refit 95 % prediction interval, high"),
            "published_minus_refit": _c(PARAM_UNIT, "published minus refit"),
            "published_in_refit_ci": _c(FLAG, "published value inside the refit's confidence band"),
            "in_refit_domain": _c(FLAG, "speed inside the refit's walking domain"),
            "refit_domain_low_mps": _c(MPS, "refit domain, low end"),
            "refit_domain_high_mps": _c(MPS, "refit domain, high end"),
            **{f"published_c{k}": _c(f"{PARAM_UNIT} per (m/s)^{k}", f"published coefficient of speed^{k} (X in m/s)")
               for k in range(3)},
            **{f"refit_c{k}_derived": _c(f"{PARAM_UNIT} per (m/s)^{k}",
                                         f"refit coefficient of speed^{k} in m/s at the reference leg (DERIVED)")
               for k in range(4)},
            "refit_n": _c(COUNT, "points the refit was fitted to (subjects x speeds and group means)"),
            "refit_r_squared": _c(DIMLESS, "refit R²"), "refit_degree": _c(COUNT, "the refit polynomial's degree"),
        }),
    "table1_steps_published_vs_group_quadratic": Table(
        "Table 1's step rows against a dimensionless quadratic over the adult and children's group means (a "
        "comparison fit of Table 1's own data kind and degree, not the refit), with its bands and coefficients.",
        "figures1_2_table1_steps.ipynb", {
            "quadratic": _c(PARAM_UNIT, "the group-mean quadratic at the speed"),
            "quadratic_ci_low": _c(PARAM_UNIT, "its 95 % confidence band, low"),
            "quadratic_ci_high": _c(PARAM_UNIT, "its 95 % confidence band, high"),
            "quadratic_pi_low": _c(PARAM_UNIT, "its 95 % prediction band (a new group mean), low"),
            "quadratic_pi_high": _c(PARAM_UNIT, "its 95 % prediction band, high"),
            "published_minus_quadratic": _c(PARAM_UNIT, "published minus the quadratic"),
            "published_in_quadratic_ci": _c(FLAG, "published value inside the quadratic's confidence band"),
            "in_groups_domain": _c(FLAG, "speed inside the group means' speeds"),
            "groups_domain_low_mps": _c(MPS, "lowest group speed"),
            "groups_domain_high_mps": _c(MPS, "highest group speed"),
            **{f"published_c{k}": _c(f"{PARAM_UNIT} per (m/s)^{k}", f"published coefficient of speed^{k} (X in m/s)")
               for k in range(3)},
            **{f"quadratic_c{k}_derived": _c(f"{PARAM_UNIT} per (m/s)^{k}",
                                             f"quadratic's coefficient of speed^{k} in m/s at the reference leg "
                                             "(DERIVED)") for k in range(3)},
            "quadratic_n": _c(COUNT, "group means fitted"), "quadratic_r_squared": _c(DIMLESS, "its R²"),
        }),
    "table1_steps_published_residuals": Table(
        "How far Table 1's step curves lie from the adult group means.", "figures1_2_table1_steps.ipynb", {
            "mean_residual": _c(PARAM_UNIT, "mean of group mean minus published"),
            "rms_residual": _c(PARAM_UNIT, "root mean square of group mean minus published")}),
    "table1_steps_overlap_agreement": Table(
        "Adult group means against the curve fitted to the Schwartz 2008 children alone, dimensionless.",
        "figures1_2_table1_steps.ipynb", {
            "adult_hat": _c(DIMLESS, "the adult group's dimensionless value"),
            "children_curve_hat": _c(DIMLESS, "the children's curve at the same dimensionless speed"),
            "relative_difference": _c(DIMLESS, "(adult - children's curve) / children's curve")}),
    "slope_check": Table(
        "Step length x step frequency against speed: the least-squares line of every data set.",
        "slope_check.ipynb", {
            "dataset": _c(TEXT, "data set or published curve"),
            "is_data": _c(FLAG, "measured data (False: samples of a published curve, no interval)"),
            "slope": _c(DIMLESS, "slope of the product against speed"),
            "slope_ci_low": _c(DIMLESS, "95 % interval of the slope, low"),
            "slope_ci_high": _c(DIMLESS, "95 % interval of the slope, high"),
            "intercept": _c(ROW_UNIT, "intercept (in units)"), "intercept_ci_low": _c(ROW_UNIT, "95 % interval, low"),
            "intercept_ci_high": _c(ROW_UNIT, "95 % interval, high"),
            "residual_se": _c(ROW_UNIT, "residual standard error"),
            "max_abs_residual": _c(ROW_UNIT, "largest departure from the line"),
            "mean_product_over_speed": _c(DIMLESS, "mean of (step length x step frequency) / speed"),
            "speed_min": _c(ROW_UNIT, "lowest speed"), "speed_max": _c(ROW_UNIT, "highest speed"),
            "published_slope_in_ci": _c(FLAG, "the paper's 1.06 lies in the slope's interval"),
            "published_slope": _c(DIMLESS, "the paper's slope (1.06)"),
            "ratio_mean": _c(DIMLESS, "mean over groups of (step length x step frequency) / speed"),
            "ratio_ci_low": _c(DIMLESS, "95 % interval of that mean, low (Student t, n - 1 degrees of freedom)"),
            "ratio_ci_high": _c(DIMLESS, "95 % interval of that mean, high"),
            "n": _c(COUNT, "group means, or curve samples")}),
    "table1_joint_rows": Table(
        "Table 1's range and % cycle rows against every measured value the package has.", "table1_joint_rows.ipynb", {
            "speed_basis": _c(TEXT, "where the speed comes from (measured, scaled or ASSUMED)"),
            "measured_sd": _c(ROW_UNIT, "SD of the measured value, where the source gives one"),
            "published": _c(ROW_UNIT, "Table 1 at the speed"),
            "published_minus_measured": _c(ROW_UNIT, "published minus measured"),
            "derived": _c(TEXT, "what of the row is DERIVED or ASSUMED (empty: nothing)"),
            "note": _c(TEXT, "what the measured value is")}),
    "figures3_5_extrema": Table(
        "Extrema of the Schwartz 2008 group mean curves (hip as the thigh to the vertical, DERIVED), and ranges.",
        "figures3_4_5_extrema_on_curves.ipynb", {
            "hip_curve": _c(TEXT, "which hip curve the hip columns are from")}),
    "table2_adult_running_published": Table(
        "Table 2 as printed.", "table2_figures6_10_adult_running.ipynb", {
            "row_printed": _c(TEXT, "the printed row"), "label_printed": _c(TEXT, "the printed label in the cell"),
            "equation_printed": _c(TEXT, "the printed equation"), "x_unit": _c(TEXT, "speed unit of X"),
            "y_unit": _c(TEXT, "unit of the value")}),
    "table2_adult_running_measured": _running_extrema(
        "table2_figures6_10_adult_running.ipynb",
        "Running extrema measured on each Hamner 2013 subject x speed mean curve (one row per runner and speed: a "
        "thin base)."),
    "audit_running_extrema": _running_extrema(
        _AUDIT, "The measured running extrema the audit compares Table 2 with (as table2_adult_running_measured)."),
    "table2_adult_running_refit": Table(
        "The running refit, one coefficient per row: in dimensionless speed and, DERIVED, in m/s.",
        "table2_figures6_10_adult_running.ipynb", {
            "unit": _c(TEXT, "unit of the parameter"),
            "coefficient_speed_hat": _c("unit_speed_hat_form", "coefficient of (dimensionless speed)^power"),
            "unit_speed_hat_form": _c(TEXT, "what the dimensionless-speed polynomial gives (dimensionless for steps)"),
            "coefficient_speed_mps": _c("unit per (m/s)^power", "coefficient of (speed in m/s)^power at "
                                                                "leg_length_m (DERIVED, exact)"),
            "residual_se": _c("unit_speed_hat_form", "residual standard error of the fit"),
            "r_squared_linear": _c(DIMLESS, "R² of the line"),
            "r_squared_quadratic": _c(DIMLESS, "R² of the quadratic"),
            "p_quadratic": _c(DIMLESS, "partial-F p of the x² term (reported beside the degree chosen by "
                                        "leave-one-subject-out error)"),
            "leg_length_m": _c(M, "leg length of the m/s form (the reference adult; the fits use each runner's own)")}),
    "table2_adult_running_vs_hamner2013": Table(
        "Table 2 against the measured running at 3.2, 4 and 5 m/s.", "table2_figures6_10_adult_running.ipynb", {}),
    "audit_running": Table("The audit's copy of table2_adult_running_vs_hamner2013.", _AUDIT, {}),
    "figure11_children_walking_fits": Table(
        "Figure 11's fits to the Schwartz 2008 group means: every coefficient, dimensionless and per child in m/s.",
        "figures11_12_children.ipynb", {
            "coefficient_dimensionless": _c(DIMLESS, "coefficient of (dimensionless speed)^power"),
            "ci_low_dimensionless": _c(DIMLESS, "its 95 % interval, low"),
            "ci_high_dimensionless": _c(DIMLESS, "its 95 % interval, high"),
            "coefficient_mps_108cm_child": _c("m or steps/s per (m/s)^power",
                                              "coefficient of (speed in m/s)^power for the 108 cm child (DERIVED)"),
            "coefficient_mps_115cm_child": _c("m or steps/s per (m/s)^power",
                                              "coefficient of (speed in m/s)^power for the 115 cm child (DERIVED)")}),
    "figure11_children_walking_scaled": Table(
        "Figure 11's fits scaled to each child by dynamic similarity (every value DERIVED).",
        "figures11_12_children.ipynb", {"child": _c(TEXT, "the child (height)")}),
    "figure12_children_running_offer": Table(
        "What each model set of the coefficient JSON offers for children running.", "figures11_12_children.ipynb", {
            "model_set": _c(TEXT, "model set (refit, yi2013)"),
            "child_run_offered": _c(FLAG, "the set has a child running model"),
            "provenance_step_length": _c(TEXT, "where its step length comes from, as the JSON says"),
            "label": _c(TEXT, "the child")}),
    "audit_findings": Table(
        "Every audit finding, errors first, with its evidence in full.", _AUDIT, {
            "id": _c(TEXT, "finding id"), "subject": _c(TEXT, "what the finding is about"),
            "finding": _c(TEXT, "the finding"), "source": _c(TEXT, "the data it rests on")}),
    "audit_coefficients": Table(
        "Every printed coefficient beside its unit correction, the recovery of the reads of [18] and the refit.",
        _AUDIT, {
            "printed": _c("as printed", "the printed coefficient"),
            "printed_decimals": _c(COUNT, "decimals printed"),
            "x_unit_needed": _c(TEXT, "speed unit the numbers need"),
            "published_coefficient_mps": _c("parameter unit per (m/s)^power", "coefficient with X in m/s"),
            "origin": _c(TEXT, "what the paper fitted it to"),
            "recovery_status": _c(TEXT, "outcome of the recovery of the reads"),
            "recovery_n_speeds": _c(COUNT, "speeds of the recovered reads"),
            "recovery_resolution": _c(PARAM_UNIT, "resolution the reads were recovered at"),
            "recovered_refit_coefficient": _c("parameter unit per (m/s)^power",
                                              "coefficient refitted to the recovered reads"),
            "recovered_refit_reproduces_print": _c(FLAG, "that refit rounds to every printed coefficient"),
            "refit_variable": _c(TEXT, "variable of the refit (dimensionless_speed or speed_mps)"),
            "refit_coefficient": _c("parameter unit per refit_variable^power", "the refit's coefficient"),
            "refit_degree": _c(COUNT, "the refit's degree")}),
    "audit_domains": Table(
        "Each published equation's data domain, where it makes physical sense, and the valid part.", _AUDIT, {
            "data_domain_lo_mps": _c(MPS, "lowest speed of the data it was fitted to"),
            "data_domain_hi_mps": _c(MPS, "highest speed of that data"),
            "data_domain_source": _c(TEXT, "where that domain comes from"),
            "sensible_lo_mps": _c(MPS, "lowest speed of the physically sensible interval"),
            "sensible_hi_mps": _c(MPS, "highest speed of it"),
            "valid_lo_mps": _c(MPS, "valid (sensible and in the data domain), low"),
            "valid_hi_mps": _c(MPS, "valid, high"), "scan_lo_mps": _c(MPS, "lowest speed scanned"),
            "scan_hi_mps": _c(MPS, "highest speed scanned")}),
    "audit_physical": Table(
        "Physical-sense checks of every published equation over 0.3-9 m/s.", _AUDIT, {
            "check": _c(TEXT, "check id"), "involves": _c(TEXT, "parameters involved"),
            "first_mps": _c(MPS, "first failing speed"), "last_mps": _c(MPS, "last failing speed"),
            "inside_mannequin_range": _c(FLAG, "fails inside the mannequin's speeds"),
            "inside_data_domain": _c(FLAG, "fails inside the equation's data domain"),
            "all_speeds": _c(FLAG, "fails at every speed"),
            "affects_domain": _c(FLAG, "the failure limits the valid speed domain"),
            "fall_relative": _c(DIMLESS, "largest fall below an earlier value inside the mannequin range and the "
                                "data, as a fraction of that value (a check of an increasing quantity; NaN: none)")}),
    "audit_hip_reversals": Table(
        "The paper's claim that the hip reverses only at heel contact and heel off, checked on every measured "
        "thigh curve (one row per curve).", _AUDIT, {
            "dataset": _c(TEXT, "data set of the curve"), "unit": _c(TEXT, "subject and condition, or speed group"),
            "gait": _c(TEXT, "walk or run"),
            "n_reversals": _c(COUNT, "sign changes of the thigh's angular velocity with a swing of at least "
                              "audit.claims.REVERSAL_MIN_DEG"),
            "flexion_pct": _c(PCT, "largest flexion (may pass 100: just after the next heel contact)"),
            "extension_pct": _c(PCT, "largest extension"),
            "flexion_before_contact_pct": _c(PCT, "100 - flexion_pct: how long before heel contact the hip reverses "
                                             "(negative: after it)"),
            "foot_off_pct": _c(PCT, "the curve's foot off (heel off's nearest measured event)"),
            "extension_before_foot_off_pct": _c(PCT, "foot_off_pct - extension_pct")}),
    "audit_recovery": Table(
        "The reads of [18] recovered from the printed coefficients (DERIVED, never read from [18]).", _AUDIT, {
            "degree": _c(COUNT, "degree of the printed polynomial"), "status": _c(TEXT, "recovery outcome"),
            "resolution": _c("y_unit", "reading resolution of the recovered set"),
            "set_id": _c(COUNT, "number of the recovered set"), "n_speeds": _c(COUNT, "speeds in the set"),
            "value_read": _c("y_unit", "the recovered read"),
            "printed_value": _c("y_unit", "the printed equation there"),
            "chance_matches": _c(COUNT, "expected number of sets matching by chance (far below 1: strong evidence)"),
            "provenance": _c(TEXT, "what the value is")}),
    "audit_running_summary": Table(
        "Per parameter and reading: is Table 2 contradicted by the measured running?", _AUDIT, {
            "n_check_speeds": _c(COUNT, "check speeds"), "n_outside": _c(COUNT, "outside beyond the tolerance"),
            "n_outside_range": _c(COUNT, "outside every runner"),
            "n_beyond_data": _c(COUNT, "check speeds beyond the equation's own data (not judged)"),
            "beyond_data_outside": _c(COUNT, "of those, outside beyond the tolerance"),
            "contradicted": _c(FLAG, "contradicted"),
            "outside_range_everywhere": _c(FLAG, "outside every runner at every check speed"),
            "mean_difference": _c(PARAM_UNIT, "mean of published minus measured"),
            "max_abs_difference": _c(PARAM_UNIT, "largest |published - measured|")}),
    "audit_step_product": Table(
        "Table 1 and 2 step length x step frequency against speed: the check of the step frequency unit.", _AUDIT, {
            "step_frequency_steps_per_s": _c(SPS, "step frequency as printed (steps/s; Table 1 prints 'm/s')"),
            "step_length_times_frequency_mps": _c(MPS, "step length x step frequency"),
            "product_over_speed": _c(DIMLESS, "(step length x step frequency) / speed (1 for steps/s)"),
            "frequency_over_speed_steps_per_m": _c("steps/m", "step frequency / speed")}),
    "audit_units": Table(
        "The speed unit each equation's numbers need, recomputed.", _AUDIT, {
            "y_unit_printed": _c(TEXT, "unit the paper prints for the value"),
            "check_speed_mps": _c(MPS, "speed of the check"),
            "value_if_x_mps": _c("y_unit_printed", "value with X in m/s"),
            "value_if_x_cmps": _c("y_unit_printed", "value with X in cm/s"),
            "slope_per_mps_if_x_mps": _c("y_unit_printed per m/s", "slope with X in m/s"),
            "slope_per_mps_if_x_cmps": _c("y_unit_printed per m/s", "slope with X in cm/s"),
            "physically_possible_mps": _c(FLAG, "possible with X in m/s"),
            "physically_possible_cmps": _c(FLAG, "possible with X in cm/s"),
            "measured_reference": _c("y_unit_printed", "measured value at the check speed"),
            "measured_slope_per_mps": _c("y_unit_printed per m/s", "measured slope"),
            "measured_reference_source": _c(TEXT, "what was measured"),
            "score_mps": _c(DIMLESS, "distance of the m/s reading from the measured value and slope"),
            "score_cmps": _c(DIMLESS, "the same for cm/s"),
            "x_unit_needed_computed": _c(TEXT, "unit the numbers need, computed here"),
            "x_unit_needed_recorded": _c(TEXT, "unit recorded in data/raw/yi2013/units_needed.csv"),
            "agrees_with_units_needed_csv": _c(FLAG, "the two agree"),
            "x_label_correct": _c(FLAG, "the printed unit is the one needed")}),
    "audit_values": Table(
        "Published against refit at fixed speeds.", _AUDIT, {
            "speed_in_refit_domain": _c(FLAG, "speed inside the refit's domain"),
            "difference_published_minus_refit": _c(PARAM_UNIT, "published minus refit")}),
    "audit_walking_angles": Table(
        "Table 1's ranges against Schwartz 2008 at equal dimensionless speed.", _AUDIT, {
            "published_deg": _c(DEG, "Table 1 range"), "measured_deg": _c(DEG, "measured range (DERIVED difference)"),
            "difference_deg": _c(DEG, "published minus measured"),
            "measured_definition": _c(TEXT, "what the measured range is")}),
    "audit_walking_extrema": Table(
        "Extrema of the Schwartz 2008 mean curves the audit uses, with their plateaus; hip as the thigh to the "
        "vertical (DERIVED), hipjoint as thigh to pelvis.", _AUDIT, {
            "hipjoint_flexion_deg": _c(DEG, "hip joint (thigh to pelvis) flexion"),
            "hipjoint_flexion_pct": _c(PCT, "its timing"),
            "hipjoint_extension_deg": _c(DEG, "hip joint extension"), "hipjoint_extension_pct": _c(PCT, "its timing")}),
    "audit_walking_timing": Table(
        "Table 1's % cycle rows against the measured timing, per speed group.", _AUDIT, {
            "in_published_domain": _c(FLAG, "group speed inside Table 1's printed 0.6-2.4 m/s"),
            "nearest_measured_event": _c(TEXT, "the measured event nearest in time to the published one"),
            "nearest_measured_pct": _c(PCT, "its timing"),
            "hipjoint_pct": _c(PCT, "the hip joint (thigh to pelvis) event's timing")}),
    "audit_walking_timing_1_2": Table(
        "Table 1's % cycle rows against the measured timing at 1.2 m/s (interpolated between groups).", _AUDIT, {
            "bracketing_groups": _c(TEXT, "the two groups around 1.2 m/s (dimensionless speeds)")}),
    "audit_knee_at_events": Table(
        "The measured knee at heel contact and its stance minimum, per data set and speed.", _AUDIT, {
            "dataset": _c(TEXT, "data set (schreiber2019, schwartz2008)"),
            "speed": _c(TEXT, "speed condition or group"),
            "n": _c(COUNT, "subjects (1: a group mean curve)"),
            "knee_at_contact_deg": _c(DEG, "knee flexion at heel contact (0 % cycle)"),
            "knee_at_contact_sd_deg": _c(DEG, "its SD over subjects (empty for a group mean curve)"),
            "knee_stance_minimum_deg": _c(DEG, "knee stance extension (the minimum around heel off)"),
            "knee_stance_minimum_sd_deg": _c(DEG, "its SD over subjects")}),
    "audit_table1_cycle_pct_slopes": Table(
        "Per Table 1 % cycle equation: the speeds of its reads of [18], and its slope at 1.2 m/s against the adults' "
        "measured slope.", _AUDIT, {
            "walking_reads": _c(COUNT, "reads at walking speeds (up to 2.4 m/s)"),
            "published_slope_pct_per_mps": _c("% gait cycle per m/s", "the equation's derivative at 1.2 m/s"),
            "measured_slope_pct_per_mps": _c("% gait cycle per m/s", "the adult refit's, at the 169 cm body"),
            "ratio": _c(DIMLESS, "published / measured")}),
    "audit_walking_timing_offsets": Table(
        "Children (Schwartz 2008) minus adults (Schreiber 2019) at equal dimensionless speed, per timing.", _AUDIT, {
            "offset_pct": _c(PCT, "children minus adults"),
            "offset_se_pct": _c(PCT, "its standard error (cluster-robust by subject and group)")}),
    "audit_physical_intervals": Table(
        "Each failing speed interval of the physical-sense checks (audit_physical), one row per interval.", _AUDIT, {
            "check": _c(TEXT, "check id"), "interval": _c(COUNT, "number of the interval (1 = slowest)"),
            "interval_lo_mps": _c(MPS, "lowest failing speed of the interval"),
            "interval_hi_mps": _c(MPS, "highest failing speed of the interval")}),
    "audit_table1_cycle_pct_read_speeds": Table(
        "The speeds of the recovered reads of [18] behind each Table 1 % cycle equation, one row per speed.", _AUDIT, {
            "read_speed_mps": _c(MPS, "speed of a recovered read (DERIVED)")}),
    "validation_summary": Table(
        "The refit against held-out subjects (leave one subject or group out), pooled per data set, quantity and "
        "kind; computed by gaitdata.pipeline.validation while the report is written.", "(reproduce)", {
            "dataset": _c(TEXT, "measured data set (gaitdata.pipeline.validation.DATASETS)"),
            "quantity": _c(TEXT, "quantity compared (a parameter, its name ending in its unit, or a joint's cycle)"),
            "kind": _c(TEXT, "value, cycle_rmse (whole cycle, no shift) or cycle_rmse_best_shift"),
            "n": _c(COUNT, "held-out units pooled"),
            "bias": _c("the quantity's unit", "mean error, model minus measured (values only)"),
            "rms_error": _c("the quantity's unit (deg for cycles)", "RMS error of the held-out units"),
            "tolerance_sd": _c("the quantity's unit", "RMS of one between-subject SD of the quantity"),
            "ratio": _c(DIMLESS, "rms_error / tolerance_sd"),
            "share_within": _c(DIMLESS, "share of units within their own SD"),
            "within": _c(FLAG, "rms_error <= tolerance_sd"),
            "floor": _c(DIMLESS, "sqrt(1 + p / G): the ratio the right model reaches (p coefficients, G subjects)"),
            "within_floor": _c(FLAG, "rms_error <= tolerance_sd x floor"),
            "mean_shift_pct": _c(PCT, "mean best circular shift of the planned cycle (> 0: the plan is late)")}),
    "trajectory_motor_requirements": Table(
        "Peak motor velocity and acceleration over one steady cycle, per speed and joint.", "trajectories.ipynb", {
            "joint": _c(TEXT, "hip, knee or shoulder"),
            "peak_velocity_dps": _c("deg/s", "peak |angular velocity|"),
            "peak_accel_dps2": _c("deg/s²", "peak |angular acceleration|"),
            "population": _c(TEXT, "adult or child")}),
}


#: Unit words a column name may carry (as a ``_``-separated part; ``speed_mps_scaled`` carries m/s).
UNIT_TOKENS = ("mps", "m", "mm", "cm", "deg", "pct", "hat", "dps", "dps2", "dps3", "s", "hz", "kmh", "nm", "w",
               "kgm2", "mps2", "dimensionless", "steps_per_s", "steps_per_min", "steps_per_m", "pct_per_mps")
#: Dictionary units of columns that need no unit in their name (counts, flags, ratios, ids, table numbers).
UNITLESS = (DIMLESS, COUNT, FLAG, TEXT, "1 or 2")
#: Columns that give each row's unit in a long table (a parameter's or quantity's name ends in its unit).
ROW_UNIT_COLUMNS = ("unit", "units", "y_unit", "y_unit_printed", "unit_speed_hat_form", "parameter", "quantity")


def _carries_unit(column: str) -> bool:
    name = column.lower()
    return any(name == t or name.endswith("_" + t) or f"_{t}_" in name or name.startswith(t + "_")
               for t in UNIT_TOKENS if t not in ("m", "s", "w")) or name.split("_")[-1] in ("m", "s", "w")


def unit_problems(table: str, columns, numeric) -> list[str]:
    """Numeric columns of a written table whose unit is nowhere: not in the name, not unitless, no row unit.

    Parameters
    ----------
    table : str
        Table name (``build/tables/<table>.csv``).
    columns : sequence of str
        Its columns.
    numeric : sequence of str
        The columns whose every non-empty cell is a number.
    """
    row_unit = any(c in ROW_UNIT_COLUMNS for c in columns)
    out = []
    for column in numeric:
        info = describe(table, column)
        if _carries_unit(column) or (info is not None and info.unit in UNITLESS):
            continue
        if row_unit:
            continue
        out.append(f"{table}.{column} ({info.unit if info else 'not described'})")
    return out


def describe(table: str, column: str) -> Column | None:
    """The description of ``column`` of ``table`` (the table's own entry first), or None."""
    entry = TABLES.get(table)
    if entry is not None and column in entry.columns:
        return entry.columns[column]
    return COLUMNS.get(column)


def missing(table: str, columns) -> list[str]:
    """What the dictionary lacks for a written table: the table itself, or the columns it does not describe."""
    if table not in TABLES:
        return [f"table {table}"]
    return [f"column {table}.{c}" for c in columns if describe(table, c) is None]
