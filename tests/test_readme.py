"""The README's tour runs as written: its python blocks and its `$ gaitdata ...` lines."""

from __future__ import annotations

import ast
import contextlib
import io
import os
import re
import shlex
import subprocess
import sys
import tokenize
from pathlib import Path

import pytest

REPO = Path(__file__).resolve().parents[1]
README = (REPO / "README.md").read_text(encoding="utf-8")


def _blocks(language: str) -> list[str]:
    return re.findall(rf"```{language}\n(.*?)```", README, flags=re.S)


def _stated(line: str) -> tuple[str, object] | None:
    """What a line's trailing comment says it gives: ``("value", literal)`` (``# 'refit'``), ``("printed", text)``
    (``# 0.0 0.0: standing``: the text before the colon), or None.
    """
    comments = [t.string for t in tokenize.generate_tokens(io.StringIO(line).readline) if t.type == tokenize.COMMENT]
    if not comments:
        return None
    text = comments[-1].lstrip("#").strip()
    try:
        return "value", ast.literal_eval(text)
    except (ValueError, SyntaxError):
        return ("printed", text.split(":")[0].strip()) if ":" in text else None


def _run_as_written(block: str, where: str) -> int:
    """Run a block statement by statement; check what each bare expression or print says it gives.

    ``expr  # <literal>`` must evaluate to the literal; ``print(...)  # <text>: why`` must print the
    text before the colon. Returns how many such statements were checked.
    """
    namespace: dict = {}
    checked = 0
    lines = block.splitlines()
    for statement in ast.parse(block).body:
        source = ast.get_source_segment(block, statement)
        stated = _stated(lines[statement.end_lineno - 1]) if isinstance(statement, ast.Expr) else None
        printing = isinstance(statement.value, ast.Call) and getattr(statement.value.func, "id", None) == "print" \
            if stated else False
        if stated and stated[0] == "printed" and printing:
            out = io.StringIO()
            with contextlib.redirect_stdout(out):
                exec(compile(source, where, "exec"), namespace)
            assert out.getvalue().strip() == stated[1], (source, out.getvalue())
            checked += 1
        elif stated and stated[0] == "value":
            assert eval(compile(source, where, "eval"), namespace) == stated[1], source
            checked += 1
        else:
            exec(compile(source, where, "exec"), namespace)
    return checked


def test_readme_python_blocks_run(tmp_path, monkeypatch):
    """Each ```python block of the README runs (in a scratch directory) and gives what its comments say.

    ``p.provenance["step_length_m"]  # 'refit'`` is checked to be ``'refit'``; ``print(...)  # 0.0 0.0:
    standing`` to print ``0.0 0.0``.
    """
    monkeypatch.chdir(tmp_path)
    blocks = _blocks("python")
    assert blocks, "the README has no python example"
    checked = sum(_run_as_written(block, "README.md") for block in blocks)
    assert checked >= 2  # the provenance and the controller's standing pose


def _tour_commands() -> list[str]:
    commands = []
    for block in _blocks("console"):
        for line in block.splitlines():
            if line.startswith("$ "):
                commands.append(line[2:].split("  #")[0].strip())
    return commands


def test_docs_python_blocks_run(tmp_path, monkeypatch):
    """Each ```python block of docs/*.md runs without error (in a scratch directory)."""
    monkeypatch.chdir(tmp_path)
    pages = sorted((REPO / "docs").glob("*.md"))
    assert pages, "docs/ has no page"
    for page in pages:
        for block in re.findall(r"```python\n(.*?)```", page.read_text(encoding="utf-8"), flags=re.S):
            _run_as_written(block, str(page))


#: Tour commands run through the shell and the console script, as a reader runs them: the line that checks the
#: shipped file (``validate``), whose own process also imports jsonschema the cheaper way (`main` called in-process
#: keeps the caller's jsonschema, 2.4 CPU-s to import), and any line with shell syntax.
IN_A_SHELL = frozenset({"validate"})
#: What a line needs the shell for (a redirect, a pipe, a variable, a sequence).
SHELL_SYNTAX = re.compile(r"[|&;<>$`]")


def _run_in_process(words: list[str]) -> tuple[int, str]:
    """``main(words)`` (the console script's entry point) in this process: its exit status and stderr."""
    from gaitdata.cli import main

    err = io.StringIO()
    with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(err):
        try:
            status = main(words)
        except SystemExit as exc:  # argparse's own usage errors
            status = exc.code if isinstance(exc.code, int) else 2
    return status, err.getvalue()


#: The tour's `gaitdata audit` is the audit tests/pipeline/audit/test_findings.py computes (`run_audit()`, kept per
#: process by `findings._compute`): the tour runs on that file's worker (its xdist group, tests/conftest.py), so the
#: audit (1.4-3.5 CPU-s) is computed once per run, not once on each of two workers.
AUDIT_GROUP = "tests/pipeline/audit/test_findings.py"


@pytest.mark.xdist_group(AUDIT_GROUP)
def test_readme_tour_commands_run(tmp_path, monkeypatch):
    """Each `$ gaitdata ...` line of the README's console blocks exits 0, in order, in one scratch directory.

    The `gaitdata` lines run in this process through `main` (what the console script calls), except `IN_A_SHELL`:
    the console script and the shell run at least one line as a reader would, and every line with shell syntax.
    """
    commands = _tour_commands()
    assert any(c.startswith("gaitdata ") for c in commands)
    env = dict(os.environ, PATH=str(Path(sys.executable).parent) + os.pathsep + os.environ.get("PATH", ""))
    monkeypatch.chdir(tmp_path)
    through_the_shell = 0
    for command in commands:
        command = command.replace("data/fitted/", str(REPO / "data" / "fitted") + "/")
        words = shlex.split(command)
        if words[0] == "gaitdata" and words[1] in ("reproduce", "export"):
            continue  # the long pipeline jobs have tests of their own
        if words[0] == "gaitdata" and words[1] not in IN_A_SHELL and not SHELL_SYNTAX.search(command):
            status, err = _run_in_process(words[1:])
        else:
            result = subprocess.run(command, shell=True, cwd=tmp_path, env=env, capture_output=True, text=True,
                                    timeout=300)
            status, err = result.returncode, result.stderr
            through_the_shell += words[0] == "gaitdata"
        assert status == 0, f"{command}: {err[-2000:]}"
    assert through_the_shell >= 1  # the console script itself, on the PATH beside this interpreter


def test_the_tour_writes_an_osi_trace_and_checks_a_run():
    """Issue 19: the tour writes an OSI trace and checks a run (`scenario check`, which exits 0 on PASS)."""
    commands = _tour_commands()
    assert any("--osi-trace" in c or c.split()[-1].endswith((".osi", ".mcap")) for c in commands)
    assert any(c.startswith("gaitdata scenario check ") for c in commands)
