"""Shared fixtures and the test run's settings.

- ``repo_copy``: a throw-away copy of the repository's data for tamper tests; ``model``,
  ``coefficients_path``: the packaged coefficient file.
- ``run_once``: build something expensive (the report, the wheel) once per test run, shared by
  every pytest-xdist worker (a file lock; the result is pickled beside what was built); ``table_once``: a
  controller table of the packaged model so.
- Hypothesis profiles: ``ci`` (the default: derandomized, so that a run never fails at random;
  no example database, so that workers write nothing) and ``fuzz`` (random, and
  ``GAITDATA_FUZZ_EXAMPLES`` examples; ``benchmarks/fuzz.py`` runs it). ``GAITDATA_HYPOTHESIS_PROFILE``
  picks one; setting ``GAITDATA_FUZZ_EXAMPLES`` alone picks ``fuzz``.
- ``spawns_process`` marker (set here when a run selects by it, never by hand): a test that starts a process -- the
  C compiler or a program it built (the ``cc`` fixture), ``python -m gaitdata``, a shell -- directly,
  through a helper of its module or through a fixture (`spawns_process`). The wheel's run on the
  oldest numpy (tests/runtime/test_wheel.py) leaves these out: what they add to the in-process tests
  is the compiler, the process and the command line's start-up, which numpy does not change; every
  planner, export and controller computation runs there in-process.
- ``GAITDATA_TEST_CPU=FILE``: each worker appends, per test and phase (setup, call, teardown), the CPU
  seconds of its own process and of the processes it started and waited for (the CLI, kernels, the
  wheel's venvs) and the wall seconds, tab-separated, to ``FILE`` -- where a whole run's CPU goes
  (``--durations`` gives wall time, which waits and a loaded machine inflate). Not counted: processes that
  a started process leaves to the system rather than waiting for them -- Chromium's renderers (about 50 CPU-s
  of tests/pipeline/report/test_browser.py's ~110, none of it in the log); a run under a child subreaper
  (``prctl(PR_SET_CHILD_SUBREAPER)``, then wait for every child) counts them.
- Scheduling (pytest-xdist, ``--dist loadgroup`` in pyproject.toml): the tests of one file run on
  one worker (their module fixtures are built once), the tests that share the report build run
  on one worker, and the longest groups start first (`LONG_FIRST`), so that two workers finish
  together.
"""

from __future__ import annotations

import ast
import fcntl
import functools
import hashlib
import importlib.util
import inspect
import os
import pickle
import re
import resource
import shutil
import sys
import time
import traceback
from pathlib import Path
from types import SimpleNamespace

import pytest
from hypothesis import HealthCheck, settings

REPO = Path(__file__).resolve().parents[1]

# Every subprocess of the tests (the CLI, notebook kernels, the wheel's venv) imports the package
# afresh; without bytecode caching (PYTHONDONTWRITEBYTECODE, set on some machines) each one
# compiles every module again. __pycache__ is ignored by git and by the wheel build.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False

# -- jsonschema without its IRI grammar -----------------------------------------------------------------
# Every worker imports jsonschema at collection (nbformat, which the notebook tests import, imports it),
# and jsonschema's IRI format checks import rfc3987_syntax, which builds a Lark grammar: ~2.4 of the ~2.6
# CPU-s of the import, in each worker. No test checks a format (the coefficient schema has no ``format``;
# gaitdata validates without a format checker), so the tests' own processes import jsonschema as a gaitdata
# command's own process does (gaitdata.pipeline._jsonschema); the processes they start import it as usual
# (tests/pipeline/test_jsonschema_import.py looks at both). Where jsonschema is not installed (the oldest
# numpy's venv), nothing is imported; nor in the xdist controller, which collects nothing.
@functools.cache
def _import_jsonschema_without_the_iri_grammar() -> None:
    if importlib.util.find_spec("jsonschema") is not None:
        from gaitdata.pipeline._jsonschema import import_for_a_command

        import_for_a_command()


def pytest_collectstart(collector):
    """Before a process collects its first file: jsonschema imported without its IRI grammar (once)."""
    _import_jsonschema_without_the_iri_grammar()

# -- Hypothesis ---------------------------------------------------------------------------------------
settings.register_profile("ci", derandomize=True, deadline=None, database=None, print_blob=True,
                          suppress_health_check=[HealthCheck.too_slow])
settings.register_profile("fuzz", derandomize=False, deadline=None, database=None, print_blob=True,
                          max_examples=int(os.environ.get("GAITDATA_FUZZ_EXAMPLES", "1000")),
                          suppress_health_check=[HealthCheck.too_slow])
