"""Mutation check of the runtime: plausible single-line mutations, each run against the tests that execute its line.

Each mutation changes one operator or number on one line of a runtime module (``<`` -> ``<=``,
``+`` -> ``-``, ``*`` -> ``/``, ``min`` -> ``max``, ``and`` -> ``or``, ``True`` -> ``False``, a
number x -> x * 1.5 or 0 -> 1), the slips a person makes; error messages, docstrings and
annotations are left alone. The package is copied to a scratch directory, the mutated module is
written there, and tests run against the copy (``PYTHONPATH``); a mutation is *killed* when a test
fails (or the run times out, counted apart), else it *survives* and is printed with its line. The
kill rate is printed last, per module and in all (issue 20 item 6: target >= 95 % of plausible
single-line mutations).

Which tests: the test files of the module (`TARGETS`) are run once, unmutated, under coverage.py
with one context per test; a mutation then runs only the tests of those files that execute its
statement (``-x -q -n 0 -p no:cacheprovider``, fastest first), or all of them for a statement run
at import (module level, class bodies, defaults). Each test file is traced in a process of its own,
so that a function cached for the process (``lru_cache``) is seen in the first of that file's tests
that calls it, not only in an earlier file's. A test that cannot reach the mutated line cannot
see the mutation, so the selection loses no kill (tests that start a process are not traced: their
kills may be missed, which only lowers the rate). A mutation on a line no test executes is not run
and counts as a survivor ("not executed"), never excluded. The coverage map is cached under
build/ per test file (keyed by the sources' and that file's contents: an edited test file is traced
again alone).

Equivalent mutations (no behaviour changes) are excluded from the rate only when listed, each with
a written reason, in benchmarks/mutation_equivalent.toml; the run prints how many it excluded.

    nice -n 15 .venv/bin/python benchmarks/mutation.py --sample 160 --seed 1 --json build/mutation.json
    nice -n 15 .venv/bin/python benchmarks/mutation.py --rerun build/mutation.json   # its survivors again
    nice -n 15 .venv/bin/python benchmarks/mutation.py --module trajectory/stop.py --sample 0   # every one

Needs coverage.py (``pip install coverage``; pinned in requirements.lock, extra ``dev``).
"""

from __future__ import annotations

