"""Figures 11 and 12: children's step length and cadence against walking and running speed.

Speeds in m/s, step length in m, cadence in steps/min; dimensionless quantities after Hof
1996 (speed v / sqrt(g L), step length s / L, cadence f sqrt(L / g)). The curves and tables
these figures draw come from `gaitdata.pipeline.report.children`.
"""

from __future__ import annotations

import textwrap

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ....scaling import G_MPS2
from ...sources import schwartz2008
from .style import REFIT_COLOUR, SERIES_COLOURS, SOURCE_COLOURS, WARNING_COLOUR, legend_below, new_figure

__all__ = ["figure11_children_walking", "figure12_children_running"]


#: Per column of Figure 11: parameter, dimensionless column, its SD column, axis word.
_STEP_COLUMNS = (
    ("step_length_m", "step_length_hat", "step_length_hat_sd", "step length"),
    ("step_frequency_steps_per_s", "step_frequency_hat", "step_frequency_hat_sd", "cadence"),
)


def _group_means(descriptives: pd.DataFrame) -> pd.DataFrame:
    """Group means and SDs of the three dimensionless quantities, slowest group first."""
    order = list(schwartz2008.SPEED_GROUPS)
    mean = descriptives.pivot(index="speed_group", columns="quantity", values="mean").loc[order]
    spread = descriptives.pivot(index="speed_group", columns="quantity", values="sd").loc[order]
    return pd.DataFrame({
        "speed_hat": mean["dimensionless_speed"], "step_length_hat": mean["dimensionless_step_length"],
        "step_frequency_hat": mean["dimensionless_cadence"], "speed_hat_sd": spread["dimensionless_speed"],
        "step_length_hat_sd": spread["dimensionless_step_length"],
        "step_frequency_hat_sd": spread["dimensionless_cadence"],
    })


def _dimensionless_panel(ax, fit, groups: pd.DataFrame, x_hat, column: int, level: float) -> None:
    """Draw the dimensionless fit with its confidence band and the group means ± 1 SD."""
    _, hat, sd_column, word = _STEP_COLUMNS[column]
    lo, hi = fit.confidence_band(x_hat, level)
    ax.fill_between(x_hat, lo, hi, color=REFIT_COLOUR, alpha=0.2, label=f"{level:.0%} confidence band")
    ax.plot(x_hat, fit(x_hat), color=REFIT_COLOUR, ls="--",
            label=f"quadratic fit, n = {fit.n}, R² = {fit.r_squared:.4f}")
    ax.errorbar(groups["speed_hat"], groups[hat], xerr=groups["speed_hat_sd"], yerr=groups[sd_column],
                fmt="^", color=SOURCE_COLOURS["schwartz2008"], capsize=3,
                label="Schwartz 2008 group mean ± 1 SD (as published)")
    ax.set_xlabel("speed v / √(gL) (dimensionless)")
    ax.set_ylabel(f"{word} " + ("s / L" if column == 0 else "f √(L/g)") + " (dimensionless)")
    ax.set_title(f"{word}, dimensionless (measured)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def _scaled_panel(ax, fit, groups: pd.DataFrame, x_hat, column: int, children: dict[str, float],
                  model_curves: dict) -> None:
    """Draw the fit and group means scaled to each child (DERIVED), and the JSON's curves dotted."""
    name, hat, _, word = _STEP_COLUMNS[column]
    for (label, leg), colour in zip(children.items(), SERIES_COLOURS[:3]):
        root = np.sqrt(G_MPS2 * leg)
        scale = leg if column == 0 else np.sqrt(G_MPS2 / leg) * 60.0
        ax.plot(x_hat * root, fit(x_hat) * scale, color=colour, ls="--",
                label=f"fit scaled to {label} (L = {leg:.3f} m) — DERIVED")
        ax.plot(groups["speed_hat"] * root, groups[hat] * scale, marker="^", mfc="none", ls="none",
                color=colour, label=f"group means scaled to {label} — DERIVED")
    # one dotted curve per child, in that child's colour (the curves are in the order of the children)
    for (label, frame), colour in zip(model_curves.items(), SERIES_COLOURS[:3]):
        values = frame[name] * (1.0 if column == 0 else 60.0)
        ax.plot(frame["speed_mps"], values, color=colour, ls=":", lw=2.2, label=label)
    ax.set_xlabel("walking speed (m/s)")
    ax.set_ylabel("step length (m)" if column == 0 else "cadence (steps/min)")
    ax.set_title(f"{word} scaled by dynamic similarity (Hof 1996)", fontsize=9)
    ax.legend(fontsize=8)
    ax.grid(alpha=0.3)


