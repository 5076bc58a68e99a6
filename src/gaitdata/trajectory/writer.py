"""Writing setpoints block by block: CSV (the default bytes unchanged) and ``.npz``, with what an auditor needs.

Options (all off by default, so that the default CSV is byte for byte what it always was):

- ``metadata="header"``: ``#`` comment lines atop the CSV holding a JSON document (gaitdata
  version, the coefficient file's ``values_version``, ``content_sha256`` and ``values_note``,
  every option, the plan, ``gaits_used``, ``notes``, the columns with units and the meaning of
  ``phase``); ``pandas.read_csv(path, comment="#")`` and ``numpy.loadtxt`` skip them;
  ``metadata="sidecar"``: the same document as JSON beside the output (``<out>.json``), the two
  written together (both or neither);
- ``derivatives=True``: velocity and acceleration of every joint, ``<joint>_velocity_dps`` and
  ``<joint>_accel_dps2``, by `numpy.gradient` (applied twice, as `motor_requirements` does),
  exact across blocks;
- ``units="rad"``: angles in rad (``<joint>_rad``, ``_velocity_radps``, ``_accel_radps2``);
- ``joint_map``: per joint ``sign`` (+1 or -1) and ``offset_deg`` for drives whose zero or
  direction differs: written value = sign x angle + offset (velocity and acceleration x sign);
  optionally ``gear_ratio`` (motor turns per joint turn) and ``counts_per_rev`` (encoder counts
  per motor turn): the motor side, ``(sign x angle + offset) x gear`` deg, or x counts / 360 in
  counts (columns ``<joint>_counts``, ``_velocity_cps``, ``_accel_cps2``). `JointMap.position`
  and `JointMap.rate_scale` are the one definition (the controller's `GaitController.motor` too).

``.npz`` files hold ``values`` (n, C) float64, ``columns`` (C,) and ``metadata`` (the JSON
document as a string), written as the samples come (memory flat in the duration); read them with
`read_npz`.

Writes to a path are atomic (`gaitdata._atomic`): a failure or an interrupt leaves the previous
file. Every block is formatted as it is planned, so memory stays flat however long the run.
"""

from __future__ import annotations

import io
import json
import math
import zipfile
from collections.abc import Iterator
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from .._atomic import atomic_open, atomic_pair, describe_os_error, is_direct
from .._checks import check_choice
from .._version import __version__
from ..document import default_path
from ..errors import InputValueError, OutputError
from .differences import derivatives
from .joint_map import JointMap, map_rule, read_joint_map

__all__ = ["PHASE_DEFINITION", "FORMATS", "UNITS", "METADATA_MODES", "JointMap", "read_joint_map",
           "OutputOptions", "Writable", "setpoint_columns", "setpoint_blocks", "metadata_document",
           "write_csv_blocks", "write_npz_blocks", "write_output", "read_npz", "sidecar_path",
           "check_csv_path", "header_lines", "format_rows", "coefficients_record", "json_ready", "CSV_BLOCK_ROWS",
           "unreleased_values_line", "WriteProgress"]

#: What the ``phase`` column is (written into every metadata document and the README).
PHASE_DEFINITION = (
    "phase: gait cycles of the right leg since t = 0, cumulative. The integer part counts completed "
    "right-leg strides; the fraction is the position in the gait cycle (0 = right heel contact, "
    "0.6 = 60 % of the cycle); the left leg is half a cycle later (phase + 0.5). Its rate is the "
    "stride frequency: phase is the trapezoidal integral of the stride frequency (Hz) at the "
    "sample speeds, so it stops when the mannequin stands."
)
FORMATS = ("csv", "npz")
UNITS = ("deg", "rad")
METADATA_MODES = ("header", "sidecar")
#: Rows formatted per write (bounds the temporary text to a few MB).
CSV_BLOCK_ROWS = 8192
_FORMAT_ID = "gaitdata-setpoints"
_FORMAT_VERSION = "1.0.0"
_UNIT_OF_SUFFIX = {"_counts": "counts", "_cps": "counts/s", "_cps2": "counts/s^2",
                   "_s": "s", "_mps": "m/s", "_deg": "deg", "_rad": "rad", "_dps": "deg/s", "_radps": "rad/s",
                   "_dps2": "deg/s^2", "_radps2": "rad/s^2", "phase": "cycles"}