import argparse
import ast
import hashlib
import json
import os
import random
import re
import shutil
import subprocess
import sys
import tempfile
import time
import tomllib
from collections import defaultdict
from concurrent.futures import ThreadPoolExecutor
from dataclasses import asdict, dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "src" / "gaitdata"
EQUIVALENT = Path(__file__).with_name("mutation_equivalent.toml")
CACHE = REPO / "build" / "mutation-coverage"
_RT = "tests/runtime/"
_TR = "tests/runtime/trajectory/"
#: Runtime module (relative to src/gaitdata) -> the test files that cover it (in-process, quick ones).
TARGETS = {
    "scaling.py": [_RT + "test_scaling.py", _RT + "test_model.py", _RT + "test_derived.py"],
    "model.py": [_RT + "test_model.py"],
    "document.py": [_RT + "test_document.py", _RT + "test_model.py"],
    "results.py": [_RT + "test_model.py"],
    "extrapolation.py": [_RT + "test_model.py"],
    "trajectory/stop.py": [_TR + "test_safe_stop_at.py", _TR + "test_stop.py", _TR + "test_sizing_limits_stop.py",
                           _TR + "test_stop_held.py", _TR + "test_stop_limits.py", _TR + "test_stop_floor.py",
                           _TR + "test_stop_floor_mutants.py"],
    "trajectory/scurves.py": [_TR + "test_scurves.py", _TR + "test_profiles.py", _TR + "test_smooth_motion.py",
                              _TR + "test_stop.py",
                              _TR + "test_stop_held.py", _RT + "controller/test_stop_shape.py"],
    "trajectory/profiles.py": [_TR + "test_profiles.py", _TR + "test_smooth_motion.py"],
    "trajectory/grid.py": [_TR + "test_grid.py", _TR + "test_planner.py", _TR + "test_guards.py"],
    "trajectory/planner.py": [_TR + "test_planner.py", _TR + "test_guards.py"],
    "trajectory/resolve.py": [_TR + "test_planner.py", _TR + "test_guards.py"],
    "trajectory/corrections.py": [_TR + "test_corrections.py", _TR + "test_c2.py"],
    "trajectory/control_points.py": [_TR + "test_control_points.py"],
    "trajectory/hermite.py": [_TR + "test_hermite.py", _TR + "test_c2.py"],
    "trajectory/shapes.py": [_TR + "test_shapes.py", _TR + "test_c2.py", _TR + "test_layout.py"],
    "trajectory/cycle.py": [_TR + "test_cycle.py"],
    "trajectory/arm.py": [_TR + "test_arm.py"],
    "trajectory/transition.py": [_TR + "test_transition.py"],
    "trajectory/dynamics.py": [_TR + "test_dynamics.py"],
    "trajectory/layout.py": [_TR + "test_layout.py"],
    "trajectory/output.py": [_TR + "test_output.py"],
    "trajectory/writer.py": [_TR + "test_writer.py"],
    "trajectory/evaluate.py": [_TR + "test_evaluate.py", _TR + "test_guards.py"],
    "trajectory/sizing.py": [_TR + "test_sizing_limits_stop.py", _TR + "test_motors.py", _TR + "test_dynamics.py"],
    "trajectory/motors.py": [_TR + "test_motors.py"],
    "trajectory/limits.py": [_TR + "test_sizing_limits_stop.py"],
    "trajectory/request.py": [_TR + "test_request.py"],
    "controller/tracker.py": [_RT + "controller/test_tracker.py", _RT + "test_controller_track.py"],
    "controller/standstill.py": [_RT + "controller/test_standstill.py", _RT + "test_controller_track.py"],
    "controller/limits.py": [_RT + "controller/test_limits.py", _RT + "test_controller_track.py"],
    "controller/band.py": [_RT + "controller/test_band.py", _RT + "test_controller.py",
                           _RT + "test_controller_feedforward.py"],
    "trajectory/band_slew.py": [_RT + "controller/test_band.py", _TR + "test_band_slew.py", _RT + "test_controller.py",
                                _RT + "test_controller_feedforward.py", _TR + "test_band_slew_mutants.py"],
    "trajectory/swing_rule.py": [_TR + "test_safe_stop_at.py", _TR + "test_stop.py", _TR + "test_stop_held.py",
                                 _TR + "test_stop_floor.py", _TR + "test_stop_floor_mutants.py"],
    "trajectory/shape_grid.py": [_TR + "test_shape_grid.py", _TR + "test_shape_grid_mutants.py"],
    "controller/kept.py": [_RT + "controller/test_kept.py", _RT + "controller/test_table_angles.py",
                           _RT + "controller/test_compact_small.py"],
    "controller/phase_cubics.py": [_RT + "controller/test_phase_cubics.py", _RT + "controller/test_table_angles.py",
                                   _RT + "exports/test_table.py",
                                   _RT + "controller/test_compact_small.py"],
    "controller/loop.py": [_RT + "controller/test_loop.py", _RT + "test_controller.py",
                           _RT + "test_controller_feedforward.py",
                           _RT + "controller/test_stop_shape.py", _RT + "controller/test_loop_options.py",
                           _RT + "controller/test_limits.py", _RT + "controller/test_motion_rates.py",
                           _RT + "test_controller_resume.py", _RT + "test_controller_request.py",
                           _RT + "test_controller_drive.py", _RT + "controller/test_loop_range.py"],
    "exports/table.py": [_RT + "exports/test_table.py", _RT + "exports/test_c_table.py",
                         _RT + "controller/test_table_angles.py"],
    "exports/c_controller.py": [_RT + "exports/test_c_controller.py"],
}
#: Operator swaps: an operator -> the one a slip gives.
SWAPS = {
    ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq, ast.NotEq: ast.Eq,
    ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult, ast.And: ast.Or, ast.Or: ast.And,
}


