"""``index.html``: the report's first page, for a researcher or a lab engineer.

What gaitdata is and what the paper did; where to start; the parameters at the test scenarios
(published against refit); the paper's Tables 1 and 2 beside the refit; the errata with their
evidence (the audit's findings); every figure in the paper's order with its caption and the
figure check's result; the paper's missing sources; every notebook; and the table dictionary
(every CSV, every column with its unit); the validation benchmark's summary. It writes, and links
from "start here", ``explorer.html`` (`gaitdata.pipeline.report.explorer`) and ``presets.html``
(`gaitdata.pipeline.report.presets`). Everything printed is escaped; the index loads nothing from
the network (no script at all) and links only to files of the build.

It reads the build it describes (``tables/*.csv``, ``figures/*.png``, ``figure_checks/*.json``,
the executed notebooks) and the coefficient JSON (`gaitdata.GaitModel`), so it is written after
the notebooks ran and the JSON was exported.
"""

from __future__ import annotations

import csv
import html
import json
from collections.abc import Sequence
from pathlib import Path

from .. import paths
from . import captions, dictionary, explorer, layout, numbers, presets, validation_summary
from .summaries import SEVERITY_ORDER

__all__ = ["MISSING_SOURCES_TABLE", "STYLE", "write_index", "copy_missing_sources", "missing_sources_note"]

#: Name of the copy of ``data/raw/yi2013/missing_sources.csv`` in ``build/tables``.
MISSING_SOURCES_TABLE = "yi2013_missing_sources"

#: The page's style sheet (the one of every report page, `layout.STYLE`).
STYLE = layout.STYLE

_E = html.escape
_a = layout.link


def _read_csv(path: Path) -> tuple[list[str], list[dict], list[str]]:
    """Columns, rows and leading ``#`` comment lines of a CSV."""
    with path.open(encoding="utf-8", newline="") as handle:
        lines = handle.read().splitlines()
    comments = [line.lstrip("#").strip() for line in lines if line.startswith("#")]
    reader = csv.DictReader([line for line in lines if not line.startswith("#")])
    rows = list(reader)
    return list(reader.fieldnames or []), rows, comments


def _missing_sources_source() -> Path:
    return paths.raw_dir() / "yi2013" / "missing_sources.csv"


def missing_sources_note() -> str:
    """The ``#`` comment lines that open ``data/raw/yi2013/missing_sources.csv``, as one paragraph."""
    _, _, comments = _read_csv(_missing_sources_source())
    return " ".join(comments)


def copy_missing_sources(build: Path) -> Path:
    """Write ``data/raw/yi2013/missing_sources.csv`` to ``build/tables`` as a plain CSV (the report lists it).

    The copy has no ``#`` comment lines (plain ``pandas.read_csv`` opens it; the comment is the
    report's text, `missing_sources_note`) and snake_case column names (``what the paper took
    from it`` is ``used_for``).
    """
    columns, rows, _ = _read_csv(_missing_sources_source())
    names = [_snake(c) for c in columns]
    target = build / "tables" / f"{MISSING_SOURCES_TABLE}.csv"
    target.parent.mkdir(parents=True, exist_ok=True)
    with target.open("w", encoding="utf-8", newline="") as handle:
        writer = csv.writer(handle, lineterminator="\n")
        writer.writerow(names)
        writer.writerows([[row[c] for c in columns] for row in rows])
    return target


#: Columns of the raw missing-sources list renamed in the build's copy.
_SNAKE = {"what the paper took from it": "used_for"}


def _snake(column: str) -> str:
    return _SNAKE.get(column, "_".join(column.lower().split()))


def _table(header: Sequence[str], rows: Sequence[Sequence[str]], *, css: str = "", label: str) -> str:
    """An HTML table of already-escaped cells, in a labelled box that scrolls sideways (`layout.scroll_table`)."""
    return layout.scroll_table(header, rows, label=label, css=css)


def _number(value) -> str:
    if value is None:
        return "<td class='na'>—</td>"
    return f"<td class='num'>{_E(f'{float(value):.3g}')}</td>"


