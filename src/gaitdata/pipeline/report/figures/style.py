"""The one place for how figures look and how figures and tables are written.

Every figure of the report is a `matplotlib.figure.Figure` built without pyplot (no global
state, an Agg canvas), so that it is the same in a notebook, a test or a script. `save`
writes ``build/figures/<name>.png`` at a fixed dpi with no ``Software`` metadata, so that the
same inputs and the same matplotlib give the same bytes, and returns a `SavedFigure` that a
notebook displays as that PNG. `save_table` writes ``build/tables/<name>.csv`` the same way.

Where they go. Under `gaitdata reproduce` (which sets ``GAITDATA_BUILD_DIR`` to its staging
directory) into the build being made. A notebook run by hand writes to ``scratch/figures`` and
``scratch/tables`` in the repository instead (`SCRATCH_DIRNAME`, git-ignored): ``build/`` is written
only by reproduce, so its figures, tables and ``index.html`` always belong to one run.

Plot conventions. Measured group means are markers; a marker is filled when the value was
read from the source and hollow when it is DERIVED (scaled by dynamic similarity, or a
difference of measured values); the legend says which. Published equations are solid lines
(dotted outside the speeds they were fitted to), this package's fits dashed lines with shaded
confidence (dark) and prediction (light) bands.
"""

from __future__ import annotations

import json
import os
import warnings
from pathlib import Path

import numpy as np
import pandas as pd
from matplotlib import rc_context
from matplotlib.backends.backend_agg import FigureCanvasAgg
from matplotlib.figure import Figure
from matplotlib.layout_engine import PlaceHolderLayoutEngine

from ....errors import use_one_line_warnings
from ... import paths
from .check import check_figure, problems_as_dicts, record_drawn_texts

# Every notebook imports this module: its pages show a warning as one `gaitdata: warning:` line, without
# the library's source path, and each of gaitdata's warnings once (issue 16 item 21).
use_one_line_warnings()

__all__ = [
    "DPI", "PUBLISHED_COLOUR", "REFIT_COLOUR", "RUNNING_REFIT_COLOUR", "WARNING_COLOUR", "GROUP_COLOURS",
    "SOURCE_COLOURS", "SERIES_COLOURS", "PARAMETER_COLOURS",
    "SCRATCH_DIRNAME", "TIMING_LABEL", "SavedFigure", "output_dir", "new_figure", "write_png", "save", "save_table",
    "legend_below", "plot_solid_inside",
]

#: Axis label of every % gait cycle axis (0 = foot contact).
TIMING_LABEL = "timing (% gait cycle; 0 = foot contact)"

#: Directory (in the repository) of the figures and tables of a notebook run by hand.
SCRATCH_DIRNAME = "scratch"

#: Resolution of every saved figure (dots per inch).
DPI = 120

#: Colour of the published Yi et al. 2013 equations.
PUBLISHED_COLOUR = "#d62728"

#: Colour of a warning written on a figure (e.g. "NO MEASURED DATA").
WARNING_COLOUR = "#d62728"

#: Colour of this package's refitted curves and their bands (walking figures).
REFIT_COLOUR = "#333333"

#: Colour of the refitted running curves (Figures 6-10).
RUNNING_REFIT_COLOUR = "#222222"

#: Colours of the five Schwartz 2008 speed groups, slowest first (matplotlib viridis samples).
GROUP_COLOURS = ("#440154", "#3b528b", "#21918c", "#5ec962", "#d8b500")

#: Colour of each measured data set (matplotlib tab10).
SOURCE_COLOURS = {
    "oberg1993": "#1f77b4", "hollman2011": "#ff7f0e", "schwartz2008": "#2ca02c",
    "all_pooled": "#7f7f7f", "oberg1994": "#1f77b4", "schwartz2008_anova": "#17becf", "schreiber2019": "#9467bd",
}

#: Colours of further series in one panel (children, extra speed sets), in order of use.
SERIES_COLOURS = ("#9467bd", "#8c564b", "#e377c2", "#7f7f7f")

#: Colour of each gait parameter by its base name (the extremum, without ``_deg`` / ``_pct``).
PARAMETER_COLOURS = {
    "knee_stance_flexion": "#1f77b4", "knee_stance_extension": "#ff7f0e",
    "knee_swing_flexion": "#2ca02c", "knee_swing_extension": "#9467bd",
    "hip_flexion": "#1f77b4", "hip_extension": "#ff7f0e",
    "step_length": "#1f77b4", "step_frequency": "#2ca02c",
}


