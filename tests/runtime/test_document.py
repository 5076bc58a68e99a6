"""Reading the coefficient file: structure, hash, and refusal of damaged or tampered files."""

from __future__ import annotations

import hashlib
import json
import re

import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitdata import document as coefficient_file
from gaitdata.errors import CoefficientFileError


def _write(tmp_path, document) -> str:
    path = tmp_path / "c.json"
    path.write_bytes(coefficient_file.canonical_bytes(document))
    return path


@pytest.fixture
def document(coefficients_path):
    return json.loads(coefficients_path.read_text(encoding="utf-8"))


def test_tampered_coefficient_is_refused(tmp_path, document):
    """Editing one number without re-exporting breaks the content hash."""
    params = document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]
    params["step_length_m"]["coefficients"][0] += 0.01
    with pytest.raises(CoefficientFileError, match="content hash mismatch"):
        coefficient_file.read(_write(tmp_path, document))


@pytest.mark.parametrize(
    "change, message",
    [
        (lambda d: d.update(format="something-else"), "not a gaitdata coefficient file"),
        (lambda d: d.update(schema_version="2.0.0"), "schema_version '2.0.0' is not supported"),
        (lambda d: d.pop("inputs"), "inputs: must be a list of {path, sha256}"),
        (lambda d: d["models"].pop("yi2013"), "must hold the model sets yi2013 and refit"),
    ],
)
def test_wrong_format_version_or_shape_is_refused(tmp_path, document, change, message):
    """Format id, major schema version and shape are checked before anything is used."""
    change(document)
    document["content_sha256"] = coefficient_file.content_hash(document)
    with pytest.raises(CoefficientFileError, match=message):
        coefficient_file.read(_write(tmp_path, document))


def test_truncated_file_is_refused(tmp_path, coefficients_path):
    """A file cut short says it is not valid JSON, with the position."""
    path = tmp_path / "c.json"
    path.write_bytes(coefficients_path.read_bytes()[:500])
    with pytest.raises(CoefficientFileError, match="not valid JSON"):
        coefficient_file.read(path)


def test_missing_and_empty_files_are_refused(tmp_path):
    """Missing and empty files name the path."""
    with pytest.raises(CoefficientFileError, match="not found"):
        coefficient_file.read(tmp_path / "nope.json")
    (tmp_path / "empty.json").write_text("")
    with pytest.raises(CoefficientFileError, match="empty"):
        coefficient_file.read(tmp_path / "empty.json")




def test_packaged_file_loads_without_jsonschema():
    """The runtime reads and checks the file with the standard library alone (no jsonschema import)."""
    import subprocess
    import sys

    code = ("import sys, gaitdata; gaitdata.GaitModel.load().params(1.2); "
            "print(','.join(m for m in ('jsonschema', 'pandas', 'scipy', 'gaitdata.pipeline') if m in sys.modules))")
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    assert result.stdout.strip() == ""


def test_non_finite_numbers_are_refused_at_parse_time(tmp_path, document):
    """NaN and Infinity are not JSON numbers; a file holding them is refused before anything is used."""
    text = coefficient_file.canonical_bytes(document).decode()
    first = str(
        document["models"]["refit"]["populations"]["adult"]["walk"]["parameters"]["step_length_m"]["coefficients"][0])
    path = tmp_path / "nan.json"
    path.write_text(text.replace(first, "NaN", 1))
    with pytest.raises(CoefficientFileError, match="NaN is not allowed"):
        coefficient_file.read(path)


def test_content_hash_covers_every_field_but_itself(document):
    """Changing any field changes the hash; the hash field itself does not take part."""
    before = coefficient_file.content_hash(document)
    document["content_sha256"] = "0" * 64
    assert coefficient_file.content_hash(document) == before
    document["default_model"] = "yi2013"
    assert coefficient_file.content_hash(document) != before


def test_released_values_are_pinned(document):
    """The committed file's values hash is the one recorded for its values_version."""
    assert coefficient_file.VALUES_HISTORY[document["values_version"]] == coefficient_file.values_hash(document)


