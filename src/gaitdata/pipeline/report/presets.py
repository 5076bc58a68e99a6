"""``build/presets.html``: the scenario presets (Euro NCAP, FMVSS No. 127), each as gaitdata runs it.

Per preset (`gaitdata.scenarios.presets`, the presets ``gaitdata scenario list`` prints), from
`gaitdata.scenarios.scenario_report`: the target (class, name, height and where the height comes
from), the speed and its tolerance, the start and stop distances and the phases' times, the
parameters at the steady speed (`gaitdata.GaitModel.params` with the preset's body and gait),
the motor peaks over the whole run per joint, the checks of the run, and every note (the
protocols' words against the model's gait, gaitdata's choices, caveats), and the commands that
print or plan it (`preset_commands`; the report test runs each), and how the offline file compares
with what `GaitController` does on the track (`gaitdata.controller.offline.preset_offline_online`,
both band windows, the controller's default 5 Hz tracker, at the page's `OFFLINE_RATE_HZ`). Static
HTML, no script; the page's shell and style are `gaitdata.pipeline.report.layout`'s.
"""

from __future__ import annotations

import html
import re
from pathlib import Path

from . import layout

__all__ = ["PAGE_NAME", "STEADY_PARAMETERS", "FIGURE_DIR", "OFFLINE_RATE_HZ", "OFFLINE_TARGET_DEG", "causal_matters",
           "preset_commands", "offline_rows", "write_presets"]

PAGE_NAME = "presets.html"
_E = html.escape

#: The parameters shown at each preset's steady speed: every value `gaitdata params` gives (None: all, sorted).
STEADY_PARAMETERS = None
_MOTOR_COLUMNS = (("peak_velocity_dps", "peak velocity", "deg/s"), ("peak_accel_dps2", "peak acceleration", "deg/s²"),
                  ("peak_jerk_dps3", "peak jerk", "deg/s³"), ("rms_velocity_dps", "RMS velocity", "deg/s"))


def _num(value, digits: int = 4) -> str:
    return "—" if value is None else f"{float(value):.{digits}g}"


def _table(header, rows, *, label: str, fit: bool = False) -> str:
    """A table of plain text cells (escaped here); a cell after the first that starts with a number is right-aligned."""
    cells = [[f"<td class='num'>{_E(c)}</td>" if i and _NUMBER.match(c) else f"<td>{_E(c)}</td>"
              for i, c in enumerate(row)] for row in rows]
    return layout.scroll_table([_E(h) for h in header], cells, label=label, css="fit" if fit else "")


_NUMBER = re.compile(r"^[-−]?\d")
#: A reference to the project's own tracker, which a reader of the page cannot open.
_TRACKER = re.compile(r"\b(?:gaitdata )?issue \d+(?: \(issues show \d+\))?")


def _public(note: str) -> str:
    """A note as a reader can follow it: a tracker reference becomes what it is (gaitdata's requirements text)."""
    return _TRACKER.sub("gaitdata's requirements text (not a public document)", note)


def _arms(preset) -> str:
    """What the arms do in the plan: still (the rule's factor 0) or the measured arm swing (the planner's default)."""
    options = preset.plan_options()
    if options["shoulder_factor"] == 0:
        return "still (0 deg throughout: the protocol's arms do not move)"
    return ("swing as measured (the planner's arm model: offset + gain x the opposite hip, lagged; fitted to "
            "Schreiber 2019 walking and Hamner 2013 running)" if options["shoulder"] == "data"
            else "follow the opposite hip (the paper's rule)")


