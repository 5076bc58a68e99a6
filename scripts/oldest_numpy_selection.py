"""Choose the runtime tests that the wheel's run on the oldest numpy runs (tests/runtime/oldest_numpy.json).

What the oldest numpy (pyproject's floor, 1.26) can change is what the runtime's own lines do when they
call numpy: a function missing or renamed (``np.trapezoid``), other promotion, copy or shape rules. So
the run on that numpy needs every runtime line that the in-process runtime tests execute to execute
there, under a test's assertions -- not every test: most tests run the same lines with other values.

This script measures, per test, the lines of the runtime package (``gaitdata`` without
``gaitdata.pipeline``) that each in-process runtime test executes (coverage.py's per-test contexts;
the same tests as the wheel's run: tests/runtime, without the
``spawns_process`` tests and `LEFT_OUT`) and what each costs in CPU seconds under coverage, as that
run pays it (scripts/oldest_numpy_costs.py: a test's own seconds, and apart, once each, the shared
fixtures it needs and its file's import). It chooses the cheapest set of runtime tests whose lines
together are all of them: an exact weighted set cover (`choose`, scipy's MILP; the greedy cover it
replaced is printed beside it). It writes the
chosen tests and, per
module, the text of each executable line that no in-process runtime test executes (by text, so that
the check survives edits elsewhere in the file). It keeps the file's ``lines_only_outside_the_wheel``:
lines that run in the checkout only, where pandas, jsonschema and the pipeline are installed
(``to_frame``, ``validate``'s schema check, the pipeline's commands, the checkout's data/fitted path),
which the outer run executes on the lock's numpy; it chooses no test for those (`outside_the_wheel`).
A module's import-time lines count as executed by every test that runs its functions (`with_imports`);
a line that a test ran only because earlier tests filled a cache is credited to the test that runs it from
any state (`RUN_ALONE_BY`, `credited_alone`).
It prints the chosen tests that add the most CPU seconds and the lines only they execute (`dearest`):
where a small test of the same lines would pay most.

tests/runtime/test_wheel.py runs the chosen tests on the oldest numpy under coverage and fails when a
runtime line is neither executed there nor listed here: new runtime code without a chosen test, or a
stale choice. Then run this script again (about 10 minutes on a quiet 2-core machine, 35 under a
load of 8; the choice itself a few seconds) and commit tests/runtime/oldest_numpy.json::

    nice .venv/bin/python scripts/oldest_numpy_selection.py             # measure and choose
    nice .venv/bin/python scripts/oldest_numpy_selection.py --keep DIR  # the same, keeping the measurement
    .venv/bin/python scripts/oldest_numpy_selection.py --data DIR       # choose again from a kept one
"""

from __future__ import annotations

import argparse
import ast
import collections
import dataclasses
import json
import os
import subprocess
import sys
import tempfile
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
OUT = REPO / "tests" / "runtime" / "oldest_numpy.json"
#: The tests the wheel's run on the oldest numpy chooses from (as tests/runtime/test_wheel.py runs them).
SCOPE = ("tests/runtime",)
#: Files of SCOPE the wheel's run never runs (tests/runtime/test_wheel.py reads this): the wheel's own tests,
#: and MDF4 logs, which need asammdf and so pandas (the full suite runs that file).
LEFT_OUT = ("tests/runtime/test_wheel.py", "tests/runtime/runcheck/test_mdf4.py")
COVERAGE_RC = """[run]
branch = False
source_pkgs = gaitdata
omit = */gaitdata/pipeline/*
data_file = {data}
"""
#: The pytest plugin (scripts/oldest_numpy_costs.py) that measures what tests cost.
COSTS_PLUGIN = "oldest_numpy_costs"


def runtime_module(path: str) -> str | None:
    """``gaitdata/x/y.py`` of a measured file (checkout or installed); None outside the runtime."""
    parts = Path(path).parts
    if "gaitdata" not in parts:
        return None
    rel = parts[len(parts) - 1 - parts[::-1].index("gaitdata"):]
    return None if len(rel) > 1 and rel[1] == "pipeline" else "/".join(rel)


