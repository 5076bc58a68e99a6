"""Made speed profiles: S-curve starts and stops (`ramp_profile`, `motion_profile`), the safe stop's (`stop_profile`).

The safe stop's goes from any state to standing: the S-curve, after easing a changing speed off.

An S-curve from ``v0`` to ``v1`` is ``v0 + (v1 - v0) (3 x^2 - 2 x^3)``, ``x = t / T``: it is exactly
the monotone cubic of `gaitdata.trajectory.profiles` between two rows with flat neighbours, so a
made profile is just its rows (where each change begins and ends). Speed and acceleration are
continuous, the jerk bounded (``6 |v1 - v0| / T^2``), the peak acceleration ``1.5 |v1 - v0| / T``.
"""

from __future__ import annotations

import math

from .._checks import check_positive
from ..errors import InputValueError
from .profiles import MAX_ACCEL_MPS2, SpeedProfile, check_profile

__all__ = ["s_curve_seconds", "ramp_profile", "motion_profile", "stop_profile", "falling_easing_fits",
           "held_stop_fits", "held_level_mps", "shortest_stop_s", "stop_top_mps", "easing_s", "cubic_lasts",
           "STAND_AFTER_S", "EASING_JERK_MPS3", "EASING_S", "MIN_STOP_S"]

#: Standing after a safe stop (`stop_profile`), s.
STAND_AFTER_S = 0.5
#: Largest jerk of a stop's easing (a rising or, in an eased stop, falling speed levelling off first), m/s^3.
EASING_JERK_MPS3 = 10.0
#: The easing's time at an acceleration of EASING_JERK_MPS3 x EASING_S (1 m/s^2), s; shorter below, jerk-limited above.
EASING_S = 0.1
#: The shortest stop, s (`shortest_stop_s`).
MIN_STOP_S = 0.2


def s_curve_seconds(start_speed_mps: float, end_speed_mps: float, distance_m: float) -> float:
    """Duration (s) of the S-curve from one speed to another that covers ``distance_m`` metres.

    The S-curve is ``v0 + (v1 - v0) (3 x^2 - 2 x^3)``, ``x = t / T``, whose mean speed is
    ``(v0 + v1) / 2``: ``T = 2 d / (v0 + v1)``. Its peak acceleration is ``1.5 |v1 - v0| / T`` and
    its jerk ``6 |v1 - v0| / T^2`` at both ends (bounded, with no step in acceleration).
    """
    v0, v1 = float(start_speed_mps), float(end_speed_mps)
    if v0 < 0 or v1 < 0 or v0 + v1 <= 0:
        raise InputValueError("an S-curve needs speeds >= 0 m/s, not both 0")
    return 2.0 * check_positive(distance_m, "distance", "m") / (v0 + v1)


def ramp_profile(target_speed_mps: float, *, distance_m: float = 1.0, start_speed_mps: float = 0.0,
                 hold_s: float = 2.0, start_s: float = 0.5, points: int = 1001) -> SpeedProfile:
    """A smooth speed change covering ``distance_m`` (e.g. Euro NCAP-style start: 0 -> 5 km/h in 1 m).

    The speed follows ``v0 + (v1 - v0) * (3 x^2 - 2 x^3)`` exactly over ``T = 2 distance / (v0 +
    v1)`` (`s_curve_seconds`: the distance covered during the change is ``distance_m``), after
    ``start_s`` at ``v0`` and followed by ``hold_s`` at ``v1``. A stop is
    ``ramp_profile(0, start_speed_mps=v)``.

    Parameters
    ----------
    target_speed_mps, start_speed_mps : float
        Speeds before and after, m/s (>= 0, not both 0).
    distance_m : float
        Distance covered during the change, m.
    hold_s, start_s : float
        Time at the end speed after the change, and at the start speed before it, s.
    points : int
        Kept for compatibility (the curve is now exact, not sampled); ignored.

    Returns
    -------
    SpeedProfile
        ``time_s`` (s), ``speed_mps`` (m/s): the rows where the change begins and ends (and the
        ends of the holds); between them the S-curve, which is the module's interpolation rule.
    """
    v0, v1 = float(start_speed_mps), float(target_speed_mps)
    duration = s_curve_seconds(v0, v1, distance_m)
    times = [0.0, start_s, start_s + duration, start_s + duration + hold_s]
    speeds = [v0, v0, v1, v1]
    if start_s <= 0:
        times, speeds = times[1:], speeds[1:]
    if hold_s <= 0:
        times, speeds = times[:-1], speeds[:-1]
    return check_profile(times, speeds, what="ramp_profile")