settings.load_profile(os.environ.get("GAITDATA_HYPOTHESIS_PROFILE")
                      or ("fuzz" if os.environ.get("GAITDATA_FUZZ_EXAMPLES") else "ci"))

# -- scheduling over pytest-xdist workers ---------------------------------------------------------------
#: Group of the tests that use the shared report build (tests/pipeline/report/conftest.py).
REPORT_GROUP = "report-build"
#: Groups that take longest (tests/ paths, REPORT_GROUP, or a test's own ``xdist_group``), started
#: first in this order. Only the balance of a parallel run depends on it: a group missing here
#: still runs, later.
LONG_FIRST = (
    "wheel-oldest-numpy",
    REPORT_GROUP,
    "tests/runtime/test_wheel.py",
)


def _group(item: pytest.Item) -> str:
    own = item.get_closest_marker("xdist_group")
    if own is not None:  # a test that asks for a group of its own (e.g. to run beside its file's others)
        return str(own.args[0] if own.args else own.kwargs["name"])
    if "build" in getattr(item, "fixturenames", ()) and "pipeline/report" in item.nodeid:
        return REPORT_GROUP
    return item.nodeid.split("::", 1)[0]


# -- tests that start a process ----------------------------------------------------------------------------
#: Fixtures (of tests/**/conftest.py) that start processes whatever their source says: ``cc`` compiles
#: and runs the generated C.
PROCESS_FIXTURES = frozenset({"cc"})
#: Calls that start a process.
_SPAWNING_CALLS = frozenset({"run", "Popen", "check_output", "check_call", "call", "system", "spawnv", "execv"})


def _starts_a_process(node: ast.AST) -> bool:
    """``node`` is a call ``subprocess.run(...)``, ``os.system(...)``, ... (one of `_SPAWNING_CALLS`)."""
    return (isinstance(node, ast.Call) and isinstance(node.func, ast.Attribute)
            and isinstance(node.func.value, ast.Name) and node.func.value.id in ("subprocess", "os")
            and node.func.attr in _SPAWNING_CALLS)


def _names_and_start(function: ast.FunctionDef | ast.AsyncFunctionDef) -> tuple[set, bool]:
    """Every name ``function`` refers to (a call, ``pool.submit(helper)``) or takes, and whether it starts a process.

    One walk of the function for both (they were two: the walks were most of the marking's CPU).
    """
    names, starts = {a.arg for a in function.args.args + function.args.kwonlyargs}, False
    for node in ast.walk(function):
        if isinstance(node, ast.Name):
            names.add(node.id)
        elif not starts and _starts_a_process(node):
            starts = True
    return names, starts


def _words(*names) -> re.Pattern:
    """A pattern that finds any of ``names`` as a whole identifier (ASCII word boundaries)."""
    return re.compile(r"\b(?:" + "|".join(sorted(names)) + r")\b", re.ASCII)


_MODULE_WORDS, _CALL_WORDS, _FIXTURE_WORDS = _words("subprocess", "os"), _words(*_SPAWNING_CALLS), _words(
    *PROCESS_FIXTURES)


def _may_start_a_process(text: str) -> bool:
    """False only where no function of the source ``text`` can start a process (`spawning_functions` is empty).

    A function starts one only through a ``subprocess``/``os`` call or a `PROCESS_FIXTURES` name, and the
    identifiers of an ASCII source are spelt out in its text: without ``subprocess``/``os`` and a call's name
    as words, and without a fixture's name, there is nothing to start one, and the file need not be parsed
    (92 of the 115 test files: half the CPU of marking the tests, in each worker's collection).
    """
    if not text.isascii():  # a non-ASCII identifier may normalise (NFKC) to one of the names: parse
        return True
    return bool(_FIXTURE_WORDS.search(text) or (_MODULE_WORDS.search(text) and _CALL_WORDS.search(text)))


@functools.cache
def spawning_functions(path: Path) -> frozenset:
    """Names of the module-level functions (tests, helpers, fixtures) of a file that start a process.

    A function starts one if it calls ``subprocess``/``os`` to, or refers to (calls, hands on, takes
    as a fixture) a function of the file that does, or takes a fixture of `PROCESS_FIXTURES`. A file
    that cannot hold one (`_may_start_a_process`) is not parsed.
    """
    text = path.read_text(encoding="utf-8")
    return spawning_functions_of(text) if _may_start_a_process(text) else frozenset()


