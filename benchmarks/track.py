"""Track benchmark: how `GaitController` starts, stops and stands with the carrier (issue 15 item 9).

Run: ``.venv/bin/python benchmarks/track.py [--quick] [--figure docs/controller_offline_online.png] [--rows ...]``
from the repository root. One table, a row per figure, each with its target and met / MISSED
(and why), for the adult (1.80 m) and the child (1.154 m) at 5 and 8 km/h, 1 kHz ticks:

- start lead: carrier's distance minus the legs' (stride length at the shape speed integrated
  over phase), largest over the start (0 -> 5 km/h within 1 m, 0 -> 8 km/h within 1.5 m);
- steady distance error, % of a stride;
- stop: braking at 1-8 m/s^2 at 16 phases, the latest time after the carrier stops until every
  joint is within 0.5 deg of standing and slower than 5 deg/s; the motion left once standing;
- standstill: 60 s of white speed noise (sigma 0.1 m/s) and of encoder jitter (+-2 counts at
  1 mm): the largest setpoint, the share of ticks `standing`; the start of a 0.5 m/s^2 ramp;
- resume: `stop` with the carrier going on, `resume` once standing or 0.15 s into the stop (8
  phases): the largest joint velocity (per joint pair, from the setpoints' steps) over a start's from
  standing (within 1 m / 1.5 m, 8 phases, and a stride of steady gait), and the legs' distance left behind;
- emergency stop: hold (emergency acceleration 5,000 deg/s^2) and stand (0.3 s) times;
- limiter: envelope excursion (300 deg/s, 4,000 deg/s^2 at 5 km/h; the run's own peaks at
  8 km/h), catch-up time against ruckig's (if installed);
- offline / online: largest difference through each preset's start and stop and in its
  steady gait, each band window, the preset's own gait (`preset_offline_online`, as the report's
  presets page); for CPFA (gait ``auto``) also with the planner's look-ahead window (its run weight over time) and
  the controller's tracker each switched off, which separates the two causes at 8 km/h, and the
  planner's ``band_window="causal"`` (the controller's read speed and stride rule offline) against
  the controller with the 5 Hz tracker and unfiltered;
- the walk -> run band (`benchmarks/track_band.py`): braking at 4 m/s^2 from 8 km/h and the start to
  8 km/h, default adult, 1.80 m adult, 1.154 m child: shoulder and knee peak velocity and acceleration,
  read at the tracked speed (before) -> with the band's slew (after), the planner's beside them;
- update time, us per tick (plain and with motor limits);
- the C controller (`benchmarks/track_c.py`): the compact table's error against the planner and
  its flash (``size`` of a ``gcc -Os`` object), the whole controller's flash, the state, the C
  update time at ``-O2`` (float and double builds).

Rows are functions returning `Row`s (`ROWS`). Timings are wall time on a shared machine: compare within a run.
"""

from __future__ import annotations

import argparse
import math
import os
import platform
import sys
import time
import warnings
from dataclasses import dataclass
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from gaitdata import GaitModel, trajectory  # noqa: E402
from gaitdata.controller import GaitController, build_table  # noqa: E402
from gaitdata.controller.limits import follow  # noqa: E402
from gaitdata.controller.offline import offline_online, preset_offline_online  # noqa: E402
from gaitdata.scenarios import presets  # noqa: E402
from gaitdata.trajectory.scurves import motion_profile  # noqa: E402

DT = 0.001
BODIES = {"adult": ("adult", 180.0), "child": ("child", 115.4)}
SPEEDS_KMH = (5, 8)
START_M = {5: 1.0, 8: 1.5}


@dataclass
class Row:
    """One figure: what, for whom, the value, its target, whether met, and why not."""

    name: str
    case: str
    value: str
    target: str
    met: bool
    why: str = ""


class Context:
    """Tables built once (per body) and the options of the run."""

    def __init__(self, quick: bool):
        self.model = GaitModel.load()
        self.quick = quick
        self.tables = {name: build_table(self.model, population=p, height_cm=h) for name, (p, h) in BODIES.items()}


def _feed(controller, speeds=None, distances=None):
    if speeds is not None:
        return [controller.update(DT, speed_mps=float(v)) for v in speeds]
    return [controller.update(DT, distance_m=float(d)) for d in distances]


