"""`Setpoints`: one tick of `GaitController` (the trajectory's columns, what happened, and the feed-forward)."""

from __future__ import annotations

from typing import NamedTuple

__all__ = ["Setpoints"]


class Setpoints(NamedTuple):
    """One tick's setpoints: the trajectory columns (`COLUMNS`, in order) and what happened.

    Attributes
    ----------
    time_s : float
        Time since the controller was reset, s (the sum of ``dt_s``).
    phase : float
        Right-leg phase, gait cycles, cumulative (0 = right heel contact; left leg = phase + 0.5);
        `GaitController.phase_fraction` and ``phase_cycles`` hold it without rounding.
    speed_mps : float
        The shape speed: the speed whose gait the legs show, m/s.
    hip_left_deg, hip_right_deg, knee_left_deg, knee_right_deg, shoulder_left_deg, shoulder_right_deg : float
        Setpoints, deg, flexion positive (hip = thigh to the vertical).
    measured_speed_mps : float
        The measured speed (or distance increment / dt) clipped to [0, top], m/s.
    limited : bool
        A motor limit changed at least one setpoint this tick.
    clipped : bool
        The input was negative, above the top speed, or a distance behind the furthest one reached.
    stopping : bool
        `GaitController.stop` is in force.
    standing : bool
        The carrier is taken as stationary and every setpoint is at the standing pose.
    emergency : bool
        An emergency stop (or a fault's hold) is in force.
    fault : bool
        A fault input was seen since the last `GaitController.reset` (the legs hold).
    hip_left_velocity_dps, ..., shoulder_right_velocity_dps : float
        Feed-forward: each setpoint's velocity, deg/s (`JOINTS` order; the names of
        ``gaitdata trajectory --derivatives``): the derivative of the motion the setpoints make, that
        of the limited motion where a motor limit, an emergency stop or the joint's range acted, 0
        standing.
    hip_left_accel_dps2, ..., shoulder_right_accel_dps2 : float
        Feed-forward: each setpoint's acceleration, deg/s^2 (the same).

    Notes
    -----
    The feed-forward fields come last with defaults (0), so a `Setpoints` built or unpacked by
    position as before keeps working; `Setpoints.velocity_dps` and `Setpoints.accel_dps2` give them
    as tuples in `JOINTS` order. How they are computed: `gaitdata.controller.loop` step 8.
    """

    time_s: float
    phase: float
    speed_mps: float
    hip_left_deg: float
    hip_right_deg: float
    knee_left_deg: float
    knee_right_deg: float
    shoulder_left_deg: float
    shoulder_right_deg: float
    measured_speed_mps: float
    limited: bool
    clipped: bool
    stopping: bool
    standing: bool = False
    emergency: bool = False
    fault: bool = False
    hip_left_velocity_dps: float = 0.0
    hip_right_velocity_dps: float = 0.0
    knee_left_velocity_dps: float = 0.0
    knee_right_velocity_dps: float = 0.0
    shoulder_left_velocity_dps: float = 0.0
    shoulder_right_velocity_dps: float = 0.0
    hip_left_accel_dps2: float = 0.0
    hip_right_accel_dps2: float = 0.0
    knee_left_accel_dps2: float = 0.0
    knee_right_accel_dps2: float = 0.0
    shoulder_left_accel_dps2: float = 0.0
    shoulder_right_accel_dps2: float = 0.0

    @property
    def angles_deg(self) -> tuple:
        """The six setpoints, deg, `JOINTS` order."""
        return self[3:9]

    @property
    def velocity_dps(self) -> tuple:
        """The six feed-forward velocities, deg/s, `JOINTS` order."""
        return self[16:22]

    @property
    def accel_dps2(self) -> tuple:
        """The six feed-forward accelerations, deg/s^2, `JOINTS` order."""
        return self[22:28]
