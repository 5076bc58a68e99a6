"""Speed benchmark: wall time and peak memory of the library's heavy paths.

Run: ``.venv/bin/python benchmarks/speed.py [--skip-reproduce] [--repeat N]`` from the repository root.

Measured (wall time: best of ``--repeat`` runs; peak memory: one more run under `tracemalloc`,
which sees NumPy's allocations, i.e. the peak of memory allocated by the call):

1. ``GaitModel.params`` for one million speeds (adult, refit, gait auto over the whole domain);
2. one hour of setpoints at 1 kHz for all joints (3.6 M samples x 9 columns), constant 5 km/h,
   and the same with a speed that varies all the time (walk/run, 1-4.5 m/s), each against a bare
   NumPy lower bound of the same size (`setpoint_floor`: phase = cumulative stride frequency,
   `numpy.interp` of six 101-point templates), measured alternately in one run; the ratios are
   printed (targets: <= 1.5x constant, <= 3x varying). Wall times on a shared machine vary: each
   figure is the best of ``--repeat`` runs, the load average is printed with them, and the ratio of
   CPU times (`time.process_time`, which does not count the waits for a core) beside it, with the
   median and range of each round's own planner / floor CPU ratio (the two run next to each other,
   in alternating order; on a loaded machine ``--repeat 7`` or more steadies both figures). The
   floor's time includes planning its stride-frequency table and templates (about 20 ms). The varying
   profile again with ``shapes="grid"`` (`gaitdata.trajectory.shape_grid`: the shapes read from grids
   sampled once, within 0.05 deg and 500 deg/s^2 of the exact path; the grids built by the first call
   and kept), what building its grids costs (CPU time, the cache emptied first) and holds (MB), and
   how far its first ten minutes are from the exact path's (angles, deg; second differences at
   1 kHz, deg/s^2);
3. one scalar ``params`` call (mean over many calls);
4. start-up, each in fresh interpreters, alternately with ``python -c "import numpy"`` (the floor
   any numpy program pays; best of ``--repeat`` x 3 runs): ``gaitdata params --speed 1.39`` in this
   checkout and from the built wheel in a clean venv (``--skip-wheel`` leaves that out: it builds
   the wheel and a venv, about half a minute), and ``import gaitdata`` + ``GaitModel.load()`` after
   numpy, timed inside the interpreter, the median and the best (wall and CPU time) of ``--load-runs``
   fresh interpreters (targets: params <= 2x numpy, import + load <= 30 ms). The
   interpreters write and use bytecode (``PYTHONDONTWRITEBYTECODE`` is dropped), as an installed
   package does;
5. ``gaitdata reproduce`` in a subprocess (wall time; peak resident memory of the child from
   ``resource.getrusage``), if the command exists; else a note.
"""

from __future__ import annotations

import argparse
import os
import platform
import resource
import statistics
import subprocess
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from gaitdata import GaitModel, trajectory  # noqa: E402

#: Setpoint rate and length of the trajectory benchmark.
SETPOINT_RATE_HZ = 1000.0
SETPOINT_DURATION_S = 3600.0


def measure(function, repeat: int):
    """(best wall time in s, peak traced memory in MiB) of ``function()``."""
    best = float("inf")
    for _ in range(repeat):
        start = time.perf_counter()
        result = function()
        best = min(best, time.perf_counter() - start)
        del result
    tracemalloc.start()
    result = function()
    _, peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    del result
    return best, peak / 2**20


