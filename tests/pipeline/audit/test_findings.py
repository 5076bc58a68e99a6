"""The audit finds, with computed evidence, the unit and label problems of Tables 1 and 2."""

from __future__ import annotations

import contextlib
import io
import json
import math

import numpy as np
import pytest

from gaitdata.errors import GaitDataError
from gaitdata.pipeline.audit import findings as audit
from gaitdata.pipeline.sources import yi2013


@pytest.fixture(scope="module")
def result():
    return audit.run_audit()


def _eq(table, parameter, column=None):
    eqs = yi2013.equations()
    sel = (eqs["table"] == table) & (eqs["parameter"] == parameter)
    if column:
        sel &= eqs["column"] == column
    (row,) = eqs[sel].itertuples(index=False)
    return row


def test_finding_ids_unique_and_severities_valid(result):
    ids = result.ids()
    assert len(ids) == len(set(ids))
    assert {f.severity for f in result.findings} <= set(audit.SEVERITIES)
    with pytest.raises(GaitDataError):
        audit.Finding("x", "fatal", "s", "f", "e", "src")


def test_table1_speed_unit_recomputed(result):
    units = result.units
    t1 = units[units["table"] == 1].set_index("parameter")
    needs_cm = set(t1.index[t1["x_unit_needed_computed"] == "cm/s"])
    assert needs_cm == {"hip_range_deg", "knee_stance_range_deg", "knee_swing_range_deg"}
    assert (t1.drop(index=list(needs_cm))["x_unit_needed_computed"] == "m/s").all()
    assert (units[units["table"] == 2]["x_unit_needed_computed"] == "m/s").all()
    # the evidence: step length at X = 120 would be 124 m; at X = 1.2 a normal step
    assert t1.loc["step_length_m", "value_if_x_cmps"] > 100
    assert 0.5 < t1.loc["step_length_m", "value_if_x_mps"] < 0.7
    assert units["agrees_with_units_needed_csv"].all()
    assert result.finding("units.table1.speed_unit").severity == "error"


def test_step_frequency_unit_is_steps_per_second(result):
    product = result.step_product
    t1 = product[product["table"] == 1]
    # step length x frequency = speed: steps/s (strides/s would give 0.5, a speed 'm/s' would equal v)
    assert t1["product_over_speed"].between(0.9, 1.05).all()
    assert (t1["frequency_over_speed"] > 1.05).all()
    finding = result.finding("units.table1.step_frequency_unit")
    assert finding.severity == "error" and "steps/s" in finding.finding


def test_knee_stance_labels_swapped_in_table1(result):
    at = result.walking_timing_1_2.set_index("parameter")
    flex, ext = at.loc["knee_stance_flexion_pct"], at.loc["knee_stance_extension_pct"]
    assert flex["published_pct"] == pytest.approx(40.0, abs=0.05)
    assert ext["published_pct"] == pytest.approx(11.0, abs=0.05)
    assert 10 < flex["measured_pct"] < 16     # measured stance flexion peak ~12.5 %
    assert 35 < ext["measured_pct"] < 45      # measured stance extension ~40 %
    assert abs(flex["published_pct"] - ext["measured_pct"]) < 3
    assert abs(ext["published_pct"] - flex["measured_pct"]) < 3
    assert result.finding("labels.table1.knee_stance_swap").severity == "error"
    # every speed group tells the same story
    timing = result.walking_timing
    stance = timing[timing["parameter"] == "knee_stance_flexion_pct"]
    assert (stance["nearest_measured_event"] == "knee_stance_extension_pct").all()


def test_knee_stance_labels_swapped_in_running(result):
    assert result.finding("labels.table2.knee_stance_swap").severity == "error"


def test_consistent_timings_are_not_flagged(result):
    for name in ("knee_swing_flexion_pct", "knee_swing_extension_pct", "hip_extension_pct"):
        assert result.finding(f"timing.table1.{name}").severity == "info"


