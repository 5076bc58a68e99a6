"""The coefficient JSON: canonical form, hashes, reading and the structural check (runtime side).

Layout of the document (``schema_version`` 1.x)::

    format            "gaitdata-coefficients"
    schema_version    semantic version of this layout
    values_version    version of the numbers (bumped when a fit or an input changes)
    written_by        {"package": "gaitdata", "version": ...}
    inputs            [{"path": <below data/raw>, "sha256": ...}, ...]
    content_sha256    sha256 of the canonical document without this field (`content_hash`)
    default_model     "refit"
    models            {"yi2013": <model set>, "refit": <model set>}
    trajectory_templates  measured curve shapes for the trajectory planner

A model set has ``populations -> {adult, child} -> {walk, run}``, each gait block with its
``speed_domain_mps``, ``reference_leg_length_m`` and ``parameters``. A parameter is a polynomial
in ``variable`` (``speed_mps`` or ``dimensionless_speed``) with ``coefficients`` in ascending
power, its ``unit``, how it ``scaling``-s with leg length, a ``definition``, fit ``statistics``
where it was fitted here, ``sources``, and the published coefficients beside it where they exist.

Writing is the pipeline's (`gaitdata.pipeline.export`, which also holds the JSON Schema); this
module reads and checks without jsonschema, so that loading the packaged file stays fast: the
structure, the types the runtime relies on, finite numbers and the content hash. The full JSON
Schema check is `gaitdata validate` (when the ``pipeline`` extra is installed) and the tests. The
packaged file of this release, recognised by the digest of its bytes (`PACKAGED_FILE_BLAKE2B`), is
only parsed: the tests run every check on those bytes.
"""

from __future__ import annotations

import json
import math
import os
import re
import stat
from typing import TYPE_CHECKING

import numpy as np

from ._version import __version__
from .errors import CoefficientFileError

try:  # the C module behind hashlib.blake2b: hashlib itself loads OpenSSL, milliseconds of start-up
    from _blake2 import blake2b as _blake2b
except ImportError:  # pragma: no cover - a Python without CPython's _blake2
    from hashlib import blake2b as _blake2b

if TYPE_CHECKING:  # pathlib (and the urllib.parse it imports) is not needed to read the packaged file
    from pathlib import Path

__all__ = [
    "FORMAT_ID", "SCHEMA_VERSION", "VALUES_VERSION", "VALUES_HISTORY", "COEFFICIENTS_FILENAME",
    "SCHEMA_FILENAME", "MAX_FILE_BYTES", "canonical_numbers", "canonical_bytes", "content_hash",
    "values_hash", "default_path", "read", "validate", "TEMPLATES_KEY", "TEMPLATES_FORMAT", "TEMPLATES_VERSION",
    "SEGMENT_POINTS", "MAX_DEPTH", "unreleased_values_note", "PACKAGED_FILE_BLAKE2B", "file_digest",
]

FORMAT_ID = "gaitdata-coefficients"
#: 1.1.0: the content hash is taken over the compact canonical form (`_hash_bytes`); 1.0.0 files
#: (hash over the indented form) are still read.
SCHEMA_VERSION = "1.1.0"
#: Version of the numbers. Bump when an input, a fit or a model choice changes the values, and
#: record the new `values_hash` in `VALUES_HISTORY` (a test fails until both are done).
VALUES_VERSION = "0.3.0"
#: values_version -> `values_hash` of the document released with it.
VALUES_HISTORY = {
    "0.1.0": "85783a23ccbb3c42994fc48573c91462c2cb481314038da44ad90db24bafc3c7",
    "0.2.0": "80dba0122824db566f80ba6bb445e40beb2c3f25559362b8f83fab98282ea980",
    # issue 17: periodic extrema windows, one leg-length landmark (trochanteric height), the pooling
    # test, person intervals for the children's timing and the adults' steps
    "0.3.0": "6f017d7c893ad55388b2e42f17799a3b717a69a5c9103a020bf5b2298218ebe1",
}
#: blake2b-256 (``b2sum -l 256``) of the coefficient file of release `VALUES_VERSION` byte for byte, as
#: `gaitdata export` writes it to data/fitted (the wheel ships that file as ``gaitdata/_fitted``). The
#: tests read that file with every check (tests/runtime/test_document.py), so `read` only parses a
#: file with these bytes. An export that changes the file's bytes (another package version in
#: ``written_by``, a changed input, new values) needs the new digest here: a test fails until it is
#: recorded, and the file meanwhile loads through the checks, slower but the same.
PACKAGED_FILE_BLAKE2B = "5bf2dd8ee353bc3a0e03ff9c175af7d8a54f0f98fb00e5345596e344b4ccd365"
COEFFICIENTS_FILENAME = "gaitdata-coefficients.json"
SCHEMA_FILENAME = "gaitdata-coefficients.schema.json"
#: Largest coefficient file read (the real one is about 0.3 MB).
MAX_FILE_BYTES = 8 * 1024 * 1024
#: Significant digits of every float in the canonical form: few enough that the last digit does
#: not depend on the BLAS or CPU a fit ran on, more than any fit's precision.
SIGNIFICANT_DIGITS = 10

