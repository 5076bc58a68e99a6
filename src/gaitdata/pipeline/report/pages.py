"""The notebook pages of the report: each executed notebook as one self-contained HTML page.

nbconvert's ``lab`` template, less everything it would load from the network (require.js,
MathJax, Mermaid and the widget manager come from a CDN in the stock template; the notebooks
use none of them), plus a header on every page: a link back to ``index.html`` and a table of contents of its
sections; the page's ``<title>`` is the notebook's first heading (which also opens the page).
The pages work offline: images are embedded, the CSS is inline, no script is loaded.

Before a notebook is rendered (`prepare_outputs`), what a reader should not see is turned into
what they should: a warning a cell wrote to stderr (Python's ``path:line: Category: message`` and
the source line after it, or gaitdata's one-line ``gaitdata: warning: ...``) becomes one labelled
note line without a path, and any absolute path of the machine that ran it (the repository, the
build, the home directory, the Python installation) is written relative (`scrub_paths`). The page
adds to the template: alternative text for every figure (the figure's caption, carried in the
output's metadata by `gaitdata.pipeline.report.figures.style.SavedFigure`), colours of at least
4.5:1 contrast, code that wraps on a phone, the A4 print layout of the report's own pages, and
links from the ``build/tables/x.csv`` and ``build/figures/x.png`` the notebooks name to those files.
"""

from __future__ import annotations

import html
import os
import re
import sys
import tempfile
from collections.abc import Sequence
from pathlib import Path

__all__ = ["PAGE_TEMPLATE", "WARNING_LINE", "notebook_title", "table_of_contents", "warning_lines", "scrub_paths",
           "prepare_outputs", "link_outputs", "name_empty_headers", "convert_notebook", "convert_notebooks"]

_TOC_PLACEHOLDER = "<!-- gaitdata: table of contents -->"

#: The page template: nbconvert's ``lab`` page without network scripts, with the header above.
PAGE_TEMPLATE = """{%- extends 'lab/index.html.j2' -%}
{%- block html_head_js -%}{%- endblock html_head_js -%}
{%- block jupyter_widgets -%}{%- endblock jupyter_widgets -%}
{%- block html_head_js_mathjax -%}{%- endblock html_head_js_mathjax -%}
{%- block html_head_js_mermaidjs -%}{%- endblock html_head_js_mermaidjs -%}
{%- block html_head_css -%}
<style>
nav.gaitdata-page { max-width: 1100px; margin: 0 auto; padding: 12px 16px 4px; font-family: sans-serif;
  font-size: 14px; border-bottom: 1px solid #ddd; }
nav.gaitdata-page .back { display: inline-block; margin-bottom: 6px; }
nav.gaitdata-page ol { margin: 4px 0 8px; }
.jp-OutputArea-output { overflow-x: auto; }
.jp-OutputArea-output img { max-width: 100%; height: auto; }
/* contrast of at least 4.5:1 on the cells' backgrounds (WCAG 2 AA) */
.jp-InputPrompt, .jp-OutputPrompt { color: #3a3a3a !important; opacity: 1 !important; }
.highlight .c, .highlight .c1, .highlight .ch, .highlight .cm, .highlight .cs, .highlight .cp, .highlight .cpf
  { color: #2e5e5e !important; }
.highlight .ow, .highlight .nd { color: #7a16b8 !important; } .highlight .se, .highlight .si, .highlight .sa
  { color: #8a3a10 !important; }
.highlight .mi, .highlight .mf, .highlight .o, .highlight .m { color: #4a4a4a !important; }
.highlight .nt, .highlight .nc, .highlight .nn, .highlight .nf { color: #0000c8 !important; }
.highlight .kn, .highlight .k, .highlight .kc, .highlight .nb, .highlight .bp { color: #006000 !important; }
.highlight .s, .highlight .s1, .highlight .s2, .highlight .sd { color: #a11a1a !important; }
/* read by a screen reader, shown to no one; not positioned, so it stays inside its table's scroll box */
.gaitdata-hidden { display: inline-block; width: 1px; height: 1px; margin: -1px; overflow: hidden;
  clip-path: inset(50%); white-space: nowrap; }
.gaitdata-note { background: #fff8e1; border-left: 4px solid #8a6d00; padding: 4px 8px; font-family: monospace;
  font-size: 13px; color: #222; white-space: pre-wrap; overflow-wrap: anywhere; }
/* code and text outputs wrap: nothing beyond a phone's edge or the paper's */
.jp-InputArea-editor pre, .jp-OutputArea-output pre { white-space: pre-wrap; overflow-wrap: anywhere; }
@media (max-width: 700px) { .jp-InputPrompt, .jp-OutputPrompt { display: none; }
  .jp-Cell, .jp-Notebook { padding-left: 4px; padding-right: 4px; } }
@page { size: A4; margin: 12mm; }
@media print { .jp-OutputArea-output { overflow: visible; } .jp-InputPrompt, .jp-OutputPrompt { display: none; }
  .jp-OutputArea-output table { table-layout: fixed; width: 100%; font-size: 7pt; }
  .jp-OutputArea-output td, .jp-OutputArea-output th { overflow-wrap: anywhere; white-space: normal; padding: 1px; }
  .jp-Notebook { padding: 0; } body { margin: 0; } }
</style>
{%- endblock html_head_css -%}
{% block data_png scoped %}
{%- set alttext = (output | get_metadata('alt', 'image/png')) or (cell | get_metadata('alt')) -%}
<div class="jp-RenderedImage jp-OutputArea-output {{ extra_class }}">
<img src="data:image/png;base64,{{ output.data['image/png'] | escape_html }}"
{%- if alttext %} alt="{{ alttext | escape_html }}"{% endif %}>
</div>
{%- endblock data_png %}
{%- block body_header -%}
{{ super() }}
<nav class="gaitdata-page" aria-label="page">
<a class="back" href="../index.html">&larr; back to the report (index.html)</a>
""" + _TOC_PLACEHOLDER + """
</nav>
{%- endblock body_header -%}
"""

