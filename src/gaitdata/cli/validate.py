"""``gaitdata validate``: check a coefficient file."""

from __future__ import annotations

from pathlib import Path

from .. import document
from ..errors import PipelineUnavailableError
from ._warnings import flush, say

__all__ = ["add_command"]


def add_command(subparsers) -> None:
    """Register ``gaitdata validate PATH``."""
    p = subparsers.add_parser(
        "validate", help="check a coefficient JSON (structure, schema, version, content hash)",
        description="Check a coefficient file: its structure and content hash, and, where the pipeline "
                    "extra (jsonschema) is installed, the full JSON Schema.",
    )
    p.add_argument("path", type=Path)
    p.add_argument("--allow-unreleased-values", action="store_true",
                   help="accept values that are not those of a known release (say so instead of refusing)")
    p.set_defaults(func=run)


def run(args) -> int:
    """Read and check the file; say what was checked."""
    doc = document.read(args.path, allow_unreleased_values=args.allow_unreleased_values)
    checked = "structure and hash"
    try:
        from ..pipeline.export import validate_with_schema
    except (ImportError, PipelineUnavailableError):  # no pipeline here: the structural check is all there is
        validate_with_schema = None
    if validate_with_schema is not None:
        validate_with_schema(doc, path=args.path, allow_unreleased_values=args.allow_unreleased_values)
        checked = "structure, JSON Schema and hash"
    note = document.unreleased_values_note(doc)
    if note:
        say(f"{args.path}: {note}")
        flush()
    print(f"{args.path}: valid {doc['format']} schema {doc['schema_version']}, values {doc['values_version']}, "
          f"content sha256 {doc['content_sha256'][:12]} ({checked} checked)")
    return 0
