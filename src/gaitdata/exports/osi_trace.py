"""ASAM OSI traces of a planned run: ``GroundTruth`` messages holding the pedestrian and its skeleton.

`write_osi_trace` writes the OSI binary trace format (``.osi``: each serialized message preceded
by its length as a little-endian uint32) with the ASAM OSI Python bindings (``osi-python``,
``import osi3``; the optional extra ``osi``), or an MCAP file (``.mcap``: one channel
``GroundTruth`` of protobuf messages with its schema, and the ``net.asam.osi.trace`` file
metadata OSI's trace-file specification asks for) through ASAM's ``asam-osi-utilities``
(``import osi_utilities``, `MultiTraceWriter`; the optional extra ``mcap``). One ``GroundTruth``
per written sample: ``version`` (the bindings' interface version), ``timestamp``, and one
``MovingObject`` of ``TYPE_PEDESTRIAN``:

- ``base``: ``dimension.height`` (the target height; length and width when given), ``position``
  (the bounding-box centre: the start point plus the distance walked along the heading, at half
  the height), ``orientation.yaw`` (the heading), ``velocity`` and ``acceleration`` along the
  heading (the planned speed and its rate of change), ``orientation_rate`` 0;
- ``pedestrian_attributes``: ``bbcenter_to_root`` (0, 0, hip height - height / 2) and every bone
  of `gaitdata.exports.skeleton` with ``position``, ``orientation`` (pitch; yaw = roll = 0),
  ``orientation_rate``, ``velocity`` (root frame) and ``length``.

What made the trace (`trace_metadata`: gaitdata version, the coefficient file's ``values_version``,
``content_sha256`` and ``values_note``, every option, the plan and its notes, the same document as
a CSV's ``--metadata``, with the trace's own terms): an MCAP file always holds it, as its file
metadata record ``gaitdata`` (`MCAP_METADATA_NAME`); ``metadata="sidecar"`` writes it beside either
container as ``<path>.json``, the two written together (both or neither). The binary ``.osi``
format has no place for it but the messages, which are OSI's.

What OSI says, and where it was read: ``PedestrianAttributes`` is upstream OSI since v3.6.0 (the
official repository ``OpenSimulationInterface/open-simulation-interface``, issue #735: "As of OSI
version 3.6.0, pedestrian data can be exchanged using the 'Pedestrian Attributes' message", after
PR #710, "Add detailed pedestrian description to MovingObject", merged); ``orientation_rate`` and
``velocity`` of a bone came with v3.7.0 (issue #747, PR #769; the v3.7.0-rc1 release notes:
"Orientation rates can be transmitted as part of pedestrian skeleton information"). The field
comments (a bone's pose is that of its end nearer the root, in the root's reference system; all
bones of a chain back to the root) were read in ``osi_object.proto`` of the fork
``yash-shah-asam/open-simulation-interface`` at 3b4a9b175791c2aa98a2dc650c0c4d7a53102cdb (the copy
of the official file the search tool holds, at 3936b79f13969f4a710391f4c5798225ada583f2, predates
them). The message definitions used are those of the installed bindings (osi-python 3.8.0 pinned).
"""

from __future__ import annotations

import json
import shutil
import struct
from pathlib import Path

import numpy as np

from .._atomic import atomic_open, atomic_pair, describe_os_error
from .._checks import check_positive
from .._optional import require
from ..errors import InputValueError, OutputError
from ..trajectory.writer import OutputOptions, metadata_document, sidecar_path
from .skeleton import BONE_TYPES, skeleton_poses

__all__ = ["OSI_UPSTREAM", "TRACE_FORMATS", "MCAP_TOPIC", "MCAP_METADATA_NAME", "trace_format", "require_trace_writer",
           "trace_metadata", "write_osi_trace", "read_osi_trace", "read_mcap_trace"]