def _intro(model, export_path: Path | None) -> list[str]:
    from ..._version import __version__

    source = _E(str(export_path.name if export_path else "the committed coefficient JSON"))
    source = layout.link(f"{layout.DATA_DIR}/{paths.COEFFICIENTS_FILENAME}", source)
    return [
        "<h1>gaitdata: gait parameters for pedestrian mannequins, after Yi et al. 2013</h1>",
        "<p>Vehicle pre-collision tests drive a pedestrian mannequin across the car's path; its motors must "
        "swing hips, knees and shoulders as a person of its size moves at the test speed. "
        "Yi et al. (2013) turned published gait measurements into equations of speed for step length, step "
        "frequency and the hip and knee extrema with their timing in the gait cycle (Tables 1 and 2, Figures "
        "1-12). gaitdata reproduces that work from the source data that could be had, audits the published "
        "tables, refits them to measured data, and ships the result as one versioned coefficient file with a "
        "library and command line that plan the motors' joint trajectories.</p>",
        f"<p>Written by <code>gaitdata reproduce</code> (gaitdata {_E(__version__)}); numbers from {source} "
        "(this build's copy), "
        f"values {_E(model.values_version)}, content sha256 {_E(model.content_sha256[:16])}.</p>",
    ]


_SECTIONS = (("start", "Start here"), ("numbers", "Parameters at the test scenarios"),
             ("tables", "Tables 1 and 2 beside the refit"),
             ("validation", "Validation: the refit against held-out subjects"), ("errata", "Errata and their evidence"),
             ("figures", "Figures"), ("missing", "What the paper used that could not be had"),
             ("notebooks", "Notebooks"), ("dictionary", "Table dictionary"))


def _start_here() -> list[str]:
    return [
        "<nav class='contents' aria-label='contents'><b>Contents</b><ol>"
        + "".join(f"<li>{_a('#' + key, title)}</li>" for key, title in _SECTIONS) + "</ol></nav>",
        "<h2 id='start'>Start here</h2><ul class='start'>",
        "<li><b>You need numbers for a mannequin:</b> " + _a(explorer.PAGE_NAME, "pick height, speed and model set")
        + " (an interactive page, offline), " + _a(presets.PAGE_NAME, "every Euro NCAP and FMVSS No. 127 preset")
        + " (target, speed, start and stop, parameters, motor peaks, notes), or "
        + _a("#numbers", "the parameters at 3, 5 and 8 km/h") + "; for any speed and height, "
        "<code>gaitdata params --speed-kmh 5 --population child --height-cm 115</code>"
        "; for motor setpoints, <code>gaitdata trajectory</code> and the " + _a("html/trajectories.html",
                                                                               "trajectories notebook") + ".</li>",
        "<li><b>You want to know whether the paper's tables hold:</b> " + _a("#errata", "the errata")
        + " (every finding with its evidence), " + _a("#tables", "Tables 1 and 2 beside the refit")
        + ", and the " + _a("html/audit.html", "audit notebook") + ".</li>",
        "<li><b>You want to check a figure:</b> " + _a("#figures", "every figure in the paper's order")
        + ", each saying what is data, what is published and what is derived; every number behind it is in "
        + _a("#dictionary", "a table") + ".</li>",
        "<li><b>Words used throughout:</b> <i>published</i> = Yi et al. 2013 as printed, speed unit corrected; "
        "<i>refit</i> = this package's fit to measured data (the default of the library); <i>derived</i> = "
        "computed here (scaled by body size, recovered from printed coefficients, differenced); "
        "<i>% gait cycle</i>: 0 = heel contact.</li></ul>",
    ]


def _scenario_cell(column, name: str) -> str:
    """A value; a refit column's value taken from the published set is marked *, an extrapolated one †."""
    if column.absent or column.values.get(name) is None:
        return "<td class='na'>—</td>"
    origin = column.provenance.get(name, "")
    borrowed = column.model_set != "yi2013" and origin.startswith("yi2013")
    marks = ("*" if borrowed else "") + ("†" if name in column.outside_data else "")
    text = f"{float(column.values[name]):.3g}" + marks
    return f"<td class='num'>{_E(text)}</td>"


