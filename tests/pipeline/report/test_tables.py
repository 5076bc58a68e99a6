"""The product check (step length x step frequency against speed) and the comparison tables."""

from __future__ import annotations

import numpy as np
import pytest
from scipy import stats

from gaitdata.pipeline.report import tables as quality
from gaitdata.scaling import G_MPS2


def test_exact_products_give_the_line_and_a_zero_width_interval():
    """S * f = 0.05 + 1.1 v exactly: the slope and intercept come back, the CI collapses."""
    v = np.linspace(0.6, 2.0, 9)
    s = 0.3 + 0.2 * v
    f = (0.05 + 1.1 * v) / s
    result = quality.speed_product_regression(v, s, f)
    assert result.slope == pytest.approx(1.1, abs=1e-12)
    assert result.intercept == pytest.approx(0.05, abs=1e-12)
    assert result.slope_ci[1] - result.slope_ci[0] == pytest.approx(0.0, abs=1e-9)
    assert result.max_abs_residual == pytest.approx(0.0, abs=1e-12)
    assert result.n == 9


def test_interval_is_student_t_on_the_scipy_standard_error():
    rng = np.random.default_rng(3)
    v = np.linspace(0.5, 2.5, 14)
    s = 0.35 + 0.22 * v
    product = 0.02 + 1.04 * v + rng.normal(0, 0.03, v.size)
    f = product / s
    result = quality.speed_product_regression(v, s, f, level=0.9)
    ref = stats.linregress(v, product)
    half = stats.t.ppf(0.95, v.size - 2) * ref.stderr
    assert result.slope == pytest.approx(ref.slope, rel=1e-10)
    assert result.slope_ci == pytest.approx((ref.slope - half, ref.slope + half), rel=1e-9)
    half_b = stats.t.ppf(0.95, v.size - 2) * ref.intercept_stderr
    assert result.intercept_ci == pytest.approx((ref.intercept - half_b, ref.intercept + half_b), rel=1e-9)
    assert result.r_squared == pytest.approx(ref.rvalue**2, rel=1e-10)


def test_slope_does_not_depend_on_the_leg_length():
    """Made dimensionless with any L, speed and product scale alike, so the slope is the same."""
    rng = np.random.default_rng(7)
    v = np.linspace(0.6, 2.0, 10)
    s = 0.3 + 0.2 * v + rng.normal(0, 0.01, v.size)
    f = (1.03 * v + rng.normal(0, 0.02, v.size)) / s
    dimensional = quality.speed_product_regression(v, s, f)
    for leg in (0.57, 0.9):
        hat = quality.speed_product_regression(v / np.sqrt(G_MPS2 * leg), s / leg, f * np.sqrt(leg / G_MPS2))
        assert hat.slope == pytest.approx(dimensional.slope, rel=1e-12)
        assert hat.intercept == pytest.approx(dimensional.intercept / np.sqrt(G_MPS2 * leg), rel=1e-9)


def test_curve_samples_get_no_interval():
    v = np.linspace(0.6, 2.4, 50)
    result = quality.speed_product_regression(v, 0.3 + 0.2 * v, 2.0 + 0 * v, is_data=False)
    assert np.isnan(result.slope_ci).all() and np.isnan(result.intercept_ci).all()
    assert result.as_row()["published_slope_in_ci"] is None


@pytest.mark.parametrize("args, message", [
    (([1.0, 2.0], [0.5, 0.6], [2.0, 3.0]), "at least 3"),
    (([1.0, 2.0, 3.0], [0.5, 0.6], [2.0, 3.0]), "shape"),
])
def test_bad_input_is_refused(args, message):
    with pytest.raises(ValueError, match=message):
        quality.speed_product_regression(*args)


def test_bad_level_is_refused():
    with pytest.raises(ValueError, match="level"):
        quality.speed_product_regression([1, 2, 3], [1, 1, 1], [1, 2, 3.1], level=95)


