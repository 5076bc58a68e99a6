"""Where the safe stop is met: `plan_safe_stop`'s ``ok`` over starts and accelerations at the command.

Run: ``.venv/bin/python benchmarks/safe_stop_grid.py [--sizes adult,child,adult180] [--phases 0,0.25,0.5,0.75]
[--speeds ...] [--accels ...] [--prefer default|shortest|both] [--digest]`` from the repository root.

For each size (``adult``: the model's reference adult; ``child``: the 1.154 m child; ``adult180``: a
1.80 m adult, the Euro NCAP sizes), every start speed (m/s, rows: by default from 0.1 m/s, below the
lowest walking speed ``v_lo``, through ``v_lo`` itself, up to the top of the running domain, the
adult's grid scaled by ``sqrt(leg length / reference)`` for the other sizes) and acceleration
(m/s^2, columns) it plans the default stop (`default_stop_limits`, 50 Hz setpoints) from each phase
and prints one cell: ``ok`` with the longest stop time (s) over the phases (``held`` after it where
a phase took the held stop, `stop_profile`'s ``hold_s``), or ``NO`` with how many phases failed and
why (``swing``: no stop finished the swing at >= 90 % of the amplitude, with the least
`SafeStop.amplitude_kept_pct` over those phases: by how much it misses; ``limits``: the limits were
not met; ``bound+limits``: the search ended at the cubic's ``3 v0 / -a0``). Rows below ``v_lo``
are marked ``*``; each row ends with the steepest deceleration met from every phase (what the
carrier may ask there). ``--prefer shortest`` plans ``prefer="shortest"``; ``both`` plans both and
prints, per size, how many stops the shortest preference shortens and by how much. ``--digest``
prints a sha256 per stop of its setpoints and limits (to compare stops before and after a change).
``--least-jerk`` plans no stop: for every slowing cell below ``v_lo`` it prints what the swing rule
needs of ANY stop from there (each is continuous in acceleration, so with a peak jerk ``J`` it loses
at least ``a0^2 / 2J`` before its deceleration is gone: keeping 90 % of the amplitude, i.e. the
speed above ``v_keep``, needs ``J >= a0^2 / 2 (v0 - v_keep)``) and how far the least-jerk easing
(constant jerk at that bound, then the speed held) takes the joints' accelerations past the default
limits: the largest ratio over joints, its least and largest over the phases (``<= 1``: an easing that
fast fits at that phase).
CPU time (`time.process_time`) is printed per size: the machine is shared.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from gaitdata import GaitModel, trajectory  # noqa: E402
from gaitdata.errors import InputValueError  # noqa: E402
from gaitdata.trajectory import stop as stopping  # noqa: E402
from gaitdata.trajectory.sizing import motor_sizing  # noqa: E402
from gaitdata.trajectory.swing_rule import AMPLITUDE_KEPT, standing_amplitude  # noqa: E402

#: The reference adult's start speeds, m/s: below walking (v_lo = 0.499 m/s), the walking and running domains.
SPEEDS_MPS = (0.1, 0.2, 0.3, 0.35, 0.4, 0.45, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 1.8, 2.0, 2.05, 2.2, 2.5, 3.0,
              3.5, 4.0, 4.5, 4.88)
ACCELS_MPS2 = (-2.0, -1.5, -1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0)
PHASES = (0.0, 0.25, 0.5, 0.75)
#: name -> `plan_safe_stop` options: the Euro NCAP sizes (the 1.154 m child, a 1.80 m adult) and the reference.
SIZES = {"adult": {}, "child": {"population": "child", "height_cm": 115.4}, "adult180": {"height_cm": 180.0}}


def _floats(text: str) -> tuple[float, ...]:
    return tuple(float(item) for item in text.split(","))


def _names(text: str) -> tuple[str, ...]:
    names = tuple(text.split(","))
    unknown = [name for name in names if name not in SIZES]
    if unknown:
        raise argparse.ArgumentTypeError(f"unknown size(s) {', '.join(unknown)}; choose from {', '.join(SIZES)}")
    return names


def _why(model, stop, speed: float, accel: float, phase: float, options: dict) -> str:
    """Which rule ended a stop that is not met: the swing, the limits, or the cubic's bound ``3 v0 / -a0``."""
    plan = stopping._stop_plan(model, speed, accel, trajectory.PlanRequest.of(None, **options))
    swing = stopping.swing_left(plan, speed, phase)
    if not stopping.swing_finished(plan, stop.profile, stop.stop_time_s, swing):
        return "swing"
    if accel < 0 and stop.stop_time_s * stopping._GROWTH > 3.0 * speed / -accel \
            and not stopping.falling_easing_fits(speed, accel, stopping._MAX_STOP_S):
        return "bound+limits"
    return "limits"


