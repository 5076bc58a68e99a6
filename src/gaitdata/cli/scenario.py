"""``gaitdata scenario``: test presets (list, show, run), OpenSCENARIO runs (from-xosc), recorded runs (check)."""

from __future__ import annotations

import dataclasses
import json
import re
import sys
import time
import warnings
from pathlib import Path

from ..errors import InputValueError
from ..exports.osi_trace import require_trace_writer, trace_format
from ..parameters import GAIT_CHOICES
from ..scenarios import (
    ScenarioRun,
    check_run,
    gait_note,
    get_preset,
    preset_gait,
    presets,
    run_preset,
    steady_parameters,
)
from ..trajectory.output import check_csv_path
from ._args import (
    add_band_window,
    add_coefficient_file,
    add_extrapolate,
    add_run_length,
    add_shapes,
    add_size,
    body_size,
    load_model,
    number,
    run_length,
)
from ._motion import Motion, add_motion_options
from ._output import (
    add_output_options,
    output_options,
    output_suffix,
    refuse_overwriting_inputs,
    setpoint_outputs,
    write_output,
)
from ._warnings import flush, say

__all__ = ["add_command"]


def add_command(subparsers) -> None:
    """Register ``gaitdata scenario list|show|run|from-xosc|check``."""
    p = subparsers.add_parser(
        "scenario", help="test scenario presets (Euro NCAP, FMVSS No. 127): list, show, run",
        description="Presets of the pedestrian-target tests, their numbers read from the protocols "
                    "(data/raw/protocols; packaged as gaitdata-scenarios.json). Each preset's notes say "
                    "what the protocol fixes and what gaitdata chose.",
    )
    sub = p.add_subparsers(dest="scenario_command", required=True, metavar="ACTION")
    listing = sub.add_parser("list", help="every preset, one line each")
    listing.add_argument("--json", action="store_true", help="print as JSON")
    listing.set_defaults(func=_list)
    show = sub.add_parser("show", help="one preset: its numbers, sources and notes")
    show.add_argument("name", metavar="NAME", help="preset id, protocol code or alias (e.g. CPNC)")
    show.set_defaults(func=_show)
    run = sub.add_parser("run", help="plan a preset's setpoints (CSV, npz or an OSI trace)")
    run.add_argument("name", metavar="NAME", help="preset id, protocol code or alias (e.g. euroncap-cpna, CPFA)")
    run.add_argument("--rate", metavar="HZ", default="1000", help="setpoint rate in Hz (default 1000)")
    run.add_argument("--out", metavar="FILE.csv", type=Path, help="write here (atomically); default: stdout")
    run.add_argument("--gait", choices=GAIT_CHOICES[1:],
                     help="an explicit gait instead of the model's (labelled in the notes)")
    add_size(run, instead=" instead of the preset's target (the notes say so; the population stays the preset's)")
    add_run_length(run, steady=True)
    add_extrapolate(run)
    add_coefficient_file(run)
    run.add_argument("--check", action="store_true", help="print the acceptance checks of the run (JSON) to stderr")
    run.add_argument("--osi-trace", metavar="FILE.osi", type=Path,
                     help="also write the run as an ASAM OSI binary trace of GroundTruth messages (the pedestrian "
                          "and its skeleton; needs the 'osi' extra); a FILE.mcap as MCAP (the 'mcap' extra)")
    run.add_argument("--osi-rate", metavar="HZ",
                     help="with --osi-trace: messages per second (must divide --rate; default every sample)")
    add_band_window(run)
    add_shapes(run)
    add_motion_options(run, start_stop=False)
    add_output_options(run)
    run.set_defaults(func=_run)
    _add_from_xosc(sub)
    _add_check(sub)


#: Exit status of `scenario check` when a requirement fails (0: every requirement passes).
CHECK_FAILED_STATUS = 3


