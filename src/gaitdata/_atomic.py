"""Writing files so that a failure or an interrupt leaves what was there before.

`atomic_open` writes a regular file through a temporary file beside its target, renamed onto it
only when everything was written and flushed to disk. What sits at the target is respected:

- a symbolic link is followed: its target is written, the link stays;
- an existing file keeps its permission bits;
- a file with other hard links is updated in place once the new content is complete on disk
  (renaming would cut the links): the only step that is not atomic is that final copy;
- a target that is not a regular file (a device such as /dev/null, a FIFO, a socket) is written
  directly, never replaced;
- a path that names a stream this process already has open (``/dev/stdout``, ``/dev/stderr``,
  ``/dev/fd/N``, ``/proc/self/fd/N``, or a link to one of them) is written to that stream, as the
  shell opened it (``>> log.txt`` appends, ``> log.txt`` writes on from where the stream is): the
  file behind it is never truncated or replaced (`stream_descriptor`);
- files under /proc and /sys are refused.

Every OS problem (no such directory, a parent that is a file, no space, read-only file system,
name too long, permission) becomes an `OutputError` naming the path and the reason. Temporary
files carry the writer's process id in their name (``.NAME.gaitdata-PID-XXXX.tmp``); one left by a
process that no longer runs (killed with SIGKILL) is removed the next time that target is written.
"""

from __future__ import annotations

import contextlib
import errno
import os
import re
import shutil
import stat
import sys
import tempfile
from pathlib import Path

from .errors import InputValueError, OutputError

__all__ = ["OutputError", "atomic_open", "atomic_pair", "atomic_group", "ensure_directory", "describe_os_error",
           "remove_stale_temporaries", "stream_descriptor", "same_file", "refuse_inputs_as_outputs", "is_direct"]

_REFUSED_ROOTS = ("/proc", "/sys")
#: Names of this process's standard streams.
_STANDARD_STREAMS = {"/dev/stdin": 0, "/dev/stdout": 1, "/dev/stderr": 2}
#: A descriptor named through /dev/fd or /proc (``self``, ``thread-self`` or a process id).
_DESCRIPTOR_PATH = re.compile(r"^/(?:dev/fd|proc/(?:self|thread-self|(?P<pid>\d+)(?:/task/\d+)?)/fd)/(?P<fd>\d+)$")
#: Most symbolic links followed while looking for a stream (the kernel's own limit).
_MAX_LINKS = 40


def describe_os_error(exc: OSError) -> str:
    """A short plain reason for an OS error (``no space left on the device``, ...)."""
    reasons = {
        errno.ENOSPC: "no space left on the device",
        errno.EROFS: "the file system is read-only",
        errno.ENAMETOOLONG: "the file name is too long",
        errno.ENOTDIR: "a part of the path is a file, not a directory",
        errno.EEXIST: "a part of the path is a file, not a directory",
        errno.EACCES: "permission denied",
        errno.EPERM: "operation not permitted",
        errno.ENOENT: "the directory does not exist",
        errno.EISDIR: "it is a directory",
        errno.EDQUOT: "the disk quota is exceeded",
    }
    return reasons.get(exc.errno, exc.strerror or str(exc)) if exc.errno is not None else exc.strerror or str(exc)


def _resolve_target(path: Path) -> Path:
    """The file a write to ``path`` must change (symbolic links followed), after refusing what must not be written."""
    target = Path(os.path.realpath(path))
    if any(str(target) == root or str(target).startswith(root + "/") for root in _REFUSED_ROOTS):
        raise OutputError(f"cannot write {path}: files under /proc and /sys are not outputs")
    try:
        is_directory = target.is_dir()
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}") from None
    if is_directory:
        raise OutputError(f"cannot write {path}: it is a directory; give a file name")
    return target