def _facts(preset, phases) -> list[list[str]]:
    start, stop = phases.get("start_s"), phases.get("stop_s")
    return [
        ["protocol", f"{preset.protocol} {preset.protocol_code}"], ["layout", preset.layout],
        ["target", f"{preset.target_class} ({preset.target_name}), {preset.height_m:g} m"],
        ["speed", f"{_num(preset.speed_kmh)} km/h = {_num(preset.speed_mps)} m/s, tolerance "
                  f"{_num(preset.speed_tolerance_mps * 3.6)} km/h"],
        ["start distance (reach the speed within)", "—" if preset.acceleration_distance_m is None
         else f"{preset.acceleration_distance_m:g} m ({start[1] - start[0]:.3g} s)"],
        ["steady phase", f"{preset.steady_s:.3g} s"],
        ["stop distance (gaitdata's choice)", "—" if preset.stop_distance_m is None
         else f"{preset.stop_distance_m:g} m ({stop[1] - stop[0]:.3g} s)"],
        ["whole run", f"{phases['duration_s']:.3g} s"], ["arms", _arms(preset)],
        ["the protocol's word for the gait", preset.protocol_gait_word or "(none)"],
    ]


def _params_command(model, preset) -> list[str]:
    """``gaitdata params`` for the preset's steady speed, body and gait (its arguments)."""
    options = preset.plan_options(model=model)
    command = ["params", "--population", preset.target_class, "--height-cm", f"{preset.height_m * 100:g}",
               "--speed-kmh", f"{preset.speed_kmh:.6g}"]
    return command + (["--gait", options["gait"]] if options["gait"] != "auto" else [])


def preset_commands(model, preset, *, offline=()) -> list[list[str]]:
    """The commands the page prints for a preset, as argument lists of ``gaitdata`` (each is run by a test).

    With the preset's offline - online figures (``offline``: `preset_offline_online`'s results) where
    the causal band window brings the file to the controller's motion (`causal_matters`), also the
    run with ``--band-window causal``.
    """
    name = preset.name
    commands = [["scenario", "show", name], ["scenario", "run", name, "--out", f"{name}.csv"]]
    if causal_matters(offline):
        commands.append(["scenario", "run", name, "--band-window", "causal", "--out", f"{name}-causal.csv"])
    return commands + ([_params_command(model, preset)] if preset.moving else [])


#: The rate of the page's offline - online comparison, Hz: the page's own plan (its figure's), so that only the
#: controller runs and the causal plans where they differ are added to the build (the track's 1 kHz:
#: ``benchmarks/track.py --rows offline_rows``).
OFFLINE_RATE_HZ = 200.0
#: Offline within this of online through start and stop, deg: the track benchmark's target (``offline_rows``).
OFFLINE_TARGET_DEG = 1.0


def causal_matters(offline) -> bool:
    """Whether the default (centred) file misses `OFFLINE_TARGET_DEG` and the causal one is nearer the controller."""
    by_window = {r.band_window: r for r in offline}
    centred, causal = by_window.get("centred"), by_window.get("causal")
    return (centred is not None and causal is not None and causal.same_plan_as is None
            and centred.start_stop_deg > OFFLINE_TARGET_DEG and causal.start_stop_deg < centred.start_stop_deg)


def offline_rows(offline) -> list[list[str]]:
    """The page's rows of `preset_offline_online`'s results: band window, start and stop, steady (deg), phase."""
    rows = []
    for r in offline:
        window = r.band_window + ("" if r.same_plan_as is None else f" (the {r.same_plan_as} plan: the run stays "
                                                                    "below the walk -> run band)")
        rows.append([window, f"{r.start_stop_deg:.3f}", f"{r.steady_deg:.3f}", f"{1e3 * r.phase_cycles:.3f}"])
    return rows


def _interval(params, name: str) -> str:
    """The refit's 95 % interval for a new person, or why there is none (a derived or a published value)."""
    band = params.prediction_intervals.get(name)
    if band is None:
        origin = params.provenance.get(name, "")
        return ("none (derived from other values)" if origin == "derived" else
                "none (published; not refitted)" if origin.startswith("yi2013") else "none")
    return f"{float(band[0]):.4g} to {float(band[1]):.4g}"


