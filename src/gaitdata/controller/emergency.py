"""`GaitController`'s emergency stop (``"hold"``, ``"stand"``, a fault's hold) and the joints' last guard, their range.

Step 7 of `gaitdata.controller.loop` in an emergency: ``"hold"`` brakes each joint's velocity to 0
at the emergency acceleration (no overshoot), ``"stand"`` drives each joint to standing with the
follower (`gaitdata.controller.limits.follow`) at the gentlest acceleration that gets there within
the stand time (`_stand_accel`). `keep_in_range` keeps every setpoint inside `JOINT_RANGE_DEG`.
"""

from __future__ import annotations

import math

from .._checks import check_positive
from ..errors import InputValueError
from ..trajectory.control_points import JOINT_RANGE_DEG
from ..trajectory.output import JOINTS
from .limits import follow
from .setpoints import Setpoints

__all__ = ["EmergencyStop", "STAND_TIME_S"]

#: Default time for `GaitController.emergency_stop` ``"stand"``, s.
STAND_TIME_S = 0.3
#: "stand" aims at this share of its time, s / s (the discrete follower needs a tick or two more).
_STAND_MARGIN = 0.9
#: Bisection steps for the stand's acceleration.
_STAND_ITERATIONS = 60
#: Each setpoint's range (low, high), deg, `JOINTS` order: `JOINT_RANGE_DEG`, the last guard before the motors.
_RANGES = tuple(JOINT_RANGE_DEG[joint.split("_")[0]] for joint in JOINTS)
#: Setpoints inside [INNER_LOW_DEG, INNER_HIGH_DEG] are inside every joint's range (one test per tick, not six).
INNER_LOW_DEG, INNER_HIGH_DEG = max(low for low, _ in _RANGES), min(high for _, high in _RANGES)
_INF = math.inf


class EmergencyStop:
    """The emergency stop's part of `GaitController` (a mixin: it reads and sets the controller's state)."""

    def emergency_stop(self, mode: str = "hold", *, stand_time_s: float = STAND_TIME_S) -> float:
        """Stop the legs now, whatever the carrier does; lifted only by `reset`.

        Parameters
        ----------
        mode : {"hold", "stand"}
            ``"hold"``: every joint's velocity to 0 by the shortest motion the emergency
            acceleration limit allows (each joint brakes at it: no overshoot; without limits the
            joints freeze at once). ``"stand"``: every joint to the standing pose, monotone once
            it moves toward it, never past it, at the gentlest acceleration (within the emergency
            limits) that gets there within ``stand_time_s``. (A joint moving toward standing too
            fast to stop there within its emergency acceleration passes it by the least that
            allows, ``u^2 / (2 A) - distance``, and comes back.)
        stand_time_s : float
            For ``"stand"``, s (> 0).

        Returns
        -------
        float
            How long it takes, s (predicted; longer than ``stand_time_s`` only if the emergency
            limits do not allow it).
        """
        if mode not in ("hold", "stand"):
            raise InputValueError(f"emergency stop mode {mode!r} must be 'hold' or 'stand'")
        if self._emergency is None:     # the setpoints' velocities now (the feed-forward), deg/s
            self._velocity = list(self._ff_velocity)
        if mode == "hold":
            self._emergency_time = max(abs(u) / a for u, a in zip(self._velocity, self._emergency_accel))
        else:
            target = _STAND_MARGIN * check_positive(stand_time_s, "stand time", "s")
            self._stand_accel, times = [], []
            for y, u, rest, v_max, a_max in zip(self._output, self._velocity, self._standing_pose,
                                                self._emergency_velocity, self._emergency_accel):
                accel, time = _stand_accel(rest - y, u if rest >= y else -u, v_max, a_max, target,
                                           self._previous_dt or 0.001)
                self._stand_accel.append(accel)
                times.append(time)
            self._emergency_time = max(times) / _STAND_MARGIN if max(times) <= target else max(times)
        self._emergency = mode
        return self._emergency_time

    def _emergency_tick(self, dt: float) -> Setpoints:
        """One tick of the emergency stop in force (step 7); the input is ignored."""
        out, velocity, accel = [], [], []
        hold = self._emergency == "hold"
        for k, (y, u) in enumerate(zip(self._output, self._velocity)):
            before = u
            if hold:
                step = self._emergency_accel[k] * dt
                u = 0.0 if abs(u) <= step else u - math.copysign(step, u)
                y += u * dt
            else:
                rest = self._standing_pose[k]
                y, u, _ = follow(y, u, rest, 0.0, self._emergency_velocity[k], self._stand_accel[k], dt, -_INF, _INF)
            out.append(y)
            velocity.append(u)
            accel.append((u - before) / dt)
        # a hold braking gently from a fast swing would leave a joint's range
        for k in keep_in_range(out, velocity):
            accel[k] = 0.0
        self._output, self._velocity = out, velocity
        self._ff_velocity, self._ff_accel = list(velocity), accel
        self._time += dt
        self._shape = 0.0
        self._standing = out == self._standing_pose
        self._last = self._setpoints(0.0, False, False)
        return self._last

    def _raise_fault(self, dt: float) -> Setpoints:
        """A fault input: latch the flag and hold (step 1; an emergency stop already in force goes on)."""
        self._fault = True
        if self._emergency is None:
            self.emergency_stop("hold")
        self._last = self._emergency_tick(dt) if dt > 0.0 else self._setpoints(0.0, False, False)
        return self._last


