"""``gaitdata scenario``, ``gaitdata motors`` and the trajectory's motion options: one command per preset,
limits that act, rate-independent verdicts, one-line errors (issue 8 items 3, 7, 13).
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitdata import scenarios as sc
from gaitdata import trajectory as tr
from gaitdata.cli import main
from gaitdata.scaling import trapezoid


def _run(capsys, *args):
    status = main(list(args))
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def _one_error(capsys, *args) -> str:
    status, out, err = _run(capsys, *args)
    lines = [line for line in err.splitlines() if line.strip()]
    assert status != 0 and len(lines) == 1 and lines[0].startswith("gaitdata: error: "), err
    assert "Traceback" not in err
    return lines[0]


def test_scenario_list_and_show(capsys):
    status, out, _ = _run(capsys, "scenario", "list", "--json")
    rows = json.loads(out)
    assert status == 0 and [r["name"] for r in rows] == [p.name for p in sc.presets()]
    child = next(r for r in rows if r["name"] == "euroncap-cpnco")
    assert child["gait"] == "walks" and child["protocol_gait_word"] == "running" and child["height_m"] == 1.154
    status, out, _ = _run(capsys, "scenario", "show", "S8.3.3")
    assert status == 0 and "gaitdata's choice" in out and "CFR127" in out


@pytest.mark.parametrize("name", [p.name for p in sc.presets()])
def test_every_preset_runs_with_one_command(capsys, tmp_path, name):
    out = tmp_path / f"{name}.csv"
    status, stdout, err = _run(capsys, "scenario", "run", name, "--rate", "200", "--out", str(out))
    assert status == 0, err
    assert stdout.startswith(f"wrote {out}: ") and f"preset {name}" in stdout
    values = np.loadtxt(out, delimiter=",", skiprows=1)
    assert values.shape[1] == len(tr.COLUMNS) and np.isfinite(values).all()
    assert values[-1, tr.COLUMNS.index("speed_mps")] == 0.0
    assert "gaitdata: note: " in err and "gaitdata's choice" in err


def test_scenario_run_options(capsys, tmp_path):
    out = tmp_path / "cpnc.csv"
    status, _, err = _run(capsys, "scenario", "run", "CPNC", "--rate", "100", "--out", str(out), "--check",
                          "--lead", "right", "--safe-stop-at", "3")
    assert status == 0, err
    checks = json.loads(err.strip().splitlines()[-1])
    assert checks["still_when_standing"] is True
    assert "the right leg swings first" in err and "safe stop at t = 3.000 s" in err
    assert "an explicit run (gait='run', --gait run) is refused: the running data start at" in err
    line = _one_error(capsys, "scenario", "run", "CPNC", "--gait", "run")
    assert "outside the refit child run model's domain" in line
    assert "unknown scenario 'nope'" in _one_error(capsys, "scenario", "run", "nope")


def test_scenario_run_and_trajectory_take_the_causal_band_window(model, capsys, tmp_path):
    """``--band-window causal``: the library's causal plan, said in the sidecar; a bad value is one usage line."""
    out = tmp_path / "cpfa.csv"
    status, _, err = _run(capsys, "scenario", "run", "CPFA", "--rate", "100", "--band-window", "causal",
                          "--metadata", "sidecar", "--out", str(out))
    assert status == 0, err
    document = json.loads((tmp_path / "cpfa.csv.json").read_text(encoding="utf-8"))
    assert document["plan"]["band_window"] == "causal" and document["options"]["band_window"] == "causal"
    preset = sc.get_preset("CPFA")
    profile, phases = preset.profile()
    request = preset.plan_request(gait=None, model=model, extrapolate=False).replace(band_window="causal")
    planned = tr.plan_trajectory(model, profile, 100.0, duration_s=phases["duration_s"], request=request)
    written = np.loadtxt(out, delimiter=",", skiprows=1)
    assert np.abs(written[:, 3:] - planned.to_numpy()[:, 3:]).max() <= 1e-6     # the CSV's 6 decimals
    with pytest.raises(SystemExit) as usage:      # argparse's own refusal: exit 2, one line
        main(["trajectory", "--speed", "2.2", "--duration", "1", "--rate", "10", "--band-window", "ahead"])
    lines = [line for line in capsys.readouterr().err.splitlines() if line.strip()]
    assert usage.value.code == 2 and len(lines) == 1 and lines[0].startswith("gaitdata: error: ")
    assert "--band-window: invalid choice: 'ahead' (choose from 'centred', 'causal')" in lines[0]


