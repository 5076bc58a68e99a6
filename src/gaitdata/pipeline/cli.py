"""The pipeline's sub-commands: ``export``, ``verify-raw``, ``audit``, ``reproduce``.

Registered on the ``gaitdata`` command line by `gaitdata.cli` (their names and one-line help are
the runtime's table, `gaitdata.cli.commands.PIPELINE_COMMANDS`); each command imports what it needs
when it runs, or (``reproduce``, whose options name the notebooks) when its parser is built, so
that building the parser of another command stays fast.
"""

from __future__ import annotations

import json
from pathlib import Path

from ..cli.commands import PIPELINE_COMMANDS

__all__ = ["add_commands", "add_command"]


def add_commands(sub) -> None:
    """Register the four pipeline commands on the sub-parsers of ``gaitdata``."""
    for name in PIPELINE_COMMANDS:
        add_command(sub, name)


def add_command(sub, name: str) -> None:
    """Register the pipeline command ``name`` (a key of `PIPELINE_COMMANDS`) on the sub-parsers of ``gaitdata``."""
    _REGISTER[name](sub)


def _add_export(sub) -> None:
    p = sub.add_parser("export", help=PIPELINE_COMMANDS["export"],
                       description="Fit from data/raw and write the coefficient JSON and, beside it, its "
                                   "JSON Schema (gaitdata-coefficients.schema.json): both or neither; then the "
                                   "scenario presets' data (gaitdata-scenarios.json) beside them.")
    p.add_argument("--out", type=Path, metavar="PATH", help="default: data/fitted/gaitdata-coefficients.json")
    p.set_defaults(func=_export)


def _add_verify_raw(sub) -> None:
    p = sub.add_parser("verify-raw", help=PIPELINE_COMMANDS["verify-raw"])
    p.set_defaults(func=_verify_raw)


def _add_audit(sub) -> None:
    p = sub.add_parser("audit", help=PIPELINE_COMMANDS["audit"])
    p.add_argument("--json", action="store_true", help="print the findings and tables as JSON")
    p.add_argument("--findings-only", action="store_true", help="with --json: leave the tables out")
    p.add_argument("--no-recovery", action="store_true", help="skip the recovery of the reads of [18] (faster)")
    p.set_defaults(func=_audit)


def _add_reproduce(sub) -> None:
    from .report.reproduce import DEFAULT_CELL_TIMEOUT_S, NOTEBOOKS

    p = sub.add_parser(
        "reproduce", help=PIPELINE_COMMANDS["reproduce"],
        description="Execute the notebooks in their fixed order (" + ", ".join(NOTEBOOKS) + "), write "
        "executed copies, figures, tables and an HTML report under build/, then re-export the "
        "coefficient JSON. An interrupted or failed run leaves the previous build intact.",
    )
    p.add_argument("--only", nargs="+", metavar="NAME",
                   help="run only these notebooks (still in the fixed order); the rest of the previous build is kept")
    p.add_argument("--build-dir", type=Path, metavar="PATH", help="default: build/ in the repository")
    p.add_argument("--timeout", type=float, default=DEFAULT_CELL_TIMEOUT_S, metavar="S",
                   help=f"time limit per cell in seconds (default {DEFAULT_CELL_TIMEOUT_S})")
    p.add_argument("--no-export", action="store_true", help="do not re-export the coefficient JSON")
    p.add_argument("--no-validation", action="store_true",
                   help="leave out the subject-by-subject validation; the report then says it was left out")
    p.set_defaults(func=_reproduce)


_REGISTER = {"export": _add_export, "verify-raw": _add_verify_raw, "audit": _add_audit, "reproduce": _add_reproduce}


def _export(args) -> int:
    from .. import document
    from .export import export
    from .presets import SCENARIOS_FILENAME

    path = export(args.out)  # the three files, all or none
    doc = document.read(path)
    schema = path.parent / document.SCHEMA_FILENAME
    presets = path.parent / SCENARIOS_FILENAME
    print(f"wrote {path} and {schema.name} beside it (values {doc['values_version']}, "
          f"content sha256 {doc['content_sha256'][:12]}), and the scenario presets' data {presets.name}")
    return 0


def _verify_raw(args) -> int:
    from . import integrity

    manifest = integrity.verify_all()
    extra = integrity.unlisted_files()
    print(f"{len(manifest)} raw files match data/raw/MANIFEST.sha256")
    if extra:
        print("not in the manifest: " + ", ".join(extra))
        return 1
    return 0


def _audit(args) -> int:
    from .audit.findings import audit_json, run_audit, summary_text

    include = not args.no_recovery
    if args.json:
        print(json.dumps(audit_json(include_recovery=include, tables=not args.findings_only),
                         indent=2, sort_keys=True, ensure_ascii=False))
    else:
        print(summary_text(run_audit(include_recovery=include)), end="")
    return 0


def _reproduce(args) -> int:
    from .report.reproduce import run_notebooks

    run_notebooks(args.only or None, build_dir=args.build_dir, timeout=args.timeout, export=not args.no_export,
                  validation=not args.no_validation)
    return 0
