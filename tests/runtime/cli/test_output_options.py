"""Output options of ``gaitdata trajectory``, ``gaitdata table``, and memory that stays flat in the duration."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.cli import main
from gaitdata.controller import COMPACT_TOLERANCE_DEG
from gaitdata.trajectory.request import PlanRequest

#: Runs the command line in a child process under an address-space limit of (its size after import + N MiB),
#: then writes its peak resident memory (KiB) to the file GAITDATA_TEST_RSS names.
LIMITED = r"""
import os, resource, sys
from gaitdata.cli import main
import gaitdata.exports, gaitdata.trajectory  # noqa: F401  (everything imported before the limit)
def size_kib():
    with open("/proc/self/status") as status:
        return next(int(line.split()[1]) for line in status if line.startswith("VmSize:"))
limit = (size_kib() + int(sys.argv[1]) * 1024) * 1024
resource.setrlimit(resource.RLIMIT_AS, (limit, limit))
code = main(sys.argv[2:])
# this process's own peak resident size (VmHWM, KiB): getrusage's ru_maxrss would also count the
# forking pytest process's, which Linux carries across fork and exec
with open("/proc/self/status") as status, open(os.environ["GAITDATA_TEST_RSS"], "w") as out:
    out.write(next(line.split()[1] for line in status if line.startswith("VmHWM:")))
