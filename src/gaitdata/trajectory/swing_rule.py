"""The safe stop's swing rule: a leg swinging at the stop command lands while the standing amplitude is kept.

A leg is swinging while its knee is between the stance extension and the swing extension control
points. Below the lowest walking speed ``v_lo`` every joint's motion is scaled toward the standing
pose by the amplitude ``blend_weight(v / v_lo)`` (the planner's standing rule, 1 from ``v_lo`` up),
so a stop that loses speed below walking shrinks the steps. The rule (`AMPLITUDE_KEPT`): the swing
ends while the amplitude is still at least 90 % of its value at the command, so that the knee is
not dragged straight mid-swing (`gaitdata.trajectory.stop.plan_safe_stop`).
"""

from __future__ import annotations

import warnings

import numpy as np

from ..errors import GaitDataWarning
from ..parameters import JOINT_EXTREMA
from .planner import lerp
from .scurves import held_level_mps
from .shapes import blend_weight

__all__ = ["AMPLITUDE_KEPT", "SafeStopWarning", "standing_amplitude", "swing_left", "swing_finished",
           "amplitude_kept", "held_amplitude_kept", "warn_unfinished"]

#: The swinging leg must finish its swing while the amplitude is at least this share of what it was.
AMPLITUDE_KEPT = 0.9
#: Samples of a stop on which the rule is checked (from the command to the stop's length).
_RULE_SAMPLES = 2001


def standing_amplitude(speed_mps, lowest_speed_mps: float) -> np.ndarray:
    """The standing rule's amplitude (share of the walking motion, 0-1) at the speeds ``speed_mps`` (m/s).

    ``blend_weight(v / v_lo)`` below the lowest walking speed ``v_lo`` (m/s), 1 from it up.
    """
    speeds = np.asarray(speed_mps, dtype=float)
    return np.where(speeds < lowest_speed_mps, blend_weight(speeds / lowest_speed_mps), 1.0)


def swing_left(plan, speed: float, phase0: float) -> dict:
    """Leg -> cycles left of its swing at the command (the knee between stance and swing extension)."""
    names = JOINT_EXTREMA["knee"]
    order = list(plan.order["knee"])
    index = int(np.clip(np.searchsorted(plan.grid_mps, speed, side="right") - 1, 0, plan.grid_mps.size - 2))
    weight = (speed - plan.grid_mps[index]) / (plan.grid_mps[index + 1] - plan.grid_mps[index])
    pct = lerp(plan.pct["knee"], index, weight)
    begin = pct[order.index(names.index("knee_stance_extension"))] / 100.0 % 1.0
    end = pct[order.index(names.index("knee_swing_extension"))] / 100.0 % 1.0
    span = (end - begin) % 1.0
    out = {}
    for leg, shift in (("right", 0.0), ("left", 0.5)):
        into = (phase0 + shift - begin) % 1.0
        if into < span:
            out[leg] = float(span - into)
    return out


def _amplitude_and_advance(plan, profile, length: float) -> tuple[np.ndarray, np.ndarray]:
    """The amplitude (0-1) and the phase advance (cycles) over a stop's samples, from the command."""
    times = np.linspace(0.0, length, _RULE_SAMPLES)
    speeds = profile.speed_at(times)
    amplitude = standing_amplitude(speeds, plan.lowest_speed_mps)
    stride = np.interp(speeds, plan.grid_mps, plan.stride_frequency_hz)
    advance = np.concatenate([[0.0], np.cumsum(0.5 * (stride[1:] + stride[:-1]) * np.diff(times))])
    return amplitude, advance


def swing_finished(plan, profile, length: float, swing: dict) -> bool:
    """Whether the phase advances by the swing left while the amplitude is >= 90 % of its start value."""
    if not swing:
        return True
    amplitude, advance = _amplitude_and_advance(plan, profile, length)
    last = int(np.flatnonzero(amplitude >= AMPLITUDE_KEPT * amplitude[0])[-1])
    return bool(advance[last] >= max(swing.values()))


def amplitude_kept(plan, profile, length: float, swing: dict) -> float | None:
    """The least amplitude (share of the command's, 0-1) from the command until the swing ends along a stop.

    None with no leg in swing; 0 where the swing does not end before standing (the amplitude is 0 at
    speed 0). The rule asks at least `AMPLITUDE_KEPT`.
    """
    if not swing:
        return None
    amplitude, advance = _amplitude_and_advance(plan, profile, length)
    ends = np.flatnonzero(advance >= max(swing.values()))
    through = amplitude if ends.size == 0 else amplitude[: int(ends[0]) + 1]
    return float(through.min() / amplitude[0])


def held_amplitude_kept(plan, v0: float, a0: float) -> float:
    """The amplitude (share of the command's, 0-1) the held stop from (v0 m/s, a0 < 0 m/s^2) keeps while it holds.

    Its easing to `held_level_mps` loses the least speed of the safe stop's shapes (the eased stop's
    constant jerk loses ``-a0 tau / 2``, the cubic goes on slowing), and the hold then keeps it: the
    most of the amplitude any of them keeps until a swing ends from that state.
    """
    amplitude = standing_amplitude(np.array([max(held_level_mps(v0, a0), 0.0), v0]), plan.lowest_speed_mps)
    return float(amplitude[0] / amplitude[1])


class SafeStopWarning(GaitDataWarning):
    """No safe stop from a state lets the swing end while the amplitude is kept (`SafeStop.amplitude_kept_pct`)."""


def warn_unfinished(v0: float, a0: float, kept_pct: float | None) -> None:
    """Say (`SafeStopWarning`, once per stop) that no stop from (v0, a0) lets the swing end with the amplitude kept.

    ``kept_pct`` is `SafeStop.amplitude_kept_pct`: at or above the rule, the held stop would keep it but not
    within the limits.
    """
    rule = 100.0 * AMPLITUDE_KEPT
    most = (f"the held stop would keep {kept_pct:.1f} % but not within the limits"
            if kept_pct is not None and kept_pct >= rule else f"at most {kept_pct:.1f} % of it is kept")
    warnings.warn(f"safe stop from {v0:.3g} m/s at {a0:+.3g} m/s^2 NOT met: no stop lets the swing end while the "
                  f"standing amplitude is >= {rule:.0f} % of its value at the command ({most}); SafeStop.ok is False",
                  SafeStopWarning, stacklevel=3)
