"""Output options of the commands that write setpoints: format, units, derivative columns, joint map, metadata.

``trajectory``, ``scenario run`` and ``scenario from-xosc`` take them all from `add_output_options`
and write through `write_output`: CSV or ``.npz`` setpoints, or an ASAM OSI trace (``--format
osi|mcap``: `gaitdata.exports.osi_trace`) of the planned run.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .._atomic import refuse_inputs_as_outputs
from ..document import default_path
from ..errors import InputValueError
from ..exports import RELATIVE_TO, osi_bones
from ..exports.osi_trace import TRACE_FORMATS, require_trace_writer, write_osi_trace
from ..trajectory.output import JOINTS
from ..trajectory.writer import FORMATS, METADATA_MODES, UNITS, OutputOptions, read_joint_map, sidecar_path

__all__ = ["OUTPUT_FORMATS", "add_output_options", "output_options", "output_format", "output_suffix",
           "write_output", "recorded_options", "refuse_overwriting_inputs", "setpoint_outputs", "writes_a_trace"]

#: ``--format``'s choices: the setpoint files and the OSI traces.
OUTPUT_FORMATS = FORMATS + TRACE_FORMATS
#: The options a trace takes none of (it holds SI units, every bone, no columns), with their names.
_COLUMN_OPTIONS = (("units", "--units"), ("derivatives", "--derivatives"), ("joint_map", "--joint-map"),
                   ("osi_bones", "--osi-bones"), ("metadata", "--metadata"))

#: Options that name a file a command reads, and how a message names each.
_INPUT_OPTIONS = (("speed_profile", "--speed-profile"), ("joint_map", "--joint-map"))


def refuse_overwriting_inputs(args, outputs) -> None:
    """Refuse (one line, before anything is planned) an output that is one of the files the command reads.

    The inputs are the speed profile, the joint map and the coefficient file (``--coefficients``, or the
    packaged one); ``outputs`` are ``(name, path)`` pairs (None: stdout).
    """
    coefficients = getattr(args, "coefficients", None) or default_path()
    inputs = [(label, getattr(args, name, None)) for name, label in _INPUT_OPTIONS]
    inputs.append(("coefficient", coefficients))
    refuse_inputs_as_outputs(outputs, inputs)


def setpoint_outputs(args, *, out=None) -> list:
    """The files ``--out`` (or ``out``; and ``--metadata sidecar``) write, as ``(name, path)`` pairs."""
    out = getattr(args, "out", None) if out is None else out
    if out is None:
        return []
    pairs = [("--out", out)]
    if getattr(args, "metadata", None) == "sidecar":
        pairs.append(("--metadata sidecar", sidecar_path(out)))
    return pairs


def add_output_options(parser: argparse.ArgumentParser, *, joint_map: bool = True) -> None:
    """Add ``--format``, ``--units``, ``--derivatives``, ``--joint-map``, ``--osi-bones``, ``--metadata``.

    ``--out`` is the command's own.
    """
    parser.add_argument("--format", choices=OUTPUT_FORMATS,
                        help="csv (default) or npz (NumPy: values, columns, metadata), or an ASAM OSI trace of "
                             "GroundTruth messages (the pedestrian and its skeleton, every sample): osi (the binary "
                             "trace; the 'osi' extra) or mcap (the 'mcap' extra); default from --out's suffix")
    parser.add_argument("--units", choices=UNITS, help="angles in deg (default) or rad")
    parser.add_argument("--derivatives", action="store_true",
                        help="add each joint's velocity and acceleration (numpy.gradient, as the motor check)")
    if joint_map:
        parser.add_argument("--joint-map", metavar="FILE.csv", type=Path,
                            help="CSV joint,sign,offset_deg for drives whose zero or direction differs: "
                                 "written = sign x angle + offset")
    parser.add_argument("--osi-bones", choices=RELATIVE_TO,
                        help="write ASAM OSI-style bone orientations instead (thigh, shank, upper arm; rad; "
                             "yaw, pitch, roll), relative to the skeleton root (as OSI says) or to the parent bone")
    parser.add_argument("--metadata", choices=METADATA_MODES,
                        help="record what made the file: 'header' = '#' comment lines atop the CSV "
                             "(pandas: read_csv(path, comment='#')), 'sidecar' = <out>.json beside it")


def recorded_options(args) -> dict:
    """Every option of the command as given (for the metadata), paths as text."""
    return {key: (str(value) if isinstance(value, Path) else value) for key, value in sorted(vars(args).items())
            if key != "func" and not callable(value)}


def output_format(args) -> str:
    """``--format``, else the one ``--out``'s suffix names (``.npz``, ``.osi``, ``.mcap``), else ``csv``."""
    if args.format is not None:
        return args.format
    out = getattr(args, "out", None)
    suffix = "" if out is None else Path(out).suffix.lower().lstrip(".")
    return suffix if suffix in OUTPUT_FORMATS else "csv"


