"""Adult reference sources and the anthropometric ratio: shapes, ranges, arithmetic, integrity."""

from __future__ import annotations

import os
import shutil
import stat

import numpy as np
import pandas as pd
import pytest

from gaitdata.errors import InputValueError, RawDataIntegrityError
from gaitdata.pipeline.sources import (
    anthropometry,
    bohannon1997,
    hamner2013,
    hollman2011,
    oberg1993,
    oberg1994,
    snyder1977,
)
from gaitdata.pipeline.sources._common import read_raw_csv

CORE = [
    "sex",
    "age_group",
    "speed_mps",
    "speed_sd_mps",
    "step_length_m",
    "step_length_sd_m",
    "step_frequency_steps_per_s",
    "step_frequency_sd_steps_per_s",
    "source",
]


# --------------------------------------------------------------------------- Öberg 1993
def test_oberg1993_shape_and_columns():
    df = oberg1993.normal_speed_groups()
    assert len(df) == 12
    assert set(CORE) <= set(df.columns)
    assert "n" not in df.columns  # the transcription has no group sizes; none invented
    assert sorted(df["sex"].unique()) == ["F", "M"]
    assert df.groupby("sex").size().to_dict() == {"F": 6, "M": 6}
    assert set(df["age_group"]) == {"20-29", "30-39", "40-49", "50-59", "60-69", "70-79"}
    assert (df["source"] == "oberg1993").all()
    assert df[CORE[2:-1]].notna().all().all()


def test_oberg1993_plausible_ranges():
    df = oberg1993.normal_speed_groups()
    assert df["speed_mps"].between(0.9, 1.6).all()
    assert df["step_length_m"].between(0.45, 0.8).all()
    assert df["step_frequency_steps_per_s"].between(1.6, 2.4).all()
    assert (df["speed_sd_mps"] > 0).all() and (df["speed_sd_mps"] < df["speed_mps"]).all()
    # men take longer steps than women of the same age group
    wide = df.pivot(index="age_group", columns="sex", values="step_length_m")
    assert (wide["M"] > wide["F"]).all()


def test_oberg1993_derived_columns_are_arithmetic_of_raw():
    raw = read_raw_csv(oberg1993.RAW_FILE)
    df = oberg1993.normal_speed_groups()
    np.testing.assert_allclose(df["speed_mps"], raw["speed_mean_cm_s"] / 100)
    np.testing.assert_allclose(df["speed_sd_mps"], raw["speed_sd_cm_s"] / 100)
    np.testing.assert_allclose(df["step_length_m"], raw["step_length_mean_cm"] / 100)
    np.testing.assert_allclose(df["step_length_sd_m"], raw["step_length_sd_cm"] / 100)
    # the file's step frequency is its cadence / 60, to the printed 2 decimals
    np.testing.assert_allclose(
        df["step_frequency_steps_per_s"], df["cadence_steps_per_min"] / 60, atol=0.005
    )
    np.testing.assert_allclose(
        df["step_frequency_sd_steps_per_s"], df["cadence_sd_steps_per_min"] / 60, atol=0.005
    )
    assert set(df.attrs["derived_columns"]) == {
        "speed_mps",
        "speed_sd_mps",
        "step_length_m",
        "step_length_sd_m",
    }


def test_oberg1993_speed_is_step_length_times_step_frequency():
    """A real check of the transcribed data: v = s * f within 10 % for every group."""
    df = oberg1993.normal_speed_groups()
    product = df["step_length_m"] * df["step_frequency_steps_per_s"]
    relative = (product - df["speed_mps"]).abs() / df["speed_mps"]
    assert (relative < 0.10).all(), df.assign(relative=relative)


# --------------------------------------------------------------------------- Öberg 1994
def test_oberg1994_pooled_angles():
    df = oberg1994.pooled_angles()
    assert len(df) == 12
    assert list(df.columns) == ["variable", "sex", "side", "mean_deg", "sd_deg", "source"]
    assert set(df["variable"]) == set(oberg1994.VARIABLES)
    assert df.groupby(["variable", "sex", "side"]).size().eq(1).all()
    by_var = df.groupby("variable")["mean_deg"]
    assert by_var.min()["knee_flexion_midstance"] > 5
    assert by_var.max()["knee_flexion_midstance"] < 30
    assert by_var.min()["knee_flexion_peak_swing"] > 50
    assert by_var.max()["knee_flexion_peak_swing"] < 80
    assert df.loc[df["variable"] == "hip_flexion_extension_excursion", "mean_deg"].between(35, 60).all()
    assert ((df["sd_deg"] > 0) & (df["sd_deg"] < df["mean_deg"])).all()


# --------------------------------------------------------------------------- Hollman 2011
def test_hollman2011_shape_and_columns():
    df = hollman2011.usual_speed_groups()
    assert len(df) == 8
    assert set(CORE) <= set(df.columns)
    assert set(df["age_group"]) == {"70-74", "75-79", "80-84", "85+"}
    assert (df["source"] == "hollman2011").all()
    for column in ("step_length_m", "step_frequency_steps_per_s"):
        assert column in df.attrs["derived_columns"]
        assert "derived" in df.attrs["derived_columns"][column]


