"""``build/presets.html``: the scenario presets (Euro NCAP, FMVSS No. 127), each as gaitdata runs it.

Per preset (`gaitdata.scenarios.presets`, the presets ``gaitdata scenario list`` prints), from
`gaitdata.scenarios.scenario_report`: the target (class, name, height and where the height comes
from), the speed and its tolerance, the start and stop distances and the phases' times, the
parameters at the steady speed (`gaitdata.GaitModel.params` with the preset's body and gait),
the motor peaks over the whole run per joint, the checks of the run, and every note (the
protocols' words against the model's gait, gaitdata's choices, caveats). Static HTML, no script.
"""

from __future__ import annotations

import html
from pathlib import Path

__all__ = ["PAGE_NAME", "STEADY_PARAMETERS", "FIGURE_DIR", "write_presets"]

PAGE_NAME = "presets.html"
_E = html.escape

#: The parameters shown at each preset's steady speed.
STEADY_PARAMETERS = ("step_length_m", "step_frequency_steps_per_s", "cadence_steps_per_min", "stride_frequency_hz",
                     "hip_flexion_deg", "hip_extension_deg", "thigh_range_deg", "knee_swing_flexion_deg",
                     "knee_stance_flexion_deg", "knee_swing_flexion_pct")
_MOTOR_COLUMNS = (("peak_velocity_dps", "peak velocity", "deg/s"), ("peak_accel_dps2", "peak acceleration", "deg/s²"),
                  ("peak_jerk_dps3", "peak jerk", "deg/s³"), ("rms_velocity_dps", "RMS velocity", "deg/s"))
_STYLE = """
body{font-family:sans-serif;max-width:1180px;margin:1.5em auto;padding:0 16px;line-height:1.4;color:#222}
h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em} .scroll{overflow-x:auto;max-width:100%}
table{border-collapse:collapse;margin:.5em 0;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top} th{background:#f0f0f0}
td.num{text-align:right;white-space:nowrap} code{background:#f3f3f3;padding:0 3px}
.grid{display:flex;flex-wrap:wrap;gap:1.5em;align-items:flex-start}
"""


def _num(value, digits: int = 4) -> str:
    return "—" if value is None else f"{float(value):.{digits}g}"


def _table(header, rows) -> str:
    head = "".join(f"<th>{_E(h)}</th>" for h in header)
    body = "".join("<tr>" + "".join(f"<td class='num'>{_E(c)}</td>" if i else f"<td>{_E(c)}</td>"
                                    for i, c in enumerate(row)) + "</tr>" for row in rows)
    return f"<div class='scroll'><table><tr>{head}</tr>{body}</table></div>"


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
        ["whole run", f"{phases['duration_s']:.3g} s"], ["arms", "still" if preset.shoulder_factor == 0
                                                         else "follow the opposite hip"],
        ["the protocol's word for the gait", preset.protocol_gait_word or "(none)"],
    ]


def _steady(model, preset) -> tuple[str, list[list[str]]]:
    from ...scenarios import steady_parameters

    if not preset.moving:
        return "stands (no gait)", []
    params = steady_parameters(model, preset)  # the motion planned in the steady phase
    rows = [[name, _num(params[name]), params.units.get(name, "")] for name in STEADY_PARAMETERS if name in params]
    gait = str(params.gait)
    if 0.0 < float(params.run_weight) < 1.0:
        gait += f" (run weight {float(params.run_weight):.2f})"
    return gait, rows


def _motors(sizing) -> list[list[str]]:
    frame = sizing.table.to_frame()
    whole = frame[frame["phase"] == "all"]
    return [[r["joint"], *(_num(r[c]) for c, _, _ in _MOTOR_COLUMNS)] for _, r in whole.iterrows()]


