"""`gaitdata reproduce` never deletes what it did not write, cleans up after dead runs, and answers
an interrupt as an interrupt (issue 8, items 1, 10, 11, 13).

The destructive cases run against a stand-in repository in a temporary directory
(``GAITDATA_ROOT``); the real repository root is only ever passed to the check itself.
"""

from __future__ import annotations

import os
import shutil
import signal
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import pytest

from gaitdata import cli
from gaitdata.errors import ReproduceError
from gaitdata.pipeline import paths
from gaitdata.pipeline.report import build_directory, reproduce
from gaitdata.pipeline.report.figures import style

REPO = paths.repo_root()


def notebook(path: Path, *cells: str) -> Path:
    """A notebook of a title and ``cells`` written to ``path``.

    nbformat is imported here, not with the module: it imports jsonschema, whose IRI grammar is ~2.4 CPU-s that
    every pytest-xdist worker would pay while collecting.
    """
    import nbformat
    from nbformat.v4 import new_code_cell, new_markdown_cell, new_notebook

    nb = new_notebook(cells=[new_markdown_cell("# tiny"), *(new_code_cell(c) for c in cells)])
    nb.metadata["kernelspec"] = {"name": "python3", "display_name": "Python 3", "language": "python"}
    path.parent.mkdir(parents=True, exist_ok=True)
    nbformat.write(nb, path)
    return path


def snapshot(directory: Path) -> dict[str, bytes]:
    return {str(p.relative_to(directory)): p.read_bytes() if p.is_file() else b"<dir>"
            for p in sorted(directory.rglob("*"))}


def dead_pid() -> int:
    """The pid of a process that has exited (and been reaped)."""
    child = subprocess.Popen([sys.executable, "-c", "pass"])
    child.wait()
    return child.pid


@pytest.fixture
def stand_in_repo(tmp_path, monkeypatch):
    """A repository stand-in: data (linked), .git, a source file and one tiny notebook."""
    root = tmp_path / "repo"
    (root / ".git").mkdir(parents=True)
    (root / ".git" / "HEAD").write_text("ref: refs/heads/main\n")
    (root / "data").symlink_to(REPO / "data")
    (root / "README.md").write_text("keep me\n")
    notebook(root / "notebooks" / "slope_check.ipynb", "x = 1")
    monkeypatch.setenv("GAITDATA_ROOT", str(root))
    return root


# -- which directory may be replaced ------------------------------------------------------------

@pytest.mark.parametrize("where", ["root", "parent", "data", "data/raw", "git"])
def test_the_repository_its_parents_data_and_git_are_never_replaced(where):
    target = {"root": REPO, "parent": REPO.parent, "data": REPO / "data", "data/raw": REPO / "data" / "raw",
              "git": REPO / ".git"}[where]
    with pytest.raises(ReproduceError, match="build directory .* reproduce"):
        build_directory.check_replaceable(target, repo_root=REPO)


def test_a_directory_holding_a_file_is_refused_and_left_alone(tmp_path):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "notes.txt").write_text("my notes\n")
    before = snapshot(tmp_path)
    with pytest.raises(ReproduceError, match=r"holds files that gaitdata reproduce did not write \(no \.gaitdata"):
        build_directory.check_replaceable(target, repo_root=REPO)
    assert snapshot(tmp_path) == before


def test_new_empty_and_marked_builds_may_be_replaced(tmp_path):
    """A new, an empty and a marked build directory may be replaced."""
    build_directory.check_replaceable(tmp_path / "new", repo_root=REPO)
    (tmp_path / "empty").mkdir()
    build_directory.check_replaceable(tmp_path / "empty", repo_root=REPO)
    marked = tmp_path / "marked"
    (marked / "tables").mkdir(parents=True)
    build_directory.write_marker(marked)
    build_directory.check_replaceable(marked, repo_root=REPO)


def test_a_directory_that_looks_like_an_older_build_is_never_replaced(tmp_path):
    """Issue 16 item 17: an "older build" (its entries and index signature) holding a user's notebook is refused.

    Only a build with the marker may be replaced: a look-alike can hold anything a person put there.
    """
    legacy = tmp_path / "legacy"
    (legacy / "notebooks").mkdir(parents=True)
    (legacy / "notebooks" / "my_analysis.ipynb").write_text('{"cells": []}')
    (legacy / "index.html").write_text("<p>Written by <code>gaitdata reproduce</code> (gaitdata 0.2.0).</p>")
    before = snapshot(tmp_path)
    with pytest.raises(ReproduceError, match="did not write"):
        build_directory.check_replaceable(legacy, repo_root=REPO)
    assert snapshot(tmp_path) == before


