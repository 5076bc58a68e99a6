"""`GaitController`'s read-only view of its state: flags, times, distances, phase, the plan (a mixin)."""

from __future__ import annotations

from ..trajectory.profiles import MAX_ACCEL_MPS2
from .band import BandSlew
from .tracker import CarrierTracker

__all__ = ["ControllerStatus"]


class ControllerStatus:
    """The controller's state as properties (a mixin of `GaitController`, which keeps the attributes read here)."""

    _omega: float | None
    _top: float
    _band: BandSlew | None
    _tracker: CarrierTracker | None
    _shape: float
    _stopping: bool
    _standing: bool
    _fault: bool
    _emergency: str | None
    _emergency_time: float
    _whole: int
    _fraction: float
    _carrier: float
    _legs_walked: float
    _limit_delay: float
    table: object

    @property
    def delay_s(self) -> float:
        """Time constant of the tracker's speed error after a change of jerk, s (0 unfiltered; ramps have no lag)."""
        return 0.0 if self._omega is None else 1.0 / self._omega

    @property
    def top_speed_mps(self) -> float:
        """Highest speed followed, m/s."""
        return self._top

    @property
    def band_slew(self) -> bool:
        """Whether the read speed slews through the walk -> run band (`gaitdata.controller.band`)."""
        return self._band is not None

    @property
    def stopping(self) -> bool:
        """Whether `stop` is in force."""
        return self._stopping

    @property
    def standing(self) -> bool:
        """Whether the legs stand: the carrier taken as stationary and every setpoint exactly at the standing pose."""
        return self._standing

    @property
    def fault(self) -> bool:
        """Whether a fault input was seen since the last `reset` (the legs then hold; `reset` clears it)."""
        return self._fault

    @property
    def emergency(self) -> str | None:
        """The emergency stop in force, ``"hold"`` or ``"stand"``, or None."""
        return self._emergency

    @property
    def emergency_time_s(self) -> float:
        """How long the emergency stop in force takes (predicted at its command), s; 0 without one."""
        return self._emergency_time

    @property
    def phase_cycles(self) -> int:
        """Whole gait cycles of the phase (an integer)."""
        return self._whole

    @property
    def phase_fraction(self) -> float:
        """The phase's fraction of a cycle, in [0, 1)."""
        return self._fraction

    @property
    def carrier_distance_m(self) -> float:
        """The carrier's distance since the reset (the integral of the measured speed, or the distance), m."""
        return self._carrier

    @property
    def legs_distance_m(self) -> float:
        """The legs' distance since the reset: the integral of stride length over phase, m."""
        return self._legs_walked

    @property
    def limits_delay_s(self) -> float:
        """By how much the motor limits delayed standing at the last stop, s (0 without limits)."""
        return self._limit_delay

    @property
    def acceleration_mps2(self) -> float:
        """The tracked acceleration a `stop` now starts from, m/s^2 (give it to `plan_safe_stop` with the speed).

        The tracker's estimate within +-`MAX_ACCEL_MPS2`; 0 without the filter (``speed_filter_hz=None``)
        or at speed 0.
        """
        a0 = self._tracker.accel_mps2 if self._tracker is not None else 0.0
        return min(max(a0, -MAX_ACCEL_MPS2), MAX_ACCEL_MPS2) if self._shape > 0.0 else 0.0

    @property
    def plan(self) -> dict:
        """How the table was planned (`LookupTable.info`)."""
        return getattr(self.table, "info", {})
