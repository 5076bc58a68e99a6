"""Running refit from Hamner 2013 (original IK, 5 runners): measured extrema, fits, statistics, JSON specs."""

from __future__ import annotations

import json
import math

import numpy as np
import pytest

from gaitdata.pipeline.measured import running_extrema
from gaitdata.pipeline.models import running
from gaitdata.scaling import G_MPS2

SPEC_KEYS = {
    "form", "variable", "variable_unit", "unit", "scaling", "definition", "coefficient_order",
    "coefficients", "domain", "statistics", "prediction", "selection", "sources", "data", "published_yi2013",
    "reason",
}


@pytest.fixture(scope="module")
def measured():
    return running_extrema()


@pytest.fixture(scope="module")
def fits(measured):
    return running.fit_running(measured)


@pytest.fixture(scope="module")
def specs(measured):
    return running.running_refit_parameters(measured)


def test_each_runner_is_made_dimensionless_with_his_own_height(measured):
    """Five runners at four speeds; v_hat = v / sqrt(g x the adult rule x his measured height)."""
    from gaitdata.pipeline.sources import anthropometry

    assert measured["subject"].nunique() == 5 and len(measured) == 20
    assert sorted(set(measured["speed_mps"])) == [2.0, 3.0, 4.0, 5.0]
    ratio = anthropometry.leg_length_to_height_ratio().ratio
    expected = measured["speed_mps"] / np.sqrt(G_MPS2 * ratio * measured["height_m"])
    np.testing.assert_allclose(measured["speed_hat"], expected, rtol=1e-12)
    lo, hi = running.running_speed_domain(measured)
    assert lo == pytest.approx(expected.min()) and hi == pytest.approx(expected.max())


def test_fits_are_least_squares_of_the_chosen_degree(measured, fits):
    """Coefficients and statistics recomputed with numpy; the degree has the lowest leave-one-runner-out error."""
    x = measured["speed_hat"].to_numpy()
    for name, f in fits.items():
        y = measured[{"step_length_m": "step_length_hat",
                      "step_frequency_steps_per_s": "step_frequency_hat"}.get(name, name)].to_numpy()
        coef = np.polyfit(x, y, f.degree)[::-1]
        assert np.allclose(f.fit.coefficients, coef, rtol=1e-8, atol=1e-10), name
        resid = y - np.polyval(coef[::-1], x)
        assert f.fit.residual_se == pytest.approx(math.sqrt(np.sum(resid**2) / (20 - f.degree - 1)), rel=1e-9)
        errors = f.cv.cv_rmse
        # no lower degree is within 2 % of the chosen one's error... unless the chosen one is the lowest
        assert all(errors[d] >= errors[f.degree] * 0.98 for d in errors if d < f.degree)
        # leave-one-runner-out by hand for the chosen degree
        loo = []
        for subject in measured["subject"].unique():
            out = measured["subject"] == subject
            c = np.polyfit(x[~out], y[~out], f.degree)
            loo.extend(np.polyval(c, x[out]) - y[out])
        assert errors[f.degree] == pytest.approx(np.sqrt(np.mean(np.square(loo))), rel=1e-9), name


def test_prediction_counts_the_five_runners(fits):
    for name, f in fits.items():
        interval = f.cv.prediction
        assert interval.units == "subjects" and interval.n_units == 5, name
        assert interval.dof == 5 - (f.degree + 1), name
        # wider than a point-level band that took 20 points as independent
        assert interval.half_width(1.0)[0] > 1.9 * f.fit.residual_se, name


def test_fits_that_the_data_determine_well(fits):
    assert fits["step_length_m"].fit.r_squared > 0.95
    assert fits["hip_flexion_deg"].fit.r_squared > 0.8
    # slopes per unit dimensionless speed: longer steps, more flexion, a thigh further behind
    assert fits["step_length_m"].fit.coefficients[1] > 0
    assert fits["hip_flexion_deg"].fit.coefficients[1] > 0
    assert fits["hip_extension_deg"].fit(1.5) < fits["hip_extension_deg"].fit(0.7)