_RAD_SUFFIX = (("_deg", "_rad"), ("_dps", "_radps"), ("_dps2", "_radps2"))
def coefficients_record(model) -> dict:
    """Which coefficient file made an output: its path, ``values_version``, ``content_sha256``, ``values_note``."""
    path = model.path if model.path is not None else default_path()
    return {"path": str(path), "values_version": model.values_version, "content_sha256": model.content_sha256,
            "values_note": model.values_note}


@dataclass(frozen=True)
class OutputOptions:
    """How setpoints are written (see the module docstring); every default keeps the plain CSV.

    Attributes
    ----------
    units : {"deg", "rad"}
    derivatives : bool
    joint_map : JointMap or None
    metadata : {None, "header", "sidecar"}
    options : dict
        What the caller wants recorded in the metadata (e.g. every command-line option).
    """

    units: str = "deg"
    derivatives: bool = False
    joint_map: JointMap | None = None
    metadata: str | None = None
    options: dict = field(default_factory=dict)

    def __post_init__(self):
        check_choice("units", self.units, UNITS)
        if self.metadata is not None:
            check_choice("metadata", self.metadata, METADATA_MODES)


class Writable:
    """What can be written: ``columns``, ``len()``, ``blocks()`` of (C, m) arrays, and ``plan``."""

    @property
    def coefficients(self) -> dict:
        """The coefficient file's record (`coefficients_record`), known before anything is planned."""
        info = getattr(self, "info", None)
        if isinstance(info, dict) and "coefficients" in info:
            return info["coefficients"] or {}
        inner = getattr(self, "_setpoints", None)   # a view of other setpoints (OSI bones): theirs
        if isinstance(inner, Writable):
            return inner.coefficients
        return dict(getattr(self, "plan", {})).get("coefficients") or {}

    def to_csv(self, path_or_handle, **options) -> Path | None:
        """Write CSV (header row, one ``%.6f`` row per sample), block by block.

        Parameters
        ----------
        path_or_handle : str, Path or text file
            A path is written atomically (a temporary file beside it, then renamed), so that a
            failure or an interrupt leaves any previous file untouched; its directory must exist.
            An open text handle (e.g. ``sys.stdout``) is written to as it is.
        **options
            `OutputOptions` fields: ``units``, ``derivatives``, ``joint_map``, ``metadata``,
            ``options``.

        Returns
        -------
        Path or None
            The path written, or None for a handle.
        """
        return write_output(self, path_or_handle, "csv", OutputOptions(**options))

    def to_npz(self, path_or_handle, **options) -> Path | None:
        """Write ``.npz`` (``values``, ``columns``, ``metadata``), block by block; as `to_csv` otherwise."""
        return write_output(self, path_or_handle, "npz", OutputOptions(**options))


def setpoint_columns(columns, options: OutputOptions) -> tuple[str, ...]:
    """Names of the columns written for the source's ``columns`` and these options."""
    angles = [c for c in columns if c.endswith("_deg")]
    out = list(columns)
    if options.derivatives:
        out += [c[:-4] + "_velocity_dps" for c in angles] + [c[:-4] + "_accel_dps2" for c in angles]
    mapping = options.joint_map
    if mapping is not None and mapping.counts_per_rev:
        joint_of = {name: c[:-4] for c in angles for name in (c, c[:-4] + "_velocity_dps", c[:-4] + "_accel_dps2")}
        out = [mapping.column(c, joint_of[c]) if c in joint_of else c for c in out]
    if options.units == "rad":
        out = [_to_rad_name(c) for c in out]
    return tuple(out)


def _to_rad_name(column: str) -> str:
    for old, new in reversed(_RAD_SUFFIX):
        if column.endswith(old):
            return column[: -len(old)] + new
    return column


