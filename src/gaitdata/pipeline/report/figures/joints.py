"""Table 1's joint rows and Figures 3-5: hip and knee extrema against speed and on the curves.

Angles in degrees (flexion positive), timing in % of the gait cycle (0 = foot contact),
speeds in m/s, lengths in m. The measured curves are the Schwartz 2008 group means of
typically developing children at five speed groups.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ...sources import schwartz2008
from ..tables import TIMING_ROWS, published_walk_parameter
from .style import (
    GROUP_COLOURS,
    PUBLISHED_COLOUR,
    SOURCE_COLOURS,
    TIMING_LABEL,
    legend_below,
    new_figure,
    plot_solid_inside,
)

__all__ = [
    "KNEE_EVENTS", "figure_table1_joint_ranges", "figure_table1_timing",
    "figure3_leg_postures", "figure4_hip_curves", "figure5_knee_curves", "leg_points",
]


#: The four knee events of the paper's Figure 3: number, name, and the extremum at each.
KNEE_EVENTS = (
    ("1", "heel contact", "knee_swing_extension"),
    ("2", "mid-stance", "knee_stance_flexion"),
    ("3", "heel-off", "knee_stance_extension"),
    ("4", "mid-swing", "knee_swing_flexion"),
)

#: Figure 3's legs: this leg at the event (offset 0 % cycle), the other leg half a cycle later.
_LEG_STYLES = ((0.0, dict(color="k", lw=3, ls="-")), (50.0, dict(color="0.55", lw=2, ls="--")))

#: Printed speed range of Table 1 (m/s), where its curves are drawn.
_TABLE1_SPEEDS_MPS = np.linspace(0.6, 2.4, 181)

#: The three range rows of Table 1 and the panel titles.
_RANGE_PANELS = (("hip_range_deg", "hip flexion − extension range"),
                 ("knee_stance_range_deg", "knee stance flexion − extension"),
                 ("knee_swing_range_deg", "knee swing flexion − extension"))

#: Marker style and legend label of each measured source of `joint_rows_table`.
_RANGE_STYLES = {
    "oberg1994": dict(
        marker="o", color=SOURCE_COLOURS["oberg1994"], ls="none",
        label="Öberg 1994 pooled mean ± 1 SD, by sex and side (measured) — at the ASSUMED Öberg 1993 mean speed"),
    "schreiber2019": dict(
        marker="D", color=SOURCE_COLOURS["schreiber2019"], mfc="none", ls="none", ms=5,
        label="Schreiber 2019 adults, each subject x speed (the refit's walkers) — DERIVED range of his extrema"),
    "schwartz2008_mean_curve": dict(
        marker="^", color=SOURCE_COLOURS["schwartz2008"], mfc="none", ls="none",
        label="Schwartz 2008 extrema of group mean curves — DERIVED (speed scaled to the reference adult)"),
    "schwartz2008_anova": dict(
        marker="v", color=SOURCE_COLOURS["schwartz2008_anova"], mfc="none", ls="none",
        label="Schwartz 2008 ANOVA: mean max swing flexion − mean max extension — DERIVED"),
}


def _periodic_interp(pct, values, at_pct):
    """Value of a one-cycle curve at any % cycle (linear, periodic over 100 %)."""
    pct = np.asarray(pct, dtype=float)
    values = np.asarray(values, dtype=float)
    if np.isclose(pct[-1] - pct[0], 100.0):
        pct, values = pct[:-1], values[:-1]
    return np.interp(np.mod(at_pct, 100.0), pct, values, period=100.0)


def _group_rows(table: pd.DataFrame, group: str, joint: str | None = None) -> pd.DataFrame:
    """Select the rows of one speed group (and one joint, for `schwartz2008.joint_curves`)."""
    keep = table["speed_group"] == group
    if joint is not None:
        keep &= table["joint"] == joint
    return table[keep]


def figure_table1_joint_ranges(table: pd.DataFrame) -> Figure:
    """Table 1's three range rows (deg) against speed (m/s) with Öberg 1994 and Schwartz 2008 values.

    Parameters
    ----------
    table : pandas.DataFrame
        `gaitdata.pipeline.report.tables.joint_rows_table()`.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(14, 4.6, 1, 3)
    for ax, (quantity, title) in zip(axes[0], _RANGE_PANELS):
        ax.plot(_TABLE1_SPEEDS_MPS, published_walk_parameter(quantity, _TABLE1_SPEEDS_MPS),
                color=PUBLISHED_COLOUR, lw=2, label="Yi 2013 Table 1 (printed for X in cm/s; drawn in m/s)")
        part = table[table["quantity"] == quantity]
        for source, style in _RANGE_STYLES.items():
            rows = part[part["source"] == source]
            if rows.empty:
                continue
            style = {"ms": 7, **style}
            if rows["measured_sd"].notna().any():  # Öberg's SDs: error bars
                ax.errorbar(rows["speed_mps"], rows["measured"], yerr=rows["measured_sd"], capsize=3,
                            **{k: v for k, v in style.items() if k != "ls"}, ls="none")
            else:
                ax.plot(rows["speed_mps"], rows["measured"], **style)
        ax.set_title(title)
        ax.set_xlabel("walking speed (m/s)")
        ax.set_ylabel("angle (deg)")
        ax.grid(alpha=0.3)
    legend_below(fig, axes[0])
    fig.suptitle("Table 1, joint rows: published ranges against the measured values the package has",
                 fontsize=10)
    return fig