def test_step_length_times_frequency_stays_the_speed(measured, fits):
    """In steady running s_hat x f_hat = v_hat: the two fits keep it within 2 % over the data."""
    x = np.linspace(*running.running_speed_domain(measured), 50)
    product = fits["step_length_m"].fit(x) * fits["step_frequency_steps_per_s"].fit(x)
    assert np.all(np.abs(product / x - 1) < 0.02)


def test_a_runner_s_height_gives_his_cadence(measured, fits):
    """At each runner's own height every runner lies inside the 95 % prediction interval of the refit's
    step frequency (scaled to his leg length), and the error averaged over the five runners stays
    below 0.08 steps/s at every speed (their spread at one speed is about 0.11 steps/s).
    """
    errors = []
    interval = fits["step_frequency_steps_per_s"].cv.prediction
    for r in measured.itertuples(index=False):
        predicted = running.refit_value_mps(fits, "step_frequency_steps_per_s", r.speed_mps,
                                            leg_length_m=r.leg_length_m)
        half = interval.half_width(r.speed_hat)[0] * math.sqrt(G_MPS2 / r.leg_length_m)
        assert abs(predicted - r.step_frequency_steps_per_s) < half
        errors.append((r.speed_mps, predicted - r.step_frequency_steps_per_s))
    by_speed = {}
    for speed, error in errors:
        by_speed.setdefault(speed, []).append(error)
    assert all(abs(np.mean(e)) < 0.08 for e in by_speed.values())


def test_dimensional_value_scales_by_dynamic_similarity(fits):
    speeds = np.array([2.0, 3.5, 5.0])
    doubled = running.refit_value_mps(fits, "step_length_m", speeds * math.sqrt(2),
                                      leg_length_m=2 * running.reference_leg_length_m())
    assert np.allclose(doubled, 2 * running.refit_value_mps(fits, "step_length_m", speeds), rtol=1e-12)


def test_refit_specs_have_exactly_the_contract_keys(specs):
    from gaitdata.parameters import ARM_PARAMETERS

    assert set(specs) == set(running.PARAMETERS) | set(ARM_PARAMETERS)
    for name, spec in specs.items():
        if name in ARM_PARAMETERS:
            assert spec["sources"] == ["hamner2013_ik"] and "prediction" in spec
            continue
        step = name in ("step_length_m", "step_frequency_steps_per_s")
        assert set(spec) == SPEC_KEYS | ({"coefficients_describe"} if step else set()), name
        assert spec["variable"] == "dimensionless_speed"
        assert spec["coefficient_order"] == "ascending"
        assert spec["sources"] == ["hamner2013_ik"]
        assert spec["unit"] == {"m": "m", "s": "steps/s", "deg": "deg", "pct": "%cycle"}[name.rsplit("_", 1)[-1]]
        assert spec["statistics"]["n"] == 20
        assert "5 adult men" in spec["data"] and "the adult rule" in spec["data"] and "measured height" in spec["data"]
        assert spec["prediction"]["n_units"] == 5
        assert spec["reason"]
    json.dumps(specs, allow_nan=False)


def test_refit_specs_validate_against_the_coefficient_schema(specs):
    import jsonschema  # here, not at collection: its import (~2.4 CPU-s) was paid by every xdist worker

    from gaitdata.pipeline import paths

    schema = json.loads((paths.fitted_dir() / paths.SCHEMA_FILENAME).read_text())
    param_schema = (schema["properties"]["models"]["additionalProperties"]["properties"]["populations"]
                    ["additionalProperties"]["additionalProperties"]["properties"]["parameters"]
                    ["additionalProperties"])
    for spec in specs.values():
        jsonschema.validate(spec, param_schema)


def test_published_beside_and_reasons(specs):
    assert specs["hip_flexion_deg"]["published_yi2013"]["printed"] == "-1.47X^2 + 21.805X + 22.841"
    assert specs["hip_flexion_deg"]["published_yi2013"]["coefficients"] == [22.841, 21.805, -1.47]
    assert "contradicted by" in specs["hip_flexion_deg"]["reason"]
    assert "swapped" in specs["knee_stance_flexion_pct"]["reason"]
    assert "not contradicted" in specs["hip_extension_pct"]["reason"]