def test_hollman2011_derived_columns_are_arithmetic_of_raw():
    raw = read_raw_csv(hollman2011.RAW_FILE)
    df = hollman2011.usual_speed_groups()
    np.testing.assert_allclose(df["step_length_m"], raw["stride_length_mean_cm"] / 2 / 100)
    np.testing.assert_allclose(df["step_length_sd_m"], raw["stride_length_sd_cm"] / 2 / 100)
    np.testing.assert_allclose(df["step_frequency_steps_per_s"], raw["cadence_mean_spm"] / 60)
    np.testing.assert_allclose(df["step_frequency_sd_steps_per_s"], raw["cadence_sd_spm"] / 60)
    np.testing.assert_allclose(df["speed_mps"], raw["speed_mean_cm_s"] / 100)
    np.testing.assert_allclose(df["stride_length_m"], 2 * df["step_length_m"])


def test_hollman2011_plausible_and_consistent():
    df = hollman2011.usual_speed_groups()
    assert df["speed_mps"].between(0.8, 1.5).all()
    assert df["step_length_m"].between(0.45, 0.8).all()
    assert df["step_frequency_steps_per_s"].between(1.5, 2.2).all()
    # stance + swing make up the cycle (to the rounding of the source)
    assert ((df["stance_pct"] + df["swing_pct"]) - 100).abs().max() < 1.0
    # speed = step length x step frequency within 10 %
    relative = (df["step_length_m"] * df["step_frequency_steps_per_s"] / df["speed_mps"] - 1).abs()
    assert (relative < 0.10).all()


# --------------------------------------------------------------------------- Bohannon 1997
def test_bohannon1997_speed_groups():
    df = bohannon1997.speed_groups()
    assert len(df) == 12
    assert list(df.columns) == [
        "sex",
        "age_group",
        "comfortable_speed_mps",
        "comfortable_speed_sd_mps",
        "max_speed_mps",
        "max_speed_sd_mps",
        "source",
    ]
    raw = read_raw_csv(bohannon1997.RAW_FILE)
    np.testing.assert_allclose(df["comfortable_speed_mps"], raw["comfortable_mean_cm_s"] / 100)
    np.testing.assert_allclose(df["max_speed_sd_mps"], raw["max_sd_cm_s"] / 100)
    assert df["comfortable_speed_mps"].between(1.0, 1.7).all()
    assert df["max_speed_mps"].between(1.5, 3.0).all()
    assert (df["max_speed_mps"] > df["comfortable_speed_mps"]).all()
    assert "medium" in df.attrs["confidence"]


# --------------------------------------------------------------------------- Hamner 2013
def test_hamner2013_running_curves_shape():
    df = hamner2013.running_curves()
    assert len(df) == 2 * 4 * 51
    assert list(df.columns) == hamner2013.CURVE_COLUMNS
    assert set(df["subject"]) == {"01", "02"}  # ids kept as text, leading zero intact
    assert sorted(df["speed_mps"].unique()) == [2.0, 3.0, 4.0, 5.0]
    for _, group in df.groupby(["subject", "speed_mps"]):
        np.testing.assert_allclose(group["cycle_pct"].to_numpy(), np.arange(0, 101, 2))
    assert df["n_strides"].isin([3, 4]).all()


def test_hamner2013_curves_plausible():
    df = hamner2013.running_curves()
    assert df["thigh_to_vertical_deg"].between(-40, 90).all()
    assert df["knee_flexion_deg"].between(-10, 150).all()
    assert (df[["thigh_sd_deg", "knee_sd_deg"]] >= 0).all().all()
    peak_knee = df.groupby(["subject", "speed_mps"])["knee_flexion_deg"].max()
    assert (peak_knee > 60).all()  # running swing flexes the knee well past walking's ~60 deg
    assert df["stance_pct"].between(20, 50).all()  # running: stance under half the stride


def test_hamner2013_stride_parameters_derived():
    sp = hamner2013.stride_parameters()
    assert len(sp) == 8
    for column in ("step_frequency_steps_per_s", "step_length_m", "stride_length_m"):
        assert column in sp.attrs["derived_columns"]
    np.testing.assert_allclose(sp["step_frequency_steps_per_s"], 2 / sp["stride_time_s"])
    np.testing.assert_allclose(
        sp["step_length_m"], sp["speed_mps"] / sp["step_frequency_steps_per_s"]
    )
    np.testing.assert_allclose(sp["stride_length_m"], 2 * sp["step_length_m"])
    assert sp["step_frequency_steps_per_s"].between(2.2, 3.6).all()
    assert sp["step_length_m"].between(0.6, 2.0).all()
    # within each subject, faster running means shorter strides in time and longer steps
    for _, group in sp.groupby("subject"):
        group = group.sort_values("speed_mps")
        assert group["stride_time_s"].is_monotonic_decreasing
        assert group["step_length_m"].is_monotonic_increasing


