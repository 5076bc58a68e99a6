"""The built wheel carries the coefficient JSON, and the library works from it alone."""

from __future__ import annotations

import json
import subprocess
import sys
import zipfile
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[2]


@pytest.fixture(scope="module")
def wheel(tmp_path_factory) -> Path:
    out = tmp_path_factory.mktemp("wheel")
    result = subprocess.run(
        [sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(out), str(REPO)],
        capture_output=True, text=True, timeout=300,
    )
    assert result.returncode == 0, result.stderr
    (path,) = out.glob("gaitdata-*.whl")
    return path


def test_wheel_contains_the_packaged_json_and_schema(wheel):
    """gaitdata/_fitted holds the same bytes as data/fitted."""
    with zipfile.ZipFile(wheel) as archive:
        for name in ("gaitdata-coefficients.json", "gaitdata-coefficients.schema.json", "gaitdata-scenarios.json"):
            packaged = archive.read(f"gaitdata/_fitted/{name}")
            assert packaged == (REPO / "data" / "fitted" / name).read_bytes()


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


def test_runtime_tests_pass_from_the_wheel_alone(wheel, tmp_path):
    """`pip install` of the wheel (numpy only, no extras) in a clean venv runs every runtime test.

    The venv gets the wheel, pytest, hypothesis and ruckig (the controller limiter's reference in
    the tests) and nothing else (so pandas, scipy and jsonschema are absent); the runtime tests and
    the layer test run there against the installed package.
    """
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", str(venv)], check=True, timeout=300)
    python = venv / "bin" / "python"
    lock = REPO / "requirements.lock"
    install = subprocess.run(
        # the runtime's light optional extras (defusedxml; the OSI bindings): no pandas, scipy or jsonschema;
        # ruckig, the controller limiter's reference in the tests
        [str(python), "-m", "pip", "install", "-q", "-c", str(lock), f"{wheel}[xosc,osi]", "pytest", "hypothesis",
         "ruckig"],
        capture_output=True, text=True, timeout=900,
    )
    assert install.returncode == 0, install.stderr[-3000:]
    absent = subprocess.run([str(python), "-c", "import importlib.util as u; "
                             "print([m for m in ('pandas', 'scipy', 'jsonschema', 'matplotlib') if u.find_spec(m)])"],
                            capture_output=True, text=True, timeout=60)
    assert absent.stdout.strip() == "[]", absent.stdout
    run = subprocess.run(
        [str(python), "-m", "pytest", "-q", "-p", "no:cacheprovider", "tests/runtime", "tests/test_layers.py",
         "--deselect", "tests/runtime/test_wheel.py",
         # MDF4 logs need asammdf, which needs pandas: the full suite runs this one
         "--deselect", "tests/runtime/runcheck/test_mdf4.py"],
        cwd=REPO, capture_output=True, text=True, timeout=1800,
        env={"PATH": f"{venv / 'bin'}:/usr/bin:/bin", "HOME": str(tmp_path)},
    )
    assert run.returncode == 0, run.stdout[-4000:] + run.stderr[-2000:]
