"""The atomic writer respects what sits at the target and reports OS problems in one line."""

from __future__ import annotations

import os
import shlex
import stat
import subprocess
import sys
import threading

import pytest

from gaitdata import _atomic
from gaitdata._atomic import OutputError, atomic_open, atomic_pair, remove_stale_temporaries
from gaitdata.errors import InputValueError


def _write(path, text="new\n"):
    with atomic_open(path, "w", encoding="utf-8") as handle:
        handle.write(text)


def test_symlink_target_is_written_and_the_link_kept(tmp_path):
    """Writing through a symbolic link changes its target; the link stays a link."""
    target = tmp_path / "real.csv"
    target.write_text("old\n")
    link = tmp_path / "link.csv"
    link.symlink_to(target)
    _write(link)
    assert link.is_symlink() and target.read_text() == "new\n"


def test_existing_file_keeps_its_mode(tmp_path):
    """A 0600 file stays 0600 after being rewritten."""
    path = tmp_path / "private.csv"
    path.write_text("old\n")
    path.chmod(0o600)
    _write(path)
    assert stat.S_IMODE(path.stat().st_mode) == 0o600 and path.read_text() == "new\n"


def test_hard_links_are_kept(tmp_path):
    """A file with a second hard link is updated in place: both names see the new content."""
    path = tmp_path / "a.csv"
    path.write_text("old\n")
    other = tmp_path / "b.csv"
    os.link(path, other)
    _write(path)
    assert other.read_text() == "new\n" and path.stat().st_ino == other.stat().st_ino


def test_device_node_is_written_not_replaced(tmp_path):
    """A character device made in the test (a copy of /dev/null's numbers) stays a device."""
    node = tmp_path / "null"
    os.mknod(node, 0o666 | stat.S_IFCHR, os.makedev(1, 3))
    _write(node, "x" * 10000)
    assert stat.S_ISCHR(node.stat().st_mode)


def test_fifo_is_written_not_replaced(tmp_path):
    """A FIFO gets the bytes (read by a thread) and stays a FIFO."""
    fifo = tmp_path / "pipe"
    os.mkfifo(fifo)
    received = []
    reader = threading.Thread(target=lambda: received.append(open(fifo, encoding="utf-8").read()))
    reader.start()
    _write(fifo, "through the pipe\n")
    reader.join(timeout=30)
    assert received == ["through the pipe\n"] and stat.S_ISFIFO(fifo.stat().st_mode)


@pytest.mark.parametrize("make, fragment", [
    (lambda p: (p / "file").write_text("x") and p / "file" / "out.csv", "is a file, not a directory"),
    (lambda p: p / "missing" / "out.csv", "does not exist"),
    (lambda p: p / ("n" * 300 + ".csv"), "too long"),
    (lambda p: p, "is a directory"),
])
def test_os_problems_are_one_line_errors(tmp_path, make, fragment):
    """Parent is a file, missing directory, name too long, a directory: OutputError naming the reason."""
    with pytest.raises(OutputError, match=fragment):
        _write(make(tmp_path))


def test_proc_and_sys_are_refused():
    """Files under /proc and /sys are never outputs."""
    with pytest.raises(OutputError, match="/proc and /sys"):
        _write("/proc/self/comm")


def test_a_failure_while_writing_keeps_the_old_file_and_leaves_no_temporary(tmp_path):
    """An exception inside the block removes the temporary file; the old content stays."""
    path = tmp_path / "out.csv"
    path.write_text("old\n")
    with pytest.raises(RuntimeError):
        with atomic_open(path, "w") as handle:
            handle.write("half")
            raise RuntimeError("boom")
    assert path.read_text() == "old\n" and sorted(p.name for p in tmp_path.iterdir()) == ["out.csv"]


def test_full_device_is_an_output_error(tmp_path):
    """/dev/full refuses writes: one OutputError naming the reason (it is a device: written directly)."""
    with pytest.raises(OutputError, match="no space left"):
        _write("/dev/full", "x" * 100000)


def test_stale_temporaries_of_dead_writers_are_removed(tmp_path):
    """A temporary left by a killed writer (a pid that no longer runs) goes at the next write."""
    path = tmp_path / "out.csv"
    dead = 2 ** 22 + 12345  # above the default pid_max: no process has it
    stale = tmp_path / f".out.csv.gaitdata-{dead}-abc.tmp"
    stale.write_text("left over")
    mine = tmp_path / f".out.csv.gaitdata-{os.getpid()}-abc.tmp"
    mine.write_text("in use")
    assert remove_stale_temporaries(path) == [stale]
    assert not stale.exists() and mine.exists()


