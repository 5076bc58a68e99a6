"""sha256 checks of the raw inputs against ``data/raw/MANIFEST.sha256``.

The manifest uses the ``sha256sum`` format (``<hex>  <path relative to data/raw>``), so
``cd data/raw && sha256sum -c MANIFEST.sha256`` checks it without Python.
"""

from __future__ import annotations

import hashlib
import os
import re
import stat
from pathlib import Path, PurePosixPath

from ..errors import RawDataIntegrityError
from . import paths


def sha256_file(path: Path) -> str:
    """Return the hex sha256 of a file's bytes."""
    digest = hashlib.sha256()
    with open(path, "rb") as handle:
        for block in iter(lambda: handle.read(1 << 16), b""):
            digest.update(block)
    return digest.hexdigest()


def read_manifest(path: Path | None = None) -> dict[str, str]:
    """Return ``{relative path: sha256}`` from the manifest."""
    path = path or paths.manifest_path()
    if not path.is_file():
        raise RawDataIntegrityError(f"raw-data manifest not found at {path}")
    try:
        text = path.read_bytes().decode("utf-8")
    except UnicodeDecodeError as exc:
        raise RawDataIntegrityError(
            f"{path} is not UTF-8 text (byte {exc.start}); the manifest is a sha256sum listing") from None
    entries: dict[str, str] = {}
    root = paths.raw_dir().resolve()  # once per manifest, not once per entry: every load reads the manifest
    for number, line in enumerate(text.splitlines(), start=1):
        if not line.strip() or line.startswith("#"):
            continue
        digest, sep, rel = line.partition("  ")
        if not sep or not _HEX64.match(digest):
            raise RawDataIntegrityError(f"{path}:{number}: expected '<sha256>  <path>', got {line[:120]!r}")
        entries[_inside_raw(rel.strip(), f"{path}:{number}", root=root)] = digest
    return entries


_HEX64 = re.compile(r"^[0-9a-f]{64}$")


def _inside_raw(relative: str, where: str, *, root: Path | None = None) -> str:
    """``relative`` if it names a file below data/raw (no absolute path, no ``..``, no link leading out).

    ``root``: data/raw already resolved (`read_manifest` resolves it once for all its entries).
    """
    pure = PurePosixPath(relative)
    root = paths.raw_dir().resolve() if root is None else root
    if pure.is_absolute() or ".." in pure.parts or not relative:
        raise RawDataIntegrityError(
            f"{where}: {relative!r} is not a path below data/raw; the manifest lists raw files only")
    if not pure.parts or (_has_link_below(root, pure.parts) and root not in (root / relative).resolve().parents):
        raise RawDataIntegrityError(f"{where}: {relative!r} leads outside data/raw; the manifest lists raw files only")
    return relative


def _has_link_below(root: Path, parts: tuple[str, ...]) -> bool:
    """Whether a component of ``root / parts`` below the resolved ``root`` is a symbolic link.

    Without one, ``root / parts`` (no ``..``, checked first) resolves to itself, inside ``root``:
    a few ``lstat`` calls instead of resolving every component from ``/`` for every entry.
    """
    current = str(root)
    for part in parts:
        current = os.path.join(current, part)
        try:
            if stat.S_ISLNK(os.lstat(current).st_mode):
                return True
        except OSError:  # missing: the rest of the path is taken as written, as `Path.resolve` does
            return False
    return False


def verify_raw_file(relative: str, *, manifest: dict[str, str] | None = None) -> Path:
    """Return the absolute path of a raw file after checking its sha256 against the manifest.

    Parameters
    ----------
    relative
        Path below ``data/raw`` with forward slashes, e.g. ``"oberg1993/normal_gait.csv"``.

    Raises
    ------
    RawDataIntegrityError
        If the file is not listed, is missing, or its bytes changed.
    """
    manifest = read_manifest() if manifest is None else manifest
    if relative not in manifest:
        raise RawDataIntegrityError(
            f"raw file {relative!r} is not listed in {paths.manifest_path()}; "
            "every raw file needs a sha256 entry there"
        )
    path = paths.raw_dir() / _inside_raw(relative, "raw file")
    if not path.is_file():
        raise RawDataIntegrityError(f"raw file {relative!r} is listed but missing at {path}")
    actual = sha256_file(path)
    if actual != manifest[relative]:
        raise RawDataIntegrityError(
            f"raw file {relative!r} has sha256 {actual}, but the manifest records "
            f"{manifest[relative]}: the file was changed. Raw data are immutable; restore it "
            "(git checkout) or, if a source was re-read on purpose, update the data card and "
            "the manifest together (scripts/update_manifest.py)."
        )
    return path


def verify_all() -> dict[str, str]:
    """Check every file in the manifest; return the manifest. Raises on the first mismatch."""
    manifest = read_manifest()
    for relative in sorted(manifest):
        verify_raw_file(relative, manifest=manifest)
    return manifest


def unlisted_files() -> list[str]:
    """Raw files present on disk but missing from the manifest (data cards excepted)."""
    manifest = read_manifest()
    root = paths.raw_dir()
    found = []
    for path in sorted(root.rglob("*")):
        if not path.is_file() or path.name == "MANIFEST.sha256":
            continue
        rel = path.relative_to(root).as_posix()
        if rel not in manifest:
            found.append(rel)
    return found