@dataclass(frozen=True)
class Mutation:
    """One change: in ``module``, the ``index``-th candidate node (line ``line``, column ``col``), ``what``.

    ``source`` is the stripped text of the line (what `EQUIVALENT` matches, so that a listed
    mutation survives edits elsewhere in the module); ``first``-``last`` the lines of its statement
    up to it (from a decorator's line for a decorated definition);
    ``at_import`` whether the statement runs when the module is imported.
    """

    module: str
    index: int
    line: int
    col: int
    what: str
    source: str
    first: int
    last: int
    at_import: bool

    @property
    def key(self) -> str:
        return f"{self.module}:{self.line}:{self.col} {self.what}"

    @property
    def identity(self) -> tuple:
        """What names the mutation when lines move (an edit above it): module, line text, column, change."""
        return self.module, self.source, self.col, self.what


# -- the mutations ------------------------------------------------------------------------------------------
def _messages(tree: ast.AST) -> set[int]:
    """Ids of the nodes inside raise statements, f-strings, asserts and annotations (left alone)."""
    skip = set()
    for node in ast.walk(tree):
        inside = []
        if isinstance(node, (ast.Raise, ast.JoinedStr, ast.Assert)):
            inside = [node]
        elif isinstance(node, (ast.arg, ast.AnnAssign)) and getattr(node, "annotation", None) is not None:
            inside = [node.annotation]
        elif isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef)) and node.returns is not None:
            inside = [node.returns]
        for part in inside:
            skip.update(id(n) for n in ast.walk(part))
    return skip


def _what(node: ast.AST) -> str | None:
    """What a mutation of ``node`` would do, or None if it is no candidate."""
    if isinstance(node, ast.Compare) and type(node.ops[0]) in SWAPS:
        return f"{type(node.ops[0]).__name__} -> {SWAPS[type(node.ops[0])].__name__}"
    if isinstance(node, (ast.BinOp, ast.BoolOp)) and type(node.op) in SWAPS:
        return f"{type(node.op).__name__} -> {SWAPS[type(node.op)].__name__}"
    if isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("min", "max"):
        return f"{node.func.id} -> {'max' if node.func.id == 'min' else 'min'}"
    if isinstance(node, ast.Constant) and isinstance(node.value, bool):
        return f"{node.value} -> {not node.value}"
    if isinstance(node, ast.Constant) and type(node.value) in (int, float):
        return f"{node.value!r} -> {_changed_number(node.value)!r}"
    return None


def _candidates(tree: ast.AST) -> list[tuple[ast.AST, str]]:
    """The nodes a mutation may change, with what it would do, in a stable order."""
    skip = _messages(tree)
    found = [(node, _what(node)) for node in ast.walk(tree) if id(node) not in skip]
    return [(n, what) for n, what in found if what is not None and hasattr(n, "lineno")]


def _statements(tree: ast.AST) -> tuple[dict[int, ast.stmt], dict[int, bool]]:
    """Node id -> its innermost statement, and node id -> whether that runs at import (outside any function body)."""
    statement, at_import = {}, {}

    def visit(node: ast.AST, stmt: ast.stmt | None, importing: bool) -> None:
        for field, value in ast.iter_fields(node):
            for child in value if isinstance(value, list) else [value]:
                if not isinstance(child, ast.AST):
                    continue
                body = isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.Lambda)) and field == "body"
                inner = importing and not body
                here = child if isinstance(child, ast.stmt) else stmt
                statement[id(child)], at_import[id(child)] = here, inner
                visit(child, here, inner)

    visit(tree, None, True)
    return statement, at_import


def _changed_number(value):
    if value == 0:
        return 1
    return value * 1.5 if isinstance(value, float) else value + 1


def _apply(node: ast.AST) -> None:
    """Change ``node`` in place (see `_candidates`)."""
    if isinstance(node, ast.Compare):
        node.ops[0] = SWAPS[type(node.ops[0])]()
    elif isinstance(node, (ast.BinOp, ast.BoolOp)):
        node.op = SWAPS[type(node.op)]()
    elif isinstance(node, ast.Call):
        node.func.id = "max" if node.func.id == "min" else "min"
    elif isinstance(node.value, bool):
        node.value = not node.value
    else:
        node.value = _changed_number(node.value)


