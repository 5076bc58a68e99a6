"""Choose the runtime tests that the wheel's run on the oldest numpy runs (tests/runtime/oldest_numpy.json).

What the oldest numpy (pyproject's floor, 1.26) can change is what the runtime's own lines do when they
call numpy: a function missing or renamed (``np.trapezoid``), other promotion, copy or shape rules. So
the run on that numpy needs every runtime line that the in-process runtime tests execute to execute
there, under a test's assertions -- not every test: most tests run the same lines with other values.

This script measures, per test, the lines of the runtime package (``gaitdata`` without
``gaitdata.pipeline``) that each in-process runtime test executes (coverage.py's per-test contexts;
the same tests as the wheel's run: tests/runtime and tests/test_layers.py, without the
``spawns_process`` tests and `LEFT_OUT`), and chooses with a greedy weighted set cover (most new
lines per second first, then every chosen test that the
others make redundant dropped again) the cheapest set of runtime tests whose lines together are all
of them (tests/test_layers.py, a static walk, runs there whole). It writes the chosen tests and, per
module, the text of each executable line that no in-process runtime test executes (by text, so that
the check survives edits elsewhere in the file). It keeps the file's ``lines_only_outside_the_wheel``:
lines that run in the checkout only, where pandas, jsonschema and the pipeline are installed
(``to_frame``, ``validate``'s schema check, the pipeline's commands, the checkout's data/fitted path),
which the outer run executes on the lock's numpy.

tests/runtime/test_wheel.py runs the chosen tests on the oldest numpy under coverage and fails when a
runtime line is neither executed there nor listed here: new runtime code without a chosen test, or a
stale choice. Then run this script again (about 10 minutes on a quiet 2-core machine) and commit
tests/runtime/oldest_numpy.json::

    .venv/bin/python scripts/oldest_numpy_selection.py            # measure and choose
    .venv/bin/python scripts/oldest_numpy_selection.py --data DIR # choose from a measurement in DIR
"""

from __future__ import annotations

import argparse
import collections
import json
import subprocess
import sys
import tempfile
import xml.etree.ElementTree as ET
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "tests" / "runtime" / "oldest_numpy.json"
#: The tests the wheel's run on the oldest numpy chooses from (as tests/runtime/test_wheel.py runs them).
SCOPE = ("tests/runtime", "tests/test_layers.py")
#: Files of SCOPE the wheel's run never runs (tests/runtime/test_wheel.py reads this): the wheel's own tests,
#: and MDF4 logs, which need asammdf and so pandas (the full suite runs that file).
LEFT_OUT = ("tests/runtime/test_wheel.py", "tests/runtime/runcheck/test_mdf4.py")
COVERAGE_RC = """[run]
branch = False
source_pkgs = gaitdata
omit = */gaitdata/pipeline/*
data_file = {data}
"""


def runtime_module(path: str) -> str | None:
    """``gaitdata/x/y.py`` of a measured file (checkout or installed); None outside the runtime."""
    parts = Path(path).parts
    if "gaitdata" not in parts:
        return None
    rel = parts[len(parts) - 1 - parts[::-1].index("gaitdata"):]
    return None if len(rel) > 1 and rel[1] == "pipeline" else "/".join(rel)


def measure(directory: Path) -> None:
    """Run the in-process runtime tests under coverage with per-test contexts into ``directory``."""
    rc = directory / "coveragerc"
    rc.write_text(COVERAGE_RC.format(data=directory / "runtime.coverage"), encoding="utf-8")
    deselect = [a for name in LEFT_OUT for a in ("--deselect", name)]
    command = [sys.executable, "-m", "pytest", *SCOPE, "-m", "not spawns_process", *deselect, "-q",
               "-p", "no:cacheprovider", "--cov", f"--cov-config={rc}", "--cov-context=test", "--cov-report=",
               f"--junitxml={directory / 'runtime.xml'}"]
    subprocess.run(command, cwd=REPO, check=True)


def test_costs(junit: Path) -> dict[str, float]:
    """Seconds per test (setup, call and teardown) of the measured run, by node id."""
    costs = {}
    for case in ET.parse(junit).iter("testcase"):
        module = case.get("classname", "").split(".")
        # classname tests.runtime.test_x[.Class] -> tests/runtime/test_x.py[::Class]
        for cut in range(len(module), 0, -1):
            path = REPO.joinpath(*module[:cut]).with_suffix(".py")
            if path.is_file():
                nodeid = "::".join(["/".join(module[:cut]) + ".py", *module[cut:], case.get("name")])
                costs[nodeid] = float(case.get("time", 0.0))
                break
    return costs


