"""``build/explorer.html``: pick population, height, speed and model set; read the parameters.

A static page that works offline: the table of `gaitdata.pipeline.report.explorer_table` (what
`gaitdata.GaitModel.params`, the function behind ``gaitdata params``, gives at a few heights and
speeds) is embedded as JSON, and a few lines of plain JavaScript interpolate it by the rule that
module states (and checks: the largest deviation found is printed on the page). No server, no
library, nothing loaded from the network.
"""

from __future__ import annotations

import html
import json
from pathlib import Path

from gaitdata.scaling import G_MPS2

from . import explorer_cycles, explorer_table

__all__ = ["PAGE_NAME", "SCRIPT", "write_explorer"]

PAGE_NAME = "explorer.html"
_E = html.escape

#: The page's script: the interpolation of `explorer_table.interpolate`, and the form.
SCRIPT = r"""
const T = JSON.parse(document.getElementById('gaitdata-table').textContent);
const $ = id => document.getElementById(id);
function bracket(x, xs) { let i = 0; while (i < xs.length - 2 && xs[i + 1] <= x) i++; return [i, (x - xs[i]) / (xs[i + 1] - xs[i])]; }
function between(p, w) { return p[0] + w * (p[1] - p[0]); }
function lookup(c, h, v) {
  const [i, w] = bracket(h, c.heights_cm), dom = {};
  for (const g in c.gaits) dom[g] = [between(c.gaits[g].lo_mps.slice(i, i + 2), w), between(c.gaits[g].hi_mps.slice(i, i + 2), w)];
  const walkTop = dom.walk ? dom.walk[1] : -Infinity;
  let gait = (dom['walk+run'] && v > dom['walk+run'][0] && v < dom['walk+run'][1]) ? 'walk+run' : null;
  for (const g in dom) if (g !== 'walk+run' && v >= dom[g][0] && v <= dom[g][1] && (g === 'walk' ? v <= walkTop : v > walkTop)) { gait = gait || g; }
  if (!gait) return {dom};
  const t = c.gaits[gait], n = T.speed_points, [lo, hi] = dom[gait];
  const u = Math.min(Math.max((v - lo) / (hi - lo), 0), 1) * (n - 1), k = Math.min(Math.floor(u), n - 2), f = u - k;
  const values = {}, outside = {};
  for (const name in t.values) {
    const at = [i, i + 1].map(j => { const a = t.values[name][j][k], b = t.values[name][j][k + 1];
                                     return (a === null || b === null) ? null : a + f * (b - a); });
    values[name] = (at[0] === null || at[1] === null) ? null : at[0] + w * (at[1] - at[0]);
    const d = t.data_mps[name];
    if (d && d[i] && d[i + 1]) { const dl = between([d[i][0], d[i + 1][0]], w), dh = between([d[i][1], d[i + 1][1]], w);
                                 if (v < dl || v > dh) outside[name] = [dl, dh]; }
  }
  return {gait, values, outside, units: t.units, dom};
}
function drawCycles(pop, set, v, L) {
  const svg = $('cycles'), C = T.cycles[pop];
  for (const j of ['hip', 'knee', 'shoulder']) { $('cycle_' + j).setAttribute('points', ''); svg.dataset[j] = '[]'; }
  $('cycles_note').textContent = '';
  if (set !== 'refit') { $('cycles_note').textContent = 'joint cycles are drawn for the refit model set (the planner\'s default)'; return; }
  if (!C || !(L > 0)) return;
  const x = v / Math.sqrt(T.g_mps2 * L), xs = C.speed_hat;
  if (!(x >= xs[0] && x <= xs[xs.length - 1])) { $('cycles_note').textContent = 'above the table\'s top speed'; return; }
  const [i, w] = bracket(x, xs);
  svg.dataset.speedHat = x.toPrecision(6);
  for (const j of ['hip', 'knee', 'shoulder']) {
    if (!C[j]) continue;
    const y = C[j][i].map((a, k) => a + w * (C[j][i + 1][k] - a));
    y.push(y[0]);   // the cycle closes at 100 %
    const pct = C.phase_pct.concat([100]);
    svg.dataset[j] = JSON.stringify(y.map(a => Math.round(a * 100) / 100));
    $('cycle_' + j).setAttribute('points', pct.map((p, k) => (50 + 5.2 * p).toFixed(1) + ',' + (20 + (130 - y[k]) * 1.2).toFixed(1)).join(' '));
  }
  $('cycles_note').textContent = 'dimensionless speed ' + fmt(x) + ' (leg length ' + fmt(L) + ' m); shoulder: ' + (C.shoulder_rule === 'data' ? 'the measured arm swing (default)' : 'the paper\'s rule (opposite hip)');
}
function fmt(x) { return x === null ? '—' : Number(x.toPrecision(4)).toString(); }
function update() {
  const pop = $('population').value, set = $('model_set').value, c = T.combinations[pop + '/' + set];
  const h = parseFloat($('height_cm').value), raw = parseFloat($('speed').value);
  const v = $('speed_unit').value === 'kmh' ? raw / 3.6 : raw;
  $('speed_mps').textContent = isFinite(v) ? fmt(v) + ' m/s = ' + fmt(v * 3.6) + ' km/h' : '';
  const body = $('values'); body.innerHTML = ''; $('gait').textContent = '—';
  let msg = '';
  if (c.refused) msg = 'gaitdata params refuses: ' + c.refused;
  else if (!(h >= c.heights_cm[0] && h <= c.heights_cm[c.heights_cm.length - 1])) msg = 'the table covers ' + pop + ' heights ' + c.heights_cm[0] + '-' + c.heights_cm[c.heights_cm.length - 1] + ' cm';
  else if (!(v > 0)) msg = 'give a speed above 0';
  let r = null;
  if (!msg) { r = lookup(c, h, v);
    if (!r.gait) msg = 'outside the ' + set + ' ' + pop + ' models\' speed domains for this height (' + Object.entries(r.dom).map(([g, d]) => g + ' ' + fmt(d[0]) + '-' + fmt(d[1]) + ' m/s').join(', ') + '): gaitdata params refuses it (its --extrapolate is not offered here)'; }
  $('message').textContent = msg;
  $('notes').textContent = c.notes.join(' · ');
  drawCycles(pop, set, msg ? NaN : v, msg ? NaN : r.values.leg_length_m);
  if (msg) return;
  $('gait').textContent = r.gait + (r.gait === 'walk+run' ? ' (the planner\'s blend, run weight ' + fmt(r.values.run_weight) + ')' : '');
  for (const name of Object.keys(r.values).sort()) {
    const tr = document.createElement('tr'); tr.dataset.name = name;
    const flag = r.outside[name] ? ' †' : '';
    tr.innerHTML = '<td><code></code></td><td class="num value"></td><td></td><td></td>';
    tr.children[0].firstChild.textContent = name; tr.children[1].textContent = fmt(r.values[name]) + flag;
    tr.children[2].textContent = r.units[name] || '';
    tr.children[3].textContent = r.outside[name] ? 'outside its own data (' + fmt(r.outside[name][0]) + '-' + fmt(r.outside[name][1]) + ' m/s): extrapolated' : '';
    body.appendChild(tr);
  }
}
for (const id of ['population', 'model_set', 'height_cm', 'speed', 'speed_unit']) { $(id).addEventListener('input', update); $(id).addEventListener('change', update); }
update();
"""