def _interval_cell(column, name: str) -> str:
    if column.absent or name not in column.intervals:
        return f"<td class='na'>{_E(numbers.PREDICTION_INTERVAL)}</td>"
    lo, hi = column.intervals[name]
    return f"<td class='num'>{_E(f'{lo:.3g} to {hi:.3g}')}</td>"


def _provenance_cell(scenario, name: str) -> str:
    """Where the refit columns' values of a parameter come from, in words (every distinct provenance once)."""
    origins = [c.provenance.get(name, "") for c in scenario.columns if c.model_set != "yi2013" and not c.absent]
    return _E("; ".join(dict.fromkeys(o for o in origins if o))) or "<td class='na'>—</td>"


def _leg_rule(model) -> str:
    """The adult's leg length / height the model applies (a computation, not a typed ratio)."""
    return f"{model.leg_length_m(population='adult', height_cm=180.0) / 1.80:.3f}"


def _scenario_section(model) -> list[str]:
    from ...parameters import DEFINITIONS

    parts = ["<h2 id='numbers'>Parameters at the test scenarios</h2>",
             "<p>An adult of 1.80 m and a child of 1.154 m at 3, 5 and 8 km/h, as <code>gaitdata params</code> "
             "gives them: <i>published</i> (Yi et al. 2013) against <i>refit</i>, with the refit's 95 % prediction "
             "interval (PI: where a new person's value falls; derived values have none). Both sets are scaled to the "
             "body height by dynamic similarity (leg length from height by the JSON's rule, one landmark, "
             f"trochanteric height: {_leg_rule(model)} x height for adults, the children's proportion of Snyder 1977 "
             "by stature; the JSON's <code>leg_length_landmark</code> block shows how the values move with another "
             "landmark). The gait row says which model answered: inside the narrow walk -> run band (an adult at "
             "8 km/h) the values are the planner's blend, the motion planned there, with its run weight (the 8 km/h "
             "presets run: a Froude number above the walk -> run transition). A model that cannot answer (no child "
             "model, a speed outside its data) says why below. The <i>source</i> column says where each refit "
             "value comes from. Every "
             "preset, with its own start, stop and motor peaks: " + _a(presets.PAGE_NAME, "the presets page")
             + "; any height and speed: " + _a(explorer.PAGE_NAME, "the explorer") + ".</p>"]
    for scenario in numbers.scenario_table(model):
        header, rows = ["parameter", "unit"], [["gait", ""]]
        for c in scenario.columns:
            header.append(f"{c.speed_kmh:g} km/h<br>{_E(c.model_set)}")
            rows[0].append(_E(c.gait) if c.gait else "<td class='na'>none</td>")
            if c.model_set != "yi2013":
                header.append(f"{c.speed_kmh:g} km/h<br>refit 95 % PI")
                rows[0].append("")
        header.append("source (refit)")
        rows[0].append("")
        for name in numbers.SCENARIO_PARAMETERS:
            row = [_E(name), _E(scenario.units.get(name, ""))]
            for c in scenario.columns:
                row.append(_scenario_cell(c, name))
                if c.model_set != "yi2013":
                    row.append(_interval_cell(c, name))
            rows.append(row + [_provenance_cell(scenario, name)])
        label = f"{scenario.population}, {scenario.height_cm / 100:g} m"
        parts.append(f"<h3 id='numbers-{_E(scenario.population)}'>{_E(label)}</h3>")
        parts.append(_table(header, rows, label=f"parameters of the {label}"))
        notes = sorted({n for c in scenario.columns for n in c.notes}
                       | {c.absent for c in scenario.columns if c.absent})
        if notes:
            parts.append("<ul>" + "".join(f"<li>{_E(n)}</li>" for n in notes) + "</ul>")
    parts.append("<p>* in a refit column: the refit has no value of its own and answers from the published set "
                 "(hip_range_deg, Table 1's hip joint range; the mannequin moves thigh_range_deg). † the speed lies "
                 "outside the data behind that value: extrapolated (the notes say which).</p>")
    parts.append("<details><summary>what each parameter is</summary><dl>" + "".join(
        f"<dt><code>{_E(name)}</code></dt><dd>{_E(DEFINITIONS.get(name, ''))}</dd>"
        for name in numbers.SCENARIO_PARAMETERS) + "</dl></details>")
    return parts