def _rehashed(document) -> dict:
    document["content_sha256"] = coefficient_file.content_hash(document)
    return document


def _walk(document) -> dict:
    return document["models"]["refit"]["populations"]["adult"]["walk"]


@pytest.mark.parametrize("tamper, fragment", [
    (lambda d: _walk(d)["parameters"]["step_length_m"]["coefficients"].__setitem__(0, -5.0),
     "physical values lie in 0-5 m"),
    (lambda d: _walk(d)["parameters"]["knee_swing_flexion_deg"]["coefficients"].__setitem__(0, 1e6),
     "physical values lie in -90-180 deg"),
    (lambda d: _walk(d)["parameters"]["hip_flexion_pct"]["coefficients"].__setitem__(0, 250.0), "%cycle"),
    (lambda d: _walk(d).__setitem__("speed_domain_mps", [2.0, 0.5]), "speed_domain_mps"),
    (lambda d: d["models"]["refit"]["leg_length_to_height_ratio"].__setitem__("ratio", -0.53),
     "ratio must be a number"),
    (lambda d: d["models"]["refit"]["leg_length_to_height_ratio"].__setitem__("ratio", "abc"),
     "ratio must be a number"),
    (lambda d: d["trajectory_templates"]["gaits"]["walk"]["templates"][0].pop("joints"), "joints: must hold"),
    (lambda d: d["trajectory_templates"].__setitem__("segment_points", "x"), "segment_points"),
    (lambda d: d["trajectory_templates"]["gaits"]["walk"]["templates"][0].__setitem__("dimensionless_speed", "fast"),
     "dimensionless_speed"),
    (lambda d: d.__setitem__("written_by", {"package": "gaitdata", "version": "1", "x": [[[[1]]]]}), "written_by"),
])
def test_rehashed_tampering_is_refused_by_structure_or_physics(tmp_path, document, tamper, fragment):
    """A tampered file whose content hash was recomputed is still refused, naming where and what is valid."""
    tamper(document)
    path = _write(tmp_path, _rehashed(document))
    with pytest.raises(CoefficientFileError, match=re.escape(fragment)):
        coefficient_file.read(path, allow_unreleased_values=True)


def test_values_that_differ_from_their_release_are_refused_unless_allowed(tmp_path, document):
    """Recomputing the content hash is not enough.

    Released values are pinned; an explicit option loads them, flagged.
    """
    from gaitdata import GaitModel

    _walk(document)["parameters"]["step_length_m"]["coefficients"][0] += 0.01
    path = _write(tmp_path, _rehashed(document))
    with pytest.raises(CoefficientFileError, match="differ from release"):
        GaitModel.load(path)
    model = GaitModel.load(path, allow_unreleased_values=True)
    assert "differ from release" in model.values_note


def test_deep_nesting_and_huge_files_are_refused_in_one_line(tmp_path):
    """Nesting is measured before parsing (no RecursionError); size is capped before reading."""
    deep = tmp_path / "deep.json"
    deep.write_text("[" * 100_000 + "]" * 100_000)
    with pytest.raises(CoefficientFileError, match="nests 100000 levels deep"):
        coefficient_file.read(deep)
    huge = tmp_path / "huge.json"
    with open(huge, "wb") as handle:
        handle.truncate(coefficient_file.MAX_FILE_BYTES + 1)
    with pytest.raises(CoefficientFileError, match="at most"):
        coefficient_file.read(huge)


@pytest.mark.parametrize("literal, fragment", [("1" + "0" * 309, "too large for a float"),
                                               ("7" * 5000, "an integer of 5000 digits")])
