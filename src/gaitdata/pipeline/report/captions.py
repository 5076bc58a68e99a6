"""What every figure of the report shows, in the paper's order, and where it comes from.

`FIGURES` is the one list of the report's figures: `index.html` shows them in this order (the
paper's, not the file names'), each with its caption, and the figure test checks that the
notebooks write exactly these. A caption says what is measured data, what is published (Yi et
al. 2013 as printed, units corrected) and what is derived (computed here: scaled, recovered,
differenced, fitted), which tables hold its numbers (``tables``), and how the index labels it
(``label``: "Paper Fig. N" for the paper's figures, "Check: ..." for this package's own).

Counts and assumptions are never typed into a caption: a caption's text holds fields such as
``{running_runners}`` that `render` fills from `facts` -- the counts, speeds, heights and leg
lengths of the data the figure draws, computed from the same loaders the figures use -- so a
change of the data changes the caption (the report test compares them).
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

__all__ = ["Caption", "FIGURES", "figure_order", "facts", "render", "alt_text", "running_data_text"]


@dataclass(frozen=True)
class Caption:
    """One figure: title, the paper's counterpart, what its data, published and derived parts are, its tables.

    ``data``, ``derived`` and ``shows`` may hold ``{field}`` names of `facts` (`render` fills them);
    ``command`` is a ``gaitdata`` command line that writes data like the figure's (the report test runs it).
    """

    title: str
    paper: str
    notebook: str
    shows: str
    data: str
    published: str
    derived: str
    label: str = ""
    tables: tuple = ()
    #: For a figure drawn from the library's output (no table): the command that writes such data.
    command: str = ""


_NUMBER_WORDS = {2: "two", 3: "three", 4: "four", 5: "five", 6: "six", 7: "seven", 8: "eight", 9: "nine"}


def _speeds(values) -> str:
    speeds = [f"{v:g}" for v in sorted(set(float(v) for v in values))]
    return ", ".join(speeds[:-1]) + f" and {speeds[-1]}" if len(speeds) > 1 else speeds[0]


@functools.lru_cache(maxsize=1)
def facts() -> dict:
    """The counts and assumptions the captions state, from the data the figures draw (computed once).

    Returns
    -------
    dict of str to str
        ``running_runners`` ("5 runners"), ``running_points`` ("20 subject x speed means"),
        ``running_speeds`` ("2, 3, 4 and 5"), ``running_heights`` ("1.70-1.82 m"),
        ``running_leg_rule`` (how each runner's leg length was had), ``reference_leg`` (the
        leg length the refit is drawn at, m), ``reference_height`` (cm), ``oberg_groups``,
        ``hollman_groups``, ``children_groups``, ``walking_groups`` (counts of group means),
        ``schreiber_subjects``, ``schreiber_points``.
    """
    from ..measured import subject_extrema
    from ..models import published, running
    from ..models import walking as refit
    from ..models.reference import adult_leg_length_m

    runners = running.measured_extrema()
    groups = refit.adult_walking_step_groups()
    walkers = subject_extrema("schreiber2019")
    counts = groups.groupby("source").size()
    heights = runners.drop_duplicates("subject")["height_m"]
    return {
        "running_runners": f"{runners['subject'].nunique()} runners",
        "running_points": f"{len(runners)} subject x speed means",
        "running_speeds": _speeds(runners["speed_mps"]),
        "running_heights": f"{heights.min():.2f}-{heights.max():.2f} m",
        "running_leg_rule": running.LEG_LENGTH_ASSUMPTION,
        "reference_leg": f"{running.reference_leg_length_m():.3f}",
        "reference_height": f"{published.REFERENCE_HEIGHT_M * 100:g}",
        "adult_leg": f"{adult_leg_length_m():.3f}",
        "oberg_groups": f"{int(counts.get('oberg1993', 0))}",
        "hollman_groups": f"{int(counts.get('hollman2011', 0))}",
        "children_groups": f"{int(counts.get('schwartz2008', 0))}",
        "walking_groups": f"{len(groups)}",
        "schreiber_subjects": f"{walkers['subject'].nunique()}",
        "schreiber_points": f"{len(walkers)}",
        "schreiber_speeds": _NUMBER_WORDS.get(walkers['condition'].nunique(), str(walkers['condition'].nunique())),
    }


def running_data_text() -> str:
    """The running data, in one sentence with its counts (Figures 6-10, their notebook and the dictionary)."""
    return _HAMNER.format(**facts())


def render(caption: Caption) -> Caption:
    """The caption with its ``{field}`` names filled from `facts` (the figure's own data)."""
    values = facts()
    return replace(caption, **{name: getattr(caption, name).format(**values)
                               for name in ("title", "shows", "data", "published", "derived")})


def alt_text(name: str) -> str:
    """A figure's alternative text: its title and what it shows (from its caption), or what the file is."""
    caption = FIGURES.get(name)
    if caption is None:
        return f"figure {name.replace('_', ' ')}"
    filled = render(caption)
    return f"{filled.title}: {filled.shows}"


_STEPS = "figures1_2_table1_steps.ipynb"
_JOINTS = "table1_joint_rows.ipynb"
_CURVES = "figures3_4_5_extrema_on_curves.ipynb"
_RUNNING = "table2_figures6_10_adult_running.ipynb"
_CHILDREN = "figures11_12_children.ipynb"
_TRAJECTORIES = "trajectories.ipynb"

_HAMNER = ("Hamner & Delp 2013 (the study's own inverse kinematics): {running_runners} at {running_speeds} m/s, "
           "{running_points} (a thin base), one marker per runner; {running_leg_rule}.")
_RUNNING_PUBLISHED = ("Table 2's equation (X in m/s), solid over the speeds the paper fitted it to (its reads of "
                      "[18]) and dotted beyond.")
_RUNNING_DERIVED = ("Extrema found on each subject x speed mean curve; the reads of [18] recovered from the printed "
                    "coefficients (hollow grey diamonds, not data); the refit (dashed, 95 % confidence band; its "
                    "degree, 0 constant, 1 linear or 2 quadratic, in the legend) fitted in dimensionless speed with "
                    "each runner's own leg length and drawn at the {reference_height} cm reference adult (L = "
                    "{reference_leg} m).")
_RUNNING_TABLES = ("table2_adult_running_measured", "table2_adult_running_refit", "table2_adult_running_published")

#: Every figure of the report, in the paper's order; the file is ``figures/<key>.png``.
FIGURES: dict[str, Caption] = {
    "figure1_steps_vs_speed": Caption(
        "Step length and cadence against walking speed", "Figure 1", _STEPS,
        "Every adult group mean the package has against Table 1's step equations.",
        "Öberg 1993 ({oberg_groups} groups, normal speed), Hollman 2011 ({hollman_groups} groups aged 70+, usual "
        "speed), Bohannon 1997 speeds (tick marks: no step data). The paper's Waters 1988 groups and Öberg's slow "
        "and fast groups are missing.",
        "Table 1 step length and step frequency, X in m/s (printed cm/s), over its printed 0.6-2.4 m/s.",
        "Hollman step = stride / 2; Schwartz 2008 children ({children_groups} speed groups) scaled to the "
        "{reference_height} cm adult (hollow triangles).",
        "Paper Fig. 1", ("table1_steps_published_residuals",)),
    "figure2_step_functions": Caption(
        "Step functions of speed: published and refitted", "Figure 2", _STEPS,
        "Step length and step frequency of speed: published, the coefficient JSON's refit with its 95 % prediction "
        "band, and a quadratic over the {walking_groups} group means with its confidence band.",
        "The {walking_groups} group means of Figure 1; Schreiber 2019, {schreiber_subjects} adults at "
        "{schreiber_speeds} speeds ({schreiber_points} subject x speed means, hollow diamonds).",
        "Table 1 step equations (X in m/s), over 0.6-2.4 m/s.",
        "The JSON refit (what gaitdata params gives: drawn at the {reference_height} cm adult over its domain, "
        "dotted lines); the quadratic over the {walking_groups} group means (a comparison fit, not the refit); the "
        "Schreiber subjects and the Schwartz children scaled to the {reference_height} cm adult.",
        "Paper Fig. 2", ("table1_steps_published_vs_refit", "table1_steps_published_vs_group_quadratic",
                         "table1_steps_overlap_agreement")),
    "slope_check": Caption(
        "The paper's quality check: step length x step frequency against speed", "Section 3.1 (slope 1.06)",
        "slope_check.ipynb",
        "The product of step length and step frequency against speed, and the slope of every data set with its "
        "95 % interval, against the paper's 1.06.",
        "Öberg 1993, Hollman 2011, Schwartz 2008 (dimensionless, as published).",
        "Table 1's and Table 2's step curves, sampled (curves, not data: no interval).",
        "Hollman's step length (stride / 2); the adults made dimensionless with the reference leg length; the "
        "least-squares lines.",
        "Check: the paper's slope 1.06 (Section 3.1)", ("slope_check",)),
    "table1_joint_ranges": Caption(
        "Table 1's joint range rows against measured ranges", "Table 1, middle column", _JOINTS,
        "Hip range and knee stance and swing ranges against speed.",
        "Öberg 1994 pooled means ± 1 SD by sex and side (placed at the ASSUMED Öberg 1993 mean normal speed); "
        "Schreiber 2019 adults, each subject at each of his speeds ({schreiber_points} points).",
        "Table 1's range lines (printed for X in cm/s, which those numbers do take; drawn in m/s).",
        "Schwartz 2008 ranges: differences of the extrema of group mean curves, speeds scaled to the "
        "{reference_height} cm adult; the ANOVA sheet's mean swing flexion minus mean extension; the Schreiber "
        "ranges: differences of each subject's extrema.",
        "Check: Table 1, range rows", ("table1_joint_rows",)),
    "table1_timing": Caption(
        "Table 1's % cycle column against measured timing", "Table 1, right column", _JOINTS,
        "When in the cycle each hip and knee extremum occurs, against speed.",
        "The Schwartz 2008 group mean curves (children, {children_groups} speed groups); the Schreiber 2019 adults "
        "({schreiber_subjects} subjects, {schreiber_points} subject x speed curves).",
        "Table 1's % cycle equations (X in m/s, printed cm/s), solid over the speeds the paper fitted them to "
        "(reads of [18] from 1.2 m/s) and dotted over the rest of Table 1's printed 0.6-2.4 m/s.",
        "Extrema timing of the mean curves; group speeds scaled to the {reference_height} cm adult.",
        "Check: Table 1, % cycle column", ("table1_joint_rows",)),
    "figure3_leg_postures": Caption(
        "Leg postures at the four knee events", "Figure 3", _CURVES,
        "The leg at heel contact, mid-stance, heel-off and mid-swing, and the other leg half a cycle later.",
        "Schwartz 2008 free-speed mean knee curve.",
        "None (the paper's Figure 3 is a schematic).",
        "The thigh angle to the vertical (hip flexion minus pelvic tilt); segment lengths from height ratios at "
        "{reference_height} cm; the other leg assumes left-right symmetry.",
        "Paper Fig. 3", ("figures3_5_extrema",)),
    "figure4_hip_curves": Caption(
        "Hip angle over the gait cycle with its extrema", "Figure 4", _CURVES,
        "Hip flexion curves of {children_groups} speed groups, maximum flexion and extension starred, with their "
        "values.",
        "Schwartz 2008 hip flexion (thigh to pelvis), mean and SD, {children_groups} speed groups of children. The "
        "paper's source [17] is not reachable.",
        "None.",
        "The thigh angle to the vertical (right panel; no SD); the extrema, refined by a parabola.",
        "Paper Fig. 4", ("figures3_5_extrema",)),
    "figure5_knee_curves": Caption(
        "Knee angle over the gait cycle, left and right", "Figure 5", _CURVES,
        "Per speed group the left knee (mean and SD) and the right knee half a cycle later, events 1-4 starred.",
        "Schwartz 2008 knee flexion, mean and SD (children).",
        "None.",
        "The right knee is the left curve shifted by 50 % (ASSUMED symmetric); the extrema.",
        "Paper Fig. 5", ("figures3_5_extrema",)),
    "figure6_running_step_length_frequency": Caption(
        "Running: step length, step frequency, stride time and non-support time", "Figure 6", _RUNNING,
        "The four step quantities of the paper's Figure 6 against running speed.",
        _HAMNER + " Step frequency = 2 / measured stride time; stance % measured.",
        _RUNNING_PUBLISHED + " Table 2 has no equations for stride time or non-support time.",
        "Step length = speed / step frequency; published and refitted stride time = 2 / step frequency; "
        "non-support time from stride time and stance % (no published curve). " + _RUNNING_DERIVED,
        "Paper Fig. 6", _RUNNING_TABLES),
    "figure7_running_knee_angles": Caption(
        "Running: the four knee extrema", "Figure 7", _RUNNING,
        "Knee stance flexion and extension, swing flexion and extension against running speed.",
        _HAMNER, _RUNNING_PUBLISHED, _RUNNING_DERIVED, "Paper Fig. 7", _RUNNING_TABLES),
    "figure8_running_knee_cycle_pct": Caption(
        "Running: timing of the knee extrema", "Figure 8", _RUNNING,
        "When in the cycle each knee extremum occurs (measured events named by what they are; Table 2's stance "
        "labels are swapped, see the errata).",
        _HAMNER, _RUNNING_PUBLISHED + " Table 2's % cycle column repeats Table 1's.", _RUNNING_DERIVED,
        "Paper Fig. 8", _RUNNING_TABLES),
    "figure9_running_thigh_angles": Caption(
        "Running: thigh flexion and extension", "Figure 9", _RUNNING,
        "Thigh (femur to vertical) extrema against running speed; Table 2's 'Extension' in both readings "
        "(signed angle, magnitude).",
        _HAMNER, _RUNNING_PUBLISHED, _RUNNING_DERIVED, "Paper Fig. 9", _RUNNING_TABLES),
    "figure10_running_thigh_cycle_pct": Caption(
        "Running: timing of the thigh extrema", "Figure 10", _RUNNING,
        "When in the cycle the thigh reaches maximum flexion and extension.",
        _HAMNER, _RUNNING_PUBLISHED, _RUNNING_DERIVED, "Paper Fig. 10", _RUNNING_TABLES),
    "figure11_children_walking": Caption(
        "Children walking: step length and cadence", "Figure 11", _CHILDREN,
        "Top: dimensionless step length and cadence against dimensionless speed. Bottom: the same scaled to a "
        "108 cm and a 115 cm child, with what the coefficient JSON gives.",
        "Schwartz 2008 group means and SDs ({children_groups} speed groups of children; not the paper's [14], whose "
        "numbers are not reachable).",
        "None (the paper's [14] is missing).",
        "The quadratic fits; everything in m/s, m and steps/min (scaled by dynamic similarity with the children's "
        "leg length / stature of Snyder 1977).",
        "Paper Fig. 11", ("figure11_children_walking_fits", "figure11_children_walking_scaled")),
    "figure12_children_running": Caption(
        "Children running: no measured data", "Figure 12", _CHILDREN,
        "What the package offers for a running child (solid: use these), and the published adult running "
        "scaled to a child (dotted: comparison only).",
        "None: no children's running data were found (the paper's [14] is missing).",
        "Table 2 step equations, scaled to the child (dotted).",
        "Every curve: adult running scaled to a child by dynamic similarity (the refit from the Hamner 2013 "
        "runners; Table 2).",
        "Paper Fig. 12", ("figure12_children_running_offer",)),
    "audit_table1_timing_vs_schwartz2008": Caption(
        "Audit: Table 1's timing against measured timing", "Audit (not in the paper)", "audit.ipynb",
        "Table 1's % cycle equations against the measured timing at equal dimensionless speed; the knee stance "
        "labels run with the opposite measured event.",
        "The Schwartz 2008 group mean curves.",
        "Table 1's % cycle equations (X in m/s), over the printed 0.6-2.4 m/s, solid where fitted (from 1.2 m/s).",
        "Extrema timing of the mean curves; group speeds scaled to the {reference_height} cm adult.",
        "Check: the audit of Table 1's timing", ("audit_walking_timing", "audit_findings")),
    "trajectory_cycles_adult": Caption(
        "Planned joint cycles, adult", "gaitdata (not in the paper)", _TRAJECTORIES,
        "One planned gait cycle of hip, knee and shoulder at several speeds up to 8 km/h and beyond, for the 1.80 m "
        "adult of the test protocols, control points (extrema) marked.",
        "The measured curve shapes the planner warps (Schwartz 2008 walking, Hamner 2013 running).",
        "None (the refit model set is used).",
        "Every curve: planned by gaitdata.trajectory from the refit's extrema.",
        "Check: planned cycles, adult 1.80 m", (),
        "gaitdata trajectory --speed-kmh 8 --height-cm 180 --duration 2 --rate 1000 --out adult_8kmh.csv"),
    "trajectory_cycles_child": Caption(
        "Planned joint cycles, child", "gaitdata (not in the paper)", _TRAJECTORIES,
        "As for the adult, for the 1.154 m child of the test protocols; child running is adult running scaled by "
        "dynamic similarity.",
        "The measured curve shapes (as for the adult).",
        "None.",
        "Every curve: planned from the refit's child extrema (scaled adult running above the walking domain).",
        "Check: planned cycles, child 1.154 m", (),
        "gaitdata trajectory --speed-kmh 5 --population child --height-cm 115.4 --duration 2 --rate 1000 "
        "--out child_5kmh.csv"),
    "trajectory_startup": Caption(
        "Start-up: standing to 5 km/h within 1 m", "gaitdata (not in the paper)", _TRAJECTORIES,
        "Speed, distance and joint setpoints (hip, knee, shoulder) of a Euro NCAP-style start of the 1.80 m adult "
        "at 1 kHz.",
        "None directly (the planner's measured shapes).",
        "None.",
        "The speed ramp and every setpoint: planned.",
        "Check: start-up to 5 km/h", (),
        "gaitdata trajectory --speed-kmh 5 --height-cm 180 --start-distance-m 1 --duration 4 --rate 1000 "
        "--out startup.csv"),
    "trajectory_motor_requirements": Caption(
        "Motor velocity and acceleration against speed", "gaitdata (not in the paper)", _TRAJECTORIES,
        "Peak angular velocity and acceleration each joint motor needs over one steady cycle, adult 1.80 m and "
        "child 1.154 m, the walk -> run blend shaded.",
        "None directly.",
        "None.",
        "Finite differences of the planned setpoints at 2 kHz.",
        "Check: motor velocity and acceleration", ("trajectory_motor_requirements",)),
}


def figure_order(names) -> list[str]:
    """``names`` (figure file stems) in the report's order: the paper's first, any others after, by name."""
    order = {name: i for i, name in enumerate(FIGURES)}
    return sorted(names, key=lambda n: (order.get(n, len(order)), n))