def setpoint_floor(model, speed_at, n: int, rate_hz: float) -> np.ndarray:
    """A bare NumPy lower bound of `plan_trajectory` for ``n`` samples at ``rate_hz``.

    Time, speed (``speed_at(time)``), phase as the cumulative sum of the stride frequency
    (`numpy.interp` in a stride-frequency table), and six joints as `numpy.interp` of a
    101-point template at the phase (shifted half a cycle for the left side): the least any
    planner writing these nine columns does.
    """
    plan = trajectory.plan_speed_grid(model, [0.0, 4.5], intervals=[(0.0, 4.5)])  # what the profiles reach
    cycle = trajectory.plan_cycle(model, 1.39, points=101)
    grid = np.linspace(0.0, 1.0, 101)
    templates = [cycle["hip_deg"], cycle["hip_deg"], cycle["knee_deg"], cycle["knee_deg"],
                 cycle["shoulder_deg"], cycle["shoulder_deg"]]
    out = np.empty((9, n))
    out[0] = np.arange(n) / rate_hz
    out[2] = speed_at(out[0])
    np.cumsum(np.interp(out[2], plan.grid_mps, plan.stride_frequency_hz) / rate_hz, out=out[1])
    for row, template in enumerate(templates):
        phase = out[1] + 0.5 * (row % 2)
        phase -= np.floor(phase)
        out[3 + row] = np.interp(phase, grid, template)
    return out


def setpoint_rows(model, repeat: int) -> list[str]:
    """The trajectory benchmark: an hour at 1 kHz, constant and varying, against the floor."""
    n = int(SETPOINT_DURATION_S * SETPOINT_RATE_HZ)
    t = np.linspace(0.0, SETPOINT_DURATION_S, int(SETPOINT_DURATION_S) + 1)
    varying = (t, 2.75 + 1.75 * np.sin(t / 7.0))
    constant_mps = 5 / 3.6
    cases = {
        "constant": (lambda: trajectory.plan_trajectory(model, constant_mps, SETPOINT_RATE_HZ,
                                                        duration_s=SETPOINT_DURATION_S),
                     lambda: setpoint_floor(model, lambda time: np.full(time.shape, constant_mps), n,
                                            SETPOINT_RATE_HZ)),
        "varying": (lambda: trajectory.plan_trajectory(model, varying, SETPOINT_RATE_HZ),
                    lambda: setpoint_floor(model, lambda time: np.interp(time, *varying), n, SETPOINT_RATE_HZ)),
        # the opt-in approximating shape path (`gaitdata.trajectory.shape_grid`); its grid is built by the
        # first call and kept: `grid_build_row` says what building it costs
        "varying, grid": (lambda: trajectory.plan_trajectory(model, varying, SETPOINT_RATE_HZ, shapes="grid"),
                          lambda: setpoint_floor(model, lambda time: np.interp(time, *varying), n,
                                                 SETPOINT_RATE_HZ)),
    }
    times = {(case, kind, clock): [] for case in cases for kind in ("planner", "floor") for clock in ("wall", "cpu")}
    for round_number in range(repeat):  # alternately, so that the machine's load affects both alike
        for case, (planner, floor) in cases.items():
            # which of the two goes first alternates too: neither always runs on a warmer (or busier) machine
            order = (("planner", planner), ("floor", floor))
            for kind, function in order if round_number % 2 == 0 else order[::-1]:
                start, cpu = time.perf_counter(), time.process_time()
                result = function()
                times[case, kind, "wall"].append(time.perf_counter() - start)
                times[case, kind, "cpu"].append(time.process_time() - cpu)
                del result
    best = {key: min(values) for key, values in times.items()}
    rows = []
    for case, label in (("constant", "constant 5 km/h"), ("varying", "varying 1-4.5 m/s walk/run"),
                        ("varying, grid", "varying, shapes=grid")):
        _, peak = measure(cases[case][0], 1)
        ratio, cpu_ratio = (best[case, "planner", c] / best[case, "floor", c] for c in ("wall", "cpu"))
        # each round's planner / floor CPU time: the two ran next to each other, under about the same load
        paired = sorted(p / f for p, f in zip(times[case, "planner", "cpu"], times[case, "floor", "cpu"]))
        # CPU time too: on a shared machine the wall time also counts the waits for a core
        rows.append(f"{'trajectory, 1 h at 1 kHz, ' + label:<58} {best[case, 'planner', 'wall']:9.3f} {peak:9.1f}"
                    f"   floor {best[case, 'floor', 'wall']:.3f} s, ratio {ratio:.2f} (CPU time: "
                    f"{best[case, 'planner', 'cpu']:.3f} / {best[case, 'floor', 'cpu']:.3f} s, ratio {cpu_ratio:.2f};"
                    f" per round {statistics.median(paired):.2f} median, {paired[0]:.2f}-{paired[-1]:.2f} over "
                    f"{len(paired)})")
    rows.append(grid_build_row(model, varying))
    return rows


