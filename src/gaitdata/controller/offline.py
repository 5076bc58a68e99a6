"""Offline against online: how far an offline plan's angles are from what `GaitController` sets on the track.

`plan_trajectory` writes a file in advance; on the track `GaitController` follows the carrier's
measured speed tick by tick. Fed the plan's own speeds, the two agree to a few hundredths of a
degree except where the speed crosses the walk -> run band faster than two strides: the default
plan (``band_window="centred"``) spreads the change of style over a stride centred on the
crossing, which the controller cannot know of in advance; ``band_window="causal"`` plans the
controller's motion (docs/driving.md, "Where offline and online differ"). `offline_online`
measures the difference of one plan, `preset_offline_online` of a scenario preset (what
``gaitdata scenario run`` writes, per band window); `benchmarks/track.py` and the report's presets
page (``build/presets.html``) print them.
"""

from __future__ import annotations

from dataclasses import dataclass, replace

import numpy as np

from .._checks import check_positive
from ..errors import InputValueError
from ..trajectory.band_slew import BAND_APPROACH_MPS, BAND_WINDOWS
from ..trajectory.evaluate import plan_trajectory
from .loop import SPEED_FILTER_HZ, GaitController
from .table import build_table

__all__ = ["OfflineOnline", "offline_online", "preset_offline_online", "STEADY_AFTER_START_S",
           "STEADY_BEFORE_STOP_S"]

#: The steady gait is counted from this long after the steady phase starts, s: beyond the start's transients
#: (the tracker's lag, the band slew's catch-up) and the planner's look-ahead of half a stride.
STEADY_AFTER_START_S = 2.0
#: ... to this long before the stop starts, s (the centred plan looks half a stride ahead into the stop).
STEADY_BEFORE_STOP_S = 0.5
#: The angle columns of a `Trajectory`'s array and of a `Setpoints` tuple: hip, knee, shoulder, left and right.
_ANGLES = slice(3, 9)


@dataclass(frozen=True)
class OfflineOnline:
    """The largest difference between an offline plan's angles and the controller's setpoints, deg.

    ``start_stop_deg`` over everything but the steady gait (standing, the start, the stop),
    ``steady_deg`` over the steady gait (`STEADY_AFTER_START_S` after the steady phase starts to
    `STEADY_BEFORE_STOP_S` before it ends); ``phase_cycles`` the largest gait-phase difference, cycles.
    The controller ticked at ``rate_hz`` (Hz) on the plan's speeds, with its tracker at
    ``speed_filter_hz`` (Hz; None: unfiltered). ``same_plan_as``: the band window whose plan this
    window's is, sample for sample (the run stays below the walk -> run band), and so its figures.
    """

    band_window: str
    start_stop_deg: float
    steady_deg: float
    phase_cycles: float
    rate_hz: float
    speed_filter_hz: float | None
    same_plan_as: str | None = None


def offline_online(planned, controller: GaitController, *, steady_s, band_window: str = "centred") -> OfflineOnline:
    """Feed ``controller`` the speeds of the plan ``planned`` at its rate and compare their angles.

    Parameters
    ----------
    planned : Trajectory
        The offline plan (`plan_trajectory`), from standing.
    controller : GaitController
        Freshly made (or reset) for the plan's body and options; it is advanced through the whole plan.
    steady_s : (float, float)
        Start and end of the steady phase, s (the steady gait is counted inside it, `OfflineOnline`).
    band_window : str
        The plan's band window, recorded in the result (`BAND_WINDOWS`).

    Returns
    -------
    OfflineOnline
    """
    start, end = (float(t) for t in steady_s)
    rate_hz = float(planned.plan["rate_hz"])
    dt_s = 1.0 / rate_hz
    update = controller.update
    ticks = [update(dt_s if k else 0.0, speed_mps=float(v)) for k, v in enumerate(planned.speed_mps)]
    difference = np.abs(np.array([t[_ANGLES] for t in ticks]) - planned.to_numpy()[:, _ANGLES]).max(axis=1)
    time_s = planned.time_s
    steady = (time_s > start + STEADY_AFTER_START_S) & (time_s < end - STEADY_BEFORE_STOP_S)
    phase = np.abs(planned.phase - np.array([t.phase for t in ticks]))
    return OfflineOnline(band_window, _largest(difference[~steady]), _largest(difference[steady]),
                         float(phase.max()), rate_hz, controller.speed_filter_hz)