def motion_profile(speed_mps: float, *, duration_s: float, start_distance_m: float | None = None,
                   stop_distance_m: float | None = None, stop_time_s: float | None = None,
                   stand_before_s: float = 0.0, stand_after_s: float = 0.0) -> tuple[SpeedProfile, dict]:
    """A run at one speed with optional smooth, distance-defined start and stop (S-curves).

    Parameters
    ----------
    speed_mps : float
        The speed of the steady phase, m/s (> 0).
    duration_s : float
        Total length, s: standing before, start, steady phase, stop, standing after.
    start_distance_m : float, optional
        Reach the speed from standing within this distance, m (the S-curve covers exactly this).
        Default: start at full speed at ``t = 0`` (mid-stride).
    stop_distance_m, stop_time_s : float, optional
        Stop from the speed to standing within this distance (m) or this time (s); not both.
        Default: no stop.
    stand_before_s, stand_after_s : float
        Standing (speed 0) before the start and after the stop, s (>= 0; only with a start, a stop).

    Returns
    -------
    (SpeedProfile, dict)
        The profile and its phases: ``start_s``, ``steady_s`` (begin, end), ``stop_s`` (begin, end)
        or None, ``start_distance_m``, ``stop_distance_m``, ``peak_accel_mps2``, ``peak_jerk_mps3``.

    Raises
    ------
    InputValueError
        Bad numbers, both stop options, a duration too short for the phases, or an acceleration
        above `MAX_ACCEL_MPS2`.
    """
    speed = check_positive(speed_mps, "speed", "m/s")
    total = check_positive(duration_s, "duration", "s")
    if stop_distance_m is not None and stop_time_s is not None:
        raise InputValueError("give a stop distance or a stop time, not both")
    before = check_positive(stand_before_s, "standing time before the start", "s", allow_zero=True)
    after = check_positive(stand_after_s, "standing time after the stop", "s", allow_zero=True)
    start = 0.0 if start_distance_m is None else s_curve_seconds(0.0, speed, start_distance_m)
    if stop_time_s is not None:
        stop = check_positive(stop_time_s, "stop time", "s")
    else:
        stop = 0.0 if stop_distance_m is None else s_curve_seconds(speed, 0.0, stop_distance_m)
    before = before if start else 0.0
    after = after if stop else 0.0
    steady = total - before - start - stop - after
    if steady < 0:
        raise InputValueError(
            f"duration {total:g} s is too short: standing {before:g} s + start {start:.4g} s + stop {stop:.4g} s "
            f"+ standing {after:g} s need {total - steady:.4g} s"
        )
    knots_t, knots_v = _motion_knots(speed, before, start, steady, stop, after)
    profile = check_profile(knots_t, knots_v, what="the start or stop")
    phases = {
        "start_s": (before, before + start) if start else None,
        "steady_s": (before + start, before + start + steady),
        "stop_s": (before + start + steady, before + start + steady + stop) if stop else None,
        "start_distance_m": speed * start / 2.0 if start else None,
        "stop_distance_m": speed * stop / 2.0 if stop else None,
        "peak_accel_mps2": profile.peak_acceleration()[0],
        "peak_jerk_mps3": max([6.0 * speed / t ** 2 for t in (start, stop) if t] or [0.0]),
    }
    return profile, phases


def _motion_knots(speed, before, start, steady, stop, after):
    """Rows of a `motion_profile`: the S-curves are the interpolation between rows of zero acceleration."""
    times, speeds = [0.0], [0.0 if start else speed]
    clock = 0.0
    for length, level in ((before, 0.0), (start, speed), (steady, speed), (stop, 0.0), (after, 0.0)):
        if length > 0:
            clock += length
            times.append(clock)
            speeds.append(level)
    if len(times) == 1:
        times.append(clock + 1.0)
        speeds.append(speeds[0])
    return times, speeds


