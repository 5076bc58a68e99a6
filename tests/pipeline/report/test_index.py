"""The report's first page and its notebook pages, on the shared build (conftest.py)."""

from __future__ import annotations

import csv
import html
import re
from pathlib import Path

import numpy as np
import pytest

from gaitdata.pipeline import paths
from gaitdata.pipeline.report import captions, dictionary, index, numbers, pages, reproduce


@pytest.fixture(scope="module")
def index_html(build) -> str:
    return (build.build_dir / "index.html").read_text(encoding="utf-8")


def test_index_has_every_section(index_html):
    for key, title in index._SECTIONS:
        assert f"id='{key}'" in index_html and title in index_html


def test_figures_appear_in_the_papers_order_with_captions(index_html):
    positions = [index_html.index(f"src='figures/{name}.png'") for name in captions.FIGURES]
    assert positions == sorted(positions)
    assert index_html.index("figure2_step_functions.png") < index_html.index("figure10_running_thigh_cycle_pct.png")
    assert "no caption" not in index_html
    for caption in captions.FIGURES.values():
        assert caption.title in index_html.replace("&#x27;", "'")


def test_every_table_and_column_is_in_the_dictionary(build):
    lacking = []
    for path in sorted((build.build_dir / "tables").glob("*.csv")):
        with path.open(encoding="utf-8") as handle:
            header = next(csv.reader(line for line in handle if not line.startswith("#")))
        lacking += dictionary.missing(path.stem, header)
    assert lacking == [], "describe them in gaitdata.pipeline.report.dictionary"


def test_every_table_column_has_a_unit_and_a_description():
    for name, table in dictionary.TABLES.items():
        assert table.text and table.notebook, name
        for column, info in {**dictionary.COLUMNS, **table.columns}.items():
            assert info.unit.strip() and info.text.strip(), (name, column)


def test_the_missing_sources_are_in_the_build_and_on_the_page(build, index_html, page_tables):
    """The build's copy opens with plain pandas.read_csv (no # lines), snake_case names, every source's row."""
    import pandas as pd

    source = paths.raw_dir() / "yi2013" / "missing_sources.csv"
    copy = build.build_dir / "tables" / f"{index.MISSING_SOURCES_TABLE}.csv"
    table = pd.read_csv(copy)
    assert list(table.columns) == ["reference", "study", "used_for", "status"]
    assert all(re.fullmatch(r"[a-z_]+", c) for c in table.columns)
    raw = pd.read_csv(source, comment="#")
    assert table["study"].tolist() == raw["study"].tolist() and table["used_for"].tolist() == raw.iloc[:, 2].tolist()
    rows = [r for r in page_tables(index_html).tables if r[0] == "missing"][0][1]
    assert [row[0] for row in rows[1:]] == raw["reference"].tolist()
    assert html.escape(index.missing_sources_note()) in index_html  # the raw file's comment, on the page


def test_errata_are_every_finding_errors_first_in_full(build, index_html, page_tables):
    with (build.build_dir / "tables" / "audit_findings.csv").open(encoding="utf-8") as handle:
        findings = list(csv.DictReader(handle))
    severities = [f["severity"] for f in findings]
    assert severities == sorted(severities, key=["error", "warning", "info"].index)  # the CSV too
    errata = [rows for heading, rows in page_tables(index_html).tables if heading == "errata"]
    cells = [row for rows in errata for row in rows[1:]]
    assert len(cells) == len(findings)
    longest = max(findings, key=lambda f: len(f["evidence"]))
    assert len(longest["evidence"]) > 200 and any(row[3] == longest["evidence"] for row in cells)


