"""The package's layers: the runtime never imports the pipeline, nothing imports upward, no heavy imports.

One walk: every module of ``src/gaitdata`` is parsed once (`_imports` is cached) and each rule is
one test that checks every module and names every module that breaks it.
"""

from __future__ import annotations

import ast
import functools
from pathlib import Path

SRC = Path(__file__).resolve().parents[1] / "src"
PACKAGE = SRC / "gaitdata"

#: Level of each module (by dotted-name prefix; the longest prefix wins) and what each level may import.
#: The runtime, bottom up: R0 errors and parameters (names, units, checks) < R1 the coefficient
#: document and scaling < R2 the model < R3 the planner (trajectory) < R4 what is built on the
#: planner (controller, exports, scenarios and their OpenSCENARIO and run checks) < R5 the command
#: line < R6 the face (`gaitdata/__init__.py`, which no module imports: `__version__` is `_version`'s).
LEVELS = {
    "gaitdata.errors": "R0", "gaitdata.parameters": "R0", "gaitdata._checks": "R0",
    "gaitdata._atomic": "R0", "gaitdata._version": "R0", "gaitdata._optional": "R0", "gaitdata.anthropometry": "R0",
    "gaitdata.document": "R1", "gaitdata.scaling": "R1", "gaitdata._structure": "R1",
    "gaitdata.model": "R2", "gaitdata.results": "R2", "gaitdata.extrapolation": "R2",
    "gaitdata.trajectory": "R3",
    "gaitdata.controller": "R4", "gaitdata.exports": "R4", "gaitdata.scenarios": "R4",
    "gaitdata.scenario_checks": "R4",
    "gaitdata.openscenario": "R4", "gaitdata.runcheck": "R4",
    "gaitdata.cli": "R5", "gaitdata.__main__": "R5",
    "gaitdata": "R6",
    "gaitdata.pipeline": "P0", "gaitdata.pipeline.paths": "P0", "gaitdata.pipeline.integrity": "P0",
    "gaitdata.pipeline.sources": "P0",
    "gaitdata.pipeline.fitting": "P1", "gaitdata.pipeline.extrema": "P1", "gaitdata.pipeline.measured": "P1",
    "gaitdata.pipeline.models": "P2",
    "gaitdata.pipeline.export": "P3", "gaitdata.pipeline.presets": "P3",
    "gaitdata.pipeline.audit": "P4",
    "gaitdata.pipeline.report": "P5", "gaitdata.pipeline.cli": "P5", "gaitdata.pipeline.validation": "P5",
}
#: The runtime's levels, in order: a module may import its own level and those before it.
RUNTIME = ("R0", "R1", "R2", "R3", "R4", "R5", "R6")
_BELOW = {level: set(RUNTIME[: RUNTIME.index(level) + 1]) for level in RUNTIME}
MAY_IMPORT = {
    **_BELOW,
    "P0": {"R0", "R1", "P0"},
    "P1": {"R0", "R1", "P0", "P1"},
    "P2": _BELOW["R4"] | {"P0", "P1", "P2"},
    "P3": _BELOW["R4"] | {"P0", "P1", "P2", "P3"},
    "P4": _BELOW["R4"] | {"P0", "P1", "P2", "P3", "P4"},
    "P5": _BELOW["R6"] | {"P0", "P1", "P2", "P3", "P4", "P5"},
}
#: Imports that go up a level on purpose, each with its reason.
ALLOWED_UPWARD = {
    # GaitModel.trajectory is the documented convenience entry to the planner (imported when called).
    ("gaitdata.model", "gaitdata.trajectory"),
    # The command line offers the pipeline's commands when a source checkout has them.
    ("gaitdata.cli", "gaitdata.pipeline.cli"),
    ("gaitdata.cli", "gaitdata.pipeline"),
    ("gaitdata.cli.validate", "gaitdata.pipeline.export"),
}
HEAVY = ("pandas", "scipy", "jsonschema", "matplotlib", "nbclient", "nbformat", "nbconvert")