def _add_check(sub) -> None:
    check = sub.add_parser(
        "check", help="check a recorded run (CSV or MDF4) against a preset or an OpenSCENARIO run",
        description="Read a measured run (the carrier's speed or distance and the joints' angles; CSV, or MDF4 with "
                    "pip install 'gaitdata[mdf]') and give pass/fail per requirement with the number measured: speed "
                    "reached within the distance and held within the tolerance, legs start and stop with the carrier, "
                    "arms or legs still where the scenario says, each joint against the plan (RMSE, largest error). "
                    f"Exit status 0 when every requirement passes, {CHECK_FAILED_STATUS} when one fails.")
    check.add_argument("log", metavar="LOG", type=Path, help="the recorded run (.csv, .mf4)")
    what = check.add_mutually_exclusive_group(required=True)
    what.add_argument("--scenario", metavar="NAME", help="a preset (gaitdata scenario list)")
    what.add_argument("--xosc", metavar="FILE.xosc", type=Path, help="an OpenSCENARIO file (see --run)")
    check.add_argument("--run", metavar="N", default="1", help="with --xosc: the run's number (default 1)")
    check.add_argument("--channel", metavar="OURS=THEIRS", action="append",
                       help="the log's name for a channel (time_s, speed_mps, speed_kmh, distance_m, "
                            "hip_left_deg, ...)")
    check.add_argument("--channel-map", metavar="FILE.json", type=Path, help="a JSON object OURS -> THEIRS")
    check.add_argument("--tolerance-kmh", metavar="X", help="speed tolerance (default: the scenario's, else 0.4)")
    check.add_argument("--speed-filter-hz", metavar="HZ|off", default="1.5",
                       help="the controller's speed filter for the plan, as the mannequin ran (default 1.5; off)")
    check.add_argument("--json", action="store_true", help="print the verdict as JSON")
    check.add_argument("--out", metavar="FILE.json", type=Path, help="write the verdict (JSON)")
    check.add_argument("--html", metavar="FILE.html", type=Path, help="write the verdict page with its figure")
    add_coefficient_file(check)
    check.set_defaults(func=_check)


def _check_scenario(args, model):
    if args.scenario is not None:
        return get_preset(args.scenario)
    from ..openscenario import read_xosc, xosc_preset

    runs = read_xosc(args.xosc)
    index = int(number(args.run, "run", ""))
    if index != number(args.run, "run", "") or not 1 <= index <= len(runs):
        raise InputValueError(f"--run {args.run}: {args.xosc} has runs 1 to {len(runs)}")
    return xosc_preset(runs[index - 1], model)


def _check(args) -> int:
    from ..runcheck import check_recorded_run, read_run_log, verdict_document, write_verdict_html, write_verdict_json

    entries = list(args.channel or [])
    if args.channel_map is not None:
        try:
            mapping = json.loads(args.channel_map.read_text(encoding="utf-8"))
        except (OSError, ValueError) as exc:
            raise InputValueError(f"--channel-map {args.channel_map}: {str(exc).splitlines()[0]}") from None
        if not isinstance(mapping, dict):
            raise InputValueError(f"--channel-map {args.channel_map}: give a JSON object OURS -> THEIRS")
        entries = [f"{k}={v}" for k, v in mapping.items()] + entries
    tolerance = None if args.tolerance_kmh is None else number(args.tolerance_kmh, "tolerance", "km/h")
    speed_filter = None if args.speed_filter_hz.strip().lower() == "off" else \
        number(args.speed_filter_hz, "speed filter", "Hz")
    model = load_model(args)
    preset = _check_scenario(args, model)
    log = read_run_log(args.log, channels=entries or None)
    verdict = check_recorded_run(log, preset, model=model, tolerance_kmh=tolerance, speed_filter_hz=speed_filter)
    document = verdict_document(verdict, model=model, log_source=log.source)
    if args.out is not None:
        write_verdict_json(args.out, document)
    if args.html is not None:
        write_verdict_html(args.html, verdict, document)
    if args.json:
        print(json.dumps(document, indent=2, sort_keys=True, allow_nan=False))
    else:
        print(f"{preset.name}: {'PASS' if verdict.passed else 'FAIL'} ({log.source})")
        for r in verdict.requirements:
            measured = "-" if r.measured is None else f"{r.measured:.4g}"
            limit = "-" if r.limit is None else f"{r.limit:.4g}"
            print(f"  {'pass' if r.passed else 'FAIL'}  {r.id:22} {measured:>9} / {limit:<7} {r.unit:5} {r.requirement}"
                  + (f" ({r.note})" if r.note else ""))
    for note in verdict.notes:
        print(f"gaitdata: note: {note}", file=sys.stderr)
    return 0 if verdict.passed else CHECK_FAILED_STATUS


