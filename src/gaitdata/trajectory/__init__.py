"""Joint-angle trajectories for a limb-moving mannequin.

One gait cycle through the control points, left/right legs, shoulders, speed profiles, motor
limits and the ``gaitdata trajectory`` command.

Control points
--------------
Yi et al. 2013 (Figure 3) control each joint by the angles where it reverses and the % of the
gait cycle at which it does: the hip (thigh to the vertical, flexion positive) at maximum
flexion and extension, the knee at stance flexion, stance extension, swing flexion and swing
extension. `control_points` reads them from any mapping of the names ``<extremum>_deg`` /
``<extremum>_pct`` (a `GaitParameters` from `GaitModel.params`, or a plain dict); % cycle may lie
outside 0-100 and is taken modulo 100. Walking knee: the control points are the extrema of the
measured curves (the refit set, from Schwartz 2008: the knee is *not* straight at heel contact
and heel off, 4-8 deg in the data); only when a model set gives joint *ranges* instead of angles
(the ``yi2013`` walking equations) the paper's assumption is used: knee angle zero at heel contact
and heel off (Section 3.1), and the hip range is split into flexion and extension as the measured
thigh curves split it (share of flexion in the template; see `control_points`).

Planner (method ``"template"``, the default)
--------------------------------------------
Between two consecutive control points (in the order of their times round the cycle) the angle is

    y(t) = Y_i + (Y_{i+1} - Y_i) * u_i((t - T_i) / (T_{i+1} - T_i))

where ``u_i`` is the *normalised shape* of the same segment of a measured curve: the template's
time between its own two extrema mapped linearly onto ``[0, 1]`` (a monotone piecewise-linear time
warp taking the template's extrema times onto the targets') and its angle mapped affinely onto
``[0, 1]`` (an affine level map per segment). Each ``u_i`` is made monotone (0 -> 1) when the
templates are built and is evaluated as the C2 cubic spline through its samples with zero slope
at both ends (`shapes.c2_shapes`: a plateau keeps a least slope, two binomial passes smooth its
third differences). Where two segments meet, their accelerations ``rise u'' / width^2`` would
differ once warped onto the targets: each segment gets ``A0 p(s) + A1 q(s)`` (two fixed C2
pieces, zero with zero slope at its ends, `shapes.curvature_corrections`) so that both sides of
every control point reach one acceleration (the least change of the two shapes). Hence, by
construction:

- the curve passes exactly through every control point (``u(0) = 0``, ``u(1) = 1``);
- it is periodic and C2 (continuous angular velocity and acceleration; the slope is zero on both
  sides of each control point): at a constant speed the jerk is bounded and the same at 1 kHz and
  10 kHz; while the speed changes, the acceleration may still step a little where a rule changes
  with speed (the planner's tables are C1 in speed at the bottom of walking and the ends of the
  band and of the domains: up to about 4 % of the peak acceleration in a 0 -> 8 km/h start);
- it never leaves the range of the two control points of a segment (no overshoot: a correction
  that would make a shape turn back is scaled down, `shapes._monotone_scale`).

Templates are the measured mean curves of Schwartz 2008 (walking, five speed groups, thigh to the
vertical = hip flexion - pelvic tilt, and knee flexion) and Hamner & Delp 2013 (running, 2-5 m/s,
mean of the two subjects), placed by dimensionless speed ``v / sqrt(g L)`` (Hof 1996); the shape at
a speed is the blend of the two templates whose dimensionless speeds bracket it, with weight
``6 x^5 - 15 x^4 + 10 x^3`` of the way between them (`shapes.blend_weight`; the end template
beyond the ends), so the shape, too, changes continuously and with continuous slope and curvature
in speed. The pipeline
(``gaitdata.pipeline.models.templates.template_shapes``) writes them into the coefficient JSON
under `TEMPLATES_KEY`; `load_templates` reads them from a model's document.

Fallback (method ``"smootherstep"``): the same construction with ``u(s) = 6 s^5 - 15 s^4 + 10 s^3``
for every segment (periodic quintic "smootherstep" through the extrema): exact, periodic, no
overshoot and C2 (zero velocity and acceleration at each control point), but it dwells at every
extremum and is a poorer likeness (see ``benchmarks/fidelity.py``); no corrections apply. ``"linear"`` (straight lines)
exists for the benchmark's baseline only.

Left, right, shoulders
----------------------
``phase`` is in gait cycles of the right leg (0 = right heel contact at ``t = 0``); the left leg
is half a cycle later, ``phase + 0.5``. Shoulders (upper arm to the vertical, forward positive;
`gaitdata.trajectory.arm`), ``shoulder=``:

- ``"data"`` (default): the measured arm swing the coefficient file fits (Schreiber 2019 walking,
  Hamner 2013 running), ``shoulder_left = a(v) offset(v) + gain(v) x hip_right(phase - lag(v) / 100)``
  and ``shoulder_right`` likewise from ``hip_left``, with ``offset``, ``gain`` and ``lag`` from
  ``GaitModel.params`` (``shoulder_offset_deg``, ``shoulder_gain_ratio``, ``shoulder_lag_pct``)
  taken on the speed grid as the control points are and ``a`` the standing amplitude below;
  ``shoulder_factor`` scales the swing about the arm's cycle mean at the speed.
- ``"paper"``: Yi et al. 2013, Section 4 ("we will use the same hip joint trajectory data
  (frequency, angle and timing) on the opposite shoulder"): ``shoulder_left = shoulder_factor *
  hip_right`` and ``shoulder_right = shoulder_factor * hip_left`` (0 keeps the arms still at 0 deg).
  A model set without arm parameters (``yi2013``) uses it, and ``notes`` say so.

``shoulder_factor`` (default 1.0) lies within ``0 - MAX_SHOULDER_FACTOR`` (1.5): a negative factor
would swing each arm against the opposite hip, and is refused (`InputValueError`).
``lead="left"|"right"`` names the leg that swings first from ``t = 0`` (`LEADS`).

Speed profiles, standing, gait transition
-----------------------------------------
Phase is the integral of the stride frequency (half the step frequency), so a change of speed
never makes an angle jump; the control points and shapes vary with speed (they are evaluated on a
grid of speeds, `grid.speed_grid`). A profile's speed follows the monotone C1 cubic through its rows
(`profiles`; steps beyond `MAX_ACCEL_MPS2` are refused) and, when the speed changes, every table
is interpolated in speed by a C1 cubic too (`tables.Interpolant`; the run weight, the template
coordinate and the standing amplitude exactly per sample), so that a joint's angular velocity is
continuous in time and its acceleration bounded: the peak acceleration of a start or stop does not
depend on the sample rate. `motion_profile` makes smooth, distance-defined starts and stops
(S-curves); `plan_safe_stop` / `safe_stop_at` stop from any moment within motor limits.

Standing rule: below the lowest speed ``v_lo`` of the ``gait="auto"`` set (the bottom of the
walking model's speed domain, whichever gait is asked for), the control points are those at
``v_lo``, continued with their slope in speed by the bridge
``P(v) = P(v_lo) + P'(v_lo) (v - v_lo) v / v_lo`` (so that crossing
``v_lo`` makes no velocity step), and pulled toward the standing pose by the amplitude factor
``a = 6 x^5 - 15 x^4 + 10 x^3``, ``x = v / v_lo`` (``a(0) = 0``, ``a(v_lo) = 1``, zero slope and
curvature at both):
``Y = STANDING_POSE_DEG + a (Y_bridged - STANDING_POSE_DEG)``; the stride frequency is
``f(v_lo) v / v_lo`` (stride length held at its ``v_lo`` value). At speed 0 the mannequin stands:
thigh vertical, knee straight, arms hanging (all 0 deg: the arm's offset fades with ``a`` too).

Explicit gait (``gait="run"``, say) whose own domain starts above ``v_lo``: it refuses, as
``GaitModel.params`` does, every moving speed below its own domain (the `SpeedDomainError` of
``params`` at the lowest speed the profile reaches, the very message; a runner's cycle faded
toward standing at 0.5 m/s is no motion a person makes); ``extrapolate=True`` extrapolates it
down to where ``params`` does (its domain's bottom / 1.5, and only while its values stay physical).
Standing (speed 0) is allowed; a start from or stop to standing passes through every speed below
the domain and is refused, naming that (``gait="auto"`` walks there, then runs).

Walk -> run (``gait="auto"``): `GaitModel.choose_gait` walks up to the top ``v_wr`` of the walking
domain (where the two models' data meet) and runs above. The planner blends over the band
``[v_wr - TRANSITION_BAND_HAT * sqrt(g L), v_wr]`` (``TRANSITION_BAND_HAT`` = 0.05 in dimensionless
speed, about 0.15 m/s for the adult): control points (by name) and shapes are mixed with weight
``6 x^5 - 15 x^4 + 10 x^3`` from walking to running; running control points below the running domain are held
at its lowest speed (with the same slope bridge), walking above its domain continued with its
slope. Inside the band the cycle is the blend, not `params`' walking cycle. While the speed
changes, the weight follows time instead, averaged over one stride (`transition`): crossing the
narrow band quickly would otherwise change style within milliseconds.

Speeds above a gait's domain raise the same `SpeedDomainError` as `GaitModel.params` (unless
``extrapolate=True``, which stops at `MAX_EXTRAPOLATION` times the fastest domain's top and where
an extrapolated value breaks a physical relation, as ``params`` does; with ``gait="auto"`` only the
fastest gait is extrapolated upward: walking is continued above its domain by its slope, as
without extrapolation, since running takes over there);
negative, NaN or infinite speeds raise `InputValueError`. Nothing is returned that a leg cannot
make: every block of setpoints is finite and inside `JOINT_RANGE_DEG` (`check_setpoints`), or the
call raises. Numbers in error messages are plain (``nan``, ``1.5``), never numpy reprs.

Results
-------
`plan_trajectory` returns a `Trajectory`: NumPy arrays ``time_s``, ``phase``, ``speed_mps`` and
``angles_deg[joint]`` (``trajectory["knee_right_deg"]`` gives a column of `COLUMNS`),
``to_csv(path)`` (atomic), ``to_npz(path)`` and ``to_frame()`` (pandas, imported only then);
``plan_trajectory(..., stream=True)`` returns a `SetpointStream` instead, planned block by block
as it is written (memory flat in the duration). The writers (`gaitdata.trajectory.writer`) add on
request a metadata header or sidecar, velocity and acceleration columns, radians and a per-joint
sign/offset map; `PHASE_DEFINITION` says what ``phase`` is. `plan_cycle` returns a
`Cycle`, `motor_requirements` a `MotorReport` whose ``table`` is a `Table`; speed profiles are
`SpeedProfile` tables; `motor_sizing` a `MotorSizing` (per joint and phase, at its own rate) and
`fit_to_limits` a `LimitFit` (amplitude or cadence scaled to fit). The runtime needs NumPy alone.

Notes
-----
``Trajectory.plan["gaits_used"]`` lists the gaits whose models reach the output: those
with weight > 0 at some sample (a child at a constant 1.0 m/s only walks; standing at 0 m/s
throughout uses none), not merely the gaits the plan could use, and
``["notes"]`` what `GaitModel.gait_notes` says of them (child running scaled from adult
running; published errata of the ``yi2013`` equations). ``gaitdata trajectory`` prints each note to stderr
as ``gaitdata: note: ...``, also when the CSV goes to stdout.

Examples
--------
>>> from gaitdata import GaitModel, plan_cycle, plan_trajectory, ramp_profile
>>> model = GaitModel.load()
>>> run = plan_trajectory(model, 1.39, 100, duration_s=2.0)      # 2 s at 5 km/h, 100 Hz
>>> len(run), run.columns[:3]
(200, ('time_s', 'phase', 'speed_mps'))
>>> start = plan_trajectory(model, ramp_profile(1.39, distance_m=1.0), 100)  # from standing to 5 km/h in 1 m
>>> float(start.speed_mps[0]), round(float(start.speed_mps[-1]), 2)
(0.0, 1.39)
>>> cycle = plan_cycle(model, 1.39, points=20001)                  # one stride of the right leg
>>> abs(float(cycle["knee_deg"].max()) - float(model.params(1.39)["knee_swing_flexion_deg"])) < 0.01
True
"""

