"""The report's first page and its notebook pages, on the shared build (conftest.py)."""

from __future__ import annotations

import csv
import re
from pathlib import Path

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
    source = paths.raw_dir() / "yi2013" / "missing_sources.csv"
    copy = build.build_dir / "tables" / f"{index.MISSING_SOURCES_TABLE}.csv"
    assert copy.read_bytes() == source.read_bytes()
    rows = [r for r in page_tables(index_html).tables if r[0] == "missing"][0][1]
    references = [line.split(",", 1)[0] for line in source.read_text(encoding="utf-8").splitlines()
                  if line and not line.startswith(("#", "reference"))]
    assert [row[0] for row in rows[1:]] == references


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
        if title.endswith("PI"):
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


def test_the_validation_section_is_the_benchmark(tmp_path, page_tables):
    """On one data set (the whole benchmark takes minutes): the CSV, the counts and every row are the package's."""
    from gaitdata.pipeline import validation
    from gaitdata.pipeline.report import validation_summary

    summary, error = validation_summary.compute(tmp_path, datasets=["oberg1994"])
    assert error is None
    expected = validation.summary_table(validation.validation_rows(["oberg1994"]))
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
        steady = {row[0]: float(row[1]) for row in mine[1][1:]}
        truth = steady_parameters(model, preset)  # the preset's own gait at its speed: the motion planned there
        assert steady["step_length_m"] == pytest.approx(float(truth["step_length_m"]), rel=5e-4)
        assert {row[0] for row in mine[2][1:]} == {"hip_left", "hip_right", "knee_left", "knee_right",
                                                   "shoulder_left", "shoulder_right"}
    assert "the protocol says 'running', the data say walk" in text  # Euro NCAP's child at 5 km/h walks, and says so


def test_every_preset_has_its_figure_and_it_passes_the_figure_check(build):
    """presets/preset_<name>.png for every preset, shown on the page, with no figure-check problem listed."""
    from gaitdata.pipeline.report.presets import FIGURE_DIR
    from gaitdata.scenarios import presets

    text = (build.build_dir / "presets.html").read_text(encoding="utf-8")
    for preset in presets():
        name = f"{FIGURE_DIR}/preset_{preset.name}.png"
        assert (build.build_dir / name).stat().st_size > 10_000 and f"src='{name}'" in text, name
    assert "Figure check:" not in text
