"""The one reproduction of the whole report that the report tests share (~63 CPU-s: one kernel, the pages).

It runs every notebook into a temporary build directory (the JSON is exported to a temporary
file, never over ``data/fitted``); test_notebooks.py checks what the notebooks wrote,
test_figure_check.py every figure, test_index.py the first page, test_browser.py the pages in
headless Chromium.
"""

from __future__ import annotations

import dataclasses
import json
from html.parser import HTMLParser

import pytest

from gaitdata.pipeline.report import reproduce


def _shared_tables(real, packaged, table_once, built_once):
    """``real`` (`build_table` or `build_compact_table`) reading a table of the packaged model from `table_once`.

    The report's tables of the presets' mannequins (`gaitdata.pipeline.report.layout`) are the runtime tests' tables
    of the same options (tests/runtime/conftest.py): built from the coefficients the report exported, whose content
    is the packaged file's, they differ only in the record of the file they came from (``info["coefficients"]``, its
    path), which is made the build's, as the real build makes it. The presets page's tables of a preset's request
    (``request=``: its offline - online figures) are `built_once`'s, shared with
    tests/runtime/controller/test_offline.py and test_presets_offline.py. Another content, or options of another
    kind, build.
    """
    from gaitdata.trajectory.writer import coefficients_record

    def built(model, **options):
        if model.content_sha256 != packaged.content_sha256:
            return real(model, **options)
        if set(options) == {"request"} and real.__name__ == "build_table":
            table = built_once(real)(model, **options)
        elif set(options) <= {"population", "height_cm"}:
            table = table_once(real, **options)
        else:
            return real(model, **options)
        return dataclasses.replace(table, info={**table.info, "coefficients": coefficients_record(model)})

    return built


@pytest.fixture(scope="session")
def build(run_once, model, table_once, built_once):
    """Run every notebook once into a temporary build directory (once per test run, for every worker).

    Its four controller tables are the runtime tests' (`_shared_tables`: ~5 CPU-s built once, not twice).
    """
    from gaitdata import controller

    def make(root):
        lines: list[str] = []
        with pytest.MonkeyPatch.context() as patch:
            for name in ("build_table", "build_compact_table"):
                shared = _shared_tables(getattr(controller, name), model, table_once, built_once)
                patch.setattr(controller, name, shared)
            # validation=False: the leave-one-out validation has tests of its own (tests/pipeline/test_validation*.py);
            # test_index.py runs its section on one data set
            result = reproduce.run_notebooks(build_dir=root / "build", export_to=root / "coefficients.json",
                                             validation=False, echo=lines.append)
        result.lines = lines
        return result

    return run_once("reproduce", make)


class Tables(HTMLParser):
    """Every table of a page as rows of cell texts, each under the id of the heading before it."""

    def __init__(self):
        super().__init__()
        self.tables: list[tuple[str, list[list[str]]]] = []
        self._heading, self._cell, self._row = "", None, None

    def handle_starttag(self, tag, attrs):  # noqa: D102 (HTMLParser's hook)
        attrs = dict(attrs)
        if tag in ("h2", "h3") and attrs.get("id"):
            self._heading = attrs["id"]
        elif tag == "table":
            self.tables.append((self._heading, []))
        elif tag == "tr":
            self._row = []
            self.tables[-1][1].append(self._row)
        elif tag in ("td", "th"):
            self._cell = []
        elif tag == "br" and self._cell is not None:
            self._cell.append(" ")

    def handle_endtag(self, tag):  # noqa: D102 (HTMLParser's hook)
        if tag in ("td", "th") and self._cell is not None:
            self._row.append("".join(self._cell).strip())
            self._cell = None

    def handle_data(self, data):  # noqa: D102 (HTMLParser's hook)
        if self._cell is not None:
            self._cell.append(data)


def tables_of(text: str) -> Tables:
    parser = Tables()
    parser.feed(text)
    return parser


def cli_main_status(capsys, speed_kmh: float, population: str, height_cm: float, model_set: str) -> dict | None:
    """What ``gaitdata params ... --json`` prints, or None when it refuses (exit 1 or 2, one error line)."""
    from gaitdata import cli

    capsys.readouterr()
    status = cli.main(["params", "--speed-kmh", f"{speed_kmh:g}", "--population", population,
                       "--height-cm", f"{height_cm:g}", "--model", model_set, "--json"])
    out = capsys.readouterr()
    if status != 0:
        assert out.err.startswith("gaitdata: error: ")
        return None
    return json.loads(out.out)


@pytest.fixture
def page_tables():
    """`tables_of`: every table of an HTML text, under the id of the heading before it."""
    return tables_of


@pytest.fixture
def gaitdata_params():
    """`cli_main_status`: what ``gaitdata params ... --json`` prints, or None where it refuses."""
    return cli_main_status