#: Where upstream OSI's pedestrian skeleton was read.
OSI_UPSTREAM = {
    "repository": "OpenSimulationInterface/open-simulation-interface",
    "since": "v3.6.0 (issue #735; PR #710); bone orientation_rate and velocity since v3.7.0 (issue #747, PR #769)",
    "field_comments": ("yash-shah-asam/open-simulation-interface@3b4a9b175791c2aa98a2dc650c0c4d7a53102cdb:"
                       "osi_object.proto"),
    "bindings": "osi-python (import osi3), pinned 3.8.0",
}
_OSI = dict(extra="osi", what="writing OSI traces", package="osi-python")
_MCAP = dict(extra="mcap", what="writing OSI traces as MCAP", package="asam-osi-utilities")
#: The trace files `write_osi_trace` writes: the OSI binary trace and MCAP.
TRACE_FORMATS = ("osi", "mcap")
#: The MCAP channel (topic) the messages go to.
MCAP_TOPIC = "GroundTruth"
#: The MCAP file metadata record holding what made the trace (`trace_metadata`).
MCAP_METADATA_NAME = "gaitdata"
#: What a trace's metadata may be: none beyond an MCAP file's own record, or a JSON file beside it.
TRACE_METADATA_MODES = (None, "sidecar")


def trace_format(path, fmt: str | None = None) -> str:
    """``fmt`` checked, else ``"mcap"`` for a path ending in ``.mcap``, else ``"osi"``."""
    if fmt is not None:
        if fmt not in TRACE_FORMATS:
            raise InputValueError(f"OSI trace format {fmt!r} is not one of {', '.join(TRACE_FORMATS)}")
        return fmt
    return "mcap" if Path(path).suffix.lower() == ".mcap" else "osi"


def require_trace_writer(fmt: str) -> None:
    """Import what writing ``fmt`` needs, or raise `OptionalDependencyError` naming the extra (before any plan)."""
    _modules()
    if trace_format("", fmt) == "mcap":
        require("osi_utilities", **_MCAP)


def _modules():
    groundtruth = require("osi3.osi_groundtruth_pb2", **_OSI)
    obj = require("osi3.osi_object_pb2", **_OSI)
    version = require("osi3.osi_version_pb2", **_OSI)
    return groundtruth, obj, version


def _samples(time_s: np.ndarray, rate_hz: float | None) -> np.ndarray:
    """Indices of the samples written: all, or every k-th for a rate that divides the trajectory's."""
    if rate_hz is None or time_s.size < 2:
        return np.arange(time_s.size)
    rate = check_positive(rate_hz, "OSI trace rate", "Hz")
    source = 1.0 / float(time_s[1] - time_s[0])
    step = source / rate
    if step < 1 - 1e-9 or abs(step - round(step)) > 1e-6:
        raise InputValueError(f"OSI trace rate {rate:g} Hz must divide the setpoint rate {source:g} Hz "
                              f"(e.g. {source / max(1, round(step)):g} Hz)")
    return np.arange(0, time_s.size, int(round(step)))


def trace_metadata(trajectory, *, height_m: float, fmt: str, rate_hz: float | None = None,
                   options: dict | None = None) -> dict:
    """What made a trace: `gaitdata.trajectory.writer.metadata_document` of the run, with the trace's terms.

    Parameters
    ----------
    trajectory : Trajectory
        The planned run.
    height_m : float
        The pedestrian's height, m.
    fmt : {"osi", "mcap"}
    rate_hz : float, optional
        The messages' rate, Hz (default: the trajectory's, every sample).
    options : dict, optional
        What the caller wants recorded (e.g. every command-line option).

    Returns
    -------
    dict
        JSON-ready: ``columns`` is empty (a trace holds messages, not columns) and ``trace`` says what
        the messages hold, in which units, at which rate, and where OSI's skeleton was read.
    """
    document = metadata_document(trajectory, (), OutputOptions(options=dict(options or {})), fmt=fmt)
    rate = float(trajectory.plan["rate_hz"]) if rate_hz is None else float(rate_hz)
    document["units"] = "SI (OSI): m, m/s, m/s^2, rad, rad/s"
    document["trace"] = {
        "messages": "GroundTruth, one MovingObject TYPE_PEDESTRIAN with pedestrian_attributes per message",
        "osi_version": _osi_version_text(), "height_m": float(height_m), "rate_hz": rate,
        "bones": list(BONE_TYPES), "osi_upstream": dict(OSI_UPSTREAM),
    }
    return document