def figure_table1_timing(table: pd.DataFrame, fitted_mps: dict[str, tuple[float, float]]) -> Figure:
    """Table 1's % cycle column against the extrema timing of the Schwartz 2008 mean curves.

    Each published curve is drawn over Table 1's printed speeds (0.6-2.4 m/s), solid only where
    the paper fitted it (its reads of [18] start at 1.2 m/s) and dotted below.

    Parameters
    ----------
    table : pandas.DataFrame
        `gaitdata.pipeline.report.tables.joint_rows_table()` (its ``%cycle`` rows are drawn).
    fitted_mps : dict of str to (float, float)
        Speeds (m/s) each % cycle equation was fitted to, by parameter
        (`gaitdata.pipeline.report.summaries.fitted_speed_ranges_mps`).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(13, 7.4, 2, 3, sharex=True)
    for ax, quantity in zip(axes.ravel(), TIMING_ROWS):
        lo, hi = fitted_mps[quantity]
        plot_solid_inside(ax, _TABLE1_SPEEDS_MPS, published_walk_parameter(quantity, _TABLE1_SPEEDS_MPS), lo, hi,
                          colour=PUBLISHED_COLOUR, label="Yi 2013 Table 1 % cycle (X in m/s), solid where fitted "
                          "(reads of [18] from 1.2 m/s), dotted below")
        rows = table[(table["quantity"] == quantity) & (table["source"] == "schwartz2008_mean_curve")]
        ax.plot(rows["speed_mps"], rows["measured"], marker="^", color=SOURCE_COLOURS["schwartz2008"],
                mfc="none", ls="none", ms=7,
                label="Schwartz 2008 mean-curve extremum — DERIVED (speed scaled to the reference adult)")
        adults = table[(table["quantity"] == quantity) & (table["source"] == "schreiber2019")]
        ax.plot(adults["speed_mps"], adults["measured"], marker="D", color=SOURCE_COLOURS["schreiber2019"],
                mfc="none", ls="none", ms=5, label="Schreiber 2019 adults, each subject x speed (measured speed)")
        ax.set_title(quantity.removesuffix("_pct").replace("_", " "), fontsize=9)
        ax.set_ylabel(TIMING_LABEL)
        ax.grid(alpha=0.3)
    for ax in axes[1]:
        ax.set_xlabel("walking speed (m/s)")
    legend_below(fig, axes[0, 0])
    fig.suptitle("Table 1, % cycle column: published timing against the measured curves", fontsize=10)
    return fig


def _headroom(ax, fraction: float) -> None:
    """Raise the top of the y axis so that the top ``fraction`` of the axes holds no data."""
    lo, hi = ax.get_ylim()
    ax.set_ylim(lo, hi + (hi - lo) * fraction / (1.0 - fraction))


def _hip_panel(ax, curves: pd.DataFrame | None, thigh: pd.DataFrame | None, extrema: pd.DataFrame,
               title: str) -> None:
    """Hip (``curves``, with ± 1 SD) or thigh (``thigh``) curves of the five groups, extrema starred."""
    for colour, group in zip(GROUP_COLOURS, schwartz2008.SPEED_GROUPS):
        if curves is not None:
            part = _group_rows(curves, group, "hip")
            x, y = part["cycle_pct"], part["mean_deg"]
            ax.fill_between(x, y - part["sd_deg"], y + part["sd_deg"], color=colour, alpha=0.10)
        else:
            part = _group_rows(thigh, group)
            x, y = part["cycle_pct"], part["thigh_to_vertical_deg"]
        ax.plot(x, y, color=colour, lw=1.6, label=group.replace("_", " "))
        row = _group_rows(extrema, group).iloc[0]
        for name in ("hip_flexion", "hip_extension"):
            ax.plot(row[f"{name}_pct"], row[f"{name}_deg"], marker="*", color=colour, ms=13, mec="k", mew=0.5)
    lines = ["stars: max flexion / max extension"]
    for group in schwartz2008.SPEED_GROUPS:
        row = _group_rows(extrema, group).iloc[0]
        lines.append(f"{group.replace('_', ' '):>9}: "
                     f"{row['hip_flexion_deg']:5.1f}° at {row['hip_flexion_pct']:4.1f} %"
                     f" / {row['hip_extension_deg']:5.1f}° at {row['hip_extension_pct']:4.1f} %")
    ax.text(0.99, 0.99, "\n".join(lines), transform=ax.transAxes, ha="right", va="top",
            fontsize=8, family="monospace", bbox=dict(facecolor="white", alpha=0.8, edgecolor="0.8"))
    ax.set_title(title, fontsize=9)
    ax.set_xlabel(TIMING_LABEL)
    ax.set_xlim(0, 100)
    ax.grid(alpha=0.3)


def figure4_hip_curves(curves: pd.DataFrame, thigh: pd.DataFrame, hip_extrema: pd.DataFrame,
                       thigh_extrema: pd.DataFrame) -> Figure:
    """Figure 4: hip curves over the cycle, five speed groups, extrema starred with their % cycle.

    Parameters
    ----------
    curves : pandas.DataFrame
        `schwartz2008.joint_curves(("hip", ...))`: ``speed_group``, ``joint``, ``cycle_pct``,
        ``mean_deg``, ``sd_deg``.
    thigh : pandas.DataFrame
        `schwartz2008.thigh_to_vertical_curves()` (DERIVED thigh angle, deg).
    hip_extrema, thigh_extrema : pandas.DataFrame
        `gaitdata.pipeline.report.tables.schwartz_extrema("hip")` and ``("thigh")``.

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(13, 5.2, 1, 2, sharey=True)
    _hip_panel(axes[0, 0], curves, None, hip_extrema,
               "hip flexion (thigh relative to pelvis), measured mean ± 1 SD")
    _hip_panel(axes[0, 1], None, thigh, thigh_extrema,
               "thigh to vertical = hip flexion − pelvic tilt (DERIVED; no SD)")
    _headroom(axes[0, 0], 0.24)  # (shared y) the tables of extrema sit above every curve, band and star
    axes[0, 0].set_ylabel("angle (deg, flexion positive)")
    axes[0, 0].legend(title="Schwartz 2008 speed group", fontsize=8)
    fig.suptitle("Figure 4 — hip angle over the gait cycle with maximum flexion and extension (stars); "
                 "typically developing children, Schwartz 2008", fontsize=10)
    return fig


