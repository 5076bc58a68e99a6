"""The refit model set: which data, which fits, which statistics."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitdata.pipeline.models import walking as refit


@pytest.fixture(scope="module")
def document(coefficients_path):
    return json.loads(coefficients_path.read_text(encoding="utf-8"))


def test_adult_step_groups_are_the_25_group_means():
    """12 Öberg 1993 + 8 Hollman 2011 adult groups and 5 Schwartz 2008 speed groups."""
    groups = refit.adult_walking_step_groups()
    assert groups["source"].value_counts().to_dict() == {"oberg1993": 12, "hollman2011": 8, "schwartz2008": 5}
    assert groups.loc[groups["source"] == "schwartz2008", "scaled"].all()
    assert not groups.loc[groups["source"] != "schwartz2008", "scaled"].any()


def test_dimensionless_speed_is_step_length_times_frequency():
    """v_hat = s_hat * f_hat holds for every group within 2.5 % (a check on the data and the scaling)."""
    groups = refit.adult_walking_step_groups()
    ratio = groups["step_length_hat"] * groups["step_frequency_hat"] / groups["speed_hat"]
    assert np.all(np.abs(ratio - 1) < 0.025)


def test_adult_steps_are_fitted_to_adults_with_the_children_only_as_chosen(document):
    """Schreiber's 18 subject points (own leg on the landmark), Öberg's and Hollman's 20 groups, Schwartz's 5 groups."""
    from gaitdata.pipeline.models import adult_walking

    points = adult_walking.step_points()
    assert points["source"].value_counts().to_dict() == {
        "oberg1993": 12, "hollman2011": 8, "schreiber2019": 18, "schwartz2008": 5}
    assert points.loc[points["individual"], "source"].eq("schreiber2019").all()
    stored = document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]
    fits = adult_walking.fit_adult_walking()
    for name in ("step_length_m", "step_frequency_steps_per_s"):
        spec = stored[name]
        np.testing.assert_allclose(spec["coefficients"], fits[name].fit.coefficients, rtol=1e-9)
        assert spec["statistics"]["n"] == 43
        assert spec["prediction"]["units"] == "subjects"
        assert "schreiber2019" in spec["sources"] and spec["children_support"]
    # one form for both step parameters
    assert fits["step_length_m"].form == fits["step_frequency_steps_per_s"].form
    assert fits["step_length_m"].degree == fits["step_frequency_steps_per_s"].degree


def test_a_pooled_adult_fit_is_ordinary_least_squares_of_all_points():
    """Pooled: numpy's polyfit of every point (adults and children) gives the same curve."""
    from gaitdata.pipeline.models import adult_walking

    points = adult_walking.extrema_points()
    for name, fit in adult_walking.fit_adult_walking().items():
        if fit.form != "pooled" or name.startswith("step"):
            continue
        coef = np.polyfit(points["speed_hat"], points[name], fit.degree)[::-1]
        np.testing.assert_allclose(fit.fit.coefficients, coef, rtol=1e-8, atol=1e-10)


def test_the_step_pair_keeps_length_times_frequency_the_speed(document):
    walk = document["models"]["refit"]["populations"]["adult"]["walk"]
    x = np.linspace(*walk["speed_domain_dimensionless"], 60)
    s = np.polynomial.polynomial.polyval(x, walk["parameters"]["step_length_m"]["coefficients"])
    f = np.polynomial.polynomial.polyval(x, walk["parameters"]["step_frequency_steps_per_s"]["coefficients"])
    assert np.all(np.abs(s * f / x - 1) < 0.03)


def test_children_walking_rests_on_schwartz_alone_with_a_child_leg(document):
    child = document["models"]["refit"]["populations"]["child"]["walk"]
    assert child["leg_length_to_height_ratio"]["ratio"] == pytest.approx(child["reference_leg_length_m"] / 1.08)
    assert 0.45 < child["leg_length_to_height_ratio"]["ratio"] < 0.50
    for name, spec in child["parameters"].items():
        if name.startswith("shoulder"):
            assert "adult" in spec["applied_from"]
        else:
            assert spec["sources"] == ["schwartz2008"] and spec["prediction"]["units"] == "groups"
            assert spec["statistics"]["n"] == 5