def test_a_pair_is_written_both_or_neither(tmp_path):
    """If writing the second file fails, the first keeps its old content too."""
    a, b = tmp_path / "a.json", tmp_path / "b.json"
    a.write_text("old a")
    b.write_text("old b")
    with pytest.raises(RuntimeError):
        with atomic_pair(a, b, "w") as (ha, hb):
            ha.write("new a")
            raise RuntimeError("second failed")
    assert a.read_text() == "old a" and b.read_text() == "old b"
    with atomic_pair(a, b, "w") as (ha, hb):
        ha.write("new a")
        hb.write("new b")
    assert a.read_text() == "new a" and b.read_text() == "new b"
    assert sorted(p.name for p in tmp_path.iterdir()) == ["a.json", "b.json"]


def _gaitdata_shell(command: str, cwd) -> subprocess.CompletedProcess:
    """Run ``gaitdata`` (this interpreter's) through the shell, so that the shell opens the redirections."""
    line = f"{shlex.quote(sys.executable)} -m gaitdata {command}"
    return subprocess.run(["/bin/sh", "-c", line], cwd=cwd, capture_output=True, text=True, timeout=300)


@pytest.mark.parametrize("stream, redirect", [("/dev/stdout", ">>"), ("/dev/stderr", "2>>"),
                                              ("/dev/fd/1", ">>"), ("/proc/self/fd/1", ">>")])
def test_out_to_an_open_stream_appends_to_it(tmp_path, stream, redirect):
    """Issue 16 item 1: `--out /dev/stdout >> log.txt` appends to log.txt; what it held before stays."""
    log = tmp_path / "log.txt"
    log.write_text("earlier line\n")
    done = _gaitdata_shell(f"trajectory --speed 1.2 --duration 0.05 --rate 100 --out {stream} {redirect} log.txt",
                           tmp_path)
    assert done.returncode == 0, done.stderr
    text = log.read_text()
    assert text.startswith("earlier line\ntime_s,phase,"), text[:200]
    assert text.count("\n1.200000") == 0 and len([r for r in text.splitlines() if r.startswith("0.0")]) == 5


def test_a_link_to_a_stream_and_an_own_descriptor_are_written_where_they_stand(tmp_path):
    """A symbolic link to /dev/fd/N, and /proc/self/fd/N, write to descriptor N (opened for appending here)."""
    log = tmp_path / "log.txt"
    log.write_text("kept\n")
    fd = os.open(log, os.O_WRONLY | os.O_APPEND)
    try:
        link = tmp_path / "alias"
        link.symlink_to(f"/dev/fd/{fd}")
        _write(link, "first\n")
        _write(f"/proc/self/fd/{fd}", "second\n")
    finally:
        os.close(fd)
    assert log.read_text() == "kept\nfirst\nsecond\n" and link.is_symlink()


def test_a_descriptor_that_is_not_open_is_one_line(tmp_path):
    """/dev/fd/N of a descriptor this process does not have: an OutputError, nothing created."""
    with pytest.raises(OutputError, match="not an open descriptor"):
        _write("/dev/fd/987")


def test_streams_are_never_a_pair(tmp_path):
    """Files written together are regular files: an open stream among them is refused before writing."""
    with pytest.raises(OutputError, match="open stream"):
        with atomic_pair(tmp_path / "a", "/dev/stdout", "w"):
            pass
    assert list(tmp_path.iterdir()) == []


def test_a_group_refuses_two_names_of_one_file(tmp_path):
    """Issue 16 item 16: two of the files written together are one file (a name twice, a symlink): refused."""
    a = tmp_path / "a.json"
    a.write_text("old")
    (tmp_path / "link.json").symlink_to(a)
    for second in (a, tmp_path / "link.json", tmp_path / "sub" / ".." / "a.json"):
        (tmp_path / "sub").mkdir(exist_ok=True)
        with pytest.raises(OutputError, match="same file"):
            with _atomic.atomic_group([a, tmp_path / "b.json", second], "w"):
                pass
    assert a.read_text() == "old" and not (tmp_path / "b.json").exists()


def test_inputs_are_refused_as_outputs(tmp_path):
    """Issue 16 item 15: an output that is an input, by name, symlink or hard link, is refused."""
    source = tmp_path / "p.csv"
    source.write_text("time_s,speed_mps\n0,1\n")
    (tmp_path / "link.csv").symlink_to(source)
    os.link(source, tmp_path / "hard.csv")
    for out in (source, tmp_path / "link.csv", tmp_path / "hard.csv"):
        with pytest.raises(InputValueError, match="destroy the input"):
            _atomic.refuse_inputs_as_outputs([("--out", out)], [("--coefficients", None), ("--speed-profile", source)])
    _atomic.refuse_inputs_as_outputs([("--out", tmp_path / "new.csv"), ("--out", "/dev/stdout")],
                             [("--speed-profile", source)])
