"""Safe stop: from any moment of a run to the standing pose, within the motors' limits (`plan_safe_stop`).

The stop is a speed change from the state at the stop command (speed ``v0``, acceleration ``a0``)
to standing, the cubic with those values and slopes at its ends (an S-curve when ``a0 = 0``), so
speed and acceleration stay continuous. Still speeding up, the speed first levels off (the
acceleration to 0 at a jerk of at most `EASING_JERK_MPS3`), then the S-curve down. Slowing, the
cubic where it lasts (``T <= 3 v0 / -a0``), else, or where the cubic meets no rule below, the
deceleration eased off the same way first (`stop_profile`'s ``eased``, `falling_easing_fits`):
the cubic keeps slowing at about ``a0`` at first, so from a fall at the bottom of walking the
amplitude was gone before a swing just begun could end. Where no length of those lets the swing
end, the held stop (`stop_profile`'s ``hold_s``): the easing's jerk falling to 0 (less speed
lost), the speed held while the swing ends, then the S-curve. Its length ``T`` is the shortest (from
``1.5 v0 / MAX_ACCEL_MPS2`` up, in steps of 25 %) for which

1. **the swing is finished**: a leg that is swinging at the command (its knee between the stance
   extension and the swing extension control points) reaches the end of its swing while the
   standing amplitude is still at least 90 % of what it was, so that the knee is not dragged
   straight mid-swing; and
2. **the limits hold**: every joint's velocity and acceleration during the stop (motor sizing at
   its own rate) within the given limits; by default, the stop never asks more of a motor than
   the run itself does (`safe_stop_at`: the run's own peaks, start and planned stop included) or,
   for a state given alone (`plan_safe_stop`), than the steady gait at any speed it passes through
   does, plus `SLOWING_SHARE` for the speed change itself, or than the state at the command itself
   asks while its acceleration eases off (`default_stop_limits`).

At speed 0 every joint is at the standing pose (the planner's standing rule), so the stop ends
there; the mannequin then stands. The result reports the stop's time and distance.
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import NamedTuple

import numpy as np

from .._checks import check_choice, check_positive, plain, to_number
from ..errors import InputValueError
from .evaluate import SetpointStream, plan_trajectory, speed_plan_for, stride_frequency_hz
from .planner import lowest_speed_mps
from .profiles import SpeedProfile, as_speed_profile
from .request import PlanRequest
from .scurves import (
    EASING_JERK_MPS3,
    EASING_S,
    MIN_STOP_S,
    STAND_AFTER_S,
    cubic_lasts,
    easing_s,
    falling_easing_fits,
    held_level_mps,
    held_stop_fits,
    shortest_stop_s,
    stop_profile,
    stop_top_mps,
)
from .sizing import SIZING_RATE_HZ, motor_sizing
from .swing_rule import (
    AMPLITUDE_KEPT,
    SafeStopWarning,
    amplitude_kept,
    held_amplitude_kept,
    swing_finished,
    swing_left,
    warn_unfinished,
)

#: The stop's speed profile is `gaitdata.trajectory.scurves`' (`stop_profile` and its helpers): named here too.
__all__ = ["SafeStop", "plan_safe_stop", "safe_stop_at", "stop_profile", "shortest_stop_s", "stop_top_mps",
           "default_stop_limits", "falling_easing_fits", "held_stop_fits", "STAND_AFTER_S", "SLOWING_SHARE",
           "EASING_JERK_MPS3", "EASING_S", "SafeStopWarning", "PREFER"]

#: What the default limits of a state given alone allow above the steady gait's peaks for the speed change itself.
#: The slowing gait's velocity is the steady gait's plus ``d theta / dv x dv/dt`` (its acceleration gains the
#: matching terms): from 2.0 m/s they add 1-3 % to the hip velocity and the shoulder's over stops of 1.5-10 s
#: (10 s: the hip's peak 240.6 deg/s = 237.3 of the phase's advance + 3.3 of the speed's change), and shrink as
#: the stop lengthens (``dv/dt`` ~ 1 / T), so where its length is free a stop exists that keeps within 3 % (a
#: falling speed's cubic lasts at most ``3 v0 / -a0``, its eased stop as long as needed: `stop_profile`).
SLOWING_SHARE = 0.03
#: Spacing of the steady speeds whose peaks bound the default limits, m/s (v_lo and the top among them).
_STEADY_STEP_MPS = 0.05
#: Sized beyond the easing's end (s), so that motor sizing has its samples however short the easing.
_EASING_TAIL_S = 0.005
#: The swing rule (`gaitdata.trajectory.swing_rule`), named here as before.
_swing_left = swing_left
_swing_finished = swing_finished
#: `plan_safe_stop`'s ``prefer``: the held stop only where the other shapes meet at no length, or the shortest met.
PREFER = ("default", "shortest")
_GROWTH = 1.25
_MAX_STOP_S = 60.0
#: The shortest stop, s (`MIN_STOP_S`; exports/c_controller.py reads it here).
_MIN_STOP_S = MIN_STOP_S


@dataclass
class SafeStop:
    """A planned stop.

    Attributes
    ----------
    trajectory : Trajectory
        The setpoints: from the command (``plan_safe_stop``, ``t = 0`` at the command) or of the
        whole run with the stop (``safe_stop_at``), standing `STAND_AFTER_S` at the end.
    profile : SpeedProfile
        The speed profile of ``trajectory``.
    begins_s : float
        When the stop begins, s.
    stop_time_s : float
        How long from the command to speed 0 (the standing pose), s.
    stop_distance_m : float
        Distance travelled meanwhile, m.
    swing : dict
        Leg -> the share of a cycle left of its swing at the command (legs in swing only).
    limits : dict
        ``{"velocity_dps": {joint: limit}, "accel_dps2": {...}}`` the stop was fitted to, and
        ``"source"``: ``"given"``, the run's own peaks (`safe_stop_at`), the default limits
        (``"the steady gait's peaks up to V m/s, +3 % for the slowing"``, `default_stop_limits`) or
        why given limits were replaced.
    ok : bool
        Whether the limits asked for hold (False if no stop up to 60 s meets them, or if the gait at
        the command already exceeds given limits: the stop is then fitted to the steady gait's peaks).
    note : str
        One line for the user.
    eased : bool or None
        The shape from a slowing state (`stop_profile`'s ``eased``): True if the deceleration eases
        off first, False for the single cubic, None if the speed was not falling. Give it to
        `GaitController.stop` with ``stop_time_s`` (and ``hold_s``) to stop as planned.
    hold_s : float
        How long a held stop holds its speed so that the swing can end (`stop_profile`'s ``hold_s``),
        s; 0 for every other stop. Give it to `GaitController.stop` with ``stop_time_s`` and
        ``eased`` (C `gd_stop_held`) to stop as planned.
    amplitude_kept_pct : float or None
        The swing rule's number: the least standing amplitude (% of its value at the command) until the
        swinging leg's swing ends, along the stop returned; where no stop lets the swing end
        (`SafeStopWarning`), the most that any of the planner's stop shapes keeps (the held stop's, whose
        easing loses the least speed: `held_level_mps`). None with no leg in swing.
    amplitude_rule_pct : float
        What the swing rule asks of ``amplitude_kept_pct``, % (90).
    """

    trajectory: object
    profile: SpeedProfile
    begins_s: float
    stop_time_s: float
    stop_distance_m: float
    swing: dict
    limits: dict
    ok: bool
    note: str
    eased: bool | None = None
    hold_s: float = 0.0
    amplitude_kept_pct: float | None = None
    amplitude_rule_pct: float = 100.0 * AMPLITUDE_KEPT


def plan_safe_stop(model, *, speed_mps, phase=0.0, acceleration_mps2=0.0, rate_hz=1000.0, max_velocity_dps=None,
                   max_accel_dps2=None, prefer: str = "default", request: PlanRequest | None = None,
                   **options) -> SafeStop:
    """Stop from a state (phase, speed, acceleration) to standing, finishing the swing, within the limits.

    Parameters
    ----------
    model : GaitModel
    speed_mps : float
        Speed at the command, m/s (>= 0).
    phase : float
        Right-leg phase at the command, cycles.
    acceleration_mps2 : float
        Acceleration of the speed at the command, m/s^2.
    rate_hz : float
        Rate of the returned setpoints, Hz.
    max_velocity_dps, max_accel_dps2 : optional
        Limits (`joint_limits` forms); default `default_stop_limits`: per joint the largest peak of
        the steady gait at any speed from ``v_lo`` to the stop's top (`stop_top_mps`), plus
        `SLOWING_SHARE` (3 %) for the speed change itself.
    prefer : {"default", "shortest"}
        ``"default"``: at each length the cubic, then the eased stop; the held stop (``hold_s``) only
        where those meet at no length with the swing unfinished. ``"shortest"``: the shortest stop met
        by any of the three (from a slowing state a held stop can be much shorter: from 0.4 m/s at
        -0.5 m/s^2, 2.33 s instead of 7.11 s; `benchmarks/safe_stop_grid.py --prefer shortest`).
    request, **options
        As `plan_trajectory` (population, gait, height_cm, shoulder_factor, ...).

    Returns
    -------
    SafeStop
        ``trajectory`` starts at the command (``t = 0``).

    Warns
    -----
    SafeStopWarning
        Once, where no stop lets the swing end at >= 90 % of the amplitude, naming the speed, the
        acceleration and the most of the amplitude kept (``ok`` is then False; the stop is the last cubic).

    Notes
    -----
    The speed grid is planned once (every speed from 0 to the stop's top, `_stop_plan`) and every
    candidate stop, the steady gait's sizing and the result are evaluated on it: its warnings are
    said once.
    """
    v0 = check_positive(speed_mps, "speed at the stop", "m/s", allow_zero=True)
    a0 = _finite(acceleration_mps2, "acceleration at the stop", "m/s^2")
    phase0 = _finite(phase, "phase at the stop", "cycles")
    check_choice("prefer", prefer, PREFER)
    request = PlanRequest.of(request, **options)
    if v0 == 0.0:
        profile = as_speed_profile(([0.0, STAND_AFTER_S], [0.0, 0.0]))
        trajectory = plan_trajectory(model, profile, rate_hz, request=request.replace(start_phase=phase0))
        return SafeStop(trajectory, profile, 0.0, 0.0, 0.0, {}, {}, True, "standing already: nothing to stop")
    plan = _stop_plan(model, v0, a0, request)
    limits, source, asked = _limits(model, v0, max_velocity_dps, max_accel_dps2, request, plan, a0=a0, phase0=phase0)
    found = _stop_length(model, v0, a0, phase0, limits, request, plan, prefer=prefer)
    ok = found.ok and asked
    profile = stop_profile(v0, a0, found.length_s, eased=found.eased, hold_s=found.hold_s)
    trajectory = plan_trajectory(model, profile, rate_hz, request=request.replace(start_phase=phase0),
                                 speed_plan=plan)
    distance = float(profile.distance_at(found.length_s))
    kept = _kept_pct(plan, v0, a0, profile, found)
    if found.unfinished and not found.ok:
        warn_unfinished(v0, a0, kept)
    return SafeStop(trajectory, profile, 0.0, found.length_s, distance, found.swing, dict(limits, source=source), ok,
                    _note(0.0, distance, source, ok, found, a0, prefer), found.eased, found.hold_s, kept)


def safe_stop_at(model, speed_profile, stop_at_s, rate_hz, *, max_velocity_dps=None, max_accel_dps2=None,
                 duration_s=None, prefer: str = "default", request: PlanRequest | None = None,
                 **options) -> SafeStop:
    """The run of a speed profile until ``stop_at_s``, then a safe stop (`plan_safe_stop`) and standing.

    Parameters
    ----------
    model : GaitModel
    speed_profile
        As `plan_trajectory`.
    stop_at_s : float
        When the stop is commanded, s (> 0).
    rate_hz : float
        Setpoint rate, Hz.
    max_velocity_dps, max_accel_dps2, prefer, request, **options
        As `plan_safe_stop` (``start_phase``/``lead`` set the run's start; its `SafeStopWarning` too).
    duration_s : float, optional
        The run's planned length: sizes the run's own peaks of a constant speed (else the run up to
        the stop).

    Returns
    -------
    SafeStop
        ``trajectory`` of the whole run (from ``t = 0``), ending `STAND_AFTER_S` after the stop.

    Notes
    -----
    Three speed grids are planned: the run's (its phase at the stop and its own peaks), the stop's
    (every candidate stop) and the result's. Only the result's warnings are said: it reaches every
    speed the output does, and no other.
    """
    profile = as_speed_profile(speed_profile)
    t_s = check_positive(stop_at_s, "stop time", "s")
    check_choice("prefer", prefer, PREFER)
    request = PlanRequest.of(request, **options)
    duration = duration_s
    if len(profile) < 2:  # a constant speed: its run has no length of its own
        duration = t_s if duration is None else duration
    v0, a0 = float(profile.speed_at(t_s)), float(profile.acceleration_at(t_s))
    stop_request = request.replace(start_phase=0.0, lead=None)
    own_peaks = max_velocity_dps is None and max_accel_dps2 is None
    # the run's grid: up to the stop, or over the whole run whose own peaks bound the stop
    run_end = max(t_s, duration if duration is not None else float(profile.time_s[-1])) if own_peaks else t_s
    with warnings.catch_warnings():  # said by the result's plan below, once
        warnings.simplefilter("ignore")
        run = SetpointStream(model, profile, SIZING_RATE_HZ, duration_s=run_end + 2.0 / SIZING_RATE_HZ,
                             request=request).speed_plan
        phase0 = _phase_at(model, profile, t_s, request, run)
        kept = None
        if v0 == 0.0:
            found, ok, limits, source = _StopFound(0.0, {}, True, None, 0.0, False), True, {}, "none needed"
        else:
            plan = _stop_plan(model, v0, a0, stop_request)
            if own_peaks:
                limits = _own_peaks(motor_sizing(model, profile, duration_s=duration, request=request,
                                                 speed_plan=run))
                source, asked = "the run's own peaks", True
            else:
                limits, source, asked = _limits(model, v0, max_velocity_dps, max_accel_dps2, stop_request, plan)
            found = _stop_length(model, v0, a0, phase0, limits, stop_request, plan, prefer=prefer)
            ok = found.ok and asked
            kept = _kept_pct(plan, v0, a0, stop_profile(v0, a0, found.length_s, eased=found.eased,
                                                        hold_s=found.hold_s), found)
    if found.unfinished and not found.ok:
        warn_unfinished(v0, a0, kept)
    whole = _joined(profile, t_s, v0, a0, found.length_s, found.eased, found.hold_s)
    trajectory = plan_trajectory(model, whole, rate_hz, request=request)
    distance = float(whole.distance_at(t_s + found.length_s) - whole.distance_at(t_s))
    return SafeStop(trajectory, whole, t_s, found.length_s, distance, found.swing, dict(limits, source=source), ok,
                    _note(t_s, distance, source, ok, found, a0, prefer), found.eased, found.hold_s, kept)


def _finite(value, name: str, unit: str) -> float:
    number = to_number(value, name, unit)
    if not math.isfinite(number):
        raise InputValueError(f"{name} {plain(number)} is not finite; give a value in {unit}")
    return number


def _phase_at(model, profile: SpeedProfile, t_s: float, request: PlanRequest, plan) -> float:
    """The right-leg phase (cycles) the run reaches at ``t_s``: integrated at 4 kHz, between the samples around it."""
    samples = int(math.floor(t_s * SIZING_RATE_HZ)) + 2     # at k / rate, k < samples: the last two bracket t_s
    stream = SetpointStream(model, profile, SIZING_RATE_HZ, duration_s=samples / SIZING_RATE_HZ, request=request,
                            speed_plan=plan)
    last = None
    for block in stream.blocks():
        last = block[:, -2:].copy()
    time_s, phase = last[0], last[1]
    return float(np.interp(t_s, time_s, phase, left=phase[0] - 0.0, right=phase[1]))


def _joined(profile: SpeedProfile, t_s: float, v0: float, a0: float, length: float,
            eased: bool | None = None, hold_s: float = 0.0) -> SpeedProfile:
    """``profile`` up to ``t_s`` (its cubic pieces unchanged), then the stop (`stop_profile`), standing."""
    keep = profile.time_s < t_s
    if length:
        stop = stop_profile(v0, a0, length, eased=eased, hold_s=hold_s)
        tail_t, tail_v, tail_a = stop.time_s + t_s, stop.speed_mps, stop.acceleration_mps2
    else:
        tail_t, tail_v, tail_a = np.array([t_s, t_s + STAND_AFTER_S]), np.zeros(2), np.zeros(2)
    return SpeedProfile(np.concatenate([profile.time_s[keep], tail_t]),
                        np.concatenate([profile.speed_mps[keep], tail_v]),
                        np.concatenate([profile.acceleration_mps2[keep], tail_a]))


def _stop_plan(model, v0: float, a0: float, request: PlanRequest):
    """The one speed grid of a stop from (v0, a0): every speed from 0 to its top, and the steady speed.

    The top is ``v0`` or, still speeding up, the top of the easing (`stop_top_mps`); the steady gaits
    whose peaks bound the stop by default are taken up to the top, or up to the lowest walking speed
    if slower (`_limits`).
    """
    top = stop_top_mps(v0, a0)
    steady = max(top, lowest_speed_mps(model, **request.grid_options()))
    return speed_plan_for(model, [v0, top, steady], request=request)


def _limits(model, v0: float, max_velocity_dps, max_accel_dps2, request: PlanRequest,
            plan, *, a0: float = 0.0, phase0: float = 0.0) -> tuple[dict, str, bool]:
    """The limits the stop is fitted to, where they come from, and whether they are the ones asked for.

    Given limits that the gait at the command already exceeds cannot be met by any stop from
    there: the stop is then fitted to the steady gait's peaks at ``v0`` (``v_lo`` if slower), and the
    source says why. By default, `default_stop_limits` up to the stop's top speed (`stop_top_mps`): a
    stop from a rising speed first levels off above ``v0``.
    """
    if max_velocity_dps is None and max_accel_dps2 is None:
        top = max(stop_top_mps(v0, a0), plan.lowest_speed_mps)
        return (default_stop_limits(model, v0, a0, phase=phase0, request=request, speed_plan=plan),
                f"the steady gait's peaks up to {top:.3g} m/s, +{SLOWING_SHARE:.0%} for the slowing", True)
    speed = max(v0, plan.lowest_speed_mps)
    steady = motor_sizing(model, speed, duration_s=_two_strides_s(model, speed, plan),
                          max_velocity_dps=max_velocity_dps, max_accel_dps2=max_accel_dps2, request=request,
                          speed_plan=plan)
    if steady.ok:
        return steady.limits, "given", True
    reason = (f"the given limits cannot be met from this state (the gait at {speed:.3g} m/s already needs more: "
              f"{steady.violations[0]}); fitted to the steady gait's peaks instead")
    return _own_peaks(steady), reason, False


def default_stop_limits(model, speed_mps: float, acceleration_mps2: float = 0.0, *, phase: float = 0.0,
                        request: PlanRequest | None = None, speed_plan=None) -> dict:
    """The limits a stop from a state given alone is fitted to: the steady gait's peaks up to its top, + 3 %.

    Per joint, the largest peak velocity (deg/s) and acceleration (deg/s^2) of the steady gait
    (`motor_sizing` over two strides) at every `_STEADY_STEP_MPS` from ``v_lo`` to the stop's top
    (`stop_top_mps`; both included; below ``v_lo`` the steady gait asks less: its amplitude and stride
    frequency both fall), times ``1 + SLOWING_SHARE`` for what the speed change itself adds
    (``d theta / dv x dv/dt`` and its derivative, which shrink as the stop lengthens). From a rising
    speed, or a slowing one whose deceleration can ease off (`falling_easing_fits`), at least what
    the easing asks (`stop_profile`'s first piece with ``eased=True``, 0.1 % above): it is the same
    in every such stop from that state (its length and jerk follow from ``a0`` alone), and it begins
    with the state's own motion, which no stop changes (from 0.6 m/s at +0.25 m/s^2 its jerk of
    5 m/s^3 takes the hip's acceleration 0.7 % above the steady peaks + 3 %; at 2.05 m/s and
    -1 m/s^2, phase 0.25, the hip already moves at 265.1 deg/s, 257.0 allowed without it: no stop
    was met). The peaks at the top alone were no bound:
    near the top of walking the knee's acceleration peaks at 1.72 m/s (7,068 deg/s^2, 3.1 % above
    its 6,853 at 2.0 m/s), and the slowing adds ~1 % to the hip's velocity, so from 2.0 m/s no stop up
    to a minute met them.

    Parameters
    ----------
    model : GaitModel
    speed_mps, acceleration_mps2 : float
        The state at the command: speed (m/s, >= 0) and its acceleration (m/s^2).
    phase : float
        Right-leg phase at the command, cycles (where the easing of a rising speed begins).
    request : PlanRequest, optional
        The plan's options.
    speed_plan : SpeedPlan, optional
        A speed grid covering 0 to the stop's top and ``v_lo``, planned already (`_stop_plan`).

    Returns
    -------
    dict
        ``{"velocity_dps": {joint: limit}, "accel_dps2": {...}}`` (joints that never move have none).
    """
    v0 = check_positive(speed_mps, "speed at the stop", "m/s", allow_zero=True)
    a0 = _finite(acceleration_mps2, "acceleration at the stop", "m/s^2")
    request = PlanRequest.of(request)
    plan = speed_plan if speed_plan is not None else _stop_plan(model, v0, a0, request)
    lowest = plan.lowest_speed_mps
    top = max(stop_top_mps(v0, a0), lowest)
    count = max(int(math.ceil((top - lowest) / _STEADY_STEP_MPS)), 1)
    limits: dict = {"velocity_dps": {}, "accel_dps2": {}}
    for speed in np.linspace(lowest, top, count + 1).tolist():
        sizing = motor_sizing(model, speed, duration_s=_two_strides_s(model, speed, plan), request=request,
                              speed_plan=plan)
        _raise_to(limits, _own_peaks(sizing), 1.0 + SLOWING_SHARE)
    if v0 > 0 and (a0 > 0 or falling_easing_fits(v0, a0, _MAX_STOP_S)):
        easing = motor_sizing(model, stop_profile(v0, a0, _MAX_STOP_S, eased=True),
                              duration_s=easing_s(abs(a0)) + _EASING_TAIL_S,
                              request=request.replace(start_phase=_finite(phase, "phase at the stop", "cycles")),
                              speed_plan=plan)
        _raise_to(limits, _own_peaks(easing), 1.0)
    return limits


def _raise_to(limits: dict, peaks: dict, factor: float) -> None:
    """Raise each joint's limit (in place) to ``factor`` x its peak in ``peaks`` where that is higher."""
    for quantity, joints in peaks.items():
        for joint, peak in joints.items():
            limits[quantity][joint] = max(limits[quantity].get(joint, 0.0), peak * factor)


def _two_strides_s(model, speed: float, plan) -> float:
    """Two strides at a steady speed (s; the steady sizing's length), at most 10 s."""
    return 2.0 / max(stride_frequency_hz(model, speed, speed_plan=plan), 0.2)


def _own_peaks(sizing) -> dict:
    """Limits at a motion's own peaks (0.1 % above), per joint; a joint that never moves (arms held still) has none.

    A limit of 0 deg/s is no limit a motor can be given (and would be refused): a still joint stays still anyway.
    """
    return {quantity: {row["joint"]: row[f"peak_{quantity}"] * (1.0 + 1e-3)
                       for row in sizing.table.rows() if row["phase"] == "all" and row[f"peak_{quantity}"] > 0}
            for quantity in ("velocity_dps", "accel_dps2")}


class _StopFound(NamedTuple):
    """What the search for a stop's length found (`_stop_length`)."""

    length_s: float         # the stop's length, s
    swing: dict             # leg -> the cycles left of its swing at the command (`_swing_left`)
    ok: bool                # whether the swing rule and the limits are met
    eased: bool | None      # `stop_profile`'s ``eased``
    searched_s: float       # the longest stop searched, s
    unfinished: bool        # not met because no swing ends while the amplitude is kept
    hold_s: float = 0.0     # `stop_profile`'s ``hold_s`` (a held stop, `_held_stop_length`)


def _stop_length(model, v0: float, a0: float, phase0: float, limits: dict, request: PlanRequest,
                 plan, *, prefer: str = "default") -> _StopFound:
    """The shortest stop (s) meeting the swing and the limits, and how it was found (`_StopFound`).

    The cubic and the eased stop first (`_shaped_stop_length`); from a slowing state where those meet
    at no length and the stop they leave does not let the swing end (`_StopFound.unfinished`), the
    held stop (`_held_stop_length`); where that meets nothing either, what the first search found.
    With ``prefer="shortest"`` the held stop is tried from every slowing state, below the length the
    first search met (the same lengths), and the shorter met stop is taken.
    """
    found = _shaped_stop_length(model, v0, a0, phase0, limits, request, plan)
    if a0 >= 0 or (prefer == "default" and (found.ok or not found.unfinished)):
        return found
    below = found.length_s if found.ok else math.inf
    held = _held_stop_length(model, v0, a0, phase0, found.swing, limits, request, plan, below_s=below)
    return found if held is None else held


def _shaped_stop_length(model, v0: float, a0: float, phase0: float, limits: dict, request: PlanRequest,
                        plan) -> _StopFound:
    """The shortest stop (s) of the cubic or the eased stop meeting the swing and the limits (`_StopFound`).

    At each length the shapes of `_shapes` in turn (the cubic first); the shape returned is
    `stop_profile`'s ``eased``. The search ends at `_MAX_STOP_S`, or from a slowing state that
    cannot ease its deceleration off first (`falling_easing_fits`) at ``3 v0 / -a0``, beyond which
    the cubic would dip below 0. From a slowing state that no length meets, the stop returned is
    the last cubic that lasts, as before the easing was tried (the longest eased one would creep
    toward standing for up to a minute: from 0.056 m/s at -0.62 m/s^2, in euroncap-cpna's stop,
    52.9 s against the cubic's 0.25 s).
    """
    length = shortest_stop_s(v0, a0)
    longest = _MAX_STOP_S
    if a0 < 0 and not falling_easing_fits(v0, a0, _MAX_STOP_S):
        longest = 3.0 * v0 / -a0
    swing = swing_left(plan, v0, phase0)
    fallback = length
    while True:
        for eased in _shapes(v0, a0, length):
            if _stop_met(model, stop_profile(v0, a0, length, eased=eased), length, phase0, swing, limits,
                         request, plan):
                return _StopFound(length, swing, True, eased, length, False)
        if a0 < 0 and cubic_lasts(v0, a0, length):
            fallback = length
        if length * _GROWTH > min(longest, _MAX_STOP_S):
            found, eased = (fallback, False) if a0 < 0 else (length, None)
            unfinished = not swing_finished(plan, stop_profile(v0, a0, found, eased=eased), found, swing)
            return _StopFound(found, swing, False, eased, length, unfinished)
        length *= _GROWTH


def _held_stop_length(model, v0: float, a0: float, phase0: float, swing: dict, limits: dict, request: PlanRequest,
                      plan, *, below_s: float = math.inf) -> _StopFound | None:
    """The shortest held stop (`stop_profile`'s ``hold_s``) meeting the swing and the limits, or None.

    Tried only where neither the cubic nor the eased stop meets at any length (so every stop met by
    those keeps its bytes) and the swing is what fails: the eased stop's constant jerk loses ``-a0 tau / 2`` before the
    deceleration is gone, the held stop's falling jerk a third, and the speed is then held for the
    swing left at its stride frequency (the easing's own advance is a margin). From 0.4 m/s at
    -1 m/s^2 the eased stop reaches 0.350 m/s, 88.9 % of the command's amplitude (90 % needs
    0.354 m/s: no easing at <= 10 m/s^3, which loses at least ``a0^2 / 2J`` = 0.05 m/s, can keep it);
    the held stop holds 0.367 m/s. The lengths are the first search's (`shortest_stop_s` x 1.25^n), those
    shorter than ``below_s`` (s).
    """
    level = held_level_mps(v0, a0)
    frequency = float(np.interp(level, plan.grid_mps, plan.stride_frequency_hz))
    if level <= 0.0 or frequency <= 0.0:
        return None
    hold = max(swing.values()) / frequency
    length = shortest_stop_s(v0, a0)
    while length <= _MAX_STOP_S and length < below_s:
        if held_stop_fits(v0, a0, length, hold) and _stop_met(
                model, stop_profile(v0, a0, length, hold_s=hold), length, phase0, swing, limits, request, plan):
            return _StopFound(length, swing, True, True, length, False, hold)
        length *= _GROWTH
    return None


def _shapes(v0: float, a0: float, length: float) -> tuple:
    """The stop shapes tried at ``length`` (`stop_profile`'s ``eased``): slowing, the cubic, then the easing.

    The cubic where it lasts (``length <= 3 v0 / -a0``): the stops met before the easing was tried
    keep their shape. The easing where it fits (`falling_easing_fits`): a cubic keeps slowing at
    about ``a0`` at first, so at the bottom of walking the amplitude fell below 90 % before a swing
    just begun could end (0.5 m/s at -0.25 m/s^2, 0.6-0.7 m/s at -0.5: no stop met).
    """
    if a0 >= 0:
        return (None,)
    shapes = (False,) if cubic_lasts(v0, a0, length) else ()
    return shapes + ((True,) if falling_easing_fits(v0, a0, length) else ())


def _stop_met(model, profile: SpeedProfile, length: float, phase0: float, swing: dict, limits: dict,
              request: PlanRequest, plan) -> bool:
    """Whether a candidate stop finishes the swing (`_swing_finished`) and keeps within the limits."""
    if not swing_finished(plan, profile, length, swing):
        return False
    sizing = motor_sizing(model, profile, max_velocity_dps=limits["velocity_dps"] or None,
                          max_accel_dps2=limits["accel_dps2"] or None,
                          request=request.replace(start_phase=phase0), speed_plan=plan)
    return sizing.ok


def _falling_easing(a0: float, eased: bool | None, hold_s: float = 0.0) -> str:
    """The note's words for a slowing state's easing (`stop_profile`'s ``eased``, ``hold_s``); nothing for a cubic."""
    if a0 < 0 and hold_s > 0.0:
        return (f"the deceleration ({a0:.3g} m/s^2) eased off over {easing_s(-a0):.3f} s (its jerk falling to 0), "
                f"then the speed held {hold_s:.3f} s for the swing")
    if a0 < 0 and eased:
        return f"the deceleration ({a0:.3g} m/s^2) eased off over {easing_s(-a0):.3f} s first"
    return ""


def _kept_pct(plan, v0: float, a0: float, profile: SpeedProfile, found: _StopFound) -> float | None:
    """`SafeStop.amplitude_kept_pct`: along the stop returned; from a fall whose swing cannot end, the held stop's."""
    if not found.swing:
        return None
    if found.unfinished and a0 < 0:
        return 100.0 * held_amplitude_kept(plan, v0, a0)
    return 100.0 * amplitude_kept(plan, profile, found.length_s, found.swing)


def _note(begins_s: float, distance: float, source: str, ok: bool, found: _StopFound, a0: float,
          prefer: str = "default") -> str:
    """The stop's one line: its length, distance, the easing of a slowing state, the swing, the verdict."""
    does = "'s swing cannot end ({left:.2f} cycle)" if found.unfinished else " finishes its swing ({left:.2f} cycle)"
    legs = ", ".join(f"the {leg} leg" + does.format(left=left) for leg, left in found.swing.items())
    legs = "; ".join(part for part in (_falling_easing(a0, found.eased, found.hold_s), legs) if part)
    if "cannot be met" in source:
        verdict = f"; {source}"
    elif ok:
        verdict = f"; within the limits ({source})"
    elif found.unfinished:
        verdict = (f"; NOT met even by a {found.searched_s:.3g} s stop: no swing ends while the amplitude is >= "
                   f"{AMPLITUDE_KEPT:.0%} of its value at the command (limits: {source})")
    else:
        verdict = f"; the limits ({source}) are NOT met even by a {found.searched_s:.1f} s stop"
    shortest = "; the shortest of the cubic, eased and held stops (prefer='shortest')" if prefer == "shortest" else ""
    return (f"safe stop at t = {begins_s:.3f} s: standing after {found.length_s:.3f} s and {distance:.3f} m"
            + (f"; {legs}" if legs else "") + verdict + shortest)
