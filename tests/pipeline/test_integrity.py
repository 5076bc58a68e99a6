"""The raw-data manifest: only files below data/raw, readable, with their sha256."""

from __future__ import annotations

import pytest

from gaitdata.errors import RawDataIntegrityError
from gaitdata.pipeline import integrity


def _append(repo_copy, line: str) -> None:
    manifest = repo_copy / "data" / "raw" / "MANIFEST.sha256"
    manifest.write_text(manifest.read_text() + line + "\n")


@pytest.mark.parametrize("entry", ["/etc/hostname", "../../etc/passwd", "oberg1993/../../../etc/passwd"])
def test_manifest_entries_outside_data_raw_are_refused(repo_copy, entry):
    """Absolute paths and paths that climb out of data/raw are refused before any file is read."""
    _append(repo_copy, "0" * 64 + "  " + entry)
    with pytest.raises(RawDataIntegrityError, match="not a path below data/raw"):
        integrity.read_manifest()


def test_a_symlink_leading_out_of_data_raw_is_refused(repo_copy):
    """A listed name that is a link to a file outside data/raw is refused."""
    (repo_copy / "data" / "raw" / "escape.txt").symlink_to("/etc/hostname")
    _append(repo_copy, "0" * 64 + "  escape.txt")
    with pytest.raises(RawDataIntegrityError, match="leads outside data/raw"):
        integrity.read_manifest()


def test_a_linked_directory_leading_out_of_data_raw_is_refused(repo_copy):
    """A listed file below a directory link that leads out is refused (the link is not the last component)."""
    outside = repo_copy / "outside"
    (outside / "deep").mkdir(parents=True)
    (outside / "deep" / "values.csv").write_text("a\n1\n")
    (repo_copy / "data" / "raw" / "linked").symlink_to(outside)
    _append(repo_copy, "0" * 64 + "  linked/deep/values.csv")
    with pytest.raises(RawDataIntegrityError, match="leads outside data/raw"):
        integrity.read_manifest()


def test_links_that_stay_inside_data_raw_are_accepted(repo_copy):
    """A link to another place below data/raw, and a listed name not yet on disk, are inside."""
    raw = repo_copy / "data" / "raw"
    (raw / "alias").symlink_to(raw / "oberg1993")
    _append(repo_copy, "0" * 64 + "  alias/normal_gait.csv")
    _append(repo_copy, "0" * 64 + "  not_yet/written.csv")
    manifest = integrity.read_manifest()
    assert {"alias/normal_gait.csv", "not_yet/written.csv"} <= set(manifest)


def test_data_raw_itself_is_not_a_listed_file(repo_copy):
    """An entry naming data/raw itself (``.``) is refused: it is no file below it."""
    _append(repo_copy, "0" * 64 + "  .")
    with pytest.raises(RawDataIntegrityError, match="data/raw"):
        integrity.read_manifest()


def test_non_utf8_manifest_is_one_error(repo_copy):
    """A manifest that is not text is refused with the byte position, not a traceback."""
    (repo_copy / "data" / "raw" / "MANIFEST.sha256").write_bytes(b"\xff\xfe garbage")
    with pytest.raises(RawDataIntegrityError, match="not UTF-8"):
        integrity.read_manifest()


def test_every_listed_file_matches(repo_copy):
    """The committed manifest and files agree."""
    assert len(integrity.verify_all()) >= 20
