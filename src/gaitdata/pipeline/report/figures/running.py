"""Figures 6-10 of Yi et al. 2013: adult running parameters against speed.

Speeds in m/s, step length in m, step frequency in steps/s, angles in deg (flexion positive;
the thigh angle is to the vertical), timing in % of the gait cycle (0 = foot strike).
What is drawn, and as what:

- **Published** Table 2 equations (units as needed, X in m/s): lines in the parameter's colour,
  solid inside the speeds the paper fitted (its reads of [18]; without recovered reads
  `gaitdata.pipeline.models.published.SPEED_DOMAINS_MPS` of the run model), dotted outside.
  Labels as printed (the audit finds Table 2's knee stance labels swapped and its thigh
  'Extension' sign unstated; Figure 9 draws both readings).
- **Measured**: Hamner & Delp 2013, the runners of `gaitdata.pipeline.models.running.measured_extrema`
  (their number, speeds and heights are counted from that table wherever a figure states them,
  `data_statement`); one filled marker per subject x speed in the parameter's colour, one marker
  shape per runner, named in the legend (extrema found on each mean curve by
  `gaitdata.pipeline.extrema`; step length and frequency derived from stride time).
- **Refit** (`gaitdata.pipeline.models.running`): dashed lines over the measured speed range
  with a 95 % confidence band, labelled with the degree chosen (0 constant, 1 linear, 2
  quadratic), fitted with each runner's own leg length and drawn at the adult reference leg.
- **Recovered reads** of [18] (`gaitdata.pipeline.audit.recovery`, optional): hollow grey
  diamonds, labelled DERIVED (inferred from the printed coefficients, not read from [18]).
"""

from __future__ import annotations

import math

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from ....parameters import scaling_of
from ....scaling import G_MPS2, from_dimensionless, polyval
from ...models import published, running
from .style import PARAMETER_COLOURS, RUNNING_REFIT_COLOUR, new_figure, plot_solid_inside

__all__ = ["FIGURE_NAMES", "SPEED_RANGE_MPS", "RUNNER_MARKERS", "DEGREE_NAMES", "RunningFigureData", "data_statement",
           "degree_name", "figure6", "figure7", "figure8", "figure9", "figure10", "all_running_figures"]

#: Fixed output names (``build/figures/<name>.png``), by figure number.
FIGURE_NAMES = {
    6: "figure6_running_step_length_frequency",
    7: "figure7_running_knee_angles",
    8: "figure8_running_knee_cycle_pct",
    9: "figure9_running_thigh_angles",
    10: "figure10_running_thigh_cycle_pct",
}

#: Speed axis of every running figure (m/s).
SPEED_RANGE_MPS = (0.5, 9.5)

#: Marker shapes of the runners, in the order of their subject ids.
RUNNER_MARKERS = ("o", "s", "^", "D", "v", "P", "X", "<", ">", "h")

#: What a polynomial of each degree is called in a legend.
DEGREE_NAMES = {0: "constant", 1: "linear", 2: "quadratic", 3: "cubic"}

#: Font size of the figures' notes and legends, points (the figure check's minimum).
_SMALL_PT = 8.0


def degree_name(degree: int) -> str:
    """``"constant"``, ``"linear"``, ``"quadratic"`` ... for a fit's degree."""
    return DEGREE_NAMES.get(int(degree), f"degree {int(degree)}")

_KNEE_LABELS = {
    "knee_stance_flexion_deg": "stance flexion", "knee_stance_extension_deg": "stance extension",
    "knee_swing_flexion_deg": "swing flexion", "knee_swing_extension_deg": "swing extension",
    "knee_stance_flexion_pct": "stance 'Flexion' (as printed)",
    "knee_stance_extension_pct": "stance 'Extension' (as printed)",
    "knee_swing_flexion_pct": "swing flexion", "knee_swing_extension_pct": "swing extension",
}

_MEASURED_LABELS = {
    "knee_stance_flexion_pct": "stance flexion (loading peak)",
    "knee_stance_extension_pct": "stance extension (minimum before swing)",
}