def _steady(model, preset) -> tuple[str, list[list[str]]]:
    from ...scenarios import steady_parameters

    if not preset.moving:
        return "stands (no gait)", []
    params = steady_parameters(model, preset)  # the motion planned in the steady phase
    names = sorted(params) if STEADY_PARAMETERS is None else [n for n in STEADY_PARAMETERS if n in params]
    rows = [[name, _num(params[name]), _interval(params, name), params.units.get(name, ""),
             params.provenance.get(name, "")] for name in names]
    gait = str(params.gait)
    if 0.0 < float(params.run_weight) < 1.0:
        gait += f" (run weight {float(params.run_weight):.2f})"
    return gait, rows


def _motors(sizing) -> list[list[str]]:
    frame = sizing.table.to_frame()
    whole = frame[frame["phase"] == "all"]
    return [[r["joint"], *(_num(r[c]) for c, _, _ in _MOTOR_COLUMNS)] for _, r in whole.iterrows()]


def _checks(checks: dict) -> list[list[str]]:
    return [[name, "—" if v is None else (_num(v) if isinstance(v, float) else str(v))] for name, v in checks.items()]


#: Where the presets' figures go, beside presets.html (not figures/: those are the paper's, in its order).
FIGURE_DIR = "presets"


def _figure(build: Path, preset, report) -> str:
    """The preset's speed profile and joint angles against time, saved through the figure check; its <img>."""
    from .figures.style import save
    from .figures.trajectory import figure_startup

    title = (f"{preset.name}: {preset.target_class} {preset.height_m:g} m, {preset.speed_kmh:g} km/h "
             "(gaitdata scenario run)")
    saved = save(figure_startup(report["trajectory"], title=title), f"preset_{preset.name}",
                 directory=Path(build) / FIGURE_DIR)
    problems = "".join(f"<li>{_E(p.detail)}</li>" for p in saved.problems)
    return (f"<figure><img src='{FIGURE_DIR}/{_E(saved.path.name)}' alt='{_E(preset.name)}: the speed and "
            f"distance of the whole run, then the hip, knee and shoulder angles, left and right, against time' "
            f"style='max-width:100%'><figcaption>Speed, then distance, then each joint's planned angle (deg), left "
            f"and right, against time: the whole run of the preset at 200 Hz.</figcaption></figure>"
            + (f"<p>Figure check: </p><ul>{problems}</ul>" if problems else ""))


def _commands(model, preset, offline) -> str:
    items = "".join(f"<li><code>gaitdata {_E(' '.join(c))}</code></li>"
                    for c in preset_commands(model, preset, offline=offline))
    return f"<ul>{items}</ul>"


def _offline(model, preset, report, tables: dict) -> list:
    """`preset_offline_online` on the page's own (centred) plan; the controller's table once per distinct request."""
    from ...controller import build_table
    from ...controller.offline import preset_offline_online

    if not preset.moving:
        return []
    request = preset.plan_request(model=model)
    if request not in tables:
        tables[request] = build_table(model, request=request)
    return preset_offline_online(model, preset, rate_hz=OFFLINE_RATE_HZ, table=tables[request],
                                 plans={"centred": report["trajectory"]})


def _offline_html(preset, offline) -> str:
    if not offline:
        return ""
    name = preset.name
    intro = ("<p><b>Offline against online</b>: the largest angle difference (deg, any joint) between the file "
             f"<code>gaitdata scenario run {_E(name)} --out {_E(name)}.csv</code> writes and what "
             "<code>GaitController</code> sets on the track, fed this preset's speed profile (its default 5 Hz speed "
             "tracker and band slew, built for the same body, gait and arms), through standing, start and stop, and "
             f"in the steady gait, at {OFFLINE_RATE_HZ:g} Hz (the page's rate; a controller on the track ticks at "
             "1 kHz, where figures inside the walk -> run band differ by a few tenths of a degree). Both band windows "
             "of the planner: the default <code>centred</code> looks half a stride ahead, <code>causal</code> plans "
             "the controller's motion.")
    if causal_matters(offline):
        intro += (f" Here the default file misses the controller by more than {OFFLINE_TARGET_DEG:g} deg: to "
                  f"compare a run on the track with a file, plan it with <code>gaitdata scenario run {_E(name)} "
                  f"--band-window causal --out {_E(name)}-causal.csv</code>.")
    return intro + "</p>" + _table(["band window", "start and stop, deg", "steady gait, deg", "phase, mcycles"],
                                   offline_rows(offline), label=f"{name}: offline against online", fit=True)