# --------------------------------------------------------------------------- anthropometry
def test_leg_length_ratio_and_provenance():
    """Winter's hip height as read; the adult rule is the landmark's, Snyder 1977's oldest group (issue 17 item 4)."""
    ratio, provenance = anthropometry.hip_height_ratio()
    assert ratio == pytest.approx(0.530)
    assert "0.530" in provenance["quoted_code"]
    assert "dpfens/PyExPhys" in provenance["read_from"]
    assert "89d19374d31d44a59e86e253731ea0d48ea25666" in provenance["read_from"]
    assert "Winter" in provenance["original_source"]
    rule, how = anthropometry.leg_length_to_height_ratio()
    oldest = snyder1977.leg_proportions().query("sex == 'all'").sort_values("age_years_mid").iloc[-1]
    assert rule == pytest.approx(oldest["trochanteric_height_cm"] / oldest["stature_cm"], rel=1e-12)
    assert how["segment"] == "trochanteric_height" and "trochanter" in how["landmark"]
    table = anthropometry.segment_length_ratios()
    assert list(table["segment"]) == ["hip_height", "knee_height", "ankle_height"]
    # the ratio in each row is the number in its quoted code line
    for _, row in table.iterrows():
        assert f"{row['ratio_to_height']:.3f}" in row["quoted_code"]
    assert table["ratio_to_height"].is_monotonic_decreasing


def test_leg_length_from_height():
    rule = anthropometry.leg_length_to_height_ratio().ratio
    assert anthropometry.leg_length_from_height(1.70) == pytest.approx(rule * 1.70)
    assert anthropometry.leg_length_from_height(1.15, ratio=0.45) == pytest.approx(0.5175)
    for bad in (0, -1.7, float("nan"), float("inf"), "tall"):
        with pytest.raises(InputValueError):
            anthropometry.leg_length_from_height(bad)
    with pytest.raises(InputValueError):
        anthropometry.leg_length_from_height(1.7, ratio=1.2)


# --------------------------------------------------------------------------- integrity
LOADERS = [
    (oberg1993.RAW_FILE, oberg1993.normal_speed_groups),
    (oberg1994.RAW_FILE, oberg1994.pooled_angles),
    (hollman2011.RAW_FILE, hollman2011.usual_speed_groups),
    (bohannon1997.RAW_FILE, bohannon1997.speed_groups),
    (hamner2013.RAW_FILE, hamner2013.running_curves),
    (hamner2013.RAW_FILE, hamner2013.stride_parameters),
    (anthropometry.RAW_FILE, anthropometry.segment_length_ratios),
]


@pytest.fixture
def raw_copy(tmp_path, monkeypatch):
    """A copy of data/raw under tmp_path/data/raw, with GAITDATA_ROOT pointing at it."""
    from gaitdata.pipeline import paths

    target = tmp_path / "data" / "raw"
    shutil.copytree(paths.raw_dir(), target)
    monkeypatch.setenv("GAITDATA_ROOT", str(tmp_path))
    return target


@pytest.mark.parametrize(("relative", "loader"), LOADERS, ids=lambda x: getattr(x, "__qualname__", x))
def test_modified_raw_file_is_refused(raw_copy, relative, loader):
    assert isinstance(loader(), pd.DataFrame)  # the untouched copy loads
    path = raw_copy / relative
    os.chmod(path, stat.S_IRUSR | stat.S_IWUSR)  # raw files may be read-only
    data = bytearray(path.read_bytes())
    position = data.rindex(b".") + 1  # a digit after the last decimal point
    data[position] = ord("1") if data[position] != ord("1") else ord("2")
    path.write_bytes(bytes(data))
    with pytest.raises(RawDataIntegrityError, match="sha256"):
        loader()


def test_child_and_adult_leg_rules_meet_at_adulthood():
    """One landmark: the children's ratio by stature ends at the adult rule; the other landmarks are kept beside it."""
    table = anthropometry.child_ratio_table()
    adult = anthropometry.leg_length_to_height_ratio().ratio
    tallest = table["stature_cm"].max() / 100.0
    assert anthropometry.child_leg_length_to_height_ratio(tallest).ratio == pytest.approx(adult, rel=1e-12)
    assert anthropometry.child_leg_length_to_height_ratio(tallest + 0.2).ratio == pytest.approx(adult, rel=1e-12)
    np.testing.assert_allclose(table["ratio"], table["trochanteric_height_cm"] / table["stature_cm"], rtol=1e-12)
    assert anthropometry.measured_leg_ratio().ratio < adult < anthropometry.hip_height_ratio().ratio
    assert set(anthropometry.landmark_alternatives()) == {"trochanteric_height", "measured_leg_length", "hip_height"}