def stream_descriptor(path: Path | str) -> tuple[int, bool] | None:
    """The open descriptor ``path`` names, or None for an ordinary path.

    ``/dev/stdout``, ``/dev/stderr``, ``/dev/stdin``, ``/dev/fd/N``, ``/proc/self/fd/N`` and
    ``/proc/PID/fd/N``, directly or through symbolic links: the descriptor's number and whether it
    is one of this process's own (False: another process's, which can only be reopened).
    Resolving such a path (as `os.path.realpath` does) gives the file *behind* the stream, which a
    writer must not replace: ``--out /dev/stdout >> log.txt`` appends to ``log.txt``.
    """
    current = os.path.abspath(os.fspath(path))
    for _ in range(_MAX_LINKS):
        if current in _STANDARD_STREAMS:
            return _STANDARD_STREAMS[current], True
        match = _DESCRIPTOR_PATH.match(current)
        if match:
            pid = match.group("pid")
            return int(match.group("fd")), pid is None or int(pid) == os.getpid()
        try:
            target = os.readlink(current)
        except OSError:  # not a link (or unreadable): an ordinary path
            return None
        current = os.path.normpath(os.path.join(os.path.dirname(current), target))
    return None


def is_direct(path: Path | str) -> bool:
    """Whether `atomic_open` writes ``path`` directly (an open stream, a device, a FIFO): no old file to keep."""
    if stream_descriptor(path) is not None:
        return True
    try:
        return not stat.S_ISREG(os.stat(path).st_mode)
    except OSError:  # missing: a new regular file
        return False


def same_file(first: Path | str, second: Path | str) -> bool:
    """Whether two paths name the same file (through symbolic or hard links); False if either is missing."""
    try:
        return os.path.samefile(first, second)
    except (OSError, ValueError):
        return False


def refuse_inputs_as_outputs(outputs, inputs) -> None:
    """Refuse (one line) an output path that is one of the run's inputs, which writing it would destroy.

    Parameters
    ----------
    outputs : iterable of (str, path)
        What names each output (``"--out"``) and its path.
    inputs : iterable of (str, path or None)
        What names each input (``"--speed-profile"``) and its path (None: not given).

    Raises
    ------
    InputValueError
        An output is the same file as an input (also through a symbolic or hard link).
    """
    given = [(name, path) for name, path in inputs if path is not None]
    for out_name, out in outputs:
        if out is None or stream_descriptor(out) is not None:
            continue
        for in_name, source in given:
            if same_file(out, source):
                raise InputValueError(f"{out_name} {out} is the {in_name} file this run reads ({source}); writing it "
                                      "would destroy the input: give another output path")


def _alive(pid: int) -> bool:
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:
        return True
    return True


def remove_stale_temporaries(target: Path) -> list[Path]:
    """Remove temporary files of ``target`` left by writers that no longer run; return what was removed."""
    removed = []
    prefix = f".{target.name}.gaitdata-"
    with contextlib.suppress(OSError):
        for candidate in target.parent.iterdir():
            name = candidate.name
            if not (name.startswith(prefix) and name.endswith(".tmp")):
                continue
            pid_text = name[len(prefix):].split("-", 1)[0]
            if pid_text.isdigit() and int(pid_text) != os.getpid() and not _alive(int(pid_text)):
                with contextlib.suppress(OSError):
                    candidate.unlink()
                    removed.append(candidate)
    return removed


@contextlib.contextmanager
def _stream(path: Path, descriptor: tuple[int, bool], mode: str, open_kwargs: dict):
    """Write to an open stream (`stream_descriptor`) where it stands: never truncate what is behind it."""
    number, own = descriptor
    for stream in (sys.stdout, sys.stderr):  # what this process already printed comes first
        with contextlib.suppress(AttributeError, OSError, ValueError):
            stream.flush()
    try:
        if own:
            handle = os.fdopen(os.dup(number), mode.replace("x", "w"), **open_kwargs)
        else:  # another process's descriptor: reopened, appending
            handle = open(path, mode.replace("w", "a").replace("x", "a"), **open_kwargs)
    except OSError as exc:
        reason = "it is not an open descriptor of this process" if exc.errno == errno.EBADF else \
            describe_os_error(exc)
        raise OutputError(f"cannot write {path}: {reason}") from None
    with _closed_quietly_on_error(handle):
        try:
            yield handle
            handle.flush()
        except (BrokenPipeError, OutputError):  # the reader went away (`| head`); a message already made
            raise
        except OSError as exc:
            reason = "it is not open for writing" if exc.errno == errno.EBADF else describe_os_error(exc)
            raise OutputError(f"cannot write {path}: {reason}") from None