def test_slope_check_on_the_real_data_sets():
    table = quality.slope_check_table().set_index("dataset")
    assert list(table.index) == ["oberg1993", "hollman2011", "adults_pooled", "schreiber2019",
                                 "schwartz2008_dimensionless", "all_pooled_dimensionless", "yi2013_table1_curves",
                                 "yi2013_table2_curves"]
    assert table.loc["oberg1993", "n"] == 12 and table.loc["hollman2011", "n"] == 8
    assert table.loc["all_pooled_dimensionless", "n"] == 25
    data = table[table["is_data"]]
    assert ((data["slope_ci_low"] < data["slope"]) & (data["slope"] < data["slope_ci_high"])).all()
    # Every measured set reproduces speed as step length x frequency to within 2 % on average ...
    assert ((data["mean_product_over_speed"] - 1).abs() < 0.02).all()
    # ... and its slope lies within 0.1 of 1.
    assert ((data["slope"] - 1).abs() < 0.1).all()
    # Published Table 1 curves sampled over 0.6-2.4 m/s: 181 samples, a slope near 1.
    assert table.loc["yi2013_table1_curves", "n"] == 181
    assert table.loc["yi2013_table1_curves", "slope"] == pytest.approx(1.0166, abs=5e-4)
    assert table.loc["yi2013_table2_curves", "speed_max"] == pytest.approx(9.0)


def test_the_slope_depends_on_the_speed_range_and_the_ratio_does_not():
    """Table 1's own curves: slope 1.017 over 0.6-2.4 m/s but 1.065 over 0.6-2.0; the mean ratio stays ~0.995."""
    ranges = quality.slope_by_speed_range(((0.6, 2.4), (0.6, 2.0))).set_index(["speed_lo_mps", "speed_hi_mps"])
    assert ranges.loc[(0.6, 2.4), "slope"] == pytest.approx(1.0166, abs=5e-4)
    assert ranges.loc[(0.6, 2.0), "slope"] == pytest.approx(1.0649, abs=5e-4)
    assert abs(ranges.loc[(0.6, 2.4), "ratio_mean"] - ranges.loc[(0.6, 2.0), "ratio_mean"]) < 0.001
    assert "slope 1.06" in quality.PAPER_CLAIM


def test_ratio_interval_is_the_mean_s_t_interval_over_groups():
    speed = np.array([1.0, 1.2, 1.4, 1.6])
    length = np.array([0.50, 0.62, 0.69, 0.82])
    frequency = np.full(4, 2.0)
    ratio = length * frequency / speed
    half = stats.t.ppf(0.975, 3) * ratio.std(ddof=1) / 2.0
    result = quality.speed_product_regression(speed, length, frequency)
    assert result.ratio_ci == pytest.approx((ratio.mean() - half, ratio.mean() + half))


def test_published_curves_are_table1_as_printed_with_x_in_mps():
    curves = quality.published_step_curves("walk")
    v = curves["speed_mps"].to_numpy()
    assert v[0] == pytest.approx(0.6) and v[-1] == pytest.approx(2.4)
    np.testing.assert_allclose(curves["step_length_m"], 0.0067 * v**2 + 0.2306 * v + 0.3243)
    np.testing.assert_allclose(curves["step_frequency_steps_per_s"], -0.439 * v**2 + 2.0605 * v + 0.1256)


def test_dimensional_coefficients_evaluate_like_the_scaled_fit():
    fits, leg = quality.refit_step_fits()
    v = np.array([0.7, 1.2, 1.9])
    for name, kind in (("step_length_m", "length"), ("step_frequency_steps_per_s", "frequency")):
        a = quality.dimensional_coefficients(fits[name].coefficients, kind, leg)
        scale = leg if kind == "length" else np.sqrt(G_MPS2 / leg)
        expected = fits[name](v / np.sqrt(G_MPS2 * leg)) * scale
        np.testing.assert_allclose(np.polynomial.polynomial.polyval(v, a), expected, rtol=1e-12)