def write_osi_trace(path, trajectory, *, height_m: float, object_id: int = 1, start_xy_m=(0.0, 0.0),
                    heading_rad: float = 0.0, length_m: float | None = None, width_m: float | None = None,
                    rate_hz: float | None = None, fmt: str | None = None, metadata: str | None = None,
                    options: dict | None = None) -> Path:
    """Write a planned run as an OSI trace of ``GroundTruth`` messages (see the module docstring).

    Parameters
    ----------
    path : str or Path
        The ``.osi`` or ``.mcap`` file, written atomically.
    trajectory : Trajectory
        The planned run (``time_s``, ``speed_mps`` and the angle columns).
    height_m : float
        Target height, m (bounding box and bone lengths).
    object_id : int
        The ``MovingObject`` id.
    start_xy_m : (float, float)
        Where the bounding-box centre starts, world x and y, m.
    heading_rad : float
        Walking direction in the world frame (yaw), rad.
    length_m, width_m : float, optional
        Bounding-box length and width, m (left unset when not given: no source here gives them).
    rate_hz : float, optional
        Write every k-th sample for this rate (it must divide the trajectory's); default every sample.
    fmt : {"osi", "mcap"}, optional
        The container (`TRACE_FORMATS`); default from the suffix (``.mcap``: MCAP, else the binary trace).
    metadata : {None, "sidecar"}
        ``"sidecar"``: `trace_metadata` also as ``<path>.json`` (an MCAP file holds it in any case).
    options : dict, optional
        What the caller wants recorded in the metadata.

    Returns
    -------
    Path
    """
    fmt = trace_format(path, fmt)
    if metadata not in TRACE_METADATA_MODES:
        raise InputValueError(f"trace metadata {metadata!r}: give None or 'sidecar' (a trace has no text header; "
                              f"an .mcap file holds the metadata as its record {MCAP_METADATA_NAME!r})")
    require_trace_writer(fmt)
    messages = _messages(trajectory, height_m=height_m, object_id=object_id, start_xy_m=start_xy_m,
                         heading_rad=heading_rad, length_m=length_m, width_m=width_m, rate_hz=rate_hz)
    document = trace_metadata(trajectory, height_m=height_m, fmt=fmt, rate_hz=rate_hz, options=options)
    path = Path(path)
    if metadata == "sidecar":
        with atomic_pair(path, sidecar_path(path), "wb") as (data, side):
            if fmt == "mcap":
                _copy_mcap(path, messages, document, data)
            else:
                _write_binary(data, messages)
            side.write(json.dumps(document, indent=1).encode("utf-8") + b"\n")
        return path
    if fmt == "mcap":
        return _write_mcap(path, messages, document)
    with atomic_open(path, "wb") as handle:
        _write_binary(handle, messages)
    return path


def _write_binary(handle, messages) -> None:
    """The OSI binary trace: each message's length (little-endian uint32), then the message."""
    for message in messages:
        data = message.SerializeToString()
        handle.write(struct.pack("<I", len(data)))
        handle.write(data)


