"""Mutation check of the runtime: plausible single-line mutations, each run against the tests of its module.

Each mutation changes one operator or number on one line of a runtime module (``<`` -> ``<=``,
``+`` -> ``-``, ``*`` -> ``/``, ``min`` -> ``max``, ``and`` -> ``or``, ``True`` -> ``False``, a
number x -> x * 1.5 or 0 -> 1), the slips a person makes; error messages, docstrings and
annotations are left alone. The package is copied to a scratch directory, the mutated module is
written there, and the module's tests (`TARGETS`) run against the copy (``PYTHONPATH``); a mutation
is *killed* when a test fails (or the run times out), else it *survives* and is printed with its
line. The kill rate is printed last (issue 20 item 6: target >= 95 % of plausible single-line
mutations).

    .venv/bin/python benchmarks/mutation.py --sample 40 --seed 1      # 40 mutations drawn at random
    .venv/bin/python benchmarks/mutation.py --module trajectory/stop.py --sample 0   # every one of a module

On a shared machine this is slow (one pytest run per mutation); run it niced.
"""

from __future__ import annotations

import argparse
import ast
import os
import random
import shutil
import subprocess
import sys
import tempfile
import time
from dataclasses import dataclass
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]
PACKAGE = REPO / "src" / "gaitdata"
#: Runtime module (relative to src/gaitdata) -> the tests that cover it.
TARGETS = {
    "scaling.py": ["tests/runtime/test_model.py", "tests/runtime/test_derived.py"],
    "model.py": ["tests/runtime/test_model.py"],
    "trajectory/stop.py": ["tests/runtime/trajectory/test_stop.py",
                           "tests/runtime/trajectory/test_sizing_limits_stop.py"],
    "trajectory/scurves.py": ["tests/runtime/trajectory/test_profiles.py",
                              "tests/runtime/trajectory/test_smooth_motion.py"],
    "trajectory/profiles.py": ["tests/runtime/trajectory/test_profiles.py"],
    "trajectory/grid.py": ["tests/runtime/trajectory/test_planner.py", "tests/runtime/trajectory/test_guards.py"],
    "trajectory/control_points.py": ["tests/runtime/trajectory/test_control_points.py"],
    "trajectory/hermite.py": ["tests/runtime/trajectory/test_hermite.py", "tests/runtime/trajectory/test_c2.py"],
    "trajectory/sizing.py": ["tests/runtime/trajectory/test_sizing_limits_stop.py",
                             "tests/runtime/trajectory/test_motors.py"],
    "trajectory/limits.py": ["tests/runtime/trajectory/test_sizing_limits_stop.py"],
    "trajectory/request.py": ["tests/runtime/trajectory/test_request.py"],
    "controller/tracker.py": ["tests/runtime/test_controller_track.py"],
    "controller/standstill.py": ["tests/runtime/test_controller_track.py"],
}
#: Operator swaps: an operator -> the one a slip gives.
SWAPS = {
    ast.Lt: ast.LtE, ast.LtE: ast.Lt, ast.Gt: ast.GtE, ast.GtE: ast.Gt, ast.Eq: ast.NotEq, ast.NotEq: ast.Eq,
    ast.Add: ast.Sub, ast.Sub: ast.Add, ast.Mult: ast.Div, ast.Div: ast.Mult, ast.And: ast.Or, ast.Or: ast.And,
}


@dataclass(frozen=True)
class Mutation:
    """One change: in ``module``, the ``index``-th candidate node (line ``line``), described by ``what``."""

    module: str
    index: int
    line: int
    what: str


def _messages(tree: ast.AST) -> set[int]:
    """Ids of the nodes inside raise statements, f-strings, docstrings and annotations (left alone)."""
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