#: Deepest nesting of arrays and objects read (the real file nests 12 deep).
MAX_DEPTH = 32
#: The trajectory templates' block: key, format, version, points per normalised segment shape.
TEMPLATES_KEY = "trajectory_templates"
TEMPLATES_FORMAT = "gaitdata-trajectory-templates"
TEMPLATES_VERSION = "1.0.0"
SEGMENT_POINTS = 51
#: Model sets whose every parameter must make physical sense over its domain at load. The
#: published set is checked only for structure: its equations as printed leave physical sense
#: inside the paper's speed ranges (the audit shows where), which is what it is kept to show.
PHYSICALLY_CHECKED_SETS = ("refit",)


def canonical_numbers(obj):
    """The document with every float rounded to `SIGNIFICANT_DIGITS` (numpy scalars made Python numbers)."""
    if isinstance(obj, float):
        if not math.isfinite(obj):
            raise CoefficientFileError(f"a coefficient document cannot hold the number {obj!r}")
        return float(f"{obj:.{SIGNIFICANT_DIGITS}g}")
    if isinstance(obj, dict):
        return {str(k): canonical_numbers(v) for k, v in obj.items()}
    if isinstance(obj, (list, tuple)):
        return [canonical_numbers(v) for v in obj]
    if hasattr(obj, "item") and callable(obj.item):  # numpy scalar
        return canonical_numbers(obj.item())
    return obj


def canonical_bytes(document: dict) -> bytes:
    """The file's bytes: sorted keys, 2-space indent, UTF-8, final newline (numbers as given)."""
    text = json.dumps(document, sort_keys=True, indent=2, ensure_ascii=False, allow_nan=False)
    return (text + "\n").encode("utf-8")


def _hash_bytes(document: dict, schema_version: str = SCHEMA_VERSION) -> bytes:
    """Bytes the hashes are taken over: compact canonical JSON (the indented form for schema 1.0.0)."""
    if schema_version == "1.0.0":
        return canonical_bytes(document)
    return _compact(document)


def _compact(value) -> bytes:
    return json.dumps(value, sort_keys=True, separators=(",", ":"), ensure_ascii=False, allow_nan=False).encode("utf-8")


#: The top-level fields `values_hash` covers.
_VALUE_KEYS = ("models", "trajectory_templates")


def _hashes(document: dict) -> tuple[str, str]:
    """(`content_hash`, `values_hash`) of a document, its values serialised once for both."""
    version = str(document.get("schema_version", SCHEMA_VERSION))
    if version == "1.0.0":
        return content_hash(document), values_hash(document)
    return _member_hashes(_compact_members(document))


def _compact_members(document: dict) -> dict[str, bytes]:
    """Top-level key -> ``"key":value`` in compact canonical JSON (all but ``content_sha256``)."""
    return {key: _compact(key) + b":" + _compact(value) for key, value in document.items() if key != "content_sha256"}


def _member_hashes(parts: dict[str, bytes]) -> tuple[str, str]:
    """(`content_hash`, `values_hash`) from `_compact_members`.

    The compact canonical form of an object is ``{"key":value,...}`` in sorted key order, so both
    hash inputs are put together from the compact form of each top-level field: the same bytes
    as `_hash_bytes` of each body.
    """
    content = b"{" + b",".join(parts[key] for key in sorted(parts)) + b"}"
    values = b"{" + b",".join(parts.get(key, _compact(key) + b":null") for key in _VALUE_KEYS) + b"}"
    return _sha256(content), _sha256(values)