_STYLE = """
body{font-family:sans-serif;max-width:1100px;margin:1.5em auto;padding:0 16px;line-height:1.4;color:#222}
form{display:flex;flex-wrap:wrap;gap:1em;background:#f6f6f6;border:1px solid #ddd;padding:.8em}
label{display:flex;flex-direction:column;font-size:14px} input,select{font-size:15px;padding:2px 4px}
table{border-collapse:collapse;margin:.5em 0;font-size:14px} td,th{border:1px solid #ccc;padding:3px 6px;text-align:left}
th{background:#f0f0f0} td.num{text-align:right;white-space:nowrap} #message{color:#b00020;font-weight:bold}
code{background:#f3f3f3;padding:0 3px} .small{font-size:13px;color:#444}
"""


def _error_rows(errors: dict) -> str:
    rows = []
    for name, e in sorted(errors.items()):
        rows.append(f"<tr><td><code>{_E(name)}</code></td><td class='num'>{e['max_abs_error']:.2g}</td>"
                    f"<td>{_E(e['unit'])}</td><td class='num'>{100 * e['max_rel_error']:.2g} %</td>"
                    f"<td class='num'>{e['points']}</td><td>{_E(e['where'])}</td></tr>")
    return "".join(rows)


def _form(table: dict) -> str:
    populations = sorted({c["population"] for c in table["combinations"].values()})
    sets = sorted({c["model_set"] for c in table["combinations"].values()}, key=lambda s: s != "refit")
    options = lambda values: "".join(f"<option value='{_E(v)}'>{_E(v)}</option>" for v in values)  # noqa: E731
    return ("<form onsubmit='return false'>"
            f"<label>population<select id='population'>{options(populations)}</select></label>"
            "<label>height, cm<input id='height_cm' type='number' value='180' step='0.1'></label>"
            "<label>speed<input id='speed' type='number' value='5' step='0.01' min='0'></label>"
            "<label>speed unit<select id='speed_unit'><option value='kmh'>km/h</option>"
            "<option value='mps'>m/s</option></select></label>"
            f"<label>model set<select id='model_set'>{options(sets)}</select></label></form>")