def _refit_section(model) -> list[str]:
    """How the refit was made where it is a choice: the leg-length landmark, pooling children, running's base."""
    refit = model.document["models"]["refit"]
    landmark = refit.get("leg_length_landmark") or {}
    walk = refit["populations"]["adult"]["walk"]["parameters"]
    run = refit["populations"]["adult"]["run"]
    parts = ["<h2 id='refit'>How the refit is made: leg length, pooling children, running's base</h2>"]
    if landmark:
        parts.append(f"<p><b>One leg-length landmark</b> for every scaling: {_E(landmark['landmark'])}. Adults: "
                     f"{landmark['adult_rule']['ratio']:.3f} x height ({_E(landmark['adult_rule']['derivation'])}); "
                     f"children: {_E(landmark['child_rule']['derivation'])}. Per data set: "
                     + "; ".join(f"{_E(k)}: {_E(v)}" for k, v in landmark["data_sets"].items()) + ".</p>")
        rows = [[_E(r["landmark"]), f"{r['leg_length_to_height_ratio']:.3f}", _E(r["parameter"]),
                 f"{r['speed_mps'] * 3.6:.3g} km/h, {r['height_m']:g} m", f"{r['value']:.4g}",
                 f"{r['change_pct']:+.2f} %",
                 f"{r['children_offset']:+.3g} (t {r['children_offset_t']:+.2f}, p {r['children_offset_p']:.3g})"]
                for r in landmark["sensitivity"]["rows"]]
        parts.append("<p>The scaling's sensitivity to the landmark (" + _E(landmark["sensitivity"]["method"])
                     + "):</p>")
        parts.append(_table(["landmark", "L / H", "parameter", "at", "value", "change", "children's offset"], rows,
                            label="the leg-length landmark's sensitivity"))
    tests = [[_E(name), _E(spec.get("children_support", "").split(":")[0]),
              f"{spec['children_offset']['offset']:+.4g}", f"{spec['children_offset']['se']:.3g}",
              f"{spec['children_offset']['t']:+.2f}", f"{spec['children_offset']['p_value']:.3g}"]
             for name, spec in walk.items() if "children_offset" in spec]
    parts.append("<p><b>Pooling children with adults is a test</b>: for every adult walking parameter the offset of "
                 "Schwartz 2008's children from the adults' curve (same degree, a population term, standard error "
                 "cluster-robust by subject and group); where it is significant (p < 0.05) the children's level is "
                 "removed (population term), elsewhere the two are pooled where that predicts a left-out adult "
                 "best (each entry's <code>children_support</code> and <code>children_offset</code>).</p>")
    parts.append(_table(["parameter", "form", "offset", "SE", "t", "p"], tests,
                        label="children's offset from the adults' curve"))
    parts.append(f"<p><b>Running rests on a thin base</b>: {_E(run.get('thin_base', ''))}.</p>")
    return parts


