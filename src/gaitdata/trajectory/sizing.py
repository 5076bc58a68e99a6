"""Motor sizing: what each joint needs, in steady state and in every transient, independent of the output rate.

`motor_sizing` plans the run at its own rate (`SIZING_RATE_HZ`, whatever rate the setpoints are
written at) and differentiates the angles there with fourth-order central differences: velocity
and acceleration converge to well under 1 % at that rate for the planner's motions. The cycle is
C2 (continuous acceleration, `gaitdata.trajectory.shapes.curvature_corrections`), so at a steady
speed the jerk is a number that converges with the rate (1 kHz and 10 kHz agree within 0.2 %).
While the speed changes the acceleration can still step a little where a rule changes with speed
(the bottom of walking, the ends of the walk -> run band and of a gait's domain: the planner's
tables are C1 in speed there); the peak and RMS jerk given are those of the smooth pieces (each
sample's jerk is the smaller of its forward and backward difference of the acceleration, when
both have the same sign, else 0, the "minmod" rule that drops a step; at a steady speed it is the
plain difference), and the largest step of acceleration is given beside them.

Torque: with the links' masses and inertias (``segments``, `gaitdata.trajectory.dynamics`), each
joint's torque with gravity, the thigh-shank coupling and the carriage's acceleration (hip and knee
of a leg as a double pendulum, the arm as a pendulum); with a gear ratio ``N`` (and efficiency
``eta``), the motor's speed ``N |omega|`` (rpm) and torque ``tau / (N eta)``.

Figures per joint and per phase of the run: ``all``; ``steady`` (moving at a constant speed);
``start`` (speeding up) and ``stop`` (slowing down); ``blend`` (the walk -> run blend, weight of
running strictly between 0 and 1); ``standing``. With the moments of inertia a joint drives
(``inertia_kgm2``), also its inertial torque ``I alpha`` (N m) and power ``I alpha omega`` (W): the
torque to accelerate that inertia only (no gravity, friction or carriage acceleration).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_positive
from ..errors import InputValueError
from .dynamics import arm_torque_nm, leg_torques_nm
from .evaluate import SetpointStream
from .motors import MOTOR_JOINTS, joint_limits
from .output import COLUMNS, Table
from .request import PlanRequest

__all__ = ["SIZING_RATE_HZ", "MIN_SIZING_RATE_HZ", "PHASES", "MotorSizing", "motor_sizing"]

#: Rate at which `motor_sizing` plans and differentiates, Hz (the figures do not depend on the output rate).
SIZING_RATE_HZ = 4000.0
#: Lowest sizing rate accepted, Hz: from it up, the peak velocity and acceleration lie within 1 % of
#: those at 16 kHz for every gait the models cover (measured: -0.7 % acceleration at 200 Hz, 5 km/h and
#: 5 m/s; -30 % at 10 Hz, -55 % at 5 Hz); below it a motor would be sized too small, silently.
MIN_SIZING_RATE_HZ = 200.0
#: Phases of a run the figures are given for.
PHASES = ("all", "steady", "start", "stop", "blend", "standing")
#: |acceleration of the speed| below this counts as constant speed, m/s^2.
_STEADY_MPS2 = 1e-9
#: Samples of the stencils either side (the acceleration's backward and forward differences need 3).
_HALO = 3
_FIGURES = ("velocity_dps", "accel_dps2", "jerk_dps3", "torque_nm", "power_w", "motor_speed_rpm", "motor_torque_nm")
_RPM_PER_DPS = 60.0 / 360.0


@dataclass
class MotorSizing:
    """What each joint needs (see the module docstring).

    Attributes
    ----------
    table : Table
        One row per joint and phase (phases with samples only): ``joint``, ``phase``,
        ``duration_s``; ``peak_velocity_dps``, ``peak_velocity_time_s``, ``rms_velocity_dps``;
        ``peak_accel_dps2``, ``peak_accel_time_s``, ``rms_accel_dps2``; ``peak_jerk_dps3``,
        ``rms_jerk_dps3`` (smooth pieces), ``max_accel_step_dps2``; ``inertia_kgm2``,
        ``peak_torque_nm``, ``rms_torque_nm``, ``peak_power_w``, ``rms_power_w`` (NaN without an
        inertia). Peaks are of absolute values.
    rate_hz : float
        Rate of the sizing, Hz.
    plan : dict
        The plan's ``info`` (`Trajectory.plan`).
    violations : list of str
        Joints over a limit (velocity or acceleration, over the whole run), one line each.
    limits : dict
        ``{"velocity_dps": {joint: limit}, "accel_dps2": {...}}``.
    """

    table: Table
    rate_hz: float
    plan: dict
    violations: list = field(default_factory=list)
    limits: dict = field(default_factory=dict)

    @property
    def ok(self) -> bool:
        """Whether every joint is within the limits."""
        return not self.violations

    def row(self, joint: str, phase: str = "all") -> dict:
        """One joint's figures in one phase, as a dict of plain values."""
        for row in self.table.rows():
            if row["joint"] == joint and row["phase"] == phase:
                return row
        raise InputValueError(f"no figures for joint {joint!r} in phase {phase!r}")

    def peak(self, quantity: str, phase: str = "all") -> tuple[str, float]:
        """The joint with the largest peak of ``quantity`` (e.g. ``"accel_dps2"``) in a phase, and that peak."""
        rows = [r for r in self.table.rows() if r["phase"] == phase]
        best = max(rows, key=lambda r: r[f"peak_{quantity}"])
        return best["joint"], best[f"peak_{quantity}"]

    def to_json(self) -> dict:
        """The figures as a JSON-ready dict (NaN as None)."""
        def plain(value):
            return None if isinstance(value, float) and not math.isfinite(value) else value
        return {"rate_hz": self.rate_hz, "phases": list(PHASES), "limits": self.limits,
                "violations": list(self.violations),
                "rows": [{k: plain(v) for k, v in row.items()} for row in self.table.rows()],
                "notes": list(self.plan.get("notes", [])) + list(self.plan.get("motion_notes", []))}