def _candidates(tree: ast.AST) -> list[tuple[ast.AST, str]]:
    """The nodes a mutation may change, with what it would do, in a stable order."""
    skip = _messages(tree)
    found = []
    for node in ast.walk(tree):
        if id(node) in skip:
            continue
        if isinstance(node, ast.Compare) and type(node.ops[0]) in SWAPS:
            found.append((node, f"{type(node.ops[0]).__name__} -> {SWAPS[type(node.ops[0])].__name__}"))
        elif isinstance(node, (ast.BinOp, ast.BoolOp)) and type(node.op) in SWAPS:
            found.append((node, f"{type(node.op).__name__} -> {SWAPS[type(node.op)].__name__}"))
        elif isinstance(node, ast.Call) and isinstance(node.func, ast.Name) and node.func.id in ("min", "max"):
            found.append((node, f"{node.func.id} -> {'max' if node.func.id == 'min' else 'min'}"))
        elif isinstance(node, ast.Constant) and type(node.value) in (int, float) and not isinstance(node.value, bool):
            found.append((node, f"{node.value!r} -> {_changed_number(node.value)!r}"))
        elif isinstance(node, ast.Constant) and isinstance(node.value, bool):
            found.append((node, f"{node.value} -> {not node.value}"))
    return [(n, what) for n, what in found if hasattr(n, "lineno")]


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
    tree = ast.parse((PACKAGE / module).read_text(encoding="utf-8"))
    return [Mutation(module, i, node.lineno, what) for i, (node, what) in enumerate(_candidates(tree))]


def mutated_source(mutation: Mutation) -> str:
    """The module's source with the mutation applied (the rest of the file unparsed unchanged in meaning)."""
    tree = ast.parse((PACKAGE / mutation.module).read_text(encoding="utf-8"))
    node, _ = _candidates(tree)[mutation.index]
    _apply(node)
    return ast.unparse(tree)


def run(mutation: Mutation, scratch: Path, timeout_s: float) -> bool:
    """Whether the module's tests kill the mutation (fail or time out) against a copy with it applied."""
    target = scratch / "gaitdata" / mutation.module
    original = target.read_text(encoding="utf-8")
    target.write_text(mutated_source(mutation), encoding="utf-8")
    try:
        env = dict(os.environ, PYTHONPATH=str(scratch), PYTHONDONTWRITEBYTECODE="1")
        command = [sys.executable, "-m", "pytest", "-q", "-x", "-n", "0", "-p", "no:cacheprovider",
                   *TARGETS[mutation.module]]
        try:
            done = subprocess.run(command, cwd=REPO, env=env, capture_output=True, text=True, timeout=timeout_s)
        except subprocess.TimeoutExpired:
            return True
        return done.returncode != 0
    finally:
        target.write_text(original, encoding="utf-8")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--module", action="append", choices=sorted(TARGETS), help="only these modules")
    parser.add_argument("--sample", type=int, default=40, help="mutations drawn at random (0: every one)")
    parser.add_argument("--seed", type=int, default=1)
    parser.add_argument("--timeout", type=float, default=600.0, help="seconds per test run (a timeout kills)")
    args = parser.parse_args(argv)
    pool = [m for module in (args.module or sorted(TARGETS)) for m in mutations(module)]
    chosen = pool if not args.sample else random.Random(args.seed).sample(pool, min(args.sample, len(pool)))
    print(f"{len(chosen)} of {len(pool)} candidate mutations (seed {args.seed})", flush=True)
    killed, survived = 0, []
    with tempfile.TemporaryDirectory(prefix="gaitdata-mutation-") as scratch:
        # scratch/src/gaitdata beside scratch/data (a link): the package finds the checkout's files as in place
        source = Path(scratch) / "src"
        shutil.copytree(PACKAGE, source / "gaitdata", ignore=shutil.ignore_patterns("__pycache__"))
        (Path(scratch) / "data").symlink_to(REPO / "data")
        for number, mutation in enumerate(chosen, 1):
            start = time.perf_counter()
            dead = run(mutation, source, args.timeout)
            killed += dead
            if not dead:
                survived.append(mutation)
            print(f"[{number}/{len(chosen)}] {'killed  ' if dead else 'SURVIVED'} {mutation.module}:{mutation.line} "
                  f"{mutation.what} ({time.perf_counter() - start:.0f} s)", flush=True)
    rate = killed / len(chosen) if chosen else float("nan")
    print(f"kill rate {killed}/{len(chosen)} = {100 * rate:.1f} % (target >= 95 %)")
    for mutation in survived:
        print(f"  survived: {mutation.module}:{mutation.line} {mutation.what}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
