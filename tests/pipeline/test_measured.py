"""The measured extrema tables: one per data set, the same numbers for the refit, the audit and the report."""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
import pytest

from gaitdata.parameters import EXTREMA_PARAMETERS, RANGES
from gaitdata.pipeline import measured
from gaitdata.pipeline.models.reference import adult_reference_leg_length_m
from gaitdata.pipeline.sources import anthropometry, schwartz2008
from gaitdata.scaling import G_MPS2

#: The adult rule of the one landmark (trochanteric height / stature of Snyder 1977's oldest group).
RATIO = anthropometry.leg_length_to_height_ratio().ratio
LEG_M = 1.69 * RATIO


@pytest.fixture(scope="module")
def walk():
    return measured.walking_extrema(leg_length_m=LEG_M)


@pytest.fixture(scope="module")
def run():
    return measured.running_extrema()


def test_walking_table_has_the_five_groups_and_every_extremum(walk):
    assert list(walk["speed_group"]) == list(schwartz2008.SPEED_GROUPS)
    assert set(EXTREMA_PARAMETERS) <= set(walk.columns)
    assert np.all(np.diff(walk["speed_hat"]) > 0)
    assert walk["speed_mps_scaled"].to_numpy() == pytest.approx(walk["speed_hat"] * math.sqrt(G_MPS2 * LEG_M))
    assert walk.attrs["leg_length_m"] == LEG_M


def test_walking_events_keep_their_cyclic_order(walk):
    """Per group: knee stance flexion < stance extension < swing flexion < swing extension; hip extension < flexion."""
    knee = walk[[f"{n}_pct" for n in ("knee_stance_flexion", "knee_stance_extension",
                                      "knee_swing_flexion", "knee_swing_extension")]].to_numpy()
    assert np.all(np.diff(knee, axis=1) > 0)
    assert np.all(walk["hip_extension_pct"] < walk["hip_flexion_pct"])
    assert np.all(walk["hipjoint_extension_pct"] < walk["hipjoint_flexion_pct"])
    # measured: the stance flexion peak early in stance (10-15 %), the stance extension at 30-45 %
    assert walk["knee_stance_flexion_pct"].between(10, 15).all()
    assert walk["knee_stance_extension_pct"].between(30, 45).all()


def test_ranges_follow_their_one_definition(walk):
    """Thigh and knee ranges are peak - trough of `parameters.RANGES`; hip_range_deg is the hip JOINT's."""
    for name, parts in RANGES.items():
        assert walk[name].to_numpy() == pytest.approx((walk[parts.peak] - walk[parts.trough]).to_numpy(), abs=1e-12)
    joint = walk["hipjoint_flexion_deg"] - walk["hipjoint_extension_deg"]
    assert walk["hip_range_deg"].to_numpy() == pytest.approx(joint.to_numpy(), abs=1e-12)


def test_hip_range_is_the_range_of_the_measured_hip_joint_curve(walk):
    """Independently of the extrema code: max - min of each group's hip flexion samples.

    The parabolic refinement moves each extremum from its sample by at most a quarter of the
    difference of its two neighbours (|offset| <= 1/2), so the refined range exceeds the sampled
    one by at most that much at either end. The thigh-to-vertical range is a different quantity.
    """
    curves = schwartz2008.joint_curves(("hip",))
    for row in walk.itertuples(index=False):
        y = curves[curves["speed_group"] == row.speed_group].sort_values("cycle_pct")["mean_deg"].to_numpy()[:-1]
        hi, lo = int(np.argmax(y)), int(np.argmin(y))
        bound = sum(0.25 * abs(y[(i - 1) % y.size] - y[(i + 1) % y.size]) for i in (hi, lo))
        sampled = y[hi] - y[lo]
        assert sampled <= row.hip_range_deg + 1e-9 <= sampled + bound + 2e-9, row.speed_group