def measure(directory: Path) -> None:
    """Run the in-process runtime tests under coverage with per-test contexts and their costs into ``directory``.

    Coverage (runtime.coverage) says which lines each test executes; scripts/oldest_numpy_costs.py
    (costs-*.jsonl) what each test, shared fixture and file costs in CPU seconds, measured under
    coverage as the wheel's run is.
    """
    rc = directory / "coveragerc"
    rc.write_text(COVERAGE_RC.format(data=directory / "runtime.coverage"), encoding="utf-8")
    deselect = [a for name in LEFT_OUT for a in ("--deselect", name)]
    command = [sys.executable, "-m", "pytest", *SCOPE, "-m", "not spawns_process", *deselect, "-q",
               "-p", "no:cacheprovider", "-p", COSTS_PLUGIN, "--cov", f"--cov-config={rc}", "--cov-context=test",
               "--cov-report="]
    python_path = os.pathsep.join(filter(None, [str(REPO / "scripts"), os.environ.get("PYTHONPATH")]))
    env = {**os.environ, "PYTHONPATH": python_path, "GAITDATA_SELECTION_COSTS": str(directory)}
    subprocess.run(command, cwd=REPO, check=True, env=env)


@dataclasses.dataclass(frozen=True)
class Costs:
    """CPU seconds of the measured run (scripts/oldest_numpy_costs.py wrote them).

    ``own``: per test, its setup, call and teardown without the shared fixtures set up in them;
    ``shared``: per shared fixture instance and per test file (its collection), the seconds it
    costs once; ``needs``: per test, the shared fixtures and the file it cannot run without.
    """

    own: dict[str, float]
    shared: dict[str, float]
    needs: dict[str, frozenset]

    def of(self, tests) -> float:
        """CPU seconds of running ``tests`` together: their own, and each shared thing they need once."""
        tests = list(tests)
        needed = set().union(*(self.needs.get(t, frozenset()) for t in tests))
        return sum(self.own.get(t, 0.0) for t in tests) + sum(self.shared.get(k, 0.0) for k in needed)


def read_costs(directory: Path) -> Costs:
    """`Costs` from the plugin's files in ``directory`` (one per pytest-xdist worker)."""
    own, fixtures, files, needs = {}, collections.defaultdict(list), collections.defaultdict(list), {}
    paths = sorted(directory.glob("costs-*.jsonl"))
    if not paths:
        raise SystemExit(f"oldest_numpy_selection: {directory} holds no costs-*.jsonl (a measurement of this "
                         "script's, with scripts/oldest_numpy_costs.py): measure again")
    for path in paths:
        for line in path.read_text(encoding="utf-8").splitlines():
            record = json.loads(line)
            if record["kind"] == "test":
                own[record["test"]] = record["cpu_s"]
                needs[record["test"]] = frozenset(["file|" + record["file"], *record["fixtures"]])
            elif record["kind"] == "fixture":
                fixtures[record["key"]].append(record["cpu_s"])
            else:
                files["file|" + record["key"]].append(record["cpu_s"])
    # a session fixture built once per run (`run_once`) is read from its pickle by the other workers: the
    # build is its cost; every worker imports each file it collects: their mean
    shared = {key: max(seconds) for key, seconds in fixtures.items()}
    shared.update({key: sum(seconds) / len(seconds) for key, seconds in files.items()})
    return Costs(own=own, shared=shared, needs=needs)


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


def import_time_lines(source: str) -> set[int]:
    """Line numbers of a module's source that are no function's body: what runs when the module is imported.

    The module's own statements, class bodies, ``def`` lines with their decorators and defaults.
    """
    inside = set()
    for node in ast.walk(ast.parse(source)):
        if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)):
            for statement in (node.body if isinstance(node.body, list) else [node.body]):
                inside.update(range(statement.lineno, statement.end_lineno + 1))
    return set(range(1, source.count("\n") + 2)) - inside


def imported_at_import(module: str, source: str) -> set[str]:
    """The runtime modules (``gaitdata/x/y.py``) that ``module``'s own statements import: what importing it imports."""
    package = Path(module).parent.parts     # the package its relative imports start from
    out = set()
    for node in ast.parse(source).body:          # the module's own statements (not those inside functions)
        if isinstance(node, ast.ImportFrom):
            base = list(package[:len(package) - node.level + 1]) if node.level else []
            parts = base + (node.module.split(".") if node.module else [])
            names = [parts] + [parts + [alias.name] for alias in node.names]
        elif isinstance(node, ast.Import):
            names = [alias.name.split(".") for alias in node.names]
        else:
            continue
        out.update("/".join(name) + ".py" for name in names if name and name[0] == "gaitdata")
        out.update("/".join(name) + "/__init__.py" for name in names if name and name[0] == "gaitdata")
    return out