def test_cadence_falls_with_speed_from_the_vertex(result):
    c = _eq(1, "step_frequency_steps_per_s").coefficients
    vertex = -c[1] / (2 * c[2])                     # 2.35 m/s
    phys = result.physical
    row = phys[(phys["table"] == 1) & (phys["parameter"] == "step_frequency_steps_per_s")
               & (phys["check"] == "falls_with_speed")].iloc[0]
    assert row["first_mps"] == pytest.approx(vertex, abs=0.011)
    assert row["inside_mannequin_range"]
    # graded by size (issue 17 item 8): inside the data (to 2.4 m/s) it falls from the vertex by a hair
    fall = 1.0 - np.polynomial.polynomial.polyval(2.4, c) / np.polynomial.polynomial.polyval(vertex, c)
    assert row["fall_relative"] == pytest.approx(fall, rel=0.05) and fall < 0.001
    finding = result.finding("physical.table1.step_frequency_steps_per_s.falls_with_speed")
    assert finding.severity == "warning" and "immaterial" in finding.evidence


def test_table2_stance_extension_overtakes_stance_flexion(result):
    f = np.asarray(_eq(2, "knee_stance_flexion_deg").coefficients)
    e = np.asarray(_eq(2, "knee_stance_extension_deg").coefficients)
    roots = np.sort(np.polynomial.polynomial.polyroots(f - e).real)   # about 0.61 and 4.07 m/s
    phys = result.physical
    row = phys[(phys["table"] == 2) & (phys["check"] == "order_stance_flexion_vs_stance_extension")].iloc[0]
    assert row["last_mps"] == pytest.approx(9.0)
    last_interval = row["intervals_mps"].removesuffix(" m/s").split(", ")[-1]
    assert float(last_interval.split("-")[0]) == pytest.approx(roots[1], abs=0.011)
    assert "physical.table2.order_stance_flexion_vs_stance_extension" in result.ids()


def test_valid_domains_follow_from_the_checks(result):
    d = result.domains.set_index(["table", "column", "parameter"])
    c = _eq(2, "hip_flexion_deg").coefficients      # thigh beyond horizontal (90 deg)
    a, b, k = c[2], c[1], c[0] - 90
    crossing = (-b + math.sqrt(b * b - 4 * a * k)) / (2 * a)
    assert d.loc[(2, "equation", "hip_flexion_deg"), "valid_hi_mps"] == pytest.approx(crossing, abs=0.011)
    assert d.loc[(1, "equation", "step_frequency_steps_per_s"), "valid_hi_mps"] == pytest.approx(2.34, abs=0.011)
    assert d.loc[(1, "equation", "hip_range_deg"), "valid_hi_mps"] == pytest.approx(2.4)


def test_running_table2_contradictions(result):
    assert result.finding("running.table2.hip_flexion_deg").severity == "error"
    run = result.running
    hf = run[(run["parameter"] == "hip_flexion_deg") & np.isclose(run["speed_mps"], 3.2)].iloc[0]
    assert hf["published"] == pytest.approx(77.56, abs=0.01)
    assert 30 < hf["measured_mean"] < 45
    he = run[(run["parameter"] == "hip_extension_deg") & np.isclose(run["speed_mps"], 3.2)].set_index("reading")
    assert he.loc["signed", "published"] > 0 > he.loc["signed", "measured_mean"]
    assert he.loc["magnitude", "measured_mean"] > he.loc["magnitude", "published"]
    # the signed reading is contradicted; the magnitude reading misses every runner but not by the tolerance
    # at most speeds (five runners), so the combined finding is a warning
    assert result.finding("running.table2.hip_extension_deg").severity == "warning"
    assert result.finding("running.table2.hip_extension_pct").severity == "info"


def test_running_values_outside_both_subjects_everywhere_are_warnings(result):
    """Outside all runners at every check speed is a warning even within the tolerance."""
    run = result.running
    for name in ("step_length_m", "step_frequency_steps_per_s", "knee_swing_flexion_pct"):
        rows = run[run["parameter"] == name]
        assert rows["outside_range"].all(), name
        assert rows["outside"].sum() * 2 < len(rows), name  # within tolerance at most speeds
        finding = result.finding(f"running.table2.{name}")
        assert finding.severity == "warning", name
        assert "outside all measured subjects at every check speed inside its data" in finding.finding
    step = run[(run["parameter"] == "step_length_m") & np.isclose(run["speed_mps"], 3.2)].iloc[0]
    assert step["published"] < step["measured_min"] < step["measured_max"] < step["measured_mean"] + 0.05
    assert step["published"] == pytest.approx(1.03, abs=0.01)


