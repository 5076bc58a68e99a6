"""Figures 1 and 2 and the product check: step length and step frequency against walking speed.

Speeds in m/s, step length in m, step frequency in steps/s (cadence in steps/min where the
axis says so). Speeds without step data (Bohannon 1997) are tick marks along the axis.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ....scaling import G_MPS2
from ..tables import PUBLISHED_SLOPE, published_walk_parameter
from .style import (
    PUBLISHED_COLOUR,
    REFIT_COLOUR,
    SERIES_COLOURS,
    SOURCE_COLOURS,
    legend_below,
    new_figure,
)

__all__ = ["SOURCE_STYLE", "figure1_steps_vs_speed", "figure2_step_functions",
           "figure_slope_check"]


#: Marker style and legend label of each data set of the adult walking step groups (``{n}``: its
#: groups, counted in the table drawn).
SOURCE_STYLE = {
    "oberg1993": dict(marker="o", color=SOURCE_COLOURS["oberg1993"],
                      label="Öberg 1993 ({n} adult groups, normal speed)"),
    "hollman2011": dict(marker="s", color=SOURCE_COLOURS["hollman2011"],
                        label="Hollman 2011 ({n} groups aged 70+, usual speed; step = stride/2, derived)"),
    "schwartz2008": dict(marker="^", color=SOURCE_COLOURS["schwartz2008"], mfc="none",
                         label="Schwartz 2008 children, {n} speed groups — DERIVED: scaled to the reference adult"),
}

#: Style of each data set of the product check (published curves are lines).
_SLOPE_STYLES = {
    "oberg1993": dict(marker="o", color=SOURCE_COLOURS["oberg1993"]),
    "hollman2011": dict(marker="s", color=SOURCE_COLOURS["hollman2011"]),
    "schwartz2008_dimensionless": dict(marker="^", color=SOURCE_COLOURS["schwartz2008"]),
    "all_pooled_dimensionless": dict(marker="x", color=SOURCE_COLOURS["all_pooled"]),
    "yi2013_table1_curves": dict(color=PUBLISHED_COLOUR),
    "yi2013_table2_curves": dict(color=SERIES_COLOURS[2]),
}

#: Printed speed range of Table 1 (m/s), where its curves are drawn.
_TABLE1_SPEEDS_MPS = np.linspace(0.6, 2.4, 181)


def _speed_rug(ax, bohannon: pd.DataFrame | None) -> None:
    """Bohannon 1997 comfortable and maximum speeds (m/s) as tick marks along the bottom axis."""
    if bohannon is None:
        return
    transform = ax.get_xaxis_transform()
    for column, colour, label in (
        ("comfortable_speed_mps", SERIES_COLOURS[0],
         "Bohannon 1997 comfortable speeds (speed only, no step data)"),
        ("max_speed_mps", SERIES_COLOURS[1], "Bohannon 1997 maximum speeds (speed only, no step data)"),
    ):
        values = bohannon[column].to_numpy(float)
        ax.vlines(values, 0.0, 0.05, transform=transform, color=colour, lw=1.2, label=label)


def _group_points(ax, groups: pd.DataFrame, column: str, factor: float = 1.0) -> None:
    """One marker per group mean and data set (`SOURCE_STYLE`), ``column`` times ``factor``."""
    for source, style in SOURCE_STYLE.items():
        part = groups[groups["source"] == source]
        if part.empty:
            continue
        ax.plot(part["speed_mps"], part[column] * factor, ls="none", ms=6,
                **dict(style, label=style["label"].format(n=len(part))))


def figure1_steps_vs_speed(groups: pd.DataFrame, bohannon: pd.DataFrame | None = None) -> Figure:
    """Figure 1: step length (m) and cadence (steps/min) of every group against speed (m/s).

    Parameters
    ----------
    groups : pandas.DataFrame
        `gaitdata.pipeline.models.walking.adult_walking_step_groups()`: ``source``,
        ``speed_mps``, ``step_length_m``, ``step_frequency_steps_per_s``.
    bohannon : pandas.DataFrame, optional
        `gaitdata.pipeline.sources.bohannon1997.speed_groups()` (speeds only, tick marks).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(11, 4.6, 1, 2)
    for ax, column, factor, ylabel in (
        (axes[0, 0], "step_length_m", 1.0, "step length (m)"),
        (axes[0, 1], "step_frequency_steps_per_s", 60.0, "cadence (steps/min)"),
    ):
        ax.plot(_TABLE1_SPEEDS_MPS, published_walk_parameter(column, _TABLE1_SPEEDS_MPS) * factor,
                color=PUBLISHED_COLOUR, lw=2, label="Yi 2013 Table 1 equation (X in m/s), 0.6–2.4 m/s")
        _group_points(ax, groups, column, factor)
        _speed_rug(ax, bohannon)
        ax.set_xlabel("walking speed (m/s)")
        ax.set_ylabel(ylabel)
        ax.set_xlim(0.4, 2.6)
        ax.grid(alpha=0.3)
    axes[0, 0].set_title("step length")
    axes[0, 1].set_title("cadence")
    legend_below(fig, axes[0, 0])
    fig.suptitle("Figure 1 — step length and cadence against speed: published Table 1 and every group "
                 "mean the package has\n(the paper's Waters 1988 data and Öberg 1993 slow/fast groups are "
                 "missing)", fontsize=10)
    return fig