def with_imports(per_test: dict[str, set], executed: dict[str, set], source_root: Path) -> dict[str, set]:
    """Each test's lines and, for every module whose functions it runs, the import-time lines it imports with it.

    Coverage gives a module's import-time lines to whichever test imported the module first in its
    worker (an accident of order); a test that runs any line of a module's functions has that
    module imported in its process, and with it what the module's own statements import (a module of
    constants such as the C controller's text blocks), so those lines run wherever the test runs (the
    wheel's run too).
    """
    at_import, imports = {}, {}
    for module, lines in executed.items():
        path = source_root / Path(module).relative_to("gaitdata")
        source = path.read_text(encoding="utf-8") if path.is_file() else ""
        at_import[module] = lines & import_time_lines(source) if source else set()
        imports[module] = imported_at_import(module, source) & set(executed) if source else set()

    def closure(module: str) -> set[str]:
        found, todo = set(), [module]
        while todo:
            current = todo.pop()
            if current not in found:
                found.add(current)
                todo.extend(imports.get(current, ()))
        return found

    out = {}
    for test, lines in per_test.items():
        modules = set().union(*(closure(m) for m in {m for m, line in lines if line not in at_import.get(m, ())}))
        out[test] = lines | {(module, line) for module in modules for line in at_import.get(module, ())}
    return out


#: Lines that a test may run in the measurement only because earlier tests of its worker left a process-wide state
#: (a cache filled to its bound), an accident of order the wheel's run of the chosen tests alone would not repeat:
#: credited to the named test alone, which runs them from any state (module -> line text -> test id).
RUN_ALONE_BY = {
    "gaitdata/trajectory/shape_grid.py": {
        "_grids.popitem(last=False)":
            "tests/runtime/trajectory/test_shape_grid.py::test_the_grids_are_kept_for_the_next_plan_and_bounded",
    },
}


def credited_alone(per_test: dict[str, set], source_root: Path, run_alone_by: dict | None = None) -> dict[str, set]:
    """``per_test`` with each `RUN_ALONE_BY` line taken from every test but the one named (which must exist).

    A listed text must be one executable line of its module and its test one of ``per_test``: else a
    `SystemExit` naming it (the list went stale with an edit).
    """
    run_alone_by = RUN_ALONE_BY if run_alone_by is None else run_alone_by
    out = {test: set(lines) for test, lines in per_test.items()}
    for module, texts in run_alone_by.items():
        source = (source_root / Path(module).relative_to("gaitdata")).read_text(encoding="utf-8").splitlines()
        for text, owner in texts.items():
            numbers = [n for n, line in enumerate(source, start=1) if line.strip() == text]
            if len(numbers) != 1 or owner not in out:
                raise SystemExit(f"RUN_ALONE_BY is stale: {module} line {text!r} ({len(numbers)} found), "
                                 f"test {owner} ({'found' if owner in out else 'not measured'})")
            for test, lines in out.items():
                if test != owner:
                    lines.discard((module, numbers[0]))
    return out


#: Seconds added to each test's own cost in the choice: a test that costs nothing measurable still
#: costs its report, so that of two covers otherwise equal the one of fewer tests wins.
PER_TEST_S = 0.002
#: How long the exact choice may search (seconds); it says when it stopped short of the optimum.
TIME_LIMIT_S = 300


def _distinct_rows(candidates: dict[str, set], wanted: set) -> list[frozenset]:
    """The sets of tests that execute each wanted line, once each and without the dominated ones.

    Lines executed by the same tests need one constraint; a line executed by a superset of the tests
    of another line is covered whenever that one is.
    """
    by_line = collections.defaultdict(set)
    for test, lines in candidates.items():
        for line in lines:
            by_line[line].add(test)
    rows = sorted({frozenset(by_line[line]) for line in wanted}, key=lambda r: (len(r), sorted(r)))
    kept: list[frozenset] = []
    for row in rows:  # smallest first: a row is dropped when a kept (smaller or equal) one lies within it
        if not any(small <= row for small in kept):
            kept.append(row)
    return kept


