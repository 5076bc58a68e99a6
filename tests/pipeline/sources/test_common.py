"""Verified reads of raw files: every load checks the bytes; a parse or a derived table is reused for the same bytes."""

from __future__ import annotations

import pytest

from gaitdata.errors import RawDataIntegrityError
from gaitdata.pipeline.sources import _common, oberg1993, snyder1977


def test_a_reused_parse_is_the_callers_own_copy():
    """Changing a table read before does not change the next read of the same file."""
    first = _common.read_raw_csv(oberg1993.RAW_FILE)
    column = first.select_dtypes("number").columns[0]
    first.loc[:, column] = -1.0
    first.attrs["note"] = "changed"
    second = _common.read_raw_csv(oberg1993.RAW_FILE)
    assert (second[column] != -1.0).all() and "note" not in second.attrs
    assert second.equals(_common.read_raw_csv(oberg1993.RAW_FILE))


def test_a_changed_file_is_refused_after_it_was_read(tampered):
    """The bytes are checked at every read: a file parsed before and then edited is refused, not served."""
    assert not _common.read_raw_csv(oberg1993.RAW_FILE).empty
    assert not snyder1977.leg_proportions().empty
    for relative, read in ((oberg1993.RAW_FILE, lambda: _common.read_raw_csv(oberg1993.RAW_FILE)),
                           (snyder1977.RAW_FILE, snyder1977.leg_proportions)):
        tampered(relative)
        with pytest.raises(RawDataIntegrityError, match=relative):
            read()


def test_leg_proportions_reused_are_the_derived_table_and_the_callers_own():
    """The derived Snyder table served again equals one derived afresh from `group_means`, and is a copy."""
    again = snyder1977.leg_proportions()
    fresh = snyder1977._leg_proportions(snyder1977.group_means())
    assert again.equals(fresh) and again.attrs == fresh.attrs
    again.loc[:, "stature_cm"] = -1.0
    again.attrs["derived_columns"].clear()
    assert snyder1977.leg_proportions().equals(fresh)
    assert snyder1977.leg_proportions().attrs == fresh.attrs


def test_verified_sha256_is_the_manifest_entry():
    """The key of a derived result is the file's checked sha256, as listed."""
    from gaitdata.pipeline.integrity import read_manifest

    assert _common.verified_sha256(snyder1977.RAW_FILE) == read_manifest()[snyder1977.RAW_FILE]
