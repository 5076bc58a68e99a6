"""The built wheel carries the coefficient JSON; the library works from it alone, on the lock's and the oldest numpy.

The wheel is built once per test run (`run_once`, shared by the xdist workers), and so is its one venv:
the wheel with the oldest numpy the project claims and the runtime's light extras, nothing else. On the
oldest numpy run the runtime tests of tests/runtime/oldest_numpy.json: together they execute every
runtime line that the in-process runtime tests execute (scripts/oldest_numpy_selection.py chose them;
checked here on every run). The same venv answers the installed commands with the lock's numpy. What the
venv lacks for each run -- the test tools, the lock's numpy -- comes from this test environment (the
lock's versions, installed already) as an `_overlay` put first on ``PYTHONPATH``: nothing is installed
twice.
"""

from __future__ import annotations

import collections
import importlib.util
import json
import os
import re
import subprocess
import sys
import tomllib
import zipfile
from importlib import metadata
from pathlib import Path

import pytest
from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

REPO = Path(__file__).resolve().parents[2]
LOCK = REPO / "requirements.lock"
#: What the oldest numpy's run needs besides the venv (the lock's versions, from this environment: `_overlay`): the
#: test runner, nothing of the pipeline; ruckig, the controller limiter's reference in the tests; coverage, which says
#: what the oldest numpy's run executed.
TEST_TOOLS = ("pytest", "hypothesis", "pytest-xdist", "ruckig", "coverage")
#: The runtime tests the oldest numpy runs, and the runtime lines no in-process test executes.
SELECTION = REPO / "tests" / "runtime" / "oldest_numpy.json"
#: coverage.py's settings of that run: the installed runtime package (gaitdata without the pipeline).
COVERAGE_RC = "[run]\nsource_pkgs = gaitdata\nomit = */gaitdata/pipeline/*\ndata_file = {data}\n"


def oldest_numpy() -> str:
    """``numpy==X.Y.*`` of the floor that pyproject.toml claims (``numpy>=X.Y``)."""
    dependencies = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]["dependencies"]
    (floor,) = [m.group(1) for d in dependencies if (m := re.fullmatch(r"numpy>=(\d+\.\d+)(\.\d+)?", d))]
    return f"numpy=={floor}.*"


#: numpy of the venv: the oldest the project claims (a wheel exists for it on 3.11); the lock's comes by `_overlay`.
OLDEST_NUMPY = oldest_numpy()


def lock_numpy() -> str:
    """``numpy==X.Y.Z`` of requirements.lock."""
    return next(line for line in LOCK.read_text(encoding="utf-8").splitlines() if line.lower().startswith("numpy=="))


@pytest.fixture(scope="session")
def wheel(run_once) -> Path:
    def make(out: Path) -> Path:
        # with the test environment's hatchling (the test extra, pinned by the lock): an isolated build would
        # install the backend into a fresh environment first, three times the CPU of the build itself. An
        # environment made before hatchling joined the test extra builds the same wheel the isolated way.
        isolation = [] if importlib.util.find_spec("hatchling") is None else ["--no-build-isolation"]
        result = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", *isolation, "-q", "-w", str(out), str(REPO)],
            capture_output=True, text=True, timeout=300,
        )
        assert result.returncode == 0, result.stderr
        (path,) = out.glob("gaitdata-*.whl")
        return path

    return run_once("wheel", make)


def _constraints(directory: Path) -> Path:
    """The lock as pip constraints without its numpy line (the venv gets the oldest numpy)."""
    lines = [line for line in LOCK.read_text(encoding="utf-8").splitlines()
             if not line.lower().startswith("numpy==")]
    path = directory / "constraints.txt"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _venv(run_once, wheel: Path) -> Path:
    """A clean venv with the wheel, the oldest numpy and the light extras: none of the pipeline, no test tools.

    The venv gets no pip of its own (``--without-pip``; ensurepip costs more CPU than the rest): the
    running pip installs into it (``pip --python``, which runs pip on the venv's interpreter). Nothing is
    compiled to bytecode at install (``--no-compile``: half of pip's CPU here); the modules the tests import
    are compiled as they are first imported (bytecode caching is on in the tests' processes).
    """

    def make(directory: Path) -> Path:
        venv = directory / "venv"
        subprocess.run([sys.executable, "-m", "venv", "--without-pip", str(venv)], check=True, timeout=300)
        python = venv / "bin" / "python"
        install = subprocess.run(
            [sys.executable, "-m", "pip", "--python", str(python), "install", "-q", "--disable-pip-version-check",
             "--no-compile",
             # the runtime's light optional extras (defusedxml, OSI, MCAP): no pandas, scipy or jsonschema
             "-c", str(_constraints(directory)), f"{wheel}[xosc,osi,mcap]", OLDEST_NUMPY],
            capture_output=True, text=True, timeout=900,
        )
        assert install.returncode == 0, install.stderr[-3000:]
        return python

    return run_once("venv-oldest", make)


