"""GaitModel.params: the published equations, the refit, domains and body size."""

from __future__ import annotations

import math
import re

import numpy as np
import pytest

from gaitdata import ExtrapolationWarning, GaitModel, InputValueError, SpeedDomainError


def table1(x):
    """Table 1 as printed, with X in m/s for steps and timing and cm/s for the joint ranges."""
    cm = 100 * x
    return {
        "step_length_m": 0.0067 * x**2 + 0.2306 * x + 0.3243,
        "step_frequency_steps_per_s": -0.439 * x**2 + 2.0605 * x + 0.1256,
        "hip_range_deg": 27.8 + 0.16 * cm,
        "knee_stance_range_deg": 1.25 + 0.135 * cm,
        "knee_swing_range_deg": 56.7 + 0.068 * cm,
        "hip_flexion_pct": 0.5298 * x**2 - 8.3022 * x + 103.87,
        "hip_extension_pct": 0.3272 * x**2 - 5.6556 * x + 57.385,
        "knee_stance_flexion_pct": 0.2116 * x**2 - 2.9312 * x + 43.213,
        "knee_stance_extension_pct": -1.0714 * x**2 + 5.4643 * x + 5.9857,
        "knee_swing_flexion_pct": -0.0994 * x**3 + 1.4069 * x**2 - 7.6479 * x + 79.323,
        "knee_swing_extension_pct": 0.2384 * x**2 - 2.5343 * x + 100.53,
    }


def table2(x):
    """Table 2 as printed (X in m/s)."""
    return {
        "step_length_m": 0.0047 * x**2 + 0.1931 * x + 0.3634,
        "step_frequency_steps_per_s": 0.0042 * x**3 - 0.1131 * x**2 + 0.9712 * x + 0.9902,
        "hip_flexion_deg": -1.47 * x**2 + 21.805 * x + 22.841,
        "hip_extension_deg": -0.6281 * x**2 + 8.1511 * x - 5.511,
        "knee_stance_flexion_deg": -7.2751 * x**2 + 44.511 * x - 22.937,
        "knee_stance_extension_deg": 1.5873 * x**2 + 3.0159 * x - 0.9048,
        "knee_swing_flexion_deg": -0.6648 * x**2 + 16.157 * x + 40.301,
        "knee_swing_extension_deg": -0.677 * x**2 + 10.798 * x - 6.439,
        "hip_flexion_pct": 0.5298 * x**2 - 8.3022 * x + 103.87,
        "knee_swing_flexion_pct": -0.0994 * x**3 + 1.4069 * x**2 - 7.6479 * x + 79.323,
    }


@pytest.mark.parametrize("speed", [0.6, 1.2, 1.39, 2.0, 2.4])
def test_yi2013_walking_gives_table1(model, speed):
    """The published set returns Table 1's printed equations at walking speeds."""
    p = model.params(speed, model="yi2013", gait="walk")
    for name, expected in table1(speed).items():
        assert p[name] == pytest.approx(expected, rel=1e-9), name
    # Table 1's % cycle equations were fitted to reads at 1.2 m/s and faster (issue 9, item 6).
    assert p.gait == "walk" and p.extrapolated is (speed < 1.2)
    assert all(name.endswith("_pct") for name in p.outside_data)


@pytest.mark.parametrize("speed", [3.2, 3.9, 4.3])
def test_yi2013_running_gives_table2(model, speed):
    """The published set returns Table 2's printed equations at running speeds."""
    p = model.params(speed, model="yi2013", gait="run")
    for name, expected in table2(speed).items():
        assert p[name] == pytest.approx(expected, rel=1e-9), name


def test_step_length_times_frequency_is_speed_in_the_refit(model):
    """The refit's step length x step frequency stays within 3 % of the speed."""
    lo, hi = model.speed_domain_mps(population="adult", gait="walk")
    speeds = np.linspace(lo, hi, 50)
    p = model.params(speeds)
    ratio = p["step_length_times_frequency_mps"] / speeds
    assert np.all(np.abs(ratio - 1) < 0.03)


def test_array_and_scalar_agree(model):
    """An array of speeds gives the same values as one call per speed."""
    speeds = np.array([0.8, 1.1, 1.4])
    many = model.params(speeds)
    for i, v in enumerate(speeds):
        one = model.params(float(v))
        assert many["step_length_m"][i] == pytest.approx(one["step_length_m"])


