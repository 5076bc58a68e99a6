"""The compact table (`CompactTable`) written out: JSON, CSV, and the C files with their metadata.

- JSON: one document, the metadata, the speed nodes, the stride frequencies, per joint its
  harmonics, scales and 16-bit codes (speed-major), the break nodes and the envelope;
- CSV: one row per speed node (``speed_mps, stride_frequency_hz``, then each joint's
  coefficients ``<joint>_a0_deg, <joint>_a1_deg, <joint>_b1_deg, ...`` as code x scale, exact),
  ``#`` comment lines of metadata first (``pandas.read_csv(path, comment="#")``);
- C: ``NAME.c`` (the numbers, defined once, and the functions) and ``NAME.h`` (declarations),
  written together (`gaitdata.exports.c_table`, with the controller of
  `gaitdata.exports.c_controller`).

The rule (``rule`` in the metadata, and the C files' first comment): at a speed v in the table,
coefficient c(v) is the cubic Hermite between the nodes around v with the planner's node slopes;
right side = ``a0 + sum_k (a_k cos 2 pi k phase + b_k sin 2 pi k phase)``, left side the same with
``(-1)^k`` on harmonic k; below ``v_lo`` every angle is ``stand + a (angle - stand)``, ``a = 6x^5 -
15x^4 + 10x^3``, ``x = v / v_lo``, and the stride frequency ``f(v_lo) v / v_lo``.
"""

from __future__ import annotations

import io
import json
from pathlib import Path

import numpy as np

from .._atomic import atomic_open, atomic_pair
from .._version import __version__
from ..controller.compact import CompactTable
from ..controller.feedforward import FEED_FORWARD_RULE
from ..controller.table import TABLE_JOINTS
from ..trajectory.writer import PHASE_DEFINITION, format_rows, header_lines, json_ready

__all__ = ["COMPACT_FORMAT", "COMPACT_FORMAT_VERSION", "COMPACT_RULE", "compact_metadata", "compact_document",
           "write_compact", "c_pair_paths", "export_metadata"]

COMPACT_FORMAT = "gaitdata-compact-table"
#: 1.0.0: the first compact table (harmonics in phase, cubic in speed, 16-bit codes).
COMPACT_FORMAT_VERSION = "1.0.0"
COMPACT_RULE = (
    "at speed v (clipped to the table; NaN read as 0): i = the node interval holding v, s its fraction; each "
    "coefficient c = cubic Hermite on [v_i, v_i+1] through the node values (code x scale) with the node slopes "
    "of gaitdata.trajectory.hermite.centred_slopes (three-point derivative; one-sided at the ends; at a break node "
    "the mean of the two one-sided three-point derivatives). Right side: a0 + sum_k (a_k cos(2 pi k phase) + b_k "
    "sin(2 pi k phase)); left side: the same with (-1)^k on harmonic k (phase + 1/2). Below v_lo: angle = stand + "
    "a (angle - stand), a = 6x^5 - 15x^4 + 10x^3, x = v / v_lo; stride frequency f(v_lo) v / v_lo; stride length "
    "v / f(v), v_lo / f(v_lo) below v_lo. From v_lo up the stride frequency is the same cubic Hermite of its node "
    "values, except that its slope at the v_lo node is the one-sided three-point derivative from above (a corner)."
)
_OPTIONS = ("population", "gait", "model_set", "height_cm", "leg_length_option_m", "leg_length_m",
            "shoulder_factor", "shoulder", "harmonics", "tolerance_deg", "top_speed_mps", "extrapolate", "method")


#: The angles every table export holds (its metadata's ``angles``, before the side's note).
_ANGLES = ("hip = thigh to the vertical, knee = knee flexion, shoulder = upper arm to the vertical; "
           "flexion / forward positive; right side")


def export_metadata(info: dict, *, identity: tuple, table_keys: tuple, units: dict, body: dict,
                    options: dict | None = None, side_note: str = "", plan_omits: tuple = ()) -> dict:
    """The metadata layout every table export shares (JSON-ready), in its key order.

    ``identity`` is (format, format version); ``info`` the table's ``info`` (its ``coefficients``
    record goes to ``coefficients``, ``table_keys`` of it to ``table``, the rest, less
    ``plan_omits``, to ``plan``); ``units`` the export's own units between the angle's and the
    stride frequency's; ``body`` its own fields, after ``phase``; ``side_note`` follows "right side".
    """
    info = dict(info)
    coefficients = info.pop("coefficients", None)
    return {
        "format": identity[0], "format_version": identity[1], "gaitdata_version": __version__,
        "coefficients": coefficients,
        "table": {key: info.get(key) for key in table_keys},
        "units": {"speed": "m/s", "phase": "cycles of the right leg", "angle": "deg", **units,
                  "stride_frequency": "Hz"},
        "angles": _ANGLES + side_note,
        "phase": PHASE_DEFINITION,
        **body,
        "options": dict(options or {}),
        "plan": json_ready({k: v for k, v in info.items() if k not in plan_omits}),
    }