def test_trajectory_start_and_stop_distances(capsys, tmp_path):
    out = tmp_path / "walk.csv"
    status, _, err = _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "8", "--rate", "500",
                          "--start-distance-m", "1", "--stop-distance-m", "1.5", "--out", str(out))
    assert status == 0, err
    values = np.loadtxt(out, delimiter=",", skiprows=1)
    speed, time_s = values[:, 2], values[:, 0]
    assert speed[0] == 0.0 and speed.max() == pytest.approx(5 / 3.6)
    reached = int(np.argmax(np.isclose(speed, 5 / 3.6, atol=1e-9)))
    assert trapezoid(speed[:reached + 1], time_s[:reached + 1]) <= 1.0 + 5 / 3.6 / 500
    assert "start from standing to 1.389 m/s over 1 m" in err and "starts from standing" in err
    assert "shape a constant speed" in _one_error(capsys, "trajectory", "--speed-profile", str(out), "--rate", "10",
                                                  "--start-distance-m", "1")


def test_strict_verdict_does_not_depend_on_the_rate(capsys, tmp_path):
    """Before, `--strict` passed at 100 Hz and failed at 1 kHz for the same stop (the limit check
    differentiated the output samples); the check now sizes at its own rate.
    """
    profile = tmp_path / "stop.csv"
    profile.write_text("time_s,speed_mps\n0,1.389\n2,1.389\n2.5,0\n3,0\n")
    from gaitdata import GaitModel
    from gaitdata import trajectory as tr

    # a limit just under the stop's sized peak: exceeded, whatever the output rate
    peak = tr.motor_sizing(GaitModel.load(), tr.read_speed_profile(profile), duration_s=3.0).peak("accel_dps2")[1]
    verdicts = []
    for rate in ("100", "1000"):
        status = main(["trajectory", "--speed-profile", str(profile), "--rate", rate, "--max-accel-dps2",
                       f"{0.98 * peak:.1f}", "--strict", "--out", str(tmp_path / f"{rate}.csv")])
        err = capsys.readouterr().err
        verdicts.append((status, "motor limit(s) exceeded" in err))
    assert verdicts[0] == verdicts[1] == (1, True)


def test_limit_scale_says_what_and_by_how_much(capsys, tmp_path):
    out = tmp_path / "scaled.csv"
    status, _, err = _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "3", "--rate", "200",
                          "--max-velocity-dps", "knee=300", "--limit", "scale", "--strict", "--out", str(out))
    assert status == 0, err
    assert "motor limits: the amplitude of every joint scaled by" in err and "fits its limit 300 deg/s" in err
    status, _, err = _run(capsys, "trajectory", "--speed-kmh", "5", "--duration", "3", "--rate", "200",
                          "--max-velocity-dps", "300", "--limit", "scale", "--limit-by", "cadence", "--out", str(out))
    assert status == 0 and "the cadence slowed to" in err
    assert "--limit scale needs" in _one_error(capsys, "trajectory", "--speed", "1", "--duration", "1", "--rate", "10",
                                                "--limit", "scale")
    assert "joint 'elbow' is not known" in _one_error(capsys, "trajectory", "--speed", "1", "--duration", "1",
                                                       "--rate", "10", "--max-velocity-dps", "elbow=3")


def test_motors_command(capsys, tmp_path):
    out = tmp_path / "motors.json"
    status, stdout, err = _run(capsys, "motors", "--scenario", "CPFA", "--inertia-kgm2", "knee=0.05", "--out", str(out))
    assert status == 0, err
    assert "motor sizing, preset euroncap-cpfa, at 4000 Hz" in stdout and "blend" in stdout
    data = json.loads(out.read_text())
    knee = next(r for r in data["rows"] if r["joint"] == "knee_left" and r["phase"] == "all")
    assert knee["peak_torque_nm"] > 0 and data["rate_hz"] == 4000.0
    csv = tmp_path / "motors.csv"
    status, _, _ = _run(capsys, "motors", "--speed-kmh", "5", "--out", str(csv), "--json")
    assert status == 0 and csv.read_text().splitlines()[0].startswith("joint,phase,duration_s,peak_velocity_dps")
    # the figures do not depend on the rate at which the setpoints are written: there is none here,
    # and the sizing rate itself changes them by well under 1 %
    rows = {}
    for rate in ("2000", "8000"):
        status, stdout, _ = _run(capsys, "motors", "--speed-kmh", "5", "--rate", rate, "--json")
        rows[rate] = next(r for r in json.loads(stdout)["rows"] if r["joint"] == "knee_left" and r["phase"] == "all")
    assert rows["2000"]["peak_accel_dps2"] == pytest.approx(rows["8000"]["peak_accel_dps2"], rel=5e-3)
    assert "give a .csv or .json file" in _one_error(capsys, "motors", "--speed", "1", "--out", str(tmp_path / "x.txt"))


