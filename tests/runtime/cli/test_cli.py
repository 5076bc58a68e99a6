"""The command line: answers, and one clear line and a non-zero exit for every bad input.

The commands run in this process through `main` (what the console script and ``python -m gaitdata`` call), which
is what they check; two tests run ``python -m gaitdata`` itself: the exit status a process gives is main's, and
the shipped file validates as its own command (which imports jsonschema its own way).
"""

from __future__ import annotations

import contextlib
import io
import json
import subprocess
import sys
from pathlib import Path
from types import SimpleNamespace

import pytest

from gaitdata.cli import main

REPO = Path(__file__).resolve().parents[3]


def run(*args):
    """``gaitdata ARGS`` in this process: its exit status (``returncode``), ``stdout`` and ``stderr``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(args))
        except SystemExit as exc:  # argparse's own usage errors
            status = exc.code if isinstance(exc.code, int) else 2
    return SimpleNamespace(returncode=status, stdout=out.getvalue(), stderr=err.getvalue())


def run_in_a_process(*args):
    """``python -m gaitdata ARGS`` in a process of its own."""
    return subprocess.run([sys.executable, "-m", "gaitdata", *args], capture_output=True, text=True, timeout=120)


def assert_clean_error(result, *fragments):
    assert result.returncode in (1, 2), (result.returncode, result.stderr)
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.strip().splitlines() if line]
    assert len(lines) == 1, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_a_process_exits_with_the_status_main_gives(tmp_path):
    """``python -m gaitdata``: a usage error exits 2, a missing file 1, each one line on stderr, nothing on stdout."""
    missing = str(tmp_path / "missing.json")
    for args, status, fragment in ((("params", "--speed", "fast"), 2, "not a number"),
                                   (("params", "--speed", "1.2", "--coefficients", missing), 1, "not found")):
        result = run_in_a_process(*args)
        assert result.returncode == status == run(*args).returncode, result.stderr
        assert_clean_error(result, fragment)
        assert result.stdout == ""


def test_params_yi2013_json_gives_table1_at_1_2():
    """`params --speed 1.2 --model yi2013 --json` prints Table 1's values."""
    result = run("params", "--speed", "1.2", "--model", "yi2013", "--json")
    assert result.returncode == 0, result.stderr
    values = json.loads(result.stdout)["values"]
    assert values["step_length_m"] == pytest.approx(0.0067 * 1.44 + 0.2306 * 1.2 + 0.3243)
    assert values["step_frequency_steps_per_s"] == pytest.approx(-0.439 * 1.44 + 2.0605 * 1.2 + 0.1256)
    assert values["hip_range_deg"] == pytest.approx(27.8 + 0.16 * 120)


def test_params_at_8_kmh_print_the_planned_blend_and_its_weight():
    """8 km/h for a 1.80 m adult lies in the walk -> run band: `params` and `--json` give the blend the planner
    moves the legs through and say its weight (issue 17 item 1: they printed the walk).
    """
    from gaitdata import GaitModel

    expected = GaitModel.load().params(8 / 3.6, height_cm=180)
    assert expected.gait == "walk+run"
    text = run("params", "--speed-kmh", "8", "--height-cm", "180")
    assert text.returncode == 0, text.stderr
    assert f"walk+run (the planner's walk -> run blend, run weight {expected.run_weight:.3f})" in text.stdout
    result = run("params", "--speed-kmh", "8", "--height-cm", "180", "--json")
    payload = json.loads(result.stdout)
    assert payload["gait"] == "walk+run" and payload["run_weight"] == pytest.approx(expected.run_weight)
    assert payload["values"]["knee_swing_flexion_deg"] == pytest.approx(expected["knee_swing_flexion_deg"])


def test_speed_kmh_is_converted():
    """5 km/h is 1.3889 m/s."""
    result = run("params", "--speed-kmh", "5", "--json")
    assert result.returncode == 0, result.stderr
    assert json.loads(result.stdout)["speed_mps"] == pytest.approx(5 / 3.6)


@pytest.mark.parametrize(
    "speed, fragment",
    [("-1", "not positive"), ("0", "not positive"), ("nan", "not a finite number"),
     ("inf", "not a finite number"), ("fast", "not a number"), ("30", "outside")],
)
def test_bad_speeds_give_one_line_and_non_zero_exit(speed, fragment):
    """Negative, zero, NaN, infinite, non-numeric and out-of-domain speeds."""
    assert_clean_error(run("params", "--speed", speed), speed if speed != "30" else "30 m/s", fragment)


def test_out_of_domain_names_the_domain():
    """The message gives the valid range."""
    assert_clean_error(run("params", "--speed", "3", "--gait", "walk"), "domain", "m/s")


@pytest.mark.parametrize(
    "content, fragment",
    [(None, "not found"), (b"", "empty"), (b"{\"format\": \"gaitdata-coeff", "not valid JSON"),
     (b"[1, 2]", "expected a JSON object"), (b"\xff\xfe", "not UTF-8")],
)
def test_bad_coefficient_files(tmp_path, content, fragment):
    """Missing, empty, truncated, non-object and binary files are refused by validate and params."""
    path = tmp_path / "c.json"
    if content is not None:
        path.write_bytes(content)
    assert_clean_error(run("validate", str(path)), fragment)
    assert_clean_error(run("params", "--speed", "1.2", "--coefficients", str(path)), fragment)


def test_tampered_and_wrong_version_files(tmp_path):
    """A hand-edited value or a future major schema version is refused."""
    document = json.loads((REPO / "data/fitted/gaitdata-coefficients.json").read_text())
    document["values_version"] = "9.9.9"
    path = tmp_path / "tampered.json"
    path.write_text(json.dumps(document))
    assert_clean_error(run("validate", str(path)), "content hash mismatch")
    document["schema_version"] = "7.0.0"
    path.write_text(json.dumps(document))
    assert_clean_error(run("validate", str(path)), "schema_version '7.0.0' is not supported")


def test_validate_accepts_the_committed_file():
    """The shipped file validates, as its own command (``python -m gaitdata validate``)."""
    result = run_in_a_process("validate", str(REPO / "data/fitted/gaitdata-coefficients.json"))
    assert result.returncode == 0, result.stderr
    assert "valid" in result.stdout


def test_published_set_has_no_children():
    """Asking the paper's equations for a child says what they cover and where children are."""
    assert_clean_error(run("params", "--speed", "1.2", "--model", "yi2013", "--population", "child"),
                       "no child model", "adult (walk, run)", "refit")


@pytest.mark.parametrize("flag, value, fragment", [("--height-cm", "0", "valid: 50-250 cm"),
                                                   ("--leg-length-m", "nan", "valid: 0.25-1.35 m")])
def test_implausible_body_size_on_the_command_line(flag, value, fragment):
    """Body sizes outside the sanity bounds get one line naming the valid range."""
    assert_clean_error(run("params", "--speed", "1.2", flag, value), fragment)