def _add_from_xosc(sub) -> None:
    xosc = sub.add_parser(
        "from-xosc", help="the runs of an OpenSCENARIO file (Euro NCAP as published): list, or plan each",
        description="Read an OpenSCENARIO 1.x file (a base scenario, or a parameter variation with its base "
                    "scenario), expand its deterministic distributions into the concrete runs, and for each run "
                    "read the pedestrian's catalog entry and height, final speed, distance to reach it and path "
                    "length from the structure of its actions. Needs defusedxml (pip install 'gaitdata[xosc]').")
    xosc.add_argument("file", metavar="FILE.xosc", type=Path, help="the OpenSCENARIO file")
    xosc.add_argument("--json", action="store_true", help="print the runs as JSON")
    xosc.add_argument("--out", metavar="DIR", type=Path,
                      help="plan every run as a preset is planned and write its setpoints to DIR/<run>.csv "
                           "(.npz, .osi, .mcap with --format)")
    xosc.add_argument("--rate", metavar="HZ", default="1000", help="setpoint rate for --out, Hz (default 1000)")
    # a lab's mannequin and track: the runs as the file gives them, for this body and this steady length
    add_size(xosc, instead=" instead of each run's pedestrian, for --out (its notes in the metadata say so; the "
                           "population stays the run's)")
    add_run_length(xosc, steady=True)
    add_coefficient_file(xosc)
    add_output_options(xosc)
    xosc.set_defaults(func=_from_xosc)


def _from_xosc(args) -> int:
    from ..openscenario import read_xosc, xosc_preset

    rate = number(args.rate, "rate", "Hz")
    if args.out is not None and not args.out.is_dir():
        raise InputValueError(f"--out {args.out}: give an existing directory")
    given = [f"--{name.replace('_', '-')}" for name in _OUTPUT_FIELDS if getattr(args, name, None)]
    given += [f"--{name.replace('_', '-')}" for name in _PLANNED_FIELDS if getattr(args, name, None) is not None]
    length, size = run_length(args), body_size(args)
    if args.out is None and given:
        raise InputValueError(f"{', '.join(given)} shape{'s' * (len(given) == 1)} the files --out DIR writes; "
                              "give --out DIR")
    written = None if args.out is None else output_options(args, to_file=True)
    runs = read_xosc(args.file)
    model = load_model(args)
    rows, planned = [], []
    for run in runs:
        preset = xosc_preset(run, model)
        planned.append(preset)
        rows.append(dict(run.to_json(), population=preset.target_class))
    if args.out is not None:
        _write_runs(args, model, [preset.with_length(**length).resized(model, **size) for preset in planned],
                    written, rate)
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"{len(rows)} run{'s' * (len(rows) != 1)} of {args.file}"
          + (f" (base scenario {runs[0].scenario.name})" if runs[0].scenario != runs[0].file.resolve() else ""))
    print(f"{'run':22} {'protocol':9} {'target':12} {'height':>7} {'km/h':>6} {'reach':>8} {'path':>8}  assigned")
    for row in rows:
        reach = "-" if row["reach_distance_m"] is None else f"{row['reach_distance_m']:.4g} m"
        path = "-" if row["path_length_m"] is None else f"{row['path_length_m']:.4g} m"
        height = "-" if row["height_m"] is None else f"{row['height_m']:.4g} m"
        assigned = ", ".join(f"{k}={v}" for k, v in row["assigned"].items())
        print(f"{row['run']:22} {row['protocol_id'] or '-':9} {row['target']:12} {height:>7} "
              f"{row['speed_kmh']:6.3g} {reach:>8} {path:>8}  {assigned}")
    for note in dict.fromkeys(n for row in rows for n in row["notes"]):
        print(f"gaitdata: note: {note}", file=sys.stderr)
    return 0


