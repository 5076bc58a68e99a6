"""Writing setpoints: streamed blocks, metadata header and sidecar, derivative columns, units, joint map, .npz."""

from __future__ import annotations

import copy
import io
import json
import math
import os
import re
import threading

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata import document as coefficient_file
from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError
from gaitdata.trajectory import writer
from gaitdata.trajectory.differences import derivatives
from gaitdata.trajectory.evaluate import CHUNK_SAMPLES

#: A profile long enough for three planning blocks, walking and running.
PROFILE = (np.array([0.0, 40.0, 80.0, 140.0]), np.array([0.0, 1.4, 2.6, 1.0]))
RATE = 1000.0


@pytest.fixture(scope="module")
def long_run(model):
    return tr.plan_trajectory(model, PROFILE, RATE, duration_s=140.0)


def _text(source, **options) -> str:
    handle = io.StringIO()
    source.to_csv(handle, **options)
    return handle.getvalue()


def test_stream_is_the_trajectory_block_by_block(model, long_run):
    stream = tr.plan_trajectory(model, PROFILE, RATE, duration_s=140.0, stream=True)
    assert isinstance(stream, tr.SetpointStream) and len(stream) == len(long_run) > 2 * CHUNK_SAMPLES
    assert stream.plan == long_run.plan                     # gaits_used and notes from a pass over the speeds
    blocks = [block.copy() for block in stream.blocks()]
    assert {b.shape[1] for b in blocks[:-1]} == {CHUNK_SAMPLES}
    np.testing.assert_array_equal(np.concatenate(blocks, axis=1), long_run.to_numpy().T)
    assert stream.plan["gaits_used"] == ["walk", "run"] and stream.plan["coefficients"]["content_sha256"]
    assert stream.collect().plan == long_run.plan


def test_default_csv_bytes_are_unchanged_streamed_or_not(model, long_run):
    """The stream writes the bytes of the in-memory writer, which are those of the former DataFrame writer."""
    stream = tr.plan_trajectory(model, PROFILE, RATE, duration_s=140.0, stream=True)
    text = _text(stream)
    assert text == _text(long_run)
    lines = text.splitlines()
    assert lines[0] == ",".join(tr.COLUMNS) and len(lines) == len(long_run) + 1
    for k in (0, CHUNK_SAMPLES - 1, CHUNK_SAMPLES, len(long_run) - 1):
        assert lines[1 + k] == ",".join("%.6f" % long_run[c][k] for c in tr.COLUMNS)


def test_derivative_columns_are_numpy_gradient_across_blocks(long_run):
    """Velocity and acceleration as motor_requirements computes them, bit for bit, across block boundaries."""
    blocks = np.concatenate(list(writer.setpoint_blocks(long_run, writer.OutputOptions(derivatives=True),
                                                        rate_hz=RATE)), axis=1)
    columns = writer.setpoint_columns(tr.COLUMNS, writer.OutputOptions(derivatives=True))
    assert columns[9:15] == tuple(f"{c[:-4]}_velocity_dps" for c in tr.COLUMNS[3:])
    assert columns[15:] == tuple(f"{c[:-4]}_accel_dps2" for c in tr.COLUMNS[3:])
    assert blocks.shape == (len(columns), len(long_run))
    for joint in ("hip_left", "knee_right", "shoulder_left"):
        velocity, accel = derivatives(long_run[f"{joint}_deg"], 1.0 / RATE)   # over the whole run at once
        np.testing.assert_array_equal(blocks[columns.index(f"{joint}_velocity_dps")], velocity)
        np.testing.assert_array_equal(blocks[columns.index(f"{joint}_accel_dps2")], accel)
    report = tr.motor_requirements(long_run)
    assert np.abs(blocks[columns.index("knee_left_accel_dps2")]).max() == report.joint("knee_left")["peak_accel_dps2"]