def grid_build_row(model, varying) -> str:
    """CPU time of building the varying profile's shape grids (the cache emptied first), and their memory."""
    from gaitdata.trajectory import shape_grid

    request = trajectory.PlanRequest(shapes="grid")
    stream = trajectory.plan_trajectory(model, varying, SETPOINT_RATE_HZ, stream=True, request=request)
    shape_grid._grids.clear()
    cpu = time.process_time()
    grids = shape_grid.ShapeGrid(stream._evaluator, model, request)
    seconds = time.process_time() - cpu
    nodes = ", ".join(f"{gait} {grid.speeds} x {grid.weights}" for gait, grid in grids.grids.items())
    # the first ten minutes both ways: how far the grid path is from the exact one, angles and accelerations
    first = varying[0] <= 600.0
    head = (varying[0][first], varying[1][first])
    exact, grid = (trajectory.plan_trajectory(model, head, SETPOINT_RATE_HZ, shapes=shapes)
                   for shapes in ("exact", "grid"))
    joints = [name for name in trajectory.COLUMNS if name.endswith("_deg")]
    angle = max(float(np.abs(grid[name] - exact[name]).max()) for name in joints)
    accel = max(float(np.abs(np.diff(grid[name], 2) - np.diff(exact[name], 2)).max()) * SETPOINT_RATE_HZ ** 2
                for name in joints)
    return (f"{'  shape grids of the varying profile (built once, kept)':<58} build CPU {seconds:.3f} s, "
            f"{grids.memory_bytes / 1e6:.1f} MB (speed x run-weight nodes: {nodes}; "
            f"{shape_grid.SPEED_STEP_MPS:g} m/s x 1/{shape_grid.PHASE_CELLS} cycle); its first 10 min against "
            f"the exact path: {angle:.4f} deg (tolerance {shape_grid.TOLERANCE_DEG:g}), {accel:.0f} deg/s^2 at 1 kHz "
            f"(tolerance {shape_grid.ACCELERATION_TOLERANCE_DPS2:g})")


#: What ``import gaitdata`` + ``GaitModel.load()`` costs after numpy, printed by a fresh interpreter: wall and
#: CPU time in ms (the CPU time does not count the waits for a core on a shared machine).
IMPORT_AND_LOAD = ("import time, numpy; t, c = time.perf_counter(), time.process_time(); import gaitdata; "
                   "gaitdata.GaitModel.load(); print((time.perf_counter() - t) * 1e3, (time.process_time() - c) * 1e3)")
#: Fresh interpreters timed for the import + load row (its median is reported).
LOAD_RUNS = 40


def _quiet_env() -> dict:
    env = dict(os.environ)
    env.pop("PYTHONDONTWRITEBYTECODE", None)  # an installed package runs from bytecode
    return env


def _wall(command: list[str], env: dict) -> float:
    start = time.perf_counter()
    subprocess.run(command, env=env, check=True, stdout=subprocess.DEVNULL)
    return time.perf_counter() - start


