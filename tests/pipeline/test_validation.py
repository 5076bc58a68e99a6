"""The validation machinery: held-out units really leave the fit, cycle errors, body checks."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata.pipeline import validation
from gaitdata.pipeline.sources import schreiber2019, schwartz2008

# On test_validation_incremental's worker: both read the held-out documents (`held_out_document`) built once.
pytestmark = pytest.mark.xdist_group("held-out-documents")


def test_cycle_rmse_finds_a_known_shift():
    pct = np.arange(101.0)
    measured = 20 * np.cos(2 * np.pi * pct / 100.0)
    planned = 20 * np.cos(2 * np.pi * (pct - 3.0) / 100.0)  # the plan is 3 % late
    none, best, shift = validation.cycle_rmse(pct, planned, pct, measured)
    assert shift == pytest.approx(3.0, abs=0.05)
    assert best < 0.05 < none
    assert none == pytest.approx(20 * np.sqrt(2 * (1 - np.cos(2 * np.pi * 0.03)) / 2), rel=1e-3)


def test_held_out_drops_the_unit_from_every_loader_and_restores_them(study_units):
    unit = next(u for u in study_units("schreiber2019") if u.unit_id.startswith("2014007"))
    before = schreiber2019.walking_curves
    with validation.held_out(unit):
        assert "2014007" not in set(schreiber2019.walking_curves()["subject"])
        assert "2014007" not in set(schreiber2019.stride_parameters()["subject"])
    assert schreiber2019.walking_curves is before
    group = study_units("schwartz2008")[0]
    with validation.held_out(group):
        assert group.unit_id not in schwartz2008.SPEED_GROUPS
        assert group.unit_id not in set(schwartz2008.joint_curves(("knee",))["speed_group"])
    assert len(schwartz2008.SPEED_GROUPS) == 5


@pytest.mark.parametrize("dataset, population, gait, name, n", [
    ("hamner2013_ik", "adult", "run", "step_frequency_steps_per_s", 16),  # 4 runners x 4 speeds
    ("hamner2013", "adult", "run", "step_frequency_steps_per_s", 16),     # the same person leaves the IK fit
    ("schreiber2019", "adult", "walk", "knee_swing_flexion_deg", 21),     # 8 adults x 2 + 5 children's groups
    ("schreiber2019", "adult", "walk", "shoulder_gain_ratio", 16),
    ("schwartz2008", "child", "walk", "knee_swing_flexion_deg", 4),
    ("oberg1993", "adult", "walk", "step_length_m", 42),
])
def test_a_model_without_a_unit_is_fitted_without_its_points(held_out_document, dataset, population, gait, name, n):
    """`validation.model_without` the study's first unit (built once per session) fits one point fewer."""
    model = GaitModel(json.loads(held_out_document(dataset)), allow_unreleased_values=True)
    spec = model.document["models"]["refit"]["populations"][population][gait]["parameters"][name]
    assert spec["statistics"]["n"] == n


def test_tolerances_are_one_between_subject_sd_of_the_data(study_units):
    """Hamner IK: the SD over runners pooled within speed, by hand for the step frequency."""
    from gaitdata.pipeline.sources import hamner2013_ik

    steps = hamner2013_ik.stride_parameters()
    frequency = steps["step_frequency_steps_per_s"]
    dev = frequency - steps.groupby("speed_mps")["step_frequency_steps_per_s"].transform("mean")
    expected = np.sqrt(np.sum(dev**2) / (len(steps) - 4))
    unit = study_units("hamner2013_ik")[0]
    assert unit.tolerance["step_frequency_steps_per_s"] == pytest.approx(expected)


def test_a_leg_that_keeps_its_foot_still_has_no_drift():
    """Straight knee, thigh angle asin(-v t / leg) in foot flat: the ankle stays put over the ground."""
    height, speed, stride = 1.7, 1.2, 1.1
    leg = (validation.THIGH_TO_HEIGHT + validation.SHANK_TO_HEIGHT) * height
    pct = np.arange(100.0)
    t = (pct - 20.0) * stride / 100.0
    hip = np.degrees(np.arcsin(np.clip(-speed * t / leg, -0.9, 0.9)))
    check = validation.cycle_body_check(pct, hip, 0 * pct, height_m=height, speed_mps=speed, step_length_m=0.66,
                                        stride_time_s=stride, gait="walk", speed_hat=0.4)
    assert abs(check["drift_pct_of_speed"]) < 0.5