sys.exit(code)
"""


def _limited(tmp_path, margin_mib: int, *args, stdout=subprocess.DEVNULL):
    """Run ``gaitdata *args`` with at most ``margin_mib`` MiB more address space than after start-up."""
    rss = tmp_path / f"rss-{len(list(tmp_path.iterdir()))}"
    result = subprocess.run([sys.executable, "-c", LIMITED, str(margin_mib), *args], stdout=stdout,
                            stderr=subprocess.PIPE, text=True, timeout=600,
                            env=dict(os.environ, GAITDATA_TEST_RSS=str(rss)))
    peak = int(rss.read_text()) if rss.exists() else None
    return result, peak


def _build_each_table_once(monkeypatch, *, compact_built=()):
    """Within one test, `gaitdata table` builds each distinct table once, and computes its error once.

    Each command loads the model again, so a build is known by the model's content hash and its keywords; the error
    by the very table object (held, so its id stays its own). The same inputs build the same table (the export's
    determinism), so the later commands write what they would have built; the first builds it for real. That
    spared four of the six tables these tests build (a few CPU-s each) and two of three `max_error_deg` calls.
    ``compact_built``: ``(model, keywords, table)`` of compact tables the session built already.
    """
    from gaitdata.cli import table as table_command
    from gaitdata.exports import table as table_export

    def once(real, key, done=None):
        done = {} if done is None else done

        def built(*args, **kwargs):
            known = key(*args, **kwargs)
            if known not in done:
                done[known] = (args, real(*args, **kwargs))
            return done[known][1]
        return built

    def by_model(model, **kwargs):
        return model.content_sha256, repr(sorted(kwargs.items()))

    known = {by_model(model, **keywords): ((model,), table) for model, keywords, table in compact_built}
    monkeypatch.setattr(table_command, "build_compact_table", once(table_command.build_compact_table, by_model, known))
    monkeypatch.setattr(table_command, "build_table", once(table_command.build_table, by_model))
    monkeypatch.setattr(table_export, "max_error_deg", once(table_export.max_error_deg, lambda table: id(table)))


def _one_error_line(stderr: str) -> str:
    lines = [line for line in stderr.splitlines() if line.strip()]
    assert len(lines) == 1 and lines[0].startswith("gaitdata: error: ") and "Traceback" not in stderr, stderr
    return lines[0]


def test_largest_trajectory_streams_under_a_memory_limit(tmp_path, monkeypatch):
    """50 M samples (the most one call allows; one array of them is 3.4 GiB) in 300 MiB more than start-up.

    Shown without writing all 50 M (that was 21.7 CPU-s, the longest runtime test), in two parts. The command takes
    the largest call and hands the writer a `SetpointStream` of all its samples (made block by block as written,
    nothing of them yet). Writing that stream as .npz to stdout (discarded; the fastest format, and the CSV path
    shares the block writer) takes the same memory at 1 M and 4 M samples (16 and 62 blocks of `CHUNK_SAMPLES`),
    each in the 300 MiB: the writer's loop is all that changes with the length, and what grows with it shows in the
    difference, held below 10 MiB -- 3.5 B per sample or 223 KiB per block, as 20 MiB over 1 M and 7 M samples
    was (7 M cost 0.7 CPU-s more); one float32 value per sample would add 11 MiB, a float64 one 23 MiB, 225 KiB
    kept per block 10.1 MiB (at 50 M samples, in the 300 MiB, the whole run caught 6.3 B per sample and about
    400 KiB per block). The peaks of two runs of one length differ by about 0.2 MiB.
    """
    from gaitdata.cli import trajectory as trajectory_command

    handed = []
    monkeypatch.setattr(trajectory_command, "write_output",
                        lambda args, source, options, **keywords: handed.append((source, args.format)))
    largest = ["trajectory", "--speed", "1.4", "--duration", str(tr.MAX_SAMPLES // 1000), "--rate", "1000",
               "--format", "npz"]
    assert main(largest) == 0
    (stream, fmt), = handed
    assert isinstance(stream, tr.SetpointStream) and len(stream) == tr.MAX_SAMPLES and fmt == "npz"
    peaks = []
    for duration in ("1000", "4000"):
        result, peak = _limited(tmp_path, 300, "trajectory", "--speed", "1.4", "--duration", duration, "--rate",
                                "1000", "--format", "npz")
        assert result.returncode == 0, result.stderr
        assert peak is not None and peak < 300 * 1024
        peaks.append(peak)
    assert peaks[1] - peaks[0] < 10 * 1024, peaks


def test_csv_memory_is_flat_in_the_duration(tmp_path):
    """2.7x the duration (3 and 7 blocks of samples), the same peak memory: less than 6 MiB more.

    That is 25 B per sample or 1.5 MiB per block, finer than the 28 B and 1.8 MiB that 20 MiB over 150 and 900 s
    (3 and 14 blocks) caught, for 3 of the 5.5 CPU-s the 900 s run took; the peaks of two runs of one length differ
    by about 0.2 MiB. Held in one array, the longer run's 21 columns would need 42 MB more than the shorter one's.
    """
    peaks = []
    for duration in ("150", "400"):
        result, peak = _limited(tmp_path, 400, "trajectory", "--speed-kmh", "5", "--duration", duration,
                                "--rate", "1000", "--derivatives")
        assert result.returncode == 0, result.stderr
        peaks.append(peak)
    assert peaks[1] - peaks[0] < 6 * 1024, peaks


def test_memory_error_is_one_line(tmp_path):
    """No room for even one block: one line, exit 1, no traceback."""
    result, _ = _limited(tmp_path, 2, "trajectory", "--speed", "1.4", "--duration", "600", "--rate", "1000")
    assert result.returncode == 1
    assert "not enough memory" in _one_error_line(result.stderr)


def test_trajectory_output_options(model, tmp_path, capsys):
    (tmp_path / "map.csv").write_text("joint,sign,offset_deg\nknee_right,-1,10\n")
    base = ["trajectory", "--speed", "1.3", "--duration", "2", "--rate", "100"]
    assert main(base + ["--out", str(tmp_path / "plain.csv")]) == 0
    assert main(base + ["--out", str(tmp_path / "all.csv"), "--units", "rad", "--derivatives", "--metadata",
                        "header", "--joint-map", str(tmp_path / "map.csv")]) == 0
    assert main(base + ["--out", str(tmp_path / "run.npz"), "--metadata", "sidecar"]) == 0
    capsys.readouterr()
    planned = tr.plan_trajectory(model, 1.3, 100, duration_s=2.0)
    text = (tmp_path / "all.csv").read_text()
    comments = [line[2:] for line in text.splitlines() if line.startswith("# ")]
    meta = json.loads("\n".join(comments[1:]))     # the first comment line says how to read the rest
    assert meta["options"]["units"] == "rad" and meta["options"]["joint_map"] == str(tmp_path / "map.csv")
    assert meta["options"]["speed"] == "1.3" and meta["joint_map"]["joints"]["knee_right"]["sign"] == -1
    rows = [line for line in text.splitlines() if not line.startswith("#")]
    columns = rows[0].split(",")
    values = np.loadtxt(rows[1:], delimiter=",")
    np.testing.assert_allclose(values[:, columns.index("knee_right_rad")],
                               np.radians(10 - planned["knee_right_deg"]), atol=1e-6)
    assert len(columns) == 21
    table = tr.read_npz(tmp_path / "run.npz")
    np.testing.assert_array_equal(table["hip_left_deg"], planned["hip_left_deg"])
    assert json.loads(Path(str(tmp_path / "run.npz") + ".json").read_text())["file_format"] == "npz"
    plain = (tmp_path / "plain.csv").read_text()
    assert plain.startswith(",".join(tr.COLUMNS) + "\n") and "#" not in plain


@pytest.mark.parametrize("args, fragment", [
    (["--metadata", "sidecar"], "--metadata sidecar needs --out FILE"),
    (["--format", "npz", "--metadata", "header"], "--metadata header is for CSV"),
    (["--osi-bones", "root", "--derivatives"], "--osi-bones writes bone orientations in rad"),
    (["--joint-map", "/nonexistent/map.csv"], "joint map /nonexistent/map.csv: cannot read it"),
])
def test_output_option_errors_are_one_line(capsys, args, fragment):
    status = main(["trajectory", "--speed", "1.3", "--duration", "1", "--rate", "10", *args])
    captured = capsys.readouterr()
    assert status == 2 and captured.out == ""
    assert fragment in _one_error_line(captured.err)


def test_osi_bones_from_the_command_line(model, tmp_path, capsys):
    assert main(["trajectory", "--speed-kmh", "5", "--duration", "1", "--rate", "50", "--height-cm", "175",
                 "--osi-bones", "parent", "--out", str(tmp_path / "bones.csv")]) == 0
    capsys.readouterr()
    header = (tmp_path / "bones.csv").read_text().splitlines()[0].split(",")
    values = np.loadtxt(tmp_path / "bones.csv", delimiter=",", skiprows=1)
    planned = tr.plan_trajectory(model, 5 / 3.6, 50, duration_s=1.0, height_cm=175)
    np.testing.assert_allclose(values[:, header.index("lower_leg_l_pitch_rad")],
                               np.radians(planned["knee_left_deg"]), atol=1e-6)


def test_table_command_writes_each_format(model, tmp_path, capsys, monkeypatch):
    _build_each_table_once(monkeypatch)     # the three formats of one table: built and checked once
    for name in ("t.csv", "t.json", "t.h"):
        assert main(["table", "--out", str(tmp_path / name), "--population", "child", "--phase-points", "32"]) == 0
    out = capsys.readouterr().out
    assert "wrote " + str(tmp_path / "t.csv") + ", " + str(tmp_path / "t.stride.csv") in out
    assert "x 32 phases, refit child, values_version " + model.values_version in out
    document = json.loads((tmp_path / "t.json").read_text())
    assert document["phase_points"] == 32 and document["table"]["population"] == "child"
    # speeds; hip, knee, shoulder angles and slopes; the stride table's speeds and frequencies: defined in t.c
    # (--phase-points picks the accurate table), declared in t.h
    assert (tmp_path / "t.c").read_text().count("\nconst float ") == 9
    assert "extern const float GD_HIP_DEG" in (tmp_path / "t.h").read_text()
    for args, fragment in ((["--out", str(tmp_path / "t.txt")], "give --format"),
                           (["--out", str(tmp_path / "t.h"), "--phase-points", "x"], "--phase-points 'x'"),
                           (["--out", str(tmp_path / "t.h"), "--max-speed", "-1"], "--max-speed -1 m/s"),
                           (["--out", str(tmp_path / "t.h"), "--max-speed", "40"], "40 m/s")):
        status = main(["table", *args])
        captured = capsys.readouterr()
        assert status in (1, 2)
        assert fragment in _one_error_line(captured.err)


def test_table_command_writes_the_compact_c_pair_by_default(model, compact_child, tmp_path, capsys, monkeypatch):
    """``--out NAME.c`` (or .h) writes NAME.c and NAME.h of the compact table; --phase-points with it is refused."""
    # `--population child` asks for these keywords: the session's compact_child, the very table
    # (tests/runtime/test_controller_request.py::test_build_compact_table_takes_a_request_or_its_keywords_alike)
    child = {"request": PlanRequest(population="child"), "max_speed_mps": None, "tolerance_deg": COMPACT_TOLERANCE_DEG}
    _build_each_table_once(monkeypatch, compact_built=[(model, child, compact_child)])
    assert main(["table", "--out", str(tmp_path / "gait.c"), "--population", "child"]) == 0
    out = capsys.readouterr().out
    assert f"wrote {tmp_path / 'gait.c'}, {tmp_path / 'gait.h'}: compact table" in out
    assert "deg of the planner" in out and "bytes of data" in out
    assert '#include "gait.h"' in (tmp_path / "gait.c").read_text()
    assert main(["table", "--out", str(tmp_path / "c.json"), "--table", "compact", "--population", "child"]) == 0
    assert json.loads((tmp_path / "c.json").read_text())["format"] == "gaitdata-compact-table"
    capsys.readouterr()  # the warnings of the two tables written (one line each, issue 16 item 21)
    status = main(["table", "--out", str(tmp_path / "x.c"), "--table", "compact", "--phase-points", "32"])
    assert status == 2
    assert "--phase-points shapes the accurate table" in _one_error_line(capsys.readouterr().err)
    assert not (tmp_path / "x.c").exists()