def test_adult_domain_is_the_data_range_at_the_reference_leg(document):
    """The adult walking domain in m/s is the dimensionless data range times sqrt(g L)."""
    walk = document["models"]["refit"]["populations"]["adult"]["walk"]
    lo_hat, hi_hat = walk["speed_domain_dimensionless"]
    scale = np.sqrt(9.80665 * walk["reference_leg_length_m"])
    assert walk["speed_domain_mps"] == pytest.approx([lo_hat * scale, hi_hat * scale])
    from gaitdata.pipeline.sources import anthropometry

    assert walk["reference_leg_length_m"] == pytest.approx(1.69 * anthropometry.leg_length_to_height_ratio().ratio)


def test_adults_and_children_disagree_by_about_ten_percent_at_usual_speed():
    """Öberg 1993's adults take shorter, quicker dimensionless steps than Schwartz 2008's children."""
    agreement = refit.overlap_agreement()
    oberg = agreement[agreement["source"] == "oberg1993"].groupby("parameter")["relative_difference"].mean()
    assert -0.15 < oberg["step_length_m"] < -0.05
    assert 0.05 < oberg["step_frequency_steps_per_s"] < 0.15


def test_pooling_children_with_adults_is_a_test(document):
    """Every adult walking parameter carries the children's cluster-robust offset and its test; where it is
    significant the fit has a population term, and `children_support` says so (issue 17 item 3).
    """
    from gaitdata.pipeline.fitting import population_offset_test
    from gaitdata.pipeline.models import adult_walking

    block = document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]
    points = adult_walking.walking_points()
    significant = 0
    for name, spec in block.items():
        if name.startswith("shoulder"):
            continue
        offset = spec["children_offset"]
        table = points["steps" if name.startswith("step") else "extrema"]
        hats = {"step_length_m": "step_length_hat", "step_frequency_steps_per_s": "step_frequency_hat"}
        column = hats.get(name, name)
        test = population_offset_test(table["speed_hat"], table[column], table["unit"], table["child"],
                                      degree=offset["degree"])
        assert offset["t"] == pytest.approx(test.t, rel=1e-6)
        assert offset["p_value"] == pytest.approx(test.p_value, rel=1e-6)
        assert offset["dof"] == table["unit"].nunique() - 1
        if offset["significant"]:
            significant += 1
            assert spec["children_support"].startswith("population term: the children's offset is significant"), name
        elif spec["children_support"].startswith("pooled"):
            assert "not significant" in spec["children_support"], name
        assert f"{offset['offset']:+.4g}" in spec["children_support"] and "SE" in spec["children_support"]
    assert significant >= 1


def test_every_interval_is_for_a_new_person(document):
    """Children's timing intervals use a between-child SD from the published event SDs, not the group means'
    scatter (issue 17 item 5: +-0.42 % for knee stance flexion timing held 12-65 % of children, not 95 %).
    """
    from gaitdata.pipeline.models.walking import TIMING_SD_EVENTS, _timing_sd
    from gaitdata.pipeline.sources import schwartz2008

    events = schwartz2008.cycle_events()
    published = events[events["event"].isin(TIMING_SD_EVENTS)]["sd_pct"]
    sd, dof = _timing_sd(schwartz2008.SPEED_GROUPS)
    assert published.min() <= sd <= published.max() and dof > 300
    for population, gaits in document["models"]["refit"]["populations"].items():
        for gait, block in gaits.items():
            for name, spec in block["parameters"].items():
                if "prediction" in spec:
                    assert spec["prediction"]["interval_for"] == "a new person", (population, gait, name)
    timing = document["models"]["refit"]["populations"]["child"]["walk"]["parameters"]["knee_stance_flexion_pct"]
    assert timing["prediction"]["residual_sd"] == pytest.approx(sd)
    assert "between-child SD of an extremum's timing" in timing["data"]


def test_leg_length_landmark_and_its_sensitivity_are_in_the_json(document):
    """One stated landmark, the rules, and how the values and the children's offset move with another landmark."""
    block = document["models"]["refit"]["leg_length_landmark"]
    assert "trochanter" in block["landmark"]
    rows = block["sensitivity"]["rows"]
    assert {r["landmark"] for r in rows} == {"trochanteric_height", "measured_leg_length", "hip_height"}
    rule = [r for r in rows if r["landmark"] == "trochanteric_height"]
    assert all(r["change_pct"] == 0.0 for r in rule)
    other = [r for r in rows if r["landmark"] != "trochanteric_height" and r["parameter"] == "step_length_m"]
    assert all(abs(r["change_pct"]) > 0.1 for r in other)
    assert document["models"]["refit"]["populations"]["adult"]["run"]["thin_base"].startswith("thin base")
    assert "5 adult men" in document["models"]["refit"]["populations"]["child"]["run"]["thin_base"]
