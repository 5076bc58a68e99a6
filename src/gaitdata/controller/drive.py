"""The drive's side of a setpoint (`MotorSetpoints`): the joint map the file exports apply, applied to the controller.

`gaitdata.trajectory.writer.JointMap` (``--joint-map FILE.csv``: sign, offset, gear ratio, encoder
counts) is the one definition: `JointMap.position` for a position, `JointMap.rate_scale` for a
velocity or an acceleration. `motor_setpoints` applies it to a tick's `Setpoints` (angles and
feed-forward), so that a drive gets from the controller the very numbers a file written with the
same map holds for the same motion.
"""

from __future__ import annotations

from pathlib import Path
from typing import NamedTuple

from ..trajectory.output import JOINTS
from ..trajectory.writer import JointMap, read_joint_map

__all__ = ["MotorSetpoints", "motor_setpoints", "joint_map_of", "IDENTITY_MAP"]

#: The map that changes nothing (deg, the model's sign and zero).
IDENTITY_MAP = JointMap({}, {})


class MotorSetpoints(NamedTuple):
    """One tick's setpoints on the drives' side, `JOINTS` order.

    Attributes
    ----------
    position, velocity, accel : tuple of float
        Per joint: counts, counts/s, counts/s^2 where the map gives ``counts_per_rev``; else the
        motor's deg, deg/s, deg/s^2 (the joint's, times sign and gear ratio, plus the offset).
    units : tuple of str
        Per joint ``"counts"`` or ``"deg"`` (the position's unit).
    """

    position: tuple
    velocity: tuple
    accel: tuple
    units: tuple


def joint_map_of(value) -> JointMap:
    """A `JointMap` from a map, a path of a joint-map CSV, or None (the identity)."""
    if value is None:
        return IDENTITY_MAP
    if isinstance(value, JointMap):
        return value
    return read_joint_map(Path(value), joints=JOINTS)


def motor_setpoints(setpoints, joint_map: JointMap) -> MotorSetpoints:
    """The drive's position, velocity and acceleration of a `Setpoints` under ``joint_map``."""
    angles, velocity, accel = setpoints.angles_deg, setpoints.velocity_dps, setpoints.accel_dps2
    scales = [joint_map.rate_scale(joint) for joint in JOINTS]
    return MotorSetpoints(tuple(joint_map.position(joint, a) for joint, a in zip(JOINTS, angles)),
                          tuple(s * v for s, v in zip(scales, velocity)), tuple(s * a for s, a in zip(scales, accel)),
                          tuple("counts" if joint_map.in_counts(joint) else "deg" for joint in JOINTS))