def test_columns_units_and_joint_map(long_run, tmp_path):
    (tmp_path / "map.csv").write_text("# drives of rig 2\njoint,sign,offset_deg\nknee_left,-1,5\nhip_right,1,-2.5\n")
    mapping = tr.read_joint_map(tmp_path / "map.csv", joints=tr.output.JOINTS)
    options = writer.OutputOptions(units="rad", derivatives=True, joint_map=mapping)
    columns = writer.setpoint_columns(tr.COLUMNS, options)
    assert columns[:3] == tr.COLUMNS[:3] and "knee_left_rad" in columns and "knee_left_velocity_radps" in columns \
        and "hip_right_accel_radps2" in columns and not any(c.endswith("_deg") for c in columns)
    out = np.concatenate(list(writer.setpoint_blocks(long_run, options, rate_hz=RATE)), axis=1)
    plain = np.concatenate(list(writer.setpoint_blocks(long_run, writer.OutputOptions(derivatives=True),
                                                       rate_hz=RATE)), axis=1)
    deg = math.pi / 180
    np.testing.assert_allclose(out[columns.index("knee_left_rad")], (-long_run["knee_left_deg"] + 5) * deg)
    np.testing.assert_allclose(out[columns.index("hip_right_rad")], (long_run["hip_right_deg"] - 2.5) * deg)
    np.testing.assert_allclose(out[columns.index("knee_left_velocity_radps")], -plain[9 + 2] * deg)
    np.testing.assert_allclose(out[columns.index("hip_left_rad")], long_run["hip_left_deg"] * deg)
    np.testing.assert_array_equal(out[:3], long_run.to_numpy().T[:3])
    assert (long_run.to_numpy() == plain[:9].T).all()        # the source is not changed


@pytest.mark.parametrize("text, message", [
    ("joint,sign\nknee_left,-1\n", "first row must be the columns joint,sign,offset_deg"),
    ("joint,sign,offset_deg\nelbow,1,0\n", "unknown joint 'elbow'"),
    ("joint,sign,offset_deg\nknee_left,2,0\n", "sign '2' of knee_left must be +1 or -1"),
    ("joint,sign,offset_deg\nknee_left,1,nan\n", "offset 'nan' of knee_left must be a finite number"),
    ("joint,sign,offset_deg\nknee_left,1,400\n", "within +-360"),
    ("joint,sign,offset_deg\nknee_left,1,0\nknee_left,-1,0\n", "knee_left is given twice"),
    ("joint,sign,offset_deg\nknee_left,1\n", "row 2: give joint,sign,offset_deg"),
])
def test_bad_joint_maps_are_refused(tmp_path, text, message):
    (tmp_path / "map.csv").write_text(text)
    with pytest.raises(InputValueError, match=re.escape(message)) as error:
        tr.read_joint_map(tmp_path / "map.csv", joints=tr.output.JOINTS)
    assert "\n" not in str(error.value)
    with pytest.raises(InputValueError, match="cannot read it"):
        tr.read_joint_map(tmp_path / "absent.csv", joints=tr.output.JOINTS)


def test_metadata_header_reads_back_and_the_data_with_comment_skipping(model, tmp_path):
    walk = tr.plan_trajectory(model, 1.4, 100.0, duration_s=3.0, population="child", height_cm=115)
    path = walk.to_csv(tmp_path / "walk.csv", metadata="header", options={"rig": "A"})
    text = path.read_text()
    comments = [line for line in text.splitlines() if line.startswith("#")]
    document = json.loads("\n".join(line[2:] for line in comments[1:]))
    assert document["gaitdata_version"] == tr.writer.__version__
    assert document["coefficients"]["values_version"] == model.values_version
    assert document["coefficients"]["content_sha256"] == model.content_sha256
    assert document["options"] == {"rig": "A"} and document["gaits_used"] == ["walk"]
    assert document["plan"]["population"] == "child" and document["phase"] == tr.PHASE_DEFINITION
    assert [c["name"] for c in document["columns"]] == list(tr.COLUMNS)
    assert dict((c["name"], c["unit"]) for c in document["columns"])["phase"] == "cycles"
    data = np.loadtxt(path, delimiter=",", comments="#", skiprows=len(comments) + 1)
    np.testing.assert_allclose(data, walk.to_numpy(), atol=5e-7)
    try:
        import pandas
    except ImportError:
        return
    frame = pandas.read_csv(path, comment="#")
    assert list(frame.columns) == list(tr.COLUMNS) and len(frame) == len(walk)