def _largest(values: np.ndarray) -> float:
    """The largest value, 0.0 of none (a run too short for a steady gait has none)."""
    return float(values.max()) if values.size else 0.0


def preset_offline_online(model, preset, *, band_windows=tuple(BAND_WINDOWS), rate_hz: float = 1000.0,
                          speed_filter_hz: float | None = SPEED_FILTER_HZ, table=None,
                          plans: dict | None = None) -> list[OfflineOnline]:
    """The offline - online difference of a scenario preset, per band window.

    The offline plan is what ``gaitdata scenario run NAME --band-window W`` writes (the preset's
    speed profile, body, gait and shoulder rule: `Preset.plan_request`); the online motion is
    `GaitController` built for the same request (its default band slew) and fed the plan's speeds.
    Where no speed of the run comes within `BAND_APPROACH_MPS` of the walk -> run band, every band
    window plans the same samples (`BAND_WINDOWS` differ only near it): the first window's plan is
    compared once and the others' results say so (``same_plan_as``).

    Parameters
    ----------
    model : GaitModel
    preset : gaitdata.scenarios.Preset
        A moving preset (`Preset.moving`).
    band_windows : sequence of str
        The plans' band windows (`BAND_WINDOWS`), one result each, in this order.
    rate_hz : float
        Plan and controller rate, Hz (the track's controllers tick at 1 kHz; at a coarser rate the
        figures inside the band move by up to a few tenths of a degree: CPFA causal 0.71 deg at 1 kHz,
        0.25 at 200 Hz).
    speed_filter_hz : float or None
        The controller's speed tracker, Hz (default its own, 5 Hz; None: unfiltered).
    table : LookupTable, optional
        The controller's table for the preset's request (`build_table`), if already built.
    plans : dict, optional
        Plans of the preset already made at ``rate_hz``, by band window (e.g. the page's own), used
        instead of planning them again.

    Returns
    -------
    list of OfflineOnline

    Raises
    ------
    InputValueError
        A standing preset, an unknown band window, a rate that is not positive, or a given plan at another rate.
    """
    windows = _band_windows(band_windows)
    rate = check_positive(rate_hz, "rate", "Hz")
    if not preset.moving:
        raise InputValueError(f"preset {preset.name} stands: there is no gait to compare offline and online")
    plans = dict(plans or {})
    for window, given in plans.items():
        if float(given.plan["rate_hz"]) != rate:
            raise InputValueError(f"the given {window} plan is at {given.plan['rate_hz']:g} Hz, not {rate:g} Hz")
    profile, phases = preset.profile()
    request = preset.plan_request(model=model)
    table = build_table(model, request=request) if table is None else table
    out: list[OfflineOnline] = []
    for window in windows:
        if out and _below_band(table, plans[out[0].band_window]):
            out.append(replace(out[0], band_window=window, same_plan_as=out[0].band_window))
            continue
        if window not in plans:
            plans[window] = plan_trajectory(model, profile, rate, duration_s=phases["duration_s"],
                                            request=request.replace(band_window=window))
        controller = GaitController(table=table, speed_filter_hz=speed_filter_hz)
        out.append(offline_online(plans[window], controller, steady_s=phases["steady_s"], band_window=window))
    return out


def _band_windows(band_windows) -> tuple:
    windows = tuple(band_windows)
    unknown = [w for w in windows if w not in BAND_WINDOWS]
    if unknown or not windows:
        raise InputValueError(f"band window {unknown[0] if unknown else windows!r} is not one of "
                              f"{', '.join(BAND_WINDOWS)}")
    return windows


def _below_band(table, planned) -> bool:
    """Whether every speed of the plan stays `BAND_APPROACH_MPS` below the table's walk -> run band (False: no band).

    There the causal band window plans the centred one's samples bit for bit (docs/driving.md).
    """
    band = table.plan.transition_mps
    return band is not None and float(np.max(planned.speed_mps)) < float(band[0]) - BAND_APPROACH_MPS