def test_coefficients_side_by_side(result):
    coef = result.coefficients
    eqs = yi2013.equations()
    assert len(coef) == int((eqs["degree"] + 1).sum())
    kh = coef[(coef["table"] == 1) & (coef["parameter"] == "hip_range_deg")].set_index("power")
    assert kh.loc[1, "published_coefficient_mps"] == pytest.approx(16.0)   # 0.16 per cm/s
    assert "recovery" in result.tables                 # run_audit() recovers the reads by default
    recovered = coef[coef["recovery_status"] == "recovered-unique"]
    assert recovered[["table", "column", "parameter"]].drop_duplicates().shape[0] == 19
    assert recovered["recovered_refit_reproduces_print"].all()
    run = coef[(coef["table"] == 2) & (coef["parameter"] == "hip_flexion_deg")]
    assert (run["refit_variable"] == "dimensionless_speed").all()


def test_audit_json_and_cli():
    payload = audit.audit_json(include_recovery=False, tables=False)
    text = json.dumps(payload, allow_nan=False)
    assert "units.table1.speed_unit" in text
    assert payload["counts"]["error"] >= 5
    from gaitdata.cli import main

    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        code = main(["audit", "--json", "--findings-only", "--no-recovery"])
    assert code == 0
    ids = {f["id"] for f in json.loads(out.getvalue())["findings"]}
    assert "labels.table1.knee_stance_swap" in ids
    out = io.StringIO()
    with contextlib.redirect_stdout(out):
        assert main(["audit", "--no-recovery"]) == 0
    assert "[ERROR] cause.table1.step_frequency_unit" in out.getvalue()
    assert "  - [error] units.table1.step_frequency_unit" in out.getvalue()
    assert "severity scale:" in out.getvalue()


def test_errata_in_the_json_are_audit_findings(result):
    """Every erratum id on a published equation is an error or warning the audit makes."""
    from gaitdata.pipeline.audit import errata

    assert errata.errata_not_found(result.findings) == []
    # the check can fail: an erratum citing an id the audit does not make is reported
    fake = [f for f in result.findings if f.id != "units.table1.speed_unit"]
    assert (1, "step_length_m", "units.table1.speed_unit") in errata.errata_not_found(fake)


def test_every_error_on_a_published_parameter_is_an_erratum(result):
    """Completeness: an error-level audit finding naming a table's parameter is in its errata."""
    from gaitdata.pipeline.audit import errata

    assert errata.errors_missing_from_errata(result.findings) == []
    extra = audit.Finding("physical.table1.step_length_m.made_up", "error", "Table 1 / step_length_m", "f", "e", "s")
    assert errata.errors_missing_from_errata([*result.findings, extra]) == [(1, "step_length_m", extra.id)]


def test_table1_hip_range_is_compared_with_the_hip_joint_range(result):
    """Table 1's hip_range_deg (hip JOINT, thigh to pelvis) is set beside the hip-joint range, not the thigh's.

    The old audit derived it from the refit's thigh-to-vertical extrema (hip_flexion_deg -
    hip_extension_deg: 40.75 deg at 1.2 m/s, 0.75 deg below the measured hip-joint range there).
    Reference here: the Schwartz 2008 hip-joint range of the audit's own walking table,
    interpolated linearly between the two groups around 1.2 m/s (equal dimensionless speed).
    The compared value is a curve fitted through the five groups (residuals <= 0.22 deg), which
    departs from the straight line between two neighbouring groups by well under 0.4 deg.
    """
    values = result.values
    row = values[(values["table"] == 1) & (values["parameter"] == "hip_range_deg")
                 & np.isclose(values["speed_mps"], 1.2)].iloc[0]
    assert "hip-joint" in row["refit_source"] and "hip_flexion_deg - hip_extension_deg" not in row["refit_source"]
    walk = result.walking_extrema
    leg = walk.attrs["leg_length_m"]
    hip_joint = walk["hipjoint_flexion_deg"] - walk["hipjoint_extension_deg"]
    reference = np.interp(1.2 / math.sqrt(9.80665 * leg), walk["speed_hat"], hip_joint)
    assert row["refit"] == pytest.approx(reference, abs=0.4)
    assert row["published"] == pytest.approx(47.0)
    # the audit's range table uses the same definition
    angles = result.walking_angles
    hip = angles[angles["parameter"] == "hip_range_deg"]
    assert hip["measured_deg"].to_numpy() == pytest.approx(hip_joint.to_numpy())
    # the knee rows stay derived from the refit extrema by gaitdata.parameters.RANGES
    knee = values[(values["table"] == 1) & (values["parameter"] == "knee_stance_range_deg")].iloc[0]
    assert knee["refit_source"].endswith("derived: knee_stance_flexion_deg - knee_swing_extension_deg")