def test_refit_marks_parameters_taken_from_the_paper(coefficients_path):
    """A parameter the refit lacks comes from yi2013 and says so."""
    import copy
    import json

    from gaitdata import document as coefficient_file


    document = json.loads(coefficients_path.read_text(encoding="utf-8"))
    document = copy.deepcopy(document)
    del document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["hip_flexion_pct"]
    document["content_sha256"] = coefficient_file.content_hash(document)
    p = GaitModel(document, allow_unreleased_values=True).params(1.2)
    assert p.provenance["step_length_m"] == "refit"
    assert p.provenance["hip_flexion_pct"] == "yi2013 (published; not refitted)"
    assert p["hip_flexion_pct"] == pytest.approx(table1(1.2)["hip_flexion_pct"])


def test_ranges_follow_from_the_refit_extrema(model):
    """In the refit, thigh and knee ranges are derived from the extrema, not taken from the paper."""
    p = model.params(1.2)
    assert p.provenance["thigh_range_deg"] == "derived"
    assert p["thigh_range_deg"] == pytest.approx(p["hip_flexion_deg"] - p["hip_extension_deg"])
    assert p.provenance["knee_swing_range_deg"] == "derived"
    assert p["knee_swing_range_deg"] == pytest.approx(p["knee_swing_flexion_deg"] - p["knee_stance_extension_deg"])


def test_hip_joint_range_is_not_confused_with_the_thigh_range(model):
    """Table 1's hip range is thigh to pelvis (Öberg 1994); the refit has no such fit and says so."""
    p = model.params(1.2)
    assert p.provenance["hip_range_deg"] == "yi2013 (published; not refitted)"
    assert p["hip_range_deg"] == pytest.approx(27.8 + 0.16 * 120)


def test_adult_walking_angles_come_from_adults(model):
    """Adult walking extrema are fitted to adults (Schreiber 2019), the children's support stated in the file."""
    p = model.params(1.39)
    assert p.provenance["knee_swing_flexion_deg"] == "refit"
    spec = model.document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["knee_swing_flexion_deg"]
    assert "schreiber2019" in spec["sources"] and "children" in spec["children_support"]
    assert p.provenance["step_length_m"] == "refit"


def test_published_values_carry_their_errata(model):
    """yi2013 values with audit errata name them in their provenance."""
    p = model.params(1.2, model="yi2013")
    assert "labels.table1.knee_stance_swap" in p.provenance["knee_stance_flexion_pct"]
    assert p.provenance["hip_range_deg"] == "yi2013"


@pytest.mark.parametrize("speed", [0.1, 3.0, 12.0])
def test_speed_outside_domain_names_speed_and_domain(model, speed):
    """Out-of-domain speeds raise with the speed and the valid range in the message."""
    with pytest.raises(SpeedDomainError, match=rf"speed {speed:g} m/s .* domain \d"):
        model.params(speed, gait="walk")


def test_extrapolate_warns_and_flags(model):
    """extrapolate=True evaluates outside the domain, warns, and flags the result."""
    with pytest.warns(ExtrapolationWarning):
        p = model.params(2.4, gait="walk", extrapolate=True)
    assert p.extrapolated is True
    assert math.isfinite(p["step_length_m"])


@pytest.mark.parametrize("bad", [float("nan"), float("inf"), -1.0, 0.0, "fast", None])
def test_bad_speeds_are_refused(model, bad):
    """NaN, infinite, negative, zero and non-numeric speeds raise InputValueError."""
    with pytest.raises(InputValueError, match="speed"):
        model.params(bad)


def test_unknown_choices_are_refused(model):
    """Unknown population, gait and model names list what is valid."""
    with pytest.raises(InputValueError, match="adult, child"):
        model.params(1.2, population="robot")
    with pytest.raises(InputValueError, match="auto, walk, run"):
        model.params(1.2, gait="hop")
    with pytest.raises(InputValueError, match="refit, yi2013"):
        model.params(1.2, model="best")