def _module_name(path: Path) -> str:
    parts = list(path.relative_to(SRC).with_suffix("").parts)
    if parts[-1] == "__init__":
        parts.pop()
    return ".".join(parts)


def _level(module: str) -> str | None:
    best = None
    for prefix, level in LEVELS.items():
        if (module == prefix or module.startswith(prefix + ".")) and (best is None or len(prefix) > len(best[0])):
            best = (prefix, level)
    return best[1] if best else None


def _resolve(module: str, is_package: bool, node: ast.ImportFrom) -> str:
    if node.level == 0:
        return node.module or ""
    base = module.split(".") if is_package else module.split(".")[:-1]
    base = base[: len(base) - (node.level - 1)]
    return ".".join(base + ([node.module] if node.module else []))


def _is_module(dotted: str) -> bool:
    relative = Path(*dotted.split("."))
    return (SRC / relative).is_dir() or (SRC / relative).with_suffix(".py").is_file()


def _module_level_ids(tree: ast.Module) -> set[int]:
    """Statements that run when the module is imported: the top level and the branches of top-level if/try."""
    ids = {id(node) for node in tree.body}
    for parent in tree.body:
        if isinstance(parent, (ast.If, ast.Try)):
            branches = [parent.body, parent.orelse, getattr(parent, "finalbody", [])]
            branches += [handler.body for handler in getattr(parent, "handlers", [])]
            ids.update(id(node) for branch in branches for node in branch)
    return ids


@functools.cache
def _imports(path: Path) -> tuple[tuple[str, tuple[str, ...], bool], ...]:
    """(imported module, names, at module level) of every import in a file (parsed once)."""
    module = _module_name(path)
    tree = ast.parse(path.read_text(encoding="utf-8"))
    module_level_ids = _module_level_ids(tree)
    found = []
    for node in ast.walk(tree):
        module_level = id(node) in module_level_ids
        if isinstance(node, ast.Import):
            found.extend((alias.name, (), module_level) for alias in node.names)
        elif isinstance(node, ast.ImportFrom):
            target = _resolve(module, path.name == "__init__.py", node)
            names = tuple(a.name for a in node.names)
            modules = [name for name in names if _is_module(f"{target}.{name}")]
            if len(modules) < len(names):  # names of the package itself (`from . import __version__`)
                found.append((target, tuple(n for n in names if n not in modules), module_level))
            # `from . import trajectory` imports a module (not the package's own names)
            found.extend((f"{target}.{name}", (), module_level) for name in modules)
    return tuple(found)


MODULES = sorted(PACKAGE.rglob("*.py"))
MODULE_NAMES = {_module_name(p) for p in MODULES}


def _upward_allowed(module: str, target: str) -> bool:
    return (module, target) in ALLOWED_UPWARD or any(
        module.startswith(a) and target.startswith(b) for a, b in ALLOWED_UPWARD)


def test_modules_are_found():
    """The walk sees the package (a moved source tree would make every check below vacuous)."""
    names = {_module_name(p) for p in MODULES}
    assert {"gaitdata", "gaitdata.model", "gaitdata.cli", "gaitdata.pipeline.export"} <= names
    assert len(names) > 100


def test_every_module_has_a_level():
    """Every module is placed in a layer by a prefix of its own (a new sub-package must be added to LEVELS)."""
    missing = [m for m in map(_module_name, MODULES) if m != "gaitdata" and _level(m) in (None, "R6")]
    assert not missing, f"no level in tests/test_layers.py: {', '.join(missing)}"


def test_runtime_levels_are_ordered_as_documented():
    """errors/parameters < document/scaling < model < trajectory < controller/exports/scenarios < cli < face."""
    order = ["gaitdata.errors", "gaitdata.document", "gaitdata.model", "gaitdata.trajectory.planner",
             "gaitdata.controller.loop", "gaitdata.cli.trajectory", "gaitdata"]
    levels = [_level(m) for m in order]
    assert levels == list(RUNTIME), levels
    assert _level("gaitdata.parameters") == "R0" and _level("gaitdata.scaling") == _level("gaitdata.document")
    assert _level("gaitdata.exports.table") == _level("gaitdata.scenarios") == _level("gaitdata.controller")
    # the planner may not import what is built on it, nor the command line the face
    assert "R4" not in MAY_IMPORT[_level("gaitdata.trajectory.stop")]
    assert "R6" not in MAY_IMPORT[_level("gaitdata.cli")]