def setpoint_blocks(source, options: OutputOptions, *, rate_hz: float) -> Iterator[np.ndarray]:
    """The source's blocks with derivative rows, joint map and units applied (see `setpoint_columns`)."""
    columns = list(source.columns)
    angle_rows = [i for i, c in enumerate(columns) if c.endswith("_deg")]
    blocks = iter(source.blocks())
    if options.derivatives:
        if len(source) < 2:
            raise InputValueError("velocity and acceleration columns need at least 2 samples")
        blocks = _with_derivatives(blocks, angle_rows, 1.0 / rate_hz, len(source))
    joints = [columns[i][:-4] for i in angle_rows]
    # Rows of each joint's angle, and of its velocity and acceleration when they are written.
    extra = len(angle_rows) if options.derivatives else 0
    rows_of = [(row, [len(columns) + k, len(columns) + extra + k] if extra else [])
               for k, row in enumerate(angle_rows)]
    scale = math.pi / 180.0 if options.units == "rad" else 1.0
    mapping = options.joint_map
    for block in blocks:
        if mapping is None and scale == 1.0:
            yield block
            continue
        block = np.array(block, dtype=float)   # a copy: the source's buffer is not changed
        for joint, (row, derived) in zip(joints, rows_of):
            unit = 1.0 if mapping is not None and mapping.in_counts(joint) else scale    # counts: no rad
            block[row] = (mapping.position(joint, block[row]) if mapping else block[row]) * unit
            rate = (mapping.rate_scale(joint) if mapping else 1.0) * unit
            for other in derived:
                block[other] *= rate
        yield block


def _with_derivatives(blocks, rows: list, dt: float, n: int) -> Iterator[np.ndarray]:
    """Append velocity and acceleration rows of ``rows`` (`gaitdata.trajectory.differences`) to each block.

    Each sample's values need its two neighbours on each side, so the output runs two samples
    behind the input: the last two samples of a block come out with the next one. The values
    equal the differences over the whole run, bit for bit (the same differences in the same order),
    and so what `motor_requirements` computes.
    """
    carry, carry_start, emitted = None, 0, 0
    for block in blocks:
        ext = np.array(block, dtype=float) if carry is None else np.concatenate([carry, block], axis=1)
        start = carry_start
        end = start + ext.shape[1]
        last = end if end == n else end - 2
        if last > emitted and ext.shape[1] >= 2:
            velocity, accel = derivatives(ext[rows], dt)
            part = slice(emitted - start, last - start)
            yield np.concatenate([ext[:, part], velocity[:, part], accel[:, part]])
            emitted = last
        keep = max(emitted - 2, start)
        carry, carry_start = ext[:, keep - start:], keep


def metadata_document(source, columns: tuple, options: OutputOptions, *, fmt: str, plan=None) -> dict:
    """The metadata of an output: what made it, every option, and what each column means.

    Parameters
    ----------
    source : object with ``plan``
        The setpoints (its ``plan`` may be given as ``plan`` when already read).
    columns : tuple of str
        The columns written.
    options : OutputOptions
    fmt : {"csv", "npz"}

    Returns
    -------
    dict
        JSON-ready.
    """
    plan = dict(source.plan if plan is None else plan)
    coefficients = plan.pop("coefficients", None)
    document = {
        "format": _FORMAT_ID, "format_version": _FORMAT_VERSION, "gaitdata_version": __version__,
        "coefficients": coefficients,
        "file_format": fmt,
        "columns": [{"name": c, "unit": _unit(c)} for c in columns],
        "phase": PHASE_DEFINITION,
        "units": options.units,
        "derivatives": ("velocity and acceleration by fourth-order central differences of the angle "
                        "(five samples), numpy.gradient's second-order ones within two samples of the ends: "
                        "the differences motor_requirements uses") if options.derivatives else None,
        "joint_map": None if options.joint_map is None else dict(
            options.joint_map.to_dict(), rule=map_rule(options.joint_map)),
        "gaits_used": plan.get("gaits_used"),
        "notes": plan.get("notes"),
        "options": dict(options.options),
        "plan": plan,
    }
    return json_ready(document)


def _unit(column: str) -> str:
    for suffix in sorted(_UNIT_OF_SUFFIX, key=len, reverse=True):
        if column.endswith(suffix):
            return _UNIT_OF_SUFFIX[suffix]
    return ""


def json_ready(value):
    """JSON-ready: numpy scalars and arrays to Python, non-finite floats to None."""
    if isinstance(value, dict):
        return {str(k): json_ready(v) for k, v in value.items()}
    if isinstance(value, (list, tuple)):
        return [json_ready(v) for v in value]
    if isinstance(value, np.ndarray):
        return json_ready(value.tolist())
    if isinstance(value, (np.floating, float)):
        return float(value) if math.isfinite(value) else None
    if isinstance(value, np.integer):
        return int(value)
    if isinstance(value, (np.bool_,)):
        return bool(value)
    if isinstance(value, Path):
        return str(value)
    return value


