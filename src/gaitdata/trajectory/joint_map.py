"""The drives' map (``--joint-map FILE.csv``): sign, offset, gear ratio and encoder counts per joint (`JointMap`).

The one definition of how a joint angle becomes a drive's position (`JointMap.position`) and a
velocity or acceleration a drive's (`JointMap.rate_scale`): the file exports
(`gaitdata.trajectory.writer`) and the controller (`GaitController.motor`) both apply it.
"""

from __future__ import annotations

import csv
import math
from dataclasses import dataclass, field
from pathlib import Path

from .._checks import to_number
from ..errors import InputValueError

__all__ = ["JointMap", "read_joint_map", "map_rule"]

#: Largest offset a joint map may give, deg.
_MAX_OFFSET_DEG = 360.0
#: Largest gear ratio and encoder resolution a joint map may give (motor turns per joint turn; counts per turn).
_MAX_GEAR_RATIO = 1e4
_MAX_COUNTS_PER_REV = 1e9
#: The joint map's columns: the first three always, the last two optional (both or neither).
_MAP_COLUMNS = ("joint", "sign", "offset_deg", "gear_ratio", "counts_per_rev")
#: What a counts column is called, from the joint-side name's suffix.
_COUNTS_SUFFIX = (("_velocity_dps", "_velocity_cps"), ("_accel_dps2", "_accel_cps2"), ("_deg", "_counts"))


@dataclass(frozen=True)
class JointMap:
    """Per-joint sign and offset for drives whose zero or direction differs from the model's.

    Attributes
    ----------
    sign : dict
        Joint (``"knee_left"``, ...) -> +1.0 or -1.0 (default +1).
    offset_deg : dict
        Joint -> offset, deg (default 0), added after the sign.
    source : str or None
        Where the map was read from.
    gear_ratio : dict
        Joint -> motor turns per joint turn (default 1): the motor side's angle.
    counts_per_rev : dict
        Joint -> encoder counts per motor turn (default none: the motor side in deg).
    """

    sign: dict
    offset_deg: dict
    source: str | None = None
    gear_ratio: dict = field(default_factory=dict)
    counts_per_rev: dict = field(default_factory=dict)

    def in_counts(self, joint: str) -> bool:
        """Whether this joint's drive takes counts (else deg)."""
        return joint in self.counts_per_rev

    def rate_scale(self, joint: str) -> float:
        """Drive units per joint deg, of a velocity or an acceleration: sign x gear (x counts / 360)."""
        scale = self.sign.get(joint, 1.0) * self.gear_ratio.get(joint, 1.0)
        counts = self.counts_per_rev.get(joint)
        return scale if counts is None else scale * counts / 360.0

    def position(self, joint: str, angle_deg):
        """The drive's position for a joint angle (deg; float or array): (sign x angle + offset) x gear (x c / 360)."""
        value = (self.sign.get(joint, 1.0) * angle_deg + self.offset_deg.get(joint, 0.0)) * self.gear_ratio.get(
            joint, 1.0)
        counts = self.counts_per_rev.get(joint)
        return value if counts is None else value * (counts / 360.0)

    def column(self, name: str, joint: str) -> str:
        """A written column's name: ``<joint>_counts`` (``_velocity_cps``, ``_accel_cps2``) for a joint in counts."""
        if not self.in_counts(joint):
            return name
        for old, new in _COUNTS_SUFFIX:
            if name.endswith(old):
                return name[: -len(old)] + new
        return name

    def to_dict(self) -> dict:
        """``{joint: {"sign": s, "offset_deg": o[, "gear_ratio": g, "counts_per_rev": c]}}`` and its source."""
        joints = {}
        for j in sorted(set(self.sign) | set(self.offset_deg) | set(self.gear_ratio) | set(self.counts_per_rev)):
            joints[j] = {"sign": self.sign.get(j, 1.0), "offset_deg": self.offset_deg.get(j, 0.0)}
            if j in self.gear_ratio or j in self.counts_per_rev:
                joints[j].update(gear_ratio=self.gear_ratio.get(j, 1.0), counts_per_rev=self.counts_per_rev.get(j))
        return {"source": self.source, "joints": joints}