def test_steps_table_published_column_and_domain():
    table = quality.steps_published_vs_refit()
    length = table[table["parameter"] == "step_length_m"].set_index("speed_mps")
    assert length.loc[1.2, "published"] == pytest.approx(0.0067 * 1.44 + 0.2306 * 1.2 + 0.3243)
    assert length.loc[1.2, "refit_ci_low"] < length.loc[1.2, "refit"] < length.loc[1.2, "refit_ci_high"]
    assert length.loc[1.2, "refit_pi_low"] < length.loc[1.2, "refit_ci_low"]
    assert bool(length.loc[1.2, "in_refit_domain"]) and not bool(length.loc[2.4, "in_refit_domain"])


def test_joint_rows_table_units_and_findings():
    table = quality.joint_rows_table()
    oberg = table[table["source"] == "oberg1994"]
    assert len(oberg) == 12
    hip = oberg[oberg["quantity"] == "hip_range_deg"]
    # Published hip range at the (assumed) speed, X in cm/s as printed: 27.8 + 0.16 * 100 v.
    np.testing.assert_allclose(hip["published"], 27.8 + 0.16 * 100 * hip["speed_mps"])
    # With cm/s the published ranges sit within 3 deg of Öberg 1994's pooled means.
    assert (oberg["published_minus_measured"].abs() < 3).all()
    curves = table[table["source"] == "schwartz2008_mean_curve"]
    assert set(curves["group"]) == {"very_slow", "slow", "free", "fast", "very_fast"}
    timing = curves.pivot(index="group", columns="quantity", values="measured")
    published = curves.pivot(index="group", columns="quantity", values="published")
    # The two knee stance % rows of Table 1 match the measured timing only with labels swapped.
    as_labelled = (published["knee_stance_flexion_pct"] - timing["knee_stance_flexion_pct"]).abs().mean()
    swapped = (published["knee_stance_flexion_pct"] - timing["knee_stance_extension_pct"]).abs().mean()
    assert as_labelled > 20 and swapped < 5
    # % cycle differences are taken the short way round the cycle.
    assert (curves["published_minus_measured"].abs() <= 50).all()


def test_oberg_mean_speeds():
    speeds = quality.oberg1993_mean_normal_speed()
    assert speeds["M"] == pytest.approx(1.2637, abs=1e-4)
    assert speeds["F"] == pytest.approx(1.1913, abs=1e-4)
    assert speeds["F"] < speeds["all"] < speeds["M"]


def test_schwartz_extrema_keep_one_definition_of_every_range():
    """hip_range_deg is the hip JOINT's range in both views; thigh_range_deg the thigh's; hip_* the chosen curve."""
    from gaitdata.pipeline.sources import schwartz2008

    hip, thigh = quality.schwartz_extrema("hip"), quality.schwartz_extrema("thigh")
    np.testing.assert_array_equal(hip["hip_range_deg"], thigh["hip_range_deg"])
    np.testing.assert_allclose(hip["hip_range_deg"], hip["hip_flexion_deg"] - hip["hip_extension_deg"], atol=1e-12)
    np.testing.assert_allclose(thigh["thigh_range_deg"], thigh["hip_flexion_deg"] - thigh["hip_extension_deg"],
                               atol=1e-12)
    # independently of the extrema code: the hip flexion curve's samples span the hip range to 0.15 deg
    curves = schwartz2008.joint_curves(("hip",))
    for row in hip.itertuples(index=False):
        y = curves[curves["speed_group"] == row.speed_group]["mean_deg"]
        assert row.hip_range_deg == pytest.approx(y.max() - y.min(), abs=0.15), row.speed_group
    assert set(hip["hip_curve"]) == {"hip"} and set(thigh["hip_curve"]) == {"thigh"}
    with pytest.raises(ValueError, match="'hip' or 'thigh'"):
        quality.schwartz_extrema("pelvis")