def _step_function_panel(ax, fit, name: str, ylabel: str, leg_length_m: float, level: float,
                         model_curves: pd.DataFrame | None) -> None:
    """The coefficient JSON's refit with its prediction band, the 25-group quadratic, the published curve."""
    root = np.sqrt(G_MPS2 * leg_length_m)
    scale = leg_length_m if name == "step_length_m" else np.sqrt(G_MPS2 / leg_length_m)
    domain = ""
    if model_curves is not None:
        v = model_curves["speed_mps"]
        if f"{name}_pi_low" in model_curves:
            ax.fill_between(v, model_curves[f"{name}_pi_low"], model_curves[f"{name}_pi_high"], color=REFIT_COLOUR,
                            alpha=0.12, lw=0, label="coefficient JSON refit: 95 % prediction band (a new person)")
        ax.plot(v, model_curves[name], color=REFIT_COLOUR, lw=2.2,
                label="coefficient JSON refit (what gaitdata params gives), over its domain")
        for edge in (float(v.min()), float(v.max())):
            ax.axvline(edge, color=REFIT_COLOUR, lw=0.8, ls=":")
        domain = f"\nJSON refit domain {float(v.min()):.2f}–{float(v.max()):.2f} m/s (dotted)"
    x_hat = np.linspace(fit.x_min, fit.x_max, 200)
    speeds = x_hat * root
    lo, hi = fit.confidence_band(x_hat, level)
    ax.fill_between(speeds, lo * scale, hi * scale, color=SERIES_COLOURS[3], alpha=0.25, lw=0,
                    label=f"quadratic over the {fit.n} group means: {level:.0%} confidence band")
    ax.plot(speeds, fit(x_hat) * scale, color=SERIES_COLOURS[3], ls="--", lw=1.6,
            label=f"quadratic in v/√(gL) over the {fit.n} group means (a comparison fit, not the refit)")
    ax.plot(_TABLE1_SPEEDS_MPS, published_walk_parameter(name, _TABLE1_SPEEDS_MPS), color=PUBLISHED_COLOUR,
            lw=2, label="Yi 2013 Table 1 equation (X in m/s)")
    ax.set_title(f"{ylabel.split(' (')[0]}: {fit.n}-group quadratic R² = {fit.r_squared:.3f} (dimensionless)"
                 + domain, fontsize=9)


def _subject_points(ax, subjects: pd.DataFrame | None, name: str) -> None:
    """Per-subject means (Schreiber 2019 adults), scaled to the reference leg: hollow diamonds."""
    if subjects is not None:
        ax.plot(subjects["speed_mps"], subjects[name], ls="none", marker="D", mfc="none", ms=5,
                color=SOURCE_COLOURS["schreiber2019"],
                label=f"Schreiber 2019: {len(subjects)} subject x speed means — DERIVED: scaled to the reference adult")