def unreleased_values_line(coefficients: dict) -> str:
    """A ``#`` comment line saying that the values are not a release's (``values_note``), or "" when they are.

    Written atop every CSV made from such a file, metadata or not, so that the file itself says so.
    """
    note = (coefficients or {}).get("values_note")
    return f"# gaitdata: warning: coefficient file {coefficients.get('path')}: {note}\n" if note else ""


def header_lines(document: dict, *, title: str = "gaitdata setpoints") -> str:
    """The metadata as ``#`` comment lines (the JSON document, one line of it per comment line)."""
    lines = [f"{title}: metadata as JSON on the lines below (strip '# ' to read it); "
             "pandas.read_csv(path, comment='#') reads the data"] + json.dumps(document, indent=1).splitlines()
    return "".join(f"# {line}\n" for line in lines)


@dataclass
class WriteProgress:
    """What a direct write (stdout, a FIFO, a device) has handed on: whole rows, flushed, and the last time."""

    rows: int = 0
    last_time_s: float | None = None

    def said(self, total: int) -> str:
        """``"N of M rows (t = 0-T s), each whole"``, or that none went out."""
        if not self.rows:
            return f"none of the {total} rows went out"
        return f"{self.rows} of {total} rows went out (t up to {self.last_time_s:.6g} s), each whole"


def write_csv_blocks(handle, columns, blocks, *, header: str = "", progress: WriteProgress | None = None) -> None:
    """Write ``header`` (comment lines), the column names and every block as ``%.6f`` rows.

    With ``progress`` (a direct write) every piece of `CSV_BLOCK_ROWS` rows is flushed before it is
    counted, so that ``progress`` says what went out.
    """
    handle.write(header)
    handle.write(",".join(columns) + "\n")
    row_format = ",".join(["%.6f"] * len(columns)) + "\n"
    for block in blocks:
        rows = block.T
        for begin in range(0, rows.shape[0], CSV_BLOCK_ROWS):
            piece = rows[begin:begin + CSV_BLOCK_ROWS]
            handle.write(format_rows(row_format, piece))
            if progress is not None:
                handle.flush()
                progress.rows += piece.shape[0]
                progress.last_time_s = float(piece[-1, 0])


def format_rows(row_format: str, rows: np.ndarray) -> str:
    """Rows of numbers as text (Python's ``%`` on a whole block: as pandas' ``float_format`` writes them)."""
    return (row_format * rows.shape[0]) % tuple(rows.ravel().tolist())


def write_npz_blocks(handle, columns, blocks, n: int, metadata) -> None:
    """Write an uncompressed ``.npz``: ``values`` (n, C) streamed from the blocks, ``columns``, ``metadata``.

    ``metadata`` is a callable giving the JSON document once every block is written.
    """
    with zipfile.ZipFile(handle, "w", compression=zipfile.ZIP_STORED, allowZip64=True) as archive:
        with archive.open("values.npy", "w", force_zip64=True) as entry:
            np.lib.format.write_array_header_1_0(entry, {"descr": np.dtype(float).str, "fortran_order": False,
                                                         "shape": (n, len(columns))})
            written = 0
            for block in blocks:
                entry.write(np.ascontiguousarray(block.T, dtype=float).tobytes())
                written += block.shape[1]
            if written != n:  # pragma: no cover - the sources give exactly n samples
                raise InputValueError(f"npz writer: {written} samples written, {n} announced")
        _npy_entry(archive, "columns.npy", np.array(list(columns)))
        _npy_entry(archive, "metadata.npy", np.array(json.dumps(metadata(), indent=1)))


def _npy_entry(archive: zipfile.ZipFile, name: str, array: np.ndarray) -> None:
    with archive.open(name, "w") as entry:
        np.lib.format.write_array(entry, array, allow_pickle=False)


def read_npz(path):
    """Read an ``.npz`` that `Writable.to_npz` wrote: a `Table` of its columns, ``attrs["metadata"]``."""
    from .output import Table

    with np.load(path, allow_pickle=False) as data:
        values, columns, metadata = data["values"], [str(c) for c in data["columns"]], str(data["metadata"])
    return Table(dict(zip(columns, values.T)), attrs={"metadata": json.loads(metadata)})


