"""Every command the report prints runs and succeeds: each ``<code>gaitdata ...</code>`` of every page of the build.

A command with options is run as printed (in a temporary directory, so that its ``--out`` files land
there); the bare name of a command (``gaitdata params``, said in a sentence) is run with ``--help``,
which fails for a command that does not exist.
"""

from __future__ import annotations

import html
import re
import shlex

import pytest

from gaitdata.pipeline.report import browser

#: A command as the pages print it: gaitdata, a command name, then its options.
COMMAND = re.compile(r"<code>(gaitdata [a-z][^<]*)</code>")


def printed_commands(build_dir) -> dict[str, list[str]]:
    """Command line -> the pages that print it, over every page of the build."""
    found: dict[str, list[str]] = {}
    for page in browser.report_pages(build_dir):
        for text in COMMAND.findall(page.read_text(encoding="utf-8")):
            line = " ".join(html.unescape(text).split())
            found.setdefault(line, []).append(str(page.relative_to(build_dir)))
    return found


@pytest.fixture(scope="module")
def commands(build):
    return printed_commands(build.build_dir)


def test_the_pages_print_commands_to_run(commands):
    """The index, the presets page and the notebook pages print commands, with options, for each preset."""
    from gaitdata.scenarios import presets

    pages = {page for where in commands.values() for page in where}
    assert {"index.html", "presets.html", "explorer.html"} <= pages
    for preset in presets():
        assert f"gaitdata scenario show {preset.name}" in commands
    assert not [line for line in commands if re.search(r"\[|\bNAME\b|\bFILE\b| P | H | V | M$", line)]


def _run(line: str, tmp_path, monkeypatch, capsys) -> tuple[int, str]:
    from gaitdata import cli

    args = shlex.split(line)[1:]
    if len(args) == 1:  # the name of a command, said in a sentence
        args.append("--help")
    monkeypatch.chdir(tmp_path)
    capsys.readouterr()
    try:
        status = cli.main(args)
    except SystemExit as exc:  # --help
        status = exc.code
    return status, capsys.readouterr().err


def test_every_printed_command_succeeds(commands, tmp_path, monkeypatch, capsys):
    """Each command printed on any page exits 0 (run in a temporary directory)."""
    failed = {}
    for number, line in enumerate(sorted(commands)):
        if line.startswith("gaitdata reproduce "):  # the build this test reads is that run (conftest.py)
            pytest.fail(f"{line}: a page prints a reproduce run with options; the report test cannot run it")
        work = tmp_path / f"command{number}"
        work.mkdir()
        status, err = _run(line, work, monkeypatch, capsys)
        if status != 0:
            failed[line] = (commands[line], err.strip()[-300:])
    assert failed == {}
    assert len(commands) >= 20
