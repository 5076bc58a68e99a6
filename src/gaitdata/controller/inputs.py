"""`GaitController`'s input: the checks, the faults and the carrier's distance (steps 1 and 2 of the loop).

A measured speed (signed) or distance per tick, or none while stopping; a value that is not a
number, neither or both, or a switch between them is an `InputValueError`; NaN, infinite and
physically impossible jumps are faults (`gaitdata.controller.loop`'s step 1).
"""

from __future__ import annotations

import math

from .._checks import to_number
from ..errors import InputValueError
from ..trajectory.profiles import MAX_ACCEL_MPS2

__all__ = ["CarrierInput", "MAX_DT_S", "MIN_DT_S", "SPEED_JUMP_MPS", "DISTANCE_JUMP_M", "MAX_PHASE_CYCLES"]

#: Longest tick accepted, s; a longer one is a fault (the legs would jump).
MAX_DT_S = 0.1
#: Shorter ticks (a double call) are read as dt = 0: the setpoints again, nothing advanced, s.
MIN_DT_S = 1e-6
#: Largest change of a measured speed in one tick beyond MAX_ACCEL_MPS2 * dt, m/s (sensor noise); more is a fault.
SPEED_JUMP_MPS = 1.0
#: Largest change of a distance increment from the previous one beyond MAX_ACCEL_MPS2 * dt^2, m; more is a fault.
DISTANCE_JUMP_M = 0.05
#: Largest start phase, cycles (the whole count stays a 63-bit integer in C).
MAX_PHASE_CYCLES = 2.0 ** 62
_INF = math.inf


class CarrierInput:
    """The input's part of `GaitController` (a mixin: it reads and sets the controller's state)."""

    def _measured_or_none(self, dt: float, speed_mps, distance_m, *, check_only: bool = False):
        """(increment m, exact zero, measured speed m/s clipped, clipped) of this tick's input; None for a fault.

        Not-a-number inputs, neither or both, and switching raise `InputValueError`.
        """
        if distance_m is None and speed_mps.__class__ is float and self._mode == "speed":
            value = speed_mps   # the fast path: a float speed
        elif speed_mps is not None and distance_m is None:
            value = to_number(speed_mps, "speed", "m/s")
            self._set_mode("speed")
        elif distance_m is not None and speed_mps is None:
            distance = to_number(distance_m, "distance", "m")
            self._set_mode("distance")
            return None if check_only else self._from_distance(dt, distance)
        elif speed_mps is None and distance_m is None and (self._stopping or self._emergency is not None):
            return None if check_only else self._from_stop(dt)
        else:
            raise InputValueError("give exactly one of speed_mps and distance_m to GaitController.update")
        if check_only:
            return None
        previous = self._previous_speed
        if not -_INF < value < _INF or abs(value - previous) > SPEED_JUMP_MPS + MAX_ACCEL_MPS2 * dt:
            return None
        self._previous_speed = value
        clipped = value < 0.0 or value > self._top
        measured = 0.0 if value < 0.0 else (self._top if value > self._top else value)
        return 0.5 * (value + previous) * dt, value == 0.0, measured, clipped

    def _from_distance(self, dt: float, distance: float):
        if not -_INF < distance < _INF:
            return None
        if self._previous_distance is None:
            self._previous_distance = distance
            return 0.0, True, 0.0, False
        increment = distance - self._previous_distance
        if abs(increment - self._previous_increment) > DISTANCE_JUMP_M + MAX_ACCEL_MPS2 * dt * dt:
            return None
        self._previous_distance, self._previous_increment = distance, increment
        speed = increment / dt
        measured = 0.0 if speed < 0.0 else (self._top if speed > self._top else speed)
        behind = self._carrier + increment < self._legs - 1e-12
        return increment, increment == 0.0, measured, behind or speed > self._top

    def _from_stop(self, dt: float):
        """No input while stopping: the carrier is taken to follow the stop profile."""
        before = self._stop_speed()
        t = self._stop_elapsed
        self._stop_elapsed = t + dt
        after = self._stop_speed()
        self._stop_elapsed = t
        return 0.5 * (before + after) * dt, after == 0.0, after, False

    def _set_mode(self, mode: str) -> None:
        if self._mode is None:
            self._mode = mode
        elif self._mode != mode:
            raise InputValueError(f"this controller follows the carrier's {self._mode}; keep giving it "
                                  f"(or call reset() before switching to {mode})")


def odd_dt(dt_s) -> float:
    """0 for a zero tick, the tick for a good one, NaN for a fault; InputValueError for a non-number."""
    dt = to_number(dt_s, "dt", "s")
    if 0.0 <= dt < MIN_DT_S:
        return 0.0
    if MIN_DT_S <= dt <= MAX_DT_S:
        return dt
    return math.nan


def split_phase(value, name: str) -> tuple[int, float]:
    """(whole cycles, fraction in [0, 1)) of a phase given in cycles."""
    number = to_number(value, name, "cycles")
    if not abs(number) <= MAX_PHASE_CYCLES:
        raise InputValueError(f"{name} {number} is not finite or beyond +-2^62 cycles; give a phase in cycles")
    whole = math.floor(number)
    fraction = number - whole
    if fraction >= 1.0:
        whole, fraction = whole + 1, 0.0
    return int(whole), fraction


def finite_number(value, name: str, unit: str) -> float:
    number = to_number(value, name, unit)
    if not math.isfinite(number):
        raise InputValueError(f"{name} {number} is not a finite number; give a value in {unit}")
    return number