def _sha256(data: bytes) -> str:
    """Hex sha256 of ``data`` (hashlib imported here: the packaged file is read without it, see `file_digest`)."""
    import hashlib

    return hashlib.sha256(data).hexdigest()


def file_digest(raw: bytes) -> str:
    """blake2b-256 of a file's bytes, hex (`PACKAGED_FILE_BLAKE2B`; what ``b2sum -l 256`` prints)."""
    return _blake2b(raw, digest_size=32).hexdigest()


def values_hash(document: dict) -> str:
    """sha256 of the values alone (``models`` and ``trajectory_templates``).

    Unlike `content_hash` it ignores the package version and the inputs, so it changes exactly
    when the values a user gets change.
    """
    body = {key: document.get(key) for key in _VALUE_KEYS}
    return _sha256(_hash_bytes(body, str(document.get("schema_version", SCHEMA_VERSION))))


def content_hash(document: dict) -> str:
    """sha256 over the canonical document without its ``content_sha256`` field."""
    body = {k: v for k, v in document.items() if k != "content_sha256"}
    return _sha256(_hash_bytes(body, str(document.get("schema_version", SCHEMA_VERSION))))


def default_path() -> Path:
    """The coefficient JSON shipped in the wheel (``gaitdata/_fitted``), else the checkout's ``data/fitted``."""
    from pathlib import Path

    return Path(_default_location())


def _default_location() -> str:
    """`default_path` as text (os.path: no pathlib at start-up)."""
    # The package's own directory (what importlib.resources gives for an installed package, without
    # importing it: zipfile, tempfile and shutil come with it).
    here = os.path.dirname(os.path.realpath(__file__))
    packaged = os.path.join(here, "_fitted", COEFFICIENTS_FILENAME)
    if os.path.isfile(packaged):
        return packaged
    return os.path.join(os.path.dirname(os.path.dirname(here)), "data", "fitted", COEFFICIENTS_FILENAME)


def _refuse_constant(name: str):
    raise CoefficientFileError(f"the number {name} is not allowed; coefficients must be finite")


#: Longest integer read (digits): a float holds at most 309 digits before the point.
_MAX_INTEGER_DIGITS = 400


def _checked_integer(text: str) -> int:
    """A JSON integer that a float can hold; a longer or larger one is refused (not an OverflowError later)."""
    digits = len(text.lstrip("-"))
    if digits > _MAX_INTEGER_DIGITS:
        raise CoefficientFileError(f"an integer of {digits} digits is not a coefficient; numbers must be finite "
                                   "floats (at most about 1.8e308)")
    value = int(text)
    try:
        float(value)
    except OverflowError:
        raise CoefficientFileError(f"the integer {text[:12]}... ({digits} digits) is too large for a float; numbers "
                                   "must be finite floats (at most about 1.8e308)") from None
    return value


def read(path: Path | str | None = None, *, allow_unreleased_values: bool = False) -> dict:
    """Read a coefficient file and check it (`validate`).

    Parameters
    ----------
    path : str or Path, optional
        Default: `default_path`.
    allow_unreleased_values : bool
        Accept values that are not those of a release this gaitdata knows (see `validate`).

    Returns
    -------
    dict
        The document.

    Raises
    ------
    CoefficientFileError
        Missing, a directory, empty, too large, not UTF-8, not JSON, non-finite numbers, too deeply
        nested, or failing `validate`; the message names the file and the problem.

    Notes
    -----
    The file of this release byte for byte (`PACKAGED_FILE_BLAKE2B`, read with every check by the
    tests) is only parsed. A file holding the values of this release (`values_hash` =
    ``VALUES_HISTORY[VALUES_VERSION]``, checked in full by the tests) skips the structural and
    physical checks of those values, the slow part of loading; everything else is checked as for
    any file (`_is_current_release`). Any other file, or any problem, goes through every check in
    order, with the same messages.
    """
    if path is None:
        path = _default_location()
    else:
        from pathlib import Path

        path = Path(path)
    raw = _file_bytes(path)
    if file_digest(raw) == PACKAGED_FILE_BLAKE2B:
        return json.loads(raw.decode("utf-8"))
    try:
        document = _parse(raw)
    except (UnicodeDecodeError, json.JSONDecodeError, RecursionError, CoefficientFileError):
        document = None  # refused below, by the checks in their order and with their messages
    if document is not None and _is_current_release(document, path):
        return document
    _check_depth(raw, path)
    if document is None:
        document = _parse_or_refuse(raw, path)
    validate(document, path=path, allow_unreleased_values=allow_unreleased_values)
    return document