def _messages(trajectory, *, height_m, object_id, start_xy_m, heading_rad, length_m, width_m, rate_hz):
    """The ``GroundTruth`` message of every written sample, in order (checked before the first)."""
    groundtruth, obj, version = _modules()
    height = check_positive(height_m, "height", "m")
    poses = skeleton_poses(trajectory, height_m=height)
    time_s = poses.time_s
    speed = np.asarray(trajectory["speed_mps"], dtype=float)
    dt = float(time_s[1] - time_s[0]) if time_s.size > 1 else 1.0
    walked = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * dt)])
    accel = np.gradient(speed, dt) if speed.size > 1 else np.zeros(1)
    direction = np.array([np.cos(heading_rad), np.sin(heading_rad)])
    interface = version.DESCRIPTOR.GetOptions().Extensions[version.current_interface_version]
    pedestrian = obj.MovingObject.TYPE_PEDESTRIAN
    samples = _samples(time_s, rate_hz)

    def generate():
        for k in samples:
            message = groundtruth.GroundTruth()
            message.version.CopyFrom(interface)
            seconds = float(time_s[k])
            message.timestamp.seconds = int(np.floor(seconds))
            message.timestamp.nanos = int(round((seconds - np.floor(seconds)) * 1e9)) % 1_000_000_000
            moving = message.moving_object.add()
            moving.id.value = int(object_id)
            moving.type = pedestrian
            _base(moving.base, height, length_m, width_m, start_xy_m, direction, heading_rad,
                  walked[k], speed[k], accel[k])
            _skeleton(moving.pedestrian_attributes, poses, k, height)
            yield message
    return generate()


def _osi_version_text() -> str:
    """The bindings' interface version as ``major.minor.patch``."""
    _, _, version = _modules()
    v = version.DESCRIPTOR.GetOptions().Extensions[version.current_interface_version]
    return f"{v.version_major}.{v.version_minor}.{v.version_patch}"


def _write_mcap(path: Path, messages, document: dict) -> Path:
    """Write the messages to one MCAP channel with `osi_utilities.MultiTraceWriter`, atomically.

    The writer opens a path of its own: it writes a temporary ``.mcap`` beside the target, renamed
    over it when complete (a failure leaves any previous file).
    """
    import os

    def place(temporary: Path) -> None:
        os.replace(temporary, path)
    _mcap_beside(path, messages, document, place)
    return path


def _copy_mcap(path: Path, messages, document: dict, handle) -> None:
    """Write the MCAP file beside ``path`` (the writer opens a path of its own), then copy it into ``handle``."""
    def copy(temporary: Path) -> None:
        with temporary.open("rb") as written:
            shutil.copyfileobj(written, handle)
    _mcap_beside(path, messages, document, copy)


def _mcap_beside(path: Path, messages, document: dict, finish) -> None:
    """The MCAP file of ``messages`` in a temporary folder beside ``path``; ``finish(temporary)`` takes it away.

    File metadata: OSI's ``net.asam.osi.trace`` record (no ``creation_time``, so that the same run
    gives the same bytes) and `MCAP_METADATA_NAME` (``gaitdata_version``, ``values_version``,
    ``content_sha256`` and the whole `trace_metadata` document as ``document``, JSON).
    """
    import importlib.metadata
    import tempfile

    import google.protobuf

    utilities = require("osi_utilities", **_MCAP)
    groundtruth, _, _ = _modules()
    osi_version, protobuf_version = _osi_version_text(), google.protobuf.__version__
    metadata = {"version": importlib.metadata.version(_MCAP["package"]),   # what the library writes by default
                "min_osi_version": osi_version, "max_osi_version": osi_version,
                "min_protobuf_version": protobuf_version, "max_protobuf_version": protobuf_version,
                "description": "gaitdata: a planned pedestrian-target run, the pedestrian and its skeleton"}
    coefficients = document.get("coefficients") or {}
    made_by = {"gaitdata_version": str(document["gaitdata_version"]),
               "values_version": str(coefficients.get("values_version")),
               "content_sha256": str(coefficients.get("content_sha256")),
               "document": json.dumps(document, sort_keys=True, separators=(",", ":"))}
    try:
        folder = Path(tempfile.mkdtemp(prefix=f".{path.name}.", dir=path.parent))
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}") from None
    temporary = folder / path.name if path.suffix.lower() == ".mcap" else folder / (path.name + ".mcap")
    writer = utilities.MultiTraceWriter()
    try:
        if not writer.open(temporary, metadata=metadata):
            raise OutputError(f"cannot write {path}: the MCAP writer could not open it")
        try:
            writer.add_file_metadata(MCAP_METADATA_NAME, made_by)
            writer.add_channel(MCAP_TOPIC, groundtruth.GroundTruth, {
                "net.asam.osi.trace.channel.osi_version": osi_version,
                "net.asam.osi.trace.channel.protobuf_version": protobuf_version,
                "net.asam.osi.trace.channel.description": "the pedestrian target (MovingObject with its skeleton)"})
            for message in messages:
                if not writer.write_message(message, MCAP_TOPIC):
                    raise OutputError(f"cannot write {path}: the MCAP writer refused a message")
        finally:
            writer.close()
        finish(temporary)
    except OSError as exc:
        raise OutputError(f"cannot write {path}: {describe_os_error(exc)}; the previous file is unchanged") from None
    finally:
        temporary.unlink(missing_ok=True)
        folder.rmdir()


