"""Shared fixtures and the test run's settings.

- ``repo_copy``: a throw-away copy of the repository's data for tamper tests; ``model``,
  ``coefficients_path``: the packaged coefficient file.
- ``run_once``: build something expensive (the report, the wheel) once per test run, shared by
  every pytest-xdist worker (a file lock; the result is pickled beside what was built).
- Hypothesis profiles: ``ci`` (the default: derandomized, so that a run never fails at random;
  no example database, so that workers write nothing) and ``fuzz`` (random, and
  ``GAITDATA_FUZZ_EXAMPLES`` examples; ``benchmarks/fuzz.py`` runs it). ``GAITDATA_HYPOTHESIS_PROFILE``
  picks one; setting ``GAITDATA_FUZZ_EXAMPLES`` alone picks ``fuzz``.
- ``spawns_process`` marker (set here, never by hand): a runtime test that starts a process -- the
  C compiler or a program it built (the ``cc`` fixture), ``python -m gaitdata``, a shell -- directly,
  through a helper of its module or through a fixture (`spawns_process`). The wheel's run on the
  oldest numpy (tests/runtime/test_wheel.py) leaves these out: what they add to the in-process tests
  is the compiler, the process and the command line's start-up, which numpy does not change; every
  planner, export and controller computation runs there in-process.
- ``GAITDATA_TEST_CPU=FILE``: each worker appends, per test and phase (setup, call, teardown), the CPU
  seconds of its own process and of the processes it started and waited for (the CLI, kernels, the
  wheel's venvs) and the wall seconds, tab-separated, to ``FILE`` -- where a whole run's CPU goes
  (``--durations`` gives wall time, which waits and a loaded machine inflate).
- Scheduling (pytest-xdist, ``--dist loadgroup`` in pyproject.toml): the tests of one file run on
  one worker (their module fixtures are built once), the tests that share the report build run
  on one worker, and the longest groups start first (`LONG_FIRST`), so that two workers finish
  together.
"""

from __future__ import annotations

import ast
import fcntl
import functools
import os
import pickle
import resource
import shutil
import sys
import time
import traceback
from pathlib import Path

import pytest
from hypothesis import HealthCheck, settings

REPO = Path(__file__).resolve().parents[1]

# Every subprocess of the tests (the CLI, notebook kernels, the wheel's venv) imports the package
# afresh; without bytecode caching (PYTHONDONTWRITEBYTECODE, set on some machines) each one
# compiles every module again. __pycache__ is ignored by git and by the wheel build.
os.environ.pop("PYTHONDONTWRITEBYTECODE", None)
sys.dont_write_bytecode = False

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
    """``subprocess.run(...)``, ``os.system(...)``, ... anywhere inside ``node``."""
    return any(isinstance(call, ast.Call) and isinstance(call.func, ast.Attribute)
               and isinstance(call.func.value, ast.Name) and call.func.value.id in ("subprocess", "os")
               and call.func.attr in _SPAWNING_CALLS for call in ast.walk(node))


@functools.cache
def spawning_functions(path: Path) -> frozenset:
    """Names of the module-level functions (tests, helpers, fixtures) of a file that start a process.

    A function starts one if it calls ``subprocess``/``os`` to, or refers to (calls, hands on, takes
    as a fixture) a function of the file that does, or takes a fixture of `PROCESS_FIXTURES`.
    """
    tree = ast.parse(path.read_text(encoding="utf-8"))
    functions = {n.name: n for n in tree.body if isinstance(n, (ast.FunctionDef, ast.AsyncFunctionDef))}
    # every name a function refers to (a call, ``pool.submit(helper)``) and every fixture it takes
    uses = {name: {n.id for n in ast.walk(node) if isinstance(n, ast.Name)}
            | {a.arg for a in node.args.args + node.args.kwonlyargs} for name, node in functions.items()}
    spawning = {name for name, node in functions.items() if _starts_a_process(node) or uses[name] & PROCESS_FIXTURES}
    growing = True
    while growing:  # through helpers and fixtures of the file, to a fixed point
        more = {name for name in functions if name not in spawning and uses[name] & spawning}
        spawning |= more
        growing = bool(more)
    return frozenset(spawning)


def spawns_process(path: Path, test: str, fixturenames) -> bool:
    """Whether the test ``test`` of ``path`` (with its fixtures) starts a process (the `spawns_process` marker)."""
    fixtures = set(fixturenames)
    if fixtures & PROCESS_FIXTURES or test in spawning_functions(path):
        return True
    conftests = [d / "conftest.py" for d in (path.parent, *path.parents) if (d / "conftest.py").is_file()
                 and d.is_relative_to(REPO / "tests")]
    return any(fixtures & spawning_functions(c) for c in (path, *conftests))


def pytest_collection_modifyitems(config, items):
    """One xdist group per file (the report build's users together), the longest first; tests that spawn marked."""
    rank = {name: position for position, name in enumerate(LONG_FIRST)}
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(_group(item)))
        function = getattr(item, "function", None)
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
            try:
                return _built_once(directory, make)
            finally:
                fcntl.flock(lock, fcntl.LOCK_UN)

    return once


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