def test_sidecar_is_the_header_document_and_written_with_the_data(model, tmp_path, monkeypatch):
    stream = tr.plan_trajectory(model, PROFILE, RATE, duration_s=100.0, stream=True)
    path = stream.to_csv(tmp_path / "run.csv", metadata="sidecar")
    side = json.loads(writer.sidecar_path(path).read_text())
    assert writer.sidecar_path(path).name == "run.csv.json"
    assert side["gaits_used"] == ["walk", "run"] and side["file_format"] == "csv"
    assert path.read_text().startswith(",".join(tr.COLUMNS) + "\n")     # no header lines with a sidecar
    (tmp_path / "keep.csv").write_text("old\n")
    (tmp_path / "keep.csv.json").write_text("{}\n")

    def broken(row_format, rows):
        raise OSError("disk full")
    monkeypatch.setattr(writer, "format_rows", broken)
    with pytest.raises(OSError, match="disk full"):
        stream.to_csv(tmp_path / "keep.csv", metadata="sidecar")
    assert (tmp_path / "keep.csv").read_text() == "old\n" and (tmp_path / "keep.csv.json").read_text() == "{}\n"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["keep.csv", "keep.csv.json", "run.csv", "run.csv.json"]
    with pytest.raises(InputValueError, match="sidecar metadata needs a file"):
        stream.to_csv(io.StringIO(), metadata="sidecar")


def test_npz_round_trip(model, long_run, tmp_path):
    stream = tr.plan_trajectory(model, PROFILE, RATE, duration_s=140.0, stream=True)
    path = stream.to_npz(tmp_path / "run.npz", derivatives=True)
    table = tr.read_npz(path)
    assert table.columns[:9] == tr.COLUMNS and len(table) == len(long_run)
    for name in tr.COLUMNS:
        np.testing.assert_array_equal(table[name], long_run[name])
    velocity = derivatives(long_run["knee_right_deg"], 1 / RATE)[0]
    np.testing.assert_array_equal(table["knee_right_velocity_dps"], velocity)
    meta = table.attrs["metadata"]
    assert meta["file_format"] == "npz" and meta["gaits_used"] == ["walk", "run"]
    with np.load(path) as raw:       # plain numpy reads it, no pickle
        assert raw["values"].shape == (len(long_run), len(table.columns))
    with pytest.raises(InputValueError, match="always holds its metadata"):
        stream.to_npz(tmp_path / "x.npz", metadata="header")


def test_metadata_flags_a_coefficient_file_whose_values_are_not_a_release(coefficients_path, tmp_path):
    document = copy.deepcopy(json.loads(coefficients_path.read_text(encoding="utf-8")))
    block = document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["step_length_m"]
    block["coefficients"] = [c * 1.01 for c in block["coefficients"]]
    document["content_sha256"] = coefficient_file.content_hash(document)
    edited = GaitModel(document, allow_unreleased_values=True)
    assert edited.values_note
    walk = tr.plan_trajectory(edited, 1.2, 50.0, duration_s=1.0)
    meta = json.loads(walk.to_csv(tmp_path / "w.csv", metadata="sidecar").with_suffix(".csv.json").read_text())
    assert meta["coefficients"]["values_note"] == edited.values_note


def test_bad_options_are_refused(long_run):
    with pytest.raises(InputValueError, match="units 'grad' is not known"):
        long_run.to_csv(io.StringIO(), units="grad")
    with pytest.raises(InputValueError, match="metadata 'footer' is not known"):
        long_run.to_csv(io.StringIO(), metadata="footer")
    one = tr.Trajectory(np.zeros((9, 1)), {"rate_hz": 10.0})
    with pytest.raises(InputValueError, match="at least 2 samples"):
        one.to_csv(io.StringIO(), derivatives=True)


def test_a_sidecar_beside_a_stream_and_a_header_in_an_npz_are_refused_before_writing(tmp_path):
    """metadata='sidecar' to a handle (nothing to write beside) and 'header' for .npz: one error each, no file.

    On two samples of zeros: the refusals come before any setpoint is read (a cheap test of the lines
    the long run's tests also reach, for the wheel's oldest-numpy run).
    """
    two = tr.Trajectory(np.zeros((9, 2)), {"rate_hz": 10.0})
    handle = io.StringIO()
    with pytest.raises(InputValueError, match="sidecar metadata needs a file to write beside"):
        two.to_csv(handle, metadata="sidecar")
    assert handle.getvalue() == ""
    with pytest.raises(InputValueError, match="an .npz file always holds its metadata"):
        two.to_npz(tmp_path / "x.npz", metadata="header")
    assert list(tmp_path.iterdir()) == []


class _FailsLate(writer.Writable):
    """Three blocks of setpoints; the third fails as `check_setpoints` would at the end of a long profile."""

    columns = tr.COLUMNS
    plan = {"rate_hz": 100.0, "coefficients": {}}
    info = {"coefficients": {}}

    def __len__(self) -> int:
        return 3 * 1000

    def blocks(self):
        for k in range(3):
            if k == 2:
                raise InputValueError("the planned setpoints leave the knee range late in the run")
            block = np.zeros((len(tr.COLUMNS), 1000))
            block[0] = np.arange(k * 1000, (k + 1) * 1000) / 100.0
            yield block


