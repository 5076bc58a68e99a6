"""Controller and writer benchmark: cost of one control tick, and writing an hour of 1 kHz setpoints.

Run: ``.venv/bin/python benchmarks/controller.py [--repeat N] [--skip-csv]`` from the repository root.

Measured (wall time, best of ``--repeat`` runs; printed, never asserted):

1. `GaitController.update`, mean per call over 200,000 ticks of a measured speed that varies
   every tick (1.4 m/s +- noise): plain, and with motor limits; beside it a bare NumPy
   interpolation of the same table for one (speed, phase) per call (`numpy_lookup`: searchsorted
   in the speed nodes, the Hermite cubic of four joints at two speed nodes by fancy indexing),
   and the ratio. Target: <= 20 us per update;
2. an hour at 1 kHz (3.6 M samples x 9 columns, constant 5 km/h) planned and written to CSV by
   the streamed writer, against ``numpy.savetxt`` and ``pandas.DataFrame.to_csv`` (``%.6f``) of
   the same array, in the same run, alternately; the ratios (target: <= 2x) and whether the
   three files are byte-identical; the same hour as ``.npz``;
3. peak traced memory (`tracemalloc`) of the streamed CSV write against planning the hour in
   memory (the array alone is 259 MB);
4. with ``--parts``, where one tick's time goes: each part of `GaitController.update` replayed
   alone on the (speed, phase) of a recorded run (the reader's ``motion_rates`` -- angles and
   feed-forward -- or ``motion`` + ``target_motion`` for a reader without it, ``envelope_deg``,
   ``stride_length_m``, the limiter's ``step``, the tracker's ``update``) and the rest of the tick
   by difference, for the lookup table and (``--compact``) the compact table too.

``--cpu`` measures CPU time (`time.process_time`) instead of wall time: on a shared machine the
figure a loaded core gives is still inflated, but not by the other processes' turns.
"""

from __future__ import annotations

import argparse
import hashlib
import os
import platform
import sys
import tempfile
import time
import tracemalloc
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
sys.path.insert(0, str(ROOT / "src"))

from gaitdata import GaitModel, trajectory  # noqa: E402
from gaitdata.controller import GaitController, build_compact_table, build_table  # noqa: E402

TICKS = 200_000
RATE_HZ = 1000.0
HOUR_S = 3600.0


def numpy_lookup(table):
    """A bare NumPy interpolation of the table at one (speed, phase): the four leg joints, Hermite x linear."""
    speeds = table.speeds_mps
    points = table.phase_points
    width = 1.0 / points
    y = np.stack([table.angles_deg["hip"], table.angles_deg["knee"]])            # (2, S, P)
    m = np.stack([table.slopes_dpc["hip"], table.slopes_dpc["knee"]]) * width
    joint = np.array([0, 0, 1, 1])
    shift = np.array([0.5, 0.0, 0.5, 0.0])

    def lookup(speed, phase):
        i = min(int(np.searchsorted(speeds, speed, side="right")) - 1, speeds.size - 2)
        w = (speed - speeds[i]) / (speeds[i + 1] - speeds[i])
        u = np.mod(phase + shift, 1.0) * points
        j = np.minimum(u.astype(np.int64), points - 1)
        t = u - j
        k = (j + 1) % points
        h00, h10, h01, h11 = 2 * t**3 - 3 * t**2 + 1, t**3 - 2 * t**2 + t, -2 * t**3 + 3 * t**2, t**3 - t**2
        rows = np.array([i, i + 1])[:, None]
        cubic = h00 * y[joint, rows, j] + h10 * m[joint, rows, j] + h01 * y[joint, rows, k] + h11 * m[joint, rows, k]
        return cubic[0] + w * (cubic[1] - cubic[0])
    return lookup


#: The clock of the controller's rows (``--cpu``: `time.process_time`).
CLOCK = {"clock": time.perf_counter}


def best_per_call(function, calls: int, repeat: int) -> float:
    """Best over ``repeat`` runs of the mean time per call, s."""
    clock = CLOCK["clock"]
    best = float("inf")
    for _ in range(repeat):
        start = clock()
        function()
        best = min(best, (clock() - start) / calls)
    return best