def _file_bytes(path) -> bytes:
    """The file's bytes; a directory, a missing, unreadable, empty or too large file is refused."""
    try:
        status = os.stat(path)
        if stat.S_ISDIR(status.st_mode):
            raise CoefficientFileError(f"coefficient file {path} is a directory; give the path of the JSON file")
        if status.st_size > MAX_FILE_BYTES:
            raise CoefficientFileError(
                f"coefficient file {path} is {status.st_size} bytes; at most {MAX_FILE_BYTES} are read "
                "(a gaitdata coefficient file is about 0.3 MB)"
            )
        with open(path, "rb") as handle:
            raw = handle.read(MAX_FILE_BYTES + 1)
    except FileNotFoundError:
        raise CoefficientFileError(f"coefficient file not found: {path}") from None
    except OSError as exc:
        raise CoefficientFileError(f"coefficient file {path} cannot be read: {exc.strerror or exc}") from None
    if len(raw) > MAX_FILE_BYTES:
        raise CoefficientFileError(f"coefficient file {path} is larger than {MAX_FILE_BYTES} bytes")
    if not raw.strip():
        raise CoefficientFileError(f"coefficient file {path} is empty")
    return raw


def _parse(raw: bytes):
    """The parsed JSON of UTF-8 bytes; NaN, Infinity and integers a float cannot hold are refused."""
    return json.loads(raw.decode("utf-8"), parse_constant=_refuse_constant, parse_int=_checked_integer)


def _check_depth(raw: bytes, path) -> None:
    depth = _nesting_depth(raw)
    if depth > MAX_DEPTH:
        raise CoefficientFileError(
            f"coefficient file {path} nests {depth} levels deep; a coefficient file nests at most {MAX_DEPTH}"
        )


def _parse_or_refuse(raw: bytes, path):
    """`_parse`, its failures as one-line `CoefficientFileError` naming the file and the position."""
    try:
        return _parse(raw)
    except UnicodeDecodeError as exc:
        raise CoefficientFileError(
            f"coefficient file {path} is not UTF-8 text: {exc.reason} at byte {exc.start}") from None
    except json.JSONDecodeError as exc:
        raise CoefficientFileError(
            f"coefficient file {path} is not valid JSON (truncated or corrupt?): {exc.msg} at "
            f"line {exc.lineno}, column {exc.colno}"
        ) from None
    except RecursionError:
        raise CoefficientFileError(f"coefficient file {path} is nested too deeply to be a coefficient file") from None
    except CoefficientFileError as exc:
        raise CoefficientFileError(f"coefficient file {path}: {exc}") from None


def _is_current_release(document, path) -> bool:
    """Whether `read` would accept ``document`` with no further check: it holds the values of this release.

    The values (``models`` and ``trajectory_templates``) of release `VALUES_VERSION` pass every
    structural and physical check of this gaitdata and nest at most `MAX_DEPTH` deep (the tests
    check the committed file, whose values they are). A document whose `values_hash` is that
    release's therefore needs only the rest checked: its header and top-level fields, the depth of
    the fields beside the values, its content hash and the release it names. Anything else
    (another release, unreleased values, any failure) returns False, and `read` runs every check
    in its usual order, so each refusal keeps its message.
    """
    release = VALUES_HISTORY[VALUES_VERSION]
    if not isinstance(document, dict) or str(document.get("schema_version")) == "1.0.0" \
            or VALUES_HISTORY.get(str(document.get("values_version"))) != release:
        return False
    try:
        parts = _compact_members(document)
    except (RecursionError, TypeError, ValueError, OverflowError):
        return False
    content, values = _member_hashes(parts)
    if values != release or document.get("content_sha256") != content:
        return False
    if 1 + max((_nesting_depth(part) for key, part in parts.items() if key not in _VALUE_KEYS), default=0) \
            > MAX_DEPTH:
        return False
    try:
        _check_header(document, path)
    except CoefficientFileError:
        return False
    return True


#: A JSON string (unrolled loop: fast on long strings).
_STRINGS = re.compile(rb'"[^"\\]*(?:\\.[^"\\]*)*"')