def _paper_section(model) -> list[str]:
    leg = model.leg_length_m(population="adult")
    parts = ["<h2 id='tables'>Tables 1 and 2 beside the refit</h2>",
             "<p>Each row as printed, as used (X in m/s; the printed cm/s is wrong for most Table 1 rows), its errata, "
             "and the refit: a polynomial in dimensionless speed v̂ = v / √(gL) and, derived at the 169 cm reference "
             f"adult (L = {leg:.3f} m), in m/s; both evaluated at one speed. Each polynomial says what it gives: the "
             "dimensionless step length s / L and cadence f √(L / g) (Hof 1996), an angle in deg, a timing in % gait "
             "cycle; the m/s form gives the parameter in its unit (m, steps/s, deg, % gait cycle) at that leg "
             "length. The published and refit values at the check speed are in the parameter's unit. Table 2's "
             "running rows are the paper's as printed; the refit beside them rests on a thin base (5 treadmill men, "
             "Hamner & Delp 2013).</p>"]
    rows_by_table: dict[int, list] = {}
    for row in numbers.paper_tables(model):
        rows_by_table.setdefault(row.table, []).append(row)
    for table, rows in rows_by_table.items():
        speed = rows[0].check_speed_mps
        header = ["parameter (unit)", "printed (X in its printed unit)", "as used (v in m/s)", "errata",
                  "refit in dimensionless speed: what it gives", f"refit in m/s at L = {leg:.3f} m (derived)",
                  "refit data", "refit domain", f"published at {speed:g} m/s", f"refit at {speed:g} m/s"]
        body = [[_E(f"{r.parameter} ({r.unit})"), _E(f"{r.printed} [X in {r.printed_x_unit}]"), _E(r.used),
                 _E("; ".join(r.errata)) or "none flagged", _E(r.refit_dimensionless), _E(r.refit_mps),
                 _E(r.refit_statistics), _E(r.refit_domain_mps), _number(r.published_value),
                 _number(r.refit_value) if not r.refit_origin.startswith("yi2013") else
                 "<td class='na'>(published: not refitted)</td>"] for r in rows]
        title = f"Table {table}: adult {'walking' if table == 1 else 'running'}"
        parts.append(f"<h3>{title}</h3>")
        parts.append(_table(header, body, css="wrap", label=title))
    return parts


def _errata_section(build: Path) -> list[str]:
    path = build / "tables" / "audit_findings.csv"
    parts = ["<h2 id='errata'>Errata and their evidence</h2>"]
    if not path.is_file():
        return parts + ["<p>The audit did not run in this build.</p>"]
    _, rows, _ = _read_csv(path)
    rank = {s: i for i, s in enumerate(SEVERITY_ORDER)}
    rows.sort(key=lambda r: rank.get(r["severity"], len(rank)))
    counts = {s: sum(r["severity"] == s for r in rows) for s in SEVERITY_ORDER}
    parts.append(f"<p>The audit's {len(rows)} findings ({', '.join(f'{n} {s}' for s, n in counts.items())}), every "
                 "cell in full. Errors are errata: the printed table is wrong as printed. The same list is "
                 + _a("tables/audit_findings.csv", "tables/audit_findings.csv")
                 + " and <code>gaitdata audit</code>.</p>")
    header = ["severity", "subject", "finding", "evidence"]
    for severity in SEVERITY_ORDER:
        chosen = [[_E(r["severity"]), _E(r["subject"]), _E(r["finding"]), _E(r["evidence"])]
                  for r in rows if r["severity"] == severity]
        if chosen:
            table = _table(header, chosen, css="wrap", label=f"{severity} findings")
            parts.append(f"<h3>{_E(severity)} ({len(chosen)})</h3>{table}" if severity == "error" else
                         f"<details><summary>{_E(severity)} ({len(chosen)})</summary>{table}</details>")
    return parts


def _figure_check(build: Path, name: str) -> str:
    record = build / "figure_checks" / f"{name}.json"
    if not record.is_file():
        return "<span class='check-bad'>figure check: not run</span>"
    problems = json.loads(record.read_text(encoding="utf-8"))["problems"]
    if not problems:
        return "<span class='check-ok'>figure check: no text outside the canvas or overlapping, no data hidden, " \
               "every axis labelled with its unit</span>"
    return (f"<span class='check-bad'>figure check: {len(problems)} problem(s)</span><ul>"
            + "".join(f"<li>{_E(p['kind'])}: {_E(p['detail'])}</li>" for p in problems) + "</ul>")