def _wheel_python(scratch: Path) -> Path:
    """The python of a clean venv with the built wheel (numpy only), for the start-up from the wheel."""
    quiet = {"capture_output": True, "check": True}
    subprocess.run([sys.executable, "-m", "pip", "wheel", "--no-deps", "-q", "-w", str(scratch), str(ROOT)], **quiet)
    subprocess.run([sys.executable, "-m", "venv", str(scratch / "venv")], **quiet)
    python = scratch / "venv" / "bin" / "python"
    (wheel,) = scratch.glob("gaitdata-*.whl")
    subprocess.run([str(python), "-m", "pip", "install", "-q", "-c", str(ROOT / "requirements.lock"), str(wheel)],
                   **quiet)
    return python


def import_and_load_ms(python: str, env: dict, runs: int = LOAD_RUNS) -> tuple[float, float, float, float]:
    """Median and best (wall, CPU) ms of ``import gaitdata`` + ``GaitModel.load()`` after numpy in fresh interpreters.

    Returns (median wall, median CPU, best wall, best CPU): on a shared machine the best is what the
    code costs, the median what a run under that load gets.
    """
    subprocess.run([python, "-c", "import gaitdata"], env=env, check=True)  # bytecode written once
    walls, cpus = [], []
    for _ in range(runs):
        out = subprocess.run([python, "-c", IMPORT_AND_LOAD], env=env, check=True, capture_output=True,
                             text=True).stdout
        wall, cpu = (float(v) for v in out.split())
        walls.append(wall)
        cpus.append(cpu)
    return statistics.median(walls), statistics.median(cpus), min(walls), min(cpus)


def startup_rows(repeat: int, *, wheel: bool, load_runs: int = LOAD_RUNS) -> list[str]:
    """Start-up of `gaitdata params` (checkout, wheel) against `python -c "import numpy"`, and import + load."""
    env = _quiet_env()
    here = Path(sys.executable).with_name("gaitdata")
    params = [str(here)] if here.is_file() else [sys.executable, "-m", "gaitdata"]
    pythons = {"checkout": (sys.executable, params)}
    with tempfile.TemporaryDirectory(prefix="gaitdata-speed-") as scratch:
        if wheel:
            python = _wheel_python(Path(scratch))
            pythons["wheel"] = (str(python), [str(python.with_name("gaitdata"))])
        best: dict = {}
        for _ in range(3 * repeat):  # alternately, so that the machine's load affects each alike
            for where, (python, command) in pythons.items():
                for kind, argv in (("numpy", [python, "-c", "import numpy"]),
                                   ("params", [*command, "params", "--speed", "1.39"])):
                    best[where, kind] = min(best.get((where, kind), float("inf")), _wall(argv, env))
        loads = {where: import_and_load_ms(python, env, load_runs) for where, (python, _) in pythons.items()}
    rows = []
    for where in pythons:
        ratio = best[where, "params"] / best[where, "numpy"]
        rows.append(f"{'gaitdata params, ' + where + ' (subprocess)':<58} {best[where, 'params']:9.3f} {'':>9}"
                    f"   import numpy {best[where, 'numpy']:.3f} s, ratio {ratio:.2f} (target <= 2)")
        wall, cpu, best_wall, best_cpu = loads[where]
        rows.append(f"{'import gaitdata + GaitModel.load() after numpy, ' + where:<58} {wall / 1e3:9.4f}"
                    f" {'':>9}   median of {load_runs} fresh interpreters (CPU time {cpu / 1e3:.4f} s; best "
                    f"{best_wall / 1e3:.4f} s wall, {best_cpu / 1e3:.4f} s CPU); target <= 0.030 s")
    if not wheel:
        rows.append("gaitdata params from the wheel: skipped (--skip-wheel)")
    return rows


def reproduce_available() -> bool:
    try:
        from gaitdata import cli
    except ImportError:  # pragma: no cover
        return False
    parser = cli.build_parser()
    for action in parser._subparsers._group_actions:  # argparse has no public listing
        if "reproduce" in getattr(action, "choices", {}):
            return True
    return False