def test_a_file_is_not_a_build_directory(tmp_path):
    (tmp_path / "file").write_text("x")
    with pytest.raises(ReproduceError, match="is not a directory"):
        build_directory.check_replaceable(tmp_path / "file", repo_root=REPO)


def test_reproduce_into_the_repository_root_refuses_and_deletes_nothing(stand_in_repo):
    before = snapshot(stand_in_repo / "notebooks") | {"README.md": (stand_in_repo / "README.md").read_bytes()}
    listing = sorted(p.name for p in stand_in_repo.iterdir())
    with pytest.raises(ReproduceError, match="is the repository or contains it"):
        reproduce.run_notebooks(build_dir=stand_in_repo, export=False, warm_modules=(), echo=lambda line: None)
    assert sorted(p.name for p in stand_in_repo.iterdir()) == listing
    assert (stand_in_repo / ".git" / "HEAD").is_file()
    assert snapshot(stand_in_repo / "notebooks") | {"README.md": (stand_in_repo / "README.md").read_bytes()} == before
    assert not [p for p in stand_in_repo.parent.iterdir() if "staging" in p.name]


def test_cli_refuses_a_directory_with_a_file_in_one_line(tmp_path, capsys):
    target = tmp_path / "mine"
    target.mkdir()
    (target / "keep.txt").write_text("keep\n")
    assert cli.main(["reproduce", "--build-dir", str(target), "--no-export"]) == 1
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and err[0].startswith("gaitdata: error: build directory") and "did not write" in err[0]
    assert sorted(p.name for p in target.iterdir()) == ["keep.txt"]
    assert not [p for p in tmp_path.iterdir() if "staging" in p.name]


# -- leftovers of dead runs ---------------------------------------------------------------------

def test_leftovers_of_dead_runs_are_removed_and_nothing_else(tmp_path, monkeypatch):
    temp = tmp_path / "tmp"
    temp.mkdir()
    monkeypatch.setattr("tempfile.tempdir", str(temp))
    final = tmp_path / "build"
    dead, alive = dead_pid(), os.getpid()
    stale = [tmp_path / f".build-staging-{dead}-abcd1234", tmp_path / f".build-old-{dead}",
             temp / f"gaitdata-kernels-{dead}-xyz"]
    kept = [tmp_path / f".build-staging-{alive}-abcd1234", temp / f"gaitdata-kernels-{alive}-xyz",
            tmp_path / ".other-staging-1-x", temp / "gaitdata-kernelsXYZ", tmp_path / "build-staging-1-x"]
    old_unnamed, new_unnamed = tmp_path / ".build-staging-k2j4h1x9", temp / "gaitdata-kernels-p0o9i8u7"
    for path in [*stale, *kept, old_unnamed, new_unnamed]:
        path.mkdir()
        (path / "file").write_text("x")
    two_hours_ago = time.time() - 7200
    os.utime(old_unnamed, (two_hours_ago, two_hours_ago))
    removed = build_directory.remove_stale_leftovers(final)
    assert sorted(removed) == sorted([*stale, old_unnamed])
    assert all(not p.exists() for p in [*stale, old_unnamed])
    assert all(p.is_dir() for p in [*kept, new_unnamed])


def test_a_run_removes_the_leftovers_of_a_killed_run_and_leaves_a_readable_build(stand_in_repo, tmp_path):
    dead = dead_pid()
    leftover = stand_in_repo / f".build-staging-{dead}-q1w2e3r4"
    leftover.mkdir()
    previous = os.umask(0o022)
    try:
        # without the explorer and presets pages (~35 CPU-s; the shared build writes and checks them)
        result = reproduce.run_notebooks(export=False, validation=False, report_pages=False, warm_modules=(),
                                         echo=lambda line: None)
    finally:
        os.umask(previous)
    assert leftover in result.removed_leftovers and not leftover.exists()
    build = stand_in_repo / "build"
    assert build.stat().st_mode & 0o777 == 0o755
    assert (build / build_directory.MARKER_NAME).is_file()
    assert (build / "index.html").is_file()


