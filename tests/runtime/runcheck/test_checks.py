"""``gaitdata scenario check``: logs made by the controller, with injected faults, each found; a clean run passes.

The logs are what a mannequin driven by `GaitController` (its speed filter off: the legs then follow
the carrier exactly, so a clean log meets the 0.1 s standing rule) records while its carrier runs a
preset's speed profile, at 100 Hz; faults are injected into copies (issue 19 item 4).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitdata import scenarios as sc
from gaitdata.cli import main
from gaitdata.errors import ScenarioFileError
from gaitdata.runcheck import check_recorded_run, read_run_log

pytestmark = pytest.mark.filterwarnings("ignore::gaitdata.errors.ExtrapolationWarning")
DT = 0.01  # the conftest logs' sample interval, s


def _write_csv(path, log: dict, names=None) -> None:
    names = names or {k: k for k in log}
    keys = list(log)
    with open(path, "w", encoding="utf-8") as handle:
        handle.write("# recorded by a test\n" + ",".join(names[k] for k in keys) + "\n")
        for i in range(len(log["time_s"])):
            handle.write(",".join(f"{log[k][i]:.6f}" for k in keys) + "\n")


def _verdict(model, tmp_path, log, name, **options):
    path = tmp_path / "run.csv"
    _write_csv(path, log)
    verdict = check_recorded_run(read_run_log(path), sc.get_preset(name), model=model, speed_filter_hz=None, **options)
    return verdict, {r.id: r for r in verdict.requirements}


def test_a_clean_run_passes(model, controller_log, tmp_path):
    """The controller's own log of CPNA meets every requirement, with the numbers measured."""
    verdict, rows = _verdict(model, tmp_path, controller_log("CPNA"), "CPNA")
    assert verdict.passed, [vars(r) for r in verdict.requirements if not r.passed]
    assert rows["speed_reached"].measured <= 1.0 + 1.39 * DT and rows["speed_held"].measured < 1e-3
    assert 0 <= rows["legs_start"].measured <= 0.5 and rows["legs_stop"].measured <= 0.1
    assert rows["angles_knee_right"].measured < 1e-3  # the plan is the controller over the measured speed


def test_late_stop_is_found(model, controller_log, tmp_path):
    """Legs that keep swinging half a second after the carrier stops fail legs_stop (and follow no plan)."""
    log = controller_log("CPNA")
    stop = int(np.flatnonzero(log["speed_mps"] > 1e-4)[-1])
    for joint in ("hip_left", "hip_right", "knee_left", "knee_right"):
        angles = log[f"{joint}_deg"]
        angles[stop:stop + 50] = angles[stop - 50:stop]
    verdict, rows = _verdict(model, tmp_path, log, "CPNA")
    assert not rows["legs_stop"].passed and rows["legs_stop"].measured > 0.3
    assert rows["legs_start"].passed and rows["speed_held"].passed and not verdict.passed


def test_moving_arms_are_found(model, controller_log, tmp_path):
    """FMVSS keeps the arms still: a 10 deg arm swing fails arms_still and the shoulders' plan."""
    log = controller_log("S8.3.1")
    log["shoulder_left_deg"] = log["shoulder_left_deg"] + 10 * np.sin(2 * np.pi * log["time_s"])
    verdict, rows = _verdict(model, tmp_path, log, "S8.3.1")
    assert not rows["arms_still"].passed and rows["arms_still"].measured == pytest.approx(10, abs=0.1)
    assert not rows["angles_shoulder_left"].passed and rows["angles_shoulder_right"].passed
    assert rows["legs_stop"].passed and rows["speed_held"].passed


def test_speed_out_of_tolerance_is_found(model, controller_log, tmp_path):
    """A carrier 0.4 km/h fast in the steady phase fails Euro NCAP's +-0.2 km/h, passes with +-0.4 (FMVSS)."""
    log = controller_log("CPNA")
    steady = np.abs(log["speed_mps"] - 5 / 3.6) < 1e-9
    log["speed_mps"] = np.where(steady, (5 + 0.35) / 3.6, log["speed_mps"])
    _, rows = _verdict(model, tmp_path, log, "CPNA")
    assert not rows["speed_held"].passed and rows["speed_held"].measured == pytest.approx(0.35, abs=1e-4)
    assert rows["speed_held"].limit == pytest.approx(0.2)
    _, rows = _verdict(model, tmp_path, log, "CPNA", tolerance_kmh=0.4)
    assert rows["speed_held"].passed


def test_a_dropout_is_found(model, controller_log, tmp_path):
    """0.3 s of samples missing, and a NaN, fail log_complete with the longest gap measured."""
    log = controller_log("CPNA")
    keep = np.ones(len(log["time_s"]), dtype=bool)
    keep[300:330] = False
    log = {k: v[keep] for k, v in log.items()}
    log["knee_left_deg"][500] = np.nan
    _, rows = _verdict(model, tmp_path, log, "CPNA")
    assert not rows["log_complete"].passed and rows["log_complete"].measured == pytest.approx(0.31, abs=1e-6)
    assert "1 missing" in rows["log_complete"].note


def test_stationary_legs_still(model, controller_log, tmp_path):
    """A stationary scenario: legs still passes at rest and fails when a leg twitches."""
    log = controller_log("S8.4")
    verdict, rows = _verdict(model, tmp_path, log, "S8.4")
    assert verdict.passed and "legs_still" in rows and "speed_held" not in rows
    log["knee_right_deg"] = log["knee_right_deg"] + np.where(log["time_s"] > 2, 3.0, 0.0)
    _, rows = _verdict(model, tmp_path, log, "S8.4")
    assert not rows["legs_still"].passed and rows["legs_still"].measured == pytest.approx(3.0)


def test_cli_fails_with_status_3_and_reads_distance(model, controller_log, tmp_path, capsys):
    """A failing run exits 3; a log with the carrier's distance instead of its speed is read."""
    log = controller_log("CPNA")
    distance = np.concatenate([[0.0], np.cumsum(0.5 * (log["speed_mps"][1:] + log["speed_mps"][:-1]) * DT)])
    log = {"time_s": log["time_s"], "distance_m": distance,
           **{k: v for k, v in log.items() if k.endswith("_deg")}}
    log["hip_left_deg"] = log["hip_left_deg"] + 3.0          # a hip logged 3 deg off: the run fails
    path = tmp_path / "distance.csv"
    _write_csv(path, log)
    status = main(["scenario", "check", str(path), "--scenario", "CPNA", "--json"])
    document = json.loads(capsys.readouterr().out)
    assert status in (0, 3) and any("distance" in n for n in document["notes"])
    rows = {r["id"]: r for r in document["requirements"]}
    assert rows["speed_reached"]["passed"]  # the speed from the distance reaches 5 km/h in time
    assert not rows["angles_hip_left"]["passed"]  # (unfiltered and tracked controllers agree: the 3 deg fails)
    assert status == 3


def test_unreadable_logs_are_one_line(tmp_path):
    """No carrier channel, a non-number, or no time: one line naming it."""
    path = tmp_path / "bad.csv"
    path.write_text("time_s,hip_left_deg\n0,1\n0.01,2\n0.02,3\n")
    with pytest.raises(ScenarioFileError, match="no carrier channel"):
        read_run_log(path)
    path.write_text("time_s,speed_mps\n0,x\n0.01,2\n0.02,3\n")
    with pytest.raises(ScenarioFileError, match="line 2, column speed_mps: 'x' is not a number"):
        read_run_log(path)
