"""The coefficient JSON: schema, determinism, and refusal of damaged files."""

from __future__ import annotations

import contextlib
import io
import json

import pytest

from gaitdata import document as coefficient_file
from gaitdata.errors import RawDataIntegrityError
from gaitdata.pipeline import export


def _same_up_to_last_digits(fresh, committed, where="") -> list[str]:
    """Differences between two documents: any text or structure, or a number off by more than 1e-9 relative."""
    if isinstance(fresh, dict) and isinstance(committed, dict):
        if set(fresh) != set(committed):
            return [f"{where}: keys {sorted(set(fresh) ^ set(committed))}"]
        return [d for key in fresh for d in _same_up_to_last_digits(fresh[key], committed[key], f"{where}/{key}")]
    if isinstance(fresh, list) and isinstance(committed, list):
        if len(fresh) != len(committed):
            return [f"{where}: {len(fresh)} items, committed {len(committed)}"]
        return [d for k, (a, b) in enumerate(zip(fresh, committed))
                for d in _same_up_to_last_digits(a, b, f"{where}/{k}")]
    if isinstance(fresh, float) or isinstance(committed, float):
        return [] if fresh == pytest.approx(committed, rel=1e-9, abs=1e-12) else [f"{where}: {fresh} != {committed}"]
    return [] if fresh == committed else [f"{where}: {fresh!r} != {committed!r}"]


@pytest.fixture(scope="module")
def fresh_export(tmp_path_factory):
    """One export of data/raw today, with its schema and the presets' data beside it (a build takes seconds).

    Made by `gaitdata reproduce`'s export step (`reproduce._export_coefficients`, which calls
    `export.export`), so that one build serves both: the tests of `gaitdata export`
    (`test_two_exports_are_byte_identical` compares it with a direct `export.export`) and
    `test_reproduce_re_exports_the_presets_data`.
    """
    from gaitdata.pipeline.report import reproduce

    target = tmp_path_factory.mktemp("fresh") / "gaitdata-coefficients.json"
    result = reproduce.ReproduceResult(build_dir=tmp_path_factory.mktemp("build"))
    reproduce._export_coefficients(target, result, lambda line: None)
    assert result.export_path == target
    return target


def test_committed_file_equals_a_fresh_export(fresh_export, coefficients_path):
    """data/fitted holds what `gaitdata export` writes from data/raw today.

    Every text and structure is equal and every number equal to 1e-9 relative: the last of the ten
    significant digits may differ on another CPU (BLAS kernels), so the bytes are compared by
    `test_two_exports_are_byte_identical` on one machine, not across machines.
    """
    fresh = json.loads(fresh_export.read_text(encoding="utf-8"))
    committed = json.loads(coefficients_path.read_text(encoding="utf-8"))
    fresh.pop("content_sha256"), committed.pop("content_sha256")
    assert _same_up_to_last_digits(fresh, committed) == []
    assert (fresh_export.parent / "gaitdata-coefficients.schema.json").read_bytes() == (
        coefficients_path.parent / "gaitdata-coefficients.schema.json"
    ).read_bytes()


def test_two_exports_are_byte_identical(fresh_export, tmp_path):
    """Determinism: the same inputs give the same bytes (a second export beside the module's first)."""
    a = fresh_export.read_bytes()
    b = export.export(tmp_path / "b" / "c.json").read_bytes()
    assert a == b


def test_committed_file_matches_its_schema(coefficients_path):
    """The file validates against the schema written beside it."""
    import jsonschema  # here, not with the module: its import is ~2.6 CPU-s that each xdist worker's collection paid

    document = json.loads(coefficients_path.read_text(encoding="utf-8"))
    schema = json.loads((coefficients_path.parent / "gaitdata-coefficients.schema.json").read_text())
    jsonschema.validate(document, schema)
    assert document["format"] == coefficient_file.FORMAT_ID
    assert set(document["models"]) == {"yi2013", "refit"}


def test_every_input_is_listed_with_its_sha256(coefficients_path):
    """The inputs block names each raw file and its hash, as the manifest does."""
    from gaitdata.pipeline.integrity import read_manifest

    document = json.loads(coefficients_path.read_text(encoding="utf-8"))
    assert {i["path"]: i["sha256"] for i in document["inputs"]} == read_manifest()