def compact_metadata(table: CompactTable, *, options: dict | None = None) -> dict:
    """What made the compact table, how to read it, its error and size (JSON-ready; no arrays)."""
    body = {
        "rule": COMPACT_RULE,
        "feed_forward": FEED_FORWARD_RULE + " The series and the cubics in speed differentiate exactly (d/d phase of "
                        "a cos + b sin (2 pi k phase) is 2 pi k (b cos - a sin)); below v_lo by the product rule "
                        "with the amplitude a.",
        "speed_nodes": int(table.speeds_mps.size), "lowest_speed_mps": float(table.lowest_speed_mps),
        "max_error_deg": table.info.get("max_error_deg"),
        "max_error_checked": "against the planner (plan_angles on the table's SpeedPlan), both sides, every joint, "
                             "at 1024 phases k/1024, at every speed node, 7 points inside every speed interval and "
                             "2000 evenly spaced speeds",
        "data_bytes": int(table.data_bytes),
    }
    return export_metadata(table.info, identity=(COMPACT_FORMAT, COMPACT_FORMAT_VERSION), table_keys=_OPTIONS,
                           units={"coefficient": "deg"}, body=body, options=options,
                           side_note=" (the left is half a cycle later)", plan_omits=("max_error_deg", "data_bytes"))


def compact_document(table: CompactTable, metadata: dict) -> dict:
    """The JSON document: the metadata and every stored number (codes as integers)."""
    return dict(metadata, speeds_mps=table.speeds_mps.tolist(), stride_frequency_hz=table.stride_frequency_hz.tolist(),
                break_nodes=list(table.break_nodes),
                joints={j: {"harmonics": table.harmonics[j], "scales_deg": table.scales[j].tolist(),
                            "codes": table.codes[j].astype(int).tolist()} for j in TABLE_JOINTS},
                envelope_deg={"low": table.envelope_low_deg.tolist(), "high": table.envelope_high_deg.tolist(),
                              "per": "speed interval (rows) x hip, knee, shoulder (columns)"})


def c_pair_paths(path) -> tuple[Path, Path]:
    """The ``.c`` and ``.h`` a C export writes for ``--out`` ``NAME.c``, ``NAME.h`` or ``NAME``."""
    path = Path(path)
    base = path.with_suffix("") if path.suffix.lower() in (".c", ".h") else path
    return base.with_name(base.name + ".c"), base.with_name(base.name + ".h")


def write_json_document(path: Path, document: dict) -> list[Path]:
    """Write a table's JSON document compactly and atomically (one line and a newline); return ``[path]``."""
    with atomic_open(path, "w", encoding="utf-8", newline="") as handle:
        # dumps, not dump: dump streams through json's Python encoder, dumps (no indent) is its C one; same text
        handle.write(json.dumps(document, separators=(",", ":")) + "\n")
    return [path]


def write_c_pair(path, texts) -> list[Path]:
    """Write the ``.c`` and ``.h`` of `c_pair_paths` together (both or neither); return both paths.

    ``texts`` is a callable ``(header_name, stem) -> (source, header)``.
    """
    source_path, header_path = c_pair_paths(path)
    source, header = texts(header_path.name, header_path.stem)
    with atomic_pair(source_path, header_path, "wb") as (c_handle, h_handle):
        c_handle.write(source.encode("utf-8"))
        h_handle.write(header.encode("utf-8"))
    return [source_path, header_path]


def write_compact(table: CompactTable, path, fmt: str, *, options: dict | None = None, c_text=None) -> list[Path]:
    """Write the compact table as ``fmt`` (``csv``, ``json`` or ``c``) atomically; return the paths written.

    ``c_text`` makes the C pair: a callable ``(table, metadata, header_name, stem) -> (source, header)``.
    """
    metadata = compact_metadata(table, options=options)
    path = Path(path)
    if fmt == "json":
        return write_json_document(path, compact_document(table, metadata))
    if fmt == "c":
        return write_c_pair(path, lambda header_name, stem: c_text(table, metadata, header_name, stem))
    with atomic_open(path, "w", encoding="utf-8", newline="") as handle:
        handle.write(_csv(table, metadata))
    return [path]


def _csv(table: CompactTable, metadata: dict) -> str:
    columns = ["speed_mps", "stride_frequency_hz"]
    values = [table.speeds_mps[:, None], table.stride_frequency_hz[:, None]]
    for joint in TABLE_JOINTS:
        columns.append(f"{joint}_a0_deg")
        for k in range(1, table.harmonics[joint] + 1):
            columns += [f"{joint}_a{k}_deg", f"{joint}_b{k}_deg"]
        values.append(table.coefficients(joint))
    rows = np.concatenate(values, axis=1)
    out = io.StringIO()
    out.write(header_lines(dict(metadata, columns=columns), title="gaitdata compact table"))
    out.write(",".join(columns) + "\n")
    out.write(format_rows(",".join(["%.17g"] * len(columns)) + "\n", rows))
    return out.getvalue()
