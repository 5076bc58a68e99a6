"""``gaitdata scenario from-xosc``: the runs of a published file, listed and planned; one-line errors (issue 19)."""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np
import pytest

from gaitdata.cli import main

pytestmark = pytest.mark.filterwarnings("ignore::gaitdata.errors.ExtrapolationWarning")
NCAP = Path(__file__).resolve().parents[4] / "shared" / "data" / "openscenario-ncap" / "OpenSCENARIO" / "NCAP"
CPNA_VARIATION = NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPNA.xosc"


def _run(capsys, *args):
    status = main([str(a) for a in args])
    captured = capsys.readouterr()
    return status, captured.out, captured.err


def test_json_lists_every_run_with_its_numbers(capsys):
    """``--json``: run, protocol id, target, height, speed, distance to reach it, path length, per run."""
    status, out, _ = _run(capsys, "scenario", "from-xosc", CPNA_VARIATION, "--json")
    rows = json.loads(out)
    assert status == 0 and len(rows) == 36
    keys = {"run", "protocol_id", "target", "height_m", "speed_kmh", "reach_distance_m", "path_length_m"}
    assert keys <= set(rows[0]) and rows[2]["run"] == "CPNA#3" and rows[2]["reach_distance_m"] == 1.06
    assert {r["population"] for r in rows} == {"adult"} and {r["speed_kmh"] for r in rows} == {5.0}


def test_table_and_planned_outputs(capsys, tmp_path):
    """The table names the base scenario; ``--out DIR`` writes one planned CSV per run."""
    path = NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPNCO.xosc"
    status, out, err = _run(capsys, "scenario", "from-xosc", path, "--out", tmp_path, "--rate", "100")
    assert status == 0 and "12 runs" in out and "base scenario CPNCO.xosc" in out and "NCAP_Child" in out
    written = sorted(tmp_path.glob("*.csv"))
    assert len(written) == 12 and written[0].name == "CPNCO-1.csv"
    data = np.loadtxt(written[0], delimiter=",", skiprows=1)
    assert data[:, 2].max() == pytest.approx(5 / 3.6, abs=1e-6) and "wrote" in err


@pytest.mark.parametrize("args, words, status", [
    ([NCAP / "CA-FC_2026" / "CBLA.xosc"], "no pedestrian entity", 1),
    (["/nonexistent.xosc"], "cannot be read", 1),
    ([CPNA_VARIATION, "--out", "/nonexistent-dir"], "give an existing directory", 2),
])
def test_errors_are_one_line(capsys, args, words, status):
    """A file without a pedestrian, a missing file or a bad option: one line, the right status, no traceback."""
    code, _, err = _run(capsys, "scenario", "from-xosc", *args)
    lines = [line for line in err.splitlines() if line.strip()]
    assert code == status and len(lines) == 1 and lines[0].startswith("gaitdata: error: ") and words in lines[0]


def test_missing_extra_is_one_line(capsys, monkeypatch):
    """Without defusedxml the command says what to install, in one line, exit 1."""
    import importlib

    real = importlib.import_module
    monkeypatch.setattr("gaitdata._optional.importlib.import_module",
                        lambda name, *a: (_ for _ in ()).throw(ImportError(name)) if name.startswith("defusedxml")
                        else real(name, *a))
    code, _, err = _run(capsys, "scenario", "from-xosc", CPNA_VARIATION)
    assert code == 1 and err.strip().count("\n") == 0 and "pip install 'gaitdata[xosc]'" in err


@pytest.mark.parametrize("args, words", [
    (["--metadata", "header"], "--metadata shapes the files --out DIR writes; give --out DIR"),
    (["--units", "rad", "--derivatives"], "--units, --derivatives shape the files --out DIR writes"),
    (["--height-cm", "120", "--steady-m", "3"], "--height-cm, --steady-m shape the files --out DIR writes"),
])
def test_output_options_without_an_output_directory_are_refused(capsys, args, words):
    """Options that shape the written files, without ``--out DIR``: one line naming them, before the file is read."""
    assert main(["scenario", "from-xosc", "/nonexistent.xosc", *args]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitdata: error: ") and words in err and len(err.strip().splitlines()) == 1, err


def test_a_size_and_a_steady_length_plan_every_run_for_that_body(capsys, tmp_path):
    """``--height-cm`` and ``--steady-m`` with ``--out``: each run resized and lengthened as a preset is, noted."""
    from gaitdata import GaitModel
    from gaitdata.openscenario import read_xosc, xosc_preset
    from gaitdata.scenarios import run_preset

    path = NCAP / "CA-FC_2026" / "Variations" / "StandardRange" / "CPNCO.xosc"
    status, _, _ = _run(capsys, "scenario", "from-xosc", path, "--out", tmp_path, "--rate", "50",
                        "--height-cm", "120", "--steady-m", "3", "--metadata", "sidecar")
    model = GaitModel.load()
    run = read_xosc(path)[0]
    preset = xosc_preset(run, model).with_length(steady_m=3.0).resized(model, height_cm=120.0)
    expected = run_preset(model, preset, rate_hz=50.0).trajectory
    written = np.loadtxt(tmp_path / "CPNCO-1.csv", delimiter=",", skiprows=1)
    notes = json.loads((tmp_path / "CPNCO-1.csv.json").read_text())["options"]["scenario_notes"]
    assert status == 0 and len(sorted(tmp_path.glob("*.csv"))) == 12 and preset.height_m == pytest.approx(1.2)
    planned = np.column_stack([expected[column] for column in expected.columns[:written.shape[1]]])
    assert written.shape[0] == len(expected) and np.allclose(written, planned, atol=1e-5)
    assert any("--height-cm" in note and "120 cm" in note for note in notes)
    assert any("--steady-m" in note for note in notes)
