"""Motor limits on setpoints, tick by tick (`MotorLimiter`): a braking-distance-aware follower.

Each joint's setpoint ``y`` (deg) with velocity ``u`` (deg/s) follows its target ``r`` (the
gait's setpoint, whose own velocity is ``w = (r - r_previous) / dt``) within a velocity limit
``V`` (deg/s) and an acceleration limit ``A`` (deg/s^2), inside a band ``[lo, hi]`` (the
unlimited gait's envelope at the current speed, `TableReader.envelope_deg`). One tick of ``dt``:

1. if the target is reachable exactly (``|r - y| / dt <= V``, the velocity change to it at
   most ``A dt``, arriving within ``A dt`` of the target's own velocity, and braking from there
   can still stop inside the band), take it: the gait is followed unchanged;
2. else the wanted velocity is ``w + sign(e) b(|e|)``, ``e = r - w dt - y`` (the gap before the
   target's own move this tick), where ``b(d)`` is the
   largest speed from which braking at ``A`` tick by tick still stops within ``d``
   (`braking_speed`: ``A dt (sqrt(1/4 + 2 d / (A dt^2)) - 1/2)``, the discrete form of
   ``sqrt(2 A d)``): the setpoint accelerates at ``A`` toward the target and brakes just in
   time (bang-bang, time-optimal for a target moving at constant velocity);
3. the velocity is kept within ``[-V, V]``, within ``u +- A dt``, and within
   ``[-b(y - lo), b(hi - y)]`` so that braking can always stop inside the band: the setpoint
   never leaves the gait's envelope at a steady speed, and so never ``JOINT_RANGE_DEG``; if the
   band and the acceleration limit conflict (the band moved faster than the limits can follow,
   when the speed changes the gait), the acceleration limit wins and the setpoint moves back
   into the band as fast as it allows;
4. ``y += u dt``.

With an infinite ``A`` the follower is a velocity clamp; with no limits at all there is no
limiter. The same follower brings the joints to standing in an emergency stop (a static target).
"""

from __future__ import annotations

import math
from collections.abc import Mapping

from .._checks import check_positive
from ..errors import InputValueError
from ..trajectory.output import JOINTS

__all__ = ["MotorLimiter", "braking_speed", "follow", "joint_limits"]

_INF = math.inf


def braking_speed(distance_deg: float, accel_dps2: float, dt_s: float) -> float:
    """Largest speed (deg/s) from which braking at ``accel_dps2`` each tick of ``dt_s`` stops within ``distance_deg``.

    Braking from ``m A dt`` covers ``A dt^2 m (m + 1) / 2`` (velocity applied, then reduced by
    ``A dt``) for a whole ``m``, and up to ``A dt^2 / 8`` more between: solved for ``m`` with the
    distance less that, so that braking never passes the distance. ``inf`` for an infinite
    acceleration; 0 for a distance <= ``A dt^2 / 8``.
    """
    if accel_dps2 == _INF:
        return _INF if distance_deg > 0.0 else 0.0
    step = accel_dps2 * dt_s
    usable = distance_deg - 0.125 * step * dt_s
    if usable <= 0.0:
        return 0.0
    return step * (math.sqrt(0.25 + 2.0 * usable / (step * dt_s)) - 0.5)


def follow(y: float, u: float, target: float, target_velocity: float, v_max: float, a_max: float, dt: float,
           lo: float, hi: float) -> tuple[float, float, bool]:
    """One tick of the follower (module docstring): the new setpoint (deg), its velocity (deg/s), whether limited."""
    step = a_max * dt
    return _follow(y, u, target, target_velocity, v_max, a_max, dt, lo, hi, step, 0.125 * step * dt, step * dt)


def _follow(y: float, u: float, target: float, target_velocity: float, v_max: float, a_max: float, dt: float,
            lo: float, hi: float, step: float, slack: float, area: float) -> tuple[float, float, bool]:
    """`follow` with ``step = A dt``, ``slack = step dt / 8`` and ``area = step dt`` formed (once per ``dt``)."""
    wanted = (target - y) / dt
    # (arriving on the target at its own velocity, within a tick's acceleration, so that the next tick
    # can follow it too; the band test has a tick's slack, ``A dt``: a gait within the limits turns
    # at its extremes with a deceleration the discrete braking rounds down by up to that)
    if -v_max <= wanted <= v_max and -step <= wanted - u <= step and -step <= wanted - target_velocity <= step:
        # whether |wanted| <= braking_speed(distance) + step, without a square root: braking_speed(d) + step
        # = step (sqrt(1/4 + 2 usable / (step dt)) + 1/2), usable = d - step dt / 8
        if step == _INF:
            return target, wanted, False
        usable = (hi - target if wanted > 0.0 else target - lo) - slack
        speed = abs(wanted)
        if usable < 0.0:
            if speed <= step:
                return target, wanted, False
        else:
            excess = speed / step - 0.5
            if excess <= 0.0 or excess * excess <= 0.25 + 2.0 * usable / area:
                return target, wanted, False
    error = target - target_velocity * dt - y     # the gap the relative motion closes (the target moves too)
    chosen = target_velocity + math.copysign(braking_speed(abs(error), a_max, dt), error)
    if chosen != chosen:            # inf - inf: unlimited acceleration and an infinite target velocity
        chosen = wanted
    top, bottom = min(v_max, u + step), max(-v_max, u - step)
    band_top, band_bottom = braking_speed(hi - y, a_max, dt), -braking_speed(y - lo, a_max, dt)
    if top < band_bottom:           # the band moved away faster than the limits allow: toward it at the limit
        chosen = top
    elif bottom > band_top:
        chosen = bottom
    else:
        chosen = min(max(chosen, bottom, band_bottom), top, band_top)
    return y + chosen * dt, chosen, True