# -- interrupts ---------------------------------------------------------------------------------

def test_running_a_notebook_keeps_the_callers_signal_handlers(tmp_path):
    """Nbclient's own handlers would turn Ctrl-C into a dead kernel and reset SIGTERM to the default."""
    def mine(signum, frame):  # pragma: no cover - never called
        raise AssertionError

    path = notebook(tmp_path / "nb.ipynb", "y = 2")
    before_int = signal.getsignal(signal.SIGINT)
    previous = signal.signal(signal.SIGTERM, mine)
    try:
        reproduce.execute_notebook(path, cwd=tmp_path, env=dict(os.environ), timeout=60)
        assert signal.getsignal(signal.SIGTERM) is mine
        assert signal.getsignal(signal.SIGINT) is before_int
    finally:
        signal.signal(signal.SIGTERM, previous)


def _processes_mentioning(text: str) -> list[int]:
    found = []
    for proc in Path("/proc").iterdir():
        if proc.name.isdigit():
            try:
                if text in (proc / "cmdline").read_bytes().decode(errors="replace"):
                    found.append(int(proc.name))
            except OSError:
                continue
    return found


@pytest.mark.parametrize("signum, status, word", [(signal.SIGINT, 130, "interrupted"),
                                                  (signal.SIGTERM, 143, "terminated")])
def test_an_interrupt_is_an_interrupt_and_the_previous_build_survives(stand_in_repo, tmp_path, request, signum,
                                                                      status, word):
    started = tmp_path / "started"
    notebook(stand_in_repo / "notebooks" / "slope_check.ipynb",
             f"import pathlib, time\npathlib.Path({str(started)!r}).write_text('x')\ntime.sleep(60)")
    build = stand_in_repo / "build"
    (build / "tables").mkdir(parents=True)
    (build / "tables" / "previous.csv").write_text("kept\n")
    build_directory.write_marker(build)
    before = snapshot(build)
    # The kernels' IPC sockets live in TMPDIR, and a socket path is at most 107 bytes: a short
    # directory of its own (tmp_path under a pytest-xdist worker, popen-gw1/..., is too long).
    temp = Path(tempfile.mkdtemp(prefix="gd-"))
    request.addfinalizer(lambda: shutil.rmtree(temp, ignore_errors=True))
    env = dict(os.environ, GAITDATA_ROOT=str(stand_in_repo), TMPDIR=str(temp))
    child = subprocess.Popen([sys.executable, "-m", "gaitdata", "reproduce", "--no-export"], env=env,
                             stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                             preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))  # noqa: PLW1509 (as a terminal starts it)
    deadline = time.monotonic() + 60
    while not started.exists() and time.monotonic() < deadline and child.poll() is None:
        time.sleep(0.05)
    assert started.exists(), child.communicate()
    child.send_signal(signum)
    out, err = child.communicate(timeout=60)
    assert child.returncode == status, err
    assert err.strip().splitlines() == [f"gaitdata: {word}; files already written are left as they were"]
    assert "DeadKernel" not in out + err
    assert snapshot(build) == before
    assert not [p for p in stand_in_repo.iterdir() if p.name.startswith(".build-")]
    assert list(temp.iterdir()) == []  # the kernels' sockets and connection files are gone
    deadline = time.monotonic() + 10
    while _processes_mentioning(str(temp)) and time.monotonic() < deadline:
        time.sleep(0.1)
    assert _processes_mentioning(str(temp)) == []  # and so are the kernels


# -- a notebook run by hand ---------------------------------------------------------------------

def test_a_notebook_run_by_hand_writes_to_scratch_not_build(stand_in_repo, monkeypatch):
    monkeypatch.delenv("GAITDATA_BUILD_DIR", raising=False)
    fig, _ = style.new_figure(2, 2)
    saved = style.save(fig, "by_hand")
    assert saved.path == stand_in_repo / "scratch" / "figures" / "by_hand.png"
    assert "scratch/figures/by_hand.png" in repr(saved) and "reproduce" in repr(saved)
    assert not (stand_in_repo / "build").exists()
    monkeypatch.setenv("GAITDATA_BUILD_DIR", str(stand_in_repo / "stage"))
    assert style.save(fig, "by_reproduce").path == stand_in_repo / "stage" / "figures" / "by_reproduce.png"
    assert repr(style.save(fig, "again")) == "<figure saved as figures/again.png>"