def _angles(ticks) -> np.ndarray:
    return np.array([t[3:9] for t in ticks])


def _legs_distance(reader, ticks) -> np.ndarray:
    phase = np.array([t.phase for t in ticks])
    length = np.array([reader.stride_length_m(t.speed_mps) for t in ticks])
    return np.cumsum(np.diff(phase, prepend=phase[0]) * 0.5 * (length + np.concatenate([[length[0]], length[:-1]])))


# -- rows ---------------------------------------------------------------------------------------
def distance_rows(ctx: Context) -> list[Row]:
    rows = []
    for body, table in ctx.tables.items():
        reader = table.reader()
        for kmh in SPEEDS_KMH:
            speed = kmh / 3.6
            profile, phases = motion_profile(speed, duration_s=8.0, start_distance_m=START_M[kmh], stand_before_s=0.5)
            times = np.arange(1, 8001) * DT
            ticks = _feed(GaitController(table=table), speeds=profile.speed_at(times))
            gap = profile.distance_at(times) - _legs_distance(reader, ticks)
            start = times <= phases["steady_s"][0] + 1.0
            steady = times > phases["steady_s"][0] + 2.0
            lead = np.abs(gap[start]).max()
            share = 100 * np.abs(gap[steady]).max() / reader.stride_length_m(speed)
            case = f"{body} {kmh} km/h"
            rows.append(Row("start lead (carrier - legs), m", case, f"{lead:.4f}", "<= 0.05", lead <= 0.05))
            rows.append(Row("steady distance error, % of a stride", case, f"{share:.3f}", "<= 1", share <= 1.0))
    return rows


def stop_rows(ctx: Context) -> list[Row]:
    rows = []
    phases = np.arange(8 if ctx.quick else 16) / (8 if ctx.quick else 16)
    for body, table in ctx.tables.items():
        for kmh in SPEEDS_KMH:
            speed = kmh / 3.6
            latest = residual = 0.0
            for decel in (1.0, 2.0, 4.0, 6.0, 8.0):
                braking = np.maximum(0.0, speed - decel * DT * np.arange(1, int(speed / decel / DT) + 700))
                stopped = int(np.argmax(braking == 0.0))
                for phase in phases:
                    controller = GaitController(table=table, start_phase=float(phase))
                    controller.reset(speed_mps=speed)
                    ticks = _feed(controller, speeds=braking)
                    angles = _angles(ticks)
                    velocity = np.abs(np.diff(angles, axis=0, prepend=angles[:1])) / DT
                    bad = np.flatnonzero((np.abs(angles) > 0.5).any(axis=1) | (velocity >= 5.0).any(axis=1))
                    latest = max(latest, ((bad[-1] + 1 - stopped) * DT) if bad.size else 0.0)
                    first = next(k for k, t in enumerate(ticks) if t.standing)
                    residual = max(residual, float(np.abs(angles[first:]).max()))
            case = f"{body} {kmh} km/h"
            rows.append(Row("stop: time to within 0.5 deg and < 5 deg/s after the carrier, s", case, f"{latest:.3f}",
                            "<= 0.1", latest <= 0.1))
            rows.append(Row("stop: motion once standing, deg", case, f"{residual:.3g}", "0", residual == 0.0))
    return rows


def _pair_peaks(ticks) -> np.ndarray:
    """Largest |step| / dt of the hip, knee and shoulder pairs, deg/s."""
    return (np.abs(np.diff(_angles(ticks), axis=0)).max(axis=0) / DT).reshape(3, 2).max(axis=1)


def _resume_peaks(table, speed: float, phase: float, during_s: float | None) -> tuple[np.ndarray, float]:
    """The pairs' peaks after `resume` (once standing, or ``during_s`` into the stop) and the gap it added, m."""
    controller = GaitController(table=table, start_phase=phase)
    controller.reset(speed_mps=speed)
    _feed(controller, speeds=[speed] * 50)
    controller.stop(stop_time_s=0.3 if during_s is None else None)
    ticks = _feed(controller, speeds=[speed] * (1 if during_s is None else int(round(during_s / DT))))
    while during_s is None and not controller.standing:
        ticks += _feed(controller, speeds=[speed])
    gap = controller.carrier_distance_m - controller.legs_distance_m
    controller.resume()
    ticks = ticks[-1:] + _feed(controller, speeds=[speed] * (int(speed / DT) + 1200))
    return _pair_peaks(ticks), controller.carrier_distance_m - controller.legs_distance_m - gap