@contextlib.contextmanager
def _closed_quietly_on_error(handle):
    """Close ``handle`` after the block, and after a failed block quietly.

    A failing close (flushing again what a full device refused) must not replace the block's error.
    """
    try:
        yield handle
    except BaseException:
        with contextlib.suppress(OSError, ValueError):
            handle.close()
        raise
    try:
        handle.close()
    except BrokenPipeError:
        raise
    except OSError as exc:
        raise OutputError(f"cannot write {getattr(handle, 'name', 'the output')}: {describe_os_error(exc)}") from None


@contextlib.contextmanager
def _direct(path: Path, target: Path, mode: str, open_kwargs: dict):
    """Write straight into a non-regular file (device, FIFO): there is nothing to keep or replace."""
    try:
        handle = open(target, mode.replace("x", "w"), **open_kwargs)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}") from None
    with _closed_quietly_on_error(handle):
        try:
            yield handle
            handle.flush()
        except OutputError:  # a message already made (how much went out)
            raise
        except OSError as exc:
            raise OutputError(f"cannot write {path}: {describe_os_error(exc)}") from None


def _finish(temporary: Path, target: Path, existing: os.stat_result | None) -> None:
    """Put a complete temporary file in place of ``target``."""
    if existing is not None and existing.st_nlink > 1:
        # Renaming would cut the other hard links: copy the complete content over instead.
        with open(temporary, "rb") as source, open(target, "r+b") as destination:
            destination.truncate(0)
            shutil.copyfileobj(source, destination)
            destination.flush()
            os.fsync(destination.fileno())
        temporary.unlink()
        return
    os.replace(temporary, target)
    with contextlib.suppress(OSError):  # make the rename itself durable
        directory = os.open(target.parent, os.O_RDONLY)
        try:
            os.fsync(directory)
        finally:
            os.close(directory)


def _temporary_for(path: Path, target: Path, existing: os.stat_result | None) -> tuple[int, Path]:
    """A new temporary file beside ``target`` with the permissions the target has (or would get)."""
    if not target.parent.is_dir():
        problem = "the directory does not exist" if not target.parent.exists() else \
            "a part of the path is a file, not a directory"
        raise OutputError(f"cannot write {path}: {problem} ({target.parent})")
    remove_stale_temporaries(target)
    try:
        fd, name = tempfile.mkstemp(prefix=f".{target.name}.gaitdata-{os.getpid()}-", suffix=".tmp", dir=target.parent)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}") from None
    if existing is not None:
        os.fchmod(fd, stat.S_IMODE(existing.st_mode))
    else:
        umask = os.umask(0)
        os.umask(umask)
        os.fchmod(fd, 0o666 & ~umask)
    return fd, Path(name)


def _existing(path: Path, target: Path) -> os.stat_result | None:
    try:
        return os.stat(target)
    except FileNotFoundError:
        return None
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}") from None