class RunningFigureData:
    """Everything Figures 6-10 draw, computed once.

    Parameters
    ----------
    recovered : pandas.DataFrame, optional
        `gaitdata.pipeline.audit.recovery.recover_all()`; without it no recovered reads are
        drawn and the published curves are solid over the run model's printed domain.

    Attributes
    ----------
    measured : pandas.DataFrame
        `running.measured_extrema()` (Hamner 2013, per subject x speed).
    fits : dict
        `running.fit_running(measured)`, in dimensionless speed.
    leg : float
        Reference leg length, m.
    domain_hat : tuple of float
        Dimensionless speed range of the measured data.
    published : dict
        Table 2's parameters as in the ``yi2013`` model set.
    recovered : pandas.DataFrame or None
    """

    def __init__(self, recovered: pd.DataFrame | None = None):
        self.measured = running.measured_extrema()
        self.fits = running.fit_running(self.measured)
        self.leg = running.reference_leg_length_m()
        self.domain_hat = running.running_speed_domain(self.measured)
        self.published = published.model_set()["populations"]["adult"]["run"]["parameters"]
        self.recovered = recovered

    @property
    def runners(self) -> list[str]:
        """The runners' subject ids, in order."""
        return sorted(self.measured["subject"].unique())

    def marker(self, subject: str) -> str:
        """The runner's marker shape (`RUNNER_MARKERS`)."""
        return RUNNER_MARKERS[self.runners.index(subject) % len(RUNNER_MARKERS)]


def data_statement(measured: pd.DataFrame) -> str:
    """What the markers are, counted from the table they are drawn from (runners, points, speeds, heights)."""
    runners = measured.drop_duplicates("subject")
    speeds = ", ".join(f"{v:g}" for v in sorted(measured["speed_mps"].unique()))
    return (f"Markers: Hamner 2013, {len(runners)} runners x their speeds ({speeds} m/s), {len(measured)} subject x "
            f"speed means (a thin base); each runner at his measured height ({runners['height_m'].min():.2f}-"
            f"{runners['height_m'].max():.2f} m), one marker shape per runner.")


def _wrapped(text: str, width_in: float) -> str:
    """``text`` wrapped to the width of a figure of ``width_in`` inches at `_SMALL_PT` (each paragraph apart)."""
    import textwrap

    return "\n".join(textwrap.fill(part, int(width_in * 15)) for part in text.split("\n"))


def _foot(data: RunningFigureData) -> str:
    return ("Solid: Yi 2013 Table 2 (where it was fitted; dotted beyond). " + data_statement(data.measured)
            + f"\nDashed: this package's refit (its degree in the legend) with 95 % confidence band, fitted with "
            f"each runner's own leg length, drawn at the reference leg length L = {data.leg:.3f} m.")


def _recovered_reads(data: RunningFigureData, name: str) -> pd.DataFrame | None:
    """Return the recovered reads of [18] of one Table 2 parameter (None without recovery or reads)."""
    rec = data.recovered
    if rec is None:
        return None
    column = "cycle_pct" if name.endswith("_pct") else "equation"
    keep = (rec["table"] == 2) & (rec["parameter"] == name) & (rec["column"] == column)
    reads = rec[keep & rec["speed_mps"].notna()]
    return None if reads.empty else reads


def _published_domain(data: RunningFigureData, name: str) -> tuple[float, float]:
    """Speeds (m/s) the paper fitted a Table 2 parameter to: its recovered reads, else the run domain."""
    reads = _recovered_reads(data, name)
    if reads is not None:
        return float(reads["speed_mps"].min()), float(reads["speed_mps"].max())
    return published.SPEED_DOMAINS_MPS["run"]


def _draw_published(ax, data: RunningFigureData, name: str, *, sign: float, colour: str, label: str) -> None:
    """Table 2's curve, solid where fitted and dotted beyond, and its recovered reads."""
    x = np.linspace(*SPEED_RANGE_MPS, 400)
    lo, hi = _published_domain(data, name)
    y = sign * polyval(data.published[name]["coefficients"], x)
    plot_solid_inside(ax, x, y, lo, hi, colour=colour, label=label, alpha=0.8)
    reads = _recovered_reads(data, name)
    if reads is None:
        return
    first = reads[reads["set_id"] == reads["set_id"].iloc[0]]
    labelled = getattr(ax, "_gaitdata_recovered_labelled", False)  # one legend entry per panel
    ax.plot(first["speed_mps"], sign * first["value_read"].astype(float), ls="none", marker="D",
            mfc="none", mec="#666666", ms=6,
            label="_nolegend_" if labelled else "reads of [18] recovered from the print (DERIVED, not data)")
    ax._gaitdata_recovered_labelled = True


def _draw_measured(ax, data: RunningFigureData, name: str, *, colour: str, label: str) -> None:
    """One marker per Hamner 2013 subject x speed, the runner's shape, the parameter's colour (legend: one entry)."""
    for i, (subject, d) in enumerate(data.measured.groupby("subject")):
        ax.plot(d["speed_mps"], d[name], ls="none", marker=data.marker(subject), color=colour, ms=6, mec="black",
                mew=0.4, label=label + " (Hamner 2013, measured; shape = runner)" if i == 0 else "_nolegend_")