def test_running_table_has_five_runners_at_four_speeds_each_with_his_leg(run):
    """The original IK's five runners; L = the adult rule x each runner's measured height."""
    assert len(run) == 20
    assert sorted(set(run["subject"])) == ["01", "02", "04", "08", "10"]
    assert sorted(set(run["speed_mps"])) == [2.0, 3.0, 4.0, 5.0]
    leg = RATIO * run["height_m"].to_numpy()
    assert run["leg_length_m"].to_numpy() == pytest.approx(leg)
    assert run["speed_hat"].to_numpy() == pytest.approx(run["speed_mps"] / np.sqrt(G_MPS2 * leg))
    assert run["step_length_hat"].to_numpy() == pytest.approx(run["step_length_m"] / leg)
    assert run["step_frequency_hat"].to_numpy() == pytest.approx(
        run["step_frequency_steps_per_s"] * np.sqrt(leg / G_MPS2))
    # one step per half stride: speed = step length x step frequency
    assert (run["step_length_m"] * run["step_frequency_steps_per_s"]).to_numpy() == pytest.approx(
        run["speed_mps"].to_numpy(), rel=1e-3)
    one_leg = measured.running_extrema(leg_length_m=LEG_M)
    assert one_leg["speed_hat"].to_numpy() == pytest.approx(one_leg["speed_mps"] / math.sqrt(G_MPS2 * LEG_M))


def test_schreiber_subjects_carry_their_own_leg_and_the_arm():
    table = measured.subject_extrema("schreiber2019")
    assert len(table) == 18 and table["subject"].nunique() == 9
    # the landmark's rule from the height; the measured leg (another, lower landmark) is kept beside it
    assert table["leg_length_m"].to_numpy() == pytest.approx(RATIO * table["height_m"].to_numpy())
    assert (table["measured_leg_length_m"] < table["leg_length_m"]).all()
    assert (table["shoulder_flexion_deg"] > table["shoulder_extension_deg"]).all()
    assert (table["shoulder_flexion_pct"] > table["shoulder_extension_pct"]).all()  # unwrapped after it


def test_mean_curve_and_mean_of_subject_extrema_differ_a_little():
    diff = measured.mean_curve_versus_subject_extrema()
    angles = diff[diff["parameter"].str.endswith("_deg")]
    assert angles["difference"].abs().max() < 1.5
    # the mean curve's peaks are lower and its troughs higher than the subjects' (averaging smooths)
    flexion = angles[angles["parameter"].isin(["hip_flexion_deg", "knee_swing_flexion_deg"])]
    assert (flexion["difference"] < 0).all()


def test_running_events_keep_their_cyclic_order(run):
    """Unwrapped timings: swing extension after swing flexion, hip flexion after hip extension (may pass 100)."""
    for row in run.itertuples(index=False):
        assert row.knee_stance_flexion_pct < row.knee_stance_extension_pct < row.knee_swing_flexion_pct \
            < row.knee_swing_extension_pct <= row.knee_swing_flexion_pct + 100
        assert row.hip_extension_pct < row.hip_flexion_pct <= row.hip_extension_pct + 100
        assert row.knee_swing_flexion_deg > row.knee_stance_flexion_deg > row.knee_stance_extension_deg
        assert row.hip_flexion_deg > 0 > row.hip_extension_deg


def test_refit_audit_and_report_read_the_same_walking_table(walk):
    """One table: the refit's JSON extrema, the audit's table and the report's view hold its numbers."""
    from gaitdata.pipeline.audit import walking_measured_extrema
    from gaitdata.pipeline.fitting import fit_by_cross_validation
    from gaitdata.pipeline.models import walking
    from gaitdata.pipeline.report import tables

    leg = adult_reference_leg_length_m()["leg_length_m"]
    assert leg == pytest.approx(LEG_M)
    audit = walking_measured_extrema(leg_length_m=leg)
    pd.testing.assert_frame_equal(audit[walk.columns], walk)
    thigh = tables.schwartz_extrema("thigh")
    for name in (*EXTREMA_PARAMETERS, "hip_range_deg", "knee_stance_range_deg", "knee_swing_range_deg"):
        assert thigh[name].to_numpy() == pytest.approx(walk[name].to_numpy(), abs=0), name
    hip = tables.schwartz_extrema("hip")
    assert hip["hip_flexion_deg"].to_numpy() == pytest.approx(walk["hipjoint_flexion_deg"].to_numpy(), abs=0)
    fits = walking.fit_walking_extrema()
    for name in EXTREMA_PARAMETERS:
        again = fit_by_cross_validation(walk["speed_hat"], walk[name], walk["speed_group"],
                                        degrees=walking.CHILD_DEGREES).fit
        np.testing.assert_array_equal(fits[name].coefficients, again.coefficients)


def test_fit_column():
    assert measured.fit_column("step_length_m") == "step_length_hat"
    assert measured.fit_column("step_frequency_steps_per_s") == "step_frequency_hat"
    assert measured.fit_column("knee_swing_flexion_deg") == "knee_swing_flexion_deg"
