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

from . import explorer_cycles, explorer_table, layout

__all__ = ["PAGE_NAME", "SCRIPT", "write_explorer"]

PAGE_NAME = "explorer.html"
_E = html.escape

#: The page's script: the interpolation of `explorer_table.interpolate`, the form, its state in the URL.
SCRIPT = r"""
const T = JSON.parse(document.getElementById('gaitdata-table').textContent);
const $ = id => document.getElementById(id);
const FIELDS = ['population', 'model_set', 'height_cm', 'speed', 'speed_unit'];
function bracket(x, xs) { let i = 0; while (i < xs.length - 2 && xs[i + 1] <= x) i++; return [i, (x - xs[i]) / (xs[i + 1] - xs[i])]; }
function between(p, w) { return p[0] + w * (p[1] - p[0]); }
// A number as typed: digits with one decimal point or comma ("5,5" is 5.5); anything else (0x10, 1e3, 5 km/h) is refused.
function parseNumber(text) {
  const t = String(text).trim();
  if (!/^[+-]?(\d+([.,]\d*)?|[.,]\d+)$/.test(t)) return NaN;
  return Number(t.replace(',', '.'));
}
function at(grid, i, w, k, f) {
  const v = [i, i + 1].map(j => { const a = grid[j][k], b = grid[j][k + 1]; return (a === null || b === null) ? null : a + f * (b - a); });
  return (v[0] === null || v[1] === null) ? null : v[0] + w * (v[1] - v[0]);
}
function lookup(c, h, v) {
  const [i, w] = bracket(h, c.heights_cm), dom = {};
  for (const g in c.gaits) dom[g] = [between(c.gaits[g].lo_mps.slice(i, i + 2), w), between(c.gaits[g].hi_mps.slice(i, i + 2), w)];
  const walkTop = dom.walk ? dom.walk[1] : -Infinity;
  let gait = (dom['walk+run'] && v > dom['walk+run'][0] && v < dom['walk+run'][1]) ? 'walk+run' : null;
  for (const g in dom) if (g !== 'walk+run' && v >= dom[g][0] && v <= dom[g][1] && (g === 'walk' ? v <= walkTop : v > walkTop)) { gait = gait || g; }
  if (!gait) return {dom};
  const t = c.gaits[gait], n = T.speed_points, [lo, hi] = dom[gait];
  const u = Math.min(Math.max((v - lo) / (hi - lo), 0), 1) * (n - 1), k = Math.min(Math.floor(u), n - 2), f = u - k;
  const values = {}, outside = {}, intervals = {};
  for (const name in t.values) {
    values[name] = at(t.values[name], i, w, k, f);
    const d = t.data_mps[name];
    if (d && d[i] && d[i + 1]) { const dl = between([d[i][0], d[i + 1][0]], w), dh = between([d[i][1], d[i + 1][1]], w);
                                 if (v < dl || v > dh) outside[name] = [dl, dh]; }
  }
  for (const name in (t.intervals || {})) {
    const b = t.intervals[name], ends = [0, 1].map(e => at(b.map(node => node[e]), i, w, k, f));
    if (ends[0] !== null && ends[1] !== null) intervals[name] = ends;
  }
  return {gait, values, outside, intervals, units: t.units, dom};
}
// Why a value needs care: outside its own data (extrapolated), computed from such a value, or outside its physical range.
function flags(r, name) {
  const out = [], unit = r.units[name] || '', value = r.values[name];
  if (r.outside[name]) out.push('† outside its own data (' + fmt(r.outside[name][0]) + '-' + fmt(r.outside[name][1]) + ' m/s): extrapolated');
  const from = (T.derived_inputs[name] || []).filter(x => r.outside[x]);
  if (from.length) out.push('‡ derived from extrapolated ' + from.join(', '));
  const range = unit === '%cycle' ? T.cycle_pct : T.physical_ranges[unit];
  if (range && value !== null && (value < range[0] || value > range[1]))
    out.push('! outside ' + (unit === '%cycle' ? 'one gait cycle (' : 'the physical range (') + range[0] + ' to ' + range[1] + ' ' + unit + ')');
  return out;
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
function saveState() {
  const q = new URLSearchParams(); for (const id of FIELDS) q.set(id, $(id).value);
  history.replaceState(null, '', '#' + q.toString());
}
function loadState() {
  const q = new URLSearchParams(location.hash.slice(1));
  for (const id of FIELDS) if (q.has(id)) $(id).value = q.get(id);
}
function update() {
  const pop = $('population').value, set = $('model_set').value, c = T.combinations[pop + '/' + set];
  const h = parseNumber($('height_cm').value), raw = parseNumber($('speed').value);
  const v = $('speed_unit').value === 'kmh' ? raw / 3.6 : raw;
  saveState();
  $('height_range').textContent = c.heights_cm.length ? 'this page: ' + c.heights_cm[0] + '-' + c.heights_cm[c.heights_cm.length - 1] + ' cm for ' + pop + 's; gaitdata params takes ' + T.cli_height_cm[0] + '-' + T.cli_height_cm[1] + ' cm' : '';
  $('speed_mps').textContent = isFinite(v) ? fmt(v) + ' m/s = ' + fmt(v * 3.6) + ' km/h' : '';
  const body = $('values'); body.innerHTML = ''; $('gait').textContent = '—';
  let msg = '';
  if (!isFinite(h)) msg = 'height ' + JSON.stringify($('height_cm').value) + ' is not a number (digits, with a decimal point or comma)';
  else if (!isFinite(raw)) msg = 'speed ' + JSON.stringify($('speed').value) + ' is not a number (digits, with a decimal point or comma)';
  else if (c.refused) msg = 'gaitdata params refuses: ' + c.refused;
  else if (!(h >= c.heights_cm[0] && h <= c.heights_cm[c.heights_cm.length - 1])) msg = 'the table of this page covers ' + pop + ' heights ' + c.heights_cm[0] + '-' + c.heights_cm[c.heights_cm.length - 1] + ' cm (gaitdata params takes ' + T.cli_height_cm[0] + '-' + T.cli_height_cm[1] + ' cm)';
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
    const notes = flags(r, name);
    tr.innerHTML = '<td><code></code></td><td class="num value"></td><td class="num interval"></td><td></td><td></td>';
    tr.children[0].firstChild.textContent = name;
    tr.children[1].textContent = fmt(r.values[name]) + (notes.length ? ' ' + notes.map(n => n[0]).join('') : '');
    tr.children[2].textContent = r.intervals[name] ? fmt(r.intervals[name][0]) + ' to ' + fmt(r.intervals[name][1]) : '';
    tr.children[3].textContent = r.units[name] || '';
    tr.children[4].textContent = notes.join('; ');
    body.appendChild(tr);
  }
}
loadState();
for (const id of FIELDS) { $(id).addEventListener('input', update); $(id).addEventListener('change', update); }
window.addEventListener('hashchange', () => { loadState(); update(); });
update();
"""