def motor_sizing(model, speed_profile, *, duration_s=None, rate_hz: float = SIZING_RATE_HZ, inertia_kgm2=None,
                 max_velocity_dps=None, max_accel_dps2=None, segments=None, gear_ratio=None,
                 gear_efficiency: float = 1.0, request: PlanRequest | None = None, speed_plan=None,
                 **options) -> MotorSizing:
    """Peak and RMS velocity, acceleration and jerk (and torque and power) per joint and phase.

    Parameters
    ----------
    model : GaitModel
    speed_profile, duration_s
        As `plan_trajectory`.
    rate_hz : float
        Rate of the sizing, Hz (default `SIZING_RATE_HZ`; not the output rate); at least
        `MIN_SIZING_RATE_HZ`, below which the peaks would be underestimated.
    inertia_kgm2 : float, str, list or dict, optional
        Moment of inertia each motor drives, kg m^2 (`joint_limits` forms: ``"knee=0.05"``).
    max_velocity_dps, max_accel_dps2 : optional
        Limits, deg/s and deg/s^2 (`joint_limits` forms), checked over the whole run.
    segments : LimbSegments, optional
        The links' masses and inertias (`gaitdata.trajectory.dynamics`): torque with gravity, the
        thigh-shank coupling and the carriage's acceleration (replaces ``inertia_kgm2``).
    gear_ratio, gear_efficiency : float, optional
        Motor turns per joint turn (> 0) and the gear's efficiency (0-1]: the motor's speed (rpm) and
        torque (N m) beside the joint's.
    request, **options
        As `plan_trajectory` (population, gait, height_cm, shoulder_factor, lead, ...).
    speed_plan : SpeedPlan, optional
        The request's speed grid, planned already (`SetpointStream`'s ``speed_plan``).

    Returns
    -------
    MotorSizing
    """
    rate = check_positive(rate_hz, "sizing rate", "Hz")
    if rate < MIN_SIZING_RATE_HZ:
        raise InputValueError(
            f"sizing rate {rate:g} Hz does not resolve the motion: below {MIN_SIZING_RATE_HZ:g} Hz the peaks are "
            f"underestimated (at 10 Hz the knee's peak acceleration by about 30 %); give a sizing rate >= "
            f"{MIN_SIZING_RATE_HZ:g} Hz (default {SIZING_RATE_HZ:g}; the sizing's own rate, not the output's)"
        )
    inertia = joint_limits(inertia_kgm2, "inertia", "kg m^2")
    limits = {"velocity_dps": joint_limits(max_velocity_dps, "max velocity", "deg/s"),
              "accel_dps2": joint_limits(max_accel_dps2, "max acceleration", "deg/s^2")}
    stream = SetpointStream(model, speed_profile, rate, duration_s=duration_s, request=request,
                            speed_plan=speed_plan, **options)
    if stream.samples < 2 * _HALO + 1:
        raise InputValueError(f"motor sizing needs at least {2 * _HALO + 1} samples at {rate:g} Hz; "
                              "give a longer duration")
    if segments is not None and inertia:
        raise InputValueError("give the links' segments or an inertia per joint, not both")
    gear = None if gear_ratio is None else (check_positive(gear_ratio, "gear ratio", ""),
                                            _efficiency(gear_efficiency))
    accumulator = _Accumulator(1.0 / rate, inertia, segments, gear)
    tail = None
    for block in stream.blocks():
        values = block if tail is None else np.concatenate([tail, block], axis=1)
        labels = _phase_labels(stream, values[0], values[2])
        carriage = stream.profile.acceleration_at(values[0]) if stream.constant is None else np.zeros(values[0].shape)
        accumulator.add(values, labels, carriage)
        tail = values[:, -2 * _HALO:].copy()  # the blocks are views of one reused buffer
    table = accumulator.table()
    info = dict(stream.info)
    if segments is not None:
        info["notes"] = list(info.get("notes", [])) + [f"torque with gravity, coupling and the carriage's "
                                                       f"acceleration; segments: {segments.source}",
                                                       *segments.notes]
    sizing = MotorSizing(table, rate, info, [], limits)
    sizing.violations = _violations(sizing, limits)
    return sizing