def mutations(module: str) -> list[Mutation]:
    """Every candidate mutation of a module (relative to src/gaitdata)."""
    text = (PACKAGE / module).read_text(encoding="utf-8")
    lines = text.splitlines()
    tree = ast.parse(text)
    statement, at_import = _statements(tree)
    out = []
    for i, (node, what) in enumerate(_candidates(tree)):
        stmt = statement[id(node)]
        out.append(Mutation(module, i, node.lineno, node.col_offset, what, lines[node.lineno - 1].strip(),
                            min(stmt.lineno, node.lineno), max(node.end_lineno, node.lineno), at_import[id(node)]))
    return out


def mutated_source(mutation: Mutation, text: str | None = None) -> str:
    """The module's source (``text``: the copy's) with the mutation applied (the rest unparsed, same meaning)."""
    tree = ast.parse(text if text is not None else (PACKAGE / mutation.module).read_text(encoding="utf-8"))
    node, _ = _candidates(tree)[mutation.index]
    _apply(node)
    return ast.unparse(tree)


def equivalent() -> dict[tuple, str]:
    """(module, stripped line, what, column or None) -> the written reason why that mutation changes no behaviour."""
    if not EQUIVALENT.is_file():
        return {}
    entries = tomllib.loads(EQUIVALENT.read_text(encoding="utf-8")).get("equivalent", [])
    for entry in entries:
        if not entry.get("reason", "").strip():
            raise SystemExit(f"mutation: error: {EQUIVALENT.name}: {entry} has no reason")
    return {(e["module"], e["line"].strip(), e["what"], e.get("col")): e["reason"] for e in entries}


def listed_reason(listed: dict, module: str, source: str, what: str, col: int) -> str | None:
    """The reason an equivalent mutation is listed (an entry with ``col`` names one change of a line, else all)."""
    return listed.get((module, source, what, col), listed.get((module, source, what, None)))


# -- which tests execute which line -------------------------------------------------------------------------
_COLLECT = r"""
import json, sys, time
import coverage
out, package, tests = sys.argv[1], sys.argv[2], sys.argv[3:]
cov = coverage.Coverage(data_file=None, source=[package], branch=False)
cov.start()
import pytest
durations, failed = {}, []
class Contexts:
    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_protocol(self, item, nextitem):
        start = time.perf_counter()
        yield
        durations[item.nodeid] = time.perf_counter() - start
    @pytest.hookimpl(hookwrapper=True)
    def pytest_runtest_setup(self, item):
        cov.switch_context(item.nodeid + "::<setup>")   # a fixture made here may serve the file's later tests
        yield
        cov.switch_context(item.nodeid)
    def pytest_runtest_logreport(self, report):
        if report.failed:
            failed.append(report.nodeid)
code = pytest.main(["-q", "-n", "0", "-p", "no:cacheprovider", *tests], plugins=[Contexts()])
cov.stop()
data = cov.get_data()
lines = {}
for name in data.measured_files():
    rel = name[len(package) + 1:].replace("\\", "/")
    lines[rel] = {str(n): sorted(c) for n, c in data.contexts_by_lineno(name).items()}
json.dump({"code": int(code), "durations": durations, "failed": failed, "lines": lines}, open(out, "w"))
"""


def _digest(tests: list[str]) -> str:
    """A hash of the package's sources and the test files (the coverage map's cache key)."""
    h = hashlib.sha256(_MAP_FORMAT.encode())
    conftests = sorted((REPO / "tests").rglob("conftest.py"))
    for path in sorted(PACKAGE.rglob("*.py")) + [REPO / t for t in tests] + conftests:
        h.update(str(path.relative_to(REPO)).encode() + b"\0" + path.read_bytes())
    return h.hexdigest()[:16]