def output_suffix(args) -> str:
    """The file suffix of ``output_format`` (``.csv``, ``.npz``, ``.osi``, ``.mcap``)."""
    return "." + output_format(args)


def writes_a_trace(args) -> bool:
    """Whether the output is an OSI trace (`TRACE_FORMATS`), which needs the whole plan, not a stream."""
    return output_format(args) in TRACE_FORMATS


def output_options(args, *, to_file: bool | None = None) -> OutputOptions:
    """The `OutputOptions` the arguments ask for, checked before anything is planned.

    ``to_file``: whether the output goes to a file (default: ``--out`` was given).
    """
    mapping = None
    if getattr(args, "joint_map", None) is not None:
        mapping = read_joint_map(args.joint_map, joints=JOINTS)
    to_file = getattr(args, "out", None) is not None if to_file is None else to_file
    fmt = output_format(args)
    if fmt in TRACE_FORMATS:
        _check_trace(args, fmt, to_file)
    if args.metadata == "sidecar" and not to_file:
        raise InputValueError("--metadata sidecar needs --out FILE (the JSON is written beside it as FILE.json)")
    if args.osi_bones is not None and (args.units or args.derivatives or mapping is not None):
        raise InputValueError("--osi-bones writes bone orientations in rad; it takes no --units, --derivatives "
                              "or --joint-map")
    if fmt == "npz" and args.metadata == "header":
        raise InputValueError("--metadata header is for CSV; an .npz file always holds its metadata")
    return OutputOptions(units=args.units or "deg", derivatives=args.derivatives, joint_map=mapping,
                         metadata=args.metadata, options=recorded_options(args))


def _check_trace(args, fmt: str, to_file: bool) -> None:
    """A trace goes to a file, takes none of the column options, and needs its extra (one line each)."""
    if not to_file:
        raise InputValueError(f"--format {fmt} writes a binary file, not text for stdout: give --out FILE.{fmt}")
    # what made the trace goes beside it (an .mcap file holds it too): a sidecar, never a text header
    given = [label for name, label in _COLUMN_OPTIONS if getattr(args, name, None) and name != "metadata"]
    if args.metadata == "header":
        given.append("--metadata header (--metadata sidecar writes what made it beside it)")
    if given:
        raise InputValueError(f"--format {fmt} writes OSI GroundTruth messages (SI units, every bone); it takes no "
                              + ", ".join(given))
    require_trace_writer(fmt)


def write_output(args, source, options: OutputOptions, *, out=None, height_m=None) -> None:
    """Write ``source`` in ``output_format`` to ``out`` (default ``--out``; stdout when neither).

    Setpoints (``to_csv``/``to_npz``, or their OSI bone orientations with ``--osi-bones``), or the
    planned run as an OSI trace (``source`` then a whole `Trajectory`; ``height_m``, m, or a function
    giving it, sizes the skeleton).
    """
    fmt = output_format(args)
    target = out if out is not None else args.out
    if fmt in TRACE_FORMATS:
        write_osi_trace(target, source, height_m=height_m() if callable(height_m) else height_m, fmt=fmt,
                        metadata=options.metadata, options=options.options)
        return
    target = sys.stdout if target is None else target
    if args.osi_bones is not None:
        source = osi_bones(source, relative_to=args.osi_bones)
    if fmt == "npz":
        source.to_npz(target, **_fields(options))
    else:
        source.to_csv(target, **_fields(options))


def _fields(options: OutputOptions) -> dict:
    return {"units": options.units, "derivatives": options.derivatives, "joint_map": options.joint_map,
            "metadata": options.metadata, "options": options.options}