_HEADING = re.compile(r'<h([12]) id="([^"]+)">(.*?)<a class="anchor-link"', re.DOTALL)
_TAG = re.compile(r"<[^>]+>")


def notebook_title(nb) -> str:
    """The notebook's first Markdown heading (without the ``#``), or an empty string."""
    for cell in nb.cells:
        if cell.cell_type != "markdown":
            continue
        for line in cell.source.splitlines():
            if line.startswith("#"):
                return line.lstrip("#").strip()
    return ""


def table_of_contents(body: str) -> str:
    """An ordered list linking every second-level section of a rendered page (empty without one).

    Parameters
    ----------
    body : str
        The page as nbconvert rendered it (headings carry ``id`` attributes).

    Returns
    -------
    str
        HTML.
    """
    items = []
    for level, anchor, text in _HEADING.findall(body):
        if level == "2":
            label = html.unescape(_TAG.sub("", text)).strip()
            items.append(f'<li><a href="#{anchor}">{html.escape(label)}</a></li>')
    if not items:
        return "<p>This page has one section.</p>"
    return "<p>Contents:</p><ol>" + "".join(items) + "</ol>"


#: How a warning a cell wrote to stderr reads on the page (the category, then the message; no path).
WARNING_LINE = "gaitdata: warning: {message}"

# Python's warning format: "path:line: Category: message", then the source line, indented.
_PY_WARNING = re.compile(r"^(?P<path>\S[^\n]*?):\d+: (?P<category>\w+): (?P<message>.*)$")


def warning_lines(text: str) -> list[str]:
    """The warnings in a cell's stderr text, one line each (`WARNING_LINE`), and any other line as it is.

    Python's ``path:line: Category: message`` loses its path and source line; gaitdata's own
    ``gaitdata: warning: ...`` lines are kept; each line once, in order.
    """
    out, skip_source = [], False
    for line in text.splitlines():
        match = _PY_WARNING.match(line)
        if match:
            out.append(WARNING_LINE.format(message=f"{match['category']}: {match['message']}"))
            skip_source = True
        elif skip_source and line.startswith((" ", "\t")):
            continue  # the source line Python prints under a warning
        elif line.strip():
            out.append(line.rstrip())
            skip_source = False
    return list(dict.fromkeys(out))


def _machine_roots(build: Path | None) -> list[tuple[str, str]]:
    """(absolute directory, what it is written as on a page), longest first."""
    from .. import paths

    roots = [(str(Path(sys.prefix).resolve()), "<python>"), (str(Path(sys.base_prefix).resolve()), "<python>"),
             (str(Path.home().resolve()), "~"), (str(Path(tempfile.gettempdir()).resolve()), "<tmp>")]
    try:
        roots.append((str(paths.repo_root().resolve()), "."))
    except Exception:  # noqa: BLE001 - a page made outside a checkout has no repository to hide
        pass
    if build is not None:
        roots.append((str(Path(build).resolve()), "build"))
        if os.environ.get("GAITDATA_BUILD_DIR"):
            roots.append((str(Path(os.environ["GAITDATA_BUILD_DIR"]).resolve()), "build"))
    return sorted({r for r in roots if r[0] not in ("", "/")}, key=lambda r: len(r[0]), reverse=True)