def choose(per_test: dict[str, set], costs: Costs, wanted: set) -> tuple[list[str], dict]:
    """The cheapest tests whose lines together are ``wanted``: an exact weighted set cover (scipy's MILP).

    Minimises the tests' own CPU seconds plus, once each, the shared fixtures and files they need
    (a binary variable per test and per shared thing, a test only with what it needs), subject to
    every wanted line executed by a chosen test. Returns the tests and how the search ended.
    """
    import numpy as np
    from scipy import sparse
    from scipy.optimize import Bounds, LinearConstraint, milp

    candidates = {t: lines & wanted for t, lines in sorted(per_test.items()) if lines & wanted}
    tests = sorted(candidates)
    shared = sorted(set().union(*(costs.needs.get(t, frozenset()) for t in tests)))
    column = {name: i for i, name in enumerate(tests + shared)}
    rows = _distinct_rows(candidates, wanted)
    cover = sparse.coo_array(
        (np.ones(sum(len(r) for r in rows)),
         ([i for i, row in enumerate(rows) for _ in row], [column[t] for row in rows for t in sorted(row)])),
        shape=(len(rows), len(column)))
    links = [(t, k) for t in tests for k in sorted(costs.needs.get(t, frozenset()))]
    # x_test - y_shared <= 0: a chosen test pays for what it needs
    link = sparse.coo_array(
        (np.tile([1.0, -1.0], len(links)),
         ([i for i in range(len(links)) for _ in (0, 1)], [column[n] for pair in links for n in pair])),
        shape=(len(links), len(column)))
    objective = np.array([costs.own.get(t, 1.0) + PER_TEST_S for t in tests]
                         + [costs.shared.get(k, 0.0) for k in shared])
    result = milp(objective, integrality=np.ones(len(column)), bounds=Bounds(0, 1),
                  constraints=[LinearConstraint(cover.tocsr(), lb=1), LinearConstraint(link.tocsr(), ub=0)],
                  options={"time_limit": TIME_LIMIT_S})
    if result.x is None:
        raise SystemExit(f"oldest_numpy_selection: the exact choice found no cover: {result.message}")
    chosen = sorted(t for t in tests if result.x[column[t]] > 0.5)
    left = wanted - set().union(*(candidates[t] for t in chosen))
    assert not left, f"the chosen tests miss {len(left)} lines"
    search = {"optimal": bool(result.status == 0), "message": result.message,
              "gap": float(getattr(result, "mip_gap", 0.0) or 0.0), "constraints": len(rows) + len(links)}
    return chosen, search


def choose_greedily(per_test: dict[str, set], costs: Costs, wanted: set) -> list[str]:
    """The greedy weighted set cover the exact choice replaced (most new lines per second), for comparison."""
    left, chosen, paid = set(wanted), [], set()
    candidates = {t: lines & wanted for t, lines in per_test.items() if lines & wanted}

    def price(test: str) -> float:
        return costs.own.get(test, 1.0) + PER_TEST_S + sum(costs.shared.get(k, 0.0)
                                                            for k in costs.needs.get(test, frozenset()) - paid)

    while left:
        best = max(candidates, key=lambda t: (len(candidates[t] & left) / price(t), t))
        chosen.append(best)
        paid |= costs.needs.get(best, frozenset())
        left -= candidates[best]
    for test in sorted(chosen, key=lambda t: -costs.own.get(t, 1.0)):  # drop again what the others cover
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


def outside_the_wheel(listed: dict[str, list[str]], source_root: Path) -> set:
    """The (module, line) of each line whose text ``lines_only_outside_the_wheel`` lists for its module.

    The wheel's venv cannot run them (pandas, jsonschema, the pipeline, the checkout), so no chosen test
    need execute them: choosing a test for them would pay for what the oldest numpy's run skips. Matched
    by text, as the check counts them; a text listed for lines that the wheel does run is still caught
    there (the check allows each listed text only as often as it is listed).
    """
    out = set()
    for module, texts in listed.items():
        path = source_root / Path(module).relative_to("gaitdata")
        if path.is_file():
            wanted = set(texts)
            for number, text in enumerate(path.read_text(encoding="utf-8").splitlines(), start=1):
                if text.strip() in wanted:
                    out.add((module, number))
    return out


