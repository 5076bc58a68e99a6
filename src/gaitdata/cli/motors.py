"""``gaitdata motors``: what each joint's motor needs, in steady state and in every transient."""

from __future__ import annotations

import json
import math
import sys
from pathlib import Path

from .._atomic import atomic_open
from ..errors import InputValueError
from ..parameters import KMH_PER_MPS
from ..scenarios import get_preset
from ..trajectory import read_speed_profile
from ..trajectory.motors import joint_limits
from ..trajectory.output import check_csv_path
from ..trajectory.sizing import MIN_SIZING_RATE_HZ, PHASES, SIZING_RATE_HZ, motor_sizing
from ..trajectory.stop import safe_stop_at
from ._args import add_body_size, add_shoulder_rule, load_model, number, plan_request
from ._motion import Motion, add_motion_options
from ._output import refuse_overwriting_inputs
from ._warnings import flush, say

__all__ = ["add_command"]

#: Columns of the printed table (the CSV and JSON hold every figure).
_PRINTED = (("peak_velocity_dps", "vel peak"), ("rms_velocity_dps", "vel rms"), ("peak_accel_dps2", "acc peak"),
            ("rms_accel_dps2", "acc rms"), ("peak_jerk_dps3", "jerk peak"), ("max_accel_step_dps2", "acc step"),
            ("peak_torque_nm", "torque Nm"), ("peak_power_w", "power W"))


def add_command(subparsers) -> None:
    """Register ``gaitdata motors``."""
    p = subparsers.add_parser(
        "motors", help="motor sizing per joint: peak and RMS velocity, acceleration, jerk (torque, power)",
        description="Plan the motion at the sizing rate (not the output rate, so the figures do not depend on "
                    "it) and print per joint and phase (all, steady, start, stop, blend, standing): peak and RMS "
                    "velocity (deg/s), acceleration (deg/s^2) and jerk of the smooth pieces (deg/s^3), the largest "
                    "acceleration step, and with --inertia-kgm2 the inertial torque (N m) and power (W).",
    )
    what = p.add_mutually_exclusive_group(required=True)
    what.add_argument("--speed", metavar="V", help="constant speed in m/s")
    what.add_argument("--speed-kmh", metavar="K", help="constant speed in km/h")
    what.add_argument("--speed-profile", metavar="FILE.csv", type=Path, help="CSV with time_s and speed_mps")
    what.add_argument("--scenario", metavar="NAME", help="a preset (gaitdata scenario list)")
    what.add_argument("--series", metavar="NAME[,NAME...]",
                      help="RMS torque and duty over a series of runs: presets and/or .xosc files (all their runs)")
    p.add_argument("--duration", metavar="S", help="length in s (default: the profile's or preset's; for a "
                                                   "constant speed 4 strides)")
    p.add_argument("--rate", metavar="HZ", default=str(SIZING_RATE_HZ),
                   help=f"sizing rate in Hz, at least {MIN_SIZING_RATE_HZ:g} (default {SIZING_RATE_HZ:g})")
    add_body_size(p)
    p.add_argument("--shoulder-factor", metavar="F", default=None, help="arm swing x F (default 1.0; a preset's own; "
                                                                         "see --shoulder)")
    add_shoulder_rule(p, default=None, extra="data, or a preset's own")
    p.add_argument("--inertia-kgm2", metavar="[JOINT=]I", action="append",
                   help="moment of inertia the motor drives, kg m^2 (hip, knee, shoulder, knee_left, ...)")
    links = p.add_mutually_exclusive_group()
    links.add_argument("--body-mass-kg", metavar="M",
                       help="torque with gravity and the thigh-shank coupling from de Leva 1996's segment fractions "
                            "x this body mass, lengths from the height (a human's segments)")
    links.add_argument("--segments", metavar="FILE.json", type=Path,
                       help="the mannequin's own links: {thigh|shank|arm: {mass_kg, length_m, com_m, inertia_kgm2}}")
    p.add_argument("--sex", choices=("male", "female"), default="male", help="de Leva's table (default male)")
    p.add_argument("--gear-ratio", metavar="N", help="motor turns per joint turn: motor speed (rpm) and torque")
    p.add_argument("--gear-efficiency", metavar="E", default="1", help="gear efficiency, 0-1 (default 1)")
    p.add_argument("--rest-s", metavar="S", default="0", help="with --series: standing after each run, s (default 0)")
    p.add_argument("--phase", choices=PHASES, help="print only this phase")
    p.add_argument("--out", metavar="FILE.csv|FILE.json", type=Path, help="write every figure (CSV or JSON)")
    p.add_argument("--json", action="store_true", help="print JSON instead of the table")
    add_motion_options(p, limits=False)
    p.add_argument("--max-velocity-dps", metavar="[JOINT=]X", action="append", help="report joints over it")
    p.add_argument("--max-accel-dps2", metavar="[JOINT=]Y", action="append", help="report joints over it")
    p.set_defaults(func=run)


