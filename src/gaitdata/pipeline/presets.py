"""The scenario presets' data file: ``data/fitted/gaitdata-scenarios.json`` from ``data/raw/protocols``.

`gaitdata export` writes it beside the coefficient JSON (and the wheel ships it with it, under
``gaitdata/_fitted``); the runtime `gaitdata.scenarios` reads it. It holds what the protocol
texts fix for each scenario (`gaitdata.pipeline.sources.protocols`), every value with the quotes
it was read in, the sha256 of both raw files, and a content hash. Nothing in it is chosen by
gaitdata: the presets' own choices (steady phase, stop, standing before and after, the FMVSS
target size) are made and stated by `gaitdata.scenarios`.
"""

from __future__ import annotations

import hashlib
import math
from pathlib import Path

from .._atomic import atomic_open
from .._version import __version__
from ..document import canonical_bytes, canonical_numbers
from . import paths
from .integrity import read_manifest
from .sources import protocols

__all__ = ["SCENARIOS_FILENAME", "SCENARIOS_FORMAT", "SCENARIOS_SCHEMA_VERSION", "build_scenarios_document",
           "scenarios_hash", "export_scenarios"]

#: File name, format id and layout version of the presets' data file (as `gaitdata.scenarios` expects).
SCENARIOS_FILENAME = "gaitdata-scenarios.json"
SCENARIOS_FORMAT = "gaitdata-scenarios"
SCENARIOS_SCHEMA_VERSION = "1.0.0"
_QUOTE_FIELDS = ("source_key", "source_kind", "location", "section", "quote")


def _plain(value):
    """A table cell as JSON holds it: NaN / <NA> -> None, numpy scalars -> Python values."""
    if value is None:
        return None
    try:
        import pandas as pd

        if value is pd.NA:
            return None
    except ImportError:  # pragma: no cover - the pipeline has pandas
        pass
    if hasattr(value, "item"):
        value = value.item()
    if isinstance(value, float) and not math.isfinite(value):
        return None
    return value


def build_scenarios_document() -> dict:
    """The presets' data document from ``data/raw/protocols`` (both files sha256-verified).

    Returns
    -------
    dict
        ``format``, ``schema_version``, ``written_by``, ``inputs`` (path and sha256 of
        ``protocols/scenarios.csv`` and ``protocols/quotes.csv``), ``citations``,
        ``derived_columns``, ``scenarios`` (one object per row of `protocols.scenarios`, in file
        order, units in the names, null where the texts read state nothing, and ``sources``:
        field -> the quotes it was read in) and ``content_sha256`` (`scenarios_hash`).
    """
    table = protocols.scenarios()
    quotes = protocols.quotes()
    manifest = read_manifest()
    rows = []
    for record in table.to_dict(orient="records"):
        row = {key: _plain(value) for key, value in record.items()}
        mine = quotes[quotes["scenario_id"] == row["scenario_id"]]
        sources: dict = {}
        for quote in mine.to_dict(orient="records"):
            sources.setdefault(quote["field"], []).append({k: quote[k] for k in _QUOTE_FIELDS})
        row["sources"] = sources
        rows.append(row)
    document = {
        "format": SCENARIOS_FORMAT,
        "schema_version": SCENARIOS_SCHEMA_VERSION,
        "written_by": {"package": "gaitdata", "version": __version__},
        "inputs": [{"path": path, "sha256": manifest[path]}
                   for path in (protocols.RAW_SCENARIOS, protocols.RAW_QUOTES)],
        "citations": dict(protocols.CITATION),
        "derived_columns": dict(protocols.DERIVED_COLUMNS),
        "scenarios": rows,
    }
    document = canonical_numbers(document)
    document["content_sha256"] = scenarios_hash(document)
    return document


def scenarios_hash(document: dict) -> str:
    """sha256 of the document's canonical bytes without ``content_sha256``."""
    body = {key: value for key, value in document.items() if key != "content_sha256"}
    return hashlib.sha256(canonical_bytes(body)).hexdigest()


def export_scenarios(out: Path | None = None) -> Path:
    """Write the presets' data file (atomically; default ``data/fitted/gaitdata-scenarios.json``).

    Returns
    -------
    Path
        The file written. The same inputs give the same bytes.
    """
    path = Path(out) if out is not None else paths.fitted_dir() / SCENARIOS_FILENAME
    data = canonical_bytes(build_scenarios_document())
    with atomic_open(path, "wb") as handle:
        handle.write(data)
    return path
