"""Limits that act: scale the motion so that it fits the motors (`fit_to_limits`).

Two ways, and the result says which and by how much:

- ``by="amplitude"`` (default): every angle about the standing pose times one factor ``a <= 1``.
  Velocity, acceleration and jerk scale with it exactly, so ``a`` is the smallest ratio of a
  limit to its joint's peak (`gaitdata.trajectory.sizing.motor_sizing`); the timing stays the
  model's (the legs keep pace with the speed), the swing is smaller.
- ``by="cadence"``: the stride frequency times ``c <= 1``, the largest for which every joint fits
  (by bisection on the sizing). The swing keeps its size, the steps are slower and longer than a
  person's at that speed (the legs no longer keep pace with the speed).
"""

from __future__ import annotations

from dataclasses import dataclass

from ..errors import InputValueError, MotorLimitError
from .evaluate import SetpointStream
from .request import PlanRequest
from .sizing import SIZING_RATE_HZ, MotorSizing, motor_sizing

__all__ = ["LIMIT_BY", "LimitFit", "fit_to_limits"]

#: What `fit_to_limits` may scale.
LIMIT_BY = ("amplitude", "cadence")
#: Slowest cadence `fit_to_limits` tries (times the model's).
_MIN_CADENCE = 0.05
_BISECTIONS = 14


@dataclass
class LimitFit:
    """How a motion was scaled to fit the motor limits.

    Attributes
    ----------
    by : str
        ``"amplitude"`` or ``"cadence"``.
    factor : float
        The scale factor (1.0 when the motion fitted already).
    before, after : MotorSizing
        The sizing of the motion as planned and as scaled.
    options : dict
        What to pass to `plan_trajectory` for the scaled motion (``amplitude_factor`` or
        ``cadence_factor``; empty when nothing was scaled).
    note : str
        One line saying what was scaled and by how much (empty when nothing was).
    """

    by: str
    factor: float
    before: MotorSizing
    after: MotorSizing
    options: dict
    note: str


def fit_to_limits(model, speed_profile, *, max_velocity_dps=None, max_accel_dps2=None, by: str = "amplitude",
                  duration_s=None, rate_hz: float = SIZING_RATE_HZ, request: PlanRequest | None = None,
                  **options) -> LimitFit:
    """Scale the amplitude or the cadence of a motion so that every joint fits its limits.

    Parameters
    ----------
    model : GaitModel
    speed_profile, duration_s, request, **options
        As `plan_trajectory` (its ``amplitude_factor`` and ``cadence_factor`` are what is fitted).
    max_velocity_dps, max_accel_dps2 : optional
        Limits, deg/s and deg/s^2, for every joint or per joint (`joint_limits` forms); at least one.
    by : {"amplitude", "cadence"}
    rate_hz : float
        Rate of the sizing, Hz.

    Returns
    -------
    LimitFit

    Raises
    ------
    InputValueError
        No limit, or an unknown ``by``.
    MotorLimitError
        The limits cannot be met by slowing the cadence (what the speed changes alone need).
    """
    if max_velocity_dps is None and max_accel_dps2 is None:
        raise InputValueError("scaling to limits needs a velocity and/or an acceleration limit")
    if by not in LIMIT_BY:
        raise InputValueError(f"limit scaling by {by!r} is not known; choose one of {', '.join(LIMIT_BY)}")

    request = PlanRequest.of(request, **options)
    # the scale factors shape the samples, not the speed grid: it is planned once for every trial
    plan = SetpointStream(model, speed_profile, rate_hz, duration_s=duration_s, request=request).speed_plan

    def size(**scale) -> MotorSizing:
        return motor_sizing(model, speed_profile, duration_s=duration_s, rate_hz=rate_hz,
                            max_velocity_dps=max_velocity_dps, max_accel_dps2=max_accel_dps2,
                            request=request.replace(**scale), speed_plan=plan)

    before = size()
    if before.ok:
        return LimitFit(by, 1.0, before, before, {}, "")
    if by == "amplitude":
        factor = _amplitude_factor(before)
        after = size(amplitude_factor=factor)
    else:
        factor, after = _cadence_factor(size)
    key = f"{by}_factor"
    return LimitFit(by, factor, before, after, {key: factor}, _note(by, factor, before, after))


def _amplitude_factor(sizing: MotorSizing) -> float:
    """The largest factor that brings every joint's velocity and acceleration within its limit."""
    ratios = [1.0]
    for quantity, limits in sizing.limits.items():
        for joint, limit in limits.items():
            peak = sizing.row(joint)[f"peak_{quantity}"]
            if peak > 0:
                ratios.append(limit / peak)
    # a hair below the exact ratio, so that rounding cannot leave a joint a hair over its limit
    return min(ratios) * (1.0 - 1e-9)


def _cadence_factor(size) -> tuple[float, MotorSizing]:
    """The largest cadence factor (by bisection) at which the sizing is within the limits."""
    slowest = size(cadence_factor=_MIN_CADENCE)
    if not slowest.ok:
        raise MotorLimitError(
            f"the limits cannot be met by slowing the cadence (even at {_MIN_CADENCE:g} of it: "
            + "; ".join(slowest.violations) + "); scale the amplitude instead (--limit-by amplitude)"
        )
    low, high, best = _MIN_CADENCE, 1.0, slowest
    for _ in range(_BISECTIONS):
        middle = 0.5 * (low + high)
        trial = size(cadence_factor=middle)
        if trial.ok:
            low, best = middle, trial
        else:
            high = middle
    return low, best


def _binding(sizing: MotorSizing) -> tuple[str, str]:
    """The joint and quantity whose limit is the tightest (smallest limit / peak)."""
    best = None
    for quantity, limits in sizing.limits.items():
        for joint, limit in limits.items():
            ratio = limit / max(sizing.row(joint)[f"peak_{quantity}"], 1e-300)
            if best is None or ratio < best[0]:
                best = (ratio, joint, quantity)
    return best[1], best[2]


def _note(by: str, factor: float, before: MotorSizing, after: MotorSizing) -> str:
    """The line that says what was scaled, by how much, and for which joint."""
    worst, quantity = _binding(before)
    unit = "deg/s" if quantity == "velocity_dps" else "deg/s^2"
    was, now = before.row(worst)[f"peak_{quantity}"], after.row(worst)[f"peak_{quantity}"]
    limit = before.limits[quantity][worst]
    what = (f"the amplitude of every joint scaled by {factor:.3f} (angles about the standing pose x {factor:.3f}; "
            "the timing is the model's)" if by == "amplitude" else
            f"the cadence slowed to {factor:.3f} of the model's (stride frequency x {factor:.3f}: slower, longer "
            "steps than a person's at this speed)")
    word = "velocity" if quantity == "velocity_dps" else "acceleration"
    return f"motor limits: {what}, so that {worst} {word} {was:.0f} -> {now:.0f} {unit} fits its limit {limit:g} {unit}"
