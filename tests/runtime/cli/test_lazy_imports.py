"""What each entry point imports: `gaitdata params` needs neither the planner nor the pipeline; the face is lazy."""

from __future__ import annotations

import ast
import json
import subprocess
import sys
from pathlib import Path

import gaitdata
from gaitdata import cli
from gaitdata.cli import commands

SRC = Path(__file__).resolve().parents[3] / "src" / "gaitdata"
#: The modules `import gaitdata` and `GaitModel.load()` need (the model, the file's checks, their tables).
FACE_MODULES = {"gaitdata", "gaitdata._version", "gaitdata.errors", "gaitdata.model", "gaitdata.results",
                "gaitdata.document", "gaitdata._structure", "gaitdata._checks", "gaitdata.parameters",
                "gaitdata.scaling", "gaitdata.extrapolation"}


def _modules_after(code: str) -> set[str]:
    """Modules loaded in a fresh interpreter after ``code`` (numpy imported first)."""
    probe = f"import sys, json, numpy\n{code}\nprint(json.dumps(sorted(sys.modules)))"
    result = subprocess.run([sys.executable, "-c", probe], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    return set(json.loads(result.stdout.splitlines()[-1]))


def test_params_imports_neither_the_planner_nor_the_pipeline():
    """`gaitdata params` loads its own command module, the model and its tables: no planner, pipeline or pandas."""
    loaded = _modules_after("from gaitdata.cli import main\nmain(['params', '--speed', '1.2', '--json'])")
    ours = {m for m in loaded if m.startswith("gaitdata")}
    allowed = {"gaitdata.cli", "gaitdata.cli.commands", "gaitdata.cli._warnings", "gaitdata.cli.params",
               "gaitdata.cli._args", "gaitdata._atomic"}
    assert ours <= FACE_MODULES | allowed, sorted(ours - FACE_MODULES)
    assert not {m for m in loaded if m.split(".")[0] in ("pandas", "scipy", "jsonschema", "matplotlib")}


def test_import_and_load_need_no_planner():
    """`import gaitdata` and `GaitModel.load()` import the model and the file's checks alone."""
    loaded = _modules_after("import gaitdata\ngaitdata.GaitModel.load()")
    assert {m for m in loaded if m.startswith("gaitdata")} <= FACE_MODULES
    # importlib.resources (and the zipfile, tempfile, shutil it brings) is not needed to find the file
    assert "importlib.resources" not in loaded


def test_loading_the_packaged_file_imports_neither_the_checks_nor_openssl(tmp_path):
    """The packaged file (the release's bytes) is only parsed: no `_structure`, no hashlib; another file needs both."""
    loaded = _modules_after("import gaitdata\ngaitdata.GaitModel.load()")
    assert not {"gaitdata._structure", "hashlib", "_hashlib"} & loaded
    copy = tmp_path / "copy.json"
    copy.write_bytes(gaitdata.document.default_path().read_bytes() + b"\n")   # the same document, other bytes
    loaded = _modules_after(f"import gaitdata\ngaitdata.GaitModel.load({str(copy)!r})")
    assert {"gaitdata._structure", "hashlib"} <= loaded


def test_the_face_imports_the_planner_when_asked():
    """The planner's names and the sub-packages are the face's attributes, imported on first use."""
    loaded = _modules_after("import gaitdata\nassert gaitdata.plan_trajectory is gaitdata.trajectory.plan_trajectory")
    assert "gaitdata.trajectory.evaluate" in loaded
    from gaitdata import Trajectory, plan_trajectory  # noqa: F401
    for name in gaitdata.__all__:
        assert getattr(gaitdata, name) is not None, name
    assert {"plan_trajectory", "trajectory", "GaitModel"} <= set(dir(gaitdata))
    try:
        gaitdata.no_such_name  # noqa: B018
    except AttributeError as exc:
        assert "no_such_name" in str(exc)
    else:
        raise AssertionError("an unknown attribute of the face must raise AttributeError")


def test_each_command_builds_alone_and_all_together():
    """`build_parser(command=...)` holds that command; `build_parser()` every command of the table."""
    def names(parser) -> list[str]:
        (action,) = [a for a in parser._actions if a.dest == "command"]  # argparse keeps its sub-parsers here
        return list(action.choices)

    every = [*commands.RUNTIME_COMMANDS, *commands.PIPELINE_COMMANDS]
    assert names(cli.build_parser()) == every
    for name in every:
        assert names(cli.build_parser(command=name)) == [name]
    assert cli.PIPELINE_COMMANDS is commands.PIPELINE_COMMANDS


def test_command_of_finds_the_first_word():
    """The command is the first word that is not an option; unknown words and bare options give None."""
    assert commands.command_of(["params", "--speed", "1"]) == "params"
    assert commands.command_of(["--version"]) is None
    assert commands.command_of(["-h"]) is None
    assert commands.command_of(["nope", "params"]) is None
    assert commands.command_of(["reproduce", "--only", "audit"]) == "reproduce"


def test_pipeline_commands_read_the_runtime_table_without_a_circle():
    """pipeline/cli.py takes the names from gaitdata.cli.commands, which imports nothing of the package."""
    def imported(path: Path) -> set[str]:
        tree = ast.parse(path.read_text(encoding="utf-8"))
        return {("." * n.level) + (n.module or "") for n in ast.walk(tree) if isinstance(n, ast.ImportFrom)}

    assert imported(SRC / "pipeline" / "cli.py") & {"..cli", "...cli"} == set()
    assert "..cli.commands" in imported(SRC / "pipeline" / "cli.py")
    assert not [m for m in imported(SRC / "cli" / "commands.py") if m.startswith(".") or m.startswith("gaitdata")]


def test_help_lists_every_command():
    """`gaitdata --help` lists the runtime's and the pipeline's commands with their help."""
    result = subprocess.run([sys.executable, "-m", "gaitdata", "--help"], capture_output=True, text=True, timeout=120)
    assert result.returncode == 0, result.stderr
    for name in [*commands.RUNTIME_COMMANDS, *commands.PIPELINE_COMMANDS]:
        assert name in result.stdout
    assert commands.PIPELINE_COMMANDS["verify-raw"] in " ".join(result.stdout.split())