@pytest.mark.parametrize("population, height_cm", numbers.SCENARIOS)
def test_scenario_numbers_are_what_gaitdata_params_says(index_html, capsys, page_tables, gaitdata_params,
                                                        population, height_cm):
    """Values and 95 % prediction intervals to 3 significant digits, as ``gaitdata params --json`` prints them."""
    rows = [rows for h, rows in page_tables(index_html).tables if h == f"numbers-{population}"][0]
    header, by_name = rows[0], {row[0]: row for row in rows[1:]}
    checked = 0
    for column, title in enumerate(header[2:], 2):
        if title.endswith("PI") or not title[0].isdigit():  # an interval, or the source column
            continue
        speed_kmh, model_set = float(title.split()[0]), title.split()[-1]
        has_interval = column + 1 < len(header) and header[column + 1].endswith("PI")
        status = gaitdata_params(capsys, speed_kmh, population, height_cm, model_set)
        if status is None:  # the model cannot answer: the page shows no number
            assert by_name["gait"][column] == "none"
            assert all(by_name[n][column] == "—" for n in ("step_length_m", "hip_flexion_pct"))
            continue
        values, intervals = status["values"], status.get("prediction_interval_95", {})
        weight = status.get("run_weight") or 0.0  # inside the walk -> run band the page says the blend's weight
        blend = f" (run weight {weight:.2f})" if 0.0 < weight < 1.0 else ""
        assert by_name["gait"][column] == status["gait"] + blend
        for name in ("step_length_m", "step_frequency_steps_per_s", "knee_swing_flexion_deg", "hip_flexion_pct"):
            shown = by_name[name][column]
            if shown == "—":
                assert values.get(name) is None, (name, title)
                continue
            assert ("†" in shown) == (name in status.get("outside_data_mps", {})), (name, title)  # extrapolated
            assert float(shown.rstrip("*†")) == pytest.approx(float(values[name]), rel=5e-3), (name, title)
            checked += 1
            if has_interval:
                lo, hi = (float(x) for x in by_name[name][column + 1].split(" to "))
                assert (lo, hi) == pytest.approx(tuple(intervals[name]), rel=5e-3, abs=1e-3), (name, title)
        if has_interval:
            assert by_name["cadence_steps_per_min"][column + 1] == numbers.PREDICTION_INTERVAL  # derived: none
    assert checked >= 8


def test_tables_1_and_2_say_what_each_column_gives(build, index_html, page_tables):
    """A dimensionless polynomial says it gives s / L or f √(L / g) (not m, steps/s); a value derived from the refit's
    extrema says so and is shown; only a parameter gaitdata params answers from the published set says "not refitted".
    """
    from gaitdata import GaitModel

    model = GaitModel.load(build.export_path)
    tables = [rows for heading, rows in page_tables(index_html).tables if heading == "tables"]
    assert len(tables) == 2
    checked = set()
    for gait, rows in zip(("walk", "run"), tables):
        header = rows[0]
        gives, value = header.index("refit in dimensionless speed: what it gives"), len(header) - 1
        refit = model.document["models"]["refit"]["populations"]["adult"][gait]["parameters"]
        provenance = model.params(numbers.CHECK_SPEEDS_MPS[gait], population="adult", gait=gait).provenance
        for row in rows[1:]:
            name, unit = re.match(r"(\w+) \((.*)\)$", row[0]).groups()
            spec = refit.get(name)
            if spec is not None:
                expected = {"length": "s / L = ", "frequency": "f √(L / g) = "}.get(spec.get("scaling"),
                                                                                  f"{name} ({unit}) = ")
                assert row[gives].startswith(expected), (gait, name, row[gives])
                checked.add(spec.get("scaling"))
            elif provenance[name] == "derived":
                assert "derived from the refit's extrema" in row[gives] and "not refitted" not in " ".join(row)
                assert re.match(r"^[-−]?\d", row[value]), (gait, name, row[value])  # the derived value is shown
                checked.add("derived")
            else:
                assert provenance[name].startswith("yi2013") and "not refitted" in row[gives], (gait, name)
                assert row[value] == "(published: not refitted)", (gait, name)
    assert {"length", "frequency", "derived"} <= checked


def test_index_escapes_what_it_prints(tmp_path):
    build = tmp_path / "build"
    (build / "figures").mkdir(parents=True)
    (build / "tables").mkdir()
    (build / "figures" / "<script>alert(1)<img src=x onerror=alert(2)>.png").write_bytes(b"\x89PNG\r\n\x1a\n")
    (build / "tables" / "t<b>x.csv").write_text("a<i>,b\n<script>,2\n")
    text = index.write_index(build, seconds={}, skipped=[], catalogue=reproduce.NOTEBOOKS, pages=False,
                            validation=False).read_text(encoding="utf-8")
    assert "<script>" not in text and "<img src=x" not in text and "<b>x" not in text and "a<i>" not in text
    assert "&lt;script&gt;alert(1)&lt;img src=x onerror=alert(2)&gt;" in text