def spawning_functions_of(text: str) -> frozenset:
    """`spawning_functions` of the source ``text``, always parsed (tests/test_conftest.py compares the two)."""
    tree = ast.parse(text)
    functions = {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
    walked = {name: _names_and_start(node) for name, node in functions.items()}
    uses = {name: names for name, (names, _) in walked.items()}
    spawning = {name for name, (names, starts) in walked.items() if starts or names & PROCESS_FIXTURES}
    growing = True
    while growing:  # through helpers and fixtures of the file, to a fixed point
        more = {name for name in functions if name not in spawning and uses[name] & spawning}
        spawning |= more
        growing = bool(more)
    return frozenset(spawning)


@functools.cache
def _conftests(directory: Path) -> tuple:
    """The conftest.py files of the tests/ directories from ``directory`` up (looked up once per directory)."""
    return tuple(d / "conftest.py" for d in (directory, *directory.parents) if (d / "conftest.py").is_file()
                 and d.is_relative_to(REPO / "tests"))


def spawns_process(path: Path, test: str, fixturenames) -> bool:
    """Whether the test ``test`` of ``path`` (with its fixtures) starts a process (the `spawns_process` marker)."""
    fixtures = set(fixturenames)
    if fixtures & PROCESS_FIXTURES or test in spawning_functions(path):
        return True
    return any(fixtures & spawning_functions(c) for c in (path, *_conftests(path.parent)))


def _selects_by_process(config) -> bool:
    """Whether the run's ``-m`` or ``-k`` expression names ``spawns_process``: only then is the marker read.

    Only a selection reads the marker (scripts/oldest_numpy_selection.py's ``-m "not spawns_process"``);
    setting it parses the test files that may start a process, CPU that each xdist worker's collection
    paid in every run.
    """
    return any("spawns_process" in (config.getoption(name, None) or "") for name in ("markexpr", "keyword"))


def pytest_collection_modifyitems(config, items):
    """One xdist group per file (the report build's users together), the longest first; tests that spawn marked.

    The ``spawns_process`` marker is set when the run selects by it (`_selects_by_process`).
    """
    rank = {name: position for position, name in enumerate(LONG_FIRST)}
    mark = _selects_by_process(config)
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(_group(item)))
        function = getattr(item, "function", None) if mark else None
        if function is not None and spawns_process(Path(item.path), function.__name__, item.fixturenames):
            item.add_marker(pytest.mark.spawns_process)
    # a stable sort: the order within a group, and of the other groups, is the collection's
    items.sort(key=lambda item: rank.get(_group(item), len(rank)))


# -- where the CPU goes (GAITDATA_TEST_CPU) ---------------------------------------------------------------
def _cpu_seconds() -> tuple[float, float]:
    """User + system CPU seconds so far: (this process, the children it waited for)."""
    own, children = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return own.ru_utime + own.ru_stime, children.ru_utime + children.ru_stime


def _recorded(phase: str):
    """A hook wrapper for ``pytest_runtest_<phase>`` that appends the phase's CPU and wall seconds to the log."""

    @pytest.hookimpl(wrapper=True)
    def hook(item, *args):
        log = os.environ.get("GAITDATA_TEST_CPU")
        if not log:
            return (yield)
        (own, children), wall = _cpu_seconds(), time.perf_counter()
        try:
            return (yield)
        finally:
            (own_after, children_after), wall_after = _cpu_seconds(), time.perf_counter()
            with open(log, "a", encoding="utf-8") as out:
                out.write(f"{item.nodeid}\t{phase}\t{own_after - own:.3f}\t{children_after - children:.3f}\t"
                          f"{wall_after - wall:.3f}\t{os.environ.get('PYTEST_XDIST_WORKER', 'main')}\n")

    return hook


pytest_runtest_setup = _recorded("setup")
pytest_runtest_call = _recorded("call")
pytest_runtest_teardown = _recorded("teardown")


# -- fixtures ---------------------------------------------------------------------------------------------
@pytest.fixture(scope="session")
def process_rule():
    """`spawns_process` (the rule of the ``spawns_process`` marker), for the test of the rule itself."""
    return spawns_process


@pytest.fixture(scope="session")
def process_rule_parts():
    """`spawning_functions` (what marking reads) and `spawning_functions_of` (always parsed), for their comparison."""
    return SimpleNamespace(spawning_functions=spawning_functions, spawning_functions_of=spawning_functions_of,
                           may_start_a_process=_may_start_a_process, selects_by_process=_selects_by_process,
                           modify_items=pytest_collection_modifyitems)


@pytest.fixture
def repo_copy(tmp_path, monkeypatch):
    """A copy of data/ under tmp_path, with GAITDATA_ROOT pointing at it."""
    shutil.copytree(REPO / "data", tmp_path / "data")
    monkeypatch.setenv("GAITDATA_ROOT", str(tmp_path))
    return tmp_path