def lines_per_test(data_file: Path) -> tuple[dict[str, set], dict[str, set]]:
    """(test -> {(module, line)}, module -> {executed lines}) from a measurement with per-test contexts."""
    import coverage

    data = coverage.CoverageData(basename=str(data_file))
    data.read()
    per_test: dict[str, set] = collections.defaultdict(set)
    executed: dict[str, set] = collections.defaultdict(set)
    for path in data.measured_files():
        module = runtime_module(path)
        if module is None:
            continue
        for line, contexts in data.contexts_by_lineno(path).items():
            executed[module].add(line)
            for context in contexts:
                if context:  # "" is what ran outside any test (collection, imports)
                    per_test[context.rsplit("|", 1)[0]].add((module, line))
    return per_test, executed


def choose(per_test: dict[str, set], costs: dict[str, float], wanted: set) -> list[str]:
    """The cheapest tests (greedy weighted set cover) whose lines together are ``wanted``."""
    left, chosen = set(wanted), []
    candidates = {t: lines & wanted for t, lines in per_test.items() if lines & wanted}
    while left:
        best = max(candidates, key=lambda t: (len(candidates[t] & left) / (costs.get(t, 1.0) + 0.05), t))
        gained = candidates[best] & left
        if not gained:
            break
        chosen.append(best)
        left -= gained
    # drop again what the others cover (the most expensive first)
    for test in sorted(chosen, key=lambda t: -costs.get(t, 1.0)):
        others = set().union(*(candidates[t] for t in chosen if t != test))
        if candidates[test] <= others:
            chosen.remove(test)
    return sorted(chosen)


def never_executed(executed: dict[str, set], source_root: Path) -> dict[str, list[str]]:
    """Per runtime module, the text of each executable line that no measured test executed (sorted)."""
    import coverage

    cov = coverage.Coverage(config_file=False)
    out = {}
    for path in sorted(source_root.rglob("*.py")):
        module = runtime_module(str(path))
        if module is None:
            continue
        lines = path.read_text(encoding="utf-8").splitlines()
        _, statements, _, _, _ = cov.analysis2(str(path))
        missing = [lines[n - 1].strip() for n in statements if n not in executed.get(module, set())]
        if missing:
            out[module] = sorted(missing)
    return out


def _previous() -> dict:
    """The committed file (empty when there is none)."""
    return json.loads(OUT.read_text(encoding="utf-8")) if OUT.is_file() else {}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, help="a directory holding runtime.coverage and runtime.xml already")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        directory = args.data or Path(scratch)
        if args.data is None:
            measure(directory)
        per_test, executed = lines_per_test(directory / "runtime.coverage")
        costs = test_costs(directory / "runtime.xml")
    # the layer test runs whole there (a static walk of the package); the choice is among the runtime tests
    per_test = {t: lines for t, lines in per_test.items() if t.startswith("tests/runtime/")}
    wanted = set().union(*per_test.values())
    chosen = choose(per_test, costs, wanted)
    import numpy

    document = {
        "about": "The runtime tests that the wheel's run on the oldest numpy runs (scripts/oldest_numpy_selection.py "
                 "chose them: together they execute every runtime line that the in-process runtime tests execute), "
                 "and per module the executable lines that no in-process runtime test executes.",
        "measured": {"tests": len(costs), "numpy": numpy.__version__,
                     "seconds_all": round(sum(costs.values()), 1),
                     "seconds_chosen": round(sum(costs.get(t, 0.0) for t in chosen), 1),
                     "lines_executed": len(wanted)},
        "tests": chosen,
        "lines_no_test_executes": never_executed(executed, REPO / "src" / "gaitdata"),
        # kept from the file: what the wheel's venv cannot run (tests/runtime/test_wheel.py says when one is missing)
        "lines_only_outside_the_wheel": _previous().get("lines_only_outside_the_wheel", {}),
    }
    OUT.write_text(json.dumps(document, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    print(f"{len(chosen)} of {len(costs)} tests ({document['measured']['seconds_chosen']} of "
          f"{document['measured']['seconds_all']} s measured) execute all {len(wanted)} runtime lines -> {OUT}")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
