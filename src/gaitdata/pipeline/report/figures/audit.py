"""The audit's figure: Table 1's % cycle curves against the measured timing of the extrema."""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure
from matplotlib.lines import Line2D

from ....scaling import polyval
from ...models import published
from .style import PARAMETER_COLOURS, TIMING_LABEL, new_figure, plot_solid_inside

__all__ = ["AUDIT_TIMING_FIGURE", "figure_audit_timing"]

#: Fixed output name (``build/figures/<name>.png``) of `figure_audit_timing`.
AUDIT_TIMING_FIGURE = "audit_table1_timing_vs_schwartz2008"

#: Table 1's printed speed range (m/s): the published curves are drawn over it and no further.
_PRINTED_MPS = published.SPEED_DOMAINS_MPS["walk"]


def _legend(fig: Figure, names) -> None:
    """One legend below both panels: a colour per extremum, a style per kind of curve."""
    handles = [Line2D([], [], color=PARAMETER_COLOURS[n.removesuffix("_pct")], lw=3) for n in names]
    labels = [n.removesuffix("_pct").replace("_", " ") for n in names]
    handles += [Line2D([], [], color="k", lw=1.5),
                Line2D([], [], color="k", lw=1.0, ls=":"),
                Line2D([], [], color="k", ls="none", marker="^", mfc="none", ms=7)]
    labels += ["Table 1 % cycle equation as printed (X in m/s), where the paper fitted it",
               "the same equation at printed speeds it was not fitted to",
               "Schwartz 2008: extremum of a group mean curve (DERIVED; group speed scaled to the 169 cm adult)"]
    fig.legend(handles, labels, loc="outside lower center", ncol=2, fontsize=8, frameon=False)


def figure_audit_timing(walking_timing: pd.DataFrame, fitted_mps: dict[str, tuple[float, float]]) -> Figure:
    """Table 1 % cycle curves against the Schwartz 2008 event times at equal dimensionless speed.

    Markers are DERIVED in speed (group speeds scaled to the 169 cm adult, m/s) and in time
    (extrema of group mean curves, % gait cycle). The published curves are drawn over Table 1's
    printed speeds (0.6-2.4 m/s), solid where the paper fitted them and dotted elsewhere.

    Parameters
    ----------
    walking_timing : pandas.DataFrame
        The audit's ``walking_timing`` table (`gaitdata.pipeline.audit.findings.run_audit`):
        ``parameter``, ``speed_mps_scaled``, ``measured_pct``.
    fitted_mps : dict of str to (float, float)
        Speeds (m/s) each % cycle equation was fitted to, by parameter
        (`gaitdata.pipeline.report.summaries.fitted_speed_ranges_mps`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(12, 5.8, 1, 2)
    x = np.linspace(*_PRINTED_MPS, 181)
    eqs = published.model_set()["populations"]["adult"]["walk"]["parameters"]
    names = list(dict.fromkeys(walking_timing["parameter"]))
    for ax, joint in zip(axes[0], ("hip", "knee")):
        for name, d in walking_timing.groupby("parameter", sort=False):
            if not name.startswith(joint):
                continue
            colour = PARAMETER_COLOURS[name.removesuffix("_pct")]
            plot_solid_inside(ax, x, polyval(eqs[name]["coefficients"], x), *fitted_mps[name], colour=colour,
                              label=name, lw=1.5)
            ax.plot(d["speed_mps_scaled"], d["measured_pct"], ls="none", marker="^", mfc="none", mec=colour, ms=7)
        ax.set_xlabel("walking speed (m/s; Schwartz groups scaled to the 169 cm adult)")
        ax.set_ylabel(TIMING_LABEL)
        ax.set_title(f"Table 1 timing against measured timing: {joint}", fontsize=10)
        ax.set_xlim(0.4, 2.5)
        ax.grid(alpha=0.3)
    _legend(fig, names)
    fig.suptitle("Knee: Table 1's stance 'Flexion' line runs with the measured stance EXTENSION and vice versa "
                 "(labels swapped; see the audit findings).", fontsize=9)
    return fig
