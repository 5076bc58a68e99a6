"""The walk -> run blend of a changing speed, spread over one stride in time (`RunWeightSchedule`).

At a constant speed the weight of running is ``w(v) = 6 x^5 - 15 x^4 + 10 x^3`` across the band
``[v_wr - 0.05 sqrt(g L), v_wr]`` (`gaitdata.trajectory.planner.TRANSITION_BAND_HAT`). A profile
that accelerates through that narrow band would switch style within a few tens of
milliseconds: the angular acceleration then holds the term ``w''(v) v'^2 (Y_run - Y_walk)``,
several times the steady gait's at a Euro NCAP start (0 -> 8 km/h within 1.5 m). While the speed
changes, the planner therefore uses the weight averaged over time with a triangular window one
stride long (half-width half a stride period at the top of the band), centred on each sample:
the change of style takes about one stride, as a person's does, its second time derivative is
about ``4 / T_stride^2`` at most (the fine time grid it is interpolated on adds a few per cent),
and wherever the speed stays outside the band (or is constant) for half
a stride either side, the weight is exactly ``w(v)``. So a constant-speed run is unchanged, and so
is a crossing that takes longer than two strides anyway (its ``w''`` is already small).
"""

from __future__ import annotations

import numpy as np

from .hermite import centred_slopes, hermite_value
from .shapes import blend_weight

__all__ = ["RunWeightSchedule"]

#: Samples of the window's half-width on the fine time grid of the average.
_WINDOW_SAMPLES = 200
#: Samples per profile interval when looking for where the speed is inside the band.
_SEARCH_SAMPLES = 512
#: A crossing of the band that takes longer than this many strides is left as it is: its static
#: weight's second time derivative, at most ``6 / T_cross^2``, is already below the window's bound.
_SLOW_CROSSING_STRIDES = 2.0


class RunWeightSchedule:
    """Weight of running against time for one speed profile (see the module docstring).

    Parameters
    ----------
    plan : SpeedPlan
        A two-gait plan (``transition_mps`` set); otherwise the schedule is empty.
    profile : SpeedProfile
    end_s : float
        The last sample time, s.

    Attributes
    ----------
    windows : list of (ndarray, ndarray, ndarray)
        Per time interval where the weight is averaged: fine times (s), weights, their slopes (1/s).
    half_width_s : float
        Half-width of the triangular window, s (0 for an empty schedule).
    """

    def __init__(self, plan, profile, end_s: float):
        self.windows: list = []
        self.half_width_s = 0.0
        self._starts = self._ends = np.empty(0)
        band = plan.transition_mps
        if band is None or not plan.gait_pct or len(profile) < 2:
            return
        self._band = band
        stride_hz = float(np.interp(band[1], plan.grid_mps, plan.stride_frequency_hz))
        self.half_width_s = 0.5 / stride_hz
        slow = 2.0 * self.half_width_s * _SLOW_CROSSING_STRIDES
        fast = [(lo, hi) for lo, hi in self._crossings(profile, end_s) if hi - lo < slow]
        for lo, hi in _merge(fast, self.half_width_s):
            self.windows.append(self._window(profile, lo, hi))
        # the windows' first and last times (in order, apart): a chunk of samples visits only those it overlaps
        self._starts = np.array([times[0] for times, _, _ in self.windows])
        self._ends = np.array([times[-1] for times, _, _ in self.windows])

    def static(self, speeds) -> np.ndarray:
        """``w(v)``, the weight of running at a constant speed (m/s)."""
        lo, hi = self._band
        return blend_weight((np.asarray(speeds, dtype=float) - lo) / (hi - lo))

    def run_weight_at(self, time_s: np.ndarray, speeds: np.ndarray) -> np.ndarray | None:
        """Weight of running at the samples (times s, speeds m/s), or None where it is ``w(v)`` throughout."""
        if not self.windows or time_s[-1] < self.windows[0][0][0] or time_s[0] > self.windows[-1][0][-1]:
            return None
        out = None
        # the windows that end at or after the first sample and start at or before the last (a profile of an
        # hour crossing the band every 22 s has some 160 windows; a chunk of 65 s overlaps a few)
        reach = slice(int(np.searchsorted(self._ends, time_s[0])),
                      int(np.searchsorted(self._starts, time_s[-1], side="right")))
        for times, weights, slopes in self.windows[reach]:
            first, last = np.searchsorted(time_s, (times[0], times[-1]))
            if last <= first:
                continue
            if out is None:
                out = self.static(speeds)
            out[first:last] = np.clip(hermite_value(times, weights, slopes, time_s[first:last]), 0.0, 1.0)
        return out

    def _crossings(self, profile, end_s: float) -> list:
        """Time intervals (s) where ``0 < w(v(t)) < 1`` while the speed changes, within the run."""
        lo, hi = self._band
        t, v = profile.time_s, profile.speed_mps
        out = []
        for k in range(len(t) - 1):
            # between rows the speed is monotone (the profile's interpolation), so it is in the band
            # only if the rows' speeds straddle or enter it
            if v[k] == v[k + 1] or max(v[k], v[k + 1]) <= lo or min(v[k], v[k + 1]) >= hi:
                continue
            if t[k] > end_s + self.half_width_s or t[k + 1] < -self.half_width_s:
                continue
            times = np.linspace(t[k], t[k + 1], _SEARCH_SAMPLES)
            speeds = profile.speed_at(times)
            inside = np.flatnonzero((speeds > lo) & (speeds < hi))
            if inside.size:
                step = times[1] - times[0]
                out.append((times[inside[0]] - step, times[inside[-1]] + step))
        return out

    def _window(self, profile, lo: float, hi: float):
        """The averaged weight on a fine grid over ``[lo - a, hi + a]`` (a = half-width), with its slopes."""
        a = self.half_width_s
        step = a / _WINDOW_SAMPLES
        count = int(np.ceil((hi - lo + 2 * a) / step)) + 1
        times = lo - a + step * np.arange(count)
        # the static weight over [lo - 2a, hi + 2a]: each output needs a either side of it
        fine = lo - 2 * a + step * np.arange(count + 2 * _WINDOW_SAMPLES)
        box = np.full(_WINDOW_SAMPLES + 1, 1.0 / (_WINDOW_SAMPLES + 1))
        triangle = np.convolve(box, box)
        weights = np.convolve(self.static(profile.speed_at(fine)), triangle, mode="valid")[:count]
        weights = np.where(np.abs(weights - np.round(weights)) < 1e-12, np.round(weights), weights)
        return times, weights, centred_slopes(times, weights)


def _merge(intervals: list, margin: float) -> list:
    """Intervals widened by ``margin`` on both sides, overlapping ones merged, as (lo, hi) before widening."""
    merged: list[list[float]] = []
    for lo, hi in sorted(intervals):
        if merged and lo - margin <= merged[-1][1] + margin:
            merged[-1][1] = max(merged[-1][1], hi)
        else:
            merged.append([lo, hi])
    return [(lo, hi) for lo, hi in merged]