def _requirements(name: str) -> set[str]:
    """The distribution ``name`` of this environment and every distribution it requires, recursively (no extras)."""
    found, todo = set(), [name]
    while todo:
        current = canonicalize_name(todo.pop())
        if current in found:
            continue
        found.add(current)
        for text in metadata.distribution(current).requires or ():
            requirement = Requirement(text)
            if requirement.marker is None or requirement.marker.evaluate({"extra": ""}):
                todo.append(requirement.name)
    return found


def _importable(path: Path) -> bool:
    """A top-level entry of site-packages that an import (or `importlib.metadata`) finds: not a data directory."""
    if path.is_dir():
        return path.name.endswith((".dist-info", ".libs")) or (path / "__init__.py").is_file()
    return path.suffix in (".py", ".so")


def _overlay(run_once, name: str, distributions) -> Path:
    """A directory of links to this environment's installed ``distributions`` and what they require, once per run.

    Put first on ``PYTHONPATH``, it lends the venv those packages as installed here (the lock's versions),
    their metadata and entry points with them (pytest finds hypothesis's plugin and xdist), and nothing
    else of this environment: no pandas, scipy or jsonschema (`_check_venv` looks).
    """

    def make(directory: Path) -> Path:
        site = directory / "site"
        site.mkdir()
        for name in sorted(set().union(*(_requirements(d) for d in distributions))):
            dist = metadata.distribution(name)
            for top in sorted({f.parts[0] for f in dist.files or ()} - {"..", "__pycache__"}):
                target = Path(dist.locate_file(top))
                if _importable(target) and not (site / top).exists():
                    (site / top).symlink_to(target)
        return site

    return run_once(f"overlay-{name}", make)


def _env(directory: Path, python: Path, overlay: Path) -> dict:
    """The venv's commands first on PATH, the overlay first on its path, a home of the test's own."""
    return {"PATH": f"{python.parent}:/usr/bin:/bin", "HOME": str(directory), "PYTHONPATH": str(overlay)}


def test_wheel_contains_the_packaged_json_and_schema(wheel):
    """gaitdata/_fitted holds the same bytes as data/fitted."""
    with zipfile.ZipFile(wheel) as archive:
        for name in ("gaitdata-coefficients.json", "gaitdata-coefficients.schema.json", "gaitdata-scenarios.json"):
            packaged = archive.read(f"gaitdata/_fitted/{name}")
            assert packaged == (REPO / "data" / "fitted" / name).read_bytes()


def test_wheel_holds_no_bytecode(wheel):
    """The tests write __pycache__ into src/ (bytecode caching on); the wheel ships sources only."""
    with zipfile.ZipFile(wheel) as archive:
        assert not [n for n in archive.namelist() if "__pycache__" in n or n.endswith(".pyc")]


def test_model_runs_from_the_unpacked_wheel(wheel, tmp_path):
    """Unpacked alone (no repository beside it), GaitModel.load() finds the packaged file."""
    with zipfile.ZipFile(wheel) as archive:
        archive.extractall(tmp_path)
    code = (
        "import json, gaitdata; m = gaitdata.GaitModel.load(); "
        "print(json.dumps({'file': str(gaitdata.document.default_path()), "
        "'step': m.params(1.2, model='yi2013')['step_length_m']}))"
    )
    result = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                            cwd=tmp_path, env={"PYTHONPATH": str(tmp_path), "PATH": ""}, timeout=120)
    assert result.returncode == 0, result.stderr
    answer = json.loads(result.stdout)
    assert "_fitted" in answer["file"] and str(tmp_path) in answer["file"]
    assert answer["step"] == pytest.approx(0.0067 * 1.44 + 0.2306 * 1.2 + 0.3243)


