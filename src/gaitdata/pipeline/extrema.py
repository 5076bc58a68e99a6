"""Extrema of hip and knee curves over the gait cycle: the control points of the paper.

Yi et al. 2013 (Figure 3) control the mannequin by the angles where each joint reverses:
the hip at maximum flexion and maximum extension, the knee at four points (stance flexion,
stance extension, swing flexion, swing extension). This module finds them on a measured
curve sampled over one cycle (0 % = heel contact, the last sample equal to 100 % or not),
with a parabola through the three samples around each discrete extremum, so that the timing
is not limited to the sampling grid (2 % for Schwartz 2008). Every search window is periodic
(wrapped round the cycle): an extremum whose window's end falls on a still rising (or falling)
curve is followed across the end to its turning point, so that no extremum is clipped to the
window (the late-swing hip peak of some walkers lies just after heel contact).

Names: ``hip_flexion``, ``hip_extension``, ``knee_stance_flexion``, ``knee_stance_extension``,
``knee_swing_flexion``, ``knee_swing_extension``; each with ``_deg`` (angle) and ``_pct``
(% gait cycle, in [0, 100)); `gaitdata.parameters` holds the names.

Two extrema sit near the wrap of the cycle: hip flexion late in swing and knee swing extension
just before heel contact. `unwrap_extrema` is the one rule that keeps the cyclic order of the
events: hip flexion is put in ``(hip extension, hip extension + 100]`` and knee swing extension
in ``(knee swing flexion, knee swing flexion + 100]``, so a value may exceed 100 (101 % = 1 %
after the next contact). The arm (`arm_extrema`: ``shoulder_flexion``, ``shoulder_extension``)
peaks forward around heel contact of the stride leg (the arm opposite it), so shoulder flexion
is unwrapped after shoulder extension the same way.
"""

from __future__ import annotations

import numpy as np

__all__ = ["hip_extrema", "knee_extrema", "arm_extrema", "unwrap_cycle_pct", "unwrap_extrema", "unwrap_note"]


def _periodic_samples(cycle_pct, angle_deg) -> tuple[np.ndarray, np.ndarray]:
    """Drop a closing sample at 100 % so that the samples are one period, uniformly spaced."""
    pct = np.asarray(cycle_pct, dtype=float)
    y = np.asarray(angle_deg, dtype=float)
    if pct.shape != y.shape or pct.ndim != 1 or pct.size < 5:
        raise ValueError("cycle_pct and angle_deg must be 1-D of the same length (>= 5)")
    if not np.isfinite(y).all():
        raise ValueError("angle curve contains NaN or infinite values")
    if np.isclose(pct[-1] - pct[0], 100.0):
        pct, y = pct[:-1], y[:-1]
    step = np.diff(pct)
    if not np.allclose(step, step[0]):
        raise ValueError("cycle_pct must be uniformly spaced")
    return pct, y


def _refine(pct: np.ndarray, y: np.ndarray, index: int) -> tuple[float, float]:
    """Vertex of the parabola through samples index-1, index, index+1 (periodic).

    ``index`` may lie outside ``0 .. n - 1`` (a search window wrapped past the end of the cycle);
    the timing is returned in [0, 100) either way (`unwrap_extrema` restores the cyclic order).
    """
    n = y.size
    step = pct[1] - pct[0]
    y0, y1, y2 = y[(index - 1) % n], y[index % n], y[(index + 1) % n]
    denominator = y0 - 2 * y1 + y2
    offset = 0.0 if denominator == 0 else 0.5 * (y0 - y2) / denominator
    offset = float(np.clip(offset, -0.5, 0.5))
    value = y1 - 0.25 * (y0 - y2) * offset
    return float(value), float((pct[0] + (index + offset) * step - pct[0]) % 100.0 + pct[0]) % 100.0


