"""Shared fixtures and the test run's settings.

- ``repo_copy``: a throw-away copy of the repository's data for tamper tests; ``model``,
  ``coefficients_path``: the packaged coefficient file.
- ``run_once``: build something expensive (the report, the wheel) once per test run, shared by
  every pytest-xdist worker (a file lock; the result is pickled beside what was built).
- Hypothesis profiles: ``ci`` (the default: derandomized, so that a run never fails at random;
  no example database, so that workers write nothing) and ``fuzz`` (random, and
  ``GAITDATA_FUZZ_EXAMPLES`` examples; ``benchmarks/fuzz.py`` runs it). ``GAITDATA_HYPOTHESIS_PROFILE``
  picks one; setting ``GAITDATA_FUZZ_EXAMPLES`` alone picks ``fuzz``.
- Scheduling (pytest-xdist, ``--dist loadgroup`` in pyproject.toml): the tests of one file run on
  one worker (their module fixtures are built once), the tests that share the report build run
  on one worker, and the longest groups start first (`LONG_FIRST`), so that two workers finish
  together.
"""

from __future__ import annotations

import fcntl
import os
import pickle
import shutil
import sys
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


def pytest_collection_modifyitems(config, items):
    """One xdist group per file (the report build's users together); the longest groups first."""
    rank = {name: position for position, name in enumerate(LONG_FIRST)}
    for item in items:
        if item.get_closest_marker("xdist_group") is None:
            item.add_marker(pytest.mark.xdist_group(_group(item)))
    # a stable sort: the order within a group, and of the other groups, is the collection's
    items.sort(key=lambda item: rank.get(_group(item), len(rank)))


# -- fixtures ---------------------------------------------------------------------------------------------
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
