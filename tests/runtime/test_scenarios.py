"""Scenario presets (issue 10): numbers from the data file, and a test per preset of what the protocols ask."""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitdata import scenarios as sc
from gaitdata import trajectory as tr
from gaitdata.errors import CoefficientFileError, InputValueError

NAMES = [p.name for p in sc.presets()]


@pytest.fixture(scope="module")
def data():
    return sc.read_scenarios()


def test_the_presets_are_the_data_files_rows(data):
    """Every scenario of data/raw/protocols is a preset; speeds, distances, heights are the file's."""
    rows = {row["scenario_id"]: row for row in data["scenarios"]}
    assert NAMES == list(rows) and len(NAMES) == 13
    for preset in sc.presets():
        row = rows[preset.name]
        assert preset.speed_mps == row["speed_mps"] and preset.acceleration_distance_m == row["acceleration_distance_m"]
        assert preset.target_class == row["target_class"]
        if row["target_height_m"] is not None:
            assert preset.height_m == row["target_height_m"] and "implementation's catalog" in preset.height_source
        else:  # FMVSS: the same target as Euro NCAP's of that class, said to be gaitdata's choice
            same = next(r for r in data["scenarios"] if r["target_class"] == row["target_class"]
                        and r["target_height_m"] is not None)
            assert preset.height_m == same["target_height_m"] and "gaitdata's choice" in preset.height_source
        assert preset.shoulder_factor == (0.0 if row["arms_move"] is False else 1.0)
    assert sc.get_preset("cpnc").name == "euroncap-cpnco" and sc.get_preset("S8.3.2").name == "fmvss127-crossing-left"
    with pytest.raises(InputValueError, match="unknown scenario 'cpzz'; valid: euroncap-cpna"):
        sc.get_preset("cpzz")


@pytest.mark.parametrize("name", NAMES)
def test_preset_meets_its_protocol(model, name):
    """Reaches the speed within the protocol distance (the samples' speed integrated), holds it within
    the tolerance, legs still wherever it stands, arms still for FMVSS, joint velocity continuous, and
    the peak acceleration within 5 % at 100 Hz, 1 kHz and 10 kHz.
    """
    preset = sc.get_preset(name)
    runs = {rate: sc.run_preset(model, preset, rate_hz=rate) for rate in (100, 1000, 10000)}
    checks = sc.check_run(runs[1000])
    if preset.moving:
        assert checks["reach_distance_m"] <= preset.acceleration_distance_m + preset.speed_mps / 1000.0
        assert checks["max_speed_error_kmh"] <= checks["tolerance_kmh"]
    else:
        assert (runs[1000].trajectory.speed_mps == 0).all()
    assert checks["still_when_standing"]
    assert (runs[1000].trajectory.speed_mps[:int(0.5 * 1000)] == 0).all() or not preset.moving
    if preset.protocol.startswith("FMVSS"):
        assert checks["arms_still"] is True
    assert checks["max_velocity_step_dps"] <= checks["velocity_step_bound_dps"]
    peaks = [max(tr.motor_requirements(run.trajectory).table["peak_accel_dps2"]) for run in runs.values()]
    if preset.moving:
        assert max(peaks) <= 1.05 * min(peaks), peaks
    else:
        assert peaks == [0.0, 0.0, 0.0]


def test_the_child_walks_though_the_protocol_says_running(model):
    """Euro NCAP's CPNCO child target 'running' at 5 km/h: below the walk -> run Froude number; the preset
    walks and says so; an explicit run is refused: it never reaches the running domain and its start from
    standing passes below it (issue 16 item 4), with extrapolation too (at most down to the domain's
    bottom / 1.5, item 6).
    """
    run = sc.run_preset(model, "CPNC")
    assert run.trajectory.plan["gaits_used"] == ["walk"]
    note = next(n for n in run.notes if "Froude number" in n)
    leg = model.leg_length_m(population="child", height_cm=115.4)
    speed_hat = (5 / 3.6) / (9.80665 * leg) ** 0.5
    assert speed_hat ** 2 < sc.WALK_RUN_FROUDE
    assert f"dimensionless speed {speed_hat:.2f}" in note and "the preset walks" in note
    assert "the protocol says 'running', the data say walk" in note
    for extrapolate in (False, True):
        with pytest.raises(InputValueError, match="standing.*outside the refit child run model's domain"):
            sc.run_preset(model, "CPNC", gait="run", extrapolate=extrapolate)


def test_the_8_kmh_presets_run_by_the_froude_number(model):
    """CPFA and FMVSS S8.3.2 (8 km/h, 1.80 m) are above the walk -> run Froude number 0.5: they run, and their
    start from standing walks below the running domain without --extrapolate (issue 17 item 1).
    """
    for name in ("CPFA", "S8.3.2"):
        preset = sc.get_preset(name)
        froude, leg = sc.froude_number(model, preset)
        assert froude == pytest.approx(preset.speed_mps ** 2 / (9.80665 * leg)) and froude > sc.WALK_RUN_FROUDE
        assert sc.preset_gait(model, preset) == "run"
        run = sc.run_preset(model, preset)
        assert run.trajectory.plan["gaits_used"] == ["walk", "run"]
        assert any("the preset runs" in n for n in run.notes)
        assert any("gait run: below the running model's lowest speed" in n for n in run.notes)
        steady = run.trajectory.speed_mps == preset.speed_mps
        explicit = sc.run_preset(model, preset, gait="run")        # the same, asked for: no extrapolation needed
        np.testing.assert_allclose(explicit.trajectory["knee_right_deg"], run.trajectory["knee_right_deg"])
        assert steady.any()
    assert sc.preset_gait(model, sc.get_preset("CPNA")) == "auto"   # 5 km/h adult: Fr 0.21, walks


