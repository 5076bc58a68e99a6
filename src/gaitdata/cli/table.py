"""``gaitdata table``: the controller's tables as CSV, JSON or C (a ``.c`` and a ``.h``).

``--table accurate`` (the default for CSV and JSON) is the `LookupTable` GaitController reads;
``--table compact`` (the default for C) the `CompactTable`, which the C files hold with the C
controller. ``--phase-points`` shapes only the accurate table, so giving it picks that table.

``--joint-map FILE.csv`` (the file ``trajectory --joint-map`` reads, `read_joint_map`): the C
controller gets the map's constants and ``gd_motor`` (`gaitdata.exports.c_joint_map`: the numbers
`GaitController(joint_map=...).motor()` gives); a CSV or JSON table records it in its metadata
(``options.joint_map``: the joints, the rule, where it is applied; the table's values stay the
joints' deg). The accurate table's C, which has no controller, refuses it. Without it every
output is byte for byte that of before (no ``joint_map`` in the recorded options).
"""

from __future__ import annotations

import sys
from functools import partial
from pathlib import Path

from ..controller import COMPACT_TOLERANCE_DEG, PHASE_POINTS, TOLERANCE_DEG, build_compact_table, build_table
from ..errors import InputValueError
from ..exports import TABLE_FORMATS, write_table
from ..exports.c_joint_map import joint_map_record
from ..exports.compact import write_compact
from ..exports.table import stride_path
from ..trajectory import METHODS, check_shoulder_factor
from ..trajectory.joint_map import read_joint_map
from ..trajectory.output import JOINTS, check_csv_path
from ._args import add_body_size, add_shoulder_rule, load_model, number, plan_request
from ._output import recorded_options, refuse_overwriting_inputs
from ._warnings import flush

__all__ = ["add_command"]

_SUFFIX_FORMAT = {".csv": "csv", ".json": "json", ".h": "c", ".c": "c"}
TABLE_KINDS = ("accurate", "compact")


def add_command(subparsers) -> None:
    """Register ``gaitdata table``."""
    p = subparsers.add_parser(
        "table", help="joint angles over speed x gait phase (CSV, JSON), or the C controller and its table (.c, .h)",
        description="Write the hip, knee and shoulder angles of the right side against speed and gait phase, and the "
                    "stride frequency against speed, for a population and body size. --table accurate: the lookup "
                    "table GaitController reads (values and slopes on a speed x phase grid). --table compact: "
                    "harmonics in phase, cubic in speed, 16-bit codes (about 10 KB, within 0.1 deg of the planner). "
                    "--format c writes NAME.c and NAME.h: with the compact table (the default for C) the C controller "
                    "and its table; with the accurate one its arrays and reference functions (gd_angles_deg, "
                    "gd_stride_frequency_hz).",
    )
    p.add_argument("--out", metavar="FILE", type=Path, required=True,
                   help="write here (atomically); an accurate CSV also writes FILE.stride.csv beside it; C writes "
                        "NAME.c and NAME.h for FILE NAME.c, NAME.h or NAME")
    p.add_argument("--format", choices=TABLE_FORMATS,
                   help="csv, json or c (default from --out's suffix: .csv, .json, .c or .h)")
    p.add_argument("--table", choices=TABLE_KINDS,
                   help="accurate (default for csv and json, and whenever --phase-points is given) or compact "
                        "(default for c)")
    add_body_size(p)
    p.add_argument("--shoulder-factor", metavar="F", default="1.0",
                   help="arm swing x F (default 1.0; see --shoulder)")
    add_shoulder_rule(p)
    p.add_argument("--method", choices=METHODS[:2], default="template",
                   help="template warp (default) or quintic smootherstep through the extrema")
    p.add_argument("--max-speed", metavar="V", help="top of the table, m/s (default: the top of the gaits' domains)")
    p.add_argument("--phase-points", metavar="P",
                   help=f"phase nodes per cycle of the accurate table (default {PHASE_POINTS})")
    p.add_argument("--tolerance-deg", metavar="D",
                   help=f"speed nodes are added until the table is within D deg of the planner where it is checked "
                        f"(default {TOLERANCE_DEG} accurate: linear interpolation at every interval's middle; "
                        f"{COMPACT_TOLERANCE_DEG} compact: a quarter, half and three quarters into every interval)")
    p.add_argument("--joint-map", metavar="FILE.csv", type=Path,
                   help="the drives' map (joint,sign,offset_deg[,gear_ratio,counts_per_rev], as trajectory "
                        "--joint-map): the C controller gets gd_motor (each joint's motor position, velocity and "
                        "acceleration, as GaitController.motor()); CSV and JSON record it in the metadata")
    p.set_defaults(func=run)