def test_dynamic_similarity_of_body_size(model):
    """A leg 1.5 times as long at sqrt(1.5) times the speed has 1.5 times the step, the same angles."""
    a = model.params(1.0, model="yi2013", leg_length_m=0.8)
    b = model.params(1.0 * math.sqrt(1.5), model="yi2013", leg_length_m=1.2)
    assert b["step_length_m"] == pytest.approx(1.5 * a["step_length_m"])
    assert b["step_frequency_steps_per_s"] == pytest.approx(a["step_frequency_steps_per_s"] / math.sqrt(1.5))
    assert b["hip_range_deg"] == pytest.approx(a["hip_range_deg"])


def test_reference_height_gives_reference_values(model):
    """Asking for the paper's 169 cm adult changes nothing."""
    a = model.params(1.2, model="yi2013")
    b = model.params(1.2, model="yi2013", height_cm=169)
    assert b["step_length_m"] == pytest.approx(a["step_length_m"])


def test_auto_gait_walks_then_runs_in_the_published_set(model):
    """yi2013 auto: walk up to 2.4 m/s, run from 3.2 m/s; between them no data."""
    assert model.params(2.4, model="yi2013").gait == "walk"
    assert model.params(3.5, model="yi2013").gait == "run"
    with pytest.raises(SpeedDomainError, match="run model's domain 3.2-9"):
        model.params(2.8, model="yi2013")


def test_default_load_reads_the_packaged_file():
    """GaitModel.load() without a path finds the shipped coefficients."""
    assert "refit" in GaitModel.load().model_sets


def test_child_running_is_labelled_as_scaled_adult_running(model):
    """Child running has no data of its own: every value says it is scaled adult running."""
    p = model.params(2.5, population="child")
    assert p.gait == "run"
    assert all("scaled" in p.provenance[name] and "no child running data" in p.provenance[name]
               for name in p if p.provenance[name] != "derived")
    assert "no child running data" in model.derived_gait_note(population="child", gait="run")
    assert model.derived_gait_note(population="child", gait="walk") is None


def test_child_running_equals_adult_running_at_the_same_dimensionless_speed(model):
    """Dynamic similarity: same angles, and step length in proportion to leg length."""
    child, adult = 0.572, 0.8957
    v_child = 2.5
    v_adult = v_child * math.sqrt(adult / child)
    c = model.params(v_child, population="child", leg_length_m=child)
    a = model.params(v_adult, population="adult", leg_length_m=adult)
    assert c["knee_swing_flexion_deg"] == pytest.approx(a["knee_swing_flexion_deg"])
    assert c["step_length_m"] / child == pytest.approx(a["step_length_m"] / adult)


@pytest.mark.parametrize("size", [dict(height_cm=0), dict(height_cm=-5), dict(height_cm=20),
                                  dict(height_cm=float("nan")), dict(leg_length_m=1e300),
                                  dict(leg_length_m=float("nan")), dict(leg_length_m="long")])
def test_implausible_body_sizes_are_refused(model, size):
    """Zero, negative, NaN, absurd or non-numeric heights and leg lengths name the valid range."""
    with pytest.raises(InputValueError, match="height|leg length"):
        model.params(1.0, extrapolate=True, **size)


def _extrapolated(model, speed, **options):
    """Params with extrapolate=True, or None where gaitdata refuses the speed (SpeedDomainError)."""
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore", ExtrapolationWarning)
        try:
            return model.params(speed, extrapolate=True, **options)
        except SpeedDomainError:
            return None


@pytest.mark.parametrize("speed, options", [(0.01, dict(gait="run")), (0.02, {}), (0.3, dict(gait="run")),
                                            (0.2, dict(population="child", gait="walk"))])
def test_extrapolation_is_bounded_below_too(model, speed, options):
    """Issue 16 item 6: the 1.5x rule at the low end, as domain bottom / 1.5 (a ratio of dimensionless speeds).

    `params --speed 0.01 --gait run --extrapolate` printed a step length of -0.106 m; now one line says the bound.
    """
    with pytest.raises(SpeedDomainError, match=r"below what gaitdata extrapolates: at least the bottom of the .* "
                                               r"domain / 1.5"):
        model.params(speed, extrapolate=True, **options)
    lo, _ = model.speed_domain_mps(population=options.get("population", "adult"),
                                   gait=options.get("gait", "walk"))
    assert speed < lo / 1.5