def _check_venv(python: Path, env: dict, wanted: str) -> None:
    """With ``env`` (its overlay), the venv imports the numpy ``wanted`` (``numpy==...``) and none of the pipeline's."""
    probe = ("import importlib.util as u, numpy; print(numpy.__version__); "
             "print([m for m in ('pandas', 'scipy', 'jsonschema', 'matplotlib') if u.find_spec(m)])")
    found = subprocess.run([str(python), "-c", probe], capture_output=True, text=True, env=env, timeout=60)
    version, absent = found.stdout.split()[0], found.stdout.split("\n", 1)[1].strip()
    assert absent == "[]", found.stdout
    assert version.startswith(wanted.split("==")[1].rstrip("*")), (version, wanted)


def _selection_script():
    """scripts/oldest_numpy_selection.py as a module: the selection's rules are the check's, defined there once."""
    script = REPO / "scripts" / "oldest_numpy_selection.py"
    spec = importlib.util.spec_from_file_location(script.stem, script)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # registered first, as an import would: its dataclass looks itself up there
    spec.loader.exec_module(module)
    return module


_SELECTION_SCRIPT = _selection_script()
#: What the wheel's run on the oldest numpy never runs: the tests that start a process (the C
#: compiler and the programs it builds, ``python -m gaitdata``, a shell; the ``spawns_process``
#: marker, set by tests/conftest.py), and these files (the selection script's ``LEFT_OUT``; it
#: chooses among the rest).
OLDEST_NUMPY_LEAVES_OUT = _SELECTION_SCRIPT.LEFT_OUT
#: ``gaitdata/x/y.py`` of an installed file, None outside the runtime (the pipeline, other packages).
_runtime_module = _SELECTION_SCRIPT.runtime_module


def lines_not_executed(data_file: Path) -> dict[str, collections.Counter]:
    """Per runtime module of a coverage measurement, the texts of its executable lines that did not run."""
    import coverage

    cov = coverage.Coverage(data_file=str(data_file), config_file=False)
    cov.load()
    missing = {}
    for path in cov.get_data().measured_files():
        module = _runtime_module(path)
        if module is None:
            continue
        lines = Path(path).read_text(encoding="utf-8").splitlines()
        _, _, _, absent, _ = cov.analysis2(path)
        if absent:
            missing[module] = collections.Counter(lines[n - 1].strip() for n in absent)
    return missing


def unexplained_lines(missing: dict[str, collections.Counter], listed: dict[str, list[str]]) -> dict[str, list[str]]:
    """Lines (module -> texts) that did not run and that the selection does not list as run by no test."""
    out = {}
    for module, counts in sorted(missing.items()):
        extra = counts - collections.Counter(listed.get(module, ()))
        if extra:
            out[module] = sorted(extra.elements())
    return out


def oldest_numpy_run(python: Path, directory: Path, env: dict, tests=None) -> tuple[subprocess.CompletedProcess, Path]:
    """The chosen runtime tests (or ``tests``) on the venv's numpy, serially, under coverage.

    Not the layer test (tests/test_layers.py): a static walk of the checkout's sources that imports no
    gaitdata and no numpy, it asserts the same there as in the outer run, which runs it.
    """
    tests = json.loads(SELECTION.read_text(encoding="utf-8"))["tests"] if tests is None else tests
    rc, data = directory / "coveragerc", directory / "oldest-numpy.coverage"
    rc.write_text(COVERAGE_RC.format(data=data), encoding="utf-8")
    # -n 0: the outer run's workers use the cores already
    run = subprocess.run(
        [str(python), "-m", "coverage", "run", f"--rcfile={rc}", "-m", "pytest", "-q", "-p", "no:cacheprovider",
         "-n", "0", *tests],
        cwd=REPO, capture_output=True, text=True, timeout=1800, env=env,
    )
    return run, data


def unexplained_by_the_selection(data_file: Path) -> dict[str, list[str]]:
    """The runtime lines of a run's coverage that did not run and that tests/runtime/oldest_numpy.json does not list."""
    selection = json.loads(SELECTION.read_text(encoding="utf-8"))
    listed = {module: selection["lines_no_test_executes"].get(module, []) + lines
              for module, lines in selection["lines_only_outside_the_wheel"].items()}
    return unexplained_lines(lines_not_executed(data_file), {**selection["lines_no_test_executes"], **listed})


