"""Audit of Yi et al. 2013 Tables 1 and 2: published versus data, with the evidence computed here.

`run_audit()` returns structured findings (`Finding`) and the tables behind them, each from
its concern module:

(a) ``coefficients`` / ``values`` (`.coefficients`): every printed coefficient beside this
    package's refit (from the coefficient JSON) and beside the reads recovered from the printed
    coefficients (`.recovery`);
(b) ``units`` / ``step_product`` (`.units`): which equations take m/s and which cm/s,
    recomputed from the coefficients by evaluating both readings against measured values, and
    the step frequency unit from the product step length x step frequency = speed;
(c) ``walking_extrema`` / ``walking_timing`` / ``walking_timing_1_2`` / ``walking_angles``
    (`.walking`): Table 1's % cycle and range rows against the measured curves of Schwartz 2008
    at matching dimensionless speed (group speeds scaled to the adult reference leg length;
    Hof 1996), flagging timings and labels the data contradict;
(d) ``physical`` / ``domains`` (`.physical`): where each published polynomial leaves physical
    sense in 0.3-9 m/s (around the mannequin range 0.5-4.3 m/s and the published domains), and
    the speed domain each fit is valid on;
(e) ``running_extrema`` / ``running`` / ``running_summary`` (`.running`): every Table 2 angle
    and % cycle against the measured running curves of Hamner 2013 (the runners of
    `gaitdata.pipeline.models.running`, 2-5 m/s; a thin
    base);
(f) ``recovery`` (`.recovery_findings`): what the recovered reads show.

Severity: the scale `SEVERITY_SCALE` (written down there, and printed by ``gaitdata audit``).
Children's walking (Schwartz 2008) stands in for adults by dynamic similarity; that is an
assumption and each evidence text says at which speed.

By cause (`gaitdata.pipeline.audit.causes`): one erratum shows in several checks; `AuditResult.causes`
gives one record per cause with its consequences (finding ids) under it, and the counts of
``gaitdata audit`` count causes.
"""

from __future__ import annotations

import copy
import functools
import math
from dataclasses import asdict, dataclass, field

import numpy as np
import pandas as pd

from ...errors import AuditError

__all__ = ["SEVERITIES", "SEVERITY_SCALE", "Finding", "AuditResult", "run_audit", "audit_json", "summary_text"]

SEVERITIES = ("error", "warning", "info")
#: What each severity means: the scale every finding is graded by.
SEVERITY_SCALE = {
    "error": ("a published value, unit or label that changes what a mannequin driven by the tables does by more "
              "than the audit's tolerance (5 deg, 4 % cycle, 10 % of a step length or frequency) inside the "
              "equation's own data, or that makes its numbers wrong by construction (a unit, a label)"),
    "warning": ("a published value contradicted or doubtful, but immaterial (smaller than the tolerance), only "
                "beyond the equation's own data, or within the tolerance though outside every measured subject; "
                "a statement of the text that the tables do not use; a physical-sense violation outside the "
                "mannequin range"),
    "info": "a check that passed, or context a reader needs",
}


@dataclass(frozen=True)
class Finding:
    """One audit finding.

    ``id`` is stable (``units.table1.speed_unit``, ``labels.table1.knee_stance_swap``, ...; the
    JSON's errata cite them); ``subject`` names the table and parameter; ``evidence`` holds
    numbers computed by the audit; ``source`` the data the evidence uses.
    """

    id: str
    severity: str
    subject: str
    finding: str
    evidence: str
    source: str

    def __post_init__(self):
        if self.severity not in SEVERITIES:
            raise AuditError(f"finding {self.id}: severity {self.severity!r} not in {SEVERITIES}")


@dataclass
class AuditResult:
    """Findings and the tables of evidence (see the module docstring for each table).

    A table is also an attribute: ``result.units`` is ``result.tables["units"]``.
    """

    findings: list[Finding]
    tables: dict[str, pd.DataFrame] = field(default_factory=dict)
    recovery_note: str = ""

    def finding(self, finding_id: str) -> Finding:
        """The finding with this id; `KeyError` naming the ids there are."""
        for f in self.findings:
            if f.id == finding_id:
                return f
        raise KeyError(f"no finding {finding_id!r}; ids: {', '.join(f.id for f in self.findings)}")

    def ids(self) -> list[str]:
        """Every finding id, in the audit's order."""
        return [f.id for f in self.findings]

    @property
    def causes(self) -> list:
        """One `gaitdata.pipeline.audit.causes.Cause` per cause, its consequences (finding ids) under it."""
        from .causes import group_by_cause

        return group_by_cause(self.findings, SEVERITIES)

    def findings_frame(self) -> pd.DataFrame:
        """The findings as a table (one row each)."""
        return pd.DataFrame([asdict(f) for f in self.findings],
                            columns=["id", "severity", "subject", "finding", "evidence", "source"])

    def __getattr__(self, name):
        tables = self.__dict__.get("tables", {})
        if name in tables:
            return tables[name]
        raise AttributeError(name)