from __future__ import annotations

from .arm import SHOULDER_RULES
from .control_points import (
    HUMAN_RANGE_DEG,
    JOINT_RANGE_DEG,
    STANDING_POSE_DEG,
    control_points,
    cyclic_order,
)
from .cycle import METHODS, cycle_angles
from .evaluate import (
    LEADS,
    MAX_SAMPLES,
    MAX_SHOULDER_FACTOR,
    SetpointStream,
    check_setpoints,
    check_shoulder_factor,
    plan_angles,
    plan_cycle,
    plan_trajectory,
    stride_frequency_hz,
)
from .kernels import PlanEvaluator
from .limits import LIMIT_BY, LimitFit, fit_to_limits
from .motors import (
    MOTOR_JOINTS,
    MotorReport,
    joint_limits,
    motor_requirements,
    motor_requirements_vs_speed,
)
from .output import COLUMNS, Cycle, Table, Trajectory
from .planner import (
    MAX_EXTRAPOLATION,
    TRANSITION_BAND_HAT,
    Bridge,
    GaitPlan,
    GaitTables,
    SpeedPlan,
    plan_speed_grid,
)
from .profiles import MAX_ACCEL_MPS2, SpeedProfile, as_speed_profile, check_profile, read_speed_profile
from .request import PLAN_OPTIONS, PlanRequest
from .scurves import motion_profile, ramp_profile, s_curve_seconds
from .shapes import (
    SEGMENT_POINTS,
    TEMPLATES_KEY,
    ShapeChain,
    TemplateLibrary,
    load_templates,
    smootherstep,
)
from .sizing import PHASES, SIZING_RATE_HZ, MotorSizing, motor_sizing
from .stop import SafeStop, SafeStopWarning, default_stop_limits, plan_safe_stop, safe_stop_at
from .transition import RunWeightSchedule
from .writer import PHASE_DEFINITION, JointMap, OutputOptions, read_joint_map, read_npz

