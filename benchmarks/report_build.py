"""Report build benchmark: CPU of the shared report build the report tests use, and its files' digests.

Run: ``.venv/bin/python benchmarks/report_build.py [--out DIR] [--digests FILE] [--validation]`` from the
repository root.

It builds the report as tests/pipeline/report/conftest.py's ``build`` fixture does
(`gaitdata.pipeline.report.reproduce.run_notebooks` into a temporary directory, the JSON exported to
a temporary file, ``validation=False`` unless ``--validation``) and prints, per progress line of the
run, the CPU seconds since the previous line of this process and of the processes it started and
waited for (the kernels), then the totals. CPU time, not wall time: the machine is shared.

``--digests FILE`` writes the sha256 of every file of the build directory (sorted by path, one
``<sha256>  <path>`` line each, as ``sha256sum`` prints), so that two builds can be compared with
``diff``; ``--out DIR`` keeps the build there (default: a temporary directory, removed).

``--kernel-per-notebook`` runs each notebook in a kernel of its own (`run_notebooks`'s option), so that
the shared kernel's build can be compared with it, file by file and in CPU.

Printed, never asserted.
"""

from __future__ import annotations

import argparse
import hashlib
import platform
import resource
import shutil
import sys
import tempfile
import time
from pathlib import Path

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from gaitdata.pipeline.report import reproduce  # noqa: E402


def _cpu() -> tuple[float, float]:
    """CPU seconds (user + system) of this process and of its waited-for children."""
    own = resource.getrusage(resource.RUSAGE_SELF)
    children = resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


def digests(directory: Path) -> list[str]:
    """``<sha256>  <relative path>`` of every file below ``directory``, sorted by path."""
    lines = []
    for path in sorted(p for p in directory.rglob("*") if p.is_file()):
        lines.append(f"{hashlib.sha256(path.read_bytes()).hexdigest()}  {path.relative_to(directory)}")
    return lines


def main(argv: list[str] | None = None) -> int:
    """Build the report once; print CPU per progress line and in total; optionally write the digests."""
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, help="keep the build here (a new or previous build directory)")
    parser.add_argument("--digests", type=Path, help="write the sha256 of every file of the build here")
    parser.add_argument("--validation", action="store_true", help="also run the validation (as `reproduce` does)")
    parser.add_argument("--kernel-per-notebook", action="store_true",
                        help="a kernel for each notebook (as before the shared kernel), to compare")
    args = parser.parse_args(argv)

    print(f"# {platform.machine()}, Python {platform.python_version()}, {platform.node()}")
    scratch = Path(tempfile.mkdtemp(prefix="gaitdata-report-bench-"))
    build = args.out.resolve() if args.out else scratch / "build"
    t_wall, (own0, children0) = time.perf_counter(), _cpu()
    last = [own0, children0]

    def echo(line: str) -> None:
        own, children = _cpu()
        print(f"{own - last[0]:7.2f} own {children - last[1]:7.2f} children CPU-s | {line}", flush=True)
        last[:] = [own, children]

    try:
        reproduce.run_notebooks(build_dir=build, export_to=scratch / "coefficients.json",
                                validation=args.validation, kernel_per_notebook=args.kernel_per_notebook,
                                echo=echo)
        own, children = _cpu()
        print(f"total: {own - own0:.2f} own + {children - children0:.2f} children = "
              f"{own - own0 + children - children0:.2f} CPU-s, {time.perf_counter() - t_wall:.1f} s wall")
        if args.digests:
            lines = digests(build)
            args.digests.write_text("\n".join(lines) + "\n", encoding="utf-8")
            print(f"{len(lines)} file digests -> {args.digests}")
    finally:
        shutil.rmtree(scratch, ignore_errors=True)
    return 0


if __name__ == "__main__":
    sys.exit(main())