def _knee_panel(ax, part: pd.DataFrame, extrema_row, colour: str) -> None:
    """One group's left knee (± 1 SD), the right knee half a cycle later, events 1-4 starred."""
    x, y, sd = part["cycle_pct"].to_numpy(), part["mean_deg"].to_numpy(), part["sd_deg"].to_numpy()
    ax.fill_between(x, y - sd, y + sd, color=colour, alpha=0.12)
    ax.plot(x, y, color=colour, lw=1.8, label="left knee (measured mean ± 1 SD)")
    right = _periodic_interp(x, y, x - 50.0)
    ax.plot(x, right, color=colour, lw=1.2, ls="--",
            label="right knee = left shifted by 50 % (ASSUMED symmetric)")
    for number, _, name in KNEE_EVENTS:
        pct, deg = extrema_row[f"{name}_pct"], extrema_row[f"{name}_deg"]
        for side, at in (("L", pct), ("R", (pct + 50.0) % 100.0)):
            ax.plot(at, deg, marker="*", ms=12, color=colour if side == "L" else "white", mec="k", mew=0.6)
            below = name.endswith("extension")  # a minimum: the label goes below it, clear of the curve
            ax.annotate(f"{side}{number} {at:.0f}%", (at, deg), textcoords="offset points",
                        xytext=(0, -9 if below else 7), ha="center", va="top" if below else "baseline", fontsize=8)