@pytest.fixture
def document(coefficients_path):
    return json.loads(coefficients_path.read_text(encoding="utf-8"))


def test_export_refuses_changed_raw_data_and_keeps_the_old_file(repo_copy):
    """A raw file whose sha256 changed stops the export; the previous JSON is left intact."""
    target = repo_copy / "data" / "fitted" / "gaitdata-coefficients.json"
    before = target.read_bytes()
    raw = repo_copy / "data" / "raw" / "oberg1993" / "normal_gait.csv"
    raw.write_text(raw.read_text().replace("61.6", "62.6"))
    with pytest.raises(RawDataIntegrityError, match="oberg1993/normal_gait.csv"):
        export.export(target)
    assert target.read_bytes() == before


def test_changed_values_need_a_new_values_version(document):
    """The numbers of the committed file are those recorded for its values_version."""
    recorded = coefficient_file.VALUES_HISTORY.get(document["values_version"])
    actual = coefficient_file.values_hash(document)
    assert recorded == actual, (
        f"the fitted values changed (values hash {actual}); bump coefficient_file.VALUES_VERSION and "
        "record the new hash in coefficient_file.VALUES_HISTORY"
    )
    assert document["values_version"] == coefficient_file.VALUES_VERSION


@pytest.mark.parametrize("name", ["gaitdata-scenarios.json", "gaitdata-coefficients.schema.json"])
def test_export_refuses_two_of_its_files_at_one_path(tmp_path, name):
    """Issue 16 item 16: `export --out d/gaitdata-scenarios.json` would write two files to one path: refused first.

    The three exported files are written all or none; nothing in the directory changes.
    """
    from gaitdata.cli import main

    for existing in ("gaitdata-scenarios.json", "gaitdata-coefficients.schema.json"):
        (tmp_path / existing).write_text("previous\n")
    err = io.StringIO()
    with contextlib.redirect_stderr(err):
        status = main(["export", "--out", str(tmp_path / name)])
    lines = err.getvalue().strip().splitlines()
    assert status == 2 and len(lines) == 1 and "need three paths" in lines[0], err.getvalue()
    assert sorted(p.name for p in tmp_path.iterdir()) == ["gaitdata-coefficients.schema.json",
                                                           "gaitdata-scenarios.json"]
    assert all(p.read_text() == "previous\n" for p in tmp_path.iterdir())


def test_reproduce_re_exports_the_presets_data(fresh_export, tmp_path):
    """Issue 16 item 22: reproduce's export writes gaitdata-scenarios.json beside the coefficients (and its schema).

    So a changed data/raw/protocols reaches the presets page; the bytes are those of `export_scenarios`.
    The export is the module's (`fresh_export`, reproduce's export step into a directory of its own).
    """
    from gaitdata.pipeline import presets

    written = fresh_export.parent
    assert sorted(p.name for p in written.iterdir()) == ["gaitdata-coefficients.json",
                                                          "gaitdata-coefficients.schema.json",
                                                          "gaitdata-scenarios.json"]
    expected = presets.export_scenarios(tmp_path / presets.SCENARIOS_FILENAME)
    assert (written / "gaitdata-scenarios.json").read_bytes() == expected.read_bytes()


@pytest.mark.parametrize("key, value", [("definition", 5), ("sources", "x"), ("coefficient_order", "descending")])
def test_a_document_off_the_schema_is_refused_where_jsonschema_says(document, key, value):
    """`validate_with_schema` (schema checked once per process) refuses as `jsonschema.validate` would, in one line."""
    import jsonschema

    from gaitdata.errors import CoefficientFileError

    export.validate_with_schema(document)
    document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["step_length_m"][key] = value
    document["content_sha256"] = coefficient_file.content_hash(document)  # past the runtime's own checks
    with pytest.raises(jsonschema.ValidationError) as expected:
        jsonschema.validate(document, export.SCHEMA)
    where = "/".join(str(p) for p in expected.value.absolute_path)
    with pytest.raises(CoefficientFileError) as refused:
        export.validate_with_schema(document, path="c.json", allow_unreleased_values=True)
    assert str(refused.value) == (f"c.json: does not match the coefficient schema at {where}: "
                                  f"{expected.value.message}")
    assert where.endswith(f"step_length_m/{key}") and "\n" not in str(refused.value)