def resume_rows(ctx: Context) -> list[Row]:
    rows = []
    phases = np.arange(4 if ctx.quick else 8) / (4 if ctx.quick else 8)
    for body, table in ctx.tables.items():
        for kmh in SPEEDS_KMH:
            speed = kmh / 3.6
            stride_s = 1.0 / GaitController(table=table).stride_frequency_hz(speed)
            profile, edges = motion_profile(speed, duration_s=8.0, start_distance_m=START_M[kmh], stand_before_s=0.05)
            times = np.arange(1, int((edges["steady_s"][0] + stride_s + 0.05) / DT)) * DT
            start = np.max([_pair_peaks(_feed(GaitController(table=table, start_phase=float(p)),
                                              speeds=profile.speed_at(times))) for p in phases], axis=0)
            case = f"{body} {kmh} km/h"
            for what, during in (("once standing", None), ("0.15 s into the stop", 0.15)):
                runs = [_resume_peaks(table, speed, float(p), during) for p in phases]
                ratio = float(np.max([peaks / start for peaks, _ in runs]))
                peak = float(np.max([peaks.max() for peaks, _ in runs]))
                rows.append(Row(f"resume {what}: peak joint velocity / a start's (peak, deg/s)", case,
                                f"{ratio:.2f} ({peak:,.0f})", "<= 1.01", ratio <= 1.01))
                rows.append(Row(f"resume {what}: legs' distance left behind, m", case,
                                f"{max(gap for _, gap in runs):.3f}", "", True))
    return rows


def standstill_rows(ctx: Context) -> list[Row]:
    table = ctx.tables["adult"]
    rng = np.random.default_rng(1)
    seconds = 20 if ctx.quick else 60
    rows = []
    for name, kwargs in (("white speed noise sigma 0.1 m/s", {"speeds": rng.normal(0.0, 0.1, seconds * 1000)}),
                         ("encoder jitter +-2 counts of 1 mm",
                          {"distances": 3.0 + rng.integers(-2, 3, seconds * 1000) * 1e-3})):
        ticks = _feed(GaitController(table=table), **kwargs)
        largest = float(np.abs(_angles(ticks)).max())
        share = 100 * np.mean([t.standing for t in ticks])
        rows.append(Row(f"standstill {seconds} s, {name}: largest setpoint, deg / % standing", "adult",
                        f"{largest:.3g} / {share:.1f}", "0 / 100", largest == 0.0 and share == 100.0))
    held = np.repeat(rng.normal(0.0, 0.1, seconds * 10), 100)
    for label, thresholds in (("default thresholds", None),
                              ("preset gnss-10hz (h 0.25 m, delta 0.04 m/s)", "gnss-10hz")):
        ticks = _feed(GaitController(table=table, standstill=thresholds), speeds=held)
        share = 100 * np.mean([t.standing for t in ticks])
        rows.append(Row(f"standstill {seconds} s, 10 Hz held speed sigma 0.1 m/s, {label}: % standing", "adult",
                        f"{share:.1f}", "100", share == 100.0,
                        "" if share == 100 else "held noise: 100x the white noise in distance; standstill='gnss-10hz'"))
    times = np.arange(1, 3001) * DT
    ramp = 0.5 * np.maximum(0.0, times - 1.0)
    for name, kwargs in (("clean", {"speeds": ramp}), ("white sigma 0.1", {"speeds": ramp + rng.normal(0, 0.1, 3000)}),
                         ("encoder +-2", {"distances": np.floor((0.25 * np.maximum(0, times - 1) ** 2
                                                                + rng.integers(-2, 3, 3000) * 1e-3) * 1000) / 1000})):
        ticks = _feed(GaitController(table=table), **kwargs)
        late = times[next(k for k, t in enumerate(ticks) if t.speed_mps > 0.0)] - 1.0
        distance = 0.25 * late ** 2
        met = late <= 0.1 or distance <= 0.02
        strict = late <= 0.1
        rows.append(Row(f"start of a 0.5 m/s^2 ramp ({name}): s / m", "adult", f"{late:.3f} / {distance:.4f}",
                        "0.1 s or 2 cm", met, "" if strict else "strict 0.1 s missed: the noise needs ~0.19 s"))
    return rows