def read_joint_map(path, *, joints) -> JointMap:
    """Read a joint map CSV: ``joint``, ``sign`` (+1 or -1), ``offset_deg`` [, ``gear_ratio``, ``counts_per_rev``].

    ``#`` starts a comment; an empty ``counts_per_rev`` keeps that joint in deg (motor side).

    Parameters
    ----------
    path : str or Path
    joints : sequence of str
        The joints a map may name (`JOINTS`).

    Returns
    -------
    JointMap

    Raises
    ------
    InputValueError
        Missing file or columns, an unknown or repeated joint, a sign other than +1/-1, an offset
        that is not a finite number within +-360 deg.
    """
    path = Path(path)
    try:
        text = path.read_text(encoding="utf-8")
    except (OSError, UnicodeDecodeError) as exc:
        raise InputValueError(f"joint map {path}: cannot read it ({exc.__class__.__name__})") from None
    lines = [line.split("#", 1)[0] for line in text.splitlines()]
    rows = [row for row in csv.reader(line for line in lines if line.strip())]
    header = [c.strip() for c in rows[0]] if rows else []
    if header not in (list(_MAP_COLUMNS[:3]), list(_MAP_COLUMNS)):
        raise InputValueError(f"joint map {path}: the first row must be the columns joint,sign,offset_deg "
                              "(or joint,sign,offset_deg,gear_ratio,counts_per_rev)")
    sign, offset, gear, counts = {}, {}, {}, {}
    for number, row in enumerate(rows[1:], start=2):
        cells = [c.strip() for c in row]
        if len(cells) != len(header):
            raise InputValueError(f"joint map {path}, row {number}: give {','.join(header)}")
        joint = cells[0]
        if joint not in joints:
            raise InputValueError(f"joint map {path}, row {number}: unknown joint {joint!r}; "
                                  f"use {', '.join(joints)}")
        if joint in sign:
            raise InputValueError(f"joint map {path}, row {number}: joint {joint} is given twice")
        s = to_number(cells[1], f"sign of {joint}", "(+1 or -1)")
        if s not in (1.0, -1.0):
            raise InputValueError(f"joint map {path}, row {number}: sign {cells[1]!r} of {joint} must be +1 or -1")
        o = to_number(cells[2], f"offset of {joint}", "deg")
        if not (math.isfinite(o) and abs(o) <= _MAX_OFFSET_DEG):
            raise InputValueError(f"joint map {path}, row {number}: offset {cells[2]!r} of {joint} must be a "
                                  f"finite number of deg within +-{_MAX_OFFSET_DEG:g}")
        sign[joint], offset[joint] = s, o
        if len(cells) == 5:
            gear[joint] = _map_number(cells[3], path, number, f"gear ratio of {joint}", _MAX_GEAR_RATIO)
            if cells[4]:
                counts[joint] = _map_number(cells[4], path, number, f"counts per rev of {joint}", _MAX_COUNTS_PER_REV)
    return JointMap(sign, offset, str(path), gear, counts)


def map_rule(mapping: JointMap) -> str:
    """What a joint map does, for the metadata (the text of before for a map of signs and offsets)."""
    rule = "written = sign x angle + offset_deg (velocity, acceleration x sign)"
    if mapping.gear_ratio or mapping.counts_per_rev:
        rule += ("; with gear_ratio: x gear_ratio (motor deg); with counts_per_rev: x gear_ratio x counts_per_rev / "
                 "360 (counts, counts/s, counts/s^2)")
    return rule


def _map_number(text: str, path, row: int, name: str, largest: float) -> float:
    value = to_number(text, name, "")
    if not (math.isfinite(value) and 0.0 < value <= largest):
        raise InputValueError(f"joint map {path}, row {row}: {name} {text!r} must be a number > 0 and <= {largest:g}")
    return value