# -- the safe stop's speed profile (`gaitdata.trajectory.stop.plan_safe_stop`, `GaitController.stop`) --
def stop_profile(v0: float, a0: float, length: float, *, eased: bool | None = None,
                 hold_s: float = 0.0) -> SpeedProfile:
    """The stop's speed profile: from (v0 m/s, a0 m/s^2) at t = 0 to speed 0 at ``length`` s, standing after.

    Standing lasts `STAND_AFTER_S`. `GaitController.stop` follows the same profile in real time.

    Still speeding up at the command (``a0 > 0``), the speed first levels off over `easing_s`
    (acceleration falling linearly to 0: speed ``v0 + a0 tau / 2``), then the S-curve down; a
    single cubic from a rising speed would overshoot far above it. Slowing at the command
    (``a0 < 0``), the single cubic with those end values and slopes (``eased=False``) lasts at
    most ``3 v0 / -a0`` (longer, it dips below 0; the longest is ``v0 (1 - t / T)^3``) and keeps
    slowing at about ``a0`` at first; ``eased=True`` levels the deceleration off the same way
    first (to ``v0 + a0 tau / 2``, `falling_easing_fits`), then the S-curve of any length down.
    By default (``eased=None``) the cubic where it can last, the easing beyond ``3 v0 / -a0`` where
    it fits (`falling_easing_fits`), else the cubic from ``a0 = -3 v0 / length`` (`GaitController.stop`'s
    rule: the longest cubic, ``v0 (1 - t / T)^3``; the cubic from ``a0`` would dip below 0 and be refused as a
    profile: from 0.1 m/s at -2 m/s^2 no stop of the shortest length 0.2 s lasts and no easing fits, so
    `plan_safe_stop` raised; the acceleration then steps at the command, to a gentler deceleration).

    ``hold_s > 0`` (slowing only, whatever ``eased``) is the held stop: the deceleration eased off
    over the same `easing_s` but with the jerk falling linearly to 0 (acceleration ``a0 (1 -
    t / tau)^2``, to `held_level_mps`: a third of ``-a0 tau`` lost, not a half), the speed held
    ``hold_s`` so that a swing can end, then the S-curve down to 0 at ``length``
    (`held_stop_fits`). The jerk starts at ``2 -a0 / tau`` (20 m/s^3 from -1 m/s^2, twice the
    constant easing's) and ends at 0, so the hold begins with no step in jerk.
    """
    if a0 < 0 and hold_s > 0.0:
        tau = easing_s(-a0)
        return SpeedProfile([0.0, tau, tau + hold_s, length, length + STAND_AFTER_S],
                            [v0, held_level_mps(v0, a0), held_level_mps(v0, a0), 0.0, 0.0], [a0, 0.0, 0.0, 0.0, 0.0])
    beyond = eased is None and not cubic_lasts(v0, a0, length) and falling_easing_fits(v0, a0, length)
    falling = a0 < 0 and (eased or beyond)
    if a0 > 0 or falling:
        tau = easing_s(abs(a0))
        return SpeedProfile([0.0, tau, length, length + STAND_AFTER_S], [v0, v0 + 0.5 * a0 * tau, 0.0, 0.0],
                            [a0, 0.0, 0.0, 0.0])
    if a0 < 0 and not cubic_lasts(v0, a0, length):
        a0 = -3.0 * v0 / length
    return SpeedProfile([0.0, length, length + STAND_AFTER_S], [v0, 0.0, 0.0], [a0, 0.0, 0.0])


def falling_easing_fits(v0: float, a0: float, length: float) -> bool:
    """Whether a stop from a slowing state (v0 m/s, a0 < 0 m/s^2) can ease off its deceleration first, in ``length`` s.

    The easing (`easing_s` of ``-a0``) must end above standing and leave the S-curve down from
    its speed ``u = v0 + a0 tau / 2`` a deceleration within `MAX_ACCEL_MPS2` (``1.5 u / (length -
    tau)``), as `shortest_stop_s` asks of every stop.

    Parameters
    ----------
    v0, a0 : float
        Speed (m/s) and acceleration (m/s^2) at the command.
    length : float
        The stop's length, s.

    Returns
    -------
    bool
        False for ``a0 >= 0`` (nothing to ease off), or where the easing ends at or below standing
        (0.3 m/s at -3 m/s^2: 0.3 s, 0.45 m/s lost) or leaves the S-curve too short.
    """
    if a0 >= 0:
        return False
    tau = easing_s(-a0)
    level = v0 + 0.5 * a0 * tau
    return level > 0.0 and length - tau >= 1.5 * level / MAX_ACCEL_MPS2