@pytest.mark.parametrize("rehash", [False, True])
def test_huge_integers_are_refused_in_one_line(tmp_path, document, literal, fragment, rehash):
    """Issue 16 item 8: an integer over ~1e308 (OverflowError) or of 5,000 digits (ValueError) is refused by name.

    Written into a coefficient as JSON text, with or without the hash recomputed (which a 5,000-digit
    integer makes impossible to print): one CoefficientFileError, never another exception.
    """
    _walk(document)["parameters"]["step_length_m"]["coefficients"][0] = "HUGE"
    if rehash:
        _rehashed(document)
    path = tmp_path / "c.json"
    path.write_text(json.dumps(document).replace('"HUGE"', literal), encoding="utf-8")
    with pytest.raises(CoefficientFileError, match=fragment):
        coefficient_file.read(path, allow_unreleased_values=True)
    _walk(document)["parameters"]["step_length_m"]["coefficients"][0] = 10 ** 309   # a dict given directly
    with pytest.raises(CoefficientFileError, match="coefficients: must be a list of 1 to 8 finite numbers"):
        coefficient_file.validate(document, allow_unreleased_values=True)


def _published_walk(document) -> dict:
    return document["models"]["yi2013"]["populations"]["adult"]["walk"]


@pytest.mark.parametrize("tamper, fragment", [
    (lambda d: _published_walk(d)["parameters"]["step_length_m"].__setitem__("coefficients", "abc"),
     "yi2013/populations/adult/walk/parameters/step_length_m/coefficients"),
    (lambda d: _published_walk(d)["parameters"].__setitem__("step_length_m", [1, 2]), "must be an object"),
    (lambda d: _published_walk(d)["parameters"]["hip_range_deg"].__setitem__("unit", "furlongs"), "unit"),
    (lambda d: _published_walk(d).__setitem__("reference_leg_length_m", "tall"), "reference_leg_length_m"),
    (lambda d: _published_walk(d).__setitem__("parameters", None), "parameters: must be a non-empty object"),
])
def test_a_malformed_published_block_is_refused_with_unreleased_values_allowed(tmp_path, document, tamper,
                                                                               fragment):
    """Issue 16 item 8: the yi2013 set is structure-checked too (not for physics): no internal error later."""
    from gaitdata.cli import main

    tamper(document)
    path = _write(tmp_path, _rehashed(document))
    with pytest.raises(CoefficientFileError, match=re.escape(fragment)):
        coefficient_file.read(path, allow_unreleased_values=True)
    assert main(["params", "--speed", "1.2", "--model", "yi2013", "--coefficients", str(path),
                 "--allow-unreleased-values"]) == 1


def test_the_physical_check_covers_the_whole_domain(tmp_path, document):
    """Issue 16 item 8: a quadratic step frequency of 0.2 / 0.2 / 9.9 at the domain's bottom, middle and top
    (in the fit's dimensionless cadence, which the check compared with 0-10 steps/s) dips below 0 steps/s
    between them (-3.3 steps/s with values 0.2.x): refused at load (3 samples let it through, and params
    printed the negative value).
    """
    block = _walk(document)
    spec = block["parameters"]["step_frequency_steps_per_s"]
    leg = block["reference_leg_length_m"]
    lo, hi = (v / (9.80665 * leg) ** 0.5 for v in block["speed_domain_mps"])
    mid = 0.5 * (lo + hi)
    a = (9.9 - 0.2) / ((hi - lo) * (hi - mid))  # f = 0.2 + a (x - lo)(x - mid): 0.2, 0.2, 9.9
    spec["coefficients"] = [0.2 + a * lo * mid, -a * (lo + mid), a]
    spec.pop("prediction", None)
    lowest = (0.2 - a * ((mid - lo) / 2) ** 2) * (9.80665 / leg) ** 0.5   # steps/s
    assert -9.9 < lowest < -1.0   # the dip the three samples miss (its depth depends on the domain's ends)
    path = _write(tmp_path, _rehashed(document))
    with pytest.raises(CoefficientFileError, match=r"step_frequency_steps_per_s: gives -\d") as refused:
        coefficient_file.read(path, allow_unreleased_values=True)
    said = float(re.search(r"gives (-[\d.]+) steps/s inside its domain", str(refused.value)).group(1))
    assert said == pytest.approx(lowest, abs=0.01)   # the dip's own depth, found between the three samples