# -- the notebook pages -------------------------------------------------------------------------------

@pytest.mark.parametrize("name", reproduce.NOTEBOOKS)
def test_every_notebook_page_has_a_title_a_back_link_and_contents_and_no_script(build, name):
    import nbformat

    page = (build.build_dir / "html" / f"{Path(name).stem}.html").read_text(encoding="utf-8")
    title = pages.notebook_title(nbformat.read(build.build_dir / "notebooks" / name, as_version=4))
    assert title and f"<title>{title}</title>" in page.replace("&#39;", "'").replace("&amp;", "&")
    assert 'href="../index.html"' in page
    assert "<p>Contents:</p><ol><li><a href=\"#" in page
    assert "<script" not in page.lower()
    assert not re.search(r"""(src|href)=["']?(https?:)?//""", page)


# -- tidy tables, the validation section, the presets page -------------------------------------------------

NUMBER = re.compile(r"[-+]?(\d+\.?\d*|\.\d+)([eE][-+]?\d+)?|nan|inf|-inf|")


def _written_tables(build):
    for path in sorted((build.build_dir / "tables").glob("*.csv")):
        with path.open(encoding="utf-8") as handle:
            rows = list(csv.DictReader(line for line in handle if not line.startswith("#")))
        yield path.stem, list(rows[0]) if rows else [], rows


def test_every_table_is_tidy(build):
    """One value per cell (no cell of a non-text column holds a list of numbers), and every numeric column's unit
    is in its name, or it is unitless (count, flag, ratio), or the table gives each row's unit.
    """
    from gaitdata.pipeline.report import tidy

    lists, units = [], []
    for name, columns, rows in _written_tables(build):
        numeric = [c for c in columns if any(r[c] for r in rows) and all(NUMBER.fullmatch(r[c]) for r in rows)]
        units += dictionary.unit_problems(name, columns, numeric)
        for column in columns:
            info = dictionary.describe(name, column)
            found = tidy.list_cells(r[column] for r in rows)
            if found and (info is None or info.unit != "text"):
                lists.append(f"{name}.{column}: {found[0]!r}")
    assert lists == [] and units == []


def test_the_tidy_check_finds_lists_and_missing_units():
    from gaitdata.pipeline.report import tidy

    assert tidy.list_cells(["1.2, 3.2, 3.9, 9", "0.30-0.56 m/s", "1.2 m/s: 95", "[1, 2]", "0.5", "-3", "free"]) == [
        "1.2, 3.2, 3.9, 9", "0.30-0.56 m/s", "1.2 m/s: 95", "[1, 2]"]
    assert dictionary.unit_problems("audit_step_product", ["table", "step_frequency"], ["step_frequency"])
    assert not dictionary.unit_problems("audit_step_product", ["step_frequency_steps_per_s"],
                                        ["step_frequency_steps_per_s"])


def test_the_validation_section_is_the_benchmark(tmp_path, page_tables, monkeypatch):
    """On one data set (the whole benchmark takes minutes): the CSV, the counts and every row are the package's."""
    from gaitdata.pipeline import validation
    from gaitdata.pipeline.report import validation_summary

    # the package's rows as compute() got them from validation_rows (computed once: they take seconds)
    calls, validation_rows = [], validation.validation_rows
    monkeypatch.setattr(validation, "validation_rows",
                        lambda *args, **kwargs: calls.append((args, kwargs, validation_rows(*args, **kwargs)))
                        or calls[-1][2])
    summary, error = validation_summary.compute(tmp_path, datasets=["oberg1994"])
    assert error is None
    assert [(args, kwargs) for args, kwargs, _ in calls] == [((["oberg1994"],), {})]
    expected = validation.summary_table(calls[0][2])
    assert len(summary) == len(expected) > 0
    written = list(csv.DictReader((tmp_path / "tables" / "validation_summary.csv").open(encoding="utf-8")))
    assert [r["quantity"] for r in written] == expected["quantity"].tolist()
    assert dictionary.missing("validation_summary", written[0].keys()) == []
    text = "\n".join(validation_summary.section(summary, None))
    counts = [rows for heading, rows in page_tables(text).tables if heading == "validation"][0]
    assert counts[1][0] == "oberg1994" and int(counts[1][2]) == int(expected["within"].sum())
    assert f"<b>{int(expected['within'].sum())} of {len(expected)}</b>" in text


