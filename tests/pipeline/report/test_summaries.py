"""The summaries the walking notebooks show: on hand-made tables, then on the real ones."""

from __future__ import annotations

import pandas as pd
import pytest

from gaitdata.pipeline.models import published
from gaitdata.pipeline.report import summaries, tables
from gaitdata.pipeline.sources import anthropometry, schwartz2008

#: The knee stance % rows as labelled miss the measured timing by more than this (% cycle) ...
SWAP_AS_LABELLED_MIN_PCT = 20
#: ... and with the labels swapped they match to within this (% cycle).
SWAP_SWAPPED_MAX_PCT = 5


def test_refit_band_agreement_counts_only_speeds_inside_the_domain():
    table = pd.DataFrame({
        "parameter": ["a", "a", "a", "b", "b"],
        "speed_mps": [1.0, 1.5, 2.5, 1.0, 1.5],
        "in_refit_domain": [True, True, False, True, True],
        "published_in_refit_ci": [True, False, False, True, True],
        "published_minus_refit": [0.01, -0.03, 0.5, 0.002, -0.001],
    })
    out = summaries.refit_band_agreement(table)
    assert out.loc["a"].to_dict() == {"speeds_in_refit_domain": 2, "published_in_refit_ci": 1,
                                      "max_abs_published_minus_refit": pytest.approx(0.03)}
    assert out.loc["b", "max_abs_published_minus_refit"] == pytest.approx(0.002)


def test_refit_band_agreement_on_the_steps_table():
    """The counts are the table's: speeds inside the JSON refit's domain, and of those inside its 95 % band."""
    table = tables.steps_published_vs_refit()
    out = summaries.refit_band_agreement(table)
    length = out.loc["step_length_m"]
    rows = table[(table["parameter"] == "step_length_m") & table["in_refit_domain"]]
    assert length["speeds_in_refit_domain"] == len(rows) > 0
    assert length["published_in_refit_ci"] == int(rows["published_in_refit_ci"].sum())


def test_slope_verdicts_say_inside_or_outside_and_name_every_data_set():
    table = pd.DataFrame({
        "dataset": ["near", "far", "curve"], "units": ["m/s", "m/s", "m/s"], "n": [5, 6, 181],
        "slope": [1.05, 0.98, 1.02], "slope_ci_low": [1.0, 0.95, float("nan")],
        "slope_ci_high": [1.1, 1.01, float("nan")], "intercept": [0.0, 0.02, 0.01],
        "is_data": [True, True, False], "published_slope_in_ci": [True, False, None],
        "max_abs_residual": [0.01, 0.02, 0.004],
    })
    lines = summaries.slope_verdicts(table)
    assert lines[0] == f"The paper reports slope {tables.PUBLISHED_SLOPE}."
    assert "1.06 is inside" in lines[1] and "[1.000, 1.100]" in lines[1]
    assert "1.06 is outside" in lines[2]
    assert "no CI" in lines[3] and "0.004 m/s" in lines[3]


def _timing_table(published_flexion, measured_flexion, published_extension, measured_extension):
    rows = []
    for group, values in enumerate(zip(published_flexion, measured_flexion, published_extension,
                                       measured_extension)):
        pf, mf, pe, me = values
        for quantity, pub, meas in (("knee_stance_flexion_pct", pf, mf), ("knee_stance_extension_pct", pe, me)):
            rows.append({"quantity": quantity, "unit": "%cycle", "group": f"g{group}", "published": pub,
                         "measured": meas, "published_minus_measured": pub - meas})
    rows.append({"quantity": "hip_range_deg", "unit": "deg", "group": "g0", "published": 40.0, "measured": 0.0,
                 "published_minus_measured": 40.0})
    return pd.DataFrame(rows)


def test_stance_label_check_by_hand():
    table = _timing_table([40, 42], [10, 12], [12, 14], [38, 40])
    check = summaries.stance_label_check(table)
    assert check["knee_stance_flexion_pct as labelled"] == pytest.approx(30.0)
    assert check["knee_stance_flexion_pct vs measured stance EXTENSION"] == pytest.approx(2.0)
    assert check["knee_stance_extension_pct as labelled"] == pytest.approx(26.0)
    assert check["knee_stance_extension_pct vs measured stance FLEXION"] == pytest.approx(2.0)


def test_timing_differences_use_only_the_timing_rows():
    table = _timing_table([40, 42], [10, 12], [12, 14], [38, 40])
    out = summaries.timing_differences(table)
    assert set(out.index) == {"knee_stance_flexion_pct", "knee_stance_extension_pct"}
    assert out.loc["knee_stance_extension_pct", "mean_difference"] == pytest.approx(-26.0)
    assert out.loc["knee_stance_extension_pct", "mean_abs_difference"] == pytest.approx(26.0)


def test_knee_stance_rows_match_only_with_labels_swapped():
    """Table 1's knee stance % rows against the Schwartz 2008 timing: the finding behind the erratum."""
    check = summaries.stance_label_check(tables.joint_rows_table())
    assert check["knee_stance_flexion_pct as labelled"] > SWAP_AS_LABELLED_MIN_PCT
    assert check["knee_stance_extension_pct as labelled"] > SWAP_AS_LABELLED_MIN_PCT
    assert check["knee_stance_flexion_pct vs measured stance EXTENSION"] < SWAP_SWAPPED_MAX_PCT
    assert check["knee_stance_extension_pct vs measured stance FLEXION"] < SWAP_SWAPPED_MAX_PCT


def test_extrema_table_stacks_both_hip_curves():
    hip, thigh = tables.schwartz_extrema("hip"), tables.schwartz_extrema("thigh")
    out = summaries.extrema_table(hip, thigh)
    assert len(out) == 10  # 5 groups x (hip flexion curve, thigh-to-vertical curve)
    assert list(out["hip_curve"].unique()) == ["hip flexion (measured)", "thigh to vertical (derived)"]
    # The knee is the same measured curve under both hip curves.
    pd.testing.assert_series_equal(out["knee_swing_flexion_deg"].iloc[:5].reset_index(drop=True),
                                   out["knee_swing_flexion_deg"].iloc[5:].reset_index(drop=True))


def test_leg_segment_lengths_add_up_to_the_hip_to_ankle_height():
    height = published.REFERENCE_HEIGHT_M
    lengths = summaries.leg_segment_lengths_m(height)
    ratios = anthropometry.segment_length_ratios().set_index("segment")["ratio_to_height"]
    assert lengths["thigh_length_m"] + lengths["shank_length_m"] == pytest.approx(
        (ratios["hip_height"] - ratios["ankle_height"]) * height, rel=1e-12)
    # Thigh and shank are each about a quarter of body height (Winter 2009, Figure 4.1).
    for value in lengths.values():
        assert 0.2 * height < value < 0.3 * height
    assert summaries.leg_segment_lengths_m(2 * height)["thigh_length_m"] == pytest.approx(
        2 * lengths["thigh_length_m"])


def test_cycle_events_table_is_ordered_slowest_first():
    events = summaries.cycle_events_table()
    assert list(events.index) == list(schwartz2008.SPEED_GROUPS)
    assert ((events >= 0) & (events <= 100)).all().all()
    # Faster walking: earlier foot off (a shorter stance).
    assert events["foot_off"].is_monotonic_decreasing