def figure2_step_functions(groups: pd.DataFrame, fits: dict, leg_length_m: float, level: float = 0.95, *,
                           model_curves: pd.DataFrame | None = None, subjects: pd.DataFrame | None = None) -> Figure:
    """Figure 2: the step functions of speed, published and refitted, with bands and domain.

    Parameters
    ----------
    groups : pandas.DataFrame
        The group means, as for `figure1_steps_vs_speed`.
    fits : dict
        `gaitdata.pipeline.models.walking.fit_steps(groups)`: dimensionless quadratics keyed
        ``step_length_m`` and ``step_frequency_steps_per_s`` over the 25 group means.
    leg_length_m : float
        Reference leg length (m) at which everything is drawn; the published Table 1 curves are
        drawn over 0.6-2.4 m/s.
    level : float
        Confidence level of the quadratic's band (0-1).
    model_curves : pandas.DataFrame, optional
        `gaitdata.pipeline.report.summaries.model_step_curves`: the coefficient JSON's refit (what
        the library gives) with its 95 % prediction bands, drawn solid.
    subjects : pandas.DataFrame, optional
        Per-subject step values at ``leg_length_m``
        (`gaitdata.pipeline.report.summaries.subjects_at_reference_leg`), hollow diamonds.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(11, 5.6, 1, 2)
    for ax, name, ylabel in (
        (axes[0, 0], "step_length_m", "step length (m)"),
        (axes[0, 1], "step_frequency_steps_per_s", "step frequency (steps/s)"),
    ):
        _step_function_panel(ax, fits[name], name, ylabel, leg_length_m, level, model_curves)
        _group_points(ax, groups, name)
        _subject_points(ax, subjects, name)
        ax.set_xlabel("walking speed (m/s)")
        ax.set_ylabel(ylabel)
        ax.grid(alpha=0.3)
    legend_below(fig, axes[0, 0])
    fig.suptitle(f"Figure 2 — step functions of speed at the reference adult (leg length "
                 f"{leg_length_m:.3f} m): published and refitted", fontsize=10)
    return fig


def _product_panel(ax, datasets: dict, fits: pd.DataFrame, names, unit: str, title: str) -> None:
    """Step length x step frequency against speed for some data sets, with their lines."""
    lows, highs = [], []
    for name in names:
        data = datasets[name]
        row = fits.loc[name]
        speed = data["speed"]
        product = data["step_length"] * data["step_frequency"]
        lows.append(speed.min())
        highs.append(speed.max())
        style = _SLOPE_STYLES[name]
        line = np.array([speed.min(), speed.max()])
        if data["is_data"]:
            ax.plot(speed, product, ls="none", ms=6, **style,
                    label=f"{name}: slope {row.slope:.3f} [{row.slope_ci_low:.3f}, {row.slope_ci_high:.3f}]")
            ax.plot(line, row.intercept + row.slope * line, color=style["color"], lw=1)
        else:
            ax.plot(speed, product, lw=2, **style,
                    label=f"{name} (published curve, not data): line slope {row.slope:.3f}")
    span = np.array([min(lows), max(highs)])
    ax.plot(span, span, color="k", lw=0.8, ls=":", label="product = speed (slope 1)")
    ax.set_title(title)
    ax.set_xlabel(f"speed ({unit})")
    ax.set_ylabel(f"step length × step frequency ({unit})")
    ax.grid(alpha=0.3)


def _slope_panel(ax, table: pd.DataFrame) -> None:
    """Every data set's slope with its confidence interval (published curves: a diamond)."""
    y = np.arange(len(table))[::-1]
    for yi, row in zip(y, table.itertuples(index=False)):
        colour = _SLOPE_STYLES.get(row.dataset, {}).get("color", SOURCE_COLOURS["all_pooled"])
        if row.is_data:
            ax.errorbar(row.slope, yi, xerr=[[row.slope - row.slope_ci_low], [row.slope_ci_high - row.slope]],
                        fmt="o", color=colour, capsize=3)
        else:
            ax.plot(row.slope, yi, marker="D", color=colour, ls="none")
    ax.axvline(PUBLISHED_SLOPE, color=PUBLISHED_COLOUR, ls="--", label=f"paper: slope {PUBLISHED_SLOPE}")
    ax.axvline(1.0, color="k", lw=0.8, ls=":", label="slope 1")
    ax.set_yticks(y, [f"{r.dataset} (n={r.n})" for r in table.itertuples(index=False)], fontsize=8)
    ax.set_ylabel("data set (n = group means, or samples of a published curve)")
    ax.set_xlabel("slope, 95 % CI (dimensionless); ◆ published curve")
    ax.set_title("slopes of the product against speed")
    ax.grid(alpha=0.3, axis="x")


def figure_slope_check(datasets: dict, table: pd.DataFrame) -> Figure:
    """Step length x step frequency against speed for every data set, and the slopes with CI.

    Parameters
    ----------
    datasets : dict
        `gaitdata.pipeline.report.tables.slope_check_datasets()`: per data set ``speed``,
        ``step_length``, ``step_frequency`` (m/s, m, steps/s, or dimensionless) and ``is_data``.
    table : pandas.DataFrame
        The matching `gaitdata.pipeline.report.tables.slope_check_table()`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(15, 5.6, 1, 3)
    fits = table.set_index("dataset")
    _product_panel(axes[0, 0], datasets, fits, ("oberg1993", "hollman2011", "yi2013_table1_curves"), "m/s",
                   "adult walking (m/s)")
    _product_panel(axes[0, 1], datasets, fits, ("schwartz2008_dimensionless", "all_pooled_dimensionless"),
                   "dimensionless", "dimensionless (Hof 1996)")
    _slope_panel(axes[0, 2], table)
    legend_below(fig, axes[0], ncol=3)
    fig.suptitle("The paper's quality check: step length × step frequency against speed "
                 f"(the paper reports a line of slope {PUBLISHED_SLOPE})", fontsize=10)
    return fig