@contextlib.contextmanager
def atomic_open(path: Path | str, mode: str = "wb", **open_kwargs):
    """Open ``path`` for writing so that a failure or an interrupt leaves the previous file as it was.

    Parameters
    ----------
    path : str or Path
        The file to write (its directory must exist).
    mode : str
        ``"wb"`` or ``"w"``.
    **open_kwargs
        Passed to `open` (``encoding``, ``newline``).

    Yields
    ------
    file object

    Raises
    ------
    OutputError
        The file cannot be written; the message names it and why.
    """
    path = Path(path)
    descriptor = stream_descriptor(path)
    if descriptor is not None:
        with _stream(path, descriptor, mode, open_kwargs) as handle:
            yield handle
        return
    target = _resolve_target(path)
    existing = _existing(path, target)
    if existing is not None and not stat.S_ISREG(existing.st_mode):
        with _direct(path, target, mode, open_kwargs) as handle:
            yield handle
        return
    fd, temporary = _temporary_for(path, target, existing)
    try:
        with os.fdopen(fd, mode, **open_kwargs) as handle:
            yield handle
            handle.flush()
            os.fsync(handle.fileno())
        _finish(temporary, target, existing)
    except OSError as exc:
        temporary.unlink(missing_ok=True)
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}; the previous file is unchanged") from None
    except BaseException:
        temporary.unlink(missing_ok=True)
        raise


@contextlib.contextmanager
def atomic_pair(first: Path | str, second: Path | str, mode: str = "wb", **open_kwargs):
    """Two files written together: both are put in place only when both were written completely.

    A failure while writing either leaves both previous files (`atomic_group` of two).

    Yields
    ------
    (file object, file object)
    """
    with atomic_group([first, second], mode, **open_kwargs) as handles:
        yield handles


@contextlib.contextmanager
def atomic_group(paths, mode: str = "wb", **open_kwargs):
    """Several files written together: all are put in place only when all were written completely.

    A failure while writing any leaves every previous file. The renames follow each other at the
    end; only a crash between them (not an exception, not an interrupt, which are held off by doing
    the renames last) could leave some new and some old. Two paths that name the same file (also
    through a link) are refused before anything is written: one would overwrite the other.

    Parameters
    ----------
    paths : sequence of str or Path
        Regular files (or new names) to write; not devices, FIFOs or open streams.
    mode : str
        ``"wb"`` or ``"w"``.

    Yields
    ------
    tuple of file objects
        One per path, in order.

    Raises
    ------
    OutputError
        A path is not a regular file, two paths name one file, or a write fails.
    """
    paths = [Path(p) for p in paths]
    targets: list[Path] = []
    for path in paths:
        if stream_descriptor(path) is not None:
            raise OutputError(f"cannot write {path}: it is an open stream, not a regular file (these "
                              f"{len(paths)} files are written together, or not at all)")
        target = _resolve_target(path)
        for earlier, other in zip(paths, targets):
            if target == other or same_file(target, other):
                raise OutputError(f"cannot write {path} and {earlier}: they are the same file, and each holds "
                                  "different content; give different paths")
        targets.append(target)
    with contextlib.ExitStack() as outer:
        handles = []
        finishers = []
        for path, target in zip(paths, targets):
            existing = _existing(path, target)
            if existing is not None and not stat.S_ISREG(existing.st_mode):
                raise OutputError(f"cannot write {path}: not a regular file (files written together must be "
                                  "regular files)")
            fd, temporary = _temporary_for(path, target, existing)
            outer.callback(temporary.unlink, missing_ok=True)
            handle = outer.enter_context(os.fdopen(fd, mode, **open_kwargs))
            handles.append(handle)
            finishers.append((temporary, target, existing, handle))
        try:
            yield tuple(handles)
            for _, _, _, handle in finishers:
                handle.flush()
                os.fsync(handle.fileno())
            for temporary, target, existing, _ in finishers:
                _finish(temporary, target, existing)
        except OSError as exc:
            names = " and ".join(str(p) for p in paths)
            raise OutputError(f"cannot write {names}: {describe_os_error(exc)}; the previous files are "
                              "unchanged") from None


def ensure_directory(path: Path | str) -> Path:
    """Create ``path`` (and its parents) if missing; an `OutputError` naming it if that is impossible."""
    path = Path(path)
    try:
        path.mkdir(parents=True, exist_ok=True)
    except OSError as exc:
        raise OutputError(f"cannot create the directory {path}: {describe_os_error(exc)}") from None
    return path