def _digest(stop) -> str:
    values = np.ascontiguousarray(stop.trajectory.to_numpy())
    limits = json.dumps({k: v for k, v in stop.limits.items()}, sort_keys=True).encode()
    return hashlib.sha256(values.tobytes() + limits + repr(stop.stop_time_s).encode()).hexdigest()[:12]


def _stops(model, speed: float, accel: float, phases, prefer: str, options: dict) -> list | None:
    """The stops from each phase, or None where the state is refused (a rising stop from the top of running
    levels off above it, outside the model's domain)."""
    try:
        return [trajectory.plan_safe_stop(model, speed_mps=speed, acceleration_mps2=accel, phase=phase, rate_hz=50,
                                          prefer=prefer, **options) for phase in phases]
    except InputValueError:
        return None


def _cell(model, speed: float, accel: float, phases, stops: list, options: dict) -> str:
    fails, kept, longest, held = [], [], 0.0, False
    for phase, stop in zip(phases, stops):
        if stop.ok:
            longest = max(longest, stop.stop_time_s)
            held = held or stop.hold_s > 0.0
            continue
        fails.append(_why(model, stop, speed, accel, phase, options))
        if fails[-1] == "swing" and stop.amplitude_kept_pct is not None:
            kept.append(stop.amplitude_kept_pct)
    if not fails:
        return f"ok {longest:.2f}" + (" held" if held else "")
    return ("NO " + ",".join(f"{fails.count(why)} {why}" for why in dict.fromkeys(fails))
            + (f" {min(kept):.1f}%" if kept else ""))


def _size(model, name: str, args) -> tuple[int, int, list, list]:
    """Print one size's grid; return (cells met, cells, digests, (speed, accel, phase, T default, T shortest))."""
    options = SIZES[name]
    leg = model.leg_length_m(**options) if options else None
    scale = math.sqrt(leg / model.leg_length_m()) if leg else 1.0
    lowest = model.speed_domain_mps(population=options.get("population", "adult"), gait="walk", leg_length_m=leg)[0]
    top = model.speed_domain_mps(population=options.get("population", "adult"), gait="run", leg_length_m=leg)[1]
    speeds = args.speeds if args.speeds else sorted({round(v * scale, 3) for v in SPEEDS_MPS if v * scale <= top}
                                                    | {round(lowest, 3), math.floor(top * 1000) / 1000})
    print(f"\n{name} {options or '(reference leg length)'}: v_lo {lowest:.3f} m/s, top of running {top:.3f} m/s "
          f"(* below v_lo); prefer {args.prefer}")
    print("v0 \\ a0   " + "".join(f"{a:>19g}" for a in args.accels) + "   steepest met")
    met = total = 0
    digests, changes = [], []
    for speed in speeds:
        cells, steepest = [], None
        for accel in args.accels:
            stops = _stops(model, speed, accel, args.phases, "default" if args.prefer == "both" else args.prefer,
                           options)
            if stops is None:
                cells.append("outside domain")
                continue
            digests += [f"{name} {speed:g} {accel:+g} {phase:g} ok={stop.ok} T={stop.stop_time_s:.4f} "
                        f"{_digest(stop)}" for phase, stop in zip(args.phases, stops)]
            if args.prefer == "both" and accel < 0:
                shortest = _stops(model, speed, accel, args.phases, "shortest", options)
                changes += [(speed, accel, phase, a.stop_time_s, b.stop_time_s, a.ok, b.ok)
                            for phase, a, b in zip(args.phases, stops, shortest)]
            cell = _cell(model, speed, accel, args.phases, stops, options)
            cells.append(cell)
            if cell.startswith("ok"):
                met += 1
                steepest = accel if steepest is None else min(steepest, accel)
            total += 1
        mark = "*" if speed < lowest else " "
        print(f"{speed:<8g}{mark} " + "".join(f"{cell:>19}" for cell in cells)
              + f"   {'none' if steepest is None else f'{steepest:+g}'}", flush=True)
    return met, total, digests, changes


def _kept_speed_mps(v0: float, lowest: float) -> float:
    """The least speed (m/s) at which the amplitude is still 90 % of its value at ``v0`` (bisection, 1e-12 m/s)."""
    low, high = 0.0, v0
    while high - low > 1e-12:
        middle = 0.5 * (low + high)
        low, high = (low, middle) if standing_amplitude(middle, lowest) >= AMPLITUDE_KEPT * standing_amplitude(
            v0, lowest) else (middle, high)
    return high