def _efficiency(value) -> float:
    eta = check_positive(value, "gear efficiency", "")
    if eta > 1:
        raise InputValueError(f"gear efficiency {eta:g} must be at most 1")
    return eta


def _phase_labels(stream: SetpointStream, time_s: np.ndarray, speeds: np.ndarray) -> dict:
    """Phase -> boolean mask of the samples (see `PHASES`)."""
    accel = stream.profile.acceleration_at(time_s) if stream.constant is None else np.zeros(time_s.shape)
    moving = speeds > 0
    run_weight = None
    if stream.schedule is not None and stream.schedule.windows:
        run_weight = stream.schedule.run_weight_at(time_s, speeds)
    if run_weight is None and stream.speed_plan.transition_mps is not None:
        lo, hi = stream.speed_plan.transition_mps
        run_weight = np.clip((speeds - lo) / (hi - lo), 0.0, 1.0)
    blend = np.zeros(time_s.shape, dtype=bool) if run_weight is None else (run_weight > 0) & (run_weight < 1)
    return {"all": np.ones(time_s.shape, dtype=bool), "steady": moving & (np.abs(accel) <= _STEADY_MPS2),
            "start": accel > _STEADY_MPS2, "stop": accel < -_STEADY_MPS2, "blend": blend & moving,
            "standing": ~moving}


