"""The children notebook's numbers (Figures 11 and 12), on `gaitdata.pipeline.report.children`."""

from __future__ import annotations

import numpy as np
import pandas as pd
import pytest

from gaitdata import GaitModel
from gaitdata.pipeline.models import walking as refit
from gaitdata.pipeline.report import children
from gaitdata.pipeline.sources import anthropometry

#: Adult leg length / height of the one landmark (Snyder 1977's oldest group; the children's rule ends there).
ADULT_LEG_RATIO = anthropometry.leg_length_to_height_ratio().ratio
#: Scaled values are products of the same fit and a leg length: equal to float rounding.
SCALING_REL = 1e-9
#: The Schwartz 2008 group means lie close to a quadratic in dimensionless speed.
MIN_R_SQUARED = 0.99


@pytest.fixture(scope="module")
def model():
    return GaitModel.load()


@pytest.fixture(scope="module")
def legs():
    return children.child_leg_lengths_m()


@pytest.fixture(scope="module")
def fits():
    return refit.fit_steps(refit.children_step_groups())


@pytest.fixture(scope="module")
def scaled_table(fits, legs):
    return children.children_walking_scaled_table(fits, legs)


def test_child_leg_lengths_are_the_ones_the_coefficient_json_states(legs, model):
    """The 108 cm child is the JSON's reference child; every child's ratio is the JSON's table at its stature."""
    block = model.document["models"]["refit"]["populations"]["child"]["walk"]
    assert legs["108 cm child"] == pytest.approx(block["reference_leg_length_m"], rel=1e-9)
    statures, ratios = np.array(block["leg_length_to_height_ratio"]["by_stature_cm"]).T
    for label, leg in legs.items():
        height_cm = float(label.split()[0])
        assert leg == pytest.approx(np.interp(height_cm, statures, ratios) * height_cm / 100, rel=1e-9)
        assert leg / (height_cm / 100) < ADULT_LEG_RATIO  # a children's ratio, below the adult's
    assert "trochanteric" in children.leg_length_assumption()


def test_child_gaits_offered_is_what_the_model_says(model):
    offers = children.child_gaits_offered(model)
    assert set(offers) == set(model.model_sets)
    for name, gaits in offers.items():
        assert gaits == model.gaits(population="child", model_set=name)


def test_walking_fits_table(fits, legs):
    table = children.children_walking_fits_table(fits, legs)
    assert len(table) == 2 * 3  # two quadratics, three coefficients each
    assert (table["n_groups"] == 5).all() and (table["r_squared"] > MIN_R_SQUARED).all()
    c = table["coefficient_dimensionless"]
    assert ((table["ci_low_dimensionless"] < c) & (c < table["ci_high_dimensionless"])).all()
    # The m/s coefficients give the same values as the dimensionless polynomial at that child's leg length.
    for label, leg in legs.items():
        column = f"coefficient_mps_{label.replace(' cm', 'cm').replace(' ', '_')}"
        for name, part in table.groupby("parameter"):
            speed = np.array([0.6, 1.0, 1.4])
            x_hat = speed / np.sqrt(9.80665 * leg)
            scale = leg if name == "step_length_m" else np.sqrt(9.80665 / leg)
            expected = scale * np.polynomial.polynomial.polyval(x_hat, part["coefficient_dimensionless"].to_numpy())
            got = np.polynomial.polynomial.polyval(speed, part[column].to_numpy())
            np.testing.assert_allclose(got, expected, rtol=SCALING_REL)