@pytest.mark.xdist_group("wheel-oldest-numpy")  # the longest test: a worker of its own from the start
def test_runtime_tests_pass_from_the_wheel_alone(run_once, wheel, tmp_path):
    """`pip install` of the wheel (numpy and the light extras) in a clean venv runs the runtime's every line.

    The venv gets the wheel and its light extras with the oldest numpy pyproject.toml claims, and pytest,
    hypothesis, pytest-xdist, ruckig and coverage by `_overlay`, nothing else (so pandas, scipy and
    jsonschema are absent). There,
    against the installed package, run the runtime tests of tests/runtime/
    oldest_numpy.json: together they execute every runtime line that any in-process runtime test
    executes (the model, the planner, the motion services, the controller, the exports, the scenarios,
    OpenSCENARIO, the run checks), each under its test's assertions -- what numpy's version can
    change is what those lines' numpy calls do. The run is measured: a runtime line that did not run
    there and that the file does not list (as executed by no in-process test, or as needing what this
    venv lacks: pandas for ``to_frame``, jsonschema, the pipeline, the checkout) fails this test (new
    code without a chosen test: run scripts/oldest_numpy_selection.py). The other runtime tests, the
    ``spawns_process`` ones (the C compiler, fresh processes, shells) and `OLDEST_NUMPY_LEAVES_OUT`
    run on the lock's numpy in the outer run; the installed command plans once here on the oldest.
    """
    python = _venv(run_once, wheel)
    env = _env(tmp_path, python, _overlay(run_once, "test-tools", TEST_TOOLS))
    _check_venv(python, env, OLDEST_NUMPY)
    run, data = oldest_numpy_run(python, tmp_path, env)
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    unexplained = unexplained_by_the_selection(data)
    assert not unexplained, (
        "runtime lines the chosen tests did not run on the oldest numpy: rerun scripts/oldest_numpy_selection.py "
        f"and commit {SELECTION.name} (a line that needs pandas, jsonschema, the pipeline or the checkout goes "
        f"into its lines_only_outside_the_wheel): {unexplained}")
    out = tmp_path / "walk.csv"
    planned = subprocess.run([str(python.with_name("gaitdata")), "trajectory", "--speed-kmh", "5", "--duration", "1",
                              "--rate", "100", "--out", str(out)], capture_output=True, text=True, cwd=tmp_path,
                             env=env, timeout=300)
    assert planned.returncode == 0 and out.read_text().count("\n") >= 100, planned.stderr


def test_the_oldest_numpy_selection_check_finds_a_line_no_chosen_test_runs(tmp_path):
    """A line missed by the chosen tests fails unless listed; listed ones count by text, as often as listed."""
    missing = {"gaitdata/a.py": collections.Counter({"x = 1": 2, "return y": 1}),
               "gaitdata/b.py": collections.Counter()}
    assert unexplained_lines(missing, {"gaitdata/a.py": ["x = 1", "x = 1", "return y"]}) == {}
    assert unexplained_lines(missing, {"gaitdata/a.py": ["x = 1", "return y"]}) == {"gaitdata/a.py": ["x = 1"]}
    assert unexplained_lines(missing, {}) == {"gaitdata/a.py": ["return y", "x = 1", "x = 1"]}
    assert _runtime_module("/v/site-packages/gaitdata/trajectory/arm.py") == "gaitdata/trajectory/arm.py"
    assert _runtime_module("/v/site-packages/gaitdata/pipeline/export.py") is None
    assert _runtime_module("/v/site-packages/numpy/core.py") is None


def _costs(own: dict, shared: dict, needs: dict):
    return _SELECTION_SCRIPT.Costs(own=own, shared=shared, needs={t: frozenset(n) for t, n in needs.items()})


