"""Exports for other controllers and simulators: the lookup table (CSV, JSON, C) and OSI-style bones.

- `write_table` writes the `GaitController`'s `LookupTable` (speed x gait phase) or the
  `CompactTable` (harmonics in phase, cubic in speed: the C export's default, with the C
  controller) for an embedded controller: CSV, JSON, or a ``.c`` and a ``.h`` (`c_pair_paths`);
- `osi_bones` turns planned setpoints into ASAM OSI-style pedestrian bone orientations (thigh,
  shank, upper arm; rad), written like any setpoints (see `gaitdata.exports.osi` for the mapping
  and what OSI leaves open).
"""

from __future__ import annotations

from .compact import (
    COMPACT_FORMAT,
    COMPACT_FORMAT_VERSION,
    c_pair_paths,
    compact_document,
    compact_metadata,
    export_metadata,
)
from .osi import BONES, MAPPING, OSI_SOURCE, RELATIVE_TO, OsiBones, osi_bones
from .table import (
    C_FORMAT_VERSION,
    INTERPOLATION,
    REFERENCE_C,
    TABLE_FORMATS,
    c_header,
    c_source,
    max_error_deg,
    stride_path,
    table_document,
    table_metadata,
    write_table,
)

__all__ = ["write_table", "table_metadata", "table_document", "c_header", "c_source", "max_error_deg", "stride_path",
           "TABLE_FORMATS", "INTERPOLATION", "REFERENCE_C", "C_FORMAT_VERSION", "c_pair_paths", "compact_metadata",
           "compact_document", "COMPACT_FORMAT", "COMPACT_FORMAT_VERSION", "export_metadata",
           "osi_bones", "OsiBones", "BONES", "MAPPING", "OSI_SOURCE", "RELATIVE_TO"]