def _trace(test_file: str, source: Path) -> dict:
    """One test file's per-test coverage of the package, traced in a process of its own (cached under build/).

    A process per file, so that a function whose result is cached for the process (``lru_cache``,
    a module-level table) is seen executing in the first of *this file's* tests that calls it,
    not in some earlier file's test that is never run against the module's mutants; and a test file
    edited is traced again alone.
    """
    cached = CACHE / f"{Path(test_file).stem}-{_digest([test_file])}.json"
    if cached.is_file():
        return json.loads(cached.read_text(encoding="utf-8"))
    start = time.perf_counter()
    env = dict(os.environ, PYTHONPATH=str(source), PYTHONDONTWRITEBYTECODE="1")
    part = Path(f"{cached}.{os.getpid()}.part")
    done = subprocess.run([sys.executable, "-c", _COLLECT, str(part), str(source / "gaitdata"), test_file],
                          cwd=REPO, env=env, capture_output=True, text=True)
    if not part.is_file():
        raise SystemExit(f"mutation: error: tracing {test_file} failed:\n{done.stdout[-3000:]}\n{done.stderr[-3000:]}")
    os.replace(part, cached)
    found = json.loads(cached.read_text(encoding="utf-8"))
    failing = f"; {len(found['failed'])} failing unmutated (left out)" if found["failed"] else ""
    print(f"  traced {test_file}: {len(found['durations'])} tests in {time.perf_counter() - start:.0f} s{failing}",
          flush=True)
    return found


def coverage_map(tests: list[str], source: Path, cached: Path | None = None, jobs: int = 1) -> dict:
    """The tests' per-test coverage of the package (each file traced once unmutated, alone; cached under build/).

    ``cached``: a map traced before (``--coverage-map``), e.g. before tests were added: still
    exact for the tests it has, the newer ones are then not run.
    """
    if cached is not None:  # given: it must have traced every test file asked for
        found = json.loads(cached.read_text(encoding="utf-8"))
        traced = {t.split("::")[0] for t in found["durations"]}
        missing = sorted(set(tests) - traced)
        if missing:
            raise SystemExit(f"mutation: error: {cached} has no test of {', '.join(missing)}; trace again "
                             "(leave out --coverage-map)")
        return found
    CACHE.mkdir(parents=True, exist_ok=True)
    fresh = [t for t in tests if not (CACHE / f"{Path(t).stem}-{_digest([t])}.json").is_file()]
    if fresh:
        print(f"tracing {len(fresh)} of {len(tests)} test files under coverage (cached in "
              f"{CACHE.relative_to(REPO)}) ...", flush=True)
    with ThreadPoolExecutor(max_workers=max(jobs, 1)) as pool:
        parts = list(pool.map(lambda t: _trace(t, source), tests))
    merged = {"code": max(p["code"] for p in parts), "durations": {}, "failed": [], "lines": {}}
    for test_file, part in zip(tests, parts):
        merged["durations"].update(part["durations"])
        merged["failed"] += part["failed"]
        for module, lines in part["lines"].items():
            into = merged["lines"].setdefault(module, {})
            for number, contexts in lines.items():
                # a line run before any test (importing the file's modules: a table made at import)
                # serves every test of the file
                named = {c or test_file + IMPORTING for c in contexts}
                into[number] = sorted(set(into.get(number, [])) | named)
    return merged


#: The context of the lines a test file runs before its first test (collecting it: module-level code of
#: what it imports), after the file's name.
IMPORTING = "::<import>"
#: The context of the lines a test's set-up runs (its fixtures), after the test's id: a module- or session-scoped
#: fixture is made in the set-up of the first test that asks for it and then serves the file's later tests
#: (a C controller compiled once, compared by every test after), so such a line selects every test of the file.
SETUP = "::<setup>"
#: The coverage map's format (part of its cache key): 2 since set-up contexts (`SETUP`).
_MAP_FORMAT = "2"


def selected_tests(mutation: Mutation, covered: dict) -> list[str]:
    """The tests of the module's files that execute the mutated statement, fastest first ([] if none).

    A statement run while a file was collected (a table made when a module is imported), or in a test's
    set-up (a fixture, which a module- or session-scoped one then hands to the file's later tests: before,
    only the first was run, and a C controller built in a fixture and compared by every later test was
    never compared), counts as executed by every test of that file.
    """
    files = tuple(TARGETS[mutation.module])
    failed = set(covered["failed"])
    durations = covered["durations"]
    ours = [t for t in durations if t.split("::")[0] in files and t not in failed]
    lines = covered["lines"].get(mutation.module, {})
    if mutation.at_import:
        if not any(lines.get(str(n)) is not None for n in range(mutation.first, mutation.last + 1)):
            return []
        chosen = set(ours)
    else:
        contexts = {c for n in range(mutation.first, mutation.last + 1) for c in lines.get(str(n), [])}
        imported = {c[:-len(IMPORTING)] for c in contexts if c.endswith(IMPORTING)}
        imported |= {c.split("::")[0] for c in contexts if c.endswith(SETUP)}
        chosen = (contexts & set(ours)) | {t for t in ours if t.split("::")[0] in imported}
    return sorted(chosen, key=lambda t: (durations[t], t))