def test_the_layer_check_finds_an_upward_import():
    """The planner importing the controller, or the exports the face, is reported (the check is not vacuous)."""
    assert _level("gaitdata.controller.loop") not in MAY_IMPORT[_level("gaitdata.trajectory.evaluate")]
    assert _level("gaitdata") not in MAY_IMPORT[_level("gaitdata.exports.compact")]
    assert not _upward_allowed("gaitdata.trajectory.evaluate", "gaitdata.controller.loop")


def test_runtime_modules_take_the_version_from_version():
    """`__version__` comes from `gaitdata._version` in every runtime module, never from the face."""
    problems = [f"{_module_name(path)} imports __version__ from {target}"
                for path in MODULES if _module_name(path) != "gaitdata"
                for target, names, _ in _imports(path) if "__version__" in names and target != "gaitdata._version"]
    assert not problems, "\n".join(problems)


def _circles(graph: dict) -> list[str]:
    """Import circles of a graph module -> imported modules (a package and its own sub-modules excepted)."""
    circles = []
    for start in graph:
        stack, seen = [(start, (start,))], set()
        while stack:
            node, path = stack.pop()
            for target in graph.get(node, ()):
                if target == start and not any(a.startswith(b + ".") for a in path for b in path):
                    circles.append(" -> ".join(path + (target,)))
                elif target not in seen:
                    seen.add(target)
                    stack.append((target, path + (target,)))
    return sorted(set(circles))


def test_no_import_circle():
    """No module imports, at module level, one that imports it back (directly or through others)."""
    graph = {}
    for path in MODULES:
        module = _module_name(path)
        if module != "gaitdata":
            graph[module] = {t for t, _, module_level in _imports(path)
                             if module_level and t in MODULE_NAMES and t not in (module, "gaitdata")}
    assert _circles({"a.x": {"a.y"}, "a.y": {"a.z"}, "a.z": {"a.x"}})  # the search finds a circle of three
    assert not _circles({"a": {"a.x"}, "a.x": {"a"}})  # a package importing its own module is no circle
    assert not _circles(graph), "\n".join(_circles(graph)[:10])


def test_imports_follow_the_layers():
    """No runtime module imports the pipeline; no module imports a level it may not."""
    problems = []
    for path in MODULES:
        module = _module_name(path)
        if module == "gaitdata":
            continue
        own = _level(module)
        for target, _, _ in _imports(path):
            if not target.startswith("gaitdata"):
                continue
            other = _level(target)
            if other is None or _upward_allowed(module, target):
                continue
            if other not in MAY_IMPORT[own]:
                problems.append(f"{module} ({own}) imports {target} ({other})")
    assert not problems, "\n".join(problems)


def test_runtime_has_no_heavy_imports_at_module_level():
    """The runtime needs numpy alone: pandas, scipy, jsonschema, matplotlib only inside functions."""
    problems = [f"{_module_name(path)} imports {target} at module level"
                for path in MODULES if _level(_module_name(path)) in RUNTIME or _module_name(path) == "gaitdata"
                for target, _, module_level in _imports(path)
                if module_level and target.split(".")[0] in HEAVY]
    assert not problems, "\n".join(problems)


def test_no_private_name_is_imported_across_modules():
    """`from .x import _y` reaches into another module's private parts."""
    problems = []
    for path in MODULES:
        for target, names, _ in _imports(path):
            private = [n for n in names if n.startswith("_") and not n.startswith("__")]
            if target.startswith("gaitdata") and private:
                problems.append(f"{_module_name(path)} imports {private} from {target}")
    assert not problems, "\n".join(problems)