def _runner_legend_handles(data: RunningFigureData) -> tuple[list, list]:
    """One grey marker per runner, named with his id and height (the shapes of every panel)."""
    from matplotlib.lines import Line2D

    heights = data.measured.drop_duplicates("subject").set_index("subject")["height_m"]
    handles = [Line2D([], [], ls="none", marker=data.marker(s), color="#999999", mec="black", mew=0.4, ms=6)
               for s in data.runners]
    return handles, [f"runner {s} ({heights[s]:.2f} m)" for s in data.runners]


def _draw_refit(ax, data: RunningFigureData, name: str, *, colour: str, label: str) -> None:
    """Draw the refit over the measured speeds with its 95 % confidence band, at the reference leg."""
    fit = data.fits[name].fit
    xh = np.linspace(*data.domain_hat, 100)
    speeds = xh * math.sqrt(G_MPS2 * data.leg)
    kind = scaling_of(name)
    lo_b, hi_b = fit.confidence_band(xh)
    ax.fill_between(speeds, from_dimensionless(lo_b, kind, data.leg),
                    from_dimensionless(hi_b, kind, data.leg), color=colour, alpha=0.15, lw=0)
    ax.plot(speeds, from_dimensionless(fit(xh), kind, data.leg), color=RUNNING_REFIT_COLOUR, ls="--", lw=1.3,
            label=f"refit ({degree_name(fit.degree)}, n={fit.n}): {label}")


def _draw_parameter(ax, data: RunningFigureData, name: str, *, label: str, colour: str,
                    measured_label: str | None = None) -> None:
    """Draw the published curve (the parameter's colour) with its recovered reads, measured points, refit."""
    _draw_published(ax, data, name, sign=1.0, colour=colour, label=f"Yi 2013 Table 2: {label}")
    _draw_measured(ax, data, name, colour=colour, label=measured_label or label)
    _draw_refit(ax, data, name, colour=colour, label=measured_label or label)


def _autoscale_y(ax, pad: float = 0.08) -> None:
    """Set the y limits from everything drawn except the dotted extrapolations."""
    values = []
    for line in ax.get_lines():
        if line.get_linestyle() == ":":
            continue
        y = np.asarray(line.get_ydata(), dtype=float)
        values.append(y[np.isfinite(y)])
    values = np.concatenate(values) if values else np.array([0.0, 1.0])
    lo, hi = float(values.min()), float(values.max())
    span = max(hi - lo, 1e-6)
    ax.set_ylim(lo - pad * span, hi + pad * span)


def _finish(ax, ylabel: str, title: str, data: RunningFigureData | None = None) -> None:
    """Limits, labels and title of a panel (its legend entries go to the figure's legend, `_legend`)."""
    _autoscale_y(ax)
    ax.set_xlim(*SPEED_RANGE_MPS)
    ax.set_xlabel("running speed (m/s)")
    ax.set_ylabel(ylabel)
    ax.set_title(title, fontsize=10)
    ax.grid(alpha=0.3)


def _legend(fig: Figure, axes, data: RunningFigureData, *, ncol: int = 2) -> None:
    """One legend under the figure: every distinct entry of ``axes``, then one grey marker per runner."""
    handles, labels = [], []
    for ax in np.ravel(axes):
        for handle, label in zip(*ax.get_legend_handles_labels()):
            if label not in labels:
                handles.append(handle)
                labels.append(label)
    runner_handles, runner_labels = _runner_legend_handles(data)
    fig.legend(handles + runner_handles, labels + runner_labels, loc="outside lower center", ncol=ncol,
               fontsize=_SMALL_PT, frameon=False)


