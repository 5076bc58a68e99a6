"""The build directory of `gaitdata reproduce`: which directory it may replace, and how.

A run writes everything into a staging directory beside the build directory and, once every
step succeeded, swaps it into place; the old build is removed last. Because that swap replaces
the whole directory, `check_replaceable` allows it only for a directory that a previous run
wrote (it holds `MARKER_NAME`), an empty one, or one that does not exist yet; never for the
repository itself, one of its parents, or anything in ``data/`` or ``.git/``.

Leftovers. Every temporary directory a run makes carries the run's process id in its name
(``.<build>-staging-<pid>-*`` and ``.<build>-old-<pid>`` beside the build, ``gaitdata-kernels-<pid>-*``
in the temporary directory). `remove_stale_leftovers` deletes those whose process no longer
runs (a run killed with SIGKILL cannot clean up after itself), and nothing else.
"""

from __future__ import annotations

import os
import re
import shutil
import tempfile
import time
from pathlib import Path

from ...errors import ReproduceError

__all__ = [
    "MARKER_NAME", "LEGACY_ENTRIES", "check_replaceable", "write_marker", "make_stage", "make_socket_dir",
    "remove_stale_leftovers", "swap_into_place", "readable_mode",
]

#: File every build holds; its presence is what lets a later run replace the directory.
MARKER_NAME = ".gaitdata-build"

_MARKER_TEXT = ("Written by `gaitdata reproduce`. The whole directory is replaced by the next run; "
                "do not keep other files here.\n")

#: What a build written before the marker existed holds (gaitdata 0.2.0 development builds). Such a
#: directory is no longer replaced (issue 16 item 17: a look-alike held a user's notebook): only a
#: build with `MARKER_NAME` is. Kept as a record of the old layout.
LEGACY_ENTRIES = frozenset({"figures", "html", "index.html", "notebooks", "tables"})

#: Leftovers named without a process id (older versions) count as stale after this long.
_LEGACY_STALE_AFTER_S = 3600.0

_KERNELS_PREFIX = "gaitdata-kernels-"


def _protected(repo_root: Path) -> list[Path]:
    return [repo_root / "data", repo_root / ".git"]


def check_replaceable(final: Path, *, repo_root: Path) -> None:
    """Refuse (one line) a build directory that a run must not replace; touch nothing.

    Parameters
    ----------
    final : path
        The build directory, resolved.
    repo_root : path
        The repository root, resolved.

    Raises
    ------
    ReproduceError
        ``final`` is the repository or one of its parents, lies in ``data/`` or ``.git/``, is
        not a directory, or holds files without `MARKER_NAME` (a build written before the marker
        existed too: remove it by hand, or give another directory).
    """
    final, repo_root = Path(final).resolve(), Path(repo_root).resolve()
    advice = "give a new or empty directory, or the build directory of a previous run"
    if final == repo_root or final in repo_root.parents:
        raise ReproduceError(f"build directory {final} is the repository or contains it; "
                             f"reproduce replaces its build directory whole, so {advice}")
    for protected in _protected(repo_root):
        if final == protected or protected in final.parents:
            raise ReproduceError(f"build directory {final} is or lies in {protected}, which reproduce never "
                                 f"replaces; {advice}")
    if not final.exists() and not final.is_symlink():
        return
    if not final.is_dir():
        raise ReproduceError(f"build directory {final} exists and is not a directory; {advice}")
    entries = list(final.iterdir())
    if not entries or (final / MARKER_NAME).is_file():
        return
    raise ReproduceError(f"build directory {final} holds files that gaitdata reproduce did not write "
                         f"(no {MARKER_NAME} in it) and would be replaced whole; {advice}")


def write_marker(build: Path) -> None:
    """Write `MARKER_NAME` into ``build``."""
    (Path(build) / MARKER_NAME).write_text(_MARKER_TEXT, encoding="utf-8")


def readable_mode() -> int:
    """The mode a new directory gets under the current umask (``0o755`` under the usual 022)."""
    umask = os.umask(0)
    os.umask(umask)
    return 0o777 & ~umask


def make_stage(final: Path) -> Path:
    """Create the staging directory beside ``final`` (same file system), readable like a new directory."""
    final.parent.mkdir(parents=True, exist_ok=True)
    stage = Path(tempfile.mkdtemp(prefix=f".{final.name}-staging-{os.getpid()}-", dir=final.parent))
    os.chmod(stage, readable_mode())  # mkdtemp makes 0700; the build is for colleagues and web servers too
    return stage


def make_socket_dir() -> Path:
    """Create the private directory of the kernels' sockets and connection files."""
    return Path(tempfile.mkdtemp(prefix=f"{_KERNELS_PREFIX}{os.getpid()}-"))


def _process_runs(pid: int) -> bool:
    if pid == os.getpid():
        return True
    try:
        os.kill(pid, 0)
    except ProcessLookupError:
        return False
    except PermissionError:  # someone else's process: it runs
        return True
    except OverflowError:
        return False
    return True


def _stale(path: Path, pid: str | None) -> bool:
    if pid is not None:
        return not _process_runs(int(pid))
    try:
        return time.time() - path.lstat().st_mtime > _LEGACY_STALE_AFTER_S
    except OSError:
        return False


def _leftovers(final: Path) -> list[tuple[Path, str | None]]:
    """Our temporary directories beside ``final`` and in the temporary directory, with their pid."""
    name = re.escape(final.name)
    beside = re.compile(rf"^\.{name}-(?:staging-(?P<pid>\d+)-.+|old-(?P<old>\d+)|staging-(?P<legacy>[a-z0-9_]{{8}}))$")
    kernels = re.compile(rf"^{_KERNELS_PREFIX}(?:(?P<pid>\d+)-.+|(?P<legacy>[a-z0-9_]{{8}}))$")
    found = []
    for directory, pattern in ((final.parent, beside), (Path(tempfile.gettempdir()), kernels)):
        try:
            children = list(directory.iterdir())
        except OSError:
            continue
        for child in children:
            match = pattern.match(child.name)
            if match and child.is_dir() and not child.is_symlink():
                groups = match.groupdict()
                found.append((child, groups.get("pid") or groups.get("old")))
    return found


def remove_stale_leftovers(final: Path) -> list[Path]:
    """Remove the temporary directories of runs that no longer run; return what was removed.

    Parameters
    ----------
    final : path
        The build directory (its parent holds the staging directories).

    Returns
    -------
    list of pathlib.Path
    """
    removed = []
    for path, pid in _leftovers(Path(final)):
        if _stale(path, pid):
            shutil.rmtree(path, ignore_errors=True)
            if not path.exists():
                removed.append(path)
    return removed


def swap_into_place(stage: Path, final: Path) -> None:
    """Replace ``final`` by ``stage`` (two renames on one file system; the old build removed last)."""
    old = None
    if final.exists():
        old = final.with_name(f".{final.name}-old-{os.getpid()}")
        if old.exists():
            shutil.rmtree(old)
        os.replace(final, old)
    try:
        os.replace(stage, final)
    except BaseException:
        if old is not None and not final.exists():
            os.replace(old, final)
        raise
    if old is not None:
        shutil.rmtree(old, ignore_errors=True)
