"""The audit of Yi et al. 2013's published tables against the data, and the recovery of its reads.

`run_audit` gathers the findings of every concern module: `.units` (speed and step-frequency
units), `.walking` (Table 1 against Schwartz 2008), `.physical` (physical sense and valid
domains), `.coefficients` (printed coefficients beside the refit), `.running` (Table 2 against
Hamner 2013) and `.recovery_findings` (what the reads recovered by `.recovery` show);
`.claims` (the text's claims against the measured curves); `.errata` checks the errata the JSON
records against them; `.causes` groups the findings by cause (`AuditResult.causes`).
"""

from .causes import CAUSES, Cause, group_by_cause
from .claims import hip_reversals_table
from .coefficients import coefficient_tables
from .errata import ERRATA, errata_not_found, errors_missing_from_errata
from .findings import SEVERITIES, SEVERITY_SCALE, AuditResult, Finding, audit_json, run_audit, summary_text
from .physical import physical_tables
from .recovery import recover_all, step_frequency_from_strides, write_recovered_reads
from .running import compare_with_published, contradiction_summary
from .units import step_product_table, units_table
from .walking import walking_angle_table, walking_measured_extrema, walking_timing_at, walking_timing_table

__all__ = [
    "SEVERITIES", "SEVERITY_SCALE", "Finding", "AuditResult", "run_audit", "audit_json", "summary_text",
    "CAUSES", "Cause", "group_by_cause", "hip_reversals_table",
    "units_table", "step_product_table", "walking_measured_extrema", "walking_timing_table", "walking_timing_at",
    "walking_angle_table", "physical_tables", "coefficient_tables", "compare_with_published",
    "contradiction_summary", "recover_all", "step_frequency_from_strides", "write_recovered_reads",
    "ERRATA", "errata_not_found", "errors_missing_from_errata",
]