def test_the_index_says_when_the_validation_did_not_run(index_html):
    assert "The validation did not run in this build" in index_html


def test_the_presets_page_has_every_preset_with_its_numbers(build, page_tables):
    from gaitdata import GaitModel
    from gaitdata.scenarios import presets, steady_parameters

    text = (build.build_dir / "presets.html").read_text(encoding="utf-8").replace("&#x27;", "'")
    model = GaitModel.load(build.export_path)
    tables = page_tables(text).tables
    for preset in presets():
        assert f"id='{preset.name}'" in text
        mine = [rows for heading, rows in tables if heading == preset.name]
        facts = dict(row for row in mine[0][1:])
        assert facts["target"].endswith(f"{preset.height_m:g} m") and f"{preset.speed_kmh:.4g} km/h" in facts["speed"]
        if not preset.moving:
            continue
        steady = {row[0]: row[1] for row in mine[1][1:]}
        truth = steady_parameters(model, preset)  # the preset's own gait at its speed: the motion planned there
        assert float(steady["step_length_m"]) == pytest.approx(float(truth["step_length_m"]), rel=5e-4)
        assert {row[0] for row in mine[2][1:]} == {"hip_left", "hip_right", "knee_left", "knee_right",
                                                   "shoulder_left", "shoulder_right"}
    assert "the protocol says 'running', the data say walk" in text  # Euro NCAP's child at 5 km/h walks, and says so


def test_the_presets_page_gives_every_parameter_with_its_interval(build, page_tables):
    """Every value gaitdata params gives at a preset's steady speed, its 95 % interval where it has one, no 'None',
    the arms as the plan moves them, and no reference a reader cannot follow (an issue number).
    """
    from gaitdata import GaitModel
    from gaitdata.scenarios import presets, steady_parameters

    text = (build.build_dir / "presets.html").read_text(encoding="utf-8").replace("&#x27;", "'")
    assert "None" not in re.sub(r"<[^>]+>", " ", text) and not re.search(r"\bissue \d+", text)
    model = GaitModel.load(build.export_path)
    tables = page_tables(text).tables
    for preset in presets():
        mine = [rows for heading, rows in tables if heading == preset.name]
        facts = dict(row for row in mine[0][1:])
        assert facts["arms"].startswith("still" if preset.shoulder_factor == 0 else "swing as measured"), preset.name
        if not preset.moving:
            continue
        truth = steady_parameters(model, preset)  # the preset's own gait (8 km/h: run, by its Froude number)
        rows = {row[0]: row for row in mine[1][1:]}
        assert set(rows) == set(truth), preset.name
        for name, (lo, hi) in truth.prediction_intervals.items():
            assert rows[name][2] == f"{float(lo):.4g} to {float(hi):.4g}", (preset.name, name)


def test_every_preset_has_its_figure_and_it_passes_the_figure_check(build):
    """presets/preset_<name>.png for every preset, shown on the page, with no figure-check problem listed."""
    from gaitdata.pipeline.report.presets import FIGURE_DIR
    from gaitdata.scenarios import presets

    text = (build.build_dir / "presets.html").read_text(encoding="utf-8")
    for preset in presets():
        name = f"{FIGURE_DIR}/preset_{preset.name}.png"
        assert (build.build_dir / name).stat().st_size > 10_000 and f"src='{name}'" in text, name
    assert "Figure check:" not in text


#: The planned cycle's extremum against the printed value: the planner passes through each extremum
#: (0.1 deg, as tests/runtime/test_scenarios.py asks of ``scenario show``) plus half the printed last digit.
PLANNED_ABS_DEG = 0.1
#: Samples of the planned cycle (0.005 % apart: the sampled maximum is the extremum to far below 0.1 deg).
CYCLE_POINTS = 20001