def figure5_knee_curves(curves: pd.DataFrame, knee_extrema: pd.DataFrame) -> Figure:
    """Figure 5: left and right knee over the cycle (right offset by 50 %), extrema starred.

    One panel per speed group. The workbook has one mean curve per group; the right knee is
    that curve shifted by half a cycle (ASSUMES left-right symmetry, as the paper's figure).

    Parameters
    ----------
    curves : pandas.DataFrame
        `schwartz2008.joint_curves(("knee", ...))`.
    knee_extrema : pandas.DataFrame
        `gaitdata.pipeline.report.tables.schwartz_extrema()` (its knee columns: deg and %).

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(11, 12, len(schwartz2008.SPEED_GROUPS), 1, sharex=True)
    for ax, colour, group in zip(axes[:, 0], GROUP_COLOURS, schwartz2008.SPEED_GROUPS):
        _knee_panel(ax, _group_rows(curves, group, "knee"), _group_rows(knee_extrema, group).iloc[0], colour)
        ax.set_ylabel(f"{group.replace('_', ' ')}\nknee flexion (deg)")
        ax.set_xlim(0, 100)
        ax.grid(alpha=0.3)
    legend_below(fig, axes[0, 0])
    axes[-1, 0].set_xlabel("timing of the left knee (% gait cycle; 0 = left foot contact); "
                           "events: 1 heel contact, 2 mid-stance, 3 heel-off, 4 mid-swing")
    fig.suptitle("Figure 5 — knee angle over the gait cycle, left and right (right 0 % at left 50 %), "
                 "events 1–4 starred; Schwartz 2008 speed groups", fontsize=10)
    return fig


def leg_points(thigh_deg: float, knee_deg: float, thigh_length: float, shank_length: float) -> np.ndarray:
    """Hip, knee and ankle positions (m; x forward, y up; hip at the origin) of a planar leg.

    Parameters
    ----------
    thigh_deg : float
        Thigh angle to the vertical, deg (positive: knee ahead of the hip).
    knee_deg : float
        Knee flexion, deg (positive: shank rotated backward relative to the thigh).
    thigh_length, shank_length : float
        Segment lengths, m.

    Returns
    -------
    numpy.ndarray
        Shape (3, 2): hip, knee, ankle.
    """
    theta = np.radians(thigh_deg)
    phi = theta - np.radians(knee_deg)
    knee = np.array([thigh_length * np.sin(theta), -thigh_length * np.cos(theta)])
    ankle = knee + np.array([shank_length * np.sin(phi), -shank_length * np.cos(phi)])
    return np.vstack([[0.0, 0.0], knee, ankle])


def figure3_leg_postures(curves: pd.DataFrame, thigh: pd.DataFrame, extrema: pd.DataFrame, *,
                         thigh_length_m: float, shank_length_m: float, group: str = "free") -> Figure:
    """Figure 3: leg postures at the four knee events, from one group's measured mean curves.

    Solid: the leg at the event; dashed: the other leg half a cycle later (ASSUMED symmetric).

    Parameters
    ----------
    curves : pandas.DataFrame
        `schwartz2008.joint_curves(("knee", ...))` (measured knee flexion, deg).
    thigh : pandas.DataFrame
        `schwartz2008.thigh_to_vertical_curves()` (DERIVED thigh angle to the vertical, deg).
    extrema : pandas.DataFrame
        `gaitdata.pipeline.report.tables.schwartz_extrema()`: the % cycle of each knee event.
    thigh_length_m, shank_length_m : float
        Segment lengths, m (DERIVED from body-height ratios,
        `gaitdata.pipeline.report.summaries.leg_segment_lengths_m`).
    group : str
        Schwartz 2008 speed group drawn (default ``"free"``).

    Returns
    -------
    matplotlib.figure.Figure
    """
    group_thigh, group_knee = _group_rows(thigh, group), _group_rows(curves, group, "knee")
    events = _group_rows(extrema, group).iloc[0]
    fig, axes = new_figure(13, 4.4, 1, len(KNEE_EVENTS), sharey=True)
    for ax, (number, label, name) in zip(axes[0], KNEE_EVENTS):
        pct = events[f"{name}_pct"]
        for offset, style in _LEG_STYLES:
            t = _periodic_interp(group_thigh["cycle_pct"], group_thigh["thigh_to_vertical_deg"], pct + offset)
            k = _periodic_interp(group_knee["cycle_pct"], group_knee["mean_deg"], pct + offset)
            points = leg_points(float(t), float(k), thigh_length_m, shank_length_m)
            ax.plot(points[:, 0], points[:, 1], marker="o", ms=4, **style)
            if offset == 0.0:
                ax.set_title(f"{number} = {label}\n{pct:.1f} % cycle: thigh {float(t):.1f}°, "
                             f"knee {float(k):.1f}°", fontsize=9)
        ax.set_aspect("equal")
        ax.set_xlim(-0.55, 0.55)
        ax.set_xlabel("forward (m)")
        ax.grid(alpha=0.3)
    axes[0, 0].set_ylabel("height below the hip (m)")
    fig.suptitle(f"Figure 3 — leg postures at the four knee events, drawn from the Schwartz 2008 "
                 f"{group}-speed mean curves\n(thigh to vertical DERIVED; segment lengths DERIVED from "
                 "height ratios at 169 cm); solid: this leg, dashed: the other leg half a cycle later "
                 "(ASSUMED symmetric)", fontsize=9)
    return fig