def test_table2_hip_flexion_is_contradicted_by_the_data():
    summary = running.contradiction_summary().set_index(["parameter", "reading"])
    row = summary.loc[("hip_flexion_deg", "signed")]
    assert row["contradicted"]
    assert row["mean_difference"] > 30  # Table 2 77.6 deg at 3.2 m/s vs about 37 measured
    assert not summary.loc[("hip_extension_pct", "signed")]["contradicted"]
    assert summary.loc[("hip_extension_deg", "signed")]["contradicted"]


def test_running_block_domain_in_mps(measured):
    block = running.running_refit_block(measured)
    leg = running.reference_leg_length_m()
    lo, hi = running.running_speed_domain(measured)
    assert block["speed_domain_mps"] == pytest.approx([lo * math.sqrt(G_MPS2 * leg), hi * math.sqrt(G_MPS2 * leg)])
    assert block["reference_leg_length_m"] == pytest.approx(leg)


def test_verdicts_are_judged_only_inside_each_equation_s_data():
    """The knee stance equations rest on reads at 1.2-3.9 m/s: only 3.2 m/s is judged; 4 and 5 m/s are not."""
    comp = running.compare_with_published()
    stance = comp[comp["parameter"] == "knee_stance_flexion_deg"].set_index("speed_mps")
    assert stance["inside_equation_data"].to_dict() == {3.2: True, 4.0: False, 5.0: False}
    assert comp[comp["parameter"] == "hip_flexion_deg"]["inside_equation_data"].all()
    summary = running.contradiction_summary(comp).set_index(["parameter", "reading"])
    row = summary.loc[("knee_stance_flexion_deg", "signed")]
    assert row["n_check_speeds"] == 1 and row["n_beyond_data"] == 2
    # at 5 m/s, beyond its data, the equation is far below every runner: counted apart
    assert stance.loc[5.0, "outside"] and row["beyond_data_outside"] >= 1


def test_range_test_is_reported_separately_from_the_tolerance_test():
    """Table 2 step length and frequency miss every runner at every speed: a warning, not 'consistent'."""
    comp = running.compare_with_published()
    assert {"outside_range", "outside"} <= set(comp.columns)
    assert not (comp["outside"] & ~comp["outside_range"]).any()
    summary = running.contradiction_summary(comp).set_index(["parameter", "reading"])
    for name in ("step_length_m", "step_frequency_steps_per_s"):
        rows = comp[comp["parameter"] == name]
        assert (rows["published"] < rows["measured_min"]).all() if name == "step_length_m" \
            else (rows["published"] > rows["measured_max"]).all()
        row = summary.loc[(name, "signed")]
        assert not row["contradicted"]
        assert row["n_outside_range"] == row["n_check_speeds"] == 3
        assert row["verdict"] == "outside_range" and row["severity"] == "warning"
    assert summary.loc[("hip_flexion_deg", "signed")]["severity"] == "error"
    assert summary.loc[("hip_extension_pct", "signed")]["verdict"] == "consistent"
    assert set(summary["severity"]) <= {"error", "warning", "info"}


def test_verdicts_follow_the_two_tests():
    """Majority beyond tolerance -> contradicted; all outside the range -> outside_range; else consistent."""
    import pandas as pd

    def comp(outside, outside_range, inside=(True, True, True)):
        return pd.DataFrame({
            "parameter": "p", "reading": "signed", "unit": "deg", "speed_mps": [3.2, 4.0, 5.0],
            "published": 0.0, "measured_mean": 0.0, "measured_min": 0.0, "measured_max": 0.0,
            "difference": 0.0, "tolerance": 5.0, "outside": outside, "outside_range": outside_range,
            "inside_equation_data": list(inside),
        })

    def verdict(outside, outside_range, inside=(True, True, True)):
        return running.contradiction_summary(comp(outside, outside_range, inside))["verdict"].iloc[0]

    assert verdict([True, True, False], [True, True, True]) == "contradicted"
    assert verdict([True, False, False], [True, True, True]) == "outside_range"
    assert verdict([False, False, False], [True, True, True]) == "outside_range"
    assert verdict([False, False, False], [True, True, False]) == "consistent"
    # misses beyond the equation's data do not count
    assert verdict([False, True, True], [False, True, True], inside=(True, False, False)) == "consistent"