class MotorLimiter:
    """Per-joint velocity and acceleration limits on setpoints, applied tick by tick (module docstring).

    Parameters
    ----------
    velocity, accel : list of float or None
        Per joint of `JOINTS`, deg/s and deg/s^2 (``inf`` = no limit); None = no such limit.

    Attributes
    ----------
    output, velocity, previous_targets : list of float
        Each joint's setpoint (deg), its velocity (deg/s) and the last target (deg): the state.
    """

    def __init__(self, velocity: list | None, accel: list | None):
        self.velocity_limits, self.accel_limits = velocity, accel
        self._v = list(velocity) if velocity is not None else [_INF] * len(JOINTS)
        self._a = list(accel) if accel is not None else [_INF] * len(JOINTS)
        self.output = [0.0] * len(JOINTS)
        self.velocity = [0.0] * len(JOINTS)
        self.previous_targets = list(self.output)
        #: Per joint, whether a limit acted at the last step.
        self.acted = [False] * len(JOINTS)
        self._unbounded_low, self._unbounded_high = [-_INF] * len(JOINTS), [_INF] * len(JOINTS)
        #: Per joint (A dt, A dt^2 / 8, A dt^2) at the tick ``_dt`` (s), as `follow` forms them (set by `step`).
        self._dt, self._steps = -1.0, [(a, a, a) for a in self._a]

    @classmethod
    def of(cls, max_velocity_dps=None, max_accel_dps2=None) -> "MotorLimiter | None":
        """A limiter from one number per quantity or a mapping (joint or joint pair -> limit); None without limits."""
        velocity = joint_limits(max_velocity_dps, "max velocity", "deg/s")
        accel = joint_limits(max_accel_dps2, "max acceleration", "deg/s^2")
        return None if velocity is None and accel is None else cls(velocity, accel)

    def reset(self, setpoints: list) -> None:
        """Start at rest at these setpoints (deg)."""
        self.output = list(setpoints)
        self.previous_targets = list(setpoints)
        self.velocity = [0.0] * len(setpoints)

    def at_rest(self) -> bool:
        """Whether every joint's setpoint velocity is (numerically) 0."""
        return all(abs(v) < 1e-9 for v in self.velocity)

    def step(self, targets: list, dt: float, lows: list | None = None, highs: list | None = None) -> tuple[list, bool]:
        """The setpoints (deg) after one tick of ``dt`` s toward ``targets``, and whether a limit acted.

        ``lows``, ``highs``: the band (deg) each setpoint must stay in (default: unbounded).
        """
        if dt <= 0.0:   # no time to move
            return list(self.output), False
        lows = lows or self._unbounded_low
        highs = highs or self._unbounded_high
        if dt != self._dt:
            self._dt = dt
            self._steps = [(a_max * dt, 0.125 * (a_max * dt) * dt, (a_max * dt) * dt) for a_max in self._a]
        new, speeds, flags = [], [], []
        for y, u, target, before, v_max, a_max, (step, slack, area), lo, hi in zip(
                self.output, self.velocity, targets, self.previous_targets, self._v, self._a, self._steps, lows, highs):
            y, u, acted = _follow(y, u, target, (target - before) / dt, v_max, a_max, dt, lo, hi, step, slack, area)
            new.append(y)
            speeds.append(u)
            flags.append(acted)
        self.previous_targets, self.output, self.velocity, self.acted = targets, new, speeds, flags
        return new, True in flags


def joint_limits(value, name: str, unit: str) -> list | None:
    """Per-joint limits in `JOINTS` order from one number or a mapping (joint or joint pair -> limit)."""
    if value is None:
        return None
    if not isinstance(value, Mapping):
        limit = check_positive(value, name, unit)
        return [limit] * len(JOINTS)
    known = set(JOINTS) | {j.split("_")[0] for j in JOINTS}
    unknown = sorted(set(map(str, value)) - known)
    if unknown:
        raise InputValueError(f"{name}: unknown joint(s) {', '.join(unknown)}; use {', '.join(sorted(known))}")
    out = []
    for joint in JOINTS:
        limit = value.get(joint, value.get(joint.split("_")[0]))
        out.append(_INF if limit is None else check_positive(limit, f"{name} of {joint}", unit))
    return out
