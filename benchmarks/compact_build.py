"""Compact table benchmark: CPU of `build_compact_table` per step, and the digests of what `gaitdata table` writes.

Run: ``.venv/bin/python benchmarks/compact_build.py [--digests FILE] [--only NAME ...]`` from the
repository root.

For each case (the default adult and a few options: the child, the presets' 1.80 m adult and
1.154 m child, the paper's shoulder, a shoulder factor, smootherstep, a lower top speed, a looser
tolerance) it builds the compact table once and writes it with ``gaitdata table`` (in process) as
the C pair (the default), CSV and JSON, and prints the CPU seconds of each step of the build: the
Fourier fits (`_fit`), the refinement's checks (`_intervals_to_split`), the envelope and the final
error figure (`compact_error_deg`), then the build's total and the writes'. CPU time
(`time.process_time`), not wall time: the machine is shared.

``--digests FILE`` writes the sha256 of every file written and of each command's stdout and
stderr (one ``<sha256>  <case>/<name>`` line each, as ``sha256sum`` prints), so that two versions of
the code can be compared with ``diff``.

Printed, never asserted.
"""

from __future__ import annotations

import argparse
import contextlib
import hashlib
import io
import os
import platform
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

import numpy as np  # noqa: E402

from gaitdata.cli import main as cli_main  # noqa: E402
from gaitdata.cli import table as table_command  # noqa: E402

#: Case name -> the options of ``gaitdata table`` (besides ``--out``).
CASES = {
    "adult": [],
    "child": ["--population", "child"],
    "adult-180cm": ["--height-cm", "180"],
    "child-115cm": ["--population", "child", "--height-cm", "115.4"],
    "paper-shoulder": ["--shoulder", "paper"],
    "factor-0.8": ["--shoulder-factor", "0.8"],
    "smootherstep": ["--method", "smootherstep"],
    "top-3": ["--max-speed", "3"],
    "tolerance-0.1": ["--tolerance-deg", "0.1"],
}
#: The build's steps timed (names in the module that holds `build_compact_table`).
STEPS = ("_fit", "_intervals_to_split", "_envelope", "compact_error_deg")
#: Output name -> ``gaitdata table`` options that write it.
OUTPUTS = {"table.c": ["--format", "c"], "table.csv": ["--format", "csv", "--table", "compact"],
           "table.json": ["--format", "json", "--table", "compact"]}


def _timed(module, spent: dict):
    """Wrap each of `STEPS` of ``module`` so that its CPU seconds add up in ``spent``; return the originals."""
    originals = {name: getattr(module, name) for name in STEPS}
    for name, real in originals.items():
        def wrapper(*args, _real=real, _name=name, **keywords):
            begin = time.process_time()
            try:
                return _real(*args, **keywords)
            finally:
                spent[_name] = spent.get(_name, 0.0) + time.process_time() - begin
        setattr(module, name, wrapper)
    return originals


def run_case(name: str, options: list, directory: Path) -> tuple[dict, list[str]]:
    """Build one case's table once, write every output; return the CPU per step and the digest lines."""
    real_build = table_command.build_compact_table
    module = sys.modules[real_build.__module__]
    spent: dict = {}
    built: dict = {}

    def build_once(model, **keywords):
        if "table" not in built:
            begin = time.process_time()
            built["table"] = real_build(model, **keywords)
            spent["build"] = time.process_time() - begin
        return built["table"]

    originals = _timed(module, spent)
    table_command.build_compact_table = build_once
    lines = []
    (directory / name).mkdir()
    try:
        for output, extra in OUTPUTS.items():
            out, err = io.StringIO(), io.StringIO()
            begin = time.process_time()
            with contextlib.redirect_stdout(out), contextlib.redirect_stderr(err):
                status = cli_main(["table", "--out", f"{name}/{output}", *extra, *options])
            spent[f"write {output}"] = time.process_time() - begin - spent.get("build", 0.0) * (output == "table.c")
            for label, text in (("stdout", out.getvalue()), ("stderr", err.getvalue())):
                lines.append(f"{hashlib.sha256(text.encode()).hexdigest()}  {name}/{output}.{label}")
            if status:
                print(f"{name} {output}: exit {status}: {err.getvalue().strip()}")
    finally:
        table_command.build_compact_table = real_build
        for step, real in originals.items():
            setattr(module, step, real)
    for path in sorted((directory / name).iterdir()):
        lines.append(f"{hashlib.sha256(path.read_bytes()).hexdigest()}  {name}/{path.name}")
    return spent, lines


def main(argv: list[str] | None = None) -> int:
    """Build and write every case; print CPU per step; optionally write the digests."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--digests", type=Path, help="write the sha256 of every output here")
    parser.add_argument("--only", nargs="+", choices=sorted(CASES), help="only these cases")
    args = parser.parse_args(argv)
    print(f"# {platform.machine()}, Python {platform.python_version()}, numpy {np.__version__}; CPU-s "
          "(process_time)")
    columns = ("build", *STEPS, *(f"write {o}" for o in OUTPUTS))
    print(f"{'case':16s}" + "".join(f"{c.lstrip('_')[:20]:>21s}" for c in columns))
    lines, totals = [], dict.fromkeys(columns, 0.0)
    here = Path.cwd()
    with tempfile.TemporaryDirectory(prefix="gaitdata-compact-bench-") as scratch:
        os.chdir(scratch)   # relative --out paths: the recorded options are the same in every run
        for name in args.only or CASES:
            spent, digests = run_case(name, CASES[name], Path(scratch))
            lines += digests
            print(f"{name:16s}" + "".join(f"{spent.get(c, 0.0):21.2f}" for c in columns), flush=True)
            for c in columns:
                totals[c] += spent.get(c, 0.0)
        os.chdir(here)
    print(f"{'total':16s}" + "".join(f"{totals[c]:21.2f}" for c in columns))
    if args.digests:
        args.digests.write_text("\n".join(lines) + "\n", encoding="utf-8")
        print(f"{len(lines)} digests -> {args.digests}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