@pytest.mark.parametrize("model_set, population, gait", [("refit", "adult", "walk"), ("refit", "adult", "run"),
                                                         ("refit", "child", "walk"), ("refit", "child", "run"),
                                                         ("yi2013", "adult", "walk"), ("yi2013", "adult", "run")])
def test_no_extrapolated_value_breaks_a_physical_relation(model, model_set, population, gait):
    """Issue 16 item 6 / issue 17 item 6: every extrapolated answer is physical, or refused.

    Over 1.5 x below and above the domain: step length and frequency positive with their product
    within 3 % of the speed, angles within -90..180 deg; for the refit, the swing peak above the
    stance peak, each peak above the troughs beside it, and the knee's timing in its order round the
    cycle. Checked here independently of the code that refuses.
    """
    lo, hi = model.speed_domain_mps(population=population, gait=gait, model_set=model_set)
    answered = 0
    for speed in np.concatenate([np.linspace(lo / 1.5, lo, 40, endpoint=False), np.linspace(hi, 1.5 * hi, 41)[1:]]):
        p = _extrapolated(model, float(speed), population=population, gait=gait, model_set=model_set)
        if p is None:
            continue
        answered += 1
        step, frequency = p["step_length_m"], p["step_frequency_steps_per_s"]
        assert step > 0 and frequency > 0 and abs(step * frequency / speed - 1) <= 0.03, speed
        assert all(-90 <= p[n] <= 180 for n in p if n.endswith("_deg")), speed
        if model_set == "refit":
            assert p["knee_swing_flexion_deg"] > p["knee_stance_flexion_deg"], speed
            assert p["hip_flexion_deg"] > p["hip_extension_deg"], speed
            for peak in ("knee_stance_flexion_deg", "knee_swing_flexion_deg"):
                for trough in ("knee_stance_extension_deg", "knee_swing_extension_deg"):
                    assert p[peak] > p[trough], (speed, peak, trough)
            times = [p[f"knee_{n}_pct"] % 100 for n in ("stance_flexion", "stance_extension", "swing_flexion",
                                                        "swing_extension")]
            assert sum((b - a) % 100 for a, b in zip(times, times[1:] + times[:1])) == pytest.approx(100), speed
    if model_set == "refit":
        assert answered > 0  # extrapolation still answers where the model stays physical


def test_the_unphysical_extrapolations_of_issue_17_are_refused(model):
    """Issue 17 item 6: running at 0.3 m/s (a 0.035 m step) and walking at 3.3 m/s (271 steps/min, less swing than
    stance knee flexion) are refused, each in one line naming what breaks and where the model holds.
    """
    with pytest.raises(SpeedDomainError, match="below what gaitdata extrapolates"):
        model.params(0.3, gait="run", extrapolate=True)
    with pytest.raises(SpeedDomainError) as walking:
        model.params(3.3, gait="walk", extrapolate=True)
    message = str(walking.value)
    broken = ("not above knee_stance_flexion_deg" in message and "knee_swing_flexion_deg" in message) or (
        "step length x step frequency" in message and "within 3 %" in message)
    assert broken and "breaks a physical relation" in message, message
    walk_lo, _ = model.speed_domain_mps(gait="walk")
    assert f"keeps them from {walk_lo:.3g} to" in message and "\n" not in message
    with pytest.raises(SpeedDomainError, match=r"step length x step frequency .* within 3 %"):
        model.params(1.5, gait="run", extrapolate=True)
    assert model.params(2.3, gait="walk", extrapolate=True).extrapolated   # close to the domain: still answered


@pytest.mark.parametrize("speeds, fragment", [
    (np.ma.array([0.8, 1.2], mask=[True, False]), "has masked (missing) entries"),
    (np.ma.masked, "is masked"),
    (np.timedelta64(1, "s"), "is not a real number"),
    (10 ** 400, "too large for a number"),
    ([1.0, [1.2, 1.3]], "is not a number or a 1-d sequence of numbers"),
    (__import__("datetime").timedelta(seconds=1), "is not a real number"),
], ids=["masked", "ma.masked", "timedelta64", "10**400", "ragged", "timedelta"])
def test_odd_python_values_are_one_clear_error(model, speeds, fragment):
    """Issue 16 item 13: masked arrays (wrong values before), time spans, 10**400, ragged lists: InputValueError."""
    with pytest.raises(InputValueError, match=re.escape(fragment)):
        model.params(speeds)


