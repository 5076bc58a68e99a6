"""The built wheel carries the coefficient JSON; the library works from it alone, on the lock's and the oldest numpy.

The wheel is built once per test run (`run_once`, shared by the xdist workers), and so is each venv.
"""

from __future__ import annotations

import json
import re
import subprocess
import sys
import tomllib
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]
LOCK = REPO / "requirements.lock"
#: What the venv gets besides the wheel (pinned by the lock): the test runner, nothing of the pipeline;
#: ruckig, the controller limiter's reference in the tests.
TEST_TOOLS = ("pytest", "hypothesis", "pytest-xdist", "ruckig")


def oldest_numpy() -> str:
    """``numpy==X.Y.*`` of the floor that pyproject.toml claims (``numpy>=X.Y``)."""
    dependencies = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["project"]["dependencies"]
    (floor,) = [m.group(1) for d in dependencies if (m := re.fullmatch(r"numpy>=(\d+\.\d+)(\.\d+)?", d))]
    return f"numpy=={floor}.*"


#: numpy of each venv: the lock's version, and the oldest the project claims (a wheel exists for it on 3.11).
NUMPY = {"lock": None, "oldest": oldest_numpy()}


@pytest.fixture(scope="session")
def wheel(run_once) -> Path:
    def make(out: Path) -> Path:
        result = subprocess.run(
            [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(REPO)],
            capture_output=True, text=True, timeout=300,
        )
        assert result.returncode == 0, result.stderr
        (path,) = out.glob("gaitdata-*.whl")
        return path

    return run_once("wheel", make)


def _constraints(directory: Path, numpy: str | None) -> Path:
    """The lock as pip constraints; for another numpy, the lock without its numpy line."""
    if numpy is None:
        return LOCK
    lines = [line for line in LOCK.read_text(encoding="utf-8").splitlines()
             if not line.lower().startswith("numpy==")]
    path = directory / "constraints.txt"
    path.write_text("\n".join(lines) + "\n", encoding="utf-8")
    return path


def _venv(run_once, wheel: Path, which: str) -> Path:
    """A clean venv with the wheel (numpy and its light extras, none of the pipeline) and the test tools; its python."""

    def make(directory: Path) -> Path:
        venv = directory / "venv"
        subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
        python = venv / "bin" / "python"
        numpy = [NUMPY[which]] if NUMPY[which] else []
        install = subprocess.run(
            [str(python), "-m", "pip", "install", "-q", "--disable-pip-version-check",
             # the runtime's light optional extras (defusedxml; the OSI bindings): no pandas, scipy or jsonschema
             "-c", str(_constraints(directory, NUMPY[which])), f"{wheel}[xosc,osi]", *numpy, *TEST_TOOLS],
            capture_output=True, text=True, timeout=900,
        )
        assert install.returncode == 0, install.stderr[-3000:]
        return python

    return run_once(f"venv-{which}", make)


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


def _check_venv(python: Path, which: str) -> None:
    """The venv has the numpy it was made for and none of the pipeline's libraries."""
    probe = ("import importlib.util as u, numpy; print(numpy.__version__); "
             "print([m for m in ('pandas', 'scipy', 'jsonschema', 'matplotlib') if u.find_spec(m)])")
    found = subprocess.run([str(python), "-c", probe], capture_output=True, text=True, timeout=60)
    version, absent = found.stdout.split()[0], found.stdout.split("\n", 1)[1].strip()
    assert absent == "[]", found.stdout
    wanted = NUMPY[which] or next(line for line in LOCK.read_text().splitlines() if line.startswith("numpy=="))
    assert version.startswith(wanted.split("==")[1].rstrip("*")), (version, wanted)


#: What the wheel's run on the oldest numpy leaves out: the tests that start a process (the C
#: compiler and the programs it builds, ``python -m gaitdata``, a shell; the ``spawns_process``
#: marker, set by tests/conftest.py), and these files.
OLDEST_NUMPY_LEAVES_OUT = (
    "tests/runtime/test_wheel.py",
    # MDF4 logs need asammdf, which needs pandas: the full suite runs this one
    "tests/runtime/runcheck/test_mdf4.py",
)


@pytest.mark.xdist_group("wheel-oldest-numpy")  # the longest test: a worker of its own from the start
def test_runtime_tests_pass_from_the_wheel_alone(run_once, wheel, tmp_path):
    """`pip install` of the wheel (numpy and the light extras) in a clean venv runs every in-process runtime test.

    The venv gets the wheel, pytest, hypothesis, pytest-xdist and ruckig and nothing else (so pandas,
    scipy and jsonschema are absent), with the oldest numpy pyproject.toml claims. There, against the
    installed package, run the layer test and every runtime test that works in-process: the model,
    the planner, the motion services, the controller, the exports (the C sources as text, the
    tables, OSI), the scenarios, OpenSCENARIO and the run checks -- all the code numpy runs. Left out
    (`OLDEST_NUMPY_LEAVES_OUT`, and the ``spawns_process`` tests) is what numpy does not change: the
    C compiler and the generated programs' runs (sanitizers included), the command line's start-up
    and exit codes in fresh processes, shell redirections; the outer run runs those on the lock's
    numpy, and the installed command plans once here on the oldest (below).
    """
    python = _venv(run_once, wheel, "oldest")
    _check_venv(python, "oldest")
    deselected = [argument for name in OLDEST_NUMPY_LEAVES_OUT for argument in ("--deselect", name)]
    env = {"PATH": f"{python.parent}:/usr/bin:/bin", "HOME": str(tmp_path)}
    run = subprocess.run(
        [str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/runtime", "tests/test_layers.py",
         "-m", "not spawns_process", *deselected],
        cwd=REPO, capture_output=True, text=True, timeout=1800, env=env,
    )
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
    out = tmp_path / "walk.csv"
    planned = subprocess.run([str(python.with_name("gaitdata")), "trajectory", "--speed-kmh", "5", "--duration", "1",
                              "--rate", "100", "--out", str(out)], capture_output=True, text=True, cwd=tmp_path,
                             env=env, timeout=300)
    assert planned.returncode == 0 and out.read_text().count("\n") >= 100, planned.stderr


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
    """The wheel installed with the lock's numpy (no pipeline): the console script answers from the packaged files.

    ``gaitdata params`` (the packaged coefficients), ``scenario list`` (the packaged presets),
    ``validate`` of the packaged JSON (structure and hash: no jsonschema here), and a pipeline command
    that says in one line what it needs.
    """
    python = _venv(run_once, wheel, "lock")
    _check_venv(python, "lock")
    env = {"PATH": f"{python.parent}:/usr/bin:/bin", "HOME": str(tmp_path)}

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
