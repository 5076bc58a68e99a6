"""sha256 of `GaitController` setpoints over many histories: is a change of the controller's hot path bit-identical?

Run ``.venv/bin/python benchmarks/controller_digests.py > after.txt`` on the changed tree and on the
commit before it, and compare (``diff before.txt after.txt``). Each line is one history (or one
set of reader reads) and the sha256 of every field of every `Setpoints` it returned, as float64
bytes (the booleans as 0 / 1):

- tables: the default lookup table and compact table of the default adult and of the 1.154 m
  child (``--cache PATH`` pickles the four tables there, so that a second run does not build them);
- motor limits off, and on (400 deg/s, 8000 deg/s^2 for every joint; and a per-pair mapping);
- histories: a start to 5 km/h with a stop on the carrier, a start to 8 km/h (through the walk ->
  run band) and back to standing, a braking from 8 km/h at 4 m/s^2, a noisy steady walk, a
  noisy standstill, an encoder (distance input) start, `stop` then `resume`, `stop` without input, an
  emergency ``hold`` and ``stand`` mid-stride, `reset` at a speed and a phase mid-history, a sweep
  of slow speeds below ``v_lo`` (the compact table's amplitude formula), a fault (a speed jump);
- the readers' own ``motion``, ``angles``, ``envelope_deg``, ``stride_length_m`` at random
  (speed, phase) points, at every speed node and just below and above each.

It prints figures, never asserts; the per-history CPU time is printed at the end (``--times``).
"""

from __future__ import annotations

import argparse
import hashlib
import pickle
import struct
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from gaitdata import GaitModel  # noqa: E402
from gaitdata.controller import GaitController, build_compact_table, build_table  # noqa: E402
from gaitdata.trajectory.scurves import motion_profile  # noqa: E402

DT = 0.001
CHILD_CM = 115.4


def tables(cache: Path | None) -> dict:
    """The four tables (built, or read from ``cache``)."""
    if cache is not None and cache.exists():
        return pickle.loads(cache.read_bytes())
    model = GaitModel.load()
    built = {
        "lookup_adult": build_table(model),
        "lookup_child": build_table(model, population="child", height_cm=CHILD_CM),
        "compact_adult": build_compact_table(model, population="adult"),
        "compact_child": build_compact_table(model, population="child", height_cm=CHILD_CM),
    }
    if cache is not None:
        cache.write_bytes(pickle.dumps(built))
    return built


def _hash_ticks(ticks) -> str:
    digest = hashlib.sha256()
    for tick in ticks:
        digest.update(struct.pack(f"{len(tick)}d", *(float(value) for value in tick)))
    return digest.hexdigest()[:16]


def _feed(controller, speeds=None, distances=None) -> list:
    update = controller.update
    if speeds is not None:
        return [update(DT, speed_mps=float(v)) for v in speeds]
    return [update(DT, distance_m=float(d)) for d in distances]


def _profile(speed_mps: float, duration_s: float, **options) -> np.ndarray:
    profile, _ = motion_profile(speed_mps, duration_s=duration_s, **options)
    return profile.speed_at(np.arange(1, int(round(duration_s / DT)) + 1) * DT)