# -- running ------------------------------------------------------------------------------------------------
def run(mutation: Mutation, source: Path, tests: list[str], timeout_s: float) -> str:
    """``killed``, ``timeout`` or ``survived``: the selected tests against a copy with the mutation applied."""
    target = source / "gaitdata" / mutation.module
    original = target.read_text(encoding="utf-8")
    target.write_text(mutated_source(mutation, original), encoding="utf-8")  # the copy: the checkout may move
    try:
        env = dict(os.environ, PYTHONPATH=str(source), PYTHONDONTWRITEBYTECODE="1")
        command = [sys.executable, "-m", "pytest", "-q", "-x", "-n", "0", "-p", "no:cacheprovider", *tests]
        try:
            done = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return "timeout"
        if done.returncode in (0, 1, 2):  # passed; a test failed; an error (a mutant that breaks an import)
            return "survived" if done.returncode == 0 else "killed"
        if done.returncode == 4 and "while loading conftest" in done.stdout + done.stderr:
            return "killed"  # the mutant breaks a conftest's import (pytest calls that a usage error)
        raise SystemExit(f"mutation: error: pytest exit {done.returncode} for {mutation.key} (tests not found?):\n"
                         f"{done.stdout[-2000:]}")
    finally:
        target.write_text(original, encoding="utf-8")


def _scratch(root: Path, n: int) -> Path:
    """A copy of the package at root/<n>/src/gaitdata beside root/<n>/data (a link to the checkout's data)."""
    top = root / str(n)
    shutil.copytree(PACKAGE, top / "src" / "gaitdata", ignore=shutil.ignore_patterns("__pycache__"))
    (top / "data").symlink_to(REPO / "data")
    return top / "src"


def _sample(args) -> list[Mutation]:
    if args.rerun:
        previous = json.loads(Path(args.rerun).read_text(encoding="utf-8"))
        wanted = {(r["module"], r["source"], r["col"], r["what"]) for r in previous["results"]
                  if r["outcome"] in ("survived", "not executed")}
        pool = [m for module in sorted({r["module"] for r in previous["results"]}) for m in mutations(module)]
        return [m for m in pool if m.identity in wanted]
    modules = args.module or sorted(TARGETS)
    pool = [m for module in modules if (PACKAGE / module).is_file() for m in mutations(module)]
    if args.within:
        pool = [m for m in pool if m.line in _lines_within(m.module, args.within)]
    if args.changed_since:
        pool = [m for m in pool if _lines_changed(m.module, args.changed_since) & set(range(m.first, m.last + 1))]
    return pool if not args.sample else random.Random(args.seed).sample(pool, min(args.sample, len(pool)))


def _lines_within(module: str, names: list[str]) -> set[int]:
    """The lines of the functions and classes called one of ``names`` (at any depth) in a module."""
    tree = ast.parse((PACKAGE / module).read_text(encoding="utf-8"))
    return {line for node in ast.walk(tree)
            if isinstance(node, (ast.FunctionDef, ast.AsyncFunctionDef, ast.ClassDef)) and node.name in names
            for line in range(node.lineno, node.end_lineno + 1)}


def _lines_changed(module: str, revision: str) -> set[int]:
    """The module's lines (as they are in the checkout) added or changed since git ``revision`` (git diff -U0)."""
    done = subprocess.run(["git", "diff", "-U0", revision, "--", str(PACKAGE / module)], cwd=REPO,
                          capture_output=True, text=True, check=True)
    lines = set()
    for start, count in re.findall(r"^@@ -\S+ \+(\d+)(?:,(\d+))? @@", done.stdout, flags=re.MULTILINE):
        lines.update(range(int(start), int(start) + (int(count) if count else 1)))
    return lines