def _least_jerk(model, v0: float, a0: float, phases, options: dict) -> str:
    """The least peak jerk keeping the amplitude from (v0, a0 < 0), and its easing's acceleration / the limits."""
    request = trajectory.PlanRequest.of(None, **options)
    plan = stopping._stop_plan(model, v0, a0, request)
    loss = v0 - _kept_speed_mps(v0, plan.lowest_speed_mps)
    jerk = a0 * a0 / (2.0 * loss)
    tau = -a0 / jerk
    level = v0 + 0.5 * a0 * tau
    easing = trajectory.SpeedProfile([0.0, tau, tau + 0.3], [v0, level, level], [a0, 0.0, 0.0])
    ratios = []
    for phase in phases:
        limits, _, _ = stopping._limits(model, v0, None, None, request, plan, a0=a0, phase0=phase)
        sizing = motor_sizing(model, easing, duration_s=tau + 0.005, request=request.replace(start_phase=phase),
                              speed_plan=plan)
        ratios.append(max(row["peak_accel_dps2"] / limits["accel_dps2"][row["joint"]] for row in sizing.table.rows()
                          if row["phase"] == "all" and row["joint"] in limits["accel_dps2"]))
    return f"J>={jerk:.1f} x{min(ratios):.2f}-{max(ratios):.2f}"


def _least_jerk_table(model, name: str, args) -> None:
    """Print `_least_jerk` for every slowing cell below ``v_lo`` of one size."""
    options = SIZES[name]
    leg = model.leg_length_m(**options) if options else None
    scale = math.sqrt(leg / model.leg_length_m()) if leg else 1.0
    lowest = model.speed_domain_mps(population=options.get("population", "adult"), gait="walk", leg_length_m=leg)[0]
    speeds = args.speeds if args.speeds else sorted({round(v * scale, 3) for v in SPEEDS_MPS if v * scale < lowest})
    accels = [a for a in args.accels if a < 0]
    print(f"\n{name}: the least peak jerk (m/s^3) any stop needs to keep 90 %, x its easing's accel / the limits")
    print("v0 \\ a0   " + "".join(f"{a:>22g}" for a in accels))
    for speed in speeds:
        print(f"{speed:<9g} " + "".join(f"{_least_jerk(model, speed, a, args.phases, options):>22}" for a in accels),
              flush=True)


def _shortening(name: str, changes: list) -> None:
    """Print how ``prefer="shortest"`` changes the slowing stops of one size (count, largest, mean)."""
    shorter = [(v, a, p, t0, t1) for v, a, p, t0, t1, ok0, ok1 in changes if ok0 and ok1 and t1 < t0]
    newly = sum(1 for *_, ok0, ok1 in changes if ok1 and not ok0)
    lost = sum(1 for *_, ok0, ok1 in changes if ok0 and not ok1)
    print(f"{name}: prefer='shortest' shortens {len(shorter)} of {len(changes)} slowing stops "
          f"({newly} met only so, {lost} met only by default)")
    if shorter:
        largest = max(shorter, key=lambda row: row[3] - row[4])
        print(f"  largest: {largest[0]:g} m/s at {largest[1]:+g} m/s^2, phase {largest[2]:g}: "
              f"{largest[3]:.2f} -> {largest[4]:.2f} s; mean {np.mean([r[3] - r[4] for r in shorter]):.2f} s shorter, "
              f"mean ratio {np.mean([r[4] / r[3] for r in shorter]):.2f}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--sizes", type=_names, default=tuple(SIZES), help="sizes: " + ", ".join(SIZES))
    parser.add_argument("--speeds", type=_floats, default=None,
                        help="start speeds, m/s (comma-separated; default the grid scaled to each size)")
    parser.add_argument("--accels", type=_floats, default=ACCELS_MPS2, help="accelerations, m/s^2 (comma-separated)")
    parser.add_argument("--phases", type=_floats, default=PHASES, help="right-leg phases at the command, cycles")
    parser.add_argument("--prefer", choices=("default", "shortest", "both"), default="default",
                        help="plan_safe_stop's prefer (both: plan both, print the shortening)")
    parser.add_argument("--digest", action="store_true", help="print a sha256 per stop")
    parser.add_argument("--least-jerk", action="store_true", help="below v_lo: the least jerk the swing rule needs")
    args = parser.parse_args(argv)
    warnings.simplefilter("ignore")      # the extrapolation flags and SafeStopWarning: the cells say it
    model = GaitModel.load()
    print(f"phases {', '.join(f'{p:g}' for p in args.phases)}; cell: ok + the longest stop (s), or NO + how many "
          "phases failed and why (swing: + the least amplitude kept, % of the command's; the rule asks 90 %)")
    for name in args.sizes if args.least_jerk else ():
        start = time.process_time()
        _least_jerk_table(model, name, args)
        print(f"{name}: {time.process_time() - start:.1f} CPU-s")
    for name in () if args.least_jerk else args.sizes:
        start = time.process_time()
        met, total, digests, changes = _size(model, name, args)
        print(f"{name}: met {met} of {total} cells; {time.process_time() - start:.1f} CPU-s")
        if args.prefer == "both":
            _shortening(name, changes)
        if args.digest:
            print("\n".join(digests))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