@pytest.fixture(scope="session")
def coefficients_path() -> Path:
    return REPO / "data" / "fitted" / "gaitdata-coefficients.json"


@pytest.fixture(scope="session")
def model(coefficients_path):
    from gaitdata import GaitModel

    return GaitModel.load(coefficients_path)


@pytest.fixture(scope="session")
def run_once(tmp_path_factory):
    """``run_once(name, make)``: ``make(directory)`` once per test run, whichever worker asks first.

    The first caller builds in ``<shared temp>/once-<name>/`` under an exclusive lock and pickles
    the result there; every later caller, in any xdist worker, waits for the lock and reads it. A
    failed build is recorded, and every later caller fails with its error rather than building again.
    """
    root = tmp_path_factory.getbasetemp()
    if os.environ.get("PYTEST_XDIST_WORKER"):
        root = root.parent  # the controller's base temp, which every worker's lies in

    def once(name: str, make):
        directory = root / f"once-{name}"
        with open(root / f"once-{name}.lock", "a") as lock:
            fcntl.flock(lock, fcntl.LOCK_EX)
            start = sum(_cpu_seconds())
            try:
                return _built_once(directory, make)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)
                _record_once(name, sum(_cpu_seconds()) - start)

    return once


@pytest.fixture(scope="session")
def table_once(model, run_once):
    """``table_once(builder, **options)``: ``builder(model, **options)`` of the packaged model once per test run.

    ``builder`` is `gaitdata.controller.build_table` or `build_compact_table`; the build is named by the builder and
    the options (`run_once`), so the runtime tests' tables (tests/runtime/conftest.py) and the report build's tables
    of the presets' mannequins (tests/pipeline/report/conftest.py) are one build, in whichever worker asks first.
    """

    def once(builder, **options):
        name = "-".join([builder.__name__, *(f"{key}={value}" for key, value in sorted(options.items()))])
        return run_once(name, lambda directory: builder(model, **options))

    return once


@pytest.fixture(scope="session")
def built_once(run_once):
    """``built_once(build)``: ``build`` (`build_table`, `build_compact_table`) making each distinct table once per run.

    A table is known by its builder, the model's content hash and its inputs as the builder reads them: the
    `PlanRequest` of ``request`` and the field keywords (``PlanRequest.of``, a frozen dataclass of plain values, by
    its repr) and every other argument with its default, so ``build_table(model, **options)`` and
    ``GaitController``'s ``build_table(model, request=..., phase_points=...)`` of the same options are one table.
    The same inputs build the same table (the export's determinism), so a later call reads the first one's
    (`run_once`, shared by every worker), and a worker keeps what it read (a default table's pickle is 5 MB, 0.2
    CPU-s to read; no test changes a table). What it does not repeat is a build's warnings: patch it in only where
    no test counts them.
    """
    from gaitdata.trajectory.request import PlanRequest

    kept = {}

    def wrap(real):
        signature = inspect.signature(real)

        def built(model, **keywords):
            bound = signature.bind(model, **keywords)
            bound.apply_defaults()
            arguments = {name: value for name, value in bound.arguments.items() if name != "model"}
            fields = arguments.pop(next(name for name, p in signature.parameters.items() if p.kind is p.VAR_KEYWORD))
            request = PlanRequest.of(arguments.pop("request"), **fields)
            key = f"{real.__name__} {model.content_sha256} {request!r} {sorted(arguments.items())!r}"
            if key not in kept:
                name = f"{real.__name__}-{hashlib.sha256(key.encode()).hexdigest()[:20]}"
                kept[key] = run_once(name, lambda directory: real(model, **keywords))
            return kept[key]
        return built
    return wrap


def _record_once(name: str, cpu_s: float) -> None:
    """Tell the selection's cost plugin (scripts/oldest_numpy_costs.py, when it measures) what ``run_once`` cost."""
    costs = sys.modules.get("oldest_numpy_costs")
    if costs is not None:
        costs.record_once(name, cpu_s)


def _built_once(directory: Path, make):
    result, failure = directory / "result.pickle", directory / "failed.txt"
    if result.is_file():
        return pickle.loads(result.read_bytes())
    if failure.is_file():
        pytest.fail(f"building {directory.name} failed in another worker:\n{failure.read_text()}")
    directory.mkdir(parents=True, exist_ok=True)
    try:
        built = make(directory)
    except BaseException:
        failure.write_text(traceback.format_exc(), encoding="utf-8")
        raise
    result.write_bytes(pickle.dumps(built))
    return built