def run(args) -> int:
    """Size, print, write."""
    rate = number(args.rate, "sizing rate", "Hz")
    joint_limits(args.inertia_kgm2, "--inertia-kgm2", "kg m^2")  # checked before planning
    motion = Motion.from_args(args)
    out = None if args.out is None else check_csv_path(args.out, label="--out")
    if out is not None and out.suffix.lower() not in (".csv", ".json"):
        raise InputValueError(f"--out {out}: give a .csv or .json file")
    refuse_overwriting_inputs(args, [("--out", out)])
    model = load_model(args)
    if args.series is not None:
        return _series(args, model, rate, out)
    profile, duration, request, title = _what(args, model, motion)
    dynamics = _dynamics(args, request.height_cm)
    request = request.replace(lead=motion.lead)
    if motion.safe_stop_at_s is not None:
        stop = safe_stop_at(model, profile, motion.safe_stop_at_s, 100.0, duration_s=duration, request=request)
        motion.notes.append(stop.note)
        profile, duration = stop.profile, None
    sizing = motor_sizing(model, profile, duration_s=duration, rate_hz=rate, inertia_kgm2=args.inertia_kgm2,
                          max_velocity_dps=args.max_velocity_dps, max_accel_dps2=args.max_accel_dps2,
                          **dynamics, request=request)
    for line in sizing.violations:
        say(line)
    flush()
    for note in sizing.plan["notes"] + motion.notes:
        print(f"gaitdata: note: {note}", file=sys.stderr)
    note = model.values_note
    if args.json:
        print(json.dumps(_json(sizing, title, note), indent=2, allow_nan=False))
    else:
        _print_table(sizing, title, args.phase)
    if out is not None:
        _write(sizing, out, title, note)
        print(f"wrote {out}", file=sys.stderr)
    return 0


def _json(sizing, title: str, note: str | None) -> dict:
    """The sizing as JSON, with what was sized and, for values that are not a release's, the note saying so."""
    document = dict(sizing.to_json(), what=title)
    if note:
        document["coefficients_values_note"] = note
    return document


def _what(args, model, motion: Motion):
    """The profile, duration, `PlanRequest` and a title for what is sized."""
    request = plan_request(args)
    duration = None if args.duration is None else number(args.duration, "duration", "s")
    if args.scenario is not None:
        preset = get_preset(args.scenario)
        profile, phases = preset.profile()
        # the preset's target and gait, except what was given: an explicit gait, height or shoulder
        given = {name: getattr(args, name) for name in ("height_cm", "shoulder_factor", "shoulder")
                 if getattr(args, name) is not None}
        request = preset.plan_request(gait=None if args.gait == "auto" else args.gait, model=model, request=request,
                                      **given)
        return profile, duration or phases["duration_s"], request, f"preset {preset.name}"
    if args.speed_profile is not None:
        return read_speed_profile(args.speed_profile), duration, request, f"profile {args.speed_profile}"
    speed = number(args.speed if args.speed is not None else args.speed_kmh, "speed", "m/s" if args.speed else "km/h")
    speed = speed if args.speed is not None else speed / KMH_PER_MPS
    if duration is None:
        if motion.shapes_the_run:
            raise InputValueError("--duration S is needed with --start-distance-m / --stop-distance-m / --stop-time-s")
        from ..trajectory import stride_frequency_hz

        duration = 4.0 / stride_frequency_hz(model, speed, request=request)
    profile, duration = motion.profile(speed, duration)
    return profile, duration, request, f"{speed:.4g} m/s ({speed * KMH_PER_MPS:.4g} km/h)"


def _print_table(sizing, title: str, phase: str | None) -> None:
    print(f"motor sizing, {title}, at {sizing.rate_hz:g} Hz (deg/s, deg/s^2, deg/s^3; jerk of the smooth pieces)")
    print(f"{'joint':15} {'phase':9} {'s':>6} " + " ".join(f"{label:>10}" for _, label in _PRINTED))
    for row in sizing.table.rows():
        if phase is not None and row["phase"] != phase:
            continue
        cells = " ".join("         -" if not math.isfinite(row[key]) else f"{row[key]:10.4g}" for key, _ in _PRINTED)
        print(f"{row['joint']:15} {row['phase']:9} {row['duration_s']:6.2f} {cells}")