def test_the_oldest_numpy_selection_is_the_cheapest_cover_where_the_greedy_one_is_not():
    """Two tests sharing a fixture cover the lines for less than the one test of most lines per second.

    The greedy cover takes ``whole`` (4 lines for 9 s beats 2 lines for 1 s plus the 4 s fixture);
    the exact cover pays the fixture once for ``first`` and ``second``: 6 s. When the fixture costs
    more, ``whole`` is the cheapest, and the exact cover takes it.
    """
    per_test = {"whole": {1, 2, 3, 4}, "first": {1, 2}, "second": {3, 4}, "part": {2, 3}}
    needs = {"first": {"fixture"}, "second": {"fixture"}, "part": {"fixture"}}
    costs = _costs({"whole": 9.0, "first": 1.0, "second": 1.0, "part": 0.5}, {"fixture": 4.0}, needs)
    chosen, search = _SELECTION_SCRIPT.choose(per_test, costs, {1, 2, 3, 4})
    assert chosen == ["first", "second"] and search["optimal"]
    assert costs.of(chosen) == pytest.approx(6.0) and costs.of(["whole"]) == pytest.approx(9.0)
    assert _SELECTION_SCRIPT.choose_greedily(per_test, costs, {1, 2, 3, 4}) == ["whole"]
    dear = _costs(costs.own, {"fixture": 8.0}, needs)
    assert _SELECTION_SCRIPT.choose(per_test, dear, {1, 2, 3, 4})[0] == ["whole"]
    # a line no candidate executes is no constraint it could meet: the choice covers what is wanted
    assert _SELECTION_SCRIPT.choose(per_test, costs, {1, 2})[0] == ["first"]


def test_a_line_run_by_the_accident_of_order_is_credited_to_its_own_test_alone(tmp_path):
    """`credited_alone`: a `RUN_ALONE_BY` line counts for its named test only; a stale entry stops the choice."""
    (tmp_path / "m.py").write_text("x = 1\ncache.popitem()\ny = 2\n", encoding="utf-8")
    per_test = {"a": {("gaitdata/m.py", 2), ("gaitdata/m.py", 3)}, "b": {("gaitdata/m.py", 2)}}
    listed = {"gaitdata/m.py": {"cache.popitem()": "b"}}
    credited = _SELECTION_SCRIPT.credited_alone(per_test, tmp_path, listed)
    assert credited == {"a": {("gaitdata/m.py", 3)}, "b": {("gaitdata/m.py", 2)}}
    assert per_test["a"] == {("gaitdata/m.py", 2), ("gaitdata/m.py", 3)}      # the measurement is left as it was
    for stale in ({"gaitdata/m.py": {"cache.clear()": "b"}}, {"gaitdata/m.py": {"cache.popitem()": "c"}}):
        with pytest.raises(SystemExit, match="RUN_ALONE_BY is stale"):
            _SELECTION_SCRIPT.credited_alone(per_test, tmp_path, stale)
    # the packaged list names lines and tests that exist
    owners = {owner for texts in _SELECTION_SCRIPT.RUN_ALONE_BY.values() for owner in texts.values()}
    for module, texts in _SELECTION_SCRIPT.RUN_ALONE_BY.items():
        source = (REPO / "src" / module).read_text(encoding="utf-8").splitlines()
        assert all(sum(line.strip() == text for line in source) == 1 for text in texts), module
    for owner in owners:
        path, name = owner.split("::")
        assert f"def {name}(" in (REPO / path).read_text(encoding="utf-8"), owner


def _probe_costs(tmp_path, probe: str):
    """Run a probe test file (its clock the conftest's ``CLOCK``) under the costs plugin alone; read its costs."""
    (tmp_path / "pytest.ini").write_text("[pytest]\n", encoding="utf-8")
    (tmp_path / "conftest.py").write_text(
        "import oldest_numpy_costs\nCLOCK = [0.0]\noldest_numpy_costs.cpu_seconds = lambda: CLOCK[0]\n",
        encoding="utf-8")
    (tmp_path / "test_probe.py").write_text(probe, encoding="utf-8")
    env = {**os.environ, "PYTHONPATH": str(REPO / "scripts"), "GAITDATA_SELECTION_COSTS": str(tmp_path)}
    # the probe needs pytest and the plugin alone: no other installed plugin is loaded (anyio's imports trio)
    others = [a for name in ("xdist", "anyio", "hypothesispytest", "pytest_cov", "platformdirs")
              for a in ("-p", f"no:{name}")]
    run = subprocess.run([sys.executable, "-m", "pytest", "-q", "-p", "no:cacheprovider", *others,
                          "-p", _SELECTION_SCRIPT.COSTS_PLUGIN, "test_probe.py"],
                         cwd=tmp_path, env=env, capture_output=True, text=True, timeout=120)
    assert run.returncode == 0, run.stdout + run.stderr
    return _SELECTION_SCRIPT.read_costs(tmp_path)


