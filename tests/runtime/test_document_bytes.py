"""A coefficient file that is not UTF-8, or whose content hash is not 64 hex digits: one line naming what is wrong.

Small cases of what tests/runtime/test_document.py's changed-byte property finds among random bytes, so that
the wheel's run on the oldest numpy reads them cheaply (tests/runtime/oldest_numpy.json).
"""

from __future__ import annotations

import json

import pytest

from gaitdata import document as coefficient_file
from gaitdata.errors import CoefficientFileError


def test_a_byte_that_is_not_utf_8_is_refused_with_its_position(tmp_path, coefficients_path):
    """A 0xff where text was: "is not UTF-8 text: invalid start byte at byte N", N the byte's offset."""
    raw = bytearray(coefficients_path.read_bytes())
    position = raw.index(b'"models"')
    raw[position] = 0xFF
    path = tmp_path / "latin.json"
    path.write_bytes(bytes(raw))
    with pytest.raises(CoefficientFileError, match=rf"is not UTF-8 text: invalid start byte at byte {position}$"):
        coefficient_file.read(path)


@pytest.mark.parametrize("value", ["abc", "G" * 64, 64])
def test_a_content_hash_that_is_not_64_hex_digits_is_refused_by_its_field(tmp_path, coefficients_path, value):
    """``content_sha256`` too short, not hexadecimal, or not text: "content_sha256: must be 64 hex digits"."""
    data = json.loads(coefficients_path.read_text(encoding="utf-8"))
    data["content_sha256"] = value
    path = tmp_path / "hash.json"
    path.write_text(json.dumps(data), encoding="utf-8")
    with pytest.raises(CoefficientFileError, match=rf"^{path}: content_sha256: must be 64 hex digits$"):
        coefficient_file.read(path)
