"""Motion options shared by ``trajectory``, ``scenario run`` and ``motors``: starts, stops, lead, limits.

`add_motion_options` registers them; `Motion.from_args` checks them (before anything is planned)
and `Motion.plan` plans with them: a smooth, distance-defined start and stop, the leading leg, a
safe stop at a given time, and motor limits per joint that are reported, acted on (``--limit
scale``: the amplitude or the cadence is scaled until the motion fits, and a note says which and
by how much) or enforced (``--strict``: nothing is written). Limits are checked by motor sizing at
its own rate (`gaitdata.trajectory.sizing`), so the verdict does not depend on ``--rate``.
"""

from __future__ import annotations

import argparse
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from ..errors import InputValueError, MotorLimitError
from ..trajectory import SpeedProfile
from ..trajectory.evaluate import LEADS, plan_trajectory
from ..trajectory.limits import LIMIT_BY, fit_to_limits
from ..trajectory.motors import joint_limits
from ..trajectory.request import PlanRequest
from ..trajectory.scurves import motion_profile
from ..trajectory.sizing import motor_sizing
from ..trajectory.stop import safe_stop_at
from ._args import number

__all__ = ["add_motion_options", "add_limit_options", "Motion"]


def add_limit_options(parser: argparse.ArgumentParser) -> None:
    """``--max-velocity-dps``, ``--max-accel-dps2`` (per joint), ``--limit``, ``--limit-by``, ``--strict``."""
    parser.add_argument("--max-velocity-dps", metavar="[JOINT=]X", action="append",
                        help="motor velocity limit, deg/s, for every joint or one (hip, knee, shoulder, knee_left, "
                             "...); repeat for several")
    parser.add_argument("--max-accel-dps2", metavar="[JOINT=]Y", action="append",
                        help="motor acceleration limit, deg/s^2, likewise")
    parser.add_argument("--limit", choices=("report", "scale"), default="report",
                        help="over a limit: report it (default) or scale the motion until it fits (see --limit-by)")
    parser.add_argument("--limit-by", choices=LIMIT_BY, default="amplitude",
                        help="with --limit scale: scale the amplitude (default; the timing stays the model's) or slow "
                             "the cadence")
    parser.add_argument("--strict", action="store_true",
                        help="refuse (exit 1, write nothing) if a limit is exceeded")


def add_motion_options(parser: argparse.ArgumentParser, *, start_stop: bool = True, limits: bool = True) -> None:
    """Register the motion options (``start_stop``: the start and stop distances, for a constant speed)."""
    if start_stop:
        parser.add_argument("--start-distance-m", metavar="D",
                            help="start from standing and reach the speed within D m (an S-curve over exactly D m)")
        stop = parser.add_mutually_exclusive_group()
        stop.add_argument("--stop-distance-m", metavar="D", help="stop to standing over D m at the end of the run")
        stop.add_argument("--stop-time-s", metavar="T", help="stop to standing over T s at the end of the run")
    parser.add_argument("--lead", choices=tuple(LEADS), help="the leg that swings first (default: left)")
    parser.add_argument("--safe-stop-at", metavar="S",
                        help="command a safe stop at S s: finish the swing, stay within the limits (or the run's own "
                             "peaks), stand; prints the time and distance it takes")
    if limits:
        add_limit_options(parser)