def keep_in_range(out: list, velocity: list | None) -> list:
    """Clamp each setpoint (deg, in place) to its joint's `JOINT_RANGE_DEG`; a joint held at an end stops (velocity 0).

    Returns the indices of the joints clamped.

    The limiter keeps every setpoint inside the gait's envelope; what can still leave the range is
    an emergency hold braking at a low acceleration from a fast swing. The C controller does the same
    (``gd_keep_in_range``) at the same two places: after the targets and limits, and each emergency tick.
    """
    clamped = []
    for k, (low, high) in enumerate(_RANGES):
        y = out[k]
        if y < low or y > high:
            out[k] = low if y < low else high
            clamped.append(k)
            if velocity is not None:
                velocity[k] = 0.0
    return clamped


def _time_to_stand(error: float, toward: float, accel: float, v_max: float) -> float:
    """Shortest time (s) to cover ``error`` deg (>= 0) from ``toward`` deg/s (positive toward) to rest, at ``accel``."""
    t0 = 0.0
    if toward < 0.0:                      # moving away: brake first
        t0 = -toward / accel
        error += toward * toward / (2.0 * accel)
        toward = 0.0
    toward = min(toward, v_max)
    peak = math.sqrt(accel * error + 0.5 * toward * toward)
    if peak <= v_max:
        return t0 + (2.0 * peak - toward) / accel
    cruise = error - (v_max * v_max - toward * toward) / (2.0 * accel) - v_max * v_max / (2.0 * accel)
    return t0 + (v_max - toward) / accel + cruise / v_max + v_max / accel


def _stand_accel(error: float, toward: float, v_max: float, a_max: float, target_s: float,
                 dt: float) -> tuple[float, float]:
    """The gentlest acceleration (deg/s^2, <= a_max) that stands within ``target_s`` (s), and the time it takes.

    ``error`` deg to go (its sign is the direction), ``toward`` deg/s toward it, ``dt`` the tick
    (s). Never below what stops the joint before it would pass standing, braking tick by tick
    (``toward^2 / (2 (|error| - toward dt))``: the discrete braking covers ``toward dt / 2`` more
    than the continuous one; a whole tick of margin).
    """
    distance = abs(error)
    top = a_max if a_max < _INF else 1e12
    if distance == 0.0 and toward == 0.0:
        return top, 0.0
    if toward > 0.0 and distance <= toward * dt:
        return top, _time_to_stand(distance, toward, top, v_max)
    floor = toward * toward / (2.0 * (distance - toward * dt)) if toward > 0.0 else 0.0
    if distance == 0.0 or _time_to_stand(distance, toward, top, v_max) > target_s:
        return top, _time_to_stand(distance, toward, top, v_max)
    if floor >= top:        # too fast to stop at standing within the limit: the least overshoot it allows
        return top, _time_to_stand(distance, toward, top, v_max)
    low = max(floor, 1e-6)
    if _time_to_stand(distance, toward, low, v_max) <= target_s:
        return low, _time_to_stand(distance, toward, low, v_max)
    high = top
    for _ in range(_STAND_ITERATIONS):
        middle = math.sqrt(low * high)
        if _time_to_stand(distance, toward, middle, v_max) <= target_s:
            high = middle
        else:
            low = middle
    return high, _time_to_stand(distance, toward, high, v_max)
