"""Shared machinery of the source loaders: verified reads of raw CSV files."""

from __future__ import annotations

import pandas as pd

from ..integrity import read_manifest, verify_raw_file

#: Parsed raw CSV files by (sha256 of the bytes, read options): a load checks the file's sha256
#: against the manifest every time, and bytes already parsed with the same options are not parsed
#: again (a document build reads some files dozens of times). Bounded by the raw data (< 1 MB).
_PARSED: dict[tuple[str, str], pd.DataFrame] = {}


def read_raw_csv(relative: str, **read_csv_kwargs) -> pd.DataFrame:
    """Read a raw CSV after checking its sha256; ``#`` lines are provenance comments.

    Every call checks the file against the manifest (`gaitdata.pipeline.integrity.verify_raw_file`);
    a file whose verified bytes were parsed before with the same options is served as a copy of
    that parse (the caller's to change).

    Parameters
    ----------
    relative
        Path below ``data/raw``, e.g. ``"oberg1993/normal_gait.csv"``.
    **read_csv_kwargs
        Passed on to `pandas.read_csv` (``comment="#"`` is the default).
    """
    manifest = read_manifest()
    path = verify_raw_file(relative, manifest=manifest)
    read_csv_kwargs.setdefault("comment", "#")
    key = (manifest[relative], repr(sorted(read_csv_kwargs.items())))
    if key not in _PARSED:
        _PARSED[key] = pd.read_csv(path, **read_csv_kwargs)
    return _PARSED[key].copy(deep=True)


def verified_sha256(relative: str) -> str:
    """The sha256 of a raw file, after checking the file against the manifest.

    The key of a result derived from the file alone (`gaitdata.pipeline.sources.snyder1977.leg_proportions`):
    the same verified bytes give the same result.
    """
    manifest = read_manifest()
    verify_raw_file(relative, manifest=manifest)
    return manifest[relative]


def read_raw_text(relative: str) -> str:
    """Read a raw text file after checking its sha256."""
    return verify_raw_file(relative).read_text(encoding="utf-8")
