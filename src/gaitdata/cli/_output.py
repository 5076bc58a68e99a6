"""Output options of the commands that write setpoints: format, units, derivative columns, joint map, metadata."""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

from .._atomic import refuse_inputs_as_outputs
from ..document import default_path
from ..errors import InputValueError
from ..exports import RELATIVE_TO, osi_bones
from ..trajectory.output import JOINTS
from ..trajectory.writer import FORMATS, METADATA_MODES, UNITS, OutputOptions, read_joint_map, sidecar_path

__all__ = ["add_output_options", "output_options", "output_format", "write_output", "recorded_options",
           "refuse_overwriting_inputs", "setpoint_outputs"]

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


def setpoint_outputs(args) -> list:
    """The files ``--out`` (and ``--metadata sidecar``) write, as ``(name, path)`` pairs."""
    out = getattr(args, "out", None)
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
    parser.add_argument("--format", choices=FORMATS,
                        help="csv (default) or npz (NumPy: values, columns, metadata); default from --out's suffix")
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
    """``--format``, else ``npz`` for an ``--out`` ending in ``.npz``, else ``csv``."""
    if args.format is not None:
        return args.format
    out = getattr(args, "out", None)
    return "npz" if out is not None and Path(out).suffix.lower() == ".npz" else "csv"


def output_options(args) -> OutputOptions:
    """The `OutputOptions` the arguments ask for, checked before anything is planned."""
    mapping = None
    if getattr(args, "joint_map", None) is not None:
        mapping = read_joint_map(args.joint_map, joints=JOINTS)
    out = getattr(args, "out", None)
    if args.metadata == "sidecar" and out is None:
        raise InputValueError("--metadata sidecar needs --out FILE (the JSON is written beside it as FILE.json)")
    if args.osi_bones is not None and (args.units or args.derivatives or mapping is not None):
        raise InputValueError("--osi-bones writes bone orientations in rad; it takes no --units, --derivatives "
                              "or --joint-map")
    if output_format(args) == "npz" and args.metadata == "header":
        raise InputValueError("--metadata header is for CSV; an .npz file always holds its metadata")
    return OutputOptions(units=args.units or "deg", derivatives=args.derivatives, joint_map=mapping,
                         metadata=args.metadata, options=recorded_options(args))


def write_output(args, source, options: OutputOptions) -> None:
    """Write ``source`` (setpoints with ``to_csv``/``to_npz``) to ``--out`` or stdout, in ``output_format``."""
    fmt = output_format(args)
    target = sys.stdout if args.out is None else args.out
    if args.osi_bones is not None:
        source = osi_bones(source, relative_to=args.osi_bones)
    if fmt == "npz":
        source.to_npz(target, **_fields(options))
    else:
        source.to_csv(target, **_fields(options))


def _fields(options: OutputOptions) -> dict:
    return {"units": options.units, "derivatives": options.derivatives, "joint_map": options.joint_map,
            "metadata": options.metadata, "options": options.options}