def _read_with_every_check(path, *, allow_unreleased_values: bool = False) -> dict:
    """What `read` did before its release shortcut: depth, parse, then every check of `validate`."""
    raw = coefficient_file._file_bytes(path)
    coefficient_file._check_depth(raw, path)
    document = coefficient_file._parse_or_refuse(raw, path)
    coefficient_file.validate(document, path=path, allow_unreleased_values=allow_unreleased_values)
    return document


def _outcome(read, path, allow: bool):
    """The document read, or the refusal's message."""
    try:
        return read(path, allow_unreleased_values=allow)
    except CoefficientFileError as exc:
        return f"refused: {exc}"


def test_the_current_release_passes_every_check(tmp_path, coefficients_path):
    """The premise of `read`'s shortcut: release VALUES_VERSION (the committed file) passes every check.

    A copy with other bytes (indented by 4) holds the same values and is read by that shortcut.
    """
    document = _read_with_every_check(coefficients_path)
    assert document["values_version"] == coefficient_file.VALUES_VERSION
    assert coefficient_file.values_hash(document) == coefficient_file.VALUES_HISTORY[coefficient_file.VALUES_VERSION]
    assert coefficient_file._is_current_release(document, coefficients_path)
    assert coefficient_file.read(coefficients_path) == document
    copy = tmp_path / "indented.json"
    copy.write_text(json.dumps(document, indent=4), encoding="utf-8")
    assert coefficient_file.file_digest(copy.read_bytes()) != coefficient_file.PACKAGED_FILE_BLAKE2B
    assert coefficient_file.read(copy) == document


def test_the_packaged_file_is_the_release_s_file_byte_for_byte(coefficients_path):
    """The premise of `read`'s byte shortcut: the file of the recorded digest is this release and passes every check."""
    raw = coefficients_path.read_bytes()
    digest = coefficient_file.file_digest(raw)
    assert digest == coefficient_file.PACKAGED_FILE_BLAKE2B, (
        f"the packaged coefficient file's bytes changed (an export): record document.PACKAGED_FILE_BLAKE2B = {digest!r}"
    )
    assert digest == hashlib.blake2b(raw, digest_size=32).hexdigest()   # what `b2sum -l 256` prints
    document = _read_with_every_check(coefficients_path)
    assert document["values_version"] == coefficient_file.VALUES_VERSION
    assert coefficient_file.read(coefficients_path) == document


def test_the_packaged_file_is_only_parsed(coefficients_path, monkeypatch):
    """The file with the recorded bytes is parsed and returned: no check runs again (the test above ran them)."""
    def refuse(*args, **kwargs):
        raise AssertionError("a check ran")

    for name in ("validate", "_is_current_release", "_check_depth", "_parse", "_check_header", "_sha256"):
        monkeypatch.setattr(coefficient_file, name, refuse)
    assert coefficient_file.read(coefficients_path) == json.loads(coefficients_path.read_text(encoding="utf-8"))
    assert coefficient_file.read(coefficients_path, allow_unreleased_values=True)["values_version"] == \
        coefficient_file.VALUES_VERSION


def _first_number_after(text: str, key: str) -> tuple[int, int]:
    """Span of the first number after ``key`` in the file's text."""
    match = re.compile(r"-?\d+(\.\d+)?(e-?\d+)?").search(text, text.index(key) + len(key))
    return match.start(), match.end()


def _one_digit_changed(text: str, key: str) -> str:
    """``text`` with the last digit of the first number after ``key`` changed (the file keeps its size)."""
    _, end = _first_number_after(text, key)
    return text[:end - 1] + str((int(text[end - 1]) + 1) % 10) + text[end:]


def _content_hash_changed(text: str) -> str:
    """``text`` with the first hex digit of its content hash changed."""
    at = text.index('"content_sha256": "') + len('"content_sha256": "')
    return text[:at] + ("1" if text[at] == "0" else "0") + text[at + 1:]


def _rehashed_text(text: str) -> str:
    """An edited file's text with its content hash recomputed in place (64 hex digits: the size is kept)."""
    document = json.loads(text)
    return text.replace(document["content_sha256"], coefficient_file.content_hash(document), 1)


