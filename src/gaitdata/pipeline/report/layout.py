"""The shell of the report's own pages (index, presets, explorer): one style, landmarks, the header.

Every page `page` writes has the same structure: ``<header>`` (a link back to the report and the
build's identity: gaitdata version, commit, coefficient values), ``<main>`` (the page), and
``<footer>`` (how to cite, the licences of the code and of the data, the data to take away).
`STYLE` is the one style sheet: readable at 1280 px, on a 390 px phone (nothing wider than the
screen; a wide table scrolls inside its own box, `scroll_table`) and on A4 paper (``@page``
margins of `gaitdata.pipeline.report.browser.PRINT_MARGIN_MM`; tables wrap to the paper's width,
nothing is clipped). Colours keep a contrast of at least 4.5:1 (WCAG 2 AA).

`about` is the build's identity and `downloads` copies what a reader takes away into
``build/data/`` (the coefficient JSON this build used with its JSON Schema, the controller's
lookup tables of the test targets as JSON and C); `data_licences` reads each data card's licence.
"""

from __future__ import annotations

import html
import re
import shutil
import subprocess
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path

from .. import paths

__all__ = ["STYLE", "DATA_DIR", "CODE_LICENCE", "YI2013_CITATION", "About", "about", "commit", "data_licences",
           "Download", "downloads", "scroll_table", "link", "page"]

_E = html.escape

#: Where the take-away files go, below the build directory.
DATA_DIR = "data"
#: The code's licence (pyproject.toml's ``license``).
CODE_LICENCE = "MIT"
#: The paper, as its data card (data/raw/yi2013/README.md) gives it.
YI2013_CITATION = ("Yi J, Chien S, Chen Y, Sherony R, Takahashi H (2013). Joint Motion Pattern of Limb Moving "
                   "Mannequins for Active Safety Vehicle Tests. Transportation Active Safety Institute, Indiana "
                   "University-Purdue University Indianapolis (with Toyota Motor Corporation).")

#: The style sheet of every page of the report's own (inline: the pages work offline).
STYLE = """
body{font-family:sans-serif;max-width:1180px;margin:1.5em auto;padding:0 16px;line-height:1.4;color:#222;
 overflow-wrap:break-word}
header.site,footer.site{font-size:14px;color:#333} header.site{border-bottom:1px solid #ccc;padding-bottom:.4em}
footer.site{border-top:1px solid #ccc;margin-top:3em;padding-top:.5em}
h1{font-size:1.7em;margin-bottom:.2em} h2{margin-top:2em;border-bottom:1px solid #ccc;padding-bottom:.2em}
nav.contents{background:#f6f6f6;padding:.5em 1em;border:1px solid #ddd}
nav.contents ol{columns:2;margin:.3em 0}
.scroll{overflow-x:auto;max-width:100%}
.scroll:focus{outline:2px solid #1a5fb4}
table{border-collapse:collapse;margin:.5em 0;font-size:13px}
td,th{border:1px solid #ccc;padding:3px 6px;text-align:left;vertical-align:top}
th{background:#f0f0f0} td.num{text-align:right;white-space:nowrap}
td.na{color:#555;font-style:italic}
.wrap td{overflow-wrap:anywhere}
figure{margin:1.5em 0;border-top:1px solid #eee;padding-top:.8em}
figure img{max-width:100%;height:auto;border:1px solid #ddd;box-sizing:border-box}
figcaption{font-size:14px;max-width:1100px} .check-ok{color:#1a7f37} .check-bad{color:#b00020}
.start li{margin:.25em 0} code{background:#f3f3f3;padding:0 3px;overflow-wrap:anywhere}
details{margin:.4em 0} summary{cursor:pointer}
.small{font-size:13px;color:#444} .fit td,.fit th{overflow-wrap:anywhere}
.grid{display:flex;flex-wrap:wrap;gap:1.5em;align-items:flex-start} .grid>*{min-width:0;max-width:100%}
@media (max-width:700px){
 body{padding:0 8px;margin:.8em auto} nav.contents ol{columns:1;padding-left:1.2em}
 .wrap td{overflow-wrap:break-word;min-width:7em} table.fit{width:100%}
}
@page{size:A4;margin:12mm}
@media print{
 body{max-width:none;margin:0;padding:0;font-size:10pt} h2{break-after:avoid}
 .scroll{overflow:visible} table{width:100%;table-layout:fixed;font-size:8pt}
 td,th{overflow-wrap:anywhere;white-space:normal;padding:1px 3px} td.num{white-space:normal}
 figure{break-inside:avoid} a{color:#000}
}
"""