def _printed(cell: str) -> float:
    return float(cell.rstrip("*†‡! "))


def _half_digit(cell: str) -> float:
    """Half a unit of the last digit printed in ``cell`` (3.14 -> 0.005; 31 -> 0.5)."""
    digits = cell.rstrip("*†‡! ").lstrip("-−").split("e")[0]
    return 0.5 * 10.0 ** -(len(digits.split(".")[1]) if "." in digits else 0)


def _planned_extrema(model, speed_mps: float, **options) -> dict[str, float]:
    """The planned steady cycle's hip and knee extrema (deg) and its step frequency (steps/s)."""
    from gaitdata import trajectory

    cycle = trajectory.plan_cycle(model, speed_mps, points=CYCLE_POINTS, **options)
    hip, knee = np.asarray(cycle["hip_deg"]), np.asarray(cycle["knee_deg"])
    return {"hip_flexion_deg": hip.max(), "hip_extension_deg": hip.min(), "knee_swing_flexion_deg": knee.max(),
            "step_frequency_steps_per_s": 2.0 * trajectory.stride_frequency_hz(model, speed_mps, **options)}


def _assert_planned(shown: dict[str, str], planned: dict[str, float], where: str) -> int:
    for name, value in planned.items():
        tolerance = _half_digit(shown[name]) + (PLANNED_ABS_DEG if name.endswith("_deg") else 1e-9)
        assert _printed(shown[name]) == pytest.approx(value, abs=tolerance), (where, name, shown[name], value)
    return len(planned)


def test_printed_steady_values_are_the_planned_cycles_extrema(build, page_tables):
    """The presets page's and the index's steady values (every speed, 8 km/h too) are the extrema of the cycle the
    planner plans there (hip flexion and extension, knee swing flexion) and its step frequency.
    """
    from gaitdata import GaitModel
    from gaitdata.scenarios import presets

    model = GaitModel.load(build.export_path)
    text = (build.build_dir / "presets.html").read_text(encoding="utf-8").replace("&#x27;", "'")
    tables = page_tables(text).tables
    checked, speeds = 0, set()
    for preset in (p for p in presets() if p.moving):
        rows = [rows for heading, rows in tables if heading == preset.name][1]
        options = preset.plan_options(model=model)
        planned = _planned_extrema(model, preset.speed_mps, population=options["population"],
                                   height_cm=options["height_cm"], gait=options["gait"])
        checked += _assert_planned({row[0]: row[1] for row in rows[1:]}, planned, preset.name)
        speeds.add(preset.speed_kmh)
    index_text = (build.build_dir / "index.html").read_text(encoding="utf-8")
    for population, height_cm in numbers.SCENARIOS:
        rows = [rows for h, rows in page_tables(index_text).tables if h == f"numbers-{population}"][0]
        header, by_name = rows[0], {row[0]: row for row in rows[1:]}
        for column, title in enumerate(header):
            if not (title[:1].isdigit() and title.endswith("refit")) or by_name["gait"][column] == "none":
                continue
            speed_kmh = float(title.split()[0])
            planned = _planned_extrema(model, speed_kmh / 3.6, population=population, height_cm=height_cm)
            checked += _assert_planned({name: row[column] for name, row in by_name.items()}, planned,
                                       f"index {population} {title}")
            speeds.add(speed_kmh)
    assert 8.0 in speeds and checked >= 4 * 10


# -- what every page holds: no machine path, no raw warning, real alt text; the take-away data --------------

def _pages(build):
    from gaitdata.pipeline.report import browser

    return browser.report_pages(build.build_dir)


def test_no_page_holds_a_path_of_the_machine_that_built_it(build):
    """No page names the repository, the build, the home or temporary directory or the Python installation."""
    import sys
    import tempfile

    from gaitdata.pipeline.report import browser

    roots = [paths.repo_root(), build.build_dir, build.build_dir.parent, Path.home(), Path(tempfile.gettempdir()),
             Path(sys.prefix)]
    found = {str(p.relative_to(build.build_dir)): browser.machine_paths(p.read_text(encoding="utf-8"), roots=roots)
             for p in _pages(build)}
    assert {page: paths_ for page, paths_ in found.items() if paths_} == {}