def test_table2_thigh_flexion_walking_point_is_the_table1_hip_range():
    """The recovered 1.2 m/s read of Table 2's thigh flexion equals Table 1's hip range there."""
    finding = audit.run_audit().finding("recovery.table2.hip_flexion_deg.walking_point")
    assert finding.severity == "warning"
    assert "47 deg" in finding.evidence and "hip_range_deg at 1.2 m/s 47.0 deg" in finding.evidence


def test_recovery_findings_follow_the_per_unit_recovery(result):
    """Table 2 step length is recovered (info); step frequency has no grid set (warning)."""
    step = result.finding("recovery.table2.step_length_m")
    assert step.severity == "info"
    assert "0.005 m" in step.finding and "strides read to 0.01 m and halved" in step.finding
    assert "0.600 m" in step.evidence and "2.485 m" in step.evidence and "4.97" in step.evidence
    assert "chance_matches 0.062" in step.evidence
    freq = result.finding("recovery.table2.step_frequency_steps_per_s")
    assert freq.severity == "warning"
    assert "0.1, 0.05, 0.01 steps/s" in freq.evidence and "1.000, 0.650, 0.605, 0.552 s" in freq.evidence
    assert "recovered-unique 19, none 1" in result.finding("recovery.summary").evidence
    domains = result.domains.set_index(["table", "column", "parameter"])
    assert domains.loc[(2, "equation", "step_length_m"), "data_domain_lo_mps"] == pytest.approx(1.2)


def test_read_speeds_of_each_equation_are_those_the_recovery_finds():
    """published.READ_SPEEDS_MPS (written into the JSON as each equation's domain) = the recovered reads."""
    from gaitdata.pipeline.audit import recovery
    from gaitdata.pipeline.models import published

    rec = recovery.recover_all()
    rec = rec[rec["speed_mps"].notna()]
    for (table, parameter), d in rec.groupby(["table", "parameter"]):
        assert published.READ_SPEEDS_MPS[(table, parameter)] == tuple(sorted(d["speed_mps"])), (table, parameter)
    # Table 2 step frequency: no set on its own grid; its strides are those of the step-length reads
    assert (published.READ_SPEEDS_MPS[(2, "step_frequency_steps_per_s")]
            == published.READ_SPEEDS_MPS[(2, "step_length_m")])


def test_every_published_equation_has_the_domain_of_its_data(coefficients_path):
    import json

    document = json.loads(coefficients_path.read_text(encoding="utf-8"))
    adult = document["models"]["yi2013"]["populations"]["adult"]
    assert adult["run"]["parameters"]["knee_stance_flexion_deg"]["domain"] == [1.2, 3.9]
    assert adult["run"]["parameters"]["hip_flexion_deg"]["domain"] == [1.2, 9.0]
    assert adult["walk"]["parameters"]["step_length_m"]["domain"] == [0.6, 2.4]
    note = adult["walk"]["parameters"]["hip_flexion_pct"]["domain_note"]
    assert "1 walking read" in note and "3 running reads" in note