def dearest(chosen: list[str], per_test: dict[str, set], costs: Costs, wanted: set, count: int = 12) -> list:
    """The chosen tests that add the most CPU seconds, each with the wanted lines no other chosen test executes.

    (seconds the test adds to the chosen set -- its own and the shared things only it needs --, test,
    [(module, line)]), dearest first: where a small test of the same lines would pay most.
    """
    total, by_line = costs.of(chosen), collections.defaultdict(set)
    for test in chosen:
        for line in per_test[test] & wanted:
            by_line[line].add(test)
    rows = []
    for test in chosen:
        alone = sorted(line for line in per_test[test] & wanted if by_line[line] == {test})
        rows.append((total - costs.of([t for t in chosen if t != test]), test, alone))
    return sorted(rows, key=lambda row: (-row[0], row[1]))[:count]


def _previous() -> dict:
    """The committed file (empty when there is none)."""
    return json.loads(OUT.read_text(encoding="utf-8")) if OUT.is_file() else {}


def main(argv: list[str] | None = None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("--data", type=Path, help="a directory holding runtime.coverage and costs-*.jsonl already")
    parser.add_argument("--keep", type=Path, help="measure into this directory (kept) rather than a temporary one")
    args = parser.parse_args(argv)
    with tempfile.TemporaryDirectory() as scratch:
        directory = args.data or args.keep or Path(scratch)
        if args.data is None:
            directory.mkdir(parents=True, exist_ok=True)
            measure(directory)
        per_test, executed = lines_per_test(directory / "runtime.coverage")
        costs = read_costs(directory)
    # the choice is among the runtime tests (a test outside tests/runtime/ would not be run there)
    per_test = {t: lines for t, lines in per_test.items() if t.startswith("tests/runtime/")}
    per_test = with_imports(per_test, executed, REPO / "src" / "gaitdata")
    per_test = credited_alone(per_test, REPO / "src" / "gaitdata")
    kept = _previous().get("lines_only_outside_the_wheel", {})
    wanted = set().union(*per_test.values()) - outside_the_wheel(kept, REPO / "src" / "gaitdata")
    chosen, search = choose(per_test, costs, wanted)
    greedy = choose_greedily(per_test, costs, wanted)
    import numpy

    document = {
        "about": "The runtime tests that the wheel's run on the oldest numpy runs (scripts/oldest_numpy_selection.py "
                 "chose them: together they execute every runtime line that the in-process runtime tests execute), "
                 "and per module the executable lines that no in-process runtime test executes.",
        # CPU seconds under coverage: the tests' own, each shared fixture and file once (scripts/oldest_numpy_costs.py)
        "measured": {"tests": len(costs.own), "numpy": numpy.__version__,
                     "seconds_all": round(costs.of(costs.own), 1),
                     "seconds_chosen": round(costs.of(chosen), 1),
                     "seconds_greedy_choice": round(costs.of(greedy), 1),
                     "choice_optimal": search["optimal"],
                     "lines_executed": len(wanted)},
        "tests": chosen,
        "lines_no_test_executes": never_executed(executed, REPO / "src" / "gaitdata"),
        # kept from the file: what the wheel's venv cannot run (tests/runtime/test_wheel.py says when one is missing)
        "lines_only_outside_the_wheel": kept,
    }
    OUT.write_text(json.dumps(document, indent=1, sort_keys=True) + "\n", encoding="utf-8")
    measured = document["measured"]
    print(f"{len(chosen)} of {len(costs.own)} tests ({measured['seconds_chosen']} of {measured['seconds_all']} CPU-s "
          f"measured; the greedy cover {measured['seconds_greedy_choice']} CPU-s with {len(greedy)} tests; "
          f"{search['message']}) execute all {len(wanted)} runtime lines -> {OUT}")
    print("the chosen tests that add the most CPU-s (and the lines only they execute among the chosen):")
    for seconds, test, alone in dearest(chosen, per_test, costs, wanted):
        lines = ", ".join(f"{module}:{line}" for module, line in alone[:4]) + (" ..." if len(alone) > 4 else "")
        print(f"  {seconds:6.2f} {test}  [{len(alone)} lines: {lines}]")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
