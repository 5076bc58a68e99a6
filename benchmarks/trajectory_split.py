"""Where an hour of the varying walk/run profile goes: the kernel, the rest of the planner, and the floor.

Run: ``.venv/bin/python benchmarks/trajectory_split.py [--repeat N] [--duration S]`` from the repository root.

The profile, rate and floor are `benchmarks/speed.py`'s (an hour at 1 kHz of ``2.75 + 1.75 sin(t / 7)``
m/s; `speed.setpoint_floor`). Three runs alternate in each round, so that the machine's load affects
them alike: the planner (`plan_trajectory`), the planner with the varying-speed kernel
(`PlanEvaluator._fill_varying`) a no-op (what the planner does outside the kernel: the speeds, the
run weight's window, the grid location, the phase, the gait runs, the arm, the checks, the output),
and the floor. CPU time (`time.process_time`, which does not count the waits for a core on a shared
machine): the best of the rounds, and the median of each round's own ratios to its floor.
"""

from __future__ import annotations

import argparse
import statistics
import sys
import time
import warnings
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))
sys.path.insert(0, str(ROOT / "benchmarks"))

from speed import SETPOINT_RATE_HZ, setpoint_floor  # noqa: E402

from gaitdata import GaitModel, trajectory  # noqa: E402
from gaitdata.trajectory import kernels  # noqa: E402


def _no_kernel(self, *args, **kwargs) -> None:
    """`PlanEvaluator._fill_varying` doing nothing: the planner's cost outside the kernel."""


def split(duration_s: float, repeat: int) -> dict:
    """CPU seconds per round of the planner, the planner without its kernel, and the floor."""
    model = GaitModel.load()
    t = np.linspace(0.0, duration_s, int(duration_s) + 1)
    varying = (t, 2.75 + 1.75 * np.sin(t / 7.0))
    n = int(duration_s * SETPOINT_RATE_HZ)
    kernel = kernels.PlanEvaluator._fill_varying

    def planner():
        return trajectory.plan_trajectory(model, varying, SETPOINT_RATE_HZ)

    def outside():
        kernels.PlanEvaluator._fill_varying = _no_kernel
        try:
            return trajectory.plan_trajectory(model, varying, SETPOINT_RATE_HZ)
        finally:
            kernels.PlanEvaluator._fill_varying = kernel

    def floor():
        return setpoint_floor(model, lambda time_s: np.interp(time_s, *varying), n, SETPOINT_RATE_HZ)

    runs = {"planner": planner, "outside the kernel": outside, "floor": floor}
    times: dict[str, list[float]] = {name: [] for name in runs}
    for round_number in range(repeat):
        order = list(runs.items())
        for name, function in order if round_number % 2 == 0 else order[::-1]:
            start = time.process_time()
            result = function()
            times[name].append(time.process_time() - start)
            del result
    return times


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=5, help="rounds (default 5)")
    parser.add_argument("--duration", type=float, default=3600.0, help="profile length, s (default 3600)")
    args = parser.parse_args()
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")   # the arm's extrapolation warning, the same every round
        times = split(args.duration, args.repeat)
    floor = times["floor"]
    kernel = [p - o for p, o in zip(times["planner"], times["outside the kernel"])]
    print(f"varying walk/run profile, {args.duration:g} s at {SETPOINT_RATE_HZ:g} Hz, CPU s "
          f"(best of {args.repeat}; x floor: best / best, and the median of each round's own ratio)")
    for name, values in (*times.items(), ("the kernel (planner - outside)", kernel)):
        paired = statistics.median(v / f for v, f in zip(values, floor))
        print(f"  {name:<32} {min(values):7.3f} s   {min(values) / min(floor):5.2f}x   per round {paired:5.2f}x")


if __name__ == "__main__":
    main()