def _stride_time_panel(ax, data: RunningFigureData, colour: str) -> None:
    """Stride time (s) = 2 / step frequency: published (DERIVED from Table 2), measured, refit (DERIVED)."""
    name = "step_frequency_steps_per_s"
    x = np.linspace(*SPEED_RANGE_MPS, 400)
    lo, hi = _published_domain(data, name)
    with np.errstate(divide="ignore", invalid="ignore"):
        published_s = 2.0 / polyval(data.published[name]["coefficients"], x)
    plot_solid_inside(ax, x, published_s, lo, hi, colour=colour, alpha=0.8,
                      label="Yi 2013 Table 2: 2 / step frequency (DERIVED from the published equation)")
    for i, (subject, d) in enumerate(data.measured.groupby("subject")):
        ax.plot(d["speed_mps"], 2.0 / d[name], ls="none", marker=data.marker(subject), color=colour,
                ms=6, mec="black", mew=0.4,
                label="stride time (Hamner 2013, measured; shape = runner)" if i == 0 else "_nolegend_")
    fit = data.fits[name].fit
    xh = np.linspace(*data.domain_hat, 100)
    speeds = xh * math.sqrt(G_MPS2 * data.leg)
    lo_b, hi_b = (from_dimensionless(b, "frequency", data.leg) for b in fit.confidence_band(xh))
    ax.fill_between(speeds, 2.0 / hi_b, 2.0 / lo_b, color=colour, alpha=0.15, lw=0)
    ax.plot(speeds, 2.0 / from_dimensionless(fit(xh), "frequency", data.leg), color=RUNNING_REFIT_COLOUR, ls="--",
            lw=1.3, label=f"refit: 2 / step frequency (DERIVED; {degree_name(fit.degree)}, n={fit.n})")


def _non_support_panel(ax, data: RunningFigureData) -> None:
    """Time off the ground (s) from measured stride time and stance (Hamner 2013; DERIVED, no published curve)."""
    for i, (subject, d) in enumerate(data.measured.groupby("subject")):
        stride_s = 2.0 / d["step_frequency_steps_per_s"]
        stance = d["stance_pct"] / 100.0
        marker = data.marker(subject)
        for fraction, colour, text in (
            (1.0, PARAMETER_COLOURS["hip_flexion"], "one foot off the ground = stride time x (1 - stance %)"),
            (0.5, PARAMETER_COLOURS["hip_extension"],
             "both feet off the ground (flight) = stride time x (1/2 - stance %)"),
        ):
            ax.plot(d["speed_mps"], stride_s * (fraction - stance), ls="none", marker=marker, color=colour, ms=6,
                    mec="black", mew=0.4, label=f"{text} (DERIVED from Hamner 2013)" if i == 0 else "_nolegend_")


def figure6(data: RunningFigureData) -> Figure:
    """Figure 6: step length (m), step frequency (steps/s), stride time (s), non-support time (s) vs speed (m/s).

    The paper's Figure 6 has all four; Table 2 gives equations only for the first two, so the
    published stride time is 2 / Table 2's step frequency (DERIVED) and non-support time has no
    published curve (the paper's came from [18], not reachable): only the measured values
    (DERIVED from Hamner 2013 stride time and stance %) are drawn.

    Parameters
    ----------
    data : RunningFigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(11, 10.5, 2, 2)
    _draw_parameter(axes[0, 0], data, "step_length_m", label="step length",
                    measured_label="step length (DERIVED: speed / step frequency)",
                    colour=PARAMETER_COLOURS["step_length"])
    _finish(axes[0, 0], "step length (m)", "Figure 6a: step length", data)
    _draw_parameter(axes[0, 1], data, "step_frequency_steps_per_s", label="step frequency",
                    measured_label="step frequency (DERIVED: 2 / stride time)",
                    colour=PARAMETER_COLOURS["step_frequency"])
    _finish(axes[0, 1], "step frequency (steps/s)", "Figure 6b: step frequency", data)
    _stride_time_panel(axes[1, 0], data, PARAMETER_COLOURS["step_frequency"])
    _finish(axes[1, 0], "stride time (s)", "Figure 6c: stride time (2 steps)", data)
    _non_support_panel(axes[1, 1], data)
    _finish(axes[1, 1], "time off the ground (s)", "Figure 6d: non-support time (no published equation)", data)
    fig.suptitle(_wrapped("Adult running: step length, step frequency, stride time and non-support time vs speed.\n"
                          + _foot(data), 11), fontsize=_SMALL_PT)
    _legend(fig, axes, data, ncol=1 if fig.get_figwidth() < 9 else 2)
    return fig


def _two_panels(data: RunningFigureData, names, ylabel: str, title: str) -> Figure:
    """Draw the first half of ``names`` in the left panel, the second half in the right."""
    fig, axes = new_figure(11, 6.2, 1, 2)
    for ax, chunk in zip(axes[0], (names[: len(names) // 2], names[len(names) // 2:])):
        for name in chunk:
            _draw_parameter(ax, data, name, label=_KNEE_LABELS[name],
                            colour=PARAMETER_COLOURS[name.rsplit("_", 1)[0]],
                            measured_label=_MEASURED_LABELS.get(name))
        _finish(ax, ylabel, title + ": " + " / ".join(_KNEE_LABELS[n] for n in chunk), data)
    fig.suptitle(_wrapped(_foot(data), 11), fontsize=_SMALL_PT)
    _legend(fig, axes, data, ncol=1 if fig.get_figwidth() < 9 else 2)
    return fig


def figure7(data: RunningFigureData) -> Figure:
    """Figure 7: the four knee extrema angles (deg) against running speed (m/s).

    Parameters
    ----------
    data : RunningFigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    return _two_panels(data, ("knee_stance_flexion_deg", "knee_stance_extension_deg",
                              "knee_swing_flexion_deg", "knee_swing_extension_deg"),
                       "knee flexion (deg)", "Figure 7: knee")


