"""Target 4's varying profile: the planner and a table-read route against `speed.setpoint_floor`, in CPU time.

Run: ``.venv/bin/python benchmarks/varying_routes.py [--duration-s 600] [--repeat 3]`` from the repository root.

The profile is `speed.py`'s (1-4.5 m/s, ``2.75 + 1.75 sin(t / 7)``) at 1 kHz. Three ways to its six joint
angles, alternately, best CPU time (`time.process_time`) of ``--repeat`` rounds:

- the floor: six fixed 101-point templates interpolated at the phase (no speed-dependent shape);
- the planner: `plan_trajectory`, every sample's shape evaluated exactly at its speed;
- the grid planner: ``plan_trajectory(..., shapes="grid")`` (`gaitdata.trajectory.shape_grid`): the planner with
  the shapes read from (speed, phase) grids sampled once (built by a first call, not timed; its build CPU time
  and memory are printed), and its largest difference from the planner's angles;
- the table route: the phase as the floor's, the angles read from the controller's `LookupTable`
  (`LookupTable.angles_of`, bicubic in speed and phase, within the table's `max_error_deg` of the planner),
  i.e. what an approximating planner that samples the model once would at least pay;
- the bilinear route: the same phase, the angles bilinear in a (speed, phase) grid of the constant-speed
  angles (`plan_angles` at ``--grid-mps`` x 1 / ``--grid-phases``; built once, not timed); its largest
  error against `plan_angles` at 20,000 random points is printed beside it.

Neither route is the planner's output (no look-ahead window through the walk -> run band, no start or
stop shaping): they bound from below what a planner reading a sampled model would cost. The grid planner is
the planner (window, shaping, checks) with only the shape evaluation approximated.
"""

from __future__ import annotations

import argparse
import time

import numpy as np
from speed import setpoint_floor

from gaitdata import GaitModel, trajectory
from gaitdata.controller import build_table
from gaitdata.exports.table import max_error_deg
from gaitdata.trajectory import plan_angles, shape_grid
from gaitdata.trajectory.output import ANGLE_COLUMNS

RATE_HZ = 1000.0


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--duration-s", type=float, default=600.0)
    parser.add_argument("--repeat", type=int, default=3)
    parser.add_argument("--grid-mps", type=float, default=0.005)
    parser.add_argument("--grid-phases", type=int, default=1024)
    args = parser.parse_args()
    model = GaitModel.load()
    table = build_table(model)
    n = int(args.duration_s * RATE_HZ)
    knots = np.linspace(0.0, args.duration_s, int(args.duration_s) + 1)
    varying = (knots, 2.75 + 1.75 * np.sin(knots / 7.0))
    plan = trajectory.plan_speed_grid(model, [0.0, 4.5], intervals=[(0.0, 4.5)])

    def table_route() -> np.ndarray:
        speed = np.interp(np.arange(n) / RATE_HZ, *varying)
        phase = np.cumsum(np.interp(speed, plan.grid_mps, plan.stride_frequency_hz) / RATE_HZ)
        return table.angles_of(np.clip(speed, 0.0, table.top_speed_mps), phase - np.floor(phase))

    grid, bilinear = _bilinear_grid(table.plan, args.grid_mps, args.grid_phases)

    def bilinear_route() -> np.ndarray:
        speed = np.interp(np.arange(n) / RATE_HZ, *varying)
        phase = np.cumsum(np.interp(speed, plan.grid_mps, plan.stride_frequency_hz) / RATE_HZ)
        return bilinear(speed, phase - np.floor(phase))

    shape_grid._grids.clear()
    build = time.process_time()
    trajectory.plan_trajectory(model, varying, RATE_HZ, shapes="grid", stream=True)   # builds the grids
    build = time.process_time() - build
    grids = next(iter(shape_grid._grids.values()))[2]
    routes = {"floor": lambda: setpoint_floor(model, lambda t: np.interp(t, *varying), n, RATE_HZ),
              "planner": lambda: trajectory.plan_trajectory(model, varying, RATE_HZ),
              "grid planner": lambda: trajectory.plan_trajectory(model, varying, RATE_HZ, shapes="grid"),
              "table route": table_route, "bilinear route": bilinear_route}
    cpu = {name: [] for name in routes}
    for round_number in range(args.repeat):
        order = list(routes.items())
        for name, route in order if round_number % 2 == 0 else order[::-1]:
            start = time.process_time()
            route()
            cpu[name].append(time.process_time() - start)
    best = {name: min(values) for name, values in cpu.items()}
    print(f"{args.duration_s:g} s at {RATE_HZ:g} Hz, varying 1-4.5 m/s, best CPU of {args.repeat}:")
    for name, seconds in best.items():
        print(f"  {name:14s} {seconds:.3f} s  {seconds / best['floor']:.2f}x the floor")
    print(f"  the table's max_error_deg against the planner: {max_error_deg(table):.3f} deg")
    exact, gridded = routes["planner"](), routes["grid planner"]()
    error = max(float(np.abs(gridded[name] - exact[name]).max()) for name in ANGLE_COLUMNS)
    memory = sum(grid.table.nbytes for grid in grids.values()) / 1e6
    print(f"  the grid planner against the planner: {error:.4f} deg (tolerance {shape_grid.TOLERANCE_DEG:g}); its "
          f"grids {memory:.1f} MB, built in {build:.3f} s CPU")
    del exact, gridded
    rng = np.random.default_rng(0)
    speeds, phases = rng.uniform(0.0, 4.5, 20_000), rng.uniform(0.0, 1.0, 20_000)
    exact = plan_angles(table.plan, phases, speeds)
    error = np.abs(bilinear(speeds, phases) - np.column_stack([exact[name] for name in grid])).max()
    size_mb = len(grid) * 8 * np.arange(0.0, 4.5 + 2 * args.grid_mps, args.grid_mps).size * (args.grid_phases + 1) / 1e6
    print(f"  the bilinear grid ({args.grid_mps:g} m/s x 1/{args.grid_phases}, {size_mb:.0f} MB) against "
          f"plan_angles: {error:.3f} deg")


def _bilinear_grid(plan, step_mps: float, phases: int):
    """The six joints' constant-speed angles on a (speed, phase) grid, and a bilinear reader of it."""
    speeds = np.arange(0.0, 4.5 + 2 * step_mps, step_mps)
    speed_grid, phase_grid = np.meshgrid(speeds, np.arange(phases + 1) / phases, indexing="ij")
    angles = plan_angles(plan, phase_grid.ravel(), speed_grid.ravel())
    names = [name for name in angles if name.endswith("_deg")]
    values = np.column_stack([angles[name] for name in names])      # ((speeds * (phases + 1)), 6)

    def read(speed: np.ndarray, phase: np.ndarray) -> np.ndarray:
        x, y = speed / step_mps, phase * phases
        i = np.minimum(x.astype(np.intp), speeds.size - 2)
        k = np.minimum(y.astype(np.intp), phases - 1)
        fx, fy = (x - i)[:, None], (y - k)[:, None]
        row = i * (phases + 1) + k
        low = values[row] * (1.0 - fy) + values[row + 1] * fy
        high = values[row + phases + 1] * (1.0 - fy) + values[row + phases + 2] * fy
        return low * (1.0 - fx) + high * fx

    return names, read


if __name__ == "__main__":
    main()
