"""`gaitdata table` of a small accurate table (the walk to 1.2 m/s, 0.5 deg): each format, and its refusals.

Small, so that the wheel's run on the oldest numpy writes every format cheaply (tests/runtime/oldest_numpy.json);
the default tables' files are tests/runtime/cli/test_output_options.py's and tests/runtime/exports/'s.
"""

from __future__ import annotations

import json

import numpy as np
import pytest

from gaitdata.cli import main
from gaitdata.exports import stride_path

#: The small table's options, as the command line takes them.
SMALL = ["--population", "child", "--phase-points", "16", "--max-speed", "1.2", "--tolerance-deg", "0.5"]


def test_each_format_of_a_small_accurate_table_is_written_and_said(model, tmp_path, capsys):
    """CSV and its stride table, JSON, the C pair: written, named on stdout, holding the table's shape and numbers."""
    for name in ("t.csv", "t.json", "t.h"):
        assert main(["table", "--out", str(tmp_path / name), *SMALL]) == 0
    out = capsys.readouterr().out
    assert f"wrote {tmp_path / 't.csv'}, {stride_path(tmp_path / 't.csv')}" in out
    assert "(0-1.200 m/s) x 16 phases, refit child, values_version " + model.values_version in out
    document = json.loads((tmp_path / "t.json").read_text(encoding="utf-8"))
    assert document["phase_points"] == 16 and document["table"]["population"] == "child"
    lines = [line for line in (tmp_path / "t.csv").read_text(encoding="utf-8").splitlines() if not line.startswith("#")]
    rows = np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    assert rows.shape[0] == 16 * len(document["speeds_mps"]) and rows[:, 0].max() == pytest.approx(1.2)
    assert np.allclose(rows[:16, 1], np.arange(16) / 16)      # each speed's phases 0, 1/16, ...
    stride = [line for line in stride_path(tmp_path / "t.csv").read_text(encoding="utf-8").splitlines()
              if not line.startswith("#")]
    assert stride[0] == "speed_mps,stride_frequency_hz" and len(stride) > 2
    # speeds; hip, knee, shoulder angles and slopes; the stride table's speeds and frequencies: defined in t.c,
    # declared in t.h
    assert (tmp_path / "t.c").read_text(encoding="utf-8").count("\nconst float ") == 9
    header = (tmp_path / "t.h").read_text(encoding="utf-8")
    assert "extern const float GD_HIP_DEG" in header and "values_version " + model.values_version in header


@pytest.mark.parametrize("args, fragment", [
    (["--out", "t.txt"], "give --format"),
    (["--out", "t.h", "--phase-points", "x"], "--phase-points 'x'"),
    (["--out", "t.h", "--max-speed", "-1"], "--max-speed -1 m/s"),
    (["--out", "t.h", "--max-speed", "40"], "40 m/s"),
])
def test_a_bad_table_option_is_one_error_line_and_writes_nothing(tmp_path, capsys, monkeypatch, args, fragment):
    """A name without a known suffix, a phase count that is no number, a top speed out of range: one line, no file."""
    monkeypatch.chdir(tmp_path)
    status = main(["table", *args])
    err = capsys.readouterr().err
    assert status in (1, 2)
    lines = [line for line in err.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("gaitdata: error: ") and fragment in lines[0], err
    assert list(tmp_path.iterdir()) == []