class SavedFigure:
    """A figure written to disk; displays as its PNG in a notebook.

    Parameters
    ----------
    path : path
        The PNG file.
    problems : sequence of `check.FigureProblem`
        What the figure check found (empty: nothing).
    alt : str
        Its alternative text (a notebook page's ``<img alt>``), in the display's metadata.
    """

    def __init__(self, path: Path, problems=(), alt: str = ""):
        self.path = Path(path)
        self.problems = list(problems)
        self.alt = alt

    def _repr_png_(self):
        """Return the PNG bytes and their metadata (the alternative text): what Jupyter displays."""
        return self.path.read_bytes(), {"alt": self.alt or f"figure {self.path.stem.replace('_', ' ')}"}

    def __repr__(self) -> str:
        """Name the file without its absolute path, so executed notebooks are the same across builds."""
        if self.path.parent.parent.name == SCRATCH_DIRNAME:
            return (f"<figure saved as {SCRATCH_DIRNAME}/figures/{self.path.name} (run by hand; build/ is "
                    "written only by gaitdata reproduce)>")
        return f"<figure saved as figures/{self.path.name}>"


def output_dir(kind: str) -> Path:
    """Directory of ``kind`` (``"figures"`` or ``"tables"``): in the build reproduce makes, else in scratch.

    Parameters
    ----------
    kind : str
        ``"figures"`` or ``"tables"``.

    Returns
    -------
    pathlib.Path
        ``$GAITDATA_BUILD_DIR/<kind>`` when `gaitdata reproduce` runs the notebook, otherwise
        ``<repository>/scratch/<kind>``.
    """
    if kind not in ("figures", "tables"):
        raise ValueError(f"kind must be 'figures' or 'tables', not {kind!r}")
    if os.environ.get("GAITDATA_BUILD_DIR"):
        return paths.build_dir() / kind
    return paths.repo_root() / SCRATCH_DIRNAME / kind


def new_figure(width_in: float, height_in: float, nrows: int = 1, ncols: int = 1, **subplot_kw):
    """Return a pyplot-free figure on an Agg canvas and its 2-D axes array.

    Parameters
    ----------
    width_in, height_in : float
        Figure size in inches (at `DPI` dots per inch).
    nrows, ncols : int
        Grid of axes.
    **subplot_kw
        Passed to `matplotlib.figure.Figure.subplots` (``sharex``, ``sharey``, ...).

    Returns
    -------
    tuple of (matplotlib.figure.Figure, numpy.ndarray of Axes)
        The axes array is always 2-D (``squeeze=False``).
    """
    fig = Figure(figsize=(width_in, height_in), dpi=DPI, layout="constrained")
    FigureCanvasAgg(fig)
    axes = fig.subplots(nrows, ncols, squeeze=False, **subplot_kw)
    return fig, axes


def _output_path(name: str, suffix: str, directory: Path | None, kind: str) -> Path:
    """``<directory>/<name><suffix>``, ``directory`` defaulting to `output_dir` ``(kind)``; created if needed."""
    if not name or "/" in name or name.endswith(suffix):
        raise ValueError(f"output name {name!r} must be a bare file stem such as 'figure1_steps_vs_speed' "
                         f"(no directory, no {suffix})")
    directory = Path(directory) if directory is not None else output_dir(kind)
    directory.mkdir(parents=True, exist_ok=True)
    return directory / f"{name}{suffix}"


def write_png(fig: Figure, path: Path) -> None:
    """Write ``fig`` as a PNG at `DPI` without Software metadata: `Figure.savefig`'s bytes, drawn once.

    With a layout engine (every figure of `new_figure`: constrained layout), ``savefig`` first draws
    the whole figure without rendering it, only so that the layout runs in that draw, then draws it
    again, rendered, with the layout switched off. Here the layout runs alone (each axes' aspect
    applied first, as that draw does before it), then ``savefig`` draws once: the same positions and
    the same bytes (tests/pipeline/report/test_figures.py compares them), about a third less CPU.
    """
    engine = fig.get_layout_engine()
    if engine is None or isinstance(engine, PlaceHolderLayoutEngine) or fig.dpi != DPI:
        fig.savefig(path, dpi=DPI, format="png", metadata={"Software": None})  # laid out at another dpi
        return
    # set_layout_engine(None) takes the rc file's layout unless both are off
    with rc_context({"figure.autolayout": False, "figure.constrained_layout.use": False}):
        try:
            for ax in fig.axes:
                locator = ax.get_axes_locator()
                ax.apply_aspect(locator(ax, fig.canvas.get_renderer()) if locator else None)
            engine.execute(fig)
            fig.set_layout_engine(None)  # savefig's unrendered draw is for the layout: done
            fig.savefig(path, dpi=DPI, format="png", metadata={"Software": None})
        finally:
            fig.set_layout_engine(engine)


