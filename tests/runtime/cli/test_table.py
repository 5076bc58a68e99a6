"""`gaitdata table`'s refusals that come before any table is built: one line naming the option and what is valid."""

from __future__ import annotations

import pytest

from gaitdata.cli import main


@pytest.mark.parametrize("args, words", [
    (["--out", "{tmp}/t.bin"], "--out {tmp}/t.bin: give --format (csv, json, c"),
    (["--out", "{tmp}/t.csv", "--table", "accurate", "--phase-points", "12.5"],
     "--phase-points '12.5' must be a whole number from 16 to 4096"),
    (["--out", "{tmp}/t.c", "--table", "compact", "--max-speed", "-1"], "--max-speed -1 m/s is not positive"),
])
def test_refusals_before_the_build_are_one_line_and_write_nothing(capsys, tmp_path, args, words):
    """No format for the file's name, a fractional phase count, a negative top speed: exit 2, nothing written."""
    assert main(["table", *(a.format(tmp=tmp_path) for a in args)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitdata: error: ") and words.format(tmp=tmp_path) in err, err
    assert len(err.strip().splitlines()) == 1 and not list(tmp_path.iterdir())