def emergency_rows(ctx: Context) -> list[Row]:
    rows = []
    for body, table in ctx.tables.items():
        for kmh in SPEEDS_KMH:
            done = {}
            for label, mode, accel in (("hold, 5,000 deg/s^2", "hold", 5000.0), ("stand, no limits", "stand", None),
                                       ("stand, 5,000 deg/s^2", "stand", 5000.0)):
                took, said = [], []
                for phase in np.arange(8) / 8:
                    controller = GaitController(table=table, emergency_accel_dps2=accel)
                    controller.reset(speed_mps=kmh / 3.6, phase=float(phase))
                    _feed(controller, speeds=np.full(200, kmh / 3.6))
                    said.append(controller.emergency_stop(mode))
                    angles = _angles([controller.update(DT) for _ in range(1000)])
                    moving = np.flatnonzero((np.diff(angles, axis=0) != 0).any(axis=1))
                    took.append((moving[-1] + 2) * DT if moving.size else DT)
                done[label] = (max(took), max(said))
            case = f"{body} {kmh} km/h"
            took, said = done["hold, 5,000 deg/s^2"]
            rows.append(Row("emergency hold, 5,000 deg/s^2: time to still / predicted, s", case,
                            f"{took:.3f} / {said:.3f}", "= predicted (|v| / A)", took <= said + 2 * DT))
            for label in ("stand, no limits", "stand, 5,000 deg/s^2"):
                took, said = done[label]
                met = took <= max(0.3, said + 2 * DT) and (said > 0.3 or took <= 0.3)
                rows.append(Row(f"emergency {label} (0.3 s): time to standing / predicted, s", case,
                                f"{took:.3f} / {said:.3f}", "<= 0.3, or as predicted", met,
                                "" if took <= 0.3 else "the limit does not allow 0.3 s; the prediction says so"))
    return rows


def limiter_rows(ctx: Context) -> list[Row]:
    rows = []
    table = ctx.tables["adult"]
    reader = table.reader()
    for kmh in SPEEDS_KMH:
        speed = kmh / 3.6
        speeds = np.minimum(speed, np.maximum(0.0, (np.arange(1, 8001) * DT - 0.5) * 1.5))
        plain = _angles(_feed(GaitController(table=table), speeds=speeds))
        own = (np.abs(np.diff(plain, axis=0)).max(axis=0) / DT, np.abs(np.diff(plain, 2, axis=0)).max(axis=0) / DT ** 2)
        cases = [("300 deg/s, 4,000 deg/s^2", 300.0, 4000.0),
                 ("the run's own peaks", dict(zip(("hip", "knee", "shoulder"), own[0][::2])),
                  dict(zip(("hip", "knee", "shoulder"), own[1][::2])))]
        for label, velocity, accel in cases:
            controller = GaitController(table=table, max_velocity_dps=velocity, max_accel_dps2=accel)
            worst = 0.0
            for tick in _feed(controller, speeds=speeds):
                low, high = reader.envelope_deg(tick.speed_mps)
                worst = max(worst, max(max(lo - y, y - hi) for y, lo, hi in zip(tick[3:9], low, high)))
            feasible = kmh == 5 or label != cases[0][0]
            rows.append(Row(f"limiter {label}: excursion beyond the envelope, deg", f"adult {kmh} km/h",
                            f"{worst:.3f}", "<= 0.5" if feasible else "(infeasible limits)",
                            worst <= 0.5 or not feasible, "" if feasible else "the running gait needs more than these"))
    rows += _ruckig_rows()
    return rows


def _catch_up_s(step, y: float, u: float, r0: float, w: float) -> float:
    """Seconds until a follower ``step(y, u, r, w) -> (y, u)`` is on a target moving at ``w`` deg/s from ``r0``."""
    for k in range(1, 20000):
        r = r0 + w * k * DT
        y, u = step(y, u, r, w)
        if abs(y - r) < 1e-3 and abs(u - w) < 0.1:
            return k * DT
    return math.inf


