"""Verdicts on a recorded run: each requirement of the scenario, pass or fail, with the number measured.

Requirements (`check_recorded_run`), each a row with the number measured, its limit and a verdict:

1. ``log_complete``: no sample missing (NaN) in a channel used, no gap in time longer than
   `DROPOUT_FACTOR` x the median sample interval;
2. ``speed_reached``: the distance the carrier travels from its first move to the first sample
   within the tolerance of the speed is at most the scenario's distance to reach it (plus one
   sample's travel);
3. ``speed_held``: from where the carrier has covered that distance until as far before its stop
   (the last sample at the speed, at the latest), the largest error of the speed is
   within the tolerance (the preset's, else `DEFAULT_TOLERANCE_KMH`: FMVSS No. 127's "within 0.4
   km/h"; Euro NCAP's 0.2 where the preset says so);
4. ``legs_start``: the legs leave the standing pose (a leg joint more than `STILL_DEG` from 0 deg)
   no earlier than the carrier moves and within `LEGS_START_WITHIN_S` after;
5. ``legs_stop``: after the carrier stops, the legs are still within `LEGS_STOP_WITHIN_S` (DESIGN:
   "when the carrier stops, the legs stand within a tenth of a second") and stay so;
6. ``arms_still`` (where the scenario keeps the arms still): every shoulder within `STILL_DEG`;
7. ``legs_still`` (a stationary scenario): every leg joint within `STILL_DEG` throughout;
8. ``angles_<joint>``: the measured angle against what gaitdata commands for the measured speed
   (`GaitController` replayed over the log's speed with the scenario's options: the controller is
   the plan a mannequin follows on the track), RMSE and largest error; passes when the largest error
   is at most `ANGLE_MAX_ERROR_DEG`.

The carrier moves while its speed is above the controller's standstill threshold
(`gaitdata.controller.loop.STANDSTILL_MPS`). The other thresholds are gaitdata's choices, defined
here once: `STILL_DEG` (0.5 deg: a joint within it of the standing pose is still, an encoder's
resolution with margin), `LEGS_START_WITHIN_S` (0.5 s: the controller's own legs leave that band
0.17 s after a CPNA start without its speed filter and 0.32 s with it), `ANGLE_MAX_ERROR_DEG`
(2 deg), `DROPOUT_FACTOR` (3).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..controller import GaitController
from ..controller.loop import SPEED_FILTER_HZ, STANDSTILL_MPS
from ..parameters import KMH_PER_MPS
from ..scaling import trapezoid
from ..trajectory.output import JOINTS
from .logs import RunLog

__all__ = ["STILL_DEG", "LEGS_START_WITHIN_S", "LEGS_STOP_WITHIN_S", "ANGLE_MAX_ERROR_DEG", "DROPOUT_FACTOR",
           "DEFAULT_TOLERANCE_KMH", "THRESHOLDS", "Requirement", "RunVerdict", "check_recorded_run"]

STILL_DEG = 0.5
LEGS_START_WITHIN_S = 0.5
LEGS_STOP_WITHIN_S = 0.1
ANGLE_MAX_ERROR_DEG = 2.0
DROPOUT_FACTOR = 3.0
DEFAULT_TOLERANCE_KMH = 0.4
#: Every threshold, for the verdict's record.
THRESHOLDS = {"carrier_moving_mps": STANDSTILL_MPS, "still_deg": STILL_DEG, "legs_start_within_s": LEGS_START_WITHIN_S,
              "legs_stop_within_s": LEGS_STOP_WITHIN_S, "angle_max_error_deg": ANGLE_MAX_ERROR_DEG,
              "dropout_factor": DROPOUT_FACTOR, "default_tolerance_kmh": DEFAULT_TOLERANCE_KMH}
_LEGS = ("hip_left", "hip_right", "knee_left", "knee_right")
_ARMS = ("shoulder_left", "shoulder_right")


@dataclass
class Requirement:
    """One requirement's verdict: what, the number measured, its limit, its unit, pass or fail."""

    id: str
    requirement: str
    measured: float | None
    limit: float | None
    unit: str
    passed: bool
    note: str = ""