def figure11_children_walking(descriptives: pd.DataFrame, fits: dict, children: dict[str, float],
                              level: float = 0.95, model_curves: dict | None = None) -> Figure:
    """Figure 11: children's step length and cadence against speed, dimensionless and scaled.

    Parameters
    ----------
    descriptives : pandas.DataFrame
        `gaitdata.pipeline.sources.schwartz2008.dimensionless_parameters()` (group means and
        SDs as published).
    fits : dict
        `gaitdata.pipeline.models.walking.fit_steps` of the group means (dimensionless).
    children : dict of str to float
        A label (e.g. ``"108 cm child"``) to its leg length, m
        (`gaitdata.pipeline.report.children.child_leg_lengths_m`).
    level : float
        Confidence level of the band (0-1).
    model_curves : dict of str to pandas.DataFrame, optional
        A label to a frame of ``speed_mps``, ``step_length_m``, ``step_frequency_steps_per_s``
        (what the coefficient JSON offers, `gaitdata.pipeline.report.children.child_walking_curves`),
        drawn dotted.

    Returns
    -------
    matplotlib.figure.Figure
    """
    groups = _group_means(descriptives)
    fig, axes = new_figure(12, 8.4, 2, 2)
    x_hat = np.linspace(fits["step_length_m"].x_min, fits["step_length_m"].x_max, 200)
    for column, (name, *_) in enumerate(_STEP_COLUMNS):
        _dimensionless_panel(axes[0, column], fits[name], groups, x_hat, column, level)
        _scaled_panel(axes[1, column], fits[name], groups, x_hat, column, children, model_curves or {})
    fig.suptitle("Figure 11 — children walking: Schwartz 2008 (5 speed groups) in place of the paper's "
                 "missing [14] (20 Brazilian children aged 3–6)", fontsize=10)
    return fig


def figure12_children_running(curves: dict[str, pd.DataFrame], statement: str, *, use=(),
                              advice: str = "") -> Figure:
    """Figure 12 stand-in: no children running data exist here; show what is offered, labelled.

    Parameters
    ----------
    curves : dict of str to pandas.DataFrame
        A label, which must say what the curve is (e.g. "adult running (Yi 2013 Table 2) scaled
        to a 108 cm child — DERIVED, not children's data"), to a frame of ``speed_mps``,
        ``step_length_m``, ``step_frequency_steps_per_s``
        (`gaitdata.pipeline.report.children.children_running`).
    statement : str
        What the package offers for children running, printed on the figure.
    use : sequence of str
        The labels of the curves to use (what `GaitModel.params` gives): drawn solid and thick,
        their legend entries start "USE:"; the others are drawn dotted, "comparison only:".
    advice : str
        Which curves to use and why (`gaitdata.pipeline.report.children.running_advice`),
        printed under the title.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(12, 5.6, 1, 2)
    for ax, name, factor, ylabel in ((axes[0, 0], "step_length_m", 1.0, "step length (m)"),
                                     (axes[0, 1], "step_frequency_steps_per_s", 60.0, "cadence (steps/min)")):
        for (label, frame), colour in zip(curves.items(), SERIES_COLOURS):
            chosen = label in use
            ax.plot(frame["speed_mps"], frame[name] * factor, color=colour, ls="-" if chosen else ":",
                    lw=2.2 if chosen else 1.4,
                    label=("USE: " if chosen else ("comparison only: " if use else "")) + label)
        ax.set_xlabel("running speed (m/s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
        ax.set_title("NO MEASURED CHILDREN'S DATA", fontsize=9, color=WARNING_COLOUR)
    legend_below(fig, axes[0, 0], ncol=1)
    wrapped = "\n".join(textwrap.wrap(advice, 190)) if advice else ""
    fig.suptitle("Figure 12 — children running: the paper's [14] data are missing and no children running "
                 f"data were found.\n{statement}" + (f"\n{wrapped}" if wrapped else ""), fontsize=8.5)
    return fig