def test_the_selection_costs_count_a_shared_fixture_once_and_apart(tmp_path):
    """scripts/oldest_numpy_costs.py: a module fixture's setup is its own cost, not its first test's; all need it.

    The probe's clock is the plugin's: the fixture advances it by 5 s, each test by 1 s or 2 s, so the
    recorded seconds are exact.
    """
    costs = _probe_costs(tmp_path,
        "import pytest\nfrom conftest import CLOCK\n\n"
        "@pytest.fixture(scope='module')\ndef slow():\n    CLOCK[0] += 5.0\n\n"
        "def test_first(slow):\n    CLOCK[0] += 1.0\n\n"
        "def test_second(slow, tmp_path):\n    CLOCK[0] += 2.0\n\n"
        "def test_third(request):\n    request.getfixturevalue('slow')\n    CLOCK[0] += 0.5\n")
    key = "module|test_probe.py|slow|"
    assert costs.own == {"test_probe.py::test_first": 1.0, "test_probe.py::test_second": 2.0,
                         "test_probe.py::test_third": 0.5}
    assert costs.shared[key] == 5.0 and costs.shared["file|test_probe.py"] == 0.0
    # tmp_path is made by the session's tmp_path_factory: a shared fixture too
    assert costs.needs["test_probe.py::test_first"] == {key, "file|test_probe.py"}
    assert costs.needs["test_probe.py::test_second"] == {key, "file|test_probe.py", "session||tmp_path_factory|"}
    assert costs.of(["test_probe.py::test_second"]) == costs.of(["test_probe.py::test_first"]) + 1.0 == 7.0
    # asked for by request.getfixturevalue, not named in its signature: needed all the same
    assert costs.needs["test_probe.py::test_third"] == {key, "file|test_probe.py"}


def test_the_selection_costs_count_a_run_once_build_in_a_test_as_shared(tmp_path):
    """A ``run_once`` build in a test (`oldest_numpy_costs.record_once`) is a shared cost: its build, needed by readers.

    The test that builds pays its own seconds only; the test that reads the build (cheap in the measurement) needs
    it all the same; a ``run_once`` inside a shared fixture's setup is the fixture's cost, not recorded again.
    """
    costs = _probe_costs(tmp_path,
        "import pytest\nimport oldest_numpy_costs as costs\nfrom conftest import CLOCK\n\n"
        "def once(name, seconds):\n    CLOCK[0] += seconds\n    costs.record_once(name, seconds)\n\n"
        "@pytest.fixture(scope='module')\ndef built():\n    once('inside', 3.0)\n\n"
        "def test_builds():\n    CLOCK[0] += 1.0\n    once('table', 4.0)\n\n"
        "def test_reads(built):\n    CLOCK[0] += 0.5\n    once('table', 0.25)\n")
    assert costs.own == {"test_probe.py::test_builds": 1.0, "test_probe.py::test_reads": 0.5}
    assert costs.shared["once|table"] == 4.0 and "once|inside" not in costs.shared
    assert costs.shared["module|test_probe.py|built|"] == 3.0
    assert "once|table" in costs.needs["test_probe.py::test_builds"] & costs.needs["test_probe.py::test_reads"]
    assert costs.of(["test_probe.py::test_reads"]) == 0.5 + 4.0 + 3.0


def test_the_oldest_numpy_selection_is_of_in_process_runtime_tests():
    """Every chosen test is a runtime test outside `OLDEST_NUMPY_LEAVES_OUT`, named once."""
    tests = json.loads(SELECTION.read_text(encoding="utf-8"))["tests"]
    assert tests and len(set(tests)) == len(tests)
    for test in tests:
        path = test.split("::", 1)[0]
        assert path.startswith("tests/runtime/") and path not in OLDEST_NUMPY_LEAVES_OUT
        assert (REPO / path).is_file(), test


