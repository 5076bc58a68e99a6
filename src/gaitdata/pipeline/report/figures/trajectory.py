"""Figures of the trajectory notebook (``notebooks/trajectories.ipynb``).

Each function returns a pyplot-free `matplotlib.figure.Figure` (see `gaitdata.figures`); the
notebook saves them with `gaitdata.figures.save` as ``build/figures/trajectory_*.png``.
Angles in degrees, flexion positive; hip = thigh angle to the vertical; shoulder = upper arm to the
vertical, the planner's (the measured arm swing by default, `gaitdata.trajectory.arm`). The plans' notes
(`GaitModel.gait_notes` of the gaits the plotted plans reach: child running scaled from adult
running, published errata) ride along in ``attrs["notes"]`` and are printed under each figure.
"""

from __future__ import annotations

import numpy as np
import pandas as pd
from matplotlib.figure import Figure

from .... import trajectory
from ....parameters import JOINT_EXTREMA
from .style import new_figure

JOINT_LABELS = {"hip": "hip, thigh to vertical (deg)", "knee": "knee flexion (deg)",
                "shoulder": "shoulder, upper arm to vertical (deg)"}

#: Font size of legends and notes, points (the figure check's minimum).
_SMALL_PT = 8.0


def transition_band_mps(model, **options) -> tuple[float, float] | None:
    """The planner's walk -> run blend band (m/s) for these options (``population``, ``height_cm``, ...), or None.

    Read from a plan's own record (``Trajectory.plan["transition_band_mps"]``): the figure shades
    what the planner blends.
    """
    speed = model.speed_domain_mps(population=options.get("population", "adult"), gait="walk")[0]
    plan = trajectory.plan_trajectory(model, speed, 50.0, duration_s=0.1, **options).plan
    band = plan.get("transition_band_mps")
    return tuple(band) if band else None


def _speed_colours(n: int):
    from matplotlib import colormaps

    cmap = colormaps["viridis"]
    return [cmap(x) for x in np.linspace(0.0, 0.9, max(n, 1))]


#: Characters per footer line per inch of figure width at `_SMALL_PT`: a long note (the walk into a
#: run's rule) is wrapped to stay on the canvas.
NOTE_CHARS_PER_INCH = 15


def _notes_footer(fig: Figure, notes) -> None:
    """Print the plans' notes under a figure (each wrapped to the figure's width)."""
    import textwrap

    if notes:
        width = int(fig.get_figwidth() * NOTE_CHARS_PER_INCH)
        fig.supxlabel("\n".join(textwrap.fill(f"note: {note}", width, subsequent_indent="  ") for note in notes),
                      fontsize=_SMALL_PT)


def _plan_notes(frame: pd.DataFrame) -> list:
    return list(frame.attrs.get("notes", frame.attrs.get("plan", {}).get("notes", [])))


def cycle_table(model, speeds_mps, *, points: int = 201, **options) -> pd.DataFrame:
    """One planned cycle (right leg) at each speed, long form, with the control points.

    Returns
    -------
    pandas.DataFrame
        ``speed_mps``, ``gait``, ``cycle_pct``, ``hip_deg``, ``knee_deg``, ``shoulder_deg``.
        ``attrs["control_points"]``: a table of ``speed_mps``, ``joint``, ``extremum``, ``pct``
        (0-100), ``deg`` from `GaitModel.params`. ``attrs["notes"]``: the plans' notes, each once.
    """
    frames, points_rows, notes = [], [], {}
    params_options = {k: v for k, v in options.items() if k in ("population", "gait", "height_cm", "leg_length_m")}
    if "model_set" in options:
        params_options["model"] = options["model_set"]
    for speed in speeds_mps:
        planned = trajectory.plan_cycle(model, float(speed), points=points, **options)
        notes.update(dict.fromkeys(planned.notes))
        params = model.params(float(speed), **params_options)
        cycle = planned.to_frame()
        cycle.insert(0, "speed_mps", float(speed))
        cycle.insert(1, "gait", params.gait)
        frames.append(cycle)
        for joint, names in JOINT_EXTREMA.items():
            pct, deg = trajectory.control_points(params, joint)
            for name, p, d in zip(names, pct, deg):
                points_rows.append({"speed_mps": float(speed), "joint": joint, "extremum": name,
                                    "pct": float(p % 100.0), "deg": float(d)})
    table = pd.concat(frames, ignore_index=True)
    table.attrs = {"control_points": pd.DataFrame(points_rows), "notes": list(notes)}
    return table