def ticks_of(controller, measured: list):
    """A run of ``controller`` at 1 kHz over the measured speeds (m/s), from a reset at 1.4 m/s."""
    def ticks():
        controller.reset(speed_mps=1.4)
        update = controller.update
        for v in measured:
            update(0.001, speed_mps=v)
    return ticks


def controller_rows(model, repeat: int) -> list[str]:
    start = time.perf_counter()
    table = build_table(model)
    built = time.perf_counter() - start
    rng = np.random.default_rng(0)
    measured = (1.4 + rng.normal(0.0, 0.03, TICKS)).tolist()
    plain = GaitController(table=table)
    limited = GaitController(table=table, max_velocity_dps=400.0, max_accel_dps2=8000.0)
    lookup = numpy_lookup(table)
    phases = rng.uniform(0.0, 1.0, TICKS).tolist()

    def bare():
        for v, p in zip(measured[: TICKS // 10], phases):
            lookup(v, p)

    cost = best_per_call(ticks_of(plain, measured), TICKS, repeat)
    cost_limited = best_per_call(ticks_of(limited, measured), TICKS, repeat)
    cost_numpy = best_per_call(bare, TICKS // 10, repeat)
    return [
        f"table: {table.speeds_mps.size} speeds x {table.phase_points} phases, built in {built:.2f} s",
        f"{'GaitController.update (filter, no limits)':<52} {cost * 1e6:8.2f} us",
        f"{'GaitController.update (filter, motor limits)':<52} {cost_limited * 1e6:8.2f} us",
        f"{'bare numpy interpolation of the same table, 1 point':<52} {cost_numpy * 1e6:8.2f} us",
        f"ratio update / numpy lookup: {cost / cost_numpy:.2f} (with limits {cost_limited / cost_numpy:.2f}); "
        f"target <= 20 us per update",
    ]


def part_rows(table, name: str, repeat: int, ticks: int = 50_000) -> list[str]:
    """Per-part cost of one update (us), each part replayed alone on a recorded run's inputs."""
    from gaitdata.controller.feedforward import motion_rates_of

    rng = np.random.default_rng(0)
    measured = (1.4 + rng.normal(0.0, 0.03, ticks)).tolist()
    limits = {"max_velocity_dps": 400.0, "max_accel_dps2": 8000.0}
    plain, limited = GaitController(table=table), GaitController(table=table, **limits)
    recorded = []
    limited.reset(speed_mps=1.4)
    for v in measured:
        tick = limited.update(0.001, speed_mps=v)
        recorded.append((tick.speed_mps, limited.phase_fraction))
    reader = table.reader()
    read = motion_rates_of(reader)
    targets = [read(v, p, 1.0, 0.1, 0.2, 0.3)[0] for v, p in recorded]
    bands = [reader.envelope_deg(v) for v, _ in recorded]
    limiter = limited._limiter
    tracker = plain._tracker
    distances = np.cumsum(measured).tolist()

    def steps():
        limiter.reset(targets[0])
        for target, (lows, highs) in zip(targets, bands):
            limiter.step(target, 0.001, lows, highs)

    def track():
        tracker.reset(0.0, 1.4)
        for d in distances:
            tracker.update(0.001 * d, 0.001)

    def reads():
        for v, p in recorded:
            read(v, p, 1.0, 0.1, 0.2, 0.3)

    def each(method):
        def run():
            for v, _ in recorded:      # (results dropped: a kept list of lists would time the garbage collector)
                method(v)
        return run

    parts = {
        "update, no limits": ticks_of(plain, measured),
        "update, motor limits": ticks_of(limited, measured),
        "  reader motion_rates (angles + feed-forward)": reads,
        "  reader envelope_deg (limits only)": each(reader.envelope_deg),
        "  reader stride_length_m": each(reader.stride_length_m),
        "  limiter step (limits only)": steps,
        "  tracker update": track,
    }
    cost = {label: best_per_call(function, ticks, repeat) * 1e6 for label, function in parts.items()}
    rest = cost["update, no limits"] - sum(cost[k] for k in parts if k.startswith("  ") and "limits only" not in k)
    rows = [f"{name}: where one tick goes (us per update, each part replayed alone)"]
    rows += [f"{label:<52} {value:8.2f} us" for label, value in cost.items()]
    rows.append(f"{'  the rest of update (inputs, detector, phase, setpoints)':<52} {rest:8.2f} us")
    return rows


def _digest(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()[:12]


def writer_rows(model, repeat: int, directory: Path) -> list[str]:
    import pandas

    def stream():
        return trajectory.plan_trajectory(model, 5 / 3.6, RATE_HZ, duration_s=HOUR_S, stream=True)
    array = stream().collect().to_numpy()
    header = ",".join(trajectory.COLUMNS)
    paths = {name: directory / f"{name}.csv" for name in ("gaitdata", "savetxt", "pandas")}
    cases = {
        "gaitdata": lambda: stream().to_csv(paths["gaitdata"]),
        "savetxt": lambda: np.savetxt(paths["savetxt"], array, fmt="%.6f", delimiter=",", header=header,
                                      comments=""),
        "pandas": lambda: pandas.DataFrame(array, columns=list(trajectory.COLUMNS)).to_csv(
            paths["pandas"], index=False, float_format="%.6f", lineterminator="\n"),
        "npz": lambda: stream().to_npz(directory / "gaitdata.npz"),
    }
    best = dict.fromkeys(cases, float("inf"))
    for _ in range(repeat):   # alternately, so that the machine's load affects all alike
        for name, function in cases.items():
            start = time.perf_counter()
            function()
            best[name] = min(best[name], time.perf_counter() - start)
    same = len({_digest(p) for p in paths.values()}) == 1
    tracemalloc.start()
    stream().to_csv(directory / "traced.csv")
    _, streamed_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    tracemalloc.start()
    trajectory.plan_trajectory(model, 5 / 3.6, RATE_HZ, duration_s=HOUR_S)
    _, memory_peak = tracemalloc.get_traced_memory()
    tracemalloc.stop()
    return [
        f"{'1 h at 1 kHz to CSV, gaitdata (planned + written, streamed)':<60} {best['gaitdata']:7.2f} s",
        f"{'  numpy.savetxt of the same array (written only)':<60} {best['savetxt']:7.2f} s"
        f"   ratio {best['gaitdata'] / best['savetxt']:.2f}",
        f"{'  pandas.DataFrame.to_csv of the same array':<60} {best['pandas']:7.2f} s"
        f"   ratio {best['gaitdata'] / best['pandas']:.2f}",
        f"  the three CSV files byte-identical: {same}",
        f"{'1 h at 1 kHz to .npz, gaitdata (planned + written)':<60} {best['npz']:7.2f} s",
        f"peak traced memory: streamed CSV write {streamed_peak / 2**20:.1f} MiB; the hour planned in memory "
        f"{memory_peak / 2**20:.1f} MiB (array {array.nbytes / 2**20:.1f} MiB)",
    ]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=3, help="runs per measurement (best is reported)")
    parser.add_argument("--skip-csv", action="store_true", help="only the controller")
    parser.add_argument("--cpu", action="store_true", help="CPU time (time.process_time) instead of wall time")
    parser.add_argument("--parts", action="store_true", help="where one update's time goes, part by part")
    parser.add_argument("--compact", action="store_true", help="with --parts: the compact table's too")
    args = parser.parse_args(argv)
    if args.cpu:
        CLOCK["clock"] = time.process_time
    print("gaitdata controller benchmark")
    print(f"machine: {platform.platform()}; {platform.processor() or platform.machine()}; "
          f"{os.cpu_count()} CPUs; Python {platform.python_version()}; numpy {np.__version__}")
    print(f"load average (1 min) before: {os.getloadavg()[0]:.2f}")
    model = GaitModel.load()
    print(f"clock: {'CPU (process_time)' if args.cpu else 'wall (perf_counter)'}")
    for line in controller_rows(model, args.repeat):
        print(line)
    if args.parts:
        tables = [("lookup table", build_table(model))]
        if args.compact:
            tables.append(("compact table", build_compact_table(model)))
        for name, table in tables:
            for line in part_rows(table, name, args.repeat):
                print(line)
    if not args.skip_csv:
        with tempfile.TemporaryDirectory() as directory:
            for line in writer_rows(model, args.repeat, Path(directory)):
                print(line)
    print(f"load average (1 min) after: {os.getloadavg()[0]:.2f}")
    return 0


if __name__ == "__main__":
    sys.exit(main())
