"""A pytest plugin: what each test costs, what tests share counted apart (for scripts/oldest_numpy_selection.py).

A test's own CPU seconds (its setup, call and teardown, without the setup of any session, package,
module or class fixture done in them), the CPU seconds of each such shared fixture's setup (once,
whichever test happened to set it up first), the fixtures each test needs (also those it asks for
by ``request.getfixturevalue``), and each test file's
collection (its import): a chosen set of tests pays its tests' own costs plus each fixture and file
it needs once. Wall time, which a loaded machine inflates at random, is not used; processes a test
starts and waits for count.

Loaded with ``-p oldest_numpy_costs`` (scripts/ on ``PYTHONPATH``); each process (every pytest-xdist
worker) appends JSON lines to ``$GAITDATA_SELECTION_COSTS/costs-<worker>.jsonl``.
"""

from __future__ import annotations

import json
import os
import resource
from pathlib import Path

import pytest

#: The variable naming the directory the plugin writes to (unset: the plugin does nothing).
ENV = "GAITDATA_SELECTION_COSTS"


def cpu_seconds() -> float:
    """User + system CPU seconds of this process and of the children it waited for."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime + children.ru_utime + children.ru_stime


def _write(record: dict) -> None:
    directory = os.environ.get(ENV)
    if directory:
        worker = os.environ.get("PYTEST_XDIST_WORKER", "main")
        with open(Path(directory) / f"costs-{worker}.jsonl", "a", encoding="utf-8") as out:
            out.write(json.dumps(record, sort_keys=True) + "\n")


def _scope_node(item: pytest.Item, scope: str) -> pytest.Node:
    """The node a fixture of ``scope`` is cached on for ``item`` (as pytest's own scope lookup)."""
    kinds = {"class": (pytest.Class, pytest.Module), "module": (pytest.Module,), "package": (pytest.Package,)}
    for kind in kinds.get(scope, ()):
        node = item.getparent(kind)
        if node is not None:
            return node
    return item.session


def fixture_key(argname: str, scope: str, node_id: str, param_index) -> str:
    """One cached instance of a shared fixture: its name, scope, the node it is cached on, its parameter."""
    return f"{scope}|{node_id}|{argname}|{'' if param_index is None else param_index}"


def shared_fixtures(item: pytest.Item, requested=()) -> list[str]:
    """Keys of the non-function fixtures ``item`` uses (directly, through other fixtures, or ``requested`` by name).

    ``requested``: every fixture the test's request held, with those it asked for by
    ``request.getfixturevalue`` (which its signature does not name).
    """
    keys = set()
    indices = getattr(getattr(item, "callspec", None), "indices", {})
    for name in dict.fromkeys([*item.fixturenames, *requested]):
        definitions = (item._fixtureinfo.name2fixturedefs.get(name)
                       or item.session._fixturemanager.getfixturedefs(name, item))
        if not definitions or definitions[-1].scope == "function":
            continue
        scope = definitions[-1].scope
        keys.add(fixture_key(name, scope, _scope_node(item, scope).nodeid, indices.get(name)))
    return sorted(keys)


#: The plugin's instance of this process (None: not loaded, or not measuring).
_COSTS = None


def record_once(name: str, cpu_s: float) -> None:
    """A thing built once per test run and shared by every worker (tests/conftest.py's ``run_once(name, ...)``).

    Called by ``run_once`` with the CPU seconds of the call: the build, or reading what another worker (or an
    earlier test) built. Called in a test (not in a shared fixture's setup, whose cost holds it already), it is a
    shared cost of its own, ``once|<name>`` (the largest recorded: the build), which the test needs, and not the
    test's own: a test that read another's build looked cheap, and the wheel's serial run paid the build (the
    run checks' tables, `built_once`: 0.3 CPU-s measured, 2.1 paid).
    """
    costs = _COSTS
    if costs is None or costs.fixture_depth:
        return
    key = f"once|{name}"
    costs.onces.add(key)
    costs.in_fixtures += cpu_s
    _write({"kind": "fixture", "key": key, "cpu_s": round(cpu_s, 4)})


class _Costs:
    """The seconds of the test running now, and of the shared fixtures set up inside it."""

    def __init__(self) -> None:
        self.in_fixtures = 0.0
        self.requested: list[str] = []
        self.onces: set[str] = set()
        self.fixture_depth = 0

    @pytest.hookimpl(wrapper=True)
    def pytest_fixture_setup(self, fixturedef, request):
        # the fixtures it depends on are set up before this hook runs: this times the fixture's own function
        if fixturedef.scope == "function":
            return (yield)
        start = cpu_seconds()
        self.fixture_depth += 1
        try:
            return (yield)
        finally:
            self.fixture_depth -= 1
            spent = cpu_seconds() - start
            self.in_fixtures += spent
            index = request.param_index if hasattr(request, "param") else None
            key = fixture_key(fixturedef.argname, fixturedef.scope, request.node.nodeid, index)
            _write({"kind": "fixture", "key": key, "cpu_s": round(spent, 4)})

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_teardown(self, item, nextitem):
        # the request is dropped once the protocol ends: what it held (getfixturevalue's too) is read here
        request = getattr(item, "_request", None)
        self.requested = list(request.fixturenames) if request else []
        return (yield)

    @pytest.hookimpl(wrapper=True)
    def pytest_runtest_protocol(self, item, nextitem):
        self.in_fixtures, self.requested, self.onces, start = 0.0, [], set(), cpu_seconds()
        try:
            return (yield)
        finally:
            spent = cpu_seconds() - start - self.in_fixtures
            _write({"kind": "test", "test": item.nodeid, "cpu_s": round(max(spent, 0.0), 4),
                    "file": item.nodeid.split("::", 1)[0],
                    "fixtures": sorted({*shared_fixtures(item, self.requested), *self.onces})})

    @pytest.hookimpl(wrapper=True)
    def pytest_make_collect_report(self, collector):
        if not isinstance(collector, pytest.Module):
            return (yield)
        start = cpu_seconds()
        try:
            return (yield)
        finally:
            _write({"kind": "file", "key": collector.nodeid, "cpu_s": round(cpu_seconds() - start, 4)})


def pytest_configure(config):
    global _COSTS
    if os.environ.get(ENV):
        _COSTS = _Costs()
        config.pluginmanager.register(_COSTS, "oldest-numpy-costs")