def _arg_in(y: np.ndarray, start: int, stop: int, *, find_max: bool,
            open_ends: tuple[bool, bool] = (False, False)) -> int:
    """Index of the extremum over the periodic window [start, stop), followed across an open end.

    The window is a wrapped range of sample indices (``stop`` may exceed ``n`` or be below
    ``start``: it continues into the next cycle). An end of the window that is the end of the
    cycle (heel contact; ``open_ends``) is not a bound of the event: where the window's max (or
    min) lies on it, the curve is still rising (or falling) there, so the search follows it on
    across heel contact, round the cycle, to the first sample that is a turning point. A swing
    peak just after heel contact is so found where it is (e.g. 101 % = 1 % of the next cycle),
    never clipped to the window's last sample. An end inside the cycle (another event bounds the
    window) is kept. The index returned is unwrapped (it may be >= n or < 0).
    """
    n = y.size
    if stop <= start:
        stop += n
    indices = np.arange(start, stop)
    sign = 1.0 if find_max else -1.0
    best = int(indices[int(np.argmax(sign * y[indices % n]))])
    for direction, edge, is_open in ((1, stop - 1, open_ends[1]), (-1, start, open_ends[0])):
        if best != edge or not is_open:
            continue
        for _ in range(n // 2):  # at most half a cycle on
            nxt = best + direction
            if sign * y[nxt % n] <= sign * y[best % n]:
                break
            best = nxt
    return best


def _window(search_pct: tuple[float, float], pct: np.ndarray) -> tuple[int, int, tuple[bool, bool]]:
    """Sample indices of a % cycle window, and which of its ends is heel contact (0 % or 100 %)."""
    step = pct[1] - pct[0]
    lo, hi = (int(round((s - pct[0]) / step)) for s in search_pct)
    return lo, hi, (search_pct[0] <= 0.0, search_pct[1] >= 100.0)


def hip_extrema(cycle_pct, angle_deg, *, flexion_search_pct: tuple[float, float] = (55.0, 100.0)) -> dict[str, float]:
    """Maximum flexion (in late swing) and maximum extension of a hip or thigh curve.

    Flexion is the maximum within ``flexion_search_pct`` (default 55-100 %, the swing peak
    the paper marks in its Figure 4): a thigh-to-vertical curve can have a second, similar
    peak just after heel contact, and taking whichever is higher would make the timing jump
    between ~90 % and ~5 % from one speed to the next. The window is periodic: where the curve
    is still rising at its end (a swing peak just after heel contact), the search follows it
    into the next cycle to the peak (`_arg_in`), so such a peak is found at, say, 1.5 % (101.5 %
    once unwrapped after extension), not clipped to the last sample before 100 %. Extension is
    the curve's minimum.
    """
    pct, y = _periodic_samples(cycle_pct, angle_deg)
    lo, hi, open_ends = _window(flexion_search_pct, pct)
    flexion = _arg_in(y, lo, hi, find_max=True, open_ends=open_ends)
    out = {}
    for name, index in (("hip_flexion", flexion), ("hip_extension", int(np.argmin(y)))):
        out[f"{name}_deg"], out[f"{name}_pct"] = _refine(pct, y, index)
    return out


def knee_extrema(cycle_pct, angle_deg, *, stance_search_pct: tuple[float, float] = (0.0, 35.0)) -> dict[str, float]:
    """The four knee reversals of a walking or running knee flexion curve.

    Swing flexion is the curve's maximum. Stance flexion is the maximum in
    ``stance_search_pct`` (loading response; 0-35 % by default; followed back across heel contact
    where the window's first sample is its maximum, `_arg_in`). Stance extension is the
    minimum between the two flexion peaks, swing extension the minimum from the swing peak
    round to the stance peak of the next cycle.
    """
    pct, y = _periodic_samples(cycle_pct, angle_deg)
    n = y.size
    swing = int(np.argmax(y))
    lo, hi, (open_start, _) = _window(stance_search_pct, pct)
    # the window ends at the swing peak at the latest: an event inside the cycle, never followed past
    stance = _arg_in(y, lo, min(hi, swing), find_max=True, open_ends=(open_start, False))
    stance_ext = _arg_in(y, stance + 1, swing, find_max=False)
    swing_ext = _arg_in(y, swing + 1, stance + n, find_max=False)
    out = {}
    for name, index in (("knee_stance_flexion", stance), ("knee_stance_extension", stance_ext),
                        ("knee_swing_flexion", swing), ("knee_swing_extension", swing_ext)):
        out[f"{name}_deg"], out[f"{name}_pct"] = _refine(pct, y, index)
    return out


def arm_extrema(cycle_pct, angle_deg) -> dict[str, float]:
    """Maximum flexion (arm forward) and maximum extension (arm back) of an upper-arm curve.

    The arm swings once per cycle, so these are the curve's maximum and minimum (parabolic
    refinement as for the legs). Names ``shoulder_flexion_*`` and ``shoulder_extension_*``;
    timings in [0, 100), not unwrapped (`unwrap_extrema` puts flexion after extension).
    """
    pct, y = _periodic_samples(cycle_pct, angle_deg)
    out = {}
    for name, index in (("shoulder_flexion", int(np.argmax(y))), ("shoulder_extension", int(np.argmin(y)))):
        out[f"{name}_deg"], out[f"{name}_pct"] = _refine(pct, y, index)
    return out


def unwrap_cycle_pct(value_pct: float, after_pct: float) -> float:
    """Put a % cycle value into ``(after_pct, after_pct + 100]``: the cyclic order after an event.

    Parameters
    ----------
    value_pct : float
        % gait cycle of an event.
    after_pct : float
        % gait cycle of the event it follows.

    Returns
    -------
    float
        ``value_pct`` plus or minus a whole number of cycles (100 %).
    """
    value = float(value_pct)
    while value <= after_pct:
        value += 100.0
    while value > after_pct + 100.0:
        value -= 100.0
    return value


#: (event, the event it follows round the cycle) for the two extrema near the wrap.
_UNWRAP_AFTER = (("hip_flexion_pct", "hip_extension_pct"), ("knee_swing_extension_pct", "knee_swing_flexion_pct"),
                 ("shoulder_flexion_pct", "shoulder_extension_pct"))


def unwrap_extrema(values: dict) -> dict:
    """Unwrap the timings of extrema that follow another extremum in the cycle.

    Hip flexion % after hip extension, knee swing extension % after swing flexion and shoulder
    flexion % after shoulder extension.

    Parameters
    ----------
    values : dict
        ``<extremum>_pct`` (and any other) entries, e.g. of `hip_extrema` and `knee_extrema`.

    Returns
    -------
    dict
        A copy with the two timings moved by `unwrap_cycle_pct` where both events are present.
    """
    out = dict(values)
    for event, after in _UNWRAP_AFTER:
        if event in out and after in out:
            out[event] = unwrap_cycle_pct(out[event], out[after])
    return out


def unwrap_note(name: str) -> str:
    """How `unwrap_extrema` places a timing, for the ``data`` text of a fit (``""`` if it leaves it alone).

    Parameters
    ----------
    name : str
        ``<extremum>_pct``.
    """
    for event, after in _UNWRAP_AFTER:
        if name == event:
            return f"unwrapped to follow {after} ({after} < {event} <= {after} + 100, so it may exceed 100)"
    return ""
