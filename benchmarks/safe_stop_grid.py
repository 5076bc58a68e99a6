"""Where the safe stop is met: `plan_safe_stop`'s ``ok`` over starts and accelerations at the command.

Run: ``.venv/bin/python benchmarks/safe_stop_grid.py [--phases 0,0.25,0.5,0.75] [--speeds ...] [--accels ...]
[--digest]`` from the repository root. For every start speed (m/s, rows) and acceleration (m/s^2,
columns) it plans the default stop (`default_stop_limits`, 50 Hz setpoints) from each phase and
prints one cell: ``ok`` with the longest stop time (s) over the phases (``held`` after it where a phase
took the held stop, `stop_profile`'s ``hold_s``), or ``NO`` with how many phases failed and why
(``swing``: no stop finished the swing at >= 90 % of the amplitude; ``limits``: the limits were not
met; ``bound+limits``: the search ended at the cubic's ``3 v0 / -a0``). ``--digest``
prints a sha256 per cell of the stop's setpoints and limits (to compare stops before and after a
change). CPU time (`time.process_time`) is printed at the end: the machine is shared.
"""

from __future__ import annotations

import argparse
import hashlib
import json
import sys
import time
import warnings
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from gaitdata import GaitModel, trajectory  # noqa: E402
from gaitdata.trajectory import stop as stopping  # noqa: E402

SPEEDS_MPS = (0.4, 0.5, 0.6, 0.7, 0.8, 1.0, 1.2, 1.5, 1.8, 2.0, 2.05, 2.2, 2.5, 3.0, 3.5, 4.0, 4.5, 4.88)
ACCELS_MPS2 = (-1.0, -0.75, -0.5, -0.25, 0.0, 0.25, 0.5, 1.0)
PHASES = (0.0, 0.25, 0.5, 0.75)


def _floats(text: str) -> tuple[float, ...]:
    return tuple(float(item) for item in text.split(","))


def _why(model, stop, speed: float, accel: float, phase: float) -> str:
    """Which rule ended a stop that is not met: the swing, the limits, or the cubic's bound ``3 v0 / -a0``."""
    plan = stopping._stop_plan(model, speed, accel, trajectory.PlanRequest.of(None))
    swing = stopping._swing_left(plan, speed, phase)
    if not stopping._swing_finished(plan, stop.profile, stop.stop_time_s, swing):
        return "swing"
    if accel < 0 and stop.stop_time_s * stopping._GROWTH > 3.0 * speed / -accel \
            and not stopping.falling_easing_fits(speed, accel, stopping._MAX_STOP_S):
        return "bound+limits"
    return "limits"


def _digest(stop) -> str:
    values = np.ascontiguousarray(stop.trajectory.to_numpy())
    limits = json.dumps({k: v for k, v in stop.limits.items()}, sort_keys=True).encode()
    return hashlib.sha256(values.tobytes() + limits + repr(stop.stop_time_s).encode()).hexdigest()[:12]


def _cell(model, speed: float, accel: float, phases, digests: list) -> str:
    fails, longest, held = [], 0.0, False
    for phase in phases:
        stop = trajectory.plan_safe_stop(model, speed_mps=speed, acceleration_mps2=accel, phase=phase, rate_hz=50)
        digests.append(f"{speed:g} {accel:+g} {phase:g} ok={stop.ok} T={stop.stop_time_s:.4f} {_digest(stop)}")
        if stop.ok:
            longest = max(longest, stop.stop_time_s)
            held = held or stop.hold_s > 0.0
        else:
            fails.append(_why(model, stop, speed, accel, phase))
    if not fails:
        return f"ok {longest:.2f}" + (" held" if held else "")
    return "NO " + ",".join(f"{fails.count(why)} {why}" for why in dict.fromkeys(fails))


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--speeds", type=_floats, default=SPEEDS_MPS, help="start speeds, m/s (comma-separated)")
    parser.add_argument("--accels", type=_floats, default=ACCELS_MPS2, help="accelerations, m/s^2 (comma-separated)")
    parser.add_argument("--phases", type=_floats, default=PHASES, help="right-leg phases at the command, cycles")
    parser.add_argument("--digest", action="store_true", help="print a sha256 per stop")
    args = parser.parse_args(argv)
    model = GaitModel.load()
    start = time.process_time()
    digests: list = []
    print(f"phases {', '.join(f'{p:g}' for p in args.phases)}; cell: ok + the longest stop (s), or NO + how many "
          "phases failed and why")
    print("v0 \\ a0 " + "".join(f"{a:>+17g}" for a in args.accels))
    met = total = 0
    for speed in args.speeds:
        cells = []
        for accel in args.accels:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore")
                cell = _cell(model, speed, accel, args.phases, digests)
            cells.append(cell)
            met += cell.startswith("ok")
            total += 1
        print(f"{speed:<8g} " + "".join(f"{cell:>17}" for cell in cells), flush=True)
    print(f"met {met} of {total} cells; {time.process_time() - start:.1f} CPU-s")
    if args.digest:
        print("\n".join(digests))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