def _cycles_svg() -> str:
    """An empty plot the script fills: 0-100 % cycle by -80..130 deg, hip, knee and shoulder of the right side."""
    grid = []
    for deg in range(-80, 131, 30):
        y = 20 + (130 - deg) * 1.2
        grid.append(f"<line x1='50' x2='570' y1='{y:.1f}' y2='{y:.1f}' stroke='#ddd'/>"
                    f"<text x='44' y='{y + 4:.1f}' text-anchor='end' font-size='11'>{deg}</text>")
    for pct in range(0, 101, 20):
        x = 50 + 5.2 * pct
        grid.append(f"<text x='{x:.1f}' y='290' text-anchor='middle' font-size='11'>{pct}</text>")
    lines = "".join(f"<polyline id='cycle_{j}' fill='none' stroke='{c}' stroke-width='2' points=''/>"
                    for j, c in (("hip", "#1f77b4"), ("knee", "#d62728"), ("shoulder", "#2ca02c")))
    legend = "".join(f"<text x='590' y='{40 + 18 * k}' font-size='12' fill='{c}'>{j} (right), deg</text>"
                     for k, (j, c) in enumerate((("hip", "#1f77b4"), ("knee", "#d62728"), ("shoulder", "#2ca02c"))))
    return ("<svg id='cycles' width='760' height='310' viewBox='0 0 760 310' role='img' "
            "aria-label='one gait cycle of the right hip, knee and shoulder'>" + "".join(grid) + lines + legend
            + "<text x='310' y='306' text-anchor='middle' font-size='12'>% gait cycle (0 = right heel contact)</text>"
            "<text x='12' y='150' font-size='12' transform='rotate(-90 12 150)' text-anchor='middle'>angle, deg</text>"
            "</svg>")