@functools.lru_cache(maxsize=4)
def _compute(include_recovery: bool) -> AuditResult:
    # The concern modules build Findings, so they import this module: import them here.
    from ...model import GaitModel
    from ..measured import running_extrema
    from ..models.reference import adult_leg_length_m
    from . import claims, coefficients, physical, recovery_findings, running, timing, units, walking
    from . import domains as read_domains  # `domains` is the physical check's table below
    from ._shared import equations

    leg = adult_leg_length_m()
    eqs = equations()
    model = GaitModel.load()
    recovery, note = (recovery_findings.load_recovery() if include_recovery
                      else (None, "recovery skipped (include_recovery=False)"))
    walk = walking.walking_measured_extrema(leg_length_m=leg)
    run = running_extrema()  # each runner's own leg length (the adult rule x height), as the refit
    unit_tables = units.unit_tables(eqs, walk, run, model)
    walking_tables = walking.walking_tables(eqs, walk)
    violations, domains = physical.physical_tables(eqs, recovery)
    coefficient_rows, values = coefficients.coefficient_tables(eqs, model, recovery, walk)
    running_tables = running.running_tables(run)
    # once for the findings and the evidence tables: the slopes refit the adults' walking (~1 CPU-s)
    slopes, knee = read_domains.cycle_pct_slope_table(eqs), read_domains.knee_at_events_table()
    findings = (units.unit_findings(unit_tables, eqs)
                + walking.walking_findings(walking_tables, recovery)
                + physical.physical_findings(violations, domains)
                + running.running_findings(running_tables, eqs, recovery, walk)
                + recovery_findings.recovery_findings(recovery, note)
                + recovery_findings.walking_read_findings(recovery, eqs, walk, leg)
                + read_domains.domain_findings(eqs, slopes=slopes, knee=knee)
                + timing.timing_findings(timing_offsets := timing.timing_offsets_table())
                + claims.claim_findings(hip_reversals := claims.hip_reversals_table()))
    ids = [f.id for f in findings]
    if len(ids) != len(set(ids)):  # guards the id scheme, which the JSON's errata cite
        raise AuditError(f"duplicate finding ids: {sorted({i for i in ids if ids.count(i) > 1})}")
    tables = {
        "coefficients": coefficient_rows, "values": values, **unit_tables,
        "walking_extrema": walk, **walking_tables, "physical": violations, "domains": domains,
        **running_tables, "table1_cycle_pct_slopes": slopes,
        "knee_at_events": knee, "walking_timing_offsets": timing_offsets,
        "hip_reversals": hip_reversals,
    }
    if recovery is not None:
        tables["recovery"] = recovery
    return AuditResult(findings=findings, tables=tables, recovery_note=note)


def run_audit(*, include_recovery: bool = True) -> AuditResult:
    """Run every audit check; returns findings and evidence tables (a fresh copy each call).

    Parameters
    ----------
    include_recovery : bool
        Recover the reads of [18] from the printed coefficients
        (`gaitdata.pipeline.audit.recovery.recover_all`, a few seconds); without them the
        coefficient rows show no recovery and a ``recovery.unavailable`` finding says so.

    Returns
    -------
    AuditResult
    """
    return copy.deepcopy(_compute(bool(include_recovery)))


def _json_ready(value):
    """Tables and findings as plain JSON values (NaN and NA as null)."""
    if isinstance(value, dict):
        return {str(k): _json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [_json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return [_json_ready(v) for v in value.tolist()]
    if value is None or value is pd.NA or value is pd.NaT:
        return None
    if isinstance(value, (bool, np.bool_)):
        return bool(value)
    if isinstance(value, (int, np.integer)):
        return int(value)
    if isinstance(value, (float, np.floating)):
        return float(value) if math.isfinite(value) else None
    return value


def _counts(result: AuditResult) -> dict[str, int]:
    return {s: sum(f.severity == s for f in result.findings) for s in SEVERITIES}


def _cause_counts(result: AuditResult) -> dict[str, int]:
    return {s: sum(c.severity == s for c in result.causes) for s in SEVERITIES}


def audit_json(*, include_recovery: bool = True, tables: bool = True) -> dict:
    """The audit as a JSON-ready dictionary: findings, counts, recovery note and (optionally) tables.

    Parameters
    ----------
    include_recovery : bool
        As in `run_audit`.
    tables : bool
        Include every evidence table (one list of row dictionaries each).
    """
    from ..models.reference import adult_leg_length_m

    result = run_audit(include_recovery=include_recovery)
    out = {
        "findings": [asdict(f) for f in result.findings],
        "counts": _counts(result),
        "causes": [asdict(c) for c in result.causes],
        "cause_counts": _cause_counts(result),
        "severity_scale": dict(SEVERITY_SCALE),
        "recovery_note": result.recovery_note,
        "reference_leg_length_m": adult_leg_length_m(),
    }
    if tables:
        out["tables"] = {name: frame.astype(object).where(frame.notna(), None).to_dict(orient="records")
                         for name, frame in result.tables.items()}
    return _json_ready(out)


def summary_text(result: AuditResult) -> str:
    """Readable summary: the severity scale, counts by cause, then every cause (errors first) with its consequences.

    Each consequence shows its own severity, finding and evidence under the cause it belongs to.
    """
    counts, findings = _cause_counts(result), _counts(result)
    lines = [f"gaitdata audit of Yi et al. 2013 Tables 1 and 2: {counts['error']} errors, {counts['warning']} "
             f"warnings, {counts['info']} info by cause ({len(result.findings)} findings: {findings['error']} "
             f"errors, {findings['warning']} warnings, {findings['info']} info)",
             f"recovery: {result.recovery_note}", "severity scale:"]
    lines += [f"  {name}: {text}" for name, text in SEVERITY_SCALE.items()]
    lines.append("")
    order = {s: i for i, s in enumerate(SEVERITIES)}
    by_id = {f.id: f for f in result.findings}
    for cause in sorted(result.causes, key=lambda c: order[c.severity]):
        lines.append(f"[{cause.severity.upper()}] {cause.id}: {cause.summary}")
        for fid in cause.consequences:
            f = by_id[fid]
            lines.append(f"  - [{f.severity}] {f.id}  ({f.subject})")
            lines.append(f"      {f.finding}")
            lines.append(f"      evidence: {f.evidence}")
            lines.append(f"      source: {f.source}")
    return "\n".join(lines) + "\n"