class _FullAfter(io.StringIO):
    """A stream that takes ``limit`` characters, then fails as a full disk does."""

    def __init__(self, limit: int):
        super().__init__()
        self.limit = limit

    def write(self, text):
        if self.tell() + len(text) > self.limit:
            raise OSError(28, "No space left on device")
        return super().write(text)


def test_a_late_failure_sends_nothing_to_a_stream_or_fifo(tmp_path):
    """Issue 16 item 19: a block that fails late: before, 2,000 rows had gone to stdout (or a FIFO) and the message
    said nothing was written; now every block is checked before the first byte, and nothing goes out.
    """
    stream = io.StringIO()
    with pytest.raises(InputValueError, match="late in the run"):
        _FailsLate().to_csv(stream)
    assert stream.getvalue() == ""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(open(fifo, "rb").read()))
    reader.start()
    try:
        with pytest.raises(InputValueError, match="late in the run"):
            _FailsLate().to_csv(fifo)
    finally:
        if reader.is_alive():  # the writer never opened the FIFO: open it once so the reader ends
            with open(fifo, "wb"):
                pass
        reader.join(timeout=30)
    assert received == [b""]


def test_a_stream_that_fails_midway_is_told_what_went_out(long_run):
    """Issue 16 item 19: an I/O failure while streaming says how many whole rows went out, which end on a row."""
    stream = _FullAfter(2_000_000)   # two pieces of 8,192 rows (about 0.75 MB each) fit
    with pytest.raises(writer.OutputError) as caught:
        long_run.to_csv(stream)
    message = str(caught.value)
    went = int(re.search(r"; (\d+) of (\d+) rows went out", message).group(1))
    text = stream.getvalue()
    assert text.endswith("\n") and len(text.splitlines()) == went + 1   # the header, then whole rows
    assert went % writer.CSV_BLOCK_ROWS == 0 and "no space left" in message and "\n" not in message


def test_radians_and_a_joint_map_without_derivative_columns(model, tmp_path):
    """Units rad and a joint map, no derivatives: each angle mapped and scaled, and no velocity column added."""
    (tmp_path / "map.csv").write_text("joint,sign,offset_deg\nknee_left,-1,5\n")
    mapping = tr.read_joint_map(tmp_path / "map.csv", joints=tr.output.JOINTS)
    run = tr.plan_trajectory(model, 1.2, 200.0, duration_s=2.0)
    options = writer.OutputOptions(units="rad", joint_map=mapping)
    columns = writer.setpoint_columns(tr.COLUMNS, options)
    out = np.concatenate(list(writer.setpoint_blocks(run, options, rate_hz=200.0)), axis=1)
    assert out.shape == (len(tr.COLUMNS), len(run)) and not any("velocity" in c for c in columns)
    np.testing.assert_allclose(out[columns.index("knee_left_rad")], (-run["knee_left_deg"] + 5) * math.pi / 180)
    np.testing.assert_allclose(out[columns.index("hip_left_rad")], run["hip_left_deg"] * math.pi / 180)


def test_a_joint_map_is_frozen(tmp_path):
    """A JointMap read from a file cannot be changed afterwards (its sign, offsets and source stay as read)."""
    import dataclasses

    (tmp_path / "map.csv").write_text("joint,sign,offset_deg\nknee_left,-1,5\n")
    mapping = tr.read_joint_map(tmp_path / "map.csv", joints=tr.output.JOINTS)
    with pytest.raises(dataclasses.FrozenInstanceError):
        mapping.sign = {}


def test_the_metadata_header_is_the_json_one_space_indented_a_line_per_comment():
    """The header's format is fixed (files made twice compare equal): a title line, then the JSON indented by 1."""
    text = writer.header_lines({"rate_hz": 100.0, "joints": ["hip", "knee"]}, title="t")
    assert text == ("# t: metadata as JSON on the lines below (strip '# ' to read it); pandas.read_csv(path, "
                    "comment='#') reads the data\n"
                    '# {\n#  "rate_hz": 100.0,\n#  "joints": [\n#   "hip",\n#   "knee"\n#  ]\n# }\n')


def test_output_options_cannot_be_changed_once_made():
    """OutputOptions are frozen: a writer's options stay those it was given (assignment raises)."""
    import dataclasses

    options = writer.OutputOptions()
    with pytest.raises(dataclasses.FrozenInstanceError):
        options.units = "rad"