def scrub_paths(text: str, roots) -> str:
    """``text`` with each absolute directory of ``roots`` ((directory, replacement) pairs) written relative."""
    for root, replacement in roots:
        text = text.replace(root + os.sep, replacement + "/").replace(root, replacement)
    return text


def _note(lines: list[str]):
    from nbformat.v4 import new_output

    text = "\n".join(lines)
    return new_output("display_data", data={
        "text/plain": text,
        "text/html": "<div class='gaitdata-note' role='note'>" + html.escape(text) + "</div>"})


def _scrub_output(output, roots) -> None:
    if "text" in output:
        output["text"] = scrub_paths(output["text"], roots)
    for mime, value in (output.get("data") or {}).items():
        if isinstance(value, str) and (mime.startswith("text/") or mime.endswith("json")):
            output["data"][mime] = scrub_paths(value, roots)


def prepare_outputs(nb, *, build: Path | None = None):
    """The notebook with every stderr stream turned into a note (`warning_lines`) and no machine path (in place).

    Parameters
    ----------
    nb : nbformat.NotebookNode
        An executed notebook.
    build : path, optional
        The build directory it was run into (written ``build`` on the page).

    Returns
    -------
    nbformat.NotebookNode
        ``nb``.
    """
    roots = _machine_roots(build)
    for cell in nb.cells:
        if cell.cell_type != "code":
            continue
        outputs = []
        for output in cell.outputs:
            if output.get("output_type") == "stream" and output.get("name") == "stderr":
                lines = warning_lines(scrub_paths(output.get("text", ""), roots))
                if lines:
                    outputs.append(_note(lines))
                continue
            _scrub_output(output, roots)
            outputs.append(output)
        cell.outputs = outputs
    return nb


_EMPTY_HEADER = re.compile(r"<th(\b[^>]*)>(?:\s|&nbsp;)*</th>")


def name_empty_headers(body: str) -> str:
    """Give an empty table header cell (a DataFrame's index corner) a name a screen reader says, shown to no one."""
    return _EMPTY_HEADER.sub(r"<th\1><span class='gaitdata-hidden'>row</span></th>", body)


_BUILD_FILE = re.compile(r"<code>build/(tables/[\w.-]+\.csv|figures/[\w.-]+\.png)</code>")


def link_outputs(body: str, build: Path) -> str:
    """Each ``<code>build/tables/x.csv</code>`` (or ``figures/x.png``) a page names, linked to that file."""
    def linked(match):
        target = match.group(1)
        if not (Path(build) / target).is_file():
            return match.group(0)
        return f'<a href="../{target}">{match.group(0)}</a>'

    return _BUILD_FILE.sub(linked, body)


def _exporter():
    from jinja2 import DictLoader
    from nbconvert import HTMLExporter

    exporter = HTMLExporter(template_name="lab", extra_loaders=[DictLoader({"gaitdata_page.html.j2": PAGE_TEMPLATE})],
                            template_file="gaitdata_page.html.j2")
    exporter.exclude_input_prompt = False
    return exporter


def convert_notebook(path: Path, *, exporter=None, build: Path | None = None) -> str:
    """Render one executed notebook as a page (title, back link, contents; no network scripts).

    Parameters
    ----------
    path : path
        The executed notebook.
    exporter : nbconvert.HTMLExporter, optional
        Reused across pages (default: a new one).
    build : path, optional
        The build directory (default: the notebook's ``notebooks/`` parent): its files are linked,
        its path is written ``build``.

    Returns
    -------
    str
        The HTML page.
    """
    import nbformat

    build = Path(build) if build is not None else Path(path).resolve().parent.parent
    nb = prepare_outputs(nbformat.read(path, as_version=4), build=build)
    title = notebook_title(nb)
    if title:
        nb.metadata["title"] = title
    body, _ = (exporter or _exporter()).from_notebook_node(nb, resources={"metadata": {"name": Path(path).stem}})
    return name_empty_headers(link_outputs(body.replace(_TOC_PLACEHOLDER, table_of_contents(body), 1), build))


def convert_notebooks(build: Path, names: Sequence[str]) -> list[Path]:
    """Write ``html/<stem>.html`` below ``build`` for each executed ``notebooks/<name>``; return the pages."""
    exporter = _exporter()
    (build / "html").mkdir(exist_ok=True)
    pages = []
    for name in names:
        page = build / "html" / f"{Path(name).stem}.html"
        page.write_text(convert_notebook(build / "notebooks" / name, exporter=exporter, build=build),
                        encoding="utf-8")
        pages.append(page)
    return pages