def figure_cycles(table: pd.DataFrame, *, title: str) -> Figure:
    """Hip, knee and shoulder over one cycle at several speeds, the hip's and knee's control points marked."""
    fig, axes = new_figure(13.0, 4.6, 1, 3)
    speeds = list(dict.fromkeys(table["speed_mps"]))
    colours = _speed_colours(len(speeds))
    controls = table.attrs.get("control_points")
    for ax, joint in zip(axes[0], ("hip", "knee", "shoulder")):
        for speed, colour in zip(speeds, colours):
            d = table[table["speed_mps"] == speed]
            ax.plot(d["cycle_pct"], d[f"{joint}_deg"], color=colour,
                    label=f"{speed:.2f} m/s ({speed * 3.6:.1f} km/h) {d['gait'].iloc[0]}")
            if controls is not None:
                c = controls[(controls["speed_mps"] == speed) & (controls["joint"] == joint)]
                ax.plot(c["pct"], c["deg"], "o", color=colour, ms=4)
        ax.set_xlabel("gait cycle (%, 0 = heel contact)")
        ax.set_ylabel(JOINT_LABELS[joint])
        ax.set_xlim(0, 100)
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", ncol=1, fontsize=_SMALL_PT, frameon=False)
    fig.suptitle(title + " — dots: control points from GaitModel.params", fontsize=10)
    _notes_footer(fig, _plan_notes(table))
    return fig


def figure_startup(frame, *, title: str) -> Figure:
    """A speed profile and the planned joint angles against time (a `Trajectory` or its DataFrame).

    One panel each for the speed, the distance covered, the hips, the knees and the shoulders (the
    planner's shoulder: the measured arm swing by default, `gaitdata.trajectory.arm`); legends
    beside the panels, where they cover no curve.
    """
    fig, axes = new_figure(11.0, 10.0, 5, 1, sharex=True)
    t = np.asarray(frame["time_s"])
    speed = np.asarray(frame["speed_mps"])
    distance = np.concatenate([[0.0], np.cumsum(0.5 * (speed[1:] + speed[:-1]) * np.diff(t))])
    axes[0][0].plot(t, speed * 3.6, color="k", label="speed")
    axes[0][0].set_ylabel("speed (km/h)")
    axes[1][0].plot(t, distance, color="tab:blue", label="distance covered")
    axes[1][0].set_ylabel("distance (m)")
    panels = [axes[0][0], axes[1][0]]
    for ax, joint in ((axes[2][0], "hip"), (axes[3][0], "knee"), (axes[4][0], "shoulder")):
        ax.plot(t, frame[f"{joint}_right_deg"], color="tab:red", label=f"{joint} right")
        ax.plot(t, frame[f"{joint}_left_deg"], color="tab:blue", label=f"{joint} left")
        ax.set_ylabel(JOINT_LABELS[joint].replace(" (deg)", "\n(deg)"))
        panels.append(ax)
    for ax in panels:
        ax.legend(fontsize=8, loc="upper left", bbox_to_anchor=(1.01, 1.0), borderaxespad=0.0)
        ax.grid(alpha=0.3)
    axes[4][0].set_xlabel("time (s)")
    fig.suptitle(title, fontsize=10)
    _notes_footer(fig, _plan_notes(frame))
    return fig


def figure_motor_requirements(table: pd.DataFrame, *, title: str, bands: dict | None = None) -> Figure:
    """Peak angular velocity and acceleration per joint against speed (one line per population).

    ``bands``: population -> the walk -> run blend band (m/s, `transition_band_mps`), shaded.
    """
    fig, axes = new_figure(10.0, 4.6, 1, 2)
    styles = {"hip": dict(color="tab:red", lw=2.5), "knee": dict(color="tab:blue", lw=1.5),
              "shoulder": dict(color="tab:green", lw=1.0)}
    populations = list(dict.fromkeys(table.get("population", pd.Series(["adult"] * len(table)))))
    dashes = {p: ls for p, ls in zip(populations, ("-", "--", ":"))}
    for ax, column, axis_label in ((axes[0][0], "peak_velocity_dps", "peak angular velocity (deg/s)"),
                                   (axes[0][1], "peak_accel_dps2", "peak angular acceleration (deg/s²)")):
        for (population, joint), d in table.groupby(["population", "joint"], sort=False):
            series = f"{population} {joint}"
            ax.plot(d["speed_mps"], d[column], ls=dashes[population], label=series, **styles[joint])
        for (population, band), shade in zip((bands or {}).items(), ("#bbbbbb", "#e0e0e0")):
            if band:
                ax.axvspan(*band, color=shade, alpha=0.6, lw=0, label=f"{population}: walk -> run blend")
        ax.set_xlabel("speed (m/s)")
        ax.set_ylabel(axis_label)
        ax.grid(alpha=0.3)
    handles, labels = axes[0][0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="outside right upper", ncol=1, fontsize=_SMALL_PT, frameon=False)
    fig.suptitle(title, fontsize=10)
    _notes_footer(fig, _plan_notes(table))
    return fig
