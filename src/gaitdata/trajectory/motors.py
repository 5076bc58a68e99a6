"""Angular velocity and acceleration of planned setpoints against motor limits (`motor_requirements`).

`motor_requirements` differentiates the samples it is given (so its figures are those of that
rate); `gaitdata.trajectory.sizing.motor_sizing` plans at a fixed internal rate instead, so that
its figures and its verdict do not depend on the output rate. Limits may differ per joint
(`joint_limits`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .._checks import check_positive, plain
from ..errors import InputValueError
from .differences import derivatives
from .evaluate import plan_trajectory, stride_frequency_hz
from .output import JOINTS, Table
from .request import PlanRequest

__all__ = ["MOTOR_JOINTS", "JOINT_GROUPS", "MotorReport", "motor_requirements", "motor_requirements_vs_speed",
           "joint_limits", "derivatives"]

#: Joints with a motor: the angle columns ``<joint>_deg`` of a trajectory.
MOTOR_JOINTS = JOINTS
#: Names that stand for both sides of a joint (``knee`` = ``knee_left`` and ``knee_right``).
JOINT_GROUPS = {group: tuple(j for j in MOTOR_JOINTS if j.startswith(group + "_"))
                for group in ("hip", "knee", "shoulder")}
#: (quantity in the column names, unit suffix, unit, word in messages).
_QUANTITIES = (("velocity", "dps", "deg/s", "velocity"), ("accel", "dps2", "deg/s^2", "acceleration"))


@dataclass
class MotorReport:
    """Required angular velocity and acceleration per joint against the motor's limits.

    Attributes
    ----------
    table : Table
        One row per joint: ``joint``, ``peak_velocity_dps`` (deg/s) and ``peak_velocity_time_s``
        (s), ``velocity_limit_dps``, ``first_velocity_exceedance_s``, ``peak_accel_dps2``
        (deg/s^2), ``peak_accel_time_s``, ``accel_limit_dps2``, ``first_accel_exceedance_s``
        (peaks are absolute values; limits and exceedances NaN when there is no limit or it is
        kept). ``table.to_frame()`` gives a DataFrame.
    violations : list of str
        One line per joint and quantity over its limit, naming the joint, the time and the value;
        a value that is not finite (NaN) is always one.
    """

    table: Table
    violations: list

    @property
    def ok(self) -> bool:
        """Whether every joint is within the limits (and every value finite)."""
        return not self.violations

    def joint(self, name: str) -> dict:
        """The row of one joint (e.g. ``"knee_right"``) as a dict of plain values."""
        for row in self.table.rows():
            if row["joint"] == name:
                return row
        raise InputValueError(f"joint {name!r} is not in the report; it has {', '.join(self.table['joint'])}")


def joint_limits(value, name: str, unit: str) -> dict:
    """Per-joint limits from a number, ``"JOINT=VALUE"`` texts, or a mapping.

    Parameters
    ----------
    value : None, float, str, sequence of str, or mapping
        ``400`` (every joint), ``["300", "knee=450"]`` (300 everywhere, 450 at both knees),
        ``{"knee_left": 450}``. Later entries win; a group name (``hip``, ``knee``, ``shoulder``)
        stands for both sides.
    name, unit : str
        For messages (``"max velocity"``, ``"deg/s"``).

    Returns
    -------
    dict
        Joint of `MOTOR_JOINTS` -> limit (> 0), only the joints that have one.

    Raises
    ------
    InputValueError
        An unknown joint, or a limit that is not a number > 0.
    """
    if value is None:
        return {}
    if isinstance(value, dict):
        entries = [(str(k), v) for k, v in value.items()]
    else:
        items = [value] if isinstance(value, (str, int, float)) else list(value)
        entries = []
        for item in items:
            text = str(item)
            joint, _, number = text.rpartition("=") if "=" in text else ("", "", text)
            entries.append((joint.strip(), number if isinstance(item, str) else item))
    out: dict = {}
    for joint, number in entries:
        limit = check_positive(number, f"{name} {joint}".strip(), unit)
        if joint in ("", "all"):
            targets = MOTOR_JOINTS
        elif joint in JOINT_GROUPS:
            targets = JOINT_GROUPS[joint]
        elif joint in MOTOR_JOINTS:
            targets = (joint,)
        else:
            raise InputValueError(
                f"{name}: joint {joint!r} is not known; give hip, knee, shoulder or one of "
                f"{', '.join(MOTOR_JOINTS)} (JOINT=VALUE), or a VALUE for every joint"
            )
        out.update(dict.fromkeys(targets, limit))
    return out


def motor_requirements(trajectory, *, max_velocity_dps=None, max_accel_dps2=None) -> MotorReport:
    """Angular velocity and acceleration each joint needs, by finite differences of the setpoints.

    Velocity and acceleration are fourth-order central differences of the angles (`derivatives`),
    so their peaks agree within a few per cent from 100 Hz up for the planner's smooth motions;
    the figures are still those of the samples given (for figures independent of the rate, see
    `gaitdata.trajectory.sizing.motor_sizing`).

    Parameters
    ----------
    trajectory : Trajectory or table
        Output of `plan_trajectory` (uniform ``time_s``), or any table or mapping with ``time_s``
        (s) and the angle columns ``<joint>_deg`` of `MOTOR_JOINTS` (deg).
    max_velocity_dps : float, str, list or dict, optional
        Motor velocity limit, deg/s: one for every joint or per joint (`joint_limits`).
    max_accel_dps2 : float, str, list or dict, optional
        Motor acceleration limit, deg/s^2, likewise.

    Returns
    -------
    MotorReport

    Raises
    ------
    InputValueError
        Fewer than 3 samples, or a limit that is not a number > 0.
    """
    limits = (joint_limits(max_velocity_dps, "max velocity", "deg/s"),
              joint_limits(max_accel_dps2, "max acceleration", "deg/s^2"))
    times = np.asarray(trajectory["time_s"], dtype=float)
    if times.size < 3:
        raise InputValueError("motor requirements need at least 3 samples")
    dt = float(times[1] - times[0])
    rows, violations = [], []
    for joint in MOTOR_JOINTS:
        velocity, accel = derivatives(np.asarray(trajectory[f"{joint}_deg"], dtype=float), dt)
        row = {"joint": joint}
        for values, limit, quantity in zip((velocity, accel), limits, _QUANTITIES):
            row.update(_peak(joint, values, times, limit.get(joint), quantity, violations))
        rows.append(row)
    return MotorReport(Table({key: [row[key] for row in rows] for key in rows[0]}), violations)


def _peak(joint: str, values: np.ndarray, times: np.ndarray, limit, quantity, violations: list) -> dict:
    """Peak of ``|values|``, its time, the limit and where it is first exceeded; a violation line if so.

    A value that is not finite is a violation whatever the limit (NaN is never within one).
    """
    key, suffix, unit, word = quantity
    magnitude = np.abs(values)
    bad = ~np.isfinite(magnitude)
    if bad.any():
        first_bad = int(np.argmax(bad))
        violations.append(f"{joint}: {word} is {plain(values[first_bad])} at t = {times[first_bad]:.3f} s "
                          "(not a finite number)")
        return {f"peak_{key}_{suffix}": float("nan"), f"peak_{key}_time_s": float(times[first_bad]),
                f"{key}_limit_{suffix}": np.nan if limit is None else limit,
                f"first_{key}_exceedance_s": float(times[first_bad])}
    peak = int(np.argmax(magnitude))
    first = np.nan
    if limit is not None and magnitude[peak] > limit:
        first = float(times[int(np.argmax(magnitude > limit))])
        violations.append(
            f"{joint}: {word} {magnitude[peak]:.1f} {unit} at t = {times[peak]:.3f} s exceeds "
            f"the limit {limit:g} {unit} (first exceeded at t = {first:.3f} s)"
        )
    return {f"peak_{key}_{suffix}": float(magnitude[peak]), f"peak_{key}_time_s": float(times[peak]),
            f"{key}_limit_{suffix}": np.nan if limit is None else limit, f"first_{key}_exceedance_s": first}


def motor_requirements_vs_speed(model, speeds_mps, *, rate_hz: float = 2000.0, request: PlanRequest | None = None,
                                **options) -> Table:
    """Peak angular velocity and acceleration per joint over one steady cycle at each speed.

    Parameters
    ----------
    model : GaitModel
    speeds_mps : array_like
        Speeds, m/s (> 0).
    rate_hz : float
        Sampling rate of the finite differences, Hz.
    request, **options
        As `plan_trajectory` (a `PlanRequest` and its fields as keywords).

    Returns
    -------
    Table
        ``speed_mps`` (m/s), ``joint`` (``hip``, ``knee``, ``shoulder``: the right side's),
        ``peak_velocity_dps`` (deg/s), ``peak_accel_dps2`` (deg/s^2).
        ``attrs["notes"]``: the plans' notes (see `plan_trajectory`), each once.
    """
    rows, notes = [], {}
    request = PlanRequest.of(request, **options)
    for speed in np.atleast_1d(np.asarray(speeds_mps, dtype=float)):
        period = 1.0 / stride_frequency_hz(model, float(speed), request=request)
        trajectory = plan_trajectory(model, float(speed), rate_hz, duration_s=2.2 * period, request=request)
        report = motor_requirements(trajectory)
        notes.update(dict.fromkeys(trajectory.notes))
        for joint in ("hip", "knee", "shoulder"):
            row = report.joint(f"{joint}_right")
            peaks = {key: row[key] for key in ("peak_velocity_dps", "peak_accel_dps2")}
            rows.append({"speed_mps": float(speed), "joint": joint, **peaks})
    columns = ("speed_mps", "joint", "peak_velocity_dps", "peak_accel_dps2")
    return Table({key: [row[key] for row in rows] for key in columns}, attrs={"notes": list(notes)})