#: What the explorer adds to `layout.STYLE`: the form, the values table that fits a phone, the message.
_STYLE = """
form{display:flex;flex-wrap:wrap;gap:1em;background:#f6f6f6;border:1px solid #ddd;padding:.8em}
label{display:flex;flex-direction:column;font-size:14px;max-width:100%} input,select{font-size:15px;padding:2px 4px}
#values-table{width:100%;font-size:14px} #values-table td{overflow-wrap:anywhere} #message{color:#b00020;font-weight:bold}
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
            "<label>height, cm<input id='height_cm' type='text' inputmode='decimal' value='180' size='7'>"
            "<span class='small' id='height_range'></span></label>"
            "<label>speed<input id='speed' type='text' inputmode='decimal' value='5' size='7'></label>"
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
    return ("<svg id='cycles' viewBox='0 0 760 310' role='img' style='width:100%;max-width:760px;height:auto' "
            "aria-label='one gait cycle of the right hip, knee and shoulder'>" + "".join(grid) + lines + legend
            + "<text x='310' y='306' text-anchor='middle' font-size='12'>% gait cycle (0 = right heel contact)</text>"
            "<text x='12' y='150' font-size='12' transform='rotate(-90 12 150)' text-anchor='middle'>angle, deg</text>"
            "</svg>")


def write_explorer(build: Path, model, *, facts=None, files=()) -> Path:
    """Write ``build/explorer.html`` for the coefficient file ``model``; return its path.

    The page states what it interpolates and the largest interpolation error found
    (`explorer_table.interpolation_errors`), per parameter.
    """
    from ...model import HEIGHT_RANGE_CM

    table = explorer_table.explorer_table(model)
    table["cycles"] = explorer_cycles.cycle_tables(model)
    table["g_mps2"] = G_MPS2
    table["cli_height_cm"] = list(HEIGHT_RANGE_CM)
    errors = explorer_table.interpolation_errors(model, table)
    worst = max(errors.items(), key=lambda kv: kv[1]["max_rel_error"])
    data = json.dumps(table, separators=(",", ":"), sort_keys=True).replace("</", "<\\/")
    heights: dict = {}
    for c in table["combinations"].values():  # the model set with the most height nodes (the bends)
        nodes = c["heights_cm"]
        if len(nodes) > heights.get(c["population"], (0, 0, 0))[2]:
            heights[c["population"]] = (nodes[0], nodes[-1], len(nodes))
    parts = [
        "<h1>Gait parameters at a height and speed</h1>",
        "<p>Pick the mannequin and the test speed; the parameters are what <code>gaitdata params --population "
        "adult --height-cm 180 --speed-kmh 5 --model refit</code> prints for the values set here, interpolated "
        "from a table that command's library function wrote for this page (no server; the page works offline). "
        "Type a decimal point or a comma (5,5 is 5.5); the address of the page keeps the values picked, so a link "
        "reproduces the view. The gait is the library's <code>auto</code> choice: walk up to the top of the "
        "walking data, run above, and in the narrow band between them the planner's walk + run blend (its run "
        "weight shown), the motion drawn below.</p>",
        _form(table),
        "<p>Speed: <span id='speed_mps'></span>; gait: <b id='gait'>—</b></p><p id='message' role='alert'></p>",
        "<div class='scroll' role='region' tabindex='0' aria-label='parameters'><table id='values-table'><thead>"
        "<tr><th scope='col'>parameter</th><th scope='col'>value</th><th scope='col'>95 % interval (a new "
        "person)</th><th scope='col'>unit</th><th scope='col'>note</th></tr></thead><tbody id='values'></tbody>"
        "</table></div><p class='small'>† outside its own data (extrapolated); ‡ derived from such a value; ! "
        "outside its physical range (a timing outside one cycle, 0-100 %). The interval is the refit's 95 % "
        "prediction interval for a new person (none for derived and published values).</p>"
        "<p class='small' id='notes'></p>",
        "<h2 id='cycles_heading'>Joint cycles at this speed</h2>",
        "<p>One gait cycle of the right hip (thigh to the vertical), knee and shoulder (upper arm to the "
        "vertical), flexion / forward positive, as the trajectory planner plans them (the left side is half a "
        "cycle later). Drawn from the lookup table of <code>gaitdata table --out gait.json</code> (the table "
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
        "where <code>gaitdata params</code> would not. Values are shown to 4 significant digits.</p>",
        "<p><b>Largest interpolation error</b>, against <code>GaitModel.params</code> at every height node and "
        "height-interval middle and at every speed point and speed-interval middle of every gait, population "
        f"and model set: largest relative error {100 * worst[1]['max_rel_error']:.2g} % "
        f"(<code>{_E(worst[0])}</code>; relative errors are large only where a value is small: compare "
        "max |error|); per parameter:</p>",
        "<div class='scroll' role='region' tabindex='0' aria-label='interpolation errors'><table><thead><tr>"
        "<th scope='col'>parameter</th><th scope='col'>max |error|</th><th scope='col'>unit</th>"
        "<th scope='col'>max relative error</th><th scope='col'>points checked</th><th scope='col'>where the "
        f"largest is</th></tr></thead><tbody>{_error_rows(errors)}</tbody></table></div>",
    ]
    script = (f"<script type='application/json' id='gaitdata-table'>{data}</script>"
              f"<script>{SCRIPT}</script>")
    path = Path(build) / PAGE_NAME
    facts = facts or layout.about(model)
    path.write_text(layout.page("gaitdata explorer: gait parameters at any height and speed", parts, facts=facts,
                                files=files, script=script, style=_STYLE), encoding="utf-8")
    return path