def test_the_readme_states_the_presets_froude_numbers_as_computed(model):
    """The README's Froude numbers and dimensionless speeds of the 8 km/h adult and the Euro NCAP child are the
    model's (issue 17 item 9: the README said 0.57 where the scenario computed 0.59).
    """
    from pathlib import Path

    readme = " ".join((Path(__file__).resolve().parents[2] / "README.md").read_text(encoding="utf-8").split())
    for name, words in (("CPFA", "1.80 m adult at 8 km/h has"), ("CPNCO", "1.154 m child at 5 km/h has")):
        froude, _ = sc.froude_number(model, sc.get_preset(name))
        assert f"{words} Froude number {froude:.2f} (dimensionless speed {froude ** 0.5:.2f})" in readme
    child = sc.get_preset("CPNCO")
    leg = model.leg_length_m(population="child", gait="run", height_cm=child.height_m * 100)
    run_lo, _ = model.speed_domain_mps(population="child", gait="run", leg_length_m=leg)
    assert f"start at {run_lo:.2f} m/s for that size" in readme   # why the child's explicit run is refused


@pytest.mark.parametrize("name", ["CPNA", "CPFA", "CPNCO", "S8.3.2"])
def test_scenario_show_prints_the_planned_steady_cycle(model, name):
    """What `scenario show` prints for the steady phase is the planned steady cycle's extrema (within 0.1 deg)."""
    preset = sc.get_preset(name)
    params = sc.steady_parameters(model, preset)
    options = preset.plan_options(model=model)
    cycle = tr.plan_cycle(model, preset.speed_mps, points=20001, population=options["population"],
                          height_cm=options["height_cm"], gait=options["gait"])
    for joint, peak, trough in (("hip", "hip_flexion_deg", "hip_extension_deg"),
                                ("knee", "knee_swing_flexion_deg", "knee_swing_extension_deg")):
        angles = np.asarray(cycle[f"{joint}_deg"])
        assert angles.max() == pytest.approx(params[peak], abs=0.1), (name, peak)
        if joint == "hip":
            assert angles.min() == pytest.approx(params[trough], abs=0.1), (name, trough)
    stride = tr.stride_frequency_hz(model, preset.speed_mps, population=options["population"],
                                    height_cm=options["height_cm"], gait=options["gait"])
    assert 2.0 * stride == pytest.approx(params["step_frequency_steps_per_s"], rel=1e-9)


def test_notes_state_every_choice(model):
    for preset in sc.presets():
        text = " ".join(preset.notes)
        if preset.moving:
            assert "steady phase" in text and "gaitdata's choice" in text and "S-curve" in text
        if preset.shoulder_factor == 0:
            assert "arms still" in text


def test_steady_phase_rule(model):
    """Crossing: the start offset minus the start plus the margin, at the speed; along the path: fixed."""
    cpna = sc.get_preset("CPNA")
    offset = cpna.record["start_lateral_distance_m"]
    assert cpna.steady_s == pytest.approx((offset - cpna.acceleration_distance_m + sc.CROSSING_MARGIN_M)
                                          / cpna.speed_mps)
    assert sc.get_preset("CPLA").steady_s == sc.LONGITUDINAL_STEADY_S
    profile, phases = cpna.profile()
    assert phases["duration_s"] == pytest.approx(cpna.duration_s)
    travelled = profile.distance_at(phases["steady_s"][1]) - profile.distance_at(phases["start_s"][0])
    assert travelled == pytest.approx(offset + sc.CROSSING_MARGIN_M)


def test_safe_stop_in_a_preset(model):
    run = sc.run_preset(model, "CPNA", safe_stop_at_s=3.0)
    assert run.stop.ok and run.trajectory.speed_mps[-1] == 0.0
    assert any(n.startswith("safe stop at t = 3.000 s: standing after") for n in run.notes)


def test_report_data_for_every_preset(model):
    """`scenario_report` gives the report page what it shows (profile, angles, motor figures, notes)."""
    report = sc.scenario_report(model, "fmvss127-crossing-left", rate_hz=100)
    assert set(report) == {"preset", "notes", "phases", "trajectory", "sizing", "checks"}
    assert report["trajectory"].plan["rate_hz"] == 100
    assert {row["phase"] for row in report["sizing"].table.rows()} >= {"steady", "start", "stop", "blend"}
    assert report["checks"]["arms_still"] is True


def test_a_tampered_presets_file_is_refused(tmp_path):
    document = json.loads(sc.default_path().read_text(encoding="utf-8"))
    document["scenarios"][0]["speed_kmh"] = 50
    path = tmp_path / sc.SCENARIOS_FILENAME
    path.write_text(json.dumps(document), encoding="utf-8")
    with pytest.raises(CoefficientFileError, match="content_sha256 does not match"):
        sc.read_scenarios(path)
    path.write_text('{"format": "gaitdata-scenarios", "x": NaN}', encoding="utf-8")
    with pytest.raises(CoefficientFileError, match="cannot be read"):
        sc.read_scenarios(path)
    with pytest.raises(CoefficientFileError, match="cannot be read"):
        sc.read_scenarios(tmp_path / "absent.json")