def sidecar_path(path) -> Path:
    """Where ``metadata="sidecar"`` writes the JSON beside an output: ``<path>.json``."""
    return Path(str(path) + ".json")


def write_output(source, path_or_handle, fmt: str, options: OutputOptions) -> Path | None:
    """Write a source of setpoints (a `Trajectory` or `SetpointStream`) as CSV or ``.npz``.

    Returns the path written, or None for a handle.
    """
    check_choice("format", fmt, FORMATS)
    columns = setpoint_columns(source.columns, options)
    rate = float(source.plan["rate_hz"]) if options.derivatives else 1.0
    handle_given = hasattr(path_or_handle, "write")
    if options.metadata == "sidecar" and handle_given:
        raise InputValueError("sidecar metadata needs a file to write beside; give a path, or use metadata='header'")
    if fmt == "npz" and options.metadata == "header":
        raise InputValueError("an .npz file always holds its metadata (entry 'metadata'); "
                              "metadata='header' is for CSV")

    def body(handle, progress=None):
        blocks = setpoint_blocks(source, options, rate_hz=rate)
        if fmt == "csv":
            header = header_lines(metadata_document(source, columns, options, fmt=fmt)) \
                if options.metadata == "header" else unreleased_values_line(source.coefficients)
            write_csv_blocks(handle, columns, blocks, header=header, progress=progress)
        else:
            write_npz_blocks(handle, columns, blocks, len(source),
                             lambda: metadata_document(source, columns, options, fmt=fmt))

    mode = ("w", {"newline": "", "encoding": "utf-8"}) if fmt == "csv" else ("wb", {})
    if handle_given:
        _check_every_block(source, options, rate)
        handle = path_or_handle.buffer if fmt == "npz" and hasattr(path_or_handle, "buffer") else path_or_handle
        _written_directly(body, handle, getattr(handle, "name", "the output"), len(source))
        return None
    path = check_csv_path(path_or_handle, label="output path")
    if options.metadata != "sidecar":
        direct = is_direct(path)
        if direct:  # nothing to keep: every block is checked before the first byte goes out
            _check_every_block(source, options, rate)
        with atomic_open(path, mode[0], **mode[1]) as handle:
            if direct:
                _written_directly(body, handle, path, len(source))
            else:
                body(handle)
        return path
    with atomic_pair(path, sidecar_path(path), "wb") as (data, side):
        wrapper = data
        if fmt == "csv":
            wrapper = io.TextIOWrapper(data, encoding="utf-8", newline="", write_through=True)
        body(wrapper)
        if fmt == "csv":
            wrapper.flush()
            wrapper.detach()
        side.write(json.dumps(metadata_document(source, columns, options, fmt=fmt), indent=1).encode("utf-8")
                   + b"\n")
    return path


def _check_every_block(source, options: OutputOptions, rate: float) -> None:
    """Plan (and so check, `check_setpoints`) every block before a direct write sends its first byte.

    A stream, a FIFO or a device cannot take back what it was sent: a run that fails late (a
    setpoint out of range at the end of a long profile) must fail before anything went out. The
    blocks are planned twice (once here, once as they are written), which costs time, not memory.
    """
    for _ in setpoint_blocks(source, options, rate_hz=rate):
        pass


def _written_directly(body, handle, where, total: int) -> None:
    """Write to a direct target, saying exactly what went out if the target fails on the way."""
    progress = WriteProgress()
    try:
        body(handle, progress)
    except (BrokenPipeError, OutputError):
        raise
    except OSError as exc:
        raise OutputError(f"cannot write {where}: {describe_os_error(exc)}; {progress.said(total)}") from None


def check_csv_path(path, *, label: str = "CSV path") -> Path:
    """A path an output may be written to: not a directory, in a directory that exists.

    Parameters
    ----------
    path : str or Path
    label : str
        How the message names the path (``"--out"`` for the command line).

    Returns
    -------
    Path

    Raises
    ------
    InputValueError
    """
    path = Path(path)
    if path.is_dir():
        raise InputValueError(f"{label} {path} is a directory; give a file name")
    if not path.parent.exists():
        raise InputValueError(f"{label} {path}: directory {path.parent} does not exist")
    return path