def reproduce_row() -> str:
    """`gaitdata reproduce` in a subprocess: wall time and the peak resident memory of the children."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    start = time.perf_counter()
    result = subprocess.run([sys.executable, "-m", "gaitdata", "reproduce"], cwd=ROOT,
                            capture_output=True, text=True)
    wall = time.perf_counter() - start
    peak_rss = resource.getrusage(resource.RUSAGE_CHILDREN).ru_maxrss
    note = ("" if result.returncode == 0
            else f"  (exit {result.returncode}: {result.stderr.strip().splitlines()[-1:]})")
    return (f"{'gaitdata reproduce (subprocess; peak RSS of children)':<58} {wall:9.1f} "
            f"{max(peak_rss, before) / 1024:9.1f}{note}")


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--skip-reproduce", action="store_true", help="do not run `gaitdata reproduce`")
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement (best is reported)")
    parser.add_argument("--skip-wheel", action="store_true", help="do not build the wheel to time its start-up")
    parser.add_argument("--load-runs", type=int, default=LOAD_RUNS,
                        help="fresh interpreters timed for import + load (the median is reported)")
    parser.add_argument("--only", choices=("params", "trajectory", "startup"),
                        help="run only this part (and skip reproduce)")
    args = parser.parse_args(argv)

    print("gaitdata speed benchmark")
    print(f"machine: {platform.platform()}; {platform.processor() or platform.machine()}; "
          f"{os.cpu_count()} CPUs; Python {platform.python_version()}; numpy {np.__version__}")
    model = GaitModel.load()
    start = time.perf_counter()
    templates = trajectory.load_templates(model)
    print(f"templates: {templates.origin}; first load {time.perf_counter() - start:.3f} s (cached afterwards)")
    walk_lo, _ = model.speed_domain_mps(population="adult", gait="walk")
    top = max(model.speed_domain_mps(population="adult", gait=g)[1] for g in model.gaits(population="adult"))
    speeds = np.linspace(walk_lo, top, 1_000_000)
    trajectory.plan_trajectory(model, 1.39, 1000, duration_s=1.0)  # warm-up

    rows = [
        (f"params, 1e6 speeds ({walk_lo:.2f}-{top:.2f} m/s, gait auto)",
         lambda: model.params(speeds)),
    ]
    print()
    print(f"load average (1 min) before: {os.getloadavg()[0]:.2f} on {os.cpu_count()} CPUs")
    print(f"{'what':<58} {'wall s':>9} {'peak MiB':>9}")
    if args.only in (None, "params"):
        for label, function in rows:
            wall, peak = measure(function, args.repeat)
            print(f"{label:<58} {wall:9.3f} {peak:9.1f}")
    if args.only in (None, "trajectory"):
        for line in setpoint_rows(model, args.repeat):
            print(line)
    print(f"load average (1 min) after: {os.getloadavg()[0]:.2f}")
    if args.only in (None, "params"):
        calls = 2000
        start = time.perf_counter()
        for _ in range(calls):
            model.params(1.39)
        per_call = (time.perf_counter() - start) / calls
        _, peak = measure(lambda: model.params(1.39), 1)
        print(f"{'params, one scalar speed (mean of 2000 calls)':<58} {per_call:9.6f} {peak:9.3f}")
    if args.only in (None, "startup"):
        for line in startup_rows(args.repeat, wheel=not args.skip_wheel, load_runs=args.load_runs):
            print(line)
        print(f"load average (1 min) after the start-up rows: {os.getloadavg()[0]:.2f}")

    if args.only is not None:
        print("gaitdata reproduce: skipped (--only)")
    elif args.skip_reproduce:
        print("gaitdata reproduce: skipped (--skip-reproduce)")
    elif not reproduce_available():
        print("gaitdata reproduce: not measured - the command does not exist in this checkout")
    else:
        print(reproduce_row())
    return 0


if __name__ == "__main__":
    sys.exit(main())