@dataclass
class RunVerdict:
    """The verdicts on one recorded run, and what the plan (the controller's replay) commanded."""

    scenario: str
    requirements: list
    reference: dict = field(repr=False)
    time_s: np.ndarray = field(repr=False, default=None)
    speed_mps: np.ndarray = field(repr=False, default=None)
    measured: dict = field(repr=False, default_factory=dict)
    notes: list = field(default_factory=list)

    @property
    def passed(self) -> bool:
        """Whether every requirement passes."""
        return all(r.passed for r in self.requirements)

    def to_json(self) -> dict:
        """The verdicts, JSON-ready (non-finite numbers as None)."""
        def plain(value):
            return None if isinstance(value, float) and not math.isfinite(value) else value
        return {"scenario": self.scenario, "passed": self.passed, "thresholds": dict(THRESHOLDS),
                "requirements": [{k: plain(v) for k, v in vars(r).items()} for r in self.requirements],
                "notes": list(self.notes)}


def _moving(speed: np.ndarray) -> np.ndarray:
    return np.nan_to_num(speed, nan=0.0) > STANDSTILL_MPS


def _dropouts(log: RunLog) -> Requirement:
    dt = np.diff(log.time_s)
    median = float(np.median(dt))
    longest = float(dt.max())
    missing = int(np.isnan(log.speed_mps).sum() + sum(np.isnan(a).sum() for a in log.angles_deg.values()))
    gaps = int((dt > DROPOUT_FACTOR * median).sum())
    ok = gaps == 0 and missing == 0
    words = (f"no dropout: no missing sample, no gap over {DROPOUT_FACTOR:g} x the sample interval "
             f"({median * 1000:.3g} ms)")
    return Requirement("log_complete", words, longest, DROPOUT_FACTOR * median, "s", ok,
                       f"{gaps} gap(s), {missing} missing sample(s); longest interval {longest:.4g} s")


def _speed_checks(log: RunLog, preset, tolerance_kmh: float) -> list:
    time, speed = log.time_s, np.nan_to_num(log.speed_mps, nan=0.0)
    target, tol = preset.speed_mps, tolerance_kmh / KMH_PER_MPS
    moving = np.flatnonzero(_moving(speed))
    at_speed = np.flatnonzero(np.abs(speed - target) <= tol)
    limit = preset.acceleration_distance_m
    if moving.size == 0 or at_speed.size == 0:
        worst = float(np.abs(speed - target).min() * KMH_PER_MPS)
        return [Requirement("speed_reached", f"reaches {preset.speed_kmh:g} km/h within {limit:g} m", None, limit, "m",
                            False, f"never within {tolerance_kmh:g} km/h of the speed (closest {worst:.3g} km/h off)"),
                Requirement("speed_held", f"holds the speed within +-{tolerance_kmh:g} km/h", None, tolerance_kmh,
                            "km/h", False, "the speed is never reached")]
    first, reached, last = max(int(moving[0]) - 1, 0), int(at_speed[0]), int(at_speed[-1])
    travelled = float(trapezoid(speed[first:reached + 1], time[first:reached + 1]))
    slack = target * float(np.median(np.diff(time)))
    along = np.concatenate([[0.0], np.cumsum(0.5 * (speed[first + 1:] + speed[first:-1]) * np.diff(time[first:]))])
    begin = max(reached, first + int(np.searchsorted(along, limit)))
    # the stop is excluded as the start is: the last stretch of the same distance before the carrier stands
    stop = int(moving[-1])
    last = min(last, first + int(np.searchsorted(along, along[stop - first] - limit, side="right")) - 1)
    error = float(np.abs(speed[begin:last + 1] - target).max() * KMH_PER_MPS) if last >= begin else math.nan
    return [Requirement("speed_reached", f"reaches {preset.speed_kmh:g} km/h (+-{tolerance_kmh:g}) within {limit:g} m",
                        travelled, limit + slack, "m", travelled <= limit + slack,
                        f"reached at t = {time[reached]:.3f} s"),
            Requirement("speed_held", f"holds {preset.speed_kmh:g} km/h within +-{tolerance_kmh:g} km/h once "
                        f"the distance to reach it is covered (t = {time[min(begin, last)]:.2f} to {time[last]:.2f} s)",
                        error, tolerance_kmh, "km/h", bool(error <= tolerance_kmh + 1e-9))]


