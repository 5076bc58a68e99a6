"""The audit's findings grouped by cause: one finding per cause, its consequences listed under it.

One erratum of the paper shows up in several checks: the knee stance labels swapped in both tables
make the printed timings miss the data, the events leave their cyclic order in both tables and
Table 2 misses the running data, eight findings of one cause. `CAUSES` names each cause the audit
knows, what it is and which findings are its consequences (by id, or id prefix ending in ``*``);
every other finding is a cause of its own. `group_by_cause` makes the `Cause` records that
`gaitdata audit` prints first and counts: a cause is as severe as its most severe consequence
(`gaitdata.pipeline.audit.findings.SEVERITY_SCALE`), so that the counts say how many things are
wrong, not how many checks noticed them.
"""

from __future__ import annotations

import fnmatch
from dataclasses import dataclass, field

__all__ = ["CAUSES", "Cause", "group_by_cause"]

#: cause id -> (what the cause is, consequence finding ids or patterns). Order: as printed.
CAUSES: dict[str, tuple[str, tuple[str, ...]]] = {
    "cause.table1.speed_unit": (
        "Table 1 prints the speed X in cm/s; 8 of its 11 equations need m/s",
        ("units.table1.speed_unit",)),
    "cause.table1.step_frequency_unit": (
        "Table 1 labels step frequency 'm/s'; it is steps/s",
        ("units.table1.step_frequency_unit",)),
    "cause.knee_stance_label_swap": (
        "the knee stance % cycle labels 'Flexion' and 'Extension' are swapped, in Table 1 and in Table 2 (which "
        "copies it)",
        ("labels.table1.knee_stance_swap", "labels.table2.knee_stance_swap", "timing.table1.knee_stance_flexion_pct",
         "timing.table1.knee_stance_extension_pct", "physical.table*.timing_order_stance_flexion_stance_extension",
         "running.table2.knee_stance_flexion_pct", "running.table2.knee_stance_extension_pct",
         "running.table2.knee_stance_*_pct.beyond_data")),
    "cause.table2.cycle_pct_copied": (
        "Table 2's % cycle column is Table 1's: one fit through the walk, run and sprint reads of [18] serves both",
        ("labels.table2.cycle_pct_copied", "running.table2.*_pct", "physical.table2.*_pct.*",
         "domains.table1.cycle_pct_reads")),
    "cause.table2.running_angles_from_three_reads": (
        "Table 2's angle equations rest on three reads of [18], at 1.2 m/s (walking), 3.2 and 3.9 m/s",
        ("running.table2.hip_flexion_deg", "running.table2.knee_*_deg", "running.table2.knee_*_deg.beyond_data",
         "physical.table2.*_deg.*", "physical.table2.order_*", "recovery.table2.hip_flexion_deg.walking_point")),
    "cause.table2.running_steps": (
        "Table 2's step length and frequency equations",
        ("running.table2.step_length_m", "running.table2.step_frequency_steps_per_s",
         "physical.table2.step_frequency_steps_per_s.*", "physical.table2.product_not_speed",
         "recovery.table2.step_frequency_steps_per_s")),
    "cause.table1.step_frequency_quadratic": (
        "Table 1's step frequency is a quadratic that peaks at the top of its data",
        ("physical.table1.step_frequency_steps_per_s.*", "physical.table1.product_not_speed")),
    "cause.table1.ranges_from_oberg1994": (
        "Table 1's three ranges are Öberg 1994's regressions (hip JOINT range; knee ranges)",
        ("angles.table1.*",)),
}


@dataclass(frozen=True)
class Cause:
    """One cause and the findings it explains.

    ``severity`` is the most severe of its consequences' (graded by
    `gaitdata.pipeline.audit.findings.SEVERITY_SCALE`); ``consequences`` are finding ids in the
    audit's order; ``summary`` says what the cause is.
    """

    id: str
    severity: str
    summary: str
    consequences: tuple = field(default_factory=tuple)


def _cause_of(finding_id: str) -> str:
    """The cause a finding id belongs to (its own id if no cause of `CAUSES` claims it)."""
    for cause, (_, patterns) in CAUSES.items():
        if any(fnmatch.fnmatchcase(finding_id, pattern) for pattern in patterns):
            return cause
    return finding_id


def group_by_cause(findings, severities=("error", "warning", "info")) -> list[Cause]:
    """The findings as causes (`Cause`), in the order of `CAUSES` and then of the findings."""
    rank = {s: i for i, s in enumerate(severities)}
    grouped: dict[str, list] = {}
    for finding in findings:
        grouped.setdefault(_cause_of(finding.id), []).append(finding)
    order = [c for c in CAUSES if c in grouped] + [c for c in grouped if c not in CAUSES]
    out = []
    for cause in order:
        members = grouped[cause]
        severity = min((f.severity for f in members), key=rank.__getitem__)
        summary = CAUSES[cause][0] if cause in CAUSES else members[0].finding
        out.append(Cause(cause, severity, summary, tuple(f.id for f in members)))
    return out