@dataclass(frozen=True)
class About:
    """The build's identity: gaitdata version, commit, the coefficient values, the citations and licences."""

    version: str
    commit: str
    values_version: str
    content_sha256: str
    package_citation: str
    paper_citation: str


def commit(root: Path | None = None) -> str:
    """The checkout's git commit (12 hex digits, ``+ changes`` if files differ from it), or why there is none."""
    root = Path(root) if root is not None else paths.repo_root()
    try:
        head = subprocess.run(["git", "-C", str(root), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                              text=True, check=False, timeout=20)
        if head.returncode != 0:
            return "unknown (not a git checkout)"
        dirty = subprocess.run(["git", "-C", str(root), "status", "--porcelain", "--untracked-files=no"],
                               capture_output=True, text=True, check=False, timeout=20)
    except (OSError, subprocess.SubprocessError):
        return "unknown (git not available)"
    return head.stdout.strip() + (" + changes not committed" if dirty.stdout.strip() else "")


def about(model) -> About:
    """The identity of a build made from the coefficient file ``model`` (`gaitdata.GaitModel`)."""
    from ..._version import __version__

    revision = commit()
    package = (f"gaitdata {__version__} (commit {revision}): gait parameters and joint trajectories for "
               f"limb-moving pedestrian mannequins, after Yi et al. 2013; coefficient values "
               f"{model.values_version}, content sha256 {model.content_sha256[:16]}.")
    return About(__version__, revision, model.values_version, model.content_sha256, package, YI2013_CITATION)


_LICENCE_LINE = re.compile(r"^\*\*Licen[cs]e\.\*\*\s*(.*)$")


def data_licences() -> dict[str, str]:
    """Per data folder of ``data/raw``, the licence paragraph of its data card (README.md), as written there."""
    out = {}
    for card in sorted(paths.raw_dir().glob("*/README.md")):
        lines = card.read_text(encoding="utf-8").splitlines()
        text: list[str] = []
        for i, line in enumerate(lines):
            match = _LICENCE_LINE.match(line.strip())
            heading = line.strip().lower() in ("## licence", "## license")
            if match or heading:
                text = [match.group(1)] if match else []
                for more in lines[i + 1:]:
                    if not more.strip():
                        if text and any(t.strip() for t in text):
                            break
                        continue
                    if more.startswith("#") or more.startswith("**"):
                        break
                    text.append(more.strip())
                break
        out[card.parent.name] = " ".join(t for t in text if t).strip() or "not stated in the data card"
    return out


@dataclass(frozen=True)
class Download:
    """A file of ``build/data``: its path below the build and what it is."""

    href: str
    text: str


def _relative(paths_written, coefficients: Path) -> None:
    """Name the coefficient file in the written tables' metadata as the file beside them, not by its absolute path."""
    for path in paths_written:
        text = Path(path).read_text(encoding="utf-8")
        Path(path).write_text(text.replace(str(coefficients), coefficients.name), encoding="utf-8")


def _lookup_tables(target: Path) -> list[Download]:
    """The controller's tables of the test targets, from the coefficient copy in ``target`` (named relative)."""
    from ... import GaitModel
    from ...controller import build_compact_table, build_table
    from ...exports import write_table

    coefficients = (target / paths.COEFFICIENTS_FILENAME).resolve()
    model = GaitModel.load(coefficients)
    out = []
    for population, height_cm in (("adult", 180.0), ("child", 115.4)):
        name = f"gaitdata-table-{population}-{height_cm:g}cm"
        options = {"population": population, "height_cm": height_cm}
        _relative(write_table(build_table(model, **options), target / f"{name}.json", "json", options=options),
                  coefficients)
        out.append(Download(f"{DATA_DIR}/{name}.json", f"lookup table, {population} {height_cm / 100:g} m (JSON: "
                            "what GaitController reads; gaitdata table --out FILE.json)"))
        _relative(write_table(build_compact_table(model, **options), target / f"{name}.c", "c", options=options),
                  coefficients)
        out += [Download(f"{DATA_DIR}/{name}.c", f"C controller and its compact table, {population} "
                         f"{height_cm / 100:g} m (gaitdata table --out FILE.c)"),
                Download(f"{DATA_DIR}/{name}.h", "its header")]
    return out


def downloads(build: Path, model, coefficients: Path | None, *, tables: bool = True) -> list[Download]:
    """Copy the coefficient JSON (and its schema) and write the lookup tables into ``build/data``; list them.

    Parameters
    ----------
    build : path
    model : gaitdata.GaitModel
        The coefficient file the build's numbers come from.
    coefficients : path, optional
        That file (default: the committed ``data/fitted`` one).
    tables : bool
        Also write the lookup tables (JSON and C) of the test targets (a few seconds).
    """
    target = Path(build) / DATA_DIR
    target.mkdir(parents=True, exist_ok=True)
    source = Path(coefficients) if coefficients is not None else paths.fitted_dir() / paths.COEFFICIENTS_FILENAME
    schema = source.parent / paths.SCHEMA_FILENAME  # export writes it beside the document
    if not schema.is_file():
        schema = paths.fitted_dir() / paths.SCHEMA_FILENAME
    shutil.copyfile(source, target / paths.COEFFICIENTS_FILENAME)
    shutil.copyfile(schema, target / schema.name)
    files = [Download(f"{DATA_DIR}/{paths.COEFFICIENTS_FILENAME}",
                      f"the coefficient JSON of this build (values {model.values_version}; gaitdata validate FILE)"),
             Download(f"{DATA_DIR}/{schema.name}", "its JSON Schema")]
    return files + (_lookup_tables(target) if tables else [])


def link(href: str, text: str) -> str:
    """An escaped link."""
    return f"<a href='{_E(href)}'>{_E(text)}</a>"


def scroll_table(header: Sequence[str], rows: Sequence[Sequence[str]], *, label: str, css: str = "") -> str:
    """An HTML table of already-escaped cells in a box that scrolls sideways, named ``label`` and focusable.

    A cell that starts with ``<td`` is taken whole; any other is wrapped in ``<td>``. The box is a
    labelled region a keyboard can reach (a wide table is read by scrolling it on a phone).
    """
    head = "".join(f"<th scope='col'>{h}</th>" for h in header)
    body = "".join("<tr>" + "".join(cell if cell.startswith("<td") else f"<td>{cell}</td>" for cell in row) + "</tr>"
                   for row in rows)
    return (f"<div class='scroll' role='region' tabindex='0' aria-label='{_E(label)}'><table class='{css}'>"
            f"<thead><tr>{head}</tr></thead><tbody>{body}</tbody></table></div>")


def _footer(facts: About, files: Sequence[Download], prefix: str) -> str:
    licences = data_licences()
    items = "".join(f"<li>{link(prefix + f.href, f.href)}: {_E(f.text)}</li>" for f in files)
    cards = "".join(f"<li><code>data/raw/{_E(name)}</code>: {_E(text)}</li>" for name, text in licences.items())
    return ("<footer class='site'><h2 id='about'>Data to take away, how to cite, licences</h2>"
            + (f"<p><b>Data</b> (every table is under its figure and in the table dictionary):</p><ul>{items}</ul>"
               if items else "")
            + f"<p><b>How to cite.</b> This package: {_E(facts.package_citation)} The paper it reproduces: "
            f"{_E(facts.paper_citation)}</p>"
            f"<p><b>Licences.</b> Code: {_E(CODE_LICENCE)} (pyproject.toml). Data: each source's own terms, as its "
            "data card states them (the numbers are facts reported in those studies; nothing here adds terms):</p>"
            f"<details><summary>the licence of each data folder</summary><ul>{cards}</ul></details></footer>")


def page(title: str, body: Sequence[str], *, facts: About, files: Sequence[Download] = (), index: bool = False,
         script: str = "", style: str = "") -> str:
    """A whole page: head with `STYLE`, ``<header>``, ``<main>`` holding ``body``, ``<footer>``.

    Parameters
    ----------
    title : str
        The page's ``<title>`` (escaped here).
    body : sequence of str
        The page's HTML, in order.
    facts : About
    files : sequence of Download
        Listed in the footer.
    index : bool
        The report's first page (no link back to it).
    script : str
        HTML placed after ``<footer>`` (the explorer's data and script).
    style : str
        CSS added after `STYLE` (a page's own rules).
    """
    back = "" if index else "<a href='index.html'>&larr; back to the report (index.html)</a> · "
    header = (f"<header class='site'>{back}gaitdata {_E(facts.version)}, commit {_E(facts.commit)}, coefficient "
              f"values {_E(facts.values_version)} (sha256 {_E(facts.content_sha256[:16])}) · "
              "<a href='#about'>data, citation, licences</a></header>")
    return "\n".join(["<!DOCTYPE html>", "<html lang='en'><head><meta charset='utf-8'>",
                      "<meta name='viewport' content='width=device-width, initial-scale=1'>",
                      f"<title>{_E(title)}</title>", f"<style>{STYLE}{style}</style></head><body>", header, "<main>",
                      *body, "</main>", _footer(facts, files, ""), script, "</body></html>"]) + "\n"
