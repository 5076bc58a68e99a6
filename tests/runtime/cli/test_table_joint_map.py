"""`gaitdata table --joint-map FILE.csv`: the C gets `gd_motor`, CSV/JSON record the map, refusals are one line.

The C export's numbers against `GaitController.motor()` are tests/runtime/exports/test_c_joint_map.py's;
here the command: what it writes with and without the option (in-process, `main`). The compact
table the C commands write is the default adult's session fixture, the table ``gaitdata table --out
NAME.c`` builds by default (``build_compact_table`` replaced: what is checked is what the command
writes, not the table's build, which test_compact_table.py checks; the fixture is one the controller's
band tests build too, so the wheel's oldest-numpy run pays no table of its own for these lines).
"""

from __future__ import annotations

import hashlib
import json

import pytest

from gaitdata.cli import build_parser, main
from gaitdata.cli._output import recorded_options
from gaitdata.exports import write_table
from gaitdata.exports.c_joint_map import joint_map_record
from gaitdata.exports.table import stride_path
from gaitdata.trajectory.joint_map import read_joint_map
from gaitdata.trajectory.output import JOINTS

MAP_CSV = "joint,sign,offset_deg,gear_ratio,counts_per_rev\nhip_left,-1,5.5,50,4096\nknee_right,-1,-12.25,100,\n"
#: A small accurate table (cheap to build: what is checked is its metadata and that its values do not change).
SMALL = ["--table", "accurate", "--max-speed", "1.0", "--tolerance-deg", "0.5", "--phase-points", "16"]


@pytest.fixture
def drives(tmp_path):
    """The joint map's CSV in the test's directory."""
    path = tmp_path / "drives.csv"
    path.write_text(MAP_CSV, encoding="utf-8")
    return path


@pytest.fixture
def compact_command(monkeypatch, compact_adult):
    """`main(["table", ...])` whose compact table is the session's default adult (no build per test)."""
    monkeypatch.setattr("gaitdata.cli.table.build_compact_table", lambda model, **options: compact_adult)
    return lambda *args: main(["table", *map(str, args)])


def _sha256(path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


@pytest.mark.parametrize("args, words", [
    (["--out", "{tmp}/t.c", "--table", "accurate", "--joint-map", "{tmp}/drives.csv"],
     "--joint-map: the accurate table's C has reference functions and no controller"),
    (["--out", "{tmp}/t.c", "--joint-map", "{tmp}/missing.csv"], "joint map {tmp}/missing.csv: cannot read it"),
    (["--out", "{tmp}/t.json", "--joint-map", "{tmp}/bad.csv"], "unknown joint 'elbow_left'"),
    (["--out", "{tmp}/drives.csv", "--joint-map", "{tmp}/drives.csv"], "drives.csv"),
])
def test_joint_map_refusals_are_one_line_and_write_nothing(capsys, tmp_path, drives, args, words):
    """The accurate C (no controller), an unreadable or wrong map, the map as --out: exit 2, one line, no file."""
    (tmp_path / "bad.csv").write_text("joint,sign,offset_deg\nelbow_left,1,0\n", encoding="utf-8")
    before = sorted(p.name for p in tmp_path.iterdir())
    assert main(["table", *(a.format(tmp=tmp_path) for a in args)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("gaitdata: error: ") and words.format(tmp=tmp_path) in err, err
    assert len(err.strip().splitlines()) == 1
    assert sorted(p.name for p in tmp_path.iterdir()) == before and drives.read_text() == MAP_CSV


def test_c_with_a_joint_map_adds_gd_motor_and_its_record(compact_command, tmp_path, drives, capsys):
    """--format c --joint-map: the .h declares gd_motor, the .c holds the map's constants, the metadata the map."""
    (tmp_path / "plain").mkdir()
    (tmp_path / "mapped").mkdir()
    assert compact_command("--out", tmp_path / "plain" / "gait.c") == 0
    assert compact_command("--out", tmp_path / "mapped" / "gait.c", "--joint-map", drives) == 0
    assert "drives' map" in capsys.readouterr().out.splitlines()[-1]
    plain, mapped = ((tmp_path / name / "gait.c").read_text() for name in ("plain", "mapped"))
    plain_header, header = ((tmp_path / name / "gait.h").read_text() for name in ("plain", "mapped"))
    assert "gd_motor" not in plain and "gd_motor" not in plain_header
    # the .h is the plain one's with the map's declarations before the guard's end
    assert header[header.index("#ifndef"):].startswith(plain_header[plain_header.index("#ifndef"):].rsplit(
        "\n#endif", 1)[0])
    assert "void gd_motor(const gd_setpoints *s, gd_motor_setpoints *out);" in header
    # JOINTS order: hip_left, hip_right, knee_left, knee_right, shoulder_left, shoulder_right
    assert ("gd_map_sign[GD_JOINTS] = {GD_R(-1.0), GD_R(1.0), GD_R(1.0), GD_R(-1.0), GD_R(1.0), GD_R(1.0)}"
            in mapped)
    assert "gd_map_counts_per_rev[GD_JOINTS] = {GD_R(4096.0), GD_R(0.0)," in mapped
    assert "gd_motor_in_counts[GD_JOINTS] = {1, 0, 0, 0, 0, 0}" in mapped
    # the controller itself is the plain file's: the mapped .c is the plain one's code plus the map's part
    code = plain[plain.index("#include <math.h>"):]
    assert mapped[mapped.index("#include <math.h>"):].startswith(code)
    assert '"joint_map": {' in mapped and '"joint_map"' not in plain


def test_json_table_records_the_map_and_keeps_its_values(tmp_path, drives):
    """--format json --joint-map: options.joint_map is the map's record; every value and other field as without."""
    assert main(["table", "--out", str(tmp_path / "plain.json"), *SMALL]) == 0
    assert main(["table", "--out", str(tmp_path / "mapped.json"), *SMALL, "--joint-map", str(drives)]) == 0
    plain = json.loads((tmp_path / "plain.json").read_text())
    mapped = json.loads((tmp_path / "mapped.json").read_text())
    assert "joint_map" not in plain["options"]           # without the option the metadata is as before it existed
    record = mapped["options"].pop("joint_map")
    expected = joint_map_record(read_joint_map(drives, joints=JOINTS), applied=record["applied"])
    assert record == expected and record["joints"]["hip_left"]["counts_per_rev"] == 4096.0
    assert record["applied"].startswith("not to the table's values")
    for document in (plain, mapped):
        document["options"].pop("out")
    assert mapped == plain


def test_outputs_without_joint_map_are_byte_identical_to_the_writer(tmp_path, monkeypatch):
    """No --joint-map: the CSV pair is write_table's with every other option recorded (sha256 of both files)."""
    import gaitdata.cli.table as table_command

    built = []
    real = table_command.build_table
    monkeypatch.setattr(table_command, "build_table", lambda *a, **k: built.append(real(*a, **k)) or built[-1])
    out = tmp_path / "cli.csv"
    args = ["table", "--out", str(out), *SMALL]
    assert main(args) == 0
    options = {k: v for k, v in recorded_options(build_parser().parse_args(args)).items() if k != "joint_map"}
    reference = tmp_path / "ref" / "cli.csv"
    reference.parent.mkdir()
    write_table(built[0], reference, "csv", options=options)
    assert _sha256(out) == _sha256(reference) and _sha256(stride_path(out)) == _sha256(stride_path(reference))