def _base(base, height, length, width, start, direction, heading, walked, speed, accel) -> None:
    base.dimension.height = height
    if length is not None:
        base.dimension.length = check_positive(length, "bounding-box length", "m")
    if width is not None:
        base.dimension.width = check_positive(width, "bounding-box width", "m")
    base.position.x, base.position.y = (float(v) for v in np.asarray(start, dtype=float) + walked * direction)
    base.position.z = height / 2.0
    base.orientation.yaw, base.orientation.pitch, base.orientation.roll = float(heading), 0.0, 0.0
    base.velocity.x, base.velocity.y = (float(v) for v in speed * direction)
    base.velocity.z = 0.0
    base.acceleration.x, base.acceleration.y = (float(v) for v in accel * direction)
    base.acceleration.z = 0.0
    base.orientation_rate.yaw = base.orientation_rate.pitch = base.orientation_rate.roll = 0.0


def _skeleton(attributes, poses, k: int, height: float) -> None:
    attributes.bbcenter_to_root.x = attributes.bbcenter_to_root.y = 0.0
    attributes.bbcenter_to_root.z = poses.root_height_m - height / 2.0
    for bone, number in BONE_TYPES.items():
        entry = attributes.skeleton_bone.add()
        entry.type = number
        entry.position.x, entry.position.y, entry.position.z = (float(v) for v in poses.position_m[bone][k])
        entry.velocity.x, entry.velocity.y, entry.velocity.z = (float(v) for v in poses.velocity_mps[bone][k])
        entry.orientation.yaw, entry.orientation.roll = 0.0, 0.0
        entry.orientation.pitch = float(poses.pitch_rad[bone][k])
        entry.orientation_rate.yaw, entry.orientation_rate.roll = 0.0, 0.0
        entry.orientation_rate.pitch = float(poses.pitch_rate_radps[bone][k])
        entry.length = float(poses.lengths_m[bone])


def read_osi_trace(path) -> list:
    """The ``GroundTruth`` messages of an OSI binary trace (little-endian uint32 length, then the message).

    Raises
    ------
    OptionalDependencyError
        osi-python is not installed.
    InputValueError
        A truncated message or length.
    """
    groundtruth, _, _ = _modules()
    data = Path(path).read_bytes()
    out, at = [], 0
    while at < len(data):
        if at + 4 > len(data):
            raise InputValueError(f"{path}: {len(data) - at} stray bytes at the end (a length needs 4)")
        (size,) = struct.unpack_from("<I", data, at)
        at += 4
        if at + size > len(data):
            raise InputValueError(f"{path}: a message of {size} bytes is cut off at byte {len(data)}")
        message = groundtruth.GroundTruth()
        message.ParseFromString(data[at:at + size])
        out.append(message)
        at += size
    return out


def read_mcap_trace(path, *, topic: str = MCAP_TOPIC) -> list:
    """The ``GroundTruth`` messages of an MCAP trace's channel ``topic``, in order (the bindings' ``osi3trace``).

    Raises
    ------
    OptionalDependencyError
        osi-python is not installed.
    """
    _modules()
    trace = require("osi3trace.osi_trace", **_OSI).OSITrace(str(path), "GroundTruth", topic=topic)
    try:
        return list(trace)
    finally:
        trace.close()
