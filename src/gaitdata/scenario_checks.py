"""The acceptance checks of a planned scenario run, read from its samples.

`check_run` takes a `gaitdata.scenarios.ScenarioRun` (what `gaitdata.scenarios.run_preset`
plans) and answers the protocol's questions from the samples alone, independent of how they were
planned: the speed reached within the distance, held within the tolerance, joints still where the
carrier stands, arms still where the preset keeps them so, and a continuous velocity. A recorded
run (a log of a real carrier) is checked by `gaitdata.runcheck` instead.
"""

from __future__ import annotations

import numpy as np

from .parameters import KMH_PER_MPS
from .scaling import trapezoid
from .trajectory.differences import derivatives
from .trajectory.motors import motor_requirements

__all__ = ["check_run"]


def _check_reach_and_steady(run, speed: np.ndarray, time_s: np.ndarray, out: dict) -> None:
    """``reach_distance_m`` and ``max_speed_error_kmh``, with their limits.

    None where a safe stop came first: the speed never reached, or no steady sample before the stop.
    """
    preset = run.preset
    moving = np.flatnonzero(speed > 0)
    at_speed = np.flatnonzero(np.isclose(speed, preset.speed_mps, rtol=0, atol=1e-9))
    out["reach_distance_m"] = None
    if moving.size and at_speed.size:
        part = slice(max(int(moving[0]) - 1, 0), int(at_speed[0]) + 1)
        out["reach_distance_m"] = float(trapezoid(speed[part], time_s[part]))
    out["reach_limit_m"] = preset.acceleration_distance_m
    begin, end = run.phases["steady_s"]
    if run.stop is not None:
        end = min(end, run.stop.begins_s)
    steady = (time_s >= begin) & (time_s <= end)
    out["max_speed_error_kmh"] = float(np.abs(speed[steady] - preset.speed_mps).max() * KMH_PER_MPS) \
        if steady.any() else None
    out["tolerance_kmh"] = preset.speed_tolerance_mps * KMH_PER_MPS


def check_run(run) -> dict:  # run: gaitdata.scenarios.ScenarioRun (not imported: scenarios imports this)
    """The acceptance checks of a run, from its samples (independent of how they were planned).

    Returns
    -------
    dict
        ``reach_distance_m`` (travelled from the first move to the first sample at the speed, by
        the trapezoid rule on the samples; None if a safe stop came before the speed was reached) and
        ``reach_limit_m``; ``max_speed_error_kmh`` in the steady phase before any safe stop (None if
        there is none) and ``tolerance_kmh``; ``still_when_standing`` (every joint at 0 deg wherever
        the speed is 0); ``arms_still`` (every shoulder sample 0, when the preset keeps them still);
        ``max_velocity_step_dps`` (largest change of a joint's velocity between two samples) beside
        ``velocity_step_bound_dps`` (peak acceleration x sample time x 1.5: what a continuous velocity allows).
    """
    t = run.trajectory
    speed, time_s = t.speed_mps, t.time_s
    preset = run.preset
    out: dict[str, object] = {}
    if preset.moving:
        _check_reach_and_steady(run, speed, time_s, out)
    standing = speed == 0
    angles = np.vstack([t.angles_deg[j] for j in t.angles_deg])
    out["still_when_standing"] = bool((angles[:, standing] == 0).all())
    out["arms_still"] = bool((t["shoulder_left_deg"] == 0).all() and (t["shoulder_right_deg"] == 0).all()) \
        if preset.shoulder_factor == 0 else None
    report = motor_requirements(t)
    dt = float(time_s[1] - time_s[0])
    steps = [float(np.abs(np.diff(derivatives(t[f"{j}_deg"], dt)[0])).max()) for j in t.angles_deg]
    peak_accel = max(report.table["peak_accel_dps2"])
    out["max_velocity_step_dps"] = max(steps)
    out["velocity_step_bound_dps"] = 1.5 * peak_accel * dt
    out["peak_accel_dps2"] = peak_accel
    return out
