"""The pipeline's commands: one clear line and a non-zero exit when their data are wrong.

They run in this process through `gaitdata.cli.main`, which is what the check is about (the message and the exit
status); `tests/runtime/cli/test_cli.py` runs ``python -m gaitdata`` for the process's own exit status.
"""

from __future__ import annotations

import shutil
from pathlib import Path

from gaitdata.cli import main

REPO = Path(__file__).resolve().parents[2]


def one_data_error(capsys, *args) -> str:
    """``gaitdata ARGS`` in this process: status 1 (a data problem) and one line on stderr, no traceback; that line."""
    status = main(list(args))
    err = capsys.readouterr().err
    lines = [line for line in err.strip().splitlines() if line]
    assert status == 1 and "Traceback" not in err and len(lines) == 1, (status, err)
    return lines[0]


def test_changed_raw_file_stops_export(tmp_path, monkeypatch, capsys):
    """A raw file whose sha256 differs from the manifest stops export with its name."""
    shutil.copytree(REPO / "data", tmp_path / "data")
    raw = tmp_path / "data/raw/hollman2011/older_adults.csv"
    raw.write_bytes(raw.read_bytes() + b"\n")
    out = tmp_path / "out.json"
    monkeypatch.setenv("GAITDATA_ROOT", str(tmp_path))
    line = one_data_error(capsys, "export", "--out", str(out))
    assert "hollman2011/older_adults.csv" in line and "sha256" in line
    assert not out.exists()
    assert "hollman2011" in one_data_error(capsys, "verify-raw")
