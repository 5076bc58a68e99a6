"""The figure check: what a reader would see wrong in a figure, found from matplotlib's own layout.

`check_figure` records every text matplotlib actually draws (tick labels outside the view and
hidden texts do not count) and its box in pixels, and reports:

- ``outside``: a text (title, label, legend entry, annotation) not wholly inside the canvas,
  i.e. clipped in the PNG;
- ``overlap``: two texts whose boxes overlap (more than `OVERLAP_TOLERANCE_PX` each way);
- ``covers-data``: a text box or a legend inside an axes that covers data of that axes: a
  marker (a star, a measured point), a vertex of a line or of a shaded band;
- ``small-text``: a text drawn smaller than `MIN_FONT_PT` points (legends, annotations and titles
  included): at the report's 120 dpi it would be under 13 px on screen, less on paper;
- ``axis-label``: an axis that shows numeric tick labels without a label, or with a label that
  carries no unit in parentheses or brackets: a group whose first part (before ``,`` or ``;``)
  is one of `UNITS`, e.g. ``(m/s)``, ``[deg]``, ``(% gait cycle; 0 = foot contact)``,
  ``(dimensionless)``; ``(gL)`` or ``(0 = foot contact)`` alone is not a unit. An axis with
  categorical tick labels needs a label but no unit.

`style.save` runs it on every figure as it writes it (during the same draw) and writes the
result beside the figures (``figure_checks/<name>.json``); a figure with problems also warns,
so the notebook shows it.
"""

from __future__ import annotations

import re
from dataclasses import asdict, dataclass

import numpy as np
from matplotlib.collections import PolyCollection
from matplotlib.figure import Figure
from matplotlib.lines import Line2D
from matplotlib.text import Text
from matplotlib.transforms import Bbox

__all__ = ["OVERLAP_TOLERANCE_PX", "MIN_FONT_PT", "UNIT_PATTERN", "UNITS", "has_unit", "FigureProblem", "DrawnTexts",
           "record_drawn_texts",
           "check_figure", "problems_as_dicts"]

#: Two text boxes overlap when they share more than this many pixels in x and in y.
OVERLAP_TOLERANCE_PX = 1.0

#: The smallest font size a figure's text may have, points.
MIN_FONT_PT = 8.0

#: A group in parentheses or square brackets of an axis label (its first part must be one of `UNITS`).
UNIT_PATTERN = re.compile(r"\(([^()]+)\)|\[([^\[\]]+)\]")

#: The units an axis label may name (the package's units, and the plain SI ones near them).
UNITS = frozenset({
    "m", "cm", "mm", "m/s", "km/h", "m/s²", "s", "ms", "Hz", "steps/s", "steps/min", "strides/s",
    "deg", "°", "deg/s", "deg/s²", "°/s", "°/s²", "rad", "rad/s", "%", "% gait cycle", "% cycle",
    "dimensionless", "1", "-", "–", "N", "N m", "kg", "W",
})

_CANVAS_TOLERANCE_PX = 0.5


@dataclass(frozen=True)
class FigureProblem:
    """One thing wrong in a figure: its kind (see the module docstring) and what, in words."""

    kind: str
    detail: str


class DrawnTexts:
    """Collects the `matplotlib.text.Text` artists a draw draws (each once, in drawing order)."""

    def __init__(self):
        self.texts = []
        self._seen = set()

    def add(self, mtext) -> None:
        """Record one text artist (once)."""
        if mtext is not None and id(mtext) not in self._seen:
            self._seen.add(id(mtext))
            self.texts.append(mtext)


def record_drawn_texts(fig: Figure, draw) -> tuple[DrawnTexts, object]:
    """Call ``draw()`` (a draw or savefig of ``fig`` on its Agg canvas) and record the texts it draws.

    `matplotlib.text.Text.draw` is wrapped for the call (a text that is hidden, empty or at a
    non-finite position draws nothing and is not recorded; neither is a tick label the axis
    does not draw).

    Returns
    -------
    tuple of (DrawnTexts, renderer)
        The texts and the renderer that drew them (for their boxes).
    """
    renderer = fig.canvas.get_renderer()
    drawn = DrawnTexts()
    original = Text.draw

    def draw_and_record(text, r, *args, **kwargs):
        if r is renderer and text.get_visible() and text.get_text().strip():
            drawn.add(text)
        return original(text, r, *args, **kwargs)

    Text.draw = draw_and_record
    try:
        draw()
    finally:
        Text.draw = original
    return drawn, renderer


def _label(text) -> str:
    return " ".join(text.get_text().split())[:60]


def _box(text, renderer) -> Bbox:
    box = text.get_window_extent(renderer)
    patch = text.get_bbox_patch()
    if patch is not None:
        box = Bbox.union([box, patch.get_window_extent(renderer)])
    return box


def _outside(fig: Figure, boxes) -> list[FigureProblem]:
    canvas = fig.bbox
    t = _CANVAS_TOLERANCE_PX
    problems = []
    for text, box in boxes:
        if box.x0 < canvas.x0 - t or box.y0 < canvas.y0 - t or box.x1 > canvas.x1 + t or box.y1 > canvas.y1 + t:
            problems.append(FigureProblem("outside", f"text {_label(text)!r} is not wholly inside the canvas "
                                          f"(box {box.x0:.0f}..{box.x1:.0f} x {box.y0:.0f}..{box.y1:.0f} px, "
                                          f"canvas {canvas.width:.0f} x {canvas.height:.0f} px)"))
    return problems