@pytest.mark.parametrize("args, fragment", [
    (("--speed", "1.2", "--duration", "1e308", "--rate", "1e308"), "more samples than a float can count"),
    (("--extrapolate", "--speed", "1e308", "--duration", "1", "--rate", "10"), "does not extrapolate that far"),
    (("--extrapolate", "--speed", "1e6", "--duration", "1", "--rate", "10"), "does not extrapolate that far"),
    (("--shoulder-factor", "1e308", "--speed", "1", "--duration", "1", "--rate", "10"),
     "shoulder factor 1e+308 is above"),
    (("--shoulder-factor", "1000", "--speed", "1", "--duration", "1", "--rate", "10"), "shoulder factor 1000 is above"),
])
def test_issue_8_cases_are_one_line(capsys, args, fragment):
    assert fragment in _one_error(capsys, "trajectory", *args)


def test_issue_8_profile_files_are_one_line(capsys, tmp_path):
    cases = {
        "huge_time.csv": ("time_s,speed_mps\n0,1\n1e308,1\n", "more samples than a float can count"),
        "digits.csv": ("time_s,speed_mps\n0,1\n1," + "1" * 400 + "\n", "too large for a number"),
        "units.csv": ("time_s,speed_mps,speed_kmh\n0,1,9\n1,1,9\n", "disagree in data row 1"),
        "twice.csv": ("time_s,speed_mps,time_s\n0,1,0\n1,1,1\n", "names column time_s more than once"),
        "step.csv": ("time_s,speed_mps\n0,0\n0.0000001,2\n", "the legs would jump"),
    }
    for name, (text, fragment) in cases.items():
        path = tmp_path / name
        path.write_text(text)
        assert fragment in _one_error(capsys, "trajectory", "--speed-profile", str(path), "--rate", "100")
    assert "is a directory; give a CSV file" in _one_error(capsys, "trajectory", "--speed-profile", str(tmp_path),
                                                          "--rate", "100")


def test_scenario_run_writes_an_osi_trace_beside_the_csv(capsys, tmp_path):
    """Issue 19 item 3: `scenario run --osi-trace` writes the run's GroundTruth messages at --osi-rate."""
    from gaitdata.exports.osi_trace import read_osi_trace

    csv, osi = tmp_path / "cpna.csv", tmp_path / "cpna.osi"
    status, _, err = _run(capsys, "scenario", "run", "CPNA", "--rate", "100", "--out", str(csv),
                          "--osi-trace", str(osi), "--osi-rate", "25")
    assert status == 0, err
    rows = np.loadtxt(csv, delimiter=",", skiprows=1, ndmin=2)
    messages = read_osi_trace(osi)
    assert len(messages) == len(range(0, len(rows), 4))   # 25 of every 100 samples
    pedestrian = messages[-1].moving_object[0]
    assert pedestrian.base.dimension.height == pytest.approx(1.8)
    speed = rows[::4, tr.COLUMNS.index("speed_mps")]
    velocity = [m.moving_object[0].base.velocity for m in messages]
    # the CSV's digits limit the agreement
    np.testing.assert_allclose(np.hypot([v.x for v in velocity], [v.y for v in velocity]), speed, atol=1e-6)
    assert f"wrote {osi}: OSI GroundTruth trace of preset euroncap-cpna (25 Hz" in err
    assert "--osi-trace FILE.osi" in _one_error(capsys, "scenario", "run", "CPNA", "--osi-rate", "25")
    assert "name one file" in _one_error(capsys, "scenario", "run", "CPNA", "--out", str(csv), "--osi-trace", str(csv))