#: The output options (`add_output_options`), by their argument names.
_OUTPUT_FIELDS = ("format", "units", "derivatives", "joint_map", "osi_bones", "metadata")
#: What only the planned runs use (`add_size`, `add_run_length`): the listing is the file's.
_PLANNED_FIELDS = ("height_cm", "leg_length_m", "steady_m", "duration")


def _write_runs(args, model, planned, written, rate: float) -> None:
    """Plan every run (a `Preset` each) and write it to ``--out DIR/<run>.<suffix>`` with the output options."""
    outputs = [(run.name, args.out / (re.sub(r"[^A-Za-z0-9_.-]+", "-", run.name) + output_suffix(args)))
               for run in planned]
    refuse_overwriting_inputs(args, [pair for _, path in outputs for pair in setpoint_outputs(args, out=path)])
    for preset, (name, path) in zip(planned, outputs):
        with warnings.catch_warnings(record=True) as caught:
            warnings.simplefilter("always")
            trajectory = run_preset(model, preset, rate_hz=rate).trajectory
        for line in dict.fromkeys(str(w.message) for w in caught):
            say(f"{name}: {line}")
        flush()
        # each run's notes (the file's choices, and a size or length given here) go into the metadata, as in `run`
        noted = dataclasses.replace(written, options=dict(written.options, scenario_notes=list(preset.notes)))
        write_output(args, trajectory, noted, out=path, height_m=preset.height_m)
        print(f"wrote {path}: {len(trajectory)} samples at {rate:g} Hz", file=sys.stderr)


def _list(args) -> int:
    model = load_model(_quiet_args())
    rows = []
    for preset in presets():
        rows.append({"name": preset.name, "aliases": list(preset.aliases), "target": preset.target_class,
                     "height_m": preset.height_m, "speed_kmh": preset.speed_kmh,
                     "acceleration_distance_m": preset.acceleration_distance_m, "steady_s": preset.steady_s,
                     "duration_s": preset.duration_s, "arms": "still" if preset.shoulder_factor == 0 else "swing",
                     "gait": "stands" if not preset.moving else ("runs" if preset_gait(model, preset) == "run"
                                                                 else "walks"),
                     "protocol_gait_word": preset.protocol_gait_word})
    if args.json:
        print(json.dumps(rows, indent=2))
        return 0
    print(f"{'preset':30} {'code':12} {'target':6} {'height':>6} {'km/h':>5} {'reach':>6} {'steady':>7} "
          f"{'total':>6}  arms   gait")
    for row in rows:
        reach = "-" if row["acceleration_distance_m"] is None else f"{row['acceleration_distance_m']:g} m"
        print(f"{row['name']:30} {'/'.join(row['aliases']):12} {row['target']:6} {row['height_m']:5.3g}m "
              f"{row['speed_kmh']:5.3g} {reach:>6} {row['steady_s']:6.2f}s {row['duration_s']:5.2f}s  "
              f"{row['arms']:6} {row['gait']}" + (f" (protocol: {row['protocol_gait_word']})"
                                                   if row["protocol_gait_word"] else ""))
    return 0


def _show(args) -> int:
    preset = get_preset(args.name)
    model = load_model(_quiet_args())
    print(f"{preset.name} ({', '.join(preset.aliases)}): {preset.protocol}")
    for line in list(preset.notes) + [gait_note(model, preset) or ""]:
        if line:
            print(f"  - {line}")
    _print_steady(steady_parameters(model, preset))
    print("  sources:")
    for name, quotes in sorted(preset.record["sources"].items()):
        for quote in quotes:
            print(f"    {name}: {quote['source_key']}, {quote['section']}: \"{quote['quote'][:160]}\"")
    return 0


