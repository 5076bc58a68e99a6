"""Coefficient files whose values are not a release's, on the command line: `--allow-unreleased-values` and its note.

In-process and small (a 0.2 s trajectory, the 1.2 m/s sizing), so that the wheel's run on the oldest numpy
runs these lines cheaply (tests/runtime/oldest_numpy.json); the whole story, every output of it, is
tests/runtime/cli/test_hostile_inputs.py::test_unreleased_values_are_accepted_with_the_flag_and_every_output_says_so
(both use tests/runtime/cli/conftest.py's ``unreleased`` file).
"""

from __future__ import annotations

import json
import sys

from gaitdata.cli import main

NOTE = "differ from release"


def test_validate_without_the_pipeline_checks_structure_and_hash_and_takes_unreleased_values_only_when_asked(
        unreleased, monkeypatch, capsys):
    """As from the wheel (no pipeline, no JSON Schema): the flag accepts the file with a warning; without it, refused.

    The printed line says what was checked, "structure and hash", as validate's description promises where
    the pipeline extra is missing.
    """
    for name in ("gaitdata.pipeline", "gaitdata.pipeline.export"):    # importing them fails, as from the wheel
        monkeypatch.setitem(sys.modules, name, None)
    status = main(["validate", str(unreleased), "--allow-unreleased-values"])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert f"{unreleased}: valid gaitdata-coefficients" in out and "(structure and hash checked)" in out
    assert err.startswith("gaitdata: warning: ") and NOTE in err
    status = main(["validate", str(unreleased)])
    out, err = capsys.readouterr()
    assert status == 1 and out == "" and err.startswith("gaitdata: error: ") and NOTE in err
    assert len(err.strip().splitlines()) == 1, err


def test_the_sizing_json_and_the_trajectory_say_the_values_are_not_a_release(unreleased, tmp_path, capsys):
    """`motors --json` carries the note as ``coefficients_values_note``; `trajectory` warns on stderr and in the CSV."""
    flag = ["--coefficients", str(unreleased), "--allow-unreleased-values"]
    status = main(["motors", "--speed", "1.2", "--json", *flag])
    out, err = capsys.readouterr()
    assert status == 0, err
    assert NOTE in json.loads(out)["coefficients_values_note"]
    assert f"gaitdata: warning: coefficient file {unreleased}: " in err and NOTE in err
    csv = tmp_path / "t.csv"
    status = main(["trajectory", "--speed", "1.2", "--duration", "0.2", "--rate", "20", "--out", str(csv), *flag])
    err = capsys.readouterr().err
    assert status == 0 and NOTE in err, err
    first = csv.read_text(encoding="utf-8").splitlines()[0]
    assert first.startswith("# gaitdata: warning: ") and NOTE in first
    status = main(["motors", "--speed", "1.2", "--json", "--coefficients", str(unreleased)])
    err = capsys.readouterr().err
    assert status == 1 and NOTE in err and len(err.strip().splitlines()) == 1, err