def _overlaps(boxes) -> list[FigureProblem]:
    problems = []
    tol = OVERLAP_TOLERANCE_PX
    for i, (text_a, a) in enumerate(boxes):
        for text_b, b in boxes[i + 1:]:
            dx = min(a.x1, b.x1) - max(a.x0, b.x0)
            dy = min(a.y1, b.y1) - max(a.y0, b.y0)
            if dx > tol and dy > tol:
                problems.append(FigureProblem("overlap", f"text {_label(text_a)!r} overlaps text {_label(text_b)!r} "
                                              f"by {dx:.0f} x {dy:.0f} px"))
    return problems


def _in_view(ax, points: list) -> np.ndarray:
    points = [p for p in points if len(p)]
    if not points:
        return np.empty((0, 2))
    pts = np.vstack(points)
    box = ax.bbox
    inside = (pts[:, 0] >= box.x0) & (pts[:, 0] <= box.x1) & (pts[:, 1] >= box.y0) & (pts[:, 1] <= box.y1)
    return pts[inside]


def _data_points(ax, *, bands: bool) -> np.ndarray:
    """Display coordinates (px) of the data drawn in ``ax`` and inside its view.

    Line vertices and markers, and with ``bands`` the outline vertices of shaded bands (``fill_between``).
    """
    points = []
    for line in ax.get_lines():
        if isinstance(line, Line2D) and line.get_visible():
            xy = np.asarray(line.get_xydata(), dtype=float)
            points.append(line.get_transform().transform(xy[np.isfinite(xy).all(axis=1)]))
    if bands:
        for collection in ax.collections:
            if isinstance(collection, PolyCollection) and collection.get_visible():
                for path in collection.get_paths():
                    points.append(collection.get_transform().transform(path.vertices))
    return _in_view(ax, points)


def _covers_data(fig: Figure, boxes, renderer) -> list[FigureProblem]:
    """Texts and legends inside an axes over its data.

    A plain text (an annotation) may sit on a shaded band; a boxed text or a legend, which hides
    what is under it, may not.
    """
    problems = []
    for ax in fig.axes:
        lines, everything = _data_points(ax, bands=False), _data_points(ax, bands=True)
        covers = [(f"text {_label(text)!r}", box, text.get_bbox_patch() is not None)
                  for text, box in boxes if text.axes is ax and text in ax.texts]
        legend = ax.get_legend()
        if legend is not None and legend.get_visible():
            covers.append(("the legend", legend.get_window_extent(renderer), True))
        for what, box, opaque in covers:
            points = everything if opaque else lines
            hidden = int(np.sum((points[:, 0] > box.x0) & (points[:, 0] < box.x1)
                                & (points[:, 1] > box.y0) & (points[:, 1] < box.y1)))
            if hidden:
                problems.append(FigureProblem("covers-data", f"{what} in the axes titled {ax.get_title()!r} covers "
                                              f"{hidden} data point(s)"))
    return problems


def _small_texts(texts) -> list[FigureProblem]:
    return [FigureProblem("small-text", f"text {_label(t)!r} is {t.get_fontsize():g} pt, below {MIN_FONT_PT:g} pt")
            for t in texts if t.get_fontsize() < MIN_FONT_PT - 1e-9]


def _numeric(label: str) -> bool:
    text = label.replace("\u2212", "-").replace("%", "").strip()
    try:
        float(text)
    except ValueError:
        return False
    return True


def has_unit(label: str) -> bool:
    """Whether an axis label names a unit in parentheses or brackets (see `UNITS`)."""
    for match in UNIT_PATTERN.finditer(label):
        group = match.group(1) or match.group(2)
        if re.split(r"[;,]", group, maxsplit=1)[0].strip() in UNITS:
            return True
    return False


def _axis_labels(fig: Figure, drawn: set[int]) -> list[FigureProblem]:
    problems = []
    for ax in fig.axes:
        if not ax.get_visible() or not ax.axison:
            continue
        for axis, name in ((ax.xaxis, "x"), (ax.yaxis, "y")):
            ticks = [t.get_text() for t in axis.get_ticklabels(which="both") if id(t) in drawn and t.get_text()]
            if not ticks:
                continue
            label = axis.get_label()
            text = label.get_text().strip() if label.get_visible() else ""
            where = f"{name} axis of the axes titled {ax.get_title()!r}"
            if not text:
                problems.append(FigureProblem("axis-label", f"the {where} shows tick labels but has no label"))
            elif all(_numeric(t) for t in ticks) and not has_unit(text):
                problems.append(FigureProblem("axis-label", f"the {where} is labelled {_label(label)!r}, "
                                              "without a unit in parentheses or brackets"))
    return problems


def check_figure(fig: Figure, drawn: DrawnTexts | None = None, renderer=None) -> list[FigureProblem]:
    """Every problem of ``fig`` a reader would see (an empty list: none found).

    Parameters
    ----------
    fig : matplotlib.figure.Figure
        On an Agg canvas (`style.new_figure`).
    drawn, renderer : optional
        From `record_drawn_texts` around a draw that already happened (`style.save` passes the
        savefig's); without them the figure is drawn here.

    Returns
    -------
    list of FigureProblem
    """
    if drawn is None or renderer is None:
        drawn, renderer = record_drawn_texts(fig, fig.canvas.draw)
    texts = [t for t in drawn.texts if t.get_text().strip()]
    boxes = [(t, _box(t, renderer)) for t in texts]
    return (_outside(fig, boxes) + _overlaps(boxes) + _covers_data(fig, boxes, renderer) + _small_texts(texts)
            + _axis_labels(fig, {id(t) for t in drawn.texts}))


def problems_as_dicts(problems) -> list[dict]:
    """The problems as plain dictionaries (for JSON)."""
    return [asdict(p) for p in problems]