def histories() -> dict:
    """Name -> function(controller) returning the list of setpoints of one history."""
    rng = np.random.default_rng(20)
    walk = _profile(5 / 3.6, 12.0, start_distance_m=1.0, stop_distance_m=1.0, stand_before_s=0.3, stand_after_s=0.5)
    run = _profile(8 / 3.6, 10.0, start_distance_m=1.5, stop_distance_m=2.0, stand_after_s=0.3)
    t = np.arange(1, 3001) * DT
    brake = np.clip(8 / 3.6 - 4.0 * (t - 0.3), 0.0, 8 / 3.6)          # 4 m/s^2 from 8 km/h, after 0.3 s
    cross = np.clip(1.2 + 4.0 * (t - 0.3), 1.2, 4.0)                    # 1.2 -> 4 m/s at 4 m/s^2
    noisy = 1.4 + rng.normal(0.0, 0.03, 6000)
    still = rng.normal(0.0, 0.004, 3000)
    encoder = np.floor(np.cumsum(_profile(5 / 3.6, 6.0, start_distance_m=1.0, stand_before_s=0.3)) * DT * 1000.0) / 1000
    slow = np.concatenate([np.linspace(0.0, 0.6, 3000), np.linspace(0.6, 0.0, 3000)])

    def fed(speeds=None, distances=None):
        return lambda c: _feed(c, speeds=speeds, distances=distances)

    def stop_resume(c):
        ticks = _feed(c, speeds=walk[:5000])
        c.stop()
        ticks += _feed(c, speeds=walk[5000:5400])
        c.resume()
        ticks += _feed(c, speeds=walk[5400:8000])
        c.stop(stop_time_s=0.8)
        ticks += [c.update(DT) for _ in range(1500)]
        return ticks

    def emergency(mode):
        def run_it(c):
            ticks = _feed(c, speeds=walk[:4321])
            c.emergency_stop(mode)
            ticks += _feed(c, speeds=walk[4321:6000])
            return ticks
        return run_it

    def resets(c):
        ticks = [c.reset(speed_mps=1.4)] + _feed(c, speeds=noisy[:2000])
        ticks.append(c.reset(speed_mps=1.9, phase=0.37))
        ticks += _feed(c, speeds=1.9 + 0.0 * noisy[:2000])
        ticks.append(c.reset())
        ticks += _feed(c, speeds=walk[:3000])
        return ticks

    def fault(c):
        ticks = [c.reset(speed_mps=1.4)] + _feed(c, speeds=noisy[:1500])
        ticks += _feed(c, speeds=[3.5] + list(noisy[1500:2500]))
        return ticks

    cases = {
        "walk_start_stop": fed(walk),
        "run_start_stop": fed(run),
        "noisy_walk": lambda c: [c.reset(speed_mps=1.4)] + _feed(c, speeds=noisy),
        "noisy_standstill": fed(still),
        "encoder_start": fed(distances=encoder),
        "slow_below_vlo": fed(slow),
        "stop_resume": stop_resume,
        "emergency_hold": emergency("hold"),
        "emergency_stand": emergency("stand"),
        "resets": resets,
        "fault": fault,
    }
    cases["brake_8kmh_4mps2"] = lambda c: (c.reset(speed_mps=8 / 3.6), _feed(c, speeds=brake))[1]
    cases["band_crossing"] = lambda c: (c.reset(speed_mps=1.2), _feed(c, speeds=cross))[1]
    return cases


def reader_rows(name: str, table) -> list[str]:
    """The reader's own reads at random points, at the nodes and beside them."""
    reader = table.reader()
    rng = np.random.default_rng(7)
    top = reader.top_speed_mps
    nodes = np.asarray(table.speeds_mps, dtype=float)
    speeds = np.concatenate([rng.uniform(0.0, top, 3000), nodes, np.nextafter(nodes, -1.0).clip(0.0, top),
                             np.nextafter(nodes, 10.0).clip(0.0, top)])
    phases = np.concatenate([rng.uniform(-3.0, 3.0, 3000), rng.uniform(0.0, 1.0, 3 * nodes.size)])
    phases[:8] = (0.0, 0.5, 1.0 - 1e-17, 0.9999999999999999, 0.25, 1.0, 2.0, -0.5)
    motion, angles, other = [], [], []
    for v, p in zip(speeds.tolist(), phases.tolist()):
        m = reader.motion(v, p)
        motion.append([x for column in m for x in column])
        angles.append(reader.angles(v, p))
        low, high = reader.envelope_deg(v)
        other.append([*low, *high, reader.stride_length_m(v), reader.stride_frequency_hz(v)])
    return [f"{name} reader.motion {_hash_ticks(motion)}", f"{name} reader.angles {_hash_ticks(angles)}",
            f"{name} reader.envelope+stride {_hash_ticks(other)}"]


def main(argv=None) -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--cache", type=Path, help="pickle of the four tables (written if missing)")
    parser.add_argument("--times", action="store_true", help="print the histories' CPU time per tick")
    parser.add_argument("--only", nargs="*", default=None, help="tables to run (lookup_adult, ..., compact_child)")
    args = parser.parse_args(argv)
    built = tables(args.cache)
    limits = {
        "plain": {},
        "limits": {"max_velocity_dps": 400.0, "max_accel_dps2": 8000.0},
        "pairs": {"max_velocity_dps": {"hip": 300.0, "knee": 500.0, "shoulder": 250.0},
                  "max_accel_dps2": {"hip": 6000.0, "knee": 12000.0}},
    }
    cases = histories()
    spent = {}
    for table_name, table in built.items():
        if args.only is not None and table_name not in args.only:
            continue
        for line in reader_rows(table_name, table):
            print(line, flush=True)
        for limit_name, options in limits.items():
            for case_name, case in cases.items():
                controller = GaitController(table=table, **options)
                start = time.process_time()
                ticks = case(controller)
                spent[(table_name, limit_name, case_name)] = (time.process_time() - start, len(ticks))
                print(f"{table_name} {limit_name} {case_name} n={len(ticks)} {_hash_ticks(ticks)}", flush=True)
    if args.times:
        total = sum(t for t, _ in spent.values())
        count = sum(n for _, n in spent.values())
        print(f"# CPU {total:.2f} s over {count} ticks: {1e6 * total / count:.2f} us per tick (incl. hashing)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