def _summary(results: list[dict]) -> None:
    """The kill rate per module and in all, the survivors with their lines, the excluded equivalents."""
    per = defaultdict(lambda: defaultdict(int))
    for r in results:
        per[r["module"]][r["outcome"]] += 1
    print(f"\n{'module':32s} {'killed':>6s} {'of':>4s} {'rate':>7s}  (timeouts; equivalent excluded)")
    total_k = total_n = 0
    for module in sorted(per):
        c = per[module]
        k = c["killed"] + c["timeout"]
        n = sum(c.values()) - c["equivalent"] - c["gone"]
        total_k, total_n = total_k + k, total_n + n
        share = 100 * k / n if n else float("nan")
        print(f"{module:32s} {k:6d} {n:4d} {share:6.1f} %  ({c['timeout']}; {c['equivalent']})")
    rate = 100 * total_k / total_n if total_n else float("nan")
    listed = sum(r["outcome"] == "equivalent" for r in results)
    print(f"kill rate {total_k}/{total_n} = {rate:.1f} % (target >= 95 %) over {len(per)} modules; "
          f"{listed} listed equivalent excluded (counting them as survivors: "
          f"{100 * total_k / (total_n + listed) if results else float('nan'):.1f} %)")
    for r in results:
        if r["outcome"] in ("survived", "not executed"):
            print(f"  {r['outcome']}: {r['key']}    {r['source']}")
    for r in results:
        if r["outcome"] == "gone":
            print(f"  gone (its line was removed): {r['key']}    {r['source']}")
    for r in results:
        if r["outcome"] == "equivalent":
            print(f"  equivalent: {r['key']}    {r['source']}\n      ({r['reason']})")


def _merged(previous: list[dict], again: list[dict]) -> list[dict]:
    """The previous results with those run again replaced; a survivor whose line is no longer there is ``gone``."""
    def identity(r):
        return r["module"], r["source"], r["col"], r["what"]

    by_identity = {identity(r): r for r in again}
    out = []
    for r in previous:
        if identity(r) in by_identity:
            out.append(by_identity[identity(r)])
        elif r["outcome"] in ("survived", "not executed"):
            out.append(dict(r, outcome="gone", reason="its line is no longer in the module"))
        else:
            out.append(r)
    return out


def _parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--module", action="append", choices=sorted(TARGETS), help="only these modules")
    parser.add_argument("--sample", type=int, default=40, help="mutations drawn at random (0: every one)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--timeout", type=float, help="seconds per mutant (default 30 + 3x its tests' traced time)")
    parser.add_argument("--jobs", type=int, default=1, help="mutants run at once (each on its own copy)")
    parser.add_argument("--json", help="write every result here (for --rerun)")
    parser.add_argument("--rerun", help="run again the survivors of a previous --json (e.g. after adding tests)")
    parser.add_argument("--coverage-map", help="a coverage map traced before (build/mutation-coverage/*.json)")
    parser.add_argument("--trace-only", action="store_true", help="only trace the tests (fill the cache) and stop")
    parser.add_argument("--skip", action="append", default=[], help="leave out the mutations of this --json")
    parser.add_argument("--within", action="append", metavar="NAME",
                        help="only mutations inside the function or class NAME (repeatable; e.g. a module's new parts)")
    parser.add_argument("--changed-since", metavar="REV",
                        help="only mutations of statements touching a line added or changed since git REV")
    parser.add_argument("--combine", nargs="+", metavar="JSON", help="only summarise these results together "
                        "(--json files, their .partial lines or a printed .log; a mutation's first result counts; "
                        "listed equivalents applied as listed now)")
    return parser


