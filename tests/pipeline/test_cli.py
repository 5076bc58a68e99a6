"""The pipeline's commands: one clear line and a non-zero exit when their data are wrong.

They run in this process through `gaitdata.cli.main`, which is what the check is about (the message and the exit
status); `tests/runtime/cli/test_cli.py` runs ``python -m gaitdata`` for the process's own exit status.
"""

from __future__ import annotations

import contextlib
import io
import shutil
from pathlib import Path
from types import SimpleNamespace

from gaitdata.cli import main

REPO = Path(__file__).resolve().parents[2]


def run(*args):
    """``gaitdata ARGS`` in this process: its exit status (``returncode``), ``stdout`` and ``stderr``."""
    out, err = io.StringIO(), io.StringIO()
    with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
        try:
            status = main(list(args))
        except SystemExit as exc:  # argparse's own usage errors
            status = exc.code if isinstance(exc.code, int) else 2
    return SimpleNamespace(returncode=status, stdout=out.getvalue(), stderr=err.getvalue())


def assert_clean_error(result, *fragments):
    assert result.returncode == 1, (result.returncode, result.stderr)   # a data problem
    assert "Traceback" not in result.stderr
    lines = [line for line in result.stderr.strip().splitlines() if line]
    assert len(lines) == 1, result.stderr
    for fragment in fragments:
        assert fragment in lines[0], lines[0]


def test_changed_raw_file_stops_export(tmp_path, monkeypatch):
    """A raw file whose sha256 differs from the manifest stops export with its name."""
    shutil.copytree(REPO / "data", tmp_path / "data")
    raw = tmp_path / "data/raw/hollman2011/older_adults.csv"
    raw.write_bytes(raw.read_bytes() + b"\n")
    out = tmp_path / "out.json"
    monkeypatch.setenv("GAITDATA_ROOT", str(tmp_path))
    result = run("export", "--out", str(out))
    assert_clean_error(result, "hollman2011/older_adults.csv", "sha256")
    assert not out.exists()
    assert_clean_error(run("verify-raw"), "hollman2011")