def run(args) -> int:
    """Build the table, write it, say what was written."""
    fmt = args.format or _SUFFIX_FORMAT.get(args.out.suffix.lower())
    if fmt is None:
        raise InputValueError(f"--out {args.out}: give --format ({', '.join(TABLE_FORMATS)}) "
                              "or a .csv, .json, .c or .h name")
    kind = args.table or ("compact" if fmt == "c" and args.phase_points is None else "accurate")
    if kind == "compact" and args.phase_points is not None:
        raise InputValueError("--phase-points shapes the accurate table; the compact table has no phase nodes "
                              "(give --table accurate, or leave out --phase-points)")
    mapping = _joint_map(args, fmt, kind)
    out = check_csv_path(args.out, label="--out")
    refuse_overwriting_inputs(args, [("--out", out)] + ([("--out's stride table", stride_path(out))] if fmt == "csv"
                                                        else []))
    factor = check_shoulder_factor(args.shoulder_factor)
    top = None if args.max_speed is None else number(args.max_speed, "--max-speed", "m/s")
    default_tolerance = COMPACT_TOLERANCE_DEG if kind == "compact" else TOLERANCE_DEG
    tolerance = default_tolerance if args.tolerance_deg is None else number(args.tolerance_deg, "--tolerance-deg",
                                                                            "deg")
    # the plan's options as every command gives them (`plan_request`); the table's own beside them
    options = dict(request=plan_request(args, shoulder_factor=factor), max_speed_mps=top, tolerance_deg=tolerance)
    if kind == "compact":
        model = load_model(args)
        table = build_compact_table(model, **options)
        shape = f"{table.speeds_mps.size} speeds (0-{table.top_speed_mps:.3f} m/s) x harmonics " + ", ".join(
            f"{joint} {k}" for joint, k in table.harmonics.items()) + (
            f", within {table.info['max_error_deg']:.3f} deg of the planner, {table.data_bytes} bytes of data")
    else:
        points = _phase_points(args.phase_points)
        model = load_model(args)
        table = build_table(model, phase_points=points, **options)
        shape = f"{table.speeds_mps.size} speeds (0-{table.top_speed_mps:.3f} m/s) x {table.phase_points} phases"
    flush()  # the table is built: its warnings come before what was written
    written = _write(table, out, fmt, args, mapping)
    info = table.info
    for note in info.get("notes", []):
        print(f"gaitdata: note: {note}", file=sys.stderr)
    mapped = "" if mapping is None else f", drives' map {args.joint_map} " + (
        "(gd_motor)" if fmt == "c" else "(recorded in the metadata)")
    print(f"wrote {', '.join(map(str, written))}: {kind} table, {shape}, {info['model_set']} {info['population']}, "
          f"values_version {info['coefficients']['values_version']}{mapped}")
    return 0


#: Where a table's joint map is applied, as its metadata and the summary line say.
_APPLIED = {"c": "in the C: gd_motor(&setpoints, &motor) after each update gives the drives' position, velocity "
                 "and acceleration (GaitController(joint_map=...).motor())",
            "table": "not to the table's values (joint side, deg): recorded for the controller, "
                     "GaitController(table=..., joint_map=FILE).motor(), which applies it after each update"}


def _joint_map(args, fmt: str, kind: str):
    """``--joint-map``'s map, read and checked before the table is built (None without it)."""
    if args.joint_map is None:
        return None
    if fmt == "c" and kind == "accurate":
        raise InputValueError("--joint-map: the accurate table's C has reference functions and no controller, so "
                              "no motor setpoints to map; give --table compact (the C controller's gd_motor) or "
                              "write CSV or JSON (the map recorded in the metadata)")
    return read_joint_map(args.joint_map, joints=JOINTS)


def _write(table, out: Path, fmt: str, args, mapping) -> list:
    """Write the table with its recorded options (the map's record in them only when one is given)."""
    options = recorded_options(args)
    if mapping is None:
        del options["joint_map"]       # the option's absence leaves the metadata as it was before it existed
        return write_table(table, out, fmt, options=options)
    options["joint_map"] = joint_map_record(mapping, applied=_APPLIED["c" if fmt == "c" else "table"])
    if fmt != "c":
        return write_table(table, out, fmt, options=options)
    from ..exports.c_controller import c_files  # the controller's C is generated only when asked for

    return write_compact(table, out, fmt, options=options, c_text=partial(c_files, joint_map=mapping))


def _phase_points(text) -> int:
    if text is None:
        return PHASE_POINTS
    points_text = str(text).strip()
    if not points_text.isdigit():
        raise InputValueError(f"--phase-points {text!r} must be a whole number from 16 to 4096")
    return int(points_text)