def _figure_data_links(build: Path, caption) -> str:
    """``data: tables/x.csv, ...``: the tables that hold the figure's numbers (those of this build)."""
    present = [name for name in caption.tables if (build / "tables" / f"{name}.csv").is_file()]
    if not present:
        command = f"; <code>{_E(caption.command)}</code> writes such data" if caption.command else ""
        return "<b>Data:</b> no table (the figure draws the library's output directly)" + command
    return "<b>Data tables:</b> " + ", ".join(_a(f"tables/{name}.csv", f"tables/{name}.csv") for name in present)


def _figures_section(build: Path) -> list[str]:
    names = [p.stem for p in (build / "figures").glob("*.png")] if (build / "figures").is_dir() else []
    parts = [f"<h2 id='figures'>Figures ({len(names)})</h2>",
             "<p>In the paper's order: <i>Paper Fig. N</i> is the paper's Figure N redrawn; <i>Check</i> is one of "
             "this package's own figures (a table of the paper against data, the audit, the planned motion). "
             "Published equations are solid where the paper fitted them and dotted beyond; measured values are "
             "filled markers, derived ones hollow; this package's fits are dashed.</p>"]
    for name in captions.figure_order(names):
        c = captions.FIGURES.get(name)
        src = f"figures/{name}.png"
        if c is None:
            text = f"<b>{_E(name)}</b>: no caption (add it to gaitdata.pipeline.report.captions.FIGURES)"
        else:
            c = captions.render(c)
            text = (f"<b>{_E(c.label)}: {_E(c.title)}</b> ({_E(c.paper)}). {_E(c.shows)}<br><b>Measured data:</b> "
                    f"{_E(c.data)}<br><b>Published:</b> {_E(c.published)}<br><b>Derived:</b> {_E(c.derived)}<br>"
                    + _figure_data_links(build, c) + " · "
                    + _a(f"html/{Path(c.notebook).stem}.html", f"notebook: {Path(c.notebook).stem}"))
        parts.append(f"<figure id='fig-{_E(name)}'><a href='{_E(src)}'><img src='{_E(src)}' "
                     f"alt='{_E(captions.alt_text(name))}'></a><figcaption>{text}<br>{_figure_check(build, name)}"
                     f" · {_a(src, 'the figure: ' + src)}</figcaption></figure>")
    return parts


def _missing_section(build: Path) -> list[str]:
    path = build / "tables" / f"{MISSING_SOURCES_TABLE}.csv"
    parts = ["<h2 id='missing'>What the paper used that could not be had</h2>"]
    if not path.is_file():
        return parts + ["<p>(missing_sources.csv was not copied into this build)</p>"]
    columns, rows, _ = _read_csv(path)
    parts.append("<p>" + _E(missing_sources_note()) + " A gap stays a gap: nothing was estimated to fill it. ("
                 + _a(f"tables/{MISSING_SOURCES_TABLE}.csv", "as CSV") + ")</p>")
    parts.append(_table([_E(c) for c in columns], [[_E(r[c]) for c in columns] for r in rows], css="wrap",
                        label="missing sources"))
    return parts


def _notebook_title(path: Path) -> str:
    import nbformat

    from .pages import notebook_title

    try:
        return notebook_title(nbformat.read(path, as_version=4))
    except (OSError, ValueError):  # pragma: no cover - an unreadable copy
        return ""


def _notebooks_section(build: Path, seconds: dict, skipped: Sequence[str], catalogue: Sequence[str]) -> list[str]:
    rows = []
    for number, name in enumerate(catalogue, 1):
        stem, copy = Path(name).stem, build / "notebooks" / name
        page = build / "html" / f"{stem}.html"
        title = _notebook_title(copy) if copy.is_file() else ""
        link = _a(f"html/{stem}.html", title or stem) if page.is_file() else \
            _E(stem) + (" (not written yet; skipped)" if name in skipped else " (not built)")
        took = f"{seconds[name]:.1f}" if name in seconds else ("kept from the previous build" if copy.is_file() else "")
        rows.append([str(number), link, _a(f"notebooks/{name}", name) if copy.is_file() else "", _E(took)])
    return ["<h2 id='notebooks'>Notebooks</h2>", "<p>Each says in its first cell what the paper shows, which of "
            "the paper's data are missing and which real data are shown instead.</p>",
            _table(["#", "notebook (HTML page)", "executed copy", "seconds (last run)"], rows, label="notebooks")]