def figure8(data: RunningFigureData) -> Figure:
    """Figure 8: % cycle of the four knee extrema (measured events named by what they are).

    Parameters
    ----------
    data : RunningFigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig = _two_panels(data, ("knee_stance_flexion_pct", "knee_stance_extension_pct",
                             "knee_swing_flexion_pct", "knee_swing_extension_pct"),
                      "timing (% gait cycle; 0 = foot strike)", "Figure 8: knee timing")
    fig.suptitle(_wrapped(_foot(data) + "\nMeasured markers are the event the name says (stance flexion = loading "
                          "peak); the audit finds Table 2's stance labels swapped.", 11), fontsize=_SMALL_PT)
    return fig


def figure9(data: RunningFigureData) -> Figure:
    """Figure 9: thigh extrema (deg, thigh to vertical), with both readings of Table 2's 'Extension'.

    Parameters
    ----------
    data : RunningFigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(11, 6.2, 1, 2)
    _draw_parameter(axes[0, 0], data, "hip_flexion_deg", label="thigh flexion",
                    colour=PARAMETER_COLOURS["hip_flexion"])
    _finish(axes[0, 0], "thigh to vertical (deg, flexion +)", "Figure 9a: thigh flexion", data)
    ax = axes[0, 1]
    colour = PARAMETER_COLOURS["hip_extension"]
    label = "thigh extension (signed)"
    _draw_published(ax, data, "hip_extension_deg", sign=1.0, colour=colour,
                    label="Yi 2013 Table 2 'Extension' read as a signed angle (as printed)")
    _draw_measured(ax, data, "hip_extension_deg", colour=colour, label=label)
    _draw_refit(ax, data, "hip_extension_deg", colour=colour, label=label)
    _draw_published(ax, data, "hip_extension_deg", sign=-1.0, colour="#e377c2",
                    label="Yi 2013 Table 2 'Extension' read as a magnitude (drawn as -printed)")
    _finish(ax, "thigh to vertical (deg, flexion +)",
            "Figure 9b: thigh extension (negative = behind vertical)", data)
    fig.suptitle(_wrapped(_foot(data), 11), fontsize=_SMALL_PT)
    _legend(fig, axes, data, ncol=1 if fig.get_figwidth() < 9 else 2)
    return fig


def figure10(data: RunningFigureData) -> Figure:
    """Figure 10: % cycle of the thigh extrema (hip flexion unwrapped after hip extension).

    Parameters
    ----------
    data : RunningFigureData

    Returns
    -------
    matplotlib.figure.Figure
    """
    fig, axes = new_figure(7.5, 6.0, 1, 1)
    ax = axes[0, 0]
    for name, label in (("hip_flexion_pct", "thigh flexion"), ("hip_extension_pct", "thigh extension")):
        _draw_parameter(ax, data, name, label=label, colour=PARAMETER_COLOURS[name.rsplit("_", 1)[0]])
    _finish(ax, "timing (% gait cycle; 0 = foot strike)", "Figure 10: thigh timing", data)
    fig.suptitle(_wrapped(_foot(data), 7.5), fontsize=_SMALL_PT)
    _legend(fig, axes, data, ncol=1 if fig.get_figwidth() < 9 else 2)
    return fig


def all_running_figures(recovered: pd.DataFrame | None = None) -> dict[int, Figure]:
    """Figures 6-10, keyed by figure number (file names in `FIGURE_NAMES`).

    Parameters
    ----------
    recovered : pandas.DataFrame, optional
        See `RunningFigureData`.

    Returns
    -------
    dict of int to matplotlib.figure.Figure
    """
    data = RunningFigureData(recovered)
    return {6: figure6(data), 7: figure7(data), 8: figure8(data), 9: figure9(data), 10: figure10(data)}
