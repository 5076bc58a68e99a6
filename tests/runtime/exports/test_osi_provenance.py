"""What made an OSI trace travels with it: an MCAP file's ``gaitdata`` record, a sidecar beside either container."""

from __future__ import annotations

import json

import pytest

import gaitdata
from gaitdata import GaitModel
from gaitdata import trajectory as tr
from gaitdata.cli import main
from gaitdata.errors import InputValueError
from gaitdata.exports import osi_trace
from gaitdata.exports.osi_trace import MCAP_METADATA_NAME, read_mcap_trace, read_osi_trace, trace_metadata

RATE_HZ = 20.0


@pytest.fixture(scope="module")
def walk():
    """One second of walking at 5 km/h, `RATE_HZ` samples per second."""
    return tr.plan_trajectory(GaitModel.load(), 5 / 3.6, RATE_HZ, duration_s=1.0)


def _mcap_records(path) -> dict:
    from mcap.reader import make_reader

    with open(path, "rb") as handle:
        return {record.name: dict(record.metadata) for record in make_reader(handle).iter_metadata()}


def test_an_mcap_trace_says_what_made_it(tmp_path, walk):
    """The record names the gaitdata version and the coefficient file, and holds the whole document, options too."""
    path = osi_trace.write_osi_trace(tmp_path / "walk.mcap", walk, height_m=1.8, options={"run": "lab 3"})
    record = _mcap_records(path)[MCAP_METADATA_NAME]
    document = json.loads(record["document"])
    model = GaitModel.load()
    assert record["gaitdata_version"] == gaitdata.__version__ == document["gaitdata_version"]
    assert record["content_sha256"] == model.content_sha256 == document["coefficients"]["content_sha256"]
    assert record["values_version"] == model.values_version
    assert document == trace_metadata(walk, height_m=1.8, fmt="mcap", options={"run": "lab 3"})
    assert document["options"] == {"run": "lab 3"} and document["notes"] == walk.notes
    assert document["trace"]["height_m"] == 1.8 and document["trace"]["rate_hz"] == RATE_HZ
    assert document["file_format"] == "mcap" and document["columns"] == []
    assert len(read_mcap_trace(path)) == len(walk)


@pytest.mark.parametrize("fmt", ["osi", "mcap"])
def test_a_sidecar_is_written_beside_either_container(tmp_path, walk, fmt):
    """``metadata="sidecar"``: ``<path>.json`` is the trace's document; the messages are those written without it."""
    path = osi_trace.write_osi_trace(tmp_path / f"walk.{fmt}", walk, height_m=1.7, metadata="sidecar",
                                     rate_hz=10.0)
    plain = osi_trace.write_osi_trace(tmp_path / f"plain.{fmt}", walk, height_m=1.7, rate_hz=10.0)
    sidecar = json.loads((tmp_path / f"walk.{fmt}.json").read_text(encoding="utf-8"))
    assert sidecar == trace_metadata(walk, height_m=1.7, fmt=fmt, rate_hz=10.0)
    read = read_mcap_trace if fmt == "mcap" else read_osi_trace
    assert read(path) == read(plain) and len(read(path)) == len(walk) // 2
    if fmt == "mcap":
        assert json.loads(_mcap_records(path)[MCAP_METADATA_NAME]["document"]) == sidecar


@pytest.mark.parametrize("fmt", ["osi", "mcap"])
def test_a_failed_write_leaves_the_trace_and_its_sidecar_as_they_were(tmp_path, walk, monkeypatch, fmt):
    """Both or neither: a failure while the sidecar pair is written keeps both previous files."""
    path = tmp_path / f"walk.{fmt}"
    osi_trace.write_osi_trace(path, walk, height_m=1.7, metadata="sidecar")
    before = path.read_bytes(), (tmp_path / f"walk.{fmt}.json").read_bytes()

    def broken(*args):
        args[-1 if fmt == "mcap" else 0].write(b"half a trace")
        raise OSError("disk full")
    monkeypatch.setattr(osi_trace, "_copy_mcap" if fmt == "mcap" else "_write_binary", broken)
    with pytest.raises(Exception, match="disk full"):
        osi_trace.write_osi_trace(path, walk, height_m=1.9, metadata="sidecar")
    assert (path.read_bytes(), (tmp_path / f"walk.{fmt}.json").read_bytes()) == before
    assert sorted(p.name for p in tmp_path.iterdir()) == [f"walk.{fmt}", f"walk.{fmt}.json"]


def test_a_text_header_is_refused_naming_the_value(tmp_path, walk):
    """A trace has no text header: ``metadata="header"`` is refused before anything is written."""
    with pytest.raises(InputValueError, match="trace metadata 'header': give None or 'sidecar'"):
        osi_trace.write_osi_trace(tmp_path / "walk.osi", walk, height_m=1.7, metadata="header")
    assert list(tmp_path.iterdir()) == []


def test_the_commands_record_their_options_in_the_trace(capsys, tmp_path):
    """``trajectory --out F.osi --metadata sidecar`` and ``scenario run --osi-trace F.mcap``: the options, the notes."""
    assert main(["trajectory", "--speed-kmh", "5", "--duration", "1", "--rate", "20", "--out",
                 str(tmp_path / "walk.osi"), "--metadata", "sidecar"]) == 0
    sidecar = json.loads((tmp_path / "walk.osi.json").read_text(encoding="utf-8"))
    assert sidecar["options"]["rate"] == "20" and sidecar["options"]["metadata"] == "sidecar"
    assert main(["scenario", "run", "CPNA", "--rate", "20", "--out", str(tmp_path / "cpna.csv"),
                 "--osi-trace", str(tmp_path / "cpna.mcap")]) == 0
    capsys.readouterr()
    document = json.loads(_mcap_records(tmp_path / "cpna.mcap")[MCAP_METADATA_NAME]["document"])
    notes = document["options"]["scenario_notes"]
    assert document["options"]["name"] == "CPNA" and any("CPNA" in note for note in notes)