def test_every_scroll_box_of_a_page_has_a_name_of_its_own(build):
    """A screen reader lists a page's labelled regions by name: no two boxes of one page share one (landmark-unique)."""
    for page in _pages(build)[:3]:  # the report's own pages (the notebook pages' boxes are nbconvert's, unlabelled)
        labels = re.findall(r"role='region' tabindex='0' aria-label='([^']*)'", page.read_text(encoding="utf-8"))
        repeated = sorted({label for label in labels if labels.count(label) > 1})
        assert labels and repeated == [], (page.name, repeated)


def test_no_page_shows_a_raw_warning(build):
    """A cell's stderr (a Python warning with its source path and line) is a one-line note, never a red block; no
    page holds a warning in Python's format or a traceback, and the notebook pages' notes are one line per warning.
    """
    notes = 0
    for page in _pages(build):
        text = page.read_text(encoding="utf-8")
        name = str(page.relative_to(build.build_dir))
        assert 'data-mime-type="application/vnd.jupyter.stderr"' not in text, name  # an output block, not CSS
        assert not re.search(r"\.py:\d+: \w+Warning|Traceback \(most recent call last\)", text), name
        for note in re.findall(r"<div class=.gaitdata-note. role=.note.>(.*?)</div>", text, re.DOTALL):
            lines = html.unescape(note).splitlines()
            assert len(lines) == len(set(lines)), (name, note)  # each warning once
            notes += sum(line.startswith("gaitdata: warning: ") for line in lines)
    assert notes >= 1  # the notebooks do warn (extrapolated values): the notes are there, as one line each


def test_every_notebook_figure_has_its_caption_as_alt_text(build):
    """Every image of a notebook page has real alternative text (the figure's caption), not nbconvert's placeholder."""
    count = 0
    for page in sorted((build.build_dir / "html").glob("*.html")):
        text = page.read_text(encoding="utf-8")
        images = re.findall(r"<img\b[^>]*>", text)
        count += len(images)
        for image in images:
            alt = re.search(r'alt="([^"]*)"', image)
            assert alt and len(alt.group(1)) > 20 and "No description" not in alt.group(1), (page.name, image[:80])
    assert count == len(list((build.build_dir / "figures").glob("*.png")))


def test_every_figure_is_labelled_and_links_its_tables(build, index_html):
    """Paper Fig. N or Check: ..., and a link to each table that holds its numbers (each table exists), or the
    command that writes such data for a figure drawn from the library's output.
    """
    for name, caption in captions.FIGURES.items():
        assert caption.label.startswith(("Paper Fig. ", "Check: ")), name
        if caption.label.startswith("Paper Fig. "):
            assert caption.label.removeprefix("Paper ") == caption.paper.replace("Figure", "Fig."), name
        block = index_html[index_html.index(f"id='fig-{name}'"):]
        block = block[:block.index("</figure>")]
        assert html.escape(caption.label) in block, name
        for table in caption.tables:
            assert (build.build_dir / "tables" / f"{table}.csv").is_file(), (name, table)
            assert f"href='tables/{table}.csv'" in block, (name, table)
        if not caption.tables:  # drawn from the library: the command that writes such data (test_commands runs it)
            assert caption.command.startswith("gaitdata ") and f"<code>{html.escape(caption.command)}</code>" in block


def test_the_header_says_version_commit_citation_and_licences(build, index_html):
    """Every page of the report's own says the gaitdata version and commit; the footer cites both works in full."""
    from gaitdata import __version__
    from gaitdata.pipeline.report import layout

    commit = layout.commit()
    for name in ("index.html", "presets.html", "explorer.html"):
        text = (build.build_dir / name).read_text(encoding="utf-8")
        assert f"gaitdata {__version__}, commit {html.escape(commit)}" in text, name
        assert html.escape(layout.YI2013_CITATION) in text and "<main>" in text, name
        assert f"Code: {layout.CODE_LICENCE}" in text, name
        for folder in layout.data_licences():
            assert f"data/raw/{folder}" in text, (name, folder)