__all__ = [
    # The planner and what it is asked
    "PlanRequest", "PLAN_OPTIONS", "plan_trajectory", "plan_cycle", "stride_frequency_hz", "COLUMNS", "Trajectory",
    "Cycle", "SetpointStream", "check_setpoints", "LEADS", "MAX_SHOULDER_FACTOR", "SHOULDER_RULES", "JOINT_RANGE_DEG",
    # Speed profiles, starts and stops
    "SpeedProfile", "read_speed_profile", "as_speed_profile", "ramp_profile", "motion_profile", "s_curve_seconds",
    "MAX_ACCEL_MPS2", "check_profile", "plan_safe_stop", "safe_stop_at", "SafeStop", "SafeStopWarning",
    "default_stop_limits",
    # Motors: requirements of samples, sizing at its own rate, limits that act
    "motor_requirements", "motor_requirements_vs_speed", "MotorReport", "MOTOR_JOINTS", "Table", "joint_limits",
    "motor_sizing", "MotorSizing", "SIZING_RATE_HZ", "PHASES", "fit_to_limits", "LimitFit", "LIMIT_BY",
    # Advanced: control points, shapes, the plan on a speed grid and its evaluation
    "control_points", "cyclic_order", "cycle_angles", "smootherstep", "check_shoulder_factor",
    "ShapeChain", "TemplateLibrary", "load_templates", "TEMPLATES_KEY", "SEGMENT_POINTS",
    "plan_speed_grid", "plan_angles", "SpeedPlan", "GaitPlan", "GaitTables", "Bridge", "PlanEvaluator",
    "METHODS", "MAX_SAMPLES", "HUMAN_RANGE_DEG", "STANDING_POSE_DEG", "TRANSITION_BAND_HAT", "MAX_EXTRAPOLATION",
    "RunWeightSchedule",
    # Writing: streamed setpoints, metadata, joint maps, .npz
    "OutputOptions", "JointMap", "read_joint_map", "read_npz", "PHASE_DEFINITION",
]