def _results(path: str) -> list[dict]:
    """The results of a --json file, or of its ``.partial`` lines (a run stopped early)."""
    text = Path(path).read_text(encoding="utf-8")
    if path.endswith(".log"):  # the printed lines of a run (one without --json)
        known = {m.key: m for module in TARGETS if (PACKAGE / module).is_file() for m in mutations(module)}
        found = (re.match(r"\[\d+/\d+\] (killed|survived|timeout|not executed|equivalent)\s+(\S+ .+?) \((\d+) tests",
                          line) for line in text.splitlines())
        return [dict(asdict(known[m[2]]), key=m[2], outcome=m[1], tests=int(m[3]), reason=None)
                for m in found if m and m[2] in known]
    if path.endswith(".partial"):
        return [json.loads(line) for line in text.splitlines() if line.strip()]
    return json.loads(text)["results"]


def combine(paths: list[str]) -> list[dict]:
    """The results of several runs, each mutation once, with the equivalent list as it is now."""
    listed, seen, out = equivalent(), set(), []
    for path in paths:
        for r in _results(path):
            identity = (r["module"], r["source"], r["col"], r["what"])   # the same mutation if lines moved
            if identity in seen:
                continue
            seen.add(identity)
            reason = listed_reason(listed, r["module"], r["source"], r["what"], r["col"])
            if reason is not None:
                r = dict(r, outcome="equivalent", reason=reason)
            elif r["outcome"] == "equivalent":  # no longer listed: it counts as the survivor it is
                r = dict(r, outcome="survived", reason=None)
            out.append(r)
    return out


def main(argv=None) -> int:
    args = _parser().parse_args(argv)
    if args.combine:
        results = combine(args.combine)
        if args.json:
            Path(args.json).write_text(json.dumps({"seed": None, "results": results}, indent=1), encoding="utf-8")
        _summary(results)
        return 0
    chosen = _sample(args)
    done = {r["key"] for path in args.skip for r in json.loads(Path(path).read_text(encoding="utf-8"))["results"]}
    chosen = [m for m in chosen if m.key not in done]
    listed = equivalent()
    print(f"{len(chosen)} mutations (seed {args.seed}{', rerun of ' + args.rerun if args.rerun else ''})", flush=True)
    with tempfile.TemporaryDirectory(prefix="gaitdata-mutation-") as scratch:
        sources = [_scratch(Path(scratch), n) for n in range(max(args.jobs, 1))]
        # the test files of the sampled modules only (each file's map is cached alone, so a later run
        # over other modules traces only what it adds)
        tests = sorted({t for module in {m.module for m in chosen} for t in TARGETS[module] if (REPO / t).is_file()})
        covered = coverage_map(tests, sources[0], Path(args.coverage_map) if args.coverage_map else None, args.jobs)
        if args.trace_only:
            return 0
        free = list(sources)

        def one(numbered):
            number, mutation = numbered
            start = time.perf_counter()
            reason = listed_reason(listed, mutation.module, mutation.source, mutation.what, mutation.col)
            selection = selected_tests(mutation, covered)
            if reason is not None:
                outcome = "equivalent"
            elif not selection:
                outcome = "not executed"
            else:
                timeout = args.timeout or 30.0 + 3.0 * sum(covered["durations"][t] for t in selection)
                source = free.pop()
                try:
                    outcome = run(mutation, source, selection, timeout)
                finally:
                    free.append(source)
            print(f"[{number}/{len(chosen)}] {outcome:12s} {mutation.key} ({len(selection)} tests, "
                  f"{time.perf_counter() - start:.0f} s)    {mutation.source[:70]}", flush=True)
            result = dict(asdict(mutation), key=mutation.key, outcome=outcome, tests=len(selection), reason=reason)
            if args.json:  # as it goes, so that a run stopped early keeps what it found
                with open(args.json + ".partial", "a", encoding="utf-8") as partial:
                    partial.write(json.dumps(result) + "\n")
            return result

        with ThreadPoolExecutor(max_workers=max(args.jobs, 1)) as pool:
            results = list(pool.map(one, enumerate(chosen, 1)))
    if args.rerun:  # the previous run's kills stand (tests were only added): merge
        results = _merged(json.loads(Path(args.rerun).read_text(encoding="utf-8"))["results"], results)
    if args.json:
        Path(args.json).parent.mkdir(parents=True, exist_ok=True)
        Path(args.json).write_text(json.dumps({"seed": args.seed, "results": results}, indent=1), encoding="utf-8")
    _summary(results)
    return 0


if __name__ == "__main__":
    sys.exit(main())
