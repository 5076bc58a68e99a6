"""Coefficient files whose values are not a release's, on the command line: `--allow-unreleased-values` and its note.

In-process and small (a 0.2 s trajectory, the 1.2 m/s sizing), so that the wheel's run on the oldest numpy
runs these lines cheaply (tests/runtime/oldest_numpy.json); the whole story, every output of it, is
tests/runtime/cli/test_hostile_inputs.py::test_unreleased_values_are_accepted_with_the_flag_and_every_output_says_so.
"""

from __future__ import annotations

import contextlib
import io
import json
import sys
from pathlib import Path

import pytest

from gaitdata import document
from gaitdata.cli import main

COEFFICIENTS = Path(__file__).resolve().parents[3] / "data" / "fitted" / "gaitdata-coefficients.json"
NOTE = "differ from release"


def _run(argv: list[str]) -> tuple[int, str, str]:
    """``gaitdata ARGV`` in this process: exit status, stdout, stderr."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(argv)
        except SystemExit as exc:
            status = exc.code if isinstance(exc.code, int) else 2
    return status, out.getvalue(), err.getvalue()


@pytest.fixture
def unreleased(tmp_path) -> Path:
    """The committed file with one coefficient edited and its content hash recomputed: valid, not a release's values."""
    data = json.loads(COEFFICIENTS.read_text(encoding="utf-8"))
    data["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["step_length_m"]["coefficients"][0] += 1e-3
    data["content_sha256"] = document.content_hash(data)
    path = tmp_path / "local refit.json"
    path.write_bytes(document.canonical_bytes(data))
    return path


def test_validate_without_the_pipeline_checks_structure_and_hash_and_takes_unreleased_values_only_when_asked(
        unreleased, monkeypatch):
    """As from the wheel (no pipeline, no JSON Schema): the flag accepts the file with a warning; without it, refused.

    The printed line says what was checked, "structure and hash", as validate's description promises where
    the pipeline extra is missing.
    """
    for name in ("gaitdata.pipeline", "gaitdata.pipeline.export"):    # importing them fails, as from the wheel
        monkeypatch.setitem(sys.modules, name, None)
    status, stdout, err = _run(["validate", str(unreleased), "--allow-unreleased-values"])
    assert status == 0, err
    assert f"{unreleased}: valid gaitdata-coefficients" in stdout and "(structure and hash checked)" in stdout
    assert err.startswith("gaitdata: warning: ") and NOTE in err
    status, stdout, err = _run(["validate", str(unreleased)])
    assert status == 1 and stdout == "" and err.startswith("gaitdata: error: ") and NOTE in err
    assert len(err.strip().splitlines()) == 1, err


def test_the_sizing_json_and_the_trajectory_say_the_values_are_not_a_release(unreleased, tmp_path):
    """`motors --json` carries the note as ``coefficients_values_note``; `trajectory` warns on stderr and in the CSV."""
    flag = ["--coefficients", str(unreleased), "--allow-unreleased-values"]
    status, stdout, err = _run(["motors", "--speed", "1.2", "--json", *flag])
    assert status == 0, err
    assert NOTE in json.loads(stdout)["coefficients_values_note"]
    assert f"gaitdata: warning: coefficient file {unreleased}: " in err and NOTE in err
    out = tmp_path / "t.csv"
    status, _, err = _run(["trajectory", "--speed", "1.2", "--duration", "0.2", "--rate", "20", "--out", str(out),
                           *flag])
    assert status == 0 and NOTE in err, err
    first = out.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# gaitdata: warning: ") and NOTE in first
    status, _, err = _run(["motors", "--speed", "1.2", "--json", "--coefficients", str(unreleased)])
    assert status == 1 and NOTE in err and len(err.strip().splitlines()) == 1, err
