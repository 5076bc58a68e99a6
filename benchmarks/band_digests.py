"""Setpoint digests of controller histories, to show what the walk -> run band's slew changes and what it does not.

Run: ``PYTHONPATH=src .venv/bin/python benchmarks/band_digests.py [default|off] > NEW.json`` from the repository
root, and the same with ``PYTHONPATH`` pointing at another checkout's ``src`` (e.g. ``git archive main src``) to
compare: per (table, history) the first 16 hex digits of the sha256 over every tick's `Setpoints` (repr). ``off``
passes ``band_slew=False`` where the controller has it. Tables: the default lookup tables of the adult and the
1.154 m child, the default compact tables of the adult and the child (built once, pickled beside the system's
temporary files). Histories: start to 5 km/h within 1 m, steady, braking at 4 m/s^2; stop and resume; stop without
input; emergency stand; emergency hold with limits; reset mid-run; motor limits; unfiltered noise at 0.8 m/s;
standstill noise; a 1 mm encoder; and one through the band (start to 8 km/h within 1.5 m, braking at 4 m/s^2).
"""

from __future__ import annotations

import hashlib
import inspect
import json
import pickle
import sys
import tempfile
import warnings
from pathlib import Path

import numpy as np

from gaitdata import GaitModel
from gaitdata.controller import GaitController, build_compact_table, build_table
from gaitdata.trajectory.scurves import motion_profile

DT = 0.001
TABLES = Path(tempfile.gettempdir()) / "gaitdata-band-digests-tables.pkl"


def tables() -> dict:
    if TABLES.exists():
        return pickle.loads(TABLES.read_bytes())
    model = GaitModel.load()
    made = {"lookup adult": build_table(model),
            "lookup child 1.154 m": build_table(model, population="child", height_cm=115.4),
            "compact adult": build_compact_table(model, population="adult"),
            "compact child": build_compact_table(model, population="child")}
    TABLES.write_bytes(pickle.dumps(made))
    return made


def _walk(kmh: float, distance_m: float) -> np.ndarray:
    profile, _ = motion_profile(kmh / 3.6, duration_s=5.0, start_distance_m=distance_m, stand_before_s=0.2)
    return np.asarray(profile.speed_at(np.arange(1, 5001) * DT), dtype=float)


def histories() -> dict:
    """Name -> (controller options, commands)."""
    rng = np.random.default_rng(7)
    walk, fast = _walk(5, 1.0), _walk(8, 1.5)
    braking = np.concatenate([walk[:3500], np.maximum(0.0, walk[3499] - 4.0 * DT * np.arange(1, 600))])
    band = np.concatenate([fast[:3500], np.maximum(0.0, fast[3499] - 4.0 * DT * np.arange(1, 700))])
    speeds = [("s", v) for v in walk[:2500]]
    limits = {"max_velocity_dps": 400.0, "max_accel_dps2": 8000.0}
    return {
        "start 5 km/h, steady, braking 4 m/s^2": ({}, [("s", v) for v in braking]),
        "stop, resume": ({}, speeds + [("stop",)] + [("s", walk[2500])] * 800 + [("resume",)]
                         + [("s", walk[2500])] * 1500),
        "stop with no input": ({}, speeds + [("stop",)] + [("n",)] * 1200),
        "emergency stand": ({}, speeds + [("stand",)] + [("n",)] * 500),
        "emergency hold, limits": (limits, speeds + [("hold",)] + [("n",)] * 500),
        "reset mid-run": ({}, speeds[:2000] + [("reset", 1.2)] + [("s", 1.2)] * 1500),
        "limits 300 deg/s, 4000 deg/s^2": ({"max_velocity_dps": 300.0, "max_accel_dps2": 4000.0},
                                           [("s", v) for v in walk]),
        "unfiltered noise 0.03 m/s at 0.8 m/s": ({"speed_filter_hz": None},
                                                 [("s", v) for v in 0.8 + rng.normal(0, 0.03, 3000)]),
        "standstill noise 0.1 m/s": ({}, [("s", v) for v in rng.normal(0, 0.1, 5000)]),
        "encoder 1 mm": ({}, [("d", x) for x in np.round(np.cumsum(walk) * DT * 1000) / 1000]),
        "BAND: start 8 km/h, braking 4 m/s^2": ({}, [("s", v) for v in band]),
    }


def _digest(controller, commands) -> str:
    digest = hashlib.sha256()
    for kind, *args in commands:
        if kind in ("s", "d", "n"):
            value = {"s": {"speed_mps": float(args[0]) if args else None},
                     "d": {"distance_m": float(args[0]) if args else None}, "n": {}}[kind]
            digest.update(repr(tuple(controller.update(DT, **value))).encode())
        elif kind == "stop":
            controller.stop()
        elif kind == "resume":
            controller.resume()
        elif kind in ("stand", "hold"):
            controller.emergency_stop(kind)
        else:
            controller.reset(speed_mps=args[0])
    return digest.hexdigest()[:16]


def main(argv=None) -> int:
    warnings.simplefilter("ignore")
    mode = (sys.argv[1:] if argv is None else argv) or ["default"]
    has_option = "band_slew" in inspect.signature(GaitController).parameters
    out = {}
    for table_name, table in tables().items():
        for name, (options, commands) in histories().items():
            if has_option and mode[0] == "off":
                options = {**options, "band_slew": False}
            out[f"{table_name} | {name}"] = _digest(GaitController(table=table, **options), commands)
    json.dump(out, sys.stdout, indent=0)
    print()
    return 0


if __name__ == "__main__":
    sys.exit(main())