def save(fig: Figure, name: str, *, directory: Path | None = None, alt: str | None = None) -> SavedFigure:
    """Write ``<directory>/<name>.png`` (fixed dpi, no Software metadata), check it, and return it.

    The figure check (`check.check_figure`) runs on the same draw. Its result is written to
    ``figure_checks/<name>.json`` beside ``figures/`` when ``directory`` is the default, and
    a figure with problems warns (`UserWarning`), so that an executed notebook shows them.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    name : str
        Bare file stem, e.g. ``"figure1_steps_vs_speed"``.
    directory : path, optional
        Default `output_dir` ``("figures")``: ``build/figures`` of the run under reproduce, else
        ``scratch/figures``.
    alt : str, optional
        Alternative text (default: the figure's caption, `gaitdata.pipeline.report.captions.alt_text`).

    Returns
    -------
    SavedFigure
        With ``.problems``, the figure check's findings.
    """
    path = _output_path(name, ".png", directory, "figures")
    FigureCanvasAgg(fig)
    drawn, renderer = record_drawn_texts(fig, lambda: write_png(fig, path))
    problems = check_figure(fig, drawn, renderer)
    if directory is None:
        record = output_dir("figures").parent / "figure_checks" / f"{name}.json"
        record.parent.mkdir(parents=True, exist_ok=True)
        record.write_text(json.dumps({"figure": f"{name}.png", "problems": problems_as_dicts(problems)},
                                     indent=1, ensure_ascii=False) + "\n", encoding="utf-8")
    if problems:
        warnings.warn(f"figure {name}: {len(problems)} problem(s): " + "; ".join(p.detail for p in problems),
                      stacklevel=2)
    if alt is None:
        from ..captions import alt_text

        alt = alt_text(name)
    return SavedFigure(path, problems, alt)


def save_table(table: pd.DataFrame, name: str, *, directory: Path | None = None,
               float_format: str = "%.6g") -> Path:
    """Write ``<directory>/<name>.csv`` (no index, fixed float format) and return the path.

    Parameters
    ----------
    table : pandas.DataFrame
    name : str
        Bare file stem, e.g. ``"slope_check"``.
    directory : path, optional
        Default `output_dir` ``("tables")``: ``build/tables`` of the run under reproduce, else
        ``scratch/tables``.
    float_format : str
        printf format of floats (default 6 significant digits).

    Returns
    -------
    pathlib.Path
    """
    path = _output_path(name, ".csv", directory, "tables")
    _without_noise(table).to_csv(path, index=False, float_format=float_format, lineterminator="\n")
    return path


#: |R²| below this is floating-point noise of a fit that explains nothing (a constant): written 0.
_R_SQUARED_NOISE = 1e-12


def _without_noise(table: pd.DataFrame) -> pd.DataFrame:
    """``table`` with every R² column's floating-point noise about 0 (-2.2e-16 for a constant fit) written 0."""
    columns = [c for c in table.columns if "r_squared" in str(c) and pd.api.types.is_float_dtype(table[c])]
    if not columns:
        return table
    out = table.copy()
    for column in columns:
        out[column] = out[column].mask(out[column].abs() < _R_SQUARED_NOISE, 0.0)
    return out


def legend_below(fig: Figure, axes, *, ncol: int = 2, fontsize: float = 8) -> None:
    """One legend under the figure with every distinct label of ``axes``, in order of first use.

    Parameters
    ----------
    fig : matplotlib.figure.Figure
    axes : Axes or iterable of Axes
    ncol : int
        Columns of the legend.
    fontsize : float
        Points.
    """
    handles, labels = [], []
    for ax in (axes if hasattr(axes, "__iter__") else [axes]):
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    if handles:
        fig.legend(handles, labels, loc="outside lower center", ncol=ncol, fontsize=fontsize, frameon=False)


def plot_solid_inside(ax, x, y, lo: float, hi: float, *, colour: str, label: str, lw: float = 2.0,
                      alpha: float = 1.0) -> None:
    """Draw ``y(x)`` solid where ``lo <= x <= hi`` (where it was fitted) and dotted elsewhere.

    One legend entry (the solid part). The two parts share their end samples, so the line is
    unbroken.

    Parameters
    ----------
    ax : matplotlib.axes.Axes
    x, y : array_like
        The curve (x increasing).
    lo, hi : float
        The fitted range, in the units of ``x``.
    colour, label : str
    lw, alpha : float
        Width and opacity of the solid part.
    """
    x = np.asarray(x, dtype=float)
    y = np.asarray(y, dtype=float)
    inside = (x >= lo) & (x <= hi)
    dotted = ~inside
    dotted[1:] |= ~inside[:-1]  # one sample into the fitted range at each end: no gap
    dotted[:-1] |= ~inside[1:]
    ax.plot(x, np.where(inside, y, np.nan), color=colour, lw=lw, alpha=alpha, label=label)
    ax.plot(x, np.where(dotted, y, np.nan), color=colour, lw=1.0, ls=":")
