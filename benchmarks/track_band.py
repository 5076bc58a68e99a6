"""Track rows for the walk -> run band (`gaitdata.controller.band`): peaks through it, before -> after, the planner's.

Run through ``benchmarks/track.py`` (its rows "band: ..."), or alone:
``.venv/bin/python benchmarks/track_band.py [--quick]`` from the repository root.

Histories, 1 kHz, start phases 0, 0.25, 0.5, 0.75 (``--quick``: 0, 0.5): braking at 4 m/s^2 from a steady 8 km/h
(0.4 s steady first), and the start 0 -> 8 km/h within 1.5 m (then 0.6 s steady); for the default adult, the 1.80 m
adult and the 1.154 m child (their lookup tables, what `GaitController` reads by default). Per joint pair (shoulder,
knee) the peak velocity (deg/s) and acceleration (deg/s^2) of the feed-forward: read at the tracked speed
(``band_slew=False``, before) -> with the band's slew (after), and beside them the planner's (`plan_trajectory` on
the same speed history, its look-ahead window; velocity and acceleration by ``numpy.gradient`` of its angles) and
the steady gait's at 8 km/h. Target: the slew's peaks within 1.5x (velocity) and 5x (acceleration) of the steady
gait's (tests/runtime/controller/test_band.py holds the same bounds).
"""

from __future__ import annotations

import sys
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from gaitdata import trajectory  # noqa: E402
from gaitdata.controller import GaitController, build_table  # noqa: E402
from gaitdata.trajectory.scurves import motion_profile  # noqa: E402

DT = 0.001
KMH8 = 8 / 3.6
BODIES = {"default adult": {}, "adult 1.80 m": {"population": "adult", "height_cm": 180.0},
          "child 1.154 m": {"population": "child", "height_cm": 115.4}}
PAIRS = {"shoulder": [4, 5], "knee": [2, 3]}
VELOCITY_TARGET, ACCEL_TARGET = 1.5, 5.0


def histories() -> dict:
    """Name -> (speeds at 1 kHz from t = DT, the steady slice, the slice through the band)."""
    braking = np.concatenate([np.full(400, KMH8), np.maximum(0.0, KMH8 - 4.0 * DT * np.arange(1, 700))])
    profile, _ = motion_profile(KMH8, duration_s=3.0, start_distance_m=1.5, stand_before_s=0.1)
    start = np.asarray(profile.speed_at(np.arange(1, 3001) * DT), dtype=float)
    return {"braking at 4 m/s^2 from 8 km/h": (braking, slice(100, 400), slice(400, None)),
            "start 0 -> 8 km/h within 1.5 m": (start, slice(2400, 3000), slice(100, 2400))}


def _controller_motion(table, speeds, phase: float, slew: bool) -> tuple[np.ndarray, np.ndarray]:
    controller = GaitController(table=table, start_phase=phase, band_slew=slew)
    if speeds[0] > 0.0:
        controller.reset(speed_mps=float(speeds[0]))
    ticks = [controller.update(DT, speed_mps=float(v)) for v in speeds]
    return np.array([t.velocity_dps for t in ticks]), np.array([t.accel_dps2 for t in ticks])


def _planner_motion(model, options: dict, speeds, phase: float) -> tuple[np.ndarray, np.ndarray]:
    times = np.arange(0, speeds.size + 1) * DT
    history = (times, np.concatenate([[speeds[0]], speeds]))
    planned = trajectory.plan_trajectory(model, history, 1000.0, duration_s=float(times[-1]), start_phase=phase,
                                         **options)
    angles = planned.to_numpy()[1:, 3:9]
    velocity = np.gradient(angles, DT, axis=0)
    return velocity, np.gradient(velocity, DT, axis=0)


def _peaks(motion, part: slice) -> np.ndarray:
    """(shoulder velocity, knee velocity, shoulder acceleration, knee acceleration) peaks over ``part``."""
    velocity, accel = motion
    return np.array([np.abs(values[part][:, pair]).max() for values in (velocity, accel) for pair in PAIRS.values()])


def band_rows(ctx, row_type) -> list:
    """The rows: per body and history, shoulder / knee peak velocity and acceleration, before -> after (planner)."""
    phases = (0.0, 0.5) if ctx.quick else (0.0, 0.25, 0.5, 0.75)
    rows = []
    for body, options in BODIES.items():
        table = build_table(ctx.model, **options)
        for name, (speeds, steady, band) in histories().items():
            runs = {slew: [_controller_motion(table, speeds, p, slew) for p in phases] for slew in (False, True)}
            planned = [_planner_motion(ctx.model, options, speeds, p) for p in phases]
            before = np.array([_peaks(m, band) for m in runs[False]])
            after = np.array([_peaks(m, band) for m in runs[True]])
            plan = np.array([_peaks(m, band) for m in planned])
            calm = np.array([_peaks(m, steady) for m in runs[True]]).max(axis=0)
            for k, (what, unit) in enumerate((("shoulder velocity", "deg/s"), ("knee velocity", "deg/s"),
                                              ("shoulder acceleration", "deg/s^2"),
                                              ("knee acceleration", "deg/s^2"))):
                bound = (VELOCITY_TARGET if k < 2 else ACCEL_TARGET) * calm[k]
                value = (f"{_span(before[:, k])} -> {_span(after[:, k])} (planner {_span(plan[:, k])}; "
                         f"steady {calm[k]:,.0f})")
                rows.append(row_type(f"band: {name}: peak {what}, {unit}, before -> after", body, value,
                                     f"<= {bound:,.0f}", bool(after[:, k].max() <= bound)))
    return rows


def _span(values) -> str:
    low, high = float(np.min(values)), float(np.max(values))
    return f"{low:,.0f}" if round(low) == round(high) else f"{low:,.0f}-{high:,.0f}"


def main(argv=None) -> int:
    from track import Row  # track.py imports this module only inside its band rows: no circle at load

    from gaitdata import GaitModel

    class Context:
        quick = "--quick" in (sys.argv[1:] if argv is None else argv)
        model = GaitModel.load()

    warnings.simplefilter("ignore")
    for row in band_rows(Context(), Row):
        print(f"{row.name:<72} {row.case:<14} {row.value:>58}  {row.target:<10} {'met' if row.met else 'MISSED'}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
