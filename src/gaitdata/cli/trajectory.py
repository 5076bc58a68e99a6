"""``gaitdata trajectory``: joint-angle setpoints as CSV."""

from __future__ import annotations

import sys
import time
from pathlib import Path

from ..errors import InputValueError
from ..parameters import KMH_PER_MPS
from ..trajectory import (
    COLUMNS,
    METHODS,
    SpeedProfile,
    check_shoulder_factor,
    read_speed_profile,
)
from ..trajectory.output import check_csv_path
from ._args import (
    add_band_window,
    add_body_size,
    add_run_length,
    add_shapes,
    add_shoulder_rule,
    load_model,
    number,
    plan_request,
)
from ._motion import Motion, add_motion_options
from ._output import (
    add_output_options,
    output_options,
    refuse_overwriting_inputs,
    setpoint_outputs,
    write_output,
    writes_a_trace,
)
from ._warnings import flush, say

__all__ = ["add_command"]


def add_command(subparsers) -> None:
    """Register ``gaitdata trajectory``."""
    p = subparsers.add_parser(
        "trajectory", help="joint-angle setpoints (CSV) at a speed or for a speed profile",
        description="Plan hip, knee and shoulder setpoints for a mannequin; write CSV with columns "
                    + ", ".join(COLUMNS) + " (flexion positive; hip as thigh angle to the vertical).",
    )
    speed = p.add_mutually_exclusive_group(required=True)
    speed.add_argument("--speed", metavar="V", help="constant speed in m/s (0 stands)")
    speed.add_argument("--speed-kmh", metavar="K", help="constant speed in km/h")
    speed.add_argument("--speed-profile", metavar="FILE.csv", type=Path,
                       help="CSV with columns time_s and speed_mps (or speed_kmh), smooth between rows")
    add_run_length(p)
    p.add_argument("--rate", metavar="HZ", required=True, help="setpoint rate in Hz")
    add_body_size(p)
    p.add_argument("--shoulder-factor", metavar="F", default="1.0",
                   help="arm swing x F, 0 <= F <= 1.5 (default 1.0): about the arm's cycle mean with --shoulder "
                        "data, shoulder = F x opposite hip with --shoulder paper (0 = arms still at 0 deg)")
    add_shoulder_rule(p)
    p.add_argument("--method", choices=METHODS[:2], default="template",
                   help="template warp (default) or quintic smootherstep through the extrema")
    add_shapes(p)
    add_band_window(p)
    p.add_argument("--out", metavar="FILE.csv", type=Path, help="write here (atomically); default: stdout")
    add_motion_options(p)
    add_output_options(p)
    p.set_defaults(func=run)


def run(args) -> int:
    """Plan, check motor limits, write the CSV (or stdout), print notes."""
    if args.speed_profile is not None:
        profile = read_speed_profile(args.speed_profile)
    elif args.speed is not None:
        profile = number(args.speed, "speed", "m/s", allow_zero=True)
    else:
        profile = number(args.speed_kmh, "speed", "km/h", allow_zero=True) / KMH_PER_MPS
    duration = None if args.duration is None else number(args.duration, "duration", "s")
    if duration is None and not isinstance(profile, SpeedProfile):
        raise InputValueError("--duration S is needed with --speed or --speed-kmh")
    rate = number(args.rate, "rate", "Hz")
    motion = Motion.from_args(args)
    profile, duration = motion.profile(profile, duration)
    factor = check_shoulder_factor(args.shoulder_factor)
    out = None if args.out is None else check_csv_path(args.out, label="--out")
    refuse_overwriting_inputs(args, setpoint_outputs(args))
    written = output_options(args)
    model = load_model(args)
    start = time.perf_counter()
    request = plan_request(args, shoulder_factor=factor)
    # a trace needs the whole run (the skeleton's rates); setpoints are planned block by block as written
    trajectory = motion.plan(model, profile, rate, duration_s=duration, stream=not writes_a_trace(args),
                             request=request)
    for line in motion.warnings:
        say(line)
    flush()  # the plan is made: its warnings come before the output
    body = []
    write_output(args, trajectory, written, height_m=lambda: _skeleton_height(model, request, body))
    info = trajectory.plan
    for note in info["notes"] + motion.notes + body:  # always, wherever the output goes
        print(f"gaitdata: note: {note}", file=sys.stderr)
    elapsed = time.perf_counter() - start
    if out is None:
        return 0
    used = info["gaits_used"]
    legs = sorted({round(info["leg_length_m"][g], 4) for g in used or info["leg_length_m"]})
    print(f"wrote {args.out}: {len(trajectory)} samples at {rate:g} Hz, "
          f"{info['model_set']} {info['population']} "
          f"{'/'.join(used) or 'standing'}, leg length " + ", ".join(f"{v:.3f}" for v in legs)
          + f" m (planned and written in {elapsed:.2f} s)")
    return 0


def _skeleton_height(model, request, notes: list) -> float:
    """The OSI skeleton's height, m (`body_height_m`); a note says where it comes from."""
    from ..trajectory.body import body_height_m

    height, how = body_height_m(model, request)
    notes.append(f"OSI trace: the pedestrian's height {how}; its bones by the stated segment proportions")
    return height