def _ruckig_ratio(ruckig, case: tuple) -> float:
    """Our follower's catch-up time over ruckig's (online, replanned each tick, jerk unlimited) for one case."""
    y0, u0, r0, w, v_max, a_max = case
    otg, given, out = ruckig.Ruckig(1, DT), ruckig.InputParameter(1), ruckig.OutputParameter(1)
    given.current_position, given.current_velocity, given.current_acceleration = [y0], [u0], [0.0]
    given.max_velocity, given.max_acceleration, given.max_jerk = [v_max], [a_max], [math.inf]

    def theirs(y, u, r, w_now):
        given.target_position, given.target_velocity, given.target_acceleration = [r], [w_now], [0.0]
        otg.update(given, out)
        out.pass_to_input(given)
        return out.new_position[0], out.new_velocity[0]

    def ours(y, u, r, w_now):
        y, u, _ = follow(y, u, r, w_now, v_max, a_max, DT, -1e9, 1e9)
        return y, u

    return _catch_up_s(ours, y0, u0, r0, w) / _catch_up_s(theirs, y0, u0, r0, w)


def _ruckig_rows() -> list[Row]:
    try:
        import ruckig
    except ImportError:
        return [Row("limiter catch-up vs ruckig", "-", "ruckig not installed", "<= 1.1x", False, "pip install ruckig")]
    cases = [(0.0, 0.0, 30.0, 0.0, 300.0, 4000.0), (0.0, 0.0, 5.0, 0.0, 300.0, 4000.0),
             (0.0, 0.0, 30.0, 100.0, 300.0, 4000.0), (0.0, -100.0, 20.0, 50.0, 400.0, 8000.0),
             (10.0, 0.0, 0.0, -150.0, 300.0, 4000.0)]
    ratios = [_ruckig_ratio(ruckig, case) for case in cases]
    text = ", ".join(f"{r:.2f}" for r in ratios)
    return [Row("limiter catch-up time / ruckig's (2 steps, 3 moving targets)", "one joint", text, "<= 1.1",
                max(ratios) <= 1.1)]


def offline_rows(ctx: Context) -> list[Row]:
    """Each moving preset's file (``gaitdata scenario run``, both band windows) against the controller, at 1 kHz.

    `gaitdata.controller.offline.preset_offline_online`, the function the report's presets page prints (at 200 Hz).
    """
    rows = []
    for preset in presets():
        if not preset.moving:
            continue
        for r in preset_offline_online(ctx.model, preset, rate_hz=1000.0):
            met = r.start_stop_deg <= 1.0 and r.steady_deg <= 0.05
            why = "" if met else ("the planner looks ahead across the walk -> run band (docs/driving.md)"
                                  if r.band_window == "centred" else "the causal plan is not the online motion")
            same = f" (= {r.same_plan_as})" if r.same_plan_as else ""
            rows.append(Row("offline - online: start and stop / steady, deg", f"{preset.name}, {r.band_window}{same}",
                            f"{r.start_stop_deg:.3f} / {r.steady_deg:.3f}", "<= 1 / 0.05", met, why))
    return rows