def _dictionary_section(build: Path) -> list[str]:
    tables = sorted((build / "tables").glob("*.csv")) if (build / "tables").is_dir() else []
    parts = [f"<h2 id='dictionary'>Table dictionary ({len(tables)} tables)</h2>",
             "<p>Every CSV: what it holds, who writes it, and every column with its unit. A column's unit is in its "
             "name where the name ends in one (_mps m/s, _m m, _deg deg, _pct % gait cycle, _steps_per_s, _hat "
             "dimensionless); long tables give each row's unit in a <code>unit</code> column.</p>"]
    for path in tables:
        columns, rows, _ = _read_csv(path)
        entry = dictionary.TABLES.get(path.stem)
        about = entry.text if entry else "not described (add it to gaitdata.pipeline.report.dictionary.TABLES)"
        body = []
        for column in columns:
            info = dictionary.describe(path.stem, column)
            body.append([f"<code>{_E(column)}</code>", _E(info.unit if info else "?"),
                         _E(info.text if info else "not described")])
        parts.append(f"<details id='table-{_E(path.stem)}'><summary><code>{_E(path.name)}</code>: "
                     f"{_E(about)} ({len(rows)} rows x {len(columns)} columns"
                     + (f"; {_E(entry.notebook)}" if entry else "") + ")</summary><p>"
                     + _a('tables/' + path.name, f"download tables/{path.name}") + "</p>"
                     + _table(["column", "unit", "what it holds"], body, label=f"columns of {path.name}")
                     + "</details>")
    return parts


def write_index(build: Path, *, seconds: dict[str, float], skipped: Sequence[str], catalogue: Sequence[str],
                model=None, export_path: Path | None = None, pages: bool = True,
                validation: bool = True) -> Path:
    """Write ``build/index.html`` (see the module docstring) and return its path.

    Parameters
    ----------
    build : path
        The build directory the page describes (its figures, tables and notebooks).
    seconds : dict of str to float
        Seconds per executed notebook.
    skipped : sequence of str
        Notebooks of the catalogue that do not exist yet.
    catalogue : sequence of str
        Every notebook, in the report's order.
    model : gaitdata.GaitModel, optional
        Where the numbers come from (default: the coefficient JSON at ``export_path``, or the packaged one).
    export_path : path, optional
        The coefficient JSON this run exported.
    pages : bool
        Also write ``explorer.html`` and ``presets.html`` (default True).
    validation : bool
        Run the validation benchmark for its section and ``tables/validation_summary.csv``
        (default True; see `validation_summary.compute`); False: the section says it was not run.

    Returns
    -------
    pathlib.Path
    """
    from ... import GaitModel

    build = Path(build)
    if model is None:
        model = GaitModel.load(export_path) if export_path is not None else GaitModel.load()
    copy_missing_sources(build)
    facts = layout.about(model)
    files = layout.downloads(build, model, export_path, tables=pages)
    parts = (_intro(model, export_path) + _start_here() + _scenario_section(model) + _refit_section(model)
             + _paper_section(model))
    if pages:  # the pages linked from "start here"
        explorer.write_explorer(build, model, facts=facts, files=files)
        presets.write_presets(build, model, facts=facts, files=files)
    parts += validation_summary.section(*(validation_summary.compute(build) if validation else
                                          (None, "left out (gaitdata reproduce --no-validation)")))
    parts += _errata_section(build) + _figures_section(build) + _missing_section(build)
    parts += _notebooks_section(build, seconds, skipped, catalogue) + _dictionary_section(build)
    path = build / "index.html"
    path.write_text(layout.page("gaitdata: reproduction and audit of Yi et al. 2013", parts, facts=facts,
                                files=files, index=True), encoding="utf-8")
    return path