def test_the_data_to_take_away_is_in_the_build(build, index_html):
    """The coefficient JSON (which validates) and its schema, the lookup tables as JSON and C, linked from the pages."""
    import json

    from gaitdata import cli, document

    data = build.build_dir / "data"
    coefficients = data / paths.COEFFICIENTS_FILENAME
    assert document.read(coefficients)["format"] == "gaitdata-coefficients"
    assert coefficients.read_bytes() == build.export_path.read_bytes()
    assert json.loads((data / paths.SCHEMA_FILENAME).read_text(encoding="utf-8"))["$schema"]
    assert cli.main(["validate", str(coefficients)]) == 0
    for population, height in (("adult", "180"), ("child", "115.4")):
        stem = f"gaitdata-table-{population}-{height}cm"
        table = json.loads((data / f"{stem}.json").read_text(encoding="utf-8"))
        assert table["table"]["population"] == population and table["table"]["height_cm"] == float(height)
        assert table["coefficients"]["path"] == paths.COEFFICIENTS_FILENAME  # the file beside it, no machine path
        assert "gd_" in (data / f"{stem}.c").read_text(encoding="utf-8") and (data / f"{stem}.h").is_file()
        assert f"href='data/{stem}.json'" in index_html and f"href='data/{stem}.c'" in index_html


# -- captions against the data they describe -------------------------------------------------------------

def _figure_block(index_html: str, name: str) -> str:
    block = index_html[index_html.index(f"id='fig-{name}'"):]
    return html.unescape(block[:block.index("</figure>")])


def test_captions_state_the_counts_of_the_data_they_describe(build, index_html):
    """Each count a caption states is the count of its data, computed here from the loaders themselves."""
    from gaitdata.pipeline.measured import subject_extrema
    from gaitdata.pipeline.models import running
    from gaitdata.pipeline.models import walking as refit

    runners, groups, walkers = running.measured_extrema(), refit.adult_walking_step_groups(), \
        subject_extrema("schreiber2019")
    for name in ("figure6_running_step_length_frequency", "figure7_running_knee_angles",
                 "figure8_running_knee_cycle_pct", "figure9_running_thigh_angles", "figure10_running_thigh_cycle_pct"):
        block = _figure_block(index_html, name)
        assert f"{runners['subject'].nunique()} runners at " in block, name
        assert f"{len(runners)} subject x speed means" in block, name
    counts = groups.groupby("source").size()
    block = _figure_block(index_html, "figure1_steps_vs_speed")
    assert f"Öberg 1993 ({counts['oberg1993']} groups" in block
    assert f"Hollman 2011 ({counts['hollman2011']} groups" in block
    block = _figure_block(index_html, "figure2_step_functions")
    assert f"Schreiber 2019, {walkers['subject'].nunique()} adults" in block
    assert f"the {len(groups)} group means" in block


def test_no_page_keeps_the_old_running_data(build):
    """'two adults', '8 points from 2 people', 'o subject 01, s subject 02': gone from every page and table."""
    stale = re.compile(r"\btwo adults|\b8 points|\b2 people|subject 01, s subject 02|\b2 subjects x 4 speeds"
                       r"|both subjects")
    found = [p.name for p in [*_pages(build), *(build.build_dir / "tables").glob("*.csv")]
             if stale.search(p.read_text(encoding="utf-8"))]
    assert found == []


def test_a_captions_counts_follow_its_data(monkeypatch):
    """With three runners and two speeds the running caption says so: the text is built from the data."""
    from gaitdata.pipeline.models import running

    measured = running.measured_extrema()
    fewer = measured[measured["subject"].isin(sorted(measured["subject"].unique())[:3]) & (measured["speed_mps"] < 4)]
    monkeypatch.setattr(running, "measured_extrema", lambda *args, **kwargs: fewer)
    captions.facts.cache_clear()
    try:
        text = captions.render(captions.FIGURES["figure7_running_knee_angles"]).data
        assert "3 runners at 2 and 3 m/s" in text and f"{len(fewer)} subject x speed means" in text
    finally:
        captions.facts.cache_clear()