def _legs_start_stop(log: RunLog) -> list:
    legs = [log.angles_deg[j] for j in _LEGS if j in log.angles_deg]
    if not legs:
        return [Requirement("legs_start", "legs start with the carrier", None, LEGS_START_WITHIN_S, "s", False,
                            "no leg angle in the log")]
    time = log.time_s
    away = np.nan_to_num(np.max(np.abs(np.vstack(legs)), axis=0), nan=0.0) > STILL_DEG
    moving = np.flatnonzero(_moving(log.speed_mps))
    out = []
    if moving.size:
        start = float(time[moving[0]])
        legs_at = float(time[np.argmax(away)]) if away.any() else math.inf
        lag = legs_at - start
        out.append(Requirement("legs_start", "legs start with the carrier (not before it, within "
                               f"{LEGS_START_WITHIN_S:g} s)", lag, LEGS_START_WITHIN_S, "s",
                               0 <= lag <= LEGS_START_WITHIN_S, f"carrier moves at t = {start:.3f} s"))
        stop = float(time[moving[-1]])
        after = np.flatnonzero(away & (time > stop))
        still_at = float(time[after[-1]]) - stop if after.size else 0.0
        ended = bool(after.size) and after[-1] == time.size - 1
        out.append(Requirement("legs_stop", f"legs stop when the carrier stops (still within {LEGS_STOP_WITHIN_S:g} s)",
                               math.inf if ended else still_at, LEGS_STOP_WITHIN_S, "s",
                               (not ended) and still_at <= LEGS_STOP_WITHIN_S, f"carrier stops at t = {stop:.3f} s"
                               + ("; the legs still move at the end of the log" if ended else "")))
    return out


def _still(log: RunLog, joints, rid: str, words: str) -> Requirement:
    present = [log.angles_deg[j] for j in joints if j in log.angles_deg]
    if not present:
        return Requirement(rid, words, None, STILL_DEG, "deg", False, "not in the log")
    worst = float(np.nanmax(np.abs(np.vstack(present))))
    return Requirement(rid, words, worst, STILL_DEG, "deg", worst <= STILL_DEG)


def _reference(model, log: RunLog, preset, speed_filter_hz) -> dict:
    """What the controller commands over the log's measured speed (the plan a mannequin follows)."""
    options = preset.plan_options()
    controller = GaitController(model, population=options["population"], height_cm=options["height_cm"],
                                shoulder_factor=options["shoulder_factor"], shoulder=options["shoulder"],
                                speed_filter_hz=speed_filter_hz)
    speed = np.nan_to_num(log.speed_mps, nan=0.0)
    dts = np.diff(log.time_s, prepend=log.time_s[0])
    rows = [controller.update(float(dt), speed_mps=float(v)) for dt, v in zip(dts, speed)]
    return {j: np.array([getattr(r, f"{j}_deg") for r in rows]) for j in JOINTS}


def check_recorded_run(log: RunLog, preset, *, model, tolerance_kmh: float | None = None,
                       speed_filter_hz=SPEED_FILTER_HZ) -> RunVerdict:
    """Every requirement of the scenario on a recorded run (see the module docstring).

    Parameters
    ----------
    log : RunLog
    preset : Preset
        The scenario (a preset, or an OpenSCENARIO run through `xosc_preset`).
    model : GaitModel
    tolerance_kmh : float, optional
        The speed tolerance, km/h (default: the preset's, else `DEFAULT_TOLERANCE_KMH`).
    speed_filter_hz : float or None
        The controller's speed filter for the replayed plan (as the mannequin's controller ran).
    """
    own = preset.speed_tolerance_mps * KMH_PER_MPS
    tolerance = tolerance_kmh if tolerance_kmh is not None else (own if own > 0 else DEFAULT_TOLERANCE_KMH)
    requirements = [_dropouts(log)]
    notes = list(log.notes)
    if preset.moving:
        requirements += _speed_checks(log, preset, tolerance)
        requirements += _legs_start_stop(log)
    else:
        requirements.append(_still(log, _LEGS, "legs_still", "legs still (the target is stationary)"))
    if preset.shoulder_factor == 0:
        requirements.append(_still(log, _ARMS, "arms_still", "arms still (the protocol keeps them still)"))
    reference = _reference(model, log, preset, speed_filter_hz)
    for joint, measured in log.angles_deg.items():
        error = measured - reference[joint]
        finite = np.isfinite(error)
        rmse = float(np.sqrt(np.mean(error[finite] ** 2))) if finite.any() else math.nan
        worst = float(np.abs(error[finite]).max()) if finite.any() else math.nan
        requirements.append(Requirement(f"angles_{joint}", f"{joint} follows the plan (largest error)", worst,
                                        ANGLE_MAX_ERROR_DEG, "deg", bool(worst <= ANGLE_MAX_ERROR_DEG),
                                        f"RMSE {rmse:.3g} deg"))
    if own == 0 and tolerance_kmh is None:
        notes.append(f"the scenario states no speed tolerance: +-{DEFAULT_TOLERANCE_KMH:g} km/h (FMVSS No. 127's)")
    return RunVerdict(preset.name, requirements, reference, log.time_s, log.speed_mps, dict(log.angles_deg), notes)