def test_walking_scaled_table_scales_by_dynamic_similarity(scaled_table, legs):
    """At equal dimensionless speed: speed and frequency scale with sqrt(L), step length with L."""
    assert {label: part["leg_length_m"].iloc[0] for label, part in scaled_table.groupby("child")} == pytest.approx(legs)
    small = scaled_table[scaled_table["child"] == "108 cm child"].reset_index(drop=True)
    large = scaled_table[scaled_table["child"] == "115 cm child"].reset_index(drop=True)
    np.testing.assert_array_equal(small["speed_hat"], large["speed_hat"])
    ratio = legs["115 cm child"] / legs["108 cm child"]
    np.testing.assert_allclose(large["step_length_m"] / small["step_length_m"], ratio, rtol=SCALING_REL)
    np.testing.assert_allclose(large["speed_mps"] / small["speed_mps"], np.sqrt(ratio), rtol=SCALING_REL)
    np.testing.assert_allclose(large["step_frequency_steps_per_s"] / small["step_frequency_steps_per_s"],
                               1 / np.sqrt(ratio), rtol=SCALING_REL)
    # Step length x step frequency is the speed up to the fit's residual (the product check, ~2 %).
    np.testing.assert_allclose(small["step_length_m"] * small["step_frequency_steps_per_s"], small["speed_mps"],
                               rtol=0.05)


def test_child_walking_curves_come_from_the_json(model, legs):
    curves = children.child_walking_curves(model, legs)
    assert len(curves) == len(legs)
    for (label, leg), (name, frame) in zip(legs.items(), curves.items()):
        assert label in name and "coefficient JSON child walk" in name
        lo, hi = model.speed_domain_mps(population="child", gait="walk", leg_length_m=leg)
        assert frame["speed_mps"].iloc[0] == pytest.approx(lo) and frame["speed_mps"].iloc[-1] == pytest.approx(hi)
        assert len(frame) == children.CURVE_POINTS


def test_children_running_offer_is_what_the_model_offers(model, legs):
    result = children.children_running(model, legs)
    for row in result.offer.itertuples(index=False):
        assert bool(row.child_run_offered) == ("run" in model.gaits(population="child", model_set=row.model_set))
    offered = result.offer[result.offer["child_run_offered"].astype(bool)]
    assert set(result.offer["model_set"]) == set(model.model_sets)
    # One JSON curve per child and model set that offers child running, then Table 2 scaled per child.
    assert len(result.curves) == len(offered) + len(legs)
    scaled = [label for label in result.curves if label.startswith("adult running (Yi 2013 Table 2)")]
    assert len(scaled) == len(legs) and all("DERIVED, not children's data" in label for label in scaled)
    assert result.statement == children.running_offer_statement(result.offer)


def test_running_offer_statement_names_the_provenance_or_says_none():
    offered = pd.DataFrame({"model_set": ["refit", "refit", "yi2013"], "child_run_offered": [True, True, False],
                            "provenance_step_length": ["scaled adult running", "scaled adult running", None],
                            "label": ["a", "b", None]})
    assert children.running_offer_statement(offered).endswith(": scaled adult running")
    none = pd.DataFrame({"model_set": ["yi2013"], "child_run_offered": [False], "provenance_step_length": [None],
                         "label": [None]})
    assert "offers NO child running model" in children.running_offer_statement(none)


def test_running_advice_quotes_both_options_and_the_measured_gap():
    frame = pd.DataFrame({"speed_mps": [2.0, 4.0], "step_length_m": [0.8, 1.2],
                          "step_frequency_steps_per_s": [3.0, 4.0]})
    faster = frame.assign(step_frequency_steps_per_s=[3.5, 4.5])
    comparison = pd.DataFrame({"parameter": ["step_frequency_steps_per_s"] * 2, "reading": ["signed"] * 2,
                               "speed_mps": [3.2, 4.0], "published": [3.1, 3.3], "measured_mean": [2.8, 2.9]})
    text = children.running_advice({"refit, 108 cm child: refit": frame, "scaled": faster},
                                   ["refit, 108 cm child: refit"], comparison, speed_mps=3.0)
    assert text.startswith("Use the solid curves")
    assert "210 steps/min (solid) against 240 (dotted)" in text  # 3.5 and 4.0 steps/s x 60 at 3 m/s
    assert "0.30-0.40 steps/s above the measured adults" in text and "at 3.2, 4 m/s" in text


def test_children_running_uses_the_default_model_set(model, legs):
    result = children.children_running(model, legs)
    assert children.DEFAULT_MODEL_SET == "refit"
    assert result.default_labels and all("(refit)" in label for label in result.default_labels)
    assert result.advice == children.running_advice(
        result.curves, result.default_labels,
        children.running.compare_with_published())