class _Accumulator:
    """Peaks and sums of squares per joint and phase, block by block (overlapping by the stencils)."""

    def __init__(self, dt: float, inertia: dict, segments=None, gear=None):
        self.dt, self.inertia, self.segments, self.gear = dt, inertia, segments, gear
        self.stats: dict = {}

    def add(self, values: np.ndarray, labels: dict, carriage_accel=None) -> None:
        """Add the samples of ``values`` (9, m) whose stencils are complete (not yet counted)."""
        dt, m = self.dt, values.shape[1]
        if m < 2 * _HALO + 1:
            return
        inner = slice(_HALO, m - _HALO)
        times = values[0, inner]
        kinematics = {}
        for row, joint in zip(range(3, len(COLUMNS)), MOTOR_JOINTS):
            y = values[row]
            v = (y[_HALO - 2:m - _HALO - 2] - 8.0 * y[_HALO - 1:m - _HALO - 1] + 8.0 * y[_HALO + 1:m - _HALO + 1]
                 - y[_HALO + 2:m - _HALO + 2]) / (12.0 * dt)
            a_all = (-y[:-4] + 16.0 * y[1:-3] - 30.0 * y[2:-2] + 16.0 * y[3:-1] - y[4:]) / (12.0 * dt * dt)
            # a_all[k] is the acceleration at sample k + 2; the inner samples are k + 2 = HALO .. m - HALO - 1
            kinematics[joint] = (y[inner], v, a_all[_HALO - 2:m - _HALO - 2])
        torques = self._torques(kinematics, None if carriage_accel is None else carriage_accel[inner])
        for row, joint in zip(range(3, len(COLUMNS)), MOTOR_JOINTS):
            _, v, a = kinematics[joint]
            jerk, step = _smooth_jerk(values[row], m, dt)
            series = {"velocity_dps": v, "accel_dps2": a, "jerk_dps3": jerk}
            torque = torques.get(joint)
            if torque is not None:
                series.update(torque_nm=torque, power_w=torque * np.radians(v))
            if self.gear is not None:
                ratio, eta = self.gear
                series["motor_speed_rpm"] = v * ratio * _RPM_PER_DPS
                if torque is not None:
                    series["motor_torque_nm"] = torque / (ratio * eta)
            for phase, mask in labels.items():
                selected = mask[inner]
                if selected.any():
                    self._update(joint, phase, times, series, selected, step)

    def _torques(self, kinematics: dict, carriage) -> dict:
        """Joint -> torque (N m): the links' dynamics with gravity, else the given inertia x acceleration."""
        if self.segments is None:
            return {j: self.inertia[j] * np.radians(kinematics[j][2]) for j in MOTOR_JOINTS if j in self.inertia}
        rad = {j: tuple(np.radians(x) for x in kinematics[j]) for j in MOTOR_JOINTS}
        base = 0.0 if carriage is None else carriage
        out = {}
        for side in ("left", "right"):
            hip, knee, shoulder = rad[f"hip_{side}"], rad[f"knee_{side}"], rad[f"shoulder_{side}"]
            out[f"hip_{side}"], out[f"knee_{side}"] = leg_torques_nm(
                self.segments, hip[0], knee[0], hip[1], knee[1], hip[2], knee[2], base)
            out[f"shoulder_{side}"] = arm_torque_nm(self.segments, *shoulder, base)
        return out

    def _update(self, joint, phase, times, series, selected, step) -> None:
        stats = self.stats.setdefault((joint, phase), {"samples": 0, "step": 0.0})
        stats["samples"] += int(selected.sum())
        stats["step"] = max(stats["step"], float(step[selected].max()))
        for name, values in series.items():
            chosen = np.abs(values[selected])
            peak = int(np.argmax(chosen))
            entry = stats.setdefault(name, [0.0, 0.0, 0.0])  # peak, its time, sum of squares
            if chosen[peak] > entry[0] or entry[2] == 0.0:
                entry[0], entry[1] = float(chosen[peak]), float(times[selected][peak])
            entry[2] += float(np.square(chosen).sum())  # (numpy.dot is slow here: BLAS threads)

    def table(self) -> Table:
        rows = []
        for joint in MOTOR_JOINTS:
            for phase in PHASES:
                stats = self.stats.get((joint, phase))
                if stats is None:
                    continue
                row = {"joint": joint, "phase": phase, "duration_s": stats["samples"] * self.dt}
                for name in _FIGURES:
                    peak, at, squares = stats.get(name, [math.nan, math.nan, math.nan])
                    row[f"peak_{name}"] = peak
                    if name in ("velocity_dps", "accel_dps2"):
                        row[f"peak_{name.split('_')[0]}_time_s"] = at
                    row[f"rms_{name}"] = math.sqrt(squares / stats["samples"]) if math.isfinite(squares) else math.nan
                    if name == "jerk_dps3":
                        row["max_accel_step_dps2"] = stats["step"]
                row["inertia_kgm2"] = self.inertia.get(joint, math.nan)
                rows.append(row)
        columns = ("joint", "phase", "duration_s", "peak_velocity_dps", "peak_velocity_time_s", "rms_velocity_dps",
                   "peak_accel_dps2", "peak_accel_time_s", "rms_accel_dps2", "peak_jerk_dps3", "rms_jerk_dps3",
                   "max_accel_step_dps2", "inertia_kgm2", "peak_torque_nm", "rms_torque_nm", "peak_power_w",
                   "rms_power_w", "peak_motor_speed_rpm", "rms_motor_speed_rpm", "peak_motor_torque_nm",
                   "rms_motor_torque_nm")
        return Table({c: [row[c] for row in rows] for c in columns}, attrs={"rate_hz": 1.0 / self.dt})


def _smooth_jerk(y: np.ndarray, m: int, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Jerk (deg/s^3) of the smooth pieces and the acceleration steps (deg/s^2) at the inner samples.

    At sample i the forward jerk uses the samples i .. i + 3 and the backward one i - 3 .. i (third
    differences): a step of acceleration between two samples lies in at most one of them, and the
    "minmod" of the two (the smaller when they agree in sign, else 0) is the jerk without it.
    """
    second = y[2:] - 2.0 * y[1:-1] + y[:-2]          # second[k]: at sample k + 1, times dt^2
    third = np.diff(second)                            # third[k]: samples k .. k + 3, times dt^3
    inner = np.arange(_HALO, m - _HALO)
    forward, backward = third[inner], third[inner - 3]
    jerk = np.where(forward * backward > 0, np.sign(forward) * np.minimum(np.abs(forward), np.abs(backward)), 0.0)
    step = np.abs(forward - jerk) / (dt * dt)
    return jerk / dt ** 3, step


def _violations(sizing: MotorSizing, limits: dict) -> list:
    """One line per joint over its velocity or acceleration limit (or with a figure that is not finite)."""
    out = []
    for joint in MOTOR_JOINTS:
        row = sizing.row(joint)
        for quantity, word, unit in (("velocity_dps", "velocity", "deg/s"), ("accel_dps2", "acceleration", "deg/s^2")):
            peak = row[f"peak_{quantity}"]
            limit = limits[quantity].get(joint)
            if not math.isfinite(peak):
                out.append(f"{joint}: {word} is not a finite number")
            elif limit is not None and peak > limit:
                at = row[f"peak_{quantity.split('_')[0]}_time_s"]
                out.append(f"{joint}: {word} {peak:.1f} {unit} at t = {at:.3f} s exceeds the limit {limit:g} {unit}")
    return out