def test_the_oldest_numpy_leaves_out_only_the_tests_that_start_a_process(process_rule, tmp_path):
    """The ``spawns_process`` rule: a test starting a process directly, by a helper, a fixture or ``cc`` is marked.

    An in-process test is not, also in a file whose other tests start processes.
    """
    probe = tmp_path / "test_probe.py"
    probe.write_text(
        "import subprocess\nimport pytest\n\n"
        "def _helper():\n    return subprocess.run(['true'])\n\n"
        "@pytest.fixture\ndef started():\n    return [_helper]\n\n"
        "def test_direct():\n    subprocess.Popen(['true'])\n\n"
        "def test_by_helper():\n    _helper()\n\n"
        "def test_by_fixture(started):\n    pass\n\n"
        "def test_in_process(model):\n    model.params(1.2)\n", encoding="utf-8")
    fixtures = {"test_direct": [], "test_by_helper": [], "test_by_fixture": ["started"], "test_in_process": ["model"]}
    assert [t for t, f in fixtures.items() if process_rule(probe, t, f)] == ["test_direct", "test_by_helper",
                                                                             "test_by_fixture"]
    assert process_rule(probe, "test_in_process", ["model", "cc"])
    runtime = REPO / "tests" / "runtime"
    cli = runtime / "cli" / "test_trajectory.py"
    assert process_rule(cli, "test_cli_writes_the_contract_columns", ["cli_runs"])
    assert not process_rule(cli, "test_cli_refuses_run_below_its_domain_and_negative_shoulder_factor",
                            ["model", "capsys", "tmp_path"])
    assert not process_rule(runtime / "test_controller.py", "test_stop_follows_the_safe_stop_the_planner_plans",
                            ["model", "table"])


def test_the_installed_commands_work_from_the_wheel_with_the_locks_numpy(run_once, wheel, tmp_path):
    """The wheel installed, with the lock's numpy (no pipeline): the console script answers from the packaged files.

    The oldest numpy's venv with the lock's numpy first on its path (`_overlay`: this environment's, which
    the wheel's requirement admits): ``gaitdata params`` (the packaged coefficients), ``scenario list``
    (the packaged presets), ``validate`` of the packaged JSON (structure and hash: no jsonschema here),
    and a pipeline command that says in one line what it needs.
    """
    with zipfile.ZipFile(wheel) as archive:
        requires = [Requirement(line.split(":", 1)[1]) for line in archive.read(
            next(n for n in archive.namelist() if n.endswith(".dist-info/METADATA"))).decode().splitlines()
            if line.startswith("Requires-Dist:")]
    (numpy,) = [r for r in requires if r.name == "numpy" and r.marker is None]
    assert numpy.specifier.contains(lock_numpy().split("==")[1]), (numpy, lock_numpy())
    python = _venv(run_once, wheel)
    env = _env(tmp_path, python, _overlay(run_once, "lock-numpy", ["numpy"]))
    _check_venv(python, env, lock_numpy())

    def gaitdata(*args: str) -> subprocess.CompletedProcess:
        return subprocess.run([str(python.with_name("gaitdata")), *args], capture_output=True, text=True,
                              cwd=tmp_path, env=env, timeout=120)

    params = gaitdata("params", "--speed", "1.2", "--model", "yi2013", "--json")
    assert params.returncode == 0, params.stderr
    assert json.loads(params.stdout)["values"]["step_length_m"] == pytest.approx(0.0067 * 1.44 + 0.2306 * 1.2 + 0.3243)
    listing = gaitdata("scenario", "list")
    assert listing.returncode == 0 and "euroncap-cpna" in listing.stdout, listing.stderr
    packaged = subprocess.run([str(python), "-c", "import gaitdata; print(gaitdata.document.default_path())"],
                              capture_output=True, text=True, env=env, cwd=tmp_path, timeout=60).stdout.strip()
    assert "site-packages" in packaged and "_fitted" in packaged
    checked = gaitdata("validate", packaged)
    assert checked.returncode == 0 and "structure and hash checked" in checked.stdout, checked.stderr
    pipeline = gaitdata("export")
    assert pipeline.returncode == 1 and pipeline.stderr.startswith("gaitdata: error: ") and \
        len(pipeline.stderr.strip().splitlines()) == 1, pipeline.stderr
