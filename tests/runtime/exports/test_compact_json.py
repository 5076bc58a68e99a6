"""`exports.compact.write_json_document` writes what ``json.dump`` wrote before (C encoder, same text)."""

from __future__ import annotations

import json

from gaitdata.exports.compact import write_json_document


def test_the_written_document_is_json_dump_text_and_one_line(tmp_path):
    """Floats (repr, inf-free), nested lists, unicode and key order as ``json.dump(..., separators=(",", ":"))``."""
    document = {"format": "gaitdata-table", "note": "Öberg 1993 — 0.1 + 0.2", "speeds_mps": [0.1 + 0.2, 1e-17, 2.5],
                "rows": [[1.0, -0.0, 123456789.123456789], []], "nested": {"b": None, "a": True, "n": 3}}
    [path] = write_json_document(tmp_path / "t.json", document)
    with (tmp_path / "reference.json").open("w", encoding="utf-8", newline="") as handle:
        json.dump(document, handle, separators=(",", ":"))
        handle.write("\n")
    assert path.read_bytes() == (tmp_path / "reference.json").read_bytes()
    assert path.read_bytes().count(b"\n") == 1 and json.loads(path.read_text(encoding="utf-8")) == document