def _print_steady(params) -> None:
    """The parameters of the steady phase (the motion planned there), with the blend weight if there is one."""
    if params is None:
        return
    weight = float(params.run_weight)
    blend = f" (run weight {weight:.3f})" if 0.0 < weight < 1.0 else ""
    print(f"  steady phase: {params.gait}{blend} at {params.speed_mps:.4g} m/s, leg length {params.leg_length_m:.3f} m")
    for name in params:
        print(f"    {name:<32} {params[name]:10.4f} {params.units[name]}")


def _run(args) -> int:
    preset = get_preset(args.name).with_length(**run_length(args))
    rate = number(args.rate, "rate", "Hz")
    motion = Motion.from_args(args)
    out = None if args.out is None else check_csv_path(args.out, label="--out")
    osi = None if args.osi_trace is None else check_csv_path(args.osi_trace, label="--osi-trace")
    osi_rate = None if args.osi_rate is None else number(args.osi_rate, "osi-rate", "Hz")
    if osi_rate is not None and osi is None:
        raise InputValueError("--osi-rate needs --osi-trace FILE.osi")
    refuse_overwriting_inputs(args, setpoint_outputs(args) + [("--osi-trace", osi)])
    if out is not None and osi is not None and out.resolve() == osi.resolve():
        raise InputValueError(f"--out and --osi-trace name one file ({out}); give two paths")
    if osi is not None:
        require_trace_writer(trace_format(osi))   # the extra's one line before anything is planned
    written = output_options(args)
    model = load_model(args)
    preset = preset.resized(model, **body_size(args))
    start = time.perf_counter()
    profile, phases = preset.profile()
    request = preset.plan_request(gait=args.gait, model=model, extrapolate=args.extrapolate)
    request = request.replace(band_window=args.band_window)   # default "centred", the preset's own
    if args.shapes is not None:   # the planner checks it (a grid needs the template method)
        request = request.replace(shapes=args.shapes)
    notes = list(preset.notes) + [note for note in (gait_note(model, preset, gait=args.gait),) if note]
    trajectory = motion.plan(model, profile, rate, duration_s=phases["duration_s"], request=request)
    for line in motion.warnings:
        say(line)
    flush()
    for note in notes + trajectory.notes + motion.notes:
        print(f"gaitdata: note: {note}", file=sys.stderr)
    if args.check:
        checks = check_run(ScenarioRun(preset, trajectory, profile, phases, notes, motion.stop))
        print(json.dumps(checks, default=float), file=sys.stderr)
    elapsed = time.perf_counter() - start
    # the preset's notes (what it fixes, what gaitdata or this run chose) go into the metadata too
    written = dataclasses.replace(written, options=dict(written.options, scenario_notes=notes))
    if osi is not None:
        _write_osi(osi, trajectory, preset, osi_rate, written.options)
    write_output(args, trajectory, written, height_m=preset.height_m)
    if out is None:
        return 0
    print(f"wrote {args.out}: {len(trajectory)} samples at {rate:g} Hz, preset {preset.name}, "
          f"{preset.target_class} {preset.height_m:g} m, {preset.speed_kmh:g} km/h, "
          f"{'/'.join(trajectory.plan['gaits_used']) or 'standing'} (planned in {elapsed:.2f} s)")
    return 0


def _write_osi(path: Path, trajectory, preset, rate_hz: float | None, options: dict) -> None:
    """Write the run's OSI trace (`gaitdata.exports.osi_trace.write_osi_trace`) and say so on stderr."""
    from ..exports.osi_trace import write_osi_trace

    write_osi_trace(path, trajectory, height_m=preset.height_m, rate_hz=rate_hz, options=options)
    every = "every sample" if rate_hz is None else f"{rate_hz:g} Hz"
    print(f"gaitdata: note: wrote {path}: OSI GroundTruth trace of preset {preset.name} ({every}; the pedestrian "
          f"{preset.height_m:g} m and its skeleton)", file=sys.stderr)


def _quiet_args():
    """The default model's options (``list`` and ``show`` take none)."""
    class _Defaults:
        coefficients = None
        allow_unreleased_values = False
    return _Defaults()