def _checks(checks: dict) -> list[list[str]]:
    return [[name, _num(v) if isinstance(v, float) else str(v)] for name, v in checks.items()]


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
    return (f"<figure><img src='{FIGURE_DIR}/{_E(saved.path.name)}' alt='{_E(preset.name)}: speed profile and "
            f"joint angles' style='max-width:100%'><figcaption>Speed and distance, then each joint's planned angle "
            f"(deg), left and right, against time: the whole run of the preset at 200 Hz.</figcaption></figure>"
            + (f"<p>Figure check: </p><ul>{problems}</ul>" if problems else ""))


def _preset_section(model, preset, build: Path) -> list[str]:
    import warnings

    from ...errors import ExtrapolationWarning
    from ...scenarios import scenario_report

    with warnings.catch_warnings():  # the notes say where a value is extrapolated
        warnings.simplefilter("ignore", ExtrapolationWarning)
        report = scenario_report(model, preset.name, rate_hz=200)
        gait, steady = _steady(model, preset)
    aliases = ", ".join(preset.aliases)
    return [
        f"<h2 id='{_E(preset.name)}'>{_E(preset.name)} ({_E(aliases)})</h2><div class='grid'>",
        _table(["item", "value"], _facts(preset, report["phases"])),
        f"<div><b>At the steady speed</b> (gait: {_E(gait)}; <code>gaitdata params --population "
        f"{_E(preset.target_class)} --height-cm {preset.height_m * 100:g} --speed-kmh {preset.speed_kmh:.6g}"
        + (f" --gait {_E(preset.plan_options(model=model)['gait'])}"
           if preset.plan_options(model=model)["gait"] != "auto" else "") + "</code>)"
        + (_table(["parameter", "value", "unit"], steady) if steady else "<p>The target stands.</p>") + "</div></div>",
        _figure(build, preset, report),
        "<p><b>Motor peaks over the whole run</b> (start, steady phase, stop; the motor sizing of "
        "<code>gaitdata scenario</code>):</p>",
        _table(["joint", *(f"{label}, {unit}" for _, label, unit in _MOTOR_COLUMNS)], _motors(report["sizing"])),
        "<details><summary>checks of the run</summary>" + _table(["check", "value"], _checks(report["checks"]))
        + "</details>",
        "<p><b>Notes</b></p><ul>" + "".join(f"<li>{_E(n)}</li>" for n in report["notes"]) + "</ul>",
    ]


def write_presets(build: Path, model) -> Path:
    """Write ``build/presets.html`` for the coefficient file ``model``; return its path."""
    from ...scenarios import presets

    chosen = presets()
    rows = [[p.name, ", ".join(p.aliases), p.target_class, f"{p.height_m:g}", _num(p.speed_kmh),
             "—" if p.acceleration_distance_m is None else f"{p.acceleration_distance_m:g}",
             "—" if p.stop_distance_m is None else f"{p.stop_distance_m:g}"] for p in chosen]
    parts = ["<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
             "<meta name='viewport' content='width=device-width, initial-scale=1'>",
             f"<title>gaitdata: the scenario presets (Euro NCAP, FMVSS No. 127)</title><style>{_STYLE}</style>"
             "</head><body>",
             "<p><a href='index.html'>&larr; back to the report (index.html)</a></p>",
             "<h1>The scenario presets: Euro NCAP and FMVSS No. 127</h1>",
             "<p>Each preset as <code>gaitdata scenario run NAME</code> plans it: the numbers come from the packaged "
             "presets file (written from data/raw/protocols; the notes say which numbers the protocols fix and which "
             "gaitdata chooses), the parameters and motor peaks from the coefficient file of this report.</p>",
             "<nav><ol>" + "".join(f"<li><a href='#{_E(p.name)}'>{_E(p.name)}</a></li>" for p in chosen)
             + "</ol></nav>",
             _table(["preset", "protocol code", "target", "height, m", "speed, km/h", "start distance, m",
                     "stop distance, m"], rows)]
    for preset in chosen:
        parts += _preset_section(model, preset, build)
    parts.append("</body></html>")
    path = Path(build) / PAGE_NAME
    path.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return path
