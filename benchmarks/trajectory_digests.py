"""sha256 of planned setpoints (raw values, CSV, NPZ) of a set of trajectories: is a kernel change byte-identical?

Run ``.venv/bin/python benchmarks/trajectory_digests.py > after.txt`` on the changed tree and on main, and
compare (``diff before.txt after.txt``): constant speeds (walking, inside the walk -> run band),
varying walk/run profiles (a sine, a fast and a slow crossing of the band), starts and stops
(adult, child), other options (shoulder factor, paper shoulder, yi2013, smootherstep, linear,
cadence and amplitude factors, run only, body size), `plan_angles` at random phases and speeds, a
streamed profile and, unless ``--quick``, the speed benchmark's hours (varying and constant).
Run both in the same checkout (e.g. main's commit checked out in your worktree before the change):
the NPZ metadata records the coefficient file's path, so another directory changes the NPZ digests.
"""

import hashlib
import io
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))

from gaitdata import GaitModel, trajectory  # noqa: E402
from gaitdata.trajectory.scurves import motion_profile, ramp_profile  # noqa: E402

model = GaitModel.load()
RATE = 1000.0
quick = "--quick" in sys.argv


def digest(traj, name, files=True):
    values = traj.to_numpy().T if isinstance(traj, trajectory.Trajectory) else np.asarray(traj)  # (9, n) rows
    out = {"raw": hashlib.sha256(np.ascontiguousarray(values).tobytes()).hexdigest()}
    if files:
        buf = io.StringIO()
        traj.to_csv(buf)
        out["csv"] = hashlib.sha256(buf.getvalue().encode()).hexdigest()
        b = io.BytesIO()
        traj.to_npz(b)
        out["npz"] = hashlib.sha256(b.getvalue()).hexdigest()
    print(name, *(f"{k}={v[:16]}" for k, v in out.items()), flush=True)


t = np.linspace(0.0, 200.0, 201)
sine = (t, 2.75 + 1.75 * np.sin(t / 7.0))
cases = {
    "constant_5kmh": lambda: trajectory.plan_trajectory(model, 5 / 3.6, RATE, duration_s=30.0),
    "constant_band_2.1": lambda: trajectory.plan_trajectory(model, 2.1, RATE, duration_s=10.0),
    "varying_sine_200s": lambda: trajectory.plan_trajectory(model, sine, RATE),
    "fast_crossing": lambda: trajectory.plan_trajectory(model, ramp_profile(4.0, distance_m=2.0, start_speed_mps=1.2,
                                                                            hold_s=3.0), RATE),
    "slow_crossing": lambda: trajectory.plan_trajectory(model, ([0, 5, 25, 30], [1.5, 1.5, 3.5, 3.5]), RATE),
    "start_stop_5kmh": lambda: trajectory.plan_trajectory(
        model, motion_profile(5 / 3.6, duration_s=20.0, start_distance_m=1.0, stop_distance_m=1.0,
                              stand_before_s=1.0, stand_after_s=1.0)[0], RATE),
    "start_stop_8kmh": lambda: trajectory.plan_trajectory(
        model, motion_profile(8 / 3.6, duration_s=15.0, start_distance_m=1.5, stop_distance_m=2.0)[0], RATE),
    "child_start_stop": lambda: trajectory.plan_trajectory(
        model, motion_profile(5 / 3.6, duration_s=15.0, start_distance_m=1.0, stop_distance_m=1.0)[0], RATE,
        population="child", height_cm=115),
    "child_varying": lambda: trajectory.plan_trajectory(model, (t[:61], 1.8 + 1.2 * np.sin(t[:61] / 5.0)), RATE,
                                                        population="child", height_cm=108),
    "factor_0.5_lead_right": lambda: trajectory.plan_trajectory(model, sine, 500.0, duration_s=60.0,
                                                                shoulder_factor=0.5, lead="right"),
    "paper_shoulder": lambda: trajectory.plan_trajectory(model, sine, 500.0, duration_s=60.0, shoulder="paper"),
    "yi2013": lambda: trajectory.plan_trajectory(model, (t[:61], 1.4 + 0.6 * np.sin(t[:61] / 5.0)), RATE,
                                                 model_set="yi2013", gait="walk"),
    "smootherstep": lambda: trajectory.plan_trajectory(model, sine, 500.0, duration_s=60.0, method="smootherstep"),
    "linear": lambda: trajectory.plan_trajectory(model, sine, 500.0, duration_s=60.0, method="linear"),
    "cadence_amplitude": lambda: trajectory.plan_trajectory(model, sine, 500.0, duration_s=60.0, cadence_factor=0.8,
                                                            amplitude_factor=0.7, start_phase=0.3),
    "run_only": lambda: trajectory.plan_trajectory(model, (t[:31], 3.5 + 0.5 * np.sin(t[:31])), RATE, gait="run"),
    "height_150": lambda: trajectory.plan_trajectory(model, sine, 500.0, duration_s=60.0, height_cm=150),
}
for name, make in cases.items():
    digest(make(), name)

rng = np.random.default_rng(7)
plan = trajectory.plan_speed_grid(model, [0.0, 4.5], intervals=[(0.0, 4.5)])
phases, speeds = rng.uniform(-3, 3, 200_000), rng.uniform(0, 4.5, 200_000)
angles = trajectory.plan_angles(plan, phases, speeds)
digest(np.stack([angles[k] for k in sorted(angles)]), "plan_angles_random", files=False)
angles = trajectory.plan_angles(plan, phases, np.sort(speeds), shoulder_factor=0.7)
digest(np.stack([angles[k] for k in sorted(angles)]), "plan_angles_sorted_f0.7", files=False)
stream = trajectory.plan_trajectory(model, sine, RATE, stream=True)
h = hashlib.sha256()
for block in stream.blocks():
    h.update(np.ascontiguousarray(block).tobytes())
print("stream_sine", h.hexdigest()[:16])
if not quick:
    tt = np.linspace(0.0, 3600.0, 3601)
    hour = trajectory.plan_trajectory(model, (tt, 2.75 + 1.75 * np.sin(tt / 7.0)), RATE)
    digest(hour, "varying_hour", files=False)
    hour = trajectory.plan_trajectory(model, 5 / 3.6, RATE, duration_s=3600.0)
    digest(hour, "constant_hour", files=False)