def test_summary_pools_units_by_rms():
    import pandas as pd

    rows = pd.DataFrame({"dataset": "d", "quantity": "q", "kind": "value", "error": [3.0, -4.0],
                         "tolerance": [5.0, 5.0], "shift_pct": np.nan, "n_coefficients": 2, "n_training_units": 8})
    summary = validation.summary_table(rows).iloc[0]
    assert summary["rms_error"] == pytest.approx(np.sqrt(12.5)) and summary["bias"] == pytest.approx(-0.5)
    assert summary["within"] and summary["share_within"] == 1.0
    assert summary["floor"] == pytest.approx(np.sqrt(1 + 2 / 8))


def test_interval_share_is_the_normal_mass_inside_the_interval():
    from scipy import stats

    assert validation.interval_share(-1.96, 1.96, 0.0, 1.0) == pytest.approx(0.95, abs=1e-3)
    low, high, mean, sd = 1.0, 4.0, 2.0, 1.5
    expected = stats.norm.cdf((high - mean) / sd) - stats.norm.cdf((low - mean) / sd)
    assert validation.interval_share(low, high, mean, sd) == pytest.approx(expected)
    assert validation.interval_share(1.0, 2.0, 1.5, 0.0) == 1.0  # no spread: inside or not
    assert np.isnan(validation.interval_share(np.nan, 2.0, 1.5, 1.0))


def test_coverage_table_pools_per_dataset_and_population_and_checks_the_target():
    import pandas as pd

    rows = pd.DataFrame({
        "dataset": ["a"] * 4 + ["b"] * 2, "population": ["adult"] * 4 + ["child"] * 2,
        "kind": ["value"] * 5 + ["cycle_rmse"],
        "quantity": ["hip_flexion_deg", "hip_flexion_pct", "step_length_m", "knee_swing_flexion_deg",
                     "hip_flexion_deg", "hip_cycle"],
        "covered": [1.0, 0.0, 1.0, 1.0, 0.95, np.nan]})
    table = validation.coverage_table(rows).set_index("dataset")
    assert table.loc["a", "n"] == 4 and table.loc["a", "coverage"] == pytest.approx(0.75)
    assert table.loc["a", "coverage_angle"] == 1.0 and table.loc["a", "coverage_timing"] == 0.0
    assert not table.loc["a", "within_target"]  # 75 % is under the target's floor
    assert table.loc["b", "n"] == 1 and table.loc["b", "within_target"]  # cycles carry no interval
    low, high = validation.COVERAGE_TARGET
    assert low < 0.95 < high


def test_a_groups_person_sd_at_one_speed_removes_its_spread_of_speeds():
    from gaitdata.pipeline.fitting import person_sd_at_speed
    from gaitdata.pipeline.fitting.uncertainty import MIN_CONDITIONAL_SD_SHARE

    assert person_sd_at_speed(0.05, 0.3, 0.1) == pytest.approx(np.sqrt(0.05**2 - 0.03**2))
    assert person_sd_at_speed(0.05, np.nan, 0.1) == 0.05 and person_sd_at_speed(0.05, 0.3, None) == 0.05
    assert person_sd_at_speed(0.05, 1.0, 0.1) == pytest.approx(MIN_CONDITIONAL_SD_SHARE * 0.05)


def test_a_unit_its_held_out_model_refuses_is_listed_not_dropped(monkeypatch, study_units):
    """A held-out unit whose speed its held-out model refuses has no rows, and `refused_units` names it with why."""
    from gaitdata import GaitModel
    from gaitdata.errors import SpeedDomainError
    from gaitdata.pipeline.validation import compare

    data = compare.data  # the units module (the package's `units` is its function)
    name = min(data.DATASETS, key=lambda key: len(study_units(key)))
    units = study_units(name)
    model = GaitModel.load()
    monkeypatch.setattr(compare, "model_without", lambda unit: model)  # the fit itself is not what is tested
    refused_id, real_predict = units[0].unit_id, compare.predict

    def predict(model, unit):
        if unit.unit_id == refused_id:
            raise SpeedDomainError(f"speed {unit.speed_mps} m/s refused (test)")
        return real_predict(model, unit)

    monkeypatch.setattr(compare, "predict", predict)
    rows = compare._validation_rows([name], None)
    refused = validation.refused_units(rows)
    assert list(refused["unit"]) == [u.unit_id for u in units if u.unit_id == refused_id]
    assert refused["reason"].str.contains("refused (test)", regex=False).all()
    assert refused_id not in set(rows["unit"]) and len(set(rows["unit"])) == len({u.unit_id for u in units}) - 1
    assert len(validation.refused_units(validation.summary_table(rows))) == len(refused)