def _preset_section(model, preset, build: Path, tables: dict) -> list[str]:
    import warnings

    from ...errors import ExtrapolationWarning
    from ...scenarios import scenario_report

    with warnings.catch_warnings():  # the notes say where a value is extrapolated
        warnings.simplefilter("ignore", ExtrapolationWarning)
        report = scenario_report(model, preset.name, rate_hz=OFFLINE_RATE_HZ)
        gait, steady = _steady(model, preset)
        offline = _offline(model, preset, report, tables)
    aliases = ", ".join(preset.aliases)
    name = preset.name
    return [
        f"<h2 id='{_E(name)}'>{_E(name)} ({_E(aliases)})</h2>",
        _table(["item", "value"], _facts(preset, report["phases"]), label=f"{name}: the preset", fit=True),
        "<p><b>Commands</b> (each prints or plans what this section shows):</p>" + _commands(model, preset, offline),
        f"<p><b>At the steady speed</b> (gait: {_E(gait)}): every parameter "
        "<code>gaitdata params</code> gives for the motion planned there, with its 95 % prediction interval for a "
        "new person where the refit has one, and where it comes from.</p>"
        + (_table(["parameter", "value", "95 % interval", "unit", "source"], steady, label=f"{name}: parameters",
                  fit=True) if steady else "<p>The target stands.</p>"),
        _figure(build, preset, report),
        "<p><b>Motor peaks over the whole run</b> (start, steady phase, stop; the motor sizing of "
        "<code>gaitdata scenario</code>):</p>",
        _table(["joint", *(f"{label}, {unit}" for _, label, unit in _MOTOR_COLUMNS)], _motors(report["sizing"]),
               label=f"{name}: motor peaks"),
        _offline_html(preset, offline),
        "<details><summary>checks of the run</summary>" + _table(["check", "value"], _checks(report["checks"]),
                                                                 label=f"{name}: checks", fit=True)
        + "</details>",
        "<p><b>Notes</b></p><ul>" + "".join(f"<li>{_E(_public(n))}</li>" for n in report["notes"]) + "</ul>",
    ]


def write_presets(build: Path, model, *, facts=None, files=()) -> Path:
    """Write ``build/presets.html`` for the coefficient file ``model``; return its path."""
    from ...scenarios import presets

    chosen = presets()
    rows = [[p.name, ", ".join(p.aliases), p.target_class, f"{p.height_m:g}", _num(p.speed_kmh),
             "—" if p.acceleration_distance_m is None else f"{p.acceleration_distance_m:g}",
             "—" if p.stop_distance_m is None else f"{p.stop_distance_m:g}"] for p in chosen]
    parts = ["<h1>The scenario presets: Euro NCAP and FMVSS No. 127</h1>",
             "<p>Each preset as <code>gaitdata scenario run euroncap-cpna --out euroncap-cpna.csv</code> plans it "
             "(every preset's own commands are in its section): the numbers come from the packaged presets file "
             "(written from data/raw/protocols; the notes say which numbers the protocols fix and which gaitdata "
             "chooses), the parameters and motor peaks from the coefficient file of this report.</p>",
             "<nav aria-label='presets'><ol>" + "".join(f"<li><a href='#{_E(p.name)}'>{_E(p.name)}</a></li>"
                                                       for p in chosen) + "</ol></nav>",
             _table(["preset", "protocol code", "target", "height, m", "speed, km/h", "start distance, m",
                     "stop distance, m"], rows, label="every preset")]
    tables: dict = {}  # the controller's tables, by request (presets share bodies)
    for preset in chosen:
        parts += _preset_section(model, preset, build, tables)
    path = Path(build) / PAGE_NAME
    facts = facts or layout.about(model)
    path.write_text(layout.page("gaitdata: the scenario presets (Euro NCAP, FMVSS No. 127)", parts, facts=facts,
                                files=files), encoding="utf-8")
    return path