def held_level_mps(v0: float, a0: float) -> float:
    """The speed (m/s) a held stop from (v0 m/s, a0 < 0 m/s^2) holds: ``v0 + a0 tau / 3``, ``tau = easing_s(-a0)``.

    The easing's acceleration ``a0 (1 - t / tau)^2`` (its jerk falling linearly from ``2 -a0 / tau`` to 0)
    loses ``-a0 tau / 3``: from 0.4 m/s at -1 m/s^2, 0.367 m/s, where the constant jerk of the eased stop
    (`stop_profile`'s ``eased``) loses ``-a0 tau / 2`` (0.350 m/s).
    """
    return v0 + a0 * easing_s(-a0) / 3.0


def held_stop_fits(v0: float, a0: float, length: float, hold_s: float) -> bool:
    """Whether a held stop (`stop_profile`'s ``hold_s``) from (v0 m/s, a0 m/s^2) fits in ``length`` s.

    Slowing only (``a0 < 0``), its held speed (`held_level_mps`) above standing, and the S-curve
    after the easing and the hold long enough for a deceleration within `MAX_ACCEL_MPS2`
    (``1.5 u / (length - tau - hold_s)``), as `falling_easing_fits` asks of the eased stop.
    """
    if a0 >= 0 or hold_s <= 0.0:
        return False
    level = held_level_mps(v0, a0)
    return level > 0.0 and length - easing_s(-a0) - hold_s >= 1.5 * level / MAX_ACCEL_MPS2


def shortest_stop_s(v0: float, a0: float = 0.0) -> float:
    """The shortest stop (s) the planner considers from (v0 m/s, a0 m/s^2): its search's first length.

    ``max(1.5 u / MAX_ACCEL_MPS2, 0.2 s)`` (the cubic's peak deceleration ``1.5 u / T`` within
    `MAX_ACCEL_MPS2`), plus the easing of a rising speed (`stop_profile`) when ``a0 > 0``; ``u`` is
    the speed the cubic starts from: ``v0``, or the top of the easing ``v0 + a0 tau / 2`` (from
    ``v0`` alone the stop of a run still speeding up broke the bound: 10.19 m/s^2).
    """
    easing = easing_s(a0) if a0 > 0 else 0.0
    return max(1.5 * stop_top_mps(v0, a0) / MAX_ACCEL_MPS2 * (1.0 + 1e-9), MIN_STOP_S) + easing


def stop_top_mps(v0: float, a0: float = 0.0) -> float:
    """The highest speed of a stop from (v0 m/s, a0 m/s^2), m/s: ``v0``, or if rising the top ``v0 + a0 tau / 2``."""
    return v0 + 0.5 * a0 * easing_s(a0) if a0 > 0 else v0


def easing_s(a0: float) -> float:
    """Time (s) to bring an acceleration of size ``a0`` (m/s^2, > 0) to 0, jerk at most `EASING_JERK_MPS3`.

    ``max(a0 / J, sqrt(a0 / J x EASING_S))``: the jerk-limited time, or, below an acceleration of
    ``J x EASING_S`` (1 m/s^2), the geometric mean of that and `EASING_S`, gentler still. It goes to
    0 with ``a0``, so a stop's length is continuous in the acceleration at its command (a flat
    0.1 s at least made it jump by 0.1 s between ``a0 = 0`` and ``a0 = 1e-12 m/s^2``).
    """
    jerk_limited = a0 / EASING_JERK_MPS3
    return max(jerk_limited, math.sqrt(jerk_limited * EASING_S))


def cubic_lasts(v0: float, a0: float, length: float) -> bool:
    """Whether the single cubic from (v0, a0 < 0) to 0 over ``length`` s stays >= 0: ``length <= 3 v0 / -a0``.

    The bound with a relative margin of 1e-9, so that `GaitController.stop`'s ``a0 = -3 v0 / length``
    (its clamp) keeps the cubic whatever the rounding.
    """
    return -a0 * length <= 3.0 * v0 * (1.0 + 1e-9)