#: Edits of the committed file's text that keep its size in bytes, by what they change.
_SAME_SIZE_EDITS = {
    "a coefficient's digit": lambda t: _one_digit_changed(t, '"coefficients": ['),
    "a coefficient's digit, rehashed": lambda t: _rehashed_text(_one_digit_changed(t, '"coefficients": [')),
    "a template point's digit": lambda t: _one_digit_changed(t, '"segments": ['),
    "a template point's digit, rehashed": lambda t: _rehashed_text(_one_digit_changed(t, '"segments": [')),
    "the leg-length ratio, rehashed": lambda t: _rehashed_text(_one_digit_changed(t, '"ratio": ')),
    "the writer's version (the file's end)": lambda t: _one_digit_changed(t, '"written_by": {'),
    "the release's name": lambda t: _one_digit_changed(t, '"values_version": "'),
    "the release's name, rehashed": lambda t: _rehashed_text(_one_digit_changed(t, '"values_version": "')),
    "the schema's major version": lambda t: t.replace(
        f'"schema_version": "{coefficient_file.SCHEMA_VERSION.split(".")[0]}.', '"schema_version": "9.', 1),
    "a digit of the content hash": _content_hash_changed,
    "the first byte": lambda t: "[" + t[1:],
    "the final newline as a space (the same document)": lambda t: t[:-1] + " ",
    "an indent as a tab (the same document)": lambda t: t.replace("\n  ", "\n\t ", 1),
}


@pytest.mark.parametrize("allow", [False, True])
@pytest.mark.parametrize("edit", sorted(_SAME_SIZE_EDITS))
def test_an_edit_of_the_packaged_file_that_keeps_its_size_gets_every_check(tmp_path, coefficients_path, edit, allow):
    """The byte shortcut reads nothing but the release's exact bytes: an edit anywhere (the same size) is read or
    refused, with the same message, as by every check.
    """
    text = coefficients_path.read_text(encoding="utf-8")
    edited = _SAME_SIZE_EDITS[edit](text)
    assert edited != text and len(edited.encode("utf-8")) == len(text.encode("utf-8"))
    path = tmp_path / "edited.json"
    path.write_text(edited, encoding="utf-8")
    outcome = _outcome(coefficient_file.read, path, allow)
    assert outcome == _outcome(_read_with_every_check, path, allow)
    if edit.endswith("(the same document)"):
        assert outcome == json.loads(text)
    elif allow and edit.endswith("rehashed"):   # other values or an unknown release, allowed: read
        assert isinstance(outcome, dict) and outcome != json.loads(text)
    else:
        assert str(outcome).startswith("refused: ")


def test_the_release_shortcut_skips_only_the_checks_of_the_values(tmp_path, coefficients_path, monkeypatch):
    """The committed file (and a re-indented copy) loads without `validate`; any other file goes through it."""
    def refuse(*args, **kwargs):
        raise CoefficientFileError("validate was called")

    monkeypatch.setattr(coefficient_file, "validate", refuse)
    assert coefficient_file.read(coefficients_path)["values_version"] == coefficient_file.VALUES_VERSION
    document = json.loads(coefficients_path.read_text(encoding="utf-8"))
    reindented = tmp_path / "reindented.json"
    reindented.write_text(json.dumps(document, indent=4), encoding="utf-8")   # same content: same hashes
    assert coefficient_file.read(reindented) == document
    _walk(document)["parameters"]["step_length_m"]["coefficients"][0] += 0.01
    with pytest.raises(CoefficientFileError, match="validate was called"):
        coefficient_file.read(_write(tmp_path, _rehashed(document)), allow_unreleased_values=True)


def _deep(levels: int):
    value: list = []
    for _ in range(levels - 1):
        value = [value]
    return value


def _then_rehashed(change):
    """A tamper: ``change`` the document, then recompute its content hash."""
    def tamper(document):
        change(document)
        return _rehashed(document)
    return tamper