def test_beyond_data_misses_are_findings_of_their_own(result):
    """The knee stance equations (reads 1.2-3.9 m/s) are judged at 3.2 m/s; 4-5 m/s misses are 'beyond_data'."""
    flexion = result.finding("running.table2.knee_stance_flexion_deg")
    assert flexion.severity == "info" and "1 check speeds inside" in flexion.finding
    beyond = result.finding("running.table2.knee_stance_flexion_deg.beyond_data")
    assert beyond.severity == "warning" and "5 m/s" in beyond.evidence
    ids = {f.id for f in result.findings}
    assert "running.table2.hip_flexion_deg.beyond_data" not in ids  # its reads reach 9 m/s


def test_table1_cycle_pct_and_knee_zero_are_flagged(result):
    reads = result.finding("domains.table1.cycle_pct_reads")
    assert reads.severity == "warning" and "reads at 1.2, 3.2, 3.9, 9 m/s" in reads.evidence
    slopes = result.table1_cycle_pct_slopes
    assert (slopes["walking_reads"] == 1).all()
    knee = result.finding("assumptions.table1.knee_zero_at_contact_and_heel_off")
    at_contact = result.knee_at_events["knee_at_contact_deg"]
    assert knee.severity == "warning" and (at_contact > 2).all()  # nobody's knee is straight at heel contact


def test_domain_findings_are_made_from_the_evidence_tables_the_audit_shows(result):
    """The two domain findings are those `domain_findings` makes from the slope and knee tables in the result."""
    from gaitdata.pipeline.audit import _shared, domains

    made = domains.domain_findings(_shared.equations(), slopes=result.table1_cycle_pct_slopes,
                                   knee=result.knee_at_events)
    assert made == [result.finding(f.id) for f in made]
    assert [f.id for f in made] == ["domains.table1.cycle_pct_reads",
                                    "assumptions.table1.knee_zero_at_contact_and_heel_off"]


def test_children_s_extrema_are_later_than_adults_but_their_foot_off_is_not(result):
    offsets = result.walking_timing_offsets.set_index("parameter")
    extrema = offsets.drop(index="foot_off_pct")
    assert (extrema["offset_pct"] > 1.0).all()  # every extremum later in the children
    foot = offsets.loc["foot_off_pct"]
    assert abs(foot["offset_pct"]) < extrema["offset_pct"].mean() - foot["offset_se_pct"]
    assert result.finding("timing.walking.children_later_than_adults").severity == "info"


def test_one_finding_per_cause_with_its_consequences(result):
    """The knee stance label swap is one cause with its eight consequences; counts are by cause (issue 17 item 8)."""
    causes = {c.id: c for c in result.causes}
    swap = causes["cause.knee_stance_label_swap"]
    assert swap.severity == "error"
    assert {"labels.table1.knee_stance_swap", "labels.table2.knee_stance_swap", "timing.table1.knee_stance_flexion_pct",
            "physical.table1.timing_order_stance_flexion_stance_extension",
            "running.table2.knee_stance_extension_pct"} <= set(swap.consequences)
    # every finding belongs to exactly one cause, and a cause is as severe as its worst consequence
    ids = [fid for c in result.causes for fid in c.consequences]
    assert sorted(ids) == sorted(result.ids())
    rank = {s: i for i, s in enumerate(audit.SEVERITIES)}
    by_id = {f.id: f for f in result.findings}
    for cause in result.causes:
        assert rank[cause.severity] == min(rank[by_id[f].severity] for f in cause.consequences)
    payload = audit.audit_json(include_recovery=False, tables=False)
    assert payload["cause_counts"]["error"] < payload["counts"]["error"]
    assert set(payload["severity_scale"]) == set(audit.SEVERITIES)


def test_hip_reversal_claim_is_checked_against_the_measured_thighs(result):
    """The text's 'the hip reverses only at heel contact and heel off' against every measured thigh curve."""
    table = result.hip_reversals
    assert set(table["dataset"]) == {"schwartz2008", "schreiber2019", "hamner2013_ik"} and len(table) == 43
    # the flexion reversal comes in late swing, not at heel contact, in almost every curve
    assert (table["flexion_before_contact_pct"].abs() > 4.0).mean() > 0.8
    finding = result.finding("claims.hip_reversal_at_heel_contact_and_heel_off")
    assert finding.severity == "warning" and "contradicted" in finding.finding