def _write(sizing, out: Path, title: str, note: str | None) -> None:
    if out.suffix.lower() == ".json":
        data = (json.dumps(_json(sizing, title, note), indent=2, allow_nan=False) + "\n").encode("utf-8")
        with atomic_open(out, "wb") as handle:
            handle.write(data)
        return
    columns = sizing.table.columns
    lines = ([f"# gaitdata: warning: {note}"] if note else []) + [",".join(columns)]
    for row in sizing.table.rows():
        lines.append(",".join(_cell(row[c]) for c in columns))
    with atomic_open(out, "w", newline="", encoding="utf-8") as handle:
        handle.write("\n".join(lines) + "\n")


def _cell(value) -> str:
    if isinstance(value, str):
        return value
    return "" if not math.isfinite(value) else f"{value:.6g}"


def _links(args, height_cm):
    """The links of `--segments` or `--body-mass-kg` (at ``height_cm``), or None."""
    from ..trajectory.dynamics import read_segments, segments_from_anthropometry

    if args.segments is not None:
        return read_segments(args.segments)
    if args.body_mass_kg is None:
        return None
    if height_cm is None:
        raise InputValueError("--body-mass-kg scales the segments to a body height: give --height-cm (a preset or a "
                              "series run gives its target's)")
    return segments_from_anthropometry(float(height_cm) / 100.0, number(args.body_mass_kg, "body mass", "kg"),
                                       sex=args.sex)


def _gear(args) -> dict:
    """``motor_sizing`` options for the gear."""
    out = {}
    if args.gear_ratio is not None:
        out["gear_ratio"] = number(args.gear_ratio, "gear ratio", "")
        out["gear_efficiency"] = number(args.gear_efficiency, "gear efficiency", "")
    return out


def _dynamics(args, height_cm) -> dict:
    """``motor_sizing`` options for the links and the gear."""
    return {"segments": _links(args, height_cm), **_gear(args)}


def _series_runs(args, model) -> list:
    """SeriesRun per preset name or per run of each .xosc file named in --series."""
    from ..trajectory.duty import SeriesRun

    runs = []
    for name in (n.strip() for n in args.series.split(",")):
        if not name:
            continue
        if name.lower().endswith(".xosc"):
            from ..openscenario import read_xosc, xosc_preset

            chosen = [xosc_preset(run, model) for run in read_xosc(Path(name))]
        else:
            chosen = [get_preset(name)]
        for preset in chosen:
            profile, phases = preset.profile()
            options = dict(preset.plan_options(), model_set=args.model_set, extrapolate=args.extrapolate)
            runs.append(SeriesRun(preset.name, profile, phases["duration_s"], options,
                                  _links(args, options["height_cm"])))
    if not runs:
        raise InputValueError(f"--series {args.series!r}: name at least one preset or .xosc file")
    return runs


def _series(args, model, rate: float, out) -> int:
    from ..trajectory.duty import duty_over_runs

    runs = _series_runs(args, model)
    gear = _gear(args)
    series = duty_over_runs(model, runs, rest_s=number(args.rest_s, "rest", "s", allow_zero=True), rate_hz=rate,
                            inertia_kgm2=args.inertia_kgm2, **gear)
    flush()
    document = dict(series.to_json(), what=f"series {args.series}")
    if args.json:
        print(json.dumps(document, indent=2, allow_nan=False))
    else:
        print(f"series of {len(runs)} runs ({', '.join(r.name for r in runs)}), {series.total_s:.2f} s with "
              f"{series.rest_s:g} s standing after each; at {rate:g} Hz")
        print(f"{'joint':15} {'rms N m':>9} {'peak N m':>9} {'motor rms':>10} {'motor peak':>10} {'motor rpm':>10} "
              f"{'duty':>6}")
        for row in series.rows:
            cells = [row[k] for k in ("rms_torque_nm", "peak_torque_nm", "rms_motor_torque_nm",
                                      "peak_motor_torque_nm", "peak_motor_speed_rpm")]
            text = " ".join("         -" if not math.isfinite(c) else f"{c:10.4g}" for c in cells)
            print(f"{row['joint']:15} {text} {row['duty']:6.3f}")
    if out is not None:
        if out.suffix.lower() != ".json":
            raise InputValueError(f"--out {out}: a series is written as .json")
        with atomic_open(out, "wb") as handle:
            handle.write((json.dumps(document, indent=2, allow_nan=False) + "\n").encode("utf-8"))
        print(f"wrote {out}", file=sys.stderr)
    return 0