def _as_is(change):
    """A tamper: ``change`` the document and leave its content hash as it was."""
    def tamper(document):
        change(document)
        return document
    return tamper


_RELEASE_TAMPERS = {
    "content hash of another file": _as_is(lambda d: d.__setitem__("content_sha256", "0" * 64)),
    "an edited input, not rehashed": _as_is(lambda d: d["inputs"][0].__setitem__("path", "elsewhere.csv")),
    "an edited input, rehashed": _then_rehashed(lambda d: d["inputs"][0].__setitem__("path", "x.csv")),
    "deep nesting beside the values": _then_rehashed(lambda d: d.__setitem__("extra", _deep(40))),
    "an input with deep nesting": _then_rehashed(lambda d: d["inputs"][0].__setitem__("x", _deep(35))),
    "another release's name": _then_rehashed(lambda d: d.__setitem__("values_version", "0.2.0")),
    "an unknown release's name": _then_rehashed(lambda d: d.__setitem__("values_version", "9.9.9")),
    "a bad writer": _then_rehashed(lambda d: d.__setitem__("written_by", {"package": "x"})),
    "another format": _then_rehashed(lambda d: d.__setitem__("format", "x")),
    "schema 2": _then_rehashed(lambda d: d.__setitem__("schema_version", "2.0.0")),
    "schema 1.0.0": _then_rehashed(lambda d: d.__setitem__("schema_version", "1.0.0")),
    "no default model set": _then_rehashed(lambda d: d.__setitem__("default_model", "x")),
    "no templates": _then_rehashed(lambda d: d.pop(coefficient_file.TEMPLATES_KEY)),
    "an extra field": _then_rehashed(lambda d: d.__setitem__("note", "hello")),
}


@pytest.mark.parametrize("allow", [False, True])
@pytest.mark.parametrize("tamper", sorted(_RELEASE_TAMPERS))
def test_the_release_shortcut_agrees_with_every_check(tmp_path, coefficients_path, tamper, allow):
    """A file with the release's values, changed elsewhere: read or refused (same message) as by every check."""
    document = json.loads(coefficients_path.read_text(encoding="utf-8"))
    path = _write(tmp_path, _RELEASE_TAMPERS[tamper](document))
    assert _outcome(coefficient_file.read, path, allow) == _outcome(_read_with_every_check, path, allow)


@settings(max_examples=40, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])
@given(position=st.integers(min_value=0), byte=st.integers(min_value=0, max_value=255))
def test_a_changed_byte_is_read_or_refused_as_by_every_check(tmp_path, coefficients_path, position, byte):
    """One byte of the committed file changed anywhere: the same document or the same message as every check gives."""
    raw = bytearray(coefficients_path.read_bytes())
    raw[position % len(raw)] = byte
    path = tmp_path / "changed.json"
    path.write_bytes(bytes(raw))
    for allow in (False, True):
        assert _outcome(coefficient_file.read, path, allow) == _outcome(_read_with_every_check, path, allow)

def test_a_coefficient_file_over_the_readme_s_8_mb_is_refused_by_its_size(tmp_path):
    """A (sparse) file of 8 MiB + 1 byte, the README's limit, is refused by its size before anything is read."""
    from gaitdata.errors import CoefficientFileError

    path = tmp_path / "big.json"
    with open(path, "wb") as handle:
        handle.truncate(8 * 1024 * 1024 + 1)
    with pytest.raises(CoefficientFileError, match=r"is 8388609 bytes; at most 8388608 are read"):
        coefficient_file.read(path)


def test_an_integer_longer_than_400_digits_is_refused_before_it_is_parsed(tmp_path):
    """A coefficient file holding a 401-digit integer is refused by its length, not left to overflow a float."""
    from gaitdata.errors import CoefficientFileError

    path = tmp_path / "long.json"
    path.write_text('{"values_version": ' + "9" * 401 + "}")
    with pytest.raises(CoefficientFileError, match="an integer of 401 digits is not a coefficient"):
        coefficient_file.read(path)
