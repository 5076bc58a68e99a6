"""Issue 16's defects of the command line, as a lab's script or an adversary meets them: one line, or the answer."""

from __future__ import annotations

import contextlib
import io
import json
import os
import shutil
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

from gaitdata.cli import main

REPO = Path(__file__).resolve().parents[3]
COEFFICIENTS = REPO / "data" / "fitted" / "gaitdata-coefficients.json"


def run(argv: list[str]) -> tuple[int, str, str]:
    """``gaitdata ARGV`` in this process: exit status, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else 2
    return status, out.getvalue(), err.getvalue()


def assert_one_error(status: int, err: str, *fragments: str, exit_status: int | None = None) -> str:
    """Exit 1 or 2 and exactly one ``gaitdata: error:`` line, the last, holding every fragment."""
    assert status in ((1, 2) if exit_status is None else (exit_status,)), (status, err)
    assert "Traceback" not in err and "internal error" not in err, err
    errors = [line for line in err.splitlines() if line.startswith("gaitdata: error: ")]
    assert len(errors) == 1 and err.strip().splitlines()[-1] == errors[0], err
    for fragment in fragments:
        assert fragment in errors[0], errors[0]
    return errors[0]


def _profile(tmp_path: Path) -> Path:
    path = tmp_path / "p.csv"
    path.write_text("time_s,speed_mps\n0,0\n0.5,0\n1.9,1.389\n3,1.389\n", encoding="utf-8")
    return path


def _alias(source: Path, how: str) -> Path:
    """``source`` itself, a symbolic link to it or a hard link to it."""
    if how == "same":
        return source
    alias = source.with_name(f"{how}-{source.name}")
    if how == "symlink":
        alias.symlink_to(source)
    else:
        os.link(source, alias)
    return alias


@pytest.mark.parametrize("how", ["same", "symlink", "hardlink"])
def test_an_output_that_is_an_input_is_refused(tmp_path, how):
    """Item 15: `--out` naming the speed profile or the coefficient file (also by a link) is refused; both stay."""
    profile = _profile(tmp_path)
    coefficients = tmp_path / "c.json"
    shutil.copyfile(COEFFICIENTS, coefficients)
    before = profile.read_bytes(), coefficients.read_bytes()
    reads = ["--coefficients", str(coefficients)]
    cases = [(["trajectory", "--speed-profile", str(profile), "--rate", "50", *reads], profile),
             (["trajectory", "--speed-profile", str(profile), "--rate", "50", *reads, "--format", "csv"], coefficients),
             (["motors", "--speed-profile", str(profile), *reads], profile),
             (["table", "--format", "csv", *reads], coefficients),
             (["scenario", "run", "CPNA", "--rate", "50", *reads], coefficients)]
    for argv, source in cases:
        out = _alias(source, how)
        status, _, err = run(argv + ["--out", str(out)])
        assert_one_error(status, err, "destroy the input", exit_status=2)
        if out != source:
            out.unlink()
    assert (profile.read_bytes(), coefficients.read_bytes()) == before


def test_a_sidecar_or_stride_table_onto_an_input_is_refused(tmp_path):
    """Item 15: the files written beside --out (the sidecar JSON, the table's stride CSV) are outputs too."""
    coefficients = tmp_path / "t.json"
    shutil.copyfile(COEFFICIENTS, coefficients)
    stride = tmp_path / "x.stride.csv"
    stride.symlink_to(coefficients)
    before = coefficients.read_bytes()
    status, _, err = run(["trajectory", "--speed", "1", "--duration", "1", "--rate", "10", "--coefficients",
                          str(coefficients), "--metadata", "sidecar", "--out", str(tmp_path / "t")])
    assert_one_error(status, err, "--metadata sidecar", "destroy the input", exit_status=2)
    status, _, err = run(["table", "--coefficients", str(coefficients), "--out", str(tmp_path / "x.csv")])
    assert_one_error(status, err, "stride", "destroy the input", exit_status=2)
    assert coefficients.read_bytes() == before and not (tmp_path / "x.csv").exists()


@pytest.mark.parametrize("signum, status, word", [(signal.SIGHUP, 129, "hung up"), (signal.SIGTERM, 143, "terminated")])
def test_a_hangup_while_writing_is_handled_like_sigterm(tmp_path, signum, status, word):
    """Item 18: SIGHUP (a closed terminal) during a long write: exit 129, one line, no temporary file, old file kept."""
    out = tmp_path / "long.csv"
    out.write_text("previous\n")
    child = subprocess.Popen([sys.executable, "-m", "gaitdata", "trajectory", "--speed", "1.39", "--duration", "20000",
                              "--rate", "1000", "--out", str(out)], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                             text=True)
    deadline = time.monotonic() + 120
    while not [p for p in tmp_path.iterdir() if p.suffix == ".tmp" and p.stat().st_size > 0] \
            and time.monotonic() < deadline and child.poll() is None:
        time.sleep(0.05)
    assert child.poll() is None, child.communicate()
    child.send_signal(signum)
    _, err = child.communicate(timeout=60)
    assert child.returncode == status, err
    assert err.strip().splitlines()[-1] == f"gaitdata: {word}; files already written are left as they were", err
    assert sorted(p.name for p in tmp_path.iterdir()) == ["long.csv"] and out.read_text() == "previous\n"


def test_a_non_ascii_out_with_an_ascii_stdout_is_written_and_said(tmp_path):
    """Item 20: `--out café.csv` with an ASCII stdout: the file is written, exit 0, the name printed escaped."""
    out = tmp_path / "café.csv"
    done = subprocess.run([sys.executable, "-m", "gaitdata", "trajectory", "--speed", "1.2", "--duration", "0.1",
                           "--rate", "20", "--out", str(out)], capture_output=True,
                          env={**os.environ, "PYTHONIOENCODING": "ascii"}, timeout=120)
    assert done.returncode == 0, done.stderr
    assert out.read_text(encoding="utf-8").startswith("time_s,phase,")
    assert b"caf\\xe9.csv" in done.stdout and b"internal error" not in done.stderr


@pytest.mark.parametrize("flag, text", [("--height-cm", "1_80"), ("--leg-length-m", "0_9"), ("--height-cm", "True")])
def test_underscore_numbers_are_refused_in_body_sizes(flag, text):
    """Item 22: `--height-cm 1_80` is not 180 (Python's underscore literal): one line, exit 2."""
    status, _, err = run(["params", "--speed", "1.2", flag, text])
    assert_one_error(status, err, flag, repr(text), exit_status=2)


def test_a_safe_stop_before_the_speed_is_reached_is_checked(tmp_path):
    """Item 9: `scenario run CPNA --safe-stop-at 0.5 --check` (before the target moves): exit 0, checks say null."""
    status, _, err = run(["scenario", "run", "CPNA", "--rate", "200", "--safe-stop-at", "0.5", "--check",
                          "--out", str(tmp_path / "s.csv")])
    assert status == 0, err
    checks = json.loads(err.strip().splitlines()[-1])
    assert checks["reach_distance_m"] is None and checks["max_speed_error_kmh"] is None
    assert checks["still_when_standing"] is True
    status, _, err = run(["scenario", "run", "CPNA", "--rate", "200", "--safe-stop-at", "1.8", "--check",
                          "--out", str(tmp_path / "s.csv")])
    assert status == 0, err


@pytest.mark.parametrize("argv", [["trajectory", "--speed", "1.2", "--duration", "5", "--rate", "100"],
                                  ["motors", "--speed", "1.2", "--duration", "5"], ["motors", "--speed", "1.2"]])
def test_a_safe_stop_at_a_constant_speed_is_planned(tmp_path, argv):
    """Item 9: `--safe-stop-at` with a constant `--speed` failed with a false "give a duration"."""
    out = ["--out", str(tmp_path / "a.csv")] if argv[0] == "trajectory" else []
    status, stdout, err = run(argv + ["--safe-stop-at", "2"] + out)
    assert status == 0, err
    assert "safe stop at t = 2.000 s: standing after" in err
    if argv[0] == "trajectory":
        rows = (tmp_path / "a.csv").read_text().splitlines()
        assert rows[-1].split(",")[2] == "0.000000" and rows[-1].split(",")[3:] == ["0.000000"] * 6


@pytest.fixture
def unreleased(tmp_path) -> Path:
    """A coefficient file whose values differ from its release (one coefficient edited, the hash recomputed)."""
    from gaitdata import document

    data = json.loads(COEFFICIENTS.read_text(encoding="utf-8"))
    data["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["step_length_m"]["coefficients"][0] += 1e-3
    data["content_sha256"] = document.content_hash(data)
    path = tmp_path / "local refit.json"
    path.write_bytes(document.canonical_bytes(data))
    return path


def test_unreleased_values_are_accepted_with_the_flag_and_every_output_says_so(tmp_path, unreleased):
    """Item 11: `validate --allow-unreleased-values` accepts the file (with a warning) as its help says; the
    trajectory CSV without --metadata, and the motors CSV and JSON, carry the note.
    """
    status, stdout, err = run(["validate", str(unreleased), "--allow-unreleased-values"])
    assert status == 0 and "valid gaitdata-coefficients" in stdout and "differ from release" in err, err
    assert_one_error(*run(["validate", str(unreleased)])[::2], "differ from release")
    flag = ["--coefficients", str(unreleased), "--allow-unreleased-values"]
    status, _, err = run(["trajectory", "--speed", "1.2", "--duration", "0.2", "--rate", "20", "--out",
                          str(tmp_path / "t.csv"), *flag])
    assert status == 0, err
    first = (tmp_path / "t.csv").read_text().splitlines()[0]
    assert first.startswith("# gaitdata: warning: ") and "differ from release" in first
    for name in ("m.csv", "m.json"):
        status, stdout, err = run(["motors", "--speed", "1.2", "--out", str(tmp_path / name), *flag])
        assert status == 0, err
        assert "differ from release" in (tmp_path / name).read_text()
    status, stdout, _ = run(["motors", "--speed", "1.2", "--json", *flag])
    assert "differ from release" in json.loads(stdout)["coefficients_values_note"]
    status, _, err = run(["trajectory", "--speed", "1.2", "--duration", "0.2", "--rate", "20", "--out",
                          str(tmp_path / "plain.csv")])
    assert (tmp_path / "plain.csv").read_text().startswith("time_s,phase,")   # a release's values: as always


@pytest.mark.parametrize("rate", ["5", "10", "199"])
def test_a_sizing_rate_that_does_not_resolve_the_motion_is_refused(rate):
    """Item 12: `motors --rate 5` underestimated the knee's peak velocity by 48 % silently: refused with the floor."""
    status, _, err = run(["motors", "--speed", "1.39", "--rate", rate])
    assert_one_error(status, err, f"sizing rate {rate} Hz does not resolve the motion", ">= 200 Hz", exit_status=2)


def test_the_lowest_sizing_rate_gives_the_peaks_within_one_percent():
    """Item 12: at the floor (200 Hz) the knee's peaks lie within 1 % of those at 16 kHz, walking and running."""
    for speed in ("1.39", "4.9"):
        peaks = {}
        for rate in ("200", "16000"):
            status, stdout, err = run(["motors", "--speed", speed, "--rate", rate, "--json"])
            assert status == 0, err
            rows = json.loads(stdout)["rows"]
            peaks[rate] = next(r for r in rows if r["joint"] == "knee_left" and r["phase"] == "all")
        for key in ("peak_velocity_dps", "peak_accel_dps2"):
            assert peaks["200"][key] == pytest.approx(peaks["16000"][key], rel=0.01), (speed, key)


@pytest.mark.parametrize("tolerance", ["1e-9", "1e-5"])
def test_a_table_tolerance_below_the_floor_is_refused_before_anything_is_built(tmp_path, tolerance):
    """Item 3: `table --tolerance-deg 1e-9` grew to 23 GiB: refused in one line, nothing written."""
    status, _, err = run(["table", "--tolerance-deg", tolerance, "--out", str(tmp_path / "t.csv")])
    assert_one_error(status, err, f"tolerance {float(tolerance):g} deg is finer than 0.0001 deg", exit_status=2)
    assert list(tmp_path.iterdir()) == []


def test_a_table_beyond_the_node_cap_is_refused_while_refining(monkeypatch):
    """Item 3: the grid is capped (speed x phase nodes), checked before each refinement samples the planner."""
    from gaitdata import GaitModel
    from gaitdata.controller import table

    model = GaitModel.load()
    monkeypatch.setattr(table, "MAX_TABLE_CELLS", 300 * 16)
    with pytest.raises(table.InputValueError, match=r"at least \d+ speeds x 16 phases = \d+ nodes .* at most 4800"):
        table.build_table(model, phase_points=16, tolerance_deg=1e-4)
    assert table.build_table(model, phase_points=16, tolerance_deg=0.05).speeds_mps.size * 16 <= 4800


def _warning_lines(err: str) -> list[str]:
    lines = [line for line in err.splitlines() if line.strip()]
    assert all(line.startswith("gaitdata: ") for line in lines), err   # no source path, no code line
    assert ".py:" not in err and "Warning:" not in err.replace("gaitdata: warning:", ""), err
    return [line for line in lines if line.startswith("gaitdata: warning: ")]


@pytest.mark.parametrize("argv", [
    ["table", "--format", "csv", "--phase-points", "16", "--tolerance-deg", "0.1"],
    ["scenario", "run", "CPFA", "--rate", "100", "--safe-stop-at", "3"],
    ["trajectory", "--speed", "0.6", "--duration", "3", "--rate", "100", "--safe-stop-at", "1"],
])
def test_every_warning_is_one_line_said_once(tmp_path, argv):
    """Item 21: `table`, `scenario run` and a safe stop printed raw Python warnings (path, code line), the same
    one up to 17 times: now each is one `gaitdata: warning:` line, said once.

    The table is a coarse one (0.25 CPU-s; the default took 2.3, most of it checking the finer table's error):
    its build raises the warning the default's raises, once too, and the command says the same line.
    """
    status, _, err = run(argv + ["--out", str(tmp_path / "out.csv")])
    assert status == 0, err
    said = _warning_lines(err)
    assert said and len(said) == len(set(said)), err


def test_warnings_name_only_parameters_the_output_uses(tmp_path):
    """Item 21: with the paper's shoulder rule the measured arm's parameters are not used: no warning about them."""
    status, _, err = run(["trajectory", "--speed", "0.6", "--duration", "1", "--rate", "50", "--shoulder", "paper",
                          "--out", str(tmp_path / "a.csv")])
    assert status == 0 and "shoulder_gain_ratio" not in err, err
    status, _, err = run(["trajectory", "--speed", "0.6", "--duration", "1", "--rate", "50", "--out",
                          str(tmp_path / "a.csv")])
    assert status == 0 and "shoulder_gain_ratio" in err, err   # the measured arm: its data begin at 0.91 m/s


def test_a_safe_stop_of_a_preset_with_still_arms(tmp_path):
    """Found by the fuzz (item 9's surface): an FMVSS preset keeps the arms still, so their own peak is 0 deg/s;
    the safe stop took it for a motor limit of 0 deg/s and refused the run. A still joint has no limit.
    """
    status, _, err = run(["scenario", "run", "S8.3.1", "--rate", "50", "--safe-stop-at", "4.28", "--out",
                          str(tmp_path / "s.csv")])
    assert status == 0, err
    assert "within the limits (the run's own peaks)" in err
    rows = (tmp_path / "s.csv").read_text().splitlines()[1:]
    assert all(float(cell) == 0.0 for row in rows for cell in row.split(",")[7:])   # the arms stay still