def test_a_masked_array_without_masked_entries_is_its_data(model):
    """Issue 16 item 13: an unmasked masked array gives exactly the plain array's values."""
    speeds = [0.8, 1.2]
    masked = model.params(np.ma.array(speeds, mask=[False, False]))
    plain = model.params(np.array(speeds))
    np.testing.assert_array_equal(masked["step_length_m"], plain["step_length_m"])


def test_params_inside_the_walk_run_band_are_the_planned_blend(model):
    """Inside the walk -> run band `params` gives the planner's blend, with its weight, as the planned cycle moves
    (issue 17 item 1: it printed the walk while the legs moved 62 % running).
    """
    from gaitdata import trajectory as tr

    lo, hi = model.transition_band_mps(population="adult", leg_length_m=model.leg_length_m(height_cm=180))
    speed = 0.5 * (lo + hi)
    p = model.params(speed, height_cm=180)
    assert p.gait == "walk+run" and 0.2 < p.run_weight < 0.8
    walk, run = model.params(speed, height_cm=180, gait="walk"), model.params(speed, height_cm=180, gait="run")
    cycle = tr.plan_cycle(model, speed, points=20001, height_cm=180)
    knee, hip = np.asarray(cycle["knee_deg"]), np.asarray(cycle["hip_deg"])
    assert knee.max() == pytest.approx(p["knee_swing_flexion_deg"], abs=0.1)
    assert hip.max() == pytest.approx(p["hip_flexion_deg"], abs=0.1) and hip.min() == pytest.approx(
        p["hip_extension_deg"], abs=0.1)
    assert abs(knee.max() - walk["knee_swing_flexion_deg"]) > 0.5   # not the walk's any more
    w = p.run_weight
    assert p["knee_swing_flexion_deg"] == pytest.approx((1 - w) * walk["knee_swing_flexion_deg"]
                                                        + w * run["knee_swing_flexion_deg"], abs=1e-9)
    low, high = p.prediction_intervals["knee_swing_flexion_deg"]
    assert low < p["knee_swing_flexion_deg"] < high
    assert p.to_dict()["run_weight"] == pytest.approx(w) and p.to_dict()["gait"] == "walk+run"
    # arrays: the band's speeds blended, the others as before
    many = model.params([lo - 0.1, speed, hi + 0.1], height_cm=180)
    assert list(many.gait) == ["walk", "walk+run", "run"]
    assert many.run_weight.tolist() == pytest.approx([0.0, w, 1.0])
    assert many["knee_swing_flexion_deg"][1] == pytest.approx(p["knee_swing_flexion_deg"], abs=1e-9)
    # an explicit gait is never blended
    assert model.params(speed, height_cm=180, gait="walk")["knee_swing_flexion_deg"] == walk["knee_swing_flexion_deg"]


def test_auto_gait_walks_at_the_top_of_the_walking_domain_and_runs_above(model):
    """choose_gait: the walking domain's top speed itself (within rounding) walks, a speed 1e-9 above it runs."""
    _, top = model.speed_domain_mps(population="adult", gait="walk")
    assert list(model.choose_gait([top, top * (1 + 1e-13), top * (1 + 1e-9)])) == ["walk", "walk", "run"]


def test_the_published_set_s_notes_name_its_errata(model):
    """gait_notes of the yi2013 set name the audit findings recorded as errata of its equations."""
    notes = model.gait_notes(population="adult", gait="walk", model_set="yi2013")
    errata = [n for n in notes if "published equations with errata" in n]
    assert len(errata) == 1 and "units.table1.speed_unit" in errata[0] and "gaitdata audit" in errata[0]


def test_only_parameters_whose_data_cover_less_than_the_domain_are_narrower():
    """Of data domains 0.5-2, 0.8-2, 0.5-1.5 and none in a 0.5-2 m/s block, the second and third are the narrower."""
    from gaitdata.model import _narrower_domains

    found = _narrower_domains((0.5, 2.0), ["a", "b", "c", "d"], [(0.5, 2.0), (0.8, 2.0), (0.5, 1.5), None])
    assert found == (("b", 0.8, 2.0), ("c", 0.5, 1.5))