#: Every byte but the brackets, deleted before the depth is counted.
_NOT_BRACKETS = bytes(b for b in range(256) if b not in b"[]{}")


def _nesting_depth(raw: bytes) -> int:
    """Deepest nesting of ``[`` and ``{`` outside strings (without parsing, so that parsing cannot recurse)."""
    brackets = np.frombuffer(_STRINGS.sub(b'""', raw).translate(None, _NOT_BRACKETS), dtype=np.uint8)
    step = (brackets == ord("[")).astype(np.int8) + (brackets == ord("{")) - (brackets == ord("]")) \
        - (brackets == ord("}"))
    return int(np.cumsum(step, dtype=np.int32).max(initial=0))


def unreleased_values_note(document: dict) -> str | None:
    """Why a document's values are not those of a known release, or None if they are.

    A file names the release of its numbers (``values_version``); `VALUES_HISTORY` records the
    `values_hash` of every release this gaitdata knows. Recomputing ``content_sha256`` after an edit
    is easy, so the hash alone does not show that values are as released; this check does.
    """
    return _values_note(document, None)


def _values_note(document: dict, actual: str | None) -> str | None:
    """`unreleased_values_note`, with the document's `values_hash` when it is known already."""
    version = document.get("values_version")
    recorded = VALUES_HISTORY.get(str(version))
    if recorded is None:
        return (f"values_version {version!r} is not a release this gaitdata {__version__} knows "
                f"(known: {', '.join(VALUES_HISTORY)})")
    actual = values_hash(document) if actual is None else actual
    if actual != recorded:
        return (f"its values differ from release {version} (values hash {actual[:12]}, release "
                f"{recorded[:12]}): edited or refitted without a new values_version")
    return None


def validate(document, *, path: Path | str = "<document>", allow_unreleased_values: bool = False) -> None:
    """Check a parsed document: format, schema version, structure, physical sense, hash and released values.

    Parameters
    ----------
    document : object
        Parsed JSON.
    path : str or Path
        For messages.
    allow_unreleased_values : bool
        Accept values that are not those of the release the file names (`unreleased_values_note`);
        whoever allows it must show that note with every output.

    Raises
    ------
    CoefficientFileError
        The first problem found, naming where in the document it is.
    """
    from ._structure import check_models, check_templates  # not needed to read the packaged file

    _check_header(document, path)
    check_models(path, document.get("models"), physical_sets=PHYSICALLY_CHECKED_SETS)
    if TEMPLATES_KEY in document:
        check_templates(path, document[TEMPLATES_KEY], segment_points=SEGMENT_POINTS, format_id=TEMPLATES_FORMAT,
                        major_version=TEMPLATES_VERSION.split(".")[0])
    try:
        expected, values = _hashes(document)
    except (RecursionError, TypeError, ValueError, OverflowError):
        raise CoefficientFileError(
            f"{path}: the document cannot be hashed (nested too deeply or not JSON data)") from None
    if document["content_sha256"] != expected:
        raise CoefficientFileError(
            f"{path}: content hash mismatch (file says {document['content_sha256']}, content hashes to "
            f"{expected}): the file was edited after export. Re-run `gaitdata export` rather than editing "
            "coefficients by hand."
        )
    note = _values_note(document, values)
    if note is not None and not allow_unreleased_values:
        raise CoefficientFileError(
            f"{path}: {note}. Use a released file, or load it with allow_unreleased_values=True "
            "(--allow-unreleased-values), and every output says so"
        )


def _check_header(document, path) -> None:
    """The document is an object of this format and schema major version, with well-typed top-level fields."""
    from ._structure import check_top_level  # not needed to read the packaged file

    if not isinstance(document, dict):
        raise CoefficientFileError(f"{path}: expected a JSON object, got {type(document).__name__}")
    if document.get("format") != FORMAT_ID:
        raise CoefficientFileError(
            f"{path}: format is {document.get('format')!r}, expected {FORMAT_ID!r}: not a gaitdata coefficient file"
        )
    version = str(document.get("schema_version", ""))
    if version.split(".")[0] != SCHEMA_VERSION.split(".")[0]:
        raise CoefficientFileError(
            f"{path}: schema_version {version!r} is not supported; this gaitdata {__version__} reads "
            f"schema {SCHEMA_VERSION.split('.')[0]}.x"
        )
    check_top_level(path, document)
