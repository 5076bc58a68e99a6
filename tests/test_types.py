"""mypy over the runtime passes with the configuration in pyproject.toml (strict on the public API's face)."""

from __future__ import annotations

import shutil
import subprocess
import sys
import tomllib
from pathlib import Path

REPO = Path(__file__).resolve().parents[1]


def test_mypy_passes_on_the_runtime():
    """`mypy` (installed with the test extra) finds nothing in the files pyproject's [tool.mypy] names."""
    mypy = shutil.which("mypy", path=str(Path(sys.executable).parent)) or shutil.which("mypy")
    assert mypy, "mypy is part of the test extra: pip install -e '.[test]'"
    result = subprocess.run([mypy, "--no-incremental", "--cache-dir=/dev/null", "--no-error-summary"], cwd=REPO,
                            capture_output=True, text=True, timeout=600)
    assert result.returncode == 0, result.stdout[-4000:] + result.stderr[-2000:]


def test_the_public_face_is_checked_strictly():
    """The package face and the error types are among the strict modules, and the strict flags are the strict ones."""
    overrides = tomllib.loads((REPO / "pyproject.toml").read_text(encoding="utf-8"))["tool"]["mypy"]["overrides"]
    strict = [o for o in overrides if o.get("disallow_untyped_defs")]
    assert strict and {"gaitdata", "gaitdata.errors"} <= set(strict[0]["module"])
    assert all(strict[0].get(flag) for flag in ("disallow_incomplete_defs", "check_untyped_defs", "warn_return_any"))
    lenient = [o for o in overrides if o.get("ignore_errors")]
    assert not set(strict[0]["module"]) & {m for o in lenient for m in o["module"]}