@dataclass
class Motion:
    """The checked motion options of one command."""

    start_distance_m: float | None = None
    stop_distance_m: float | None = None
    stop_time_s: float | None = None
    lead: str | None = None
    safe_stop_at_s: float | None = None
    velocity_limits: dict = field(default_factory=dict)
    accel_limits: dict = field(default_factory=dict)
    limit: str = "report"
    limit_by: str = "amplitude"
    strict: bool = False
    notes: list = field(default_factory=list)
    warnings: list = field(default_factory=list)
    #: The `SafeStop` planned by `plan` (with ``--safe-stop-at``), else None.
    stop: object = None

    @classmethod
    def from_args(cls, args) -> "Motion":
        """Check the options' values (one-line errors before anything is planned)."""
        def optional(name, what, unit):
            text = getattr(args, name, None)
            return None if text is None else number(text, what, unit)

        motion = cls(optional("start_distance_m", "--start-distance-m", "m"),
                     optional("stop_distance_m", "--stop-distance-m", "m"),
                     optional("stop_time_s", "--stop-time-s", "s"), getattr(args, "lead", None),
                     optional("safe_stop_at", "--safe-stop-at", "s"),
                     joint_limits(getattr(args, "max_velocity_dps", None), "--max-velocity-dps", "deg/s"),
                     joint_limits(getattr(args, "max_accel_dps2", None), "--max-accel-dps2", "deg/s^2"),
                     getattr(args, "limit", "report"), getattr(args, "limit_by", "amplitude"),
                     bool(getattr(args, "strict", False)))
        has_limits = bool(motion.velocity_limits or motion.accel_limits)
        if motion.strict and not has_limits:
            raise InputValueError("--strict needs --max-velocity-dps and/or --max-accel-dps2")
        if motion.limit == "scale" and not has_limits:
            raise InputValueError("--limit scale needs --max-velocity-dps and/or --max-accel-dps2")
        return motion

    @property
    def shapes_the_run(self) -> bool:
        """Whether a start or a stop distance (or time) was given."""
        return any(v is not None for v in (self.start_distance_m, self.stop_distance_m, self.stop_time_s))

    def profile(self, speed_or_profile, duration_s):
        """The speed profile: a constant speed with its start and stop S-curves, or the profile as given."""
        if not self.shapes_the_run:
            return speed_or_profile, duration_s
        if isinstance(speed_or_profile, SpeedProfile):
            raise InputValueError("--start-distance-m, --stop-distance-m and --stop-time-s shape a constant speed "
                                  "(--speed/--speed-kmh); a speed profile file has its own start and stop")
        if speed_or_profile <= 0:
            raise InputValueError("a start or stop needs a speed > 0")
        profile, phases = motion_profile(speed_or_profile, duration_s=duration_s,
                                         start_distance_m=self.start_distance_m,
                                         stop_distance_m=self.stop_distance_m, stop_time_s=self.stop_time_s)
        parts = []
        if phases["start_s"]:
            parts.append(f"start from standing to {speed_or_profile:.4g} m/s over {phases['start_distance_m']:.4g} m "
                         f"({phases['start_s'][1] - phases['start_s'][0]:.3f} s)")
        if phases["stop_s"]:
            stop_s = phases["stop_s"][1] - phases["stop_s"][0]
            parts.append(f"stop over {phases['stop_distance_m']:.4g} m ({stop_s:.3f} s)")
        self.notes.append("; ".join(parts) + f": S-curves, peak acceleration {phases['peak_accel_mps2']:.3g} m/s^2, "
                          f"jerk at most {phases['peak_jerk_mps3']:.3g} m/s^3")
        return profile, duration_s

    def plan(self, model, profile, rate_hz, *, duration_s=None, stream=False, request: PlanRequest | None = None,
             **options):
        """Plan the request with the options: scaling to the limits, a safe stop, the leading leg; check the limits.

        ``request`` (a `PlanRequest`, from `plan_request`) and ``options`` (its fields) are what is
        planned; the leading leg is this command's. With ``stream=True`` the plan is a `SetpointStream`
        (planned as it is written) unless a safe stop is asked for, which plans the whole run.
        """
        request = PlanRequest.of(request, **options).replace(lead=self.lead)
        limits: dict[str, Any] = {"max_velocity_dps": self.velocity_limits or None,
                                  "max_accel_dps2": self.accel_limits or None}
        trajectory: Any
        if self.limit == "scale":
            fit = fit_to_limits(model, profile, duration_s=duration_s, by=self.limit_by, **limits, request=request)
            request = request.replace(**fit.options)
            if fit.note:
                self.notes.append(fit.note)
        if self.safe_stop_at_s is not None:
            end = duration_s if duration_s is not None else float(np.max(getattr(profile, "time_s", [0.0])))
            if self.safe_stop_at_s >= end:
                raise InputValueError(f"--safe-stop-at {self.safe_stop_at_s:g} s is not before the end of the run "
                                      f"({end:g} s)")
            stop = safe_stop_at(model, profile, self.safe_stop_at_s, rate_hz, duration_s=duration_s, **limits,
                                request=request)
            self.stop = stop
            self.notes.append(stop.note)
            trajectory, profile, duration_s = stop.trajectory, stop.profile, None
        else:
            trajectory = plan_trajectory(model, profile, rate_hz, duration_s=duration_s, stream=stream,
                                         request=request)
        self.notes.extend(trajectory.plan.get("motion_notes", []))
        if limits["max_velocity_dps"] or limits["max_accel_dps2"]:
            self._check(model, profile, duration_s, limits, request)
        return trajectory

    def _check(self, model, profile, duration_s, limits, request: PlanRequest) -> None:
        sizing = motor_sizing(model, profile, duration_s=duration_s, **limits, request=request)
        if not sizing.violations:
            return
        if self.strict:
            raise MotorLimitError(f"{len(sizing.violations)} motor limit(s) exceeded, nothing written: "
                                  + "; ".join(sizing.violations))
        self.warnings.extend(sizing.violations)