def write_explorer(build: Path, model) -> Path:
    """Write ``build/explorer.html`` for the coefficient file ``model``; return its path.

    The page states what it interpolates and the largest interpolation error found
    (`explorer_table.interpolation_errors`), per parameter.
    """
    table = explorer_table.explorer_table(model)
    table["cycles"] = explorer_cycles.cycle_tables(model)
    table["g_mps2"] = G_MPS2
    errors = explorer_table.interpolation_errors(model, table)
    worst = max(errors.items(), key=lambda kv: kv[1]["max_rel_error"])
    data = json.dumps(table, separators=(",", ":"), sort_keys=True).replace("</", "<\\/")
    heights: dict = {}
    for c in table["combinations"].values():  # the model set with the most height nodes (the bends)
        nodes = c["heights_cm"]
        if len(nodes) > heights.get(c["population"], (0, 0, 0))[2]:
            heights[c["population"]] = (nodes[0], nodes[-1], len(nodes))
    parts = [
        "<!DOCTYPE html><html lang='en'><head><meta charset='utf-8'>",
        "<meta name='viewport' content='width=device-width, initial-scale=1'>",
        "<title>gaitdata explorer: gait parameters at any height and speed</title>",
        f"<style>{_STYLE}</style></head><body>",
        "<p><a href='index.html'>&larr; back to the report (index.html)</a></p>",
        "<h1>Gait parameters at a height and speed</h1>",
        "<p>Pick the mannequin and the test speed; the parameters are what <code>gaitdata params --population P "
        "--height-cm H --speed-kmh V --model M</code> prints, interpolated from a table that command's library "
        "function wrote for this page (no server; the page works offline). The gait is the library's "
        "<code>auto</code> choice: walk up to the top of the walking data, run above, and in the narrow band "
        "between them the planner's walk + run blend (its run weight shown), the motion drawn below.</p>",
        _form(table),
        "<p>Speed: <span id='speed_mps'></span>; gait: <b id='gait'>—</b></p><p id='message' role='alert'></p>",
        "<div><table><thead><tr><th>parameter</th><th>value</th><th>unit</th><th>note</th></tr></thead>"
        "<tbody id='values'></tbody></table></div><p class='small' id='notes'></p>",
        "<h2 id='cycles_heading'>Joint cycles at this speed</h2>",
        "<p>One gait cycle of the right hip (thigh to the vertical), knee and shoulder (upper arm to the "
        "vertical), flexion / forward positive, as the trajectory planner plans them (the left side is half a "
        "cycle later). Drawn from the lookup table of <code>gaitdata table</code> (the table "
        "<code>GaitController</code> reads) at "
        f"{explorer_cycles.CYCLE_PHASE_POINTS} phase points, in dimensionless speed, linear in speed within "
        f"{explorer_cycles.CYCLE_TOLERANCE_DEG:g} deg of the planner.</p>",
        _cycles_svg(), "<p class='small' id='cycles_note'></p>",
        "<h2 id='interpolation'>What is interpolated, and how well</h2>",
        "<p>The table holds <code>GaitModel.params</code> at "
        + ", ".join(f"{n} heights of {lo:g}-{hi:g} cm ({p})" for p, (lo, hi, n) in heights.items()) + " "
        "(every 10 cm, and where the children's leg-length ratio by stature bends), and per height and gait at "
        f"{table['speed_points']} speeds spread evenly over that gait's speed domain (which scales with the leg "
        "length). The page places a speed at its fraction of the domain, interpolates linearly between two "
        "speeds at the two neighbouring heights, then linearly in height; the domain ends are interpolated "
        "in height too, so within about 0.001 m/s of a domain end the page may pick the other gait or refuse "
        "where <code>gaitdata params</code> would not. Values are shown to 4 significant digits. † a "
        "parameter whose own data do not cover the speed (<code>gaitdata params</code> flags it as "
        "outside_data_mps).</p>",
        "<p><b>Largest interpolation error</b>, against <code>GaitModel.params</code> at every height node and "
        "height-interval middle and at every speed point and speed-interval middle of every gait, population "
        f"and model set: largest relative error {100 * worst[1]['max_rel_error']:.2g} % "
        f"(<code>{_E(worst[0])}</code>; relative errors are large only where a value is small: compare "
        "max |error|); per parameter:</p>",
        "<div><table><tr><th>parameter</th><th>max |error|</th><th>unit</th><th>max relative error</th>"
        f"<th>points checked</th><th>where the largest is</th></tr>{_error_rows(errors)}</table></div>",
        f"<p class='small'>Coefficient file: values {_E(table['values_version'])}, content sha256 "
        f"{_E(table['content_sha256'][:16])}.</p>",
        f"<script type='application/json' id='gaitdata-table'>{data}</script>",
        f"<script>{SCRIPT}</script></body></html>",
    ]
    path = Path(build) / PAGE_NAME
    path.write_text("\n".join(parts) + "\n", encoding="utf-8")
    return path