def offline_cause_rows(ctx: Context) -> list[Row]:
    """CPFA's offline / online difference with the planner's look-ahead window and the tracker each switched off.

    And the planner's ``band_window="causal"`` (the controller's read speed and stride rule offline) against the
    controller with its band slew, with the 5 Hz tracker and unfiltered. With the gait ``auto`` (the band's
    blend), not the preset's own (``run`` at CPFA's Froude number: `offline_rows`).
    """
    from unittest import mock

    preset = next(p for p in presets() if p.name == "euroncap-cpfa")
    profile, phases = preset.profile()
    options = preset.plan_options()
    table = build_table(ctx.model, **options)
    rows = []
    both = ((5.0, True), (5.0, False), (None, True), (None, False))
    for window, band_window, controllers in (("window", "centred", both), ("w(v)", "centred", both),
                                             ("causal", "causal", ((5.0, True), (None, True)))):
        with mock.patch.object(trajectory.RunWeightSchedule, "run_weight_at",
                               trajectory.RunWeightSchedule.run_weight_at if window != "w(v)" else lambda *args: None):
            start = time.process_time()
            planned = trajectory.plan_trajectory(ctx.model, profile, 1000.0, duration_s=phases["duration_s"],
                                                 band_window=band_window, **options)
            plan_cpu_s = time.process_time() - start
        for filter_hz, slew in controllers:
            controller = GaitController(table=table, speed_filter_hz=filter_hz, band_slew=slew)
            r = offline_online(planned, controller, steady_s=phases["steady_s"], band_window=band_window)
            ends, middle = r.start_stop_deg, r.steady_deg
            case = (f"{window}, {'5 Hz' if filter_hz else 'unfiltered'}"
                    f"{', band slew' if slew else ''}")
            met = ends <= 1.0 and middle <= 0.05
            why = "" if met else "look-ahead window" if window == "window" else "the tracker's transient in the band"
            if window == "causal":
                met = ends <= (0.1 if filter_hz is None else 1.0)
                why = "" if met else "the causal plan is not the online motion"
            case += f", plan {plan_cpu_s:.3f} CPU-s"
            rows.append(Row("offline - online, CPFA, planner run weight / controller: start and stop / steady, deg "
                            "(phase, mcycles)", case, f"{ends:.3f} / {middle:.3f} ({1e3 * r.phase_cycles:.3f})",
                            "<= 1 / 0.05" if window != "causal" else "unfiltered <= 0.1, 5 Hz <= 1", met, why))
    return rows


def timing_rows(ctx: Context) -> list[Row]:
    table = ctx.tables["adult"]
    rng = np.random.default_rng(0)
    measured = (1.4 + rng.normal(0.0, 0.03, 50_000 if ctx.quick else 200_000)).tolist()
    out = []
    for label, options in (("plain", {}), ("motor limits 400 deg/s, 8,000 deg/s^2",
                                           {"max_velocity_dps": 400.0, "max_accel_dps2": 8000.0})):
        controller = GaitController(table=table, **options)
        best = math.inf
        for _ in range(3):
            controller.reset(speed_mps=1.4)
            update = controller.update
            start = time.perf_counter()
            for v in measured:
                update(0.001, speed_mps=v)
            best = min(best, (time.perf_counter() - start) / len(measured))
        out.append(Row(f"update time ({label}), us", "adult 5 km/h", f"{best * 1e6:.2f}", "small (main: 5-8)", True))
    return out


def c_rows(ctx: Context) -> list[Row]:
    """The C controller (`benchmarks/track_c.py`): its table's error and flash, its state, its update time at -O2."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from track_c import ERROR_TARGET_DEG, FLASH_TARGET, STATE_TARGET
    from track_c import c_rows as measure

    rows, seen = [], set()
    for r in measure(ctx.model, ticks=50_000 if ctx.quick else 200_000):
        body = r["mannequin"].split()[0]
        if (body, r["build"]) not in seen:
            seen.add((body, r["build"]))
            case = f"{body} {r['build']}"
            rows += [Row("C table: largest error against the planner, deg", case, f"{r['error_deg']:.4f}",
                         f"<= {ERROR_TARGET_DEG}", r["error_deg"] <= ERROR_TARGET_DEG),
                     Row("C table: flash (size of a gcc -Os object: table and its reads), B", case,
                         f"{r['flash_table_bytes']}", f"<= {FLASH_TARGET}", r["flash_table_bytes"] <= FLASH_TARGET),
                     Row("C controller: flash (whole .c, gcc -Os), B", case, f"{r['flash_controller_bytes']}",
                         "(reported)", True),
                     Row("C controller: state, sizeof(gd_controller), B", case, f"{r['state_bytes']}",
                         f"<= {STATE_TARGET}", r["state_bytes"] <= STATE_TARGET)]
        rows.append(Row("C controller: update time at -O2, us", f"{body} {r['speed_kmh']:.0f} km/h {r['build']}",
                        f"{r['update_ns'] / 1000:.2f}", "(reported)", True))
    return rows


#: The table's rows, in order (append functions returning `Row`s for more).
def band_rows(ctx: Context) -> list[Row]:
    """Through the walk -> run band (`benchmarks/track_band.py`): shoulder and knee peaks, before -> after."""
    sys.path.insert(0, str(Path(__file__).resolve().parent))
    from track_band import band_rows as rows

    return rows(ctx, Row)


ROWS = [distance_rows, stop_rows, resume_rows, standstill_rows, emergency_rows, limiter_rows, offline_rows,
        offline_cause_rows, band_rows, timing_rows, c_rows]


def figure(ctx: Context, path: Path) -> str:
    """The must-differ case: the CPFA start (0 -> 8 km/h within 1.5 m), offline against online, to a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    preset = next(p for p in presets() if p.name == "euroncap-cpfa")
    profile, phases = preset.profile()
    options = preset.plan_options()
    table = build_table(ctx.model, **options)
    planned = trajectory.plan_trajectory(ctx.model, profile, 1000.0, duration_s=phases["duration_s"], **options)
    controller = GaitController(table=table)
    ticks = [controller.update(DT if k else 0.0, speed_mps=float(v)) for k, v in enumerate(planned.speed_mps)]
    online = _angles(ticks)
    offline = planned.to_numpy()[:, 3:]
    t = planned.time_s
    shown = t < phases["steady_s"][0] + 1.5
    phase_gap = planned.phase - np.array([x.phase for x in ticks])
    fig, axes = plt.subplots(3, 1, figsize=(8, 7.5), sharex=True)
    for k, name in ((2, "knee left"), (4, "shoulder left")):
        axes[0].plot(t[shown], offline[shown, k], label=f"{name}, offline")
        axes[0].plot(t[shown], online[shown, k], "--", label=f"{name}, online")
    axes[0].set_ylabel("angle, deg")
    axes[0].legend(fontsize=8, ncol=2)
    axes[1].plot(t[shown], np.abs(online - offline)[shown].max(axis=1), color="k")
    axes[1].set_ylabel("largest |online - offline|, deg")
    axes[2].plot(t[shown], phase_gap[shown] * 1000, color="C3")
    axes[2].set_ylabel("offline - online phase, mcycles")
    axes[2].set_xlabel("time, s (CPFA: 0 -> 8 km/h within 1.5 m)")
    band = table.plan.transition_mps
    crossing = t[(planned.speed_mps > band[0]) & (planned.speed_mps < band[1]) & shown]
    for ax in axes:
        ax.axvspan(crossing[0], crossing[-1], color="0.9", label="inside the walk -> run band")
    axes[1].legend(fontsize=8)
    fig.suptitle("Offline and online at CPFA: the planner spreads the walk -> run crossing over a stride")
    fig.tight_layout()
    fig.savefig(path, dpi=90, metadata={"Software": None})
    plt.close(fig)
    steady = (t > phases["steady_s"][0] + 2.0) & (t < phases["steady_s"][1] - 0.5)
    return (f"figure {path}: CPFA start differs by up to {np.abs(online - offline)[shown].max():.2f} deg; "
            f"steady phase offset {np.abs(phase_gap[steady]).max() * 1000:.2f} mcycles "
            f"({np.abs(online - offline)[steady].max():.2f} deg)")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--quick", action="store_true", help="fewer phases and shorter standstill runs")
    parser.add_argument("--figure", type=Path, help="also write the offline / online figure (PNG) here")
    parser.add_argument("--rows", help="only these row functions, comma-separated (e.g. offline_cause_rows)")
    args = parser.parse_args(argv)
    chosen = ROWS if not args.rows else [f for f in ROWS if f.__name__ in args.rows.split(",")]
    warnings.simplefilter("ignore")
    print("gaitdata track benchmark (GaitController, 1 kHz)")
    print(f"machine: {platform.platform()}; {os.cpu_count()} CPUs; Python {platform.python_version()}; "
          f"numpy {np.__version__}; load average before {os.getloadavg()[0]:.2f}")
    ctx = Context(args.quick)
    missed = 0
    print(f"{'figure':<78} {'case':<32} {'value':>18}  {'target':<26} verdict")
    for function in chosen:
        for row in function(ctx):
            verdict = "met" if row.met else "MISSED"
            missed += not row.met
            why = f" ({row.why})" if row.why else ""
            print(f"{row.name:<78} {row.case:<32} {row.value:>18}  {row.target:<26} {verdict}{why}")
    if args.figure:
        print(figure(ctx, args.figure))
    print(f"{missed} missed; load average after {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
