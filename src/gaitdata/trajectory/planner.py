"""Everything the planner needs on a grid of speeds (`plan_speed_grid`); rules in the package docstring.

`plan_speed_grid` evaluates `GaitModel.params` once per gait on a grid of speeds covering what a
profile reaches (`_gait_table`), continues each gait below the speed where its values are held
(`Bridge`), and blends walking into running and everything into standing (`_blend_gaits`).
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass, field

import numpy as np

from .._checks import plain
from ..errors import InputValueError, SpeedDomainError
from ..model import TRANSITION_BAND_HAT
from ..parameters import ARM_PARAMETERS, JOINT_EXTREMA
from ..scaling import G_MPS2
from .arm import arm_values, blend_arm
from .control_points import STANDING_POSE_DEG, control_points, cyclic_order
from .cycle import METHODS, check_separation, template_rotation
from .grid import lerp, speed_grid, unwrap_pct
from .shapes import ShapeChain, TemplateLibrary, blend_weight, load_templates

__all__ = ["TRANSITION_BAND_HAT", "MAX_NODE_SPEEDS", "MAX_EXTRAPOLATION", "GaitPlan", "GaitTables", "Bridge",
           "SpeedPlan",
           "plan_speed_grid", "lowest_speed_mps", "lerp"]

#: Walking continued above its domain levels off over this fraction of the domain's top speed
#: (see `_top_bridge`): about 0.2 m/s for the adult.
TOP_CONTINUATION_FRACTION = 0.1
#: Most distinct speeds `plan_speed_grid` keeps as grid nodes (more are covered as one interval).
MAX_NODE_SPEEDS = 4096
#: With ``extrapolate=True``, the fastest speed planned: this times the top of the fastest gait's
#: domain (gaitdata's bound; beyond it the polynomials are far from any data and are refused).
MAX_EXTRAPOLATION = 1.5
_STANDING_RULE = (
    "below the lowest speed v_lo of the auto gait set: control points of v_lo "
    "(continued by the slope bridge P(v_lo) + P'(v_lo) (v - v_lo) v / v_lo) pulled "
    "toward the standing pose by a = 6x^5 - 15x^4 + 10x^3, x = v / v_lo; stride frequency "
    "f(v_lo) v / v_lo; an explicit run that reaches its domain walks below it (`WALK_INTO_RUN_RULE`); "
    "an explicit gait whose domain starts above v_lo and which is never reached: every speed between 0 "
    "and its domain refused (down to its domain's bottom / 1.5 when extrapolating, as params refuses it), "
    "standing (speed 0) allowed"
)


@dataclass
class GaitPlan:
    """One gait's plan: its values on the speed grid (G nodes), before the gaits are blended (was ``GaitTables``).

    Attributes
    ----------
    gait : str
    leg_length_m : float
        Leg length the gait is scaled to, m.
    domain : tuple of float
        The gait model's speed domain, m/s.
    floor_mps : float
        Below this speed the gait's values are held (bridged), m/s.
    chain : ShapeChain or None
        The gait's templates (None unless ``method="template"``).
    order : dict
        Joint -> permutation putting the control points in their order round the cycle.
    rotation : dict
        Joint -> template segment of target segment 0.
    pct, deg : dict
        Joint -> (K, G) control points, % cycle (unwrapped along speed) and deg, canonical order.
    step_frequency : ndarray
        (G,) steps/s.
    coordinate : ndarray
        (G,) position along the template chain (`ShapeChain.coordinate`).
    ceiling_mps : float
        Above this speed the gait's values are held (its domain's top; inf when extrapolating), m/s.
    arm : dict or None
        `ARM_PARAMETERS` name -> (G,) the measured arm swing, bridged as the control points (None:
        the model set has none).
    """

    gait: str
    leg_length_m: float
    domain: tuple
    floor_mps: float
    chain: ShapeChain | None
    order: dict
    rotation: dict
    pct: dict
    deg: dict
    step_frequency: np.ndarray
    coordinate: np.ndarray
    ceiling_mps: float = math.inf
    arm: dict | None = None


#: The old name of `GaitPlan` (one gait's values on the speed grid); kept so that old code runs.
GaitTables = GaitPlan


@dataclass(frozen=True)
class Bridge:
    """How a gait's values join the model below the speed ``f`` where they are held.

    ``P(v) = P(f) + P'(f) (v - f) v / f``: equal to ``P(f)`` at ``v = 0`` and to ``P(f)`` with
    slope ``P'(f)`` at ``v = f``, so that crossing ``f`` makes no velocity step.

    Attributes
    ----------
    held : ndarray of bool
        (G,) grid nodes below ``f``.
    factor : ndarray
        ``(v - f) v / f`` at the held nodes, m/s (zeros: held flat).
    edge : GaitParameters
        Parameters at the speeds ``(f, f + step_mps)``.
    edge_share : ndarray
        Hip flexion share at those two speeds (for range-only hips).
    step_mps : float
        The finite-difference step of ``P'(f)``, m/s.
    """

    held: np.ndarray
    factor: np.ndarray
    edge: object
    edge_share: np.ndarray
    step_mps: float

    def apply(self, values, edge_values) -> np.ndarray:
        """``values`` (..., G) with the held nodes replaced by the bridge through ``edge_values`` (..., 2)."""
        out = np.array(values, dtype=float, copy=True)
        slope = (edge_values[..., 1] - edge_values[..., 0]) / self.step_mps
        out[..., self.held] = edge_values[..., :1] + slope[..., None] * self.factor
        return out


@dataclass
class SpeedPlan:
    """Control points, shapes and stride frequency on a grid of speeds (see `plan_speed_grid`).

    Attributes
    ----------
    grid_mps : ndarray
        (G,) speed nodes, m/s, increasing, 0 included.
    stride_frequency_hz : ndarray
        (G,) strides per second, Hz.
    amplitude : ndarray
        (G,) standing blend factor (0 at rest, 1 from the lowest speed up).
    run_weight : ndarray
        (G,) weight of running in the walk -> run blend.
    gaits : dict
        Gait -> `GaitPlan`.
    order : dict
        Joint -> the order round the cycle shared by the gaits.
    pct, deg : dict
        Joint -> (K, G) blended control points in cyclic order, % cycle and deg (amplitude-scaled).
    lowest_speed_mps : float
        ``v_lo``, the bottom of the walking domain, m/s.
    transition_mps : tuple of float or None
        The walk -> run band, m/s.
    method : str
    info : dict
        What `plan_trajectory` reports in ``plan`` (model set, leg lengths, domains, rules, ...).
    gait_pct, gait_deg : dict
        Gait -> joint -> (K, G) each gait's own control points in the shared cyclic order (the
        running % cycle unwrapped to walking's), angles *not* amplitude-scaled: ``pct`` and
        ``raw_deg`` are their blend by `run_weight`. Empty for a one-gait plan. The evaluator blends
        them per sample when the walk -> run weight follows time rather than speed
        (`gaitdata.trajectory.transition`).
    break_nodes : tuple of int
        Grid nodes where a rule changes (the lowest speed, the band's ends, the gaits' floors and
        domain ends): the values' curvature in speed may step there (`hermite.centred_slopes`).
    raw_deg : dict
        Joint -> (K, G) ``deg`` before the standing amplitude: ``deg = stand + amplitude (raw_deg -
        stand)``. A changing speed is evaluated with the amplitude computed exactly per sample
        (its curvature steps at the lowest speed, which interpolation between nodes would smear).
    gait_stride_hz : dict
        Gait -> (G,) each gait's stride frequency, Hz (empty for a one-gait plan).
    arm, gait_arm : dict
        `ARM_PARAMETERS` name -> (G,) the arm swing blended by `run_weight` (not amplitude-scaled),
        and gait -> name -> (G,) each gait's (two-gait plans); both empty when a gait used has no
        arm parameters (`gaitdata.trajectory.arm`).
    """

    grid_mps: np.ndarray
    stride_frequency_hz: np.ndarray
    amplitude: np.ndarray
    run_weight: np.ndarray
    gaits: dict
    order: dict
    pct: dict
    deg: dict
    lowest_speed_mps: float
    transition_mps: tuple | None
    method: str
    info: dict
    gait_pct: dict = field(default_factory=dict)
    gait_deg: dict = field(default_factory=dict)
    gait_stride_hz: dict = field(default_factory=dict)
    raw_deg: dict = field(default_factory=dict)
    break_nodes: tuple = ()
    arm: dict = field(default_factory=dict)
    gait_arm: dict = field(default_factory=dict)


@dataclass(frozen=True)
class _Request:
    """The options of one `plan_speed_grid` call, and what follows from them before the grid."""

    population: str
    gait: str
    model_set: str
    height_cm: float | None
    leg_length_m: float | None
    extrapolate: bool
    method: str
    used: tuple          # gaits the plan uses (both for "auto", and for a "run" that starts from walking)
    legs: dict           # gait -> leg length, m (gaits used)
    domains: dict        # gait -> speed domain, m/s (gaits used)
    lowest_speed_mps: float
    walk_into_run: bool = False   # gait "run": below the running domain the legs walk (`_walk_into_run`)


def plan_speed_grid(model, speeds_needed, *, population="adult", gait="auto", height_cm=None,
                    leg_length_m=None, model_set="refit", method="template", templates=None,
                    extrapolate=False, intervals=(), uses_arm=True) -> SpeedPlan:
    """Evaluate everything the planner needs on a grid of speeds covering ``speeds_needed``.

    Calls `GaitModel.params` once per gait on the whole grid, after a check call that raises
    exactly `params`' errors for speeds outside the domains (speeds below the lowest speed of the
    ``gait="auto"`` set are allowed: standing blend; with an explicit gait, speeds between that
    and the gait's own lowest domain speed are not). See the package docstring for the rules.

    Parameters
    ----------
    model : GaitModel
    speeds_needed : array_like
        Speeds (m/s, >= 0) the plan must cover exactly (grid nodes; at most `MAX_NODE_SPEEDS`
        distinct values are kept as nodes, more are covered by ``intervals``).
    population, gait, height_cm, leg_length_m, model_set, extrapolate
        As `GaitModel.params` (``model_set`` is its ``model``).
    method : {"template", "smootherstep", "linear"}
    templates : TemplateLibrary, optional
        Default `load_templates(model)`.
    intervals : sequence of (float, float)
        Speed ranges (m/s) a profile sweeps through (every piece of a piecewise-linear profile).
    uses_arm : bool
        Whether what is planned uses the measured arm swing (the ``"data"`` shoulder rule): only then
        do its parameters' warnings concern the output.

    Returns
    -------
    SpeedPlan

    Raises
    ------
    InputValueError, SpeedDomainError
        Unknown options; speeds outside the domains (`GaitModel.params`' very errors).
    """
    request = _request(model, population, gait, model_set, height_cm, leg_length_m, extrapolate, method)
    if templates is not None and not isinstance(templates, TemplateLibrary):
        raise InputValueError(f"templates {plain(templates)} is not a TemplateLibrary; give one "
                              "(e.g. load_templates(model)) or None for the coefficient file's")
    speeds_needed = np.asarray(speeds_needed, dtype=float).ravel()
    intervals = list(intervals)
    v_max = max([float(speeds_needed.max()) if speeds_needed.size else 0.0] + [max(i) for i in intervals])
    lowest_moving = _lowest_moving_speed(speeds_needed, intervals)
    request = _walk_into_run(model, request, v_max, lowest_moving)
    _check_extrapolation(request, v_max)
    _check_explicit_gait_floor(model, request, lowest_moving)
    transition = _transition_band(model, request)
    marks = _marks(request, transition)
    grid = _plan_grid(speeds_needed, intervals, marks)
    _check_call(model, request, grid, v_max, _used_parameters(model, request, uses_arm))
    if templates is None:
        templates = load_templates(model)
    ranges = {g: _evaluated_range(request, g, transition, lowest_moving) for g in request.used}
    tables = {g: _gait_plan(model, request, g, grid, templates, ranges[g]) for g in request.used}
    run_weight, amplitude, order, pct, deg, own = _blend_gaits(tables, request, grid, transition)
    stride, own_stride = _stride_frequency(model, request, tables, grid, run_weight)
    own_pct, own_deg, raw_deg = own
    arm, gait_arm = blend_arm({g: t.arm for g, t in tables.items()}, run_weight)
    return SpeedPlan(grid, stride, amplitude, run_weight, tables, order, pct, deg, request.lowest_speed_mps,
                     transition, method, _plan_info(request, transition, templates), own_pct, own_deg, own_stride,
                     raw_deg, tuple(int(i) for i in np.flatnonzero(np.isin(grid, marks))), arm, gait_arm)


def lowest_speed_mps(model, *, population="adult", gait="auto", height_cm=None, leg_length_m=None,
                     model_set="refit", method="template", templates=None, extrapolate=False) -> float:
    """``v_lo`` of a plan (`SpeedPlan.lowest_speed_mps`): the bottom of the walking domain, m/s, without planning.

    Takes `plan_speed_grid`'s options (``PlanRequest.grid_options()``); checks them as it does.
    """
    return _request(model, population, gait, model_set, height_cm, leg_length_m, extrapolate, method).lowest_speed_mps


def _request(model, population, gait, model_set, height_cm, leg_length_m, extrapolate, method) -> _Request:
    """Check the options; the gaits used, their leg lengths and domains, and ``v_lo``."""
    if method not in METHODS:
        raise InputValueError(f"method {method!r} is not known; choose one of {', '.join(METHODS)}")
    model.check_options(population=population, gait=gait, model_set=model_set)
    available = model.gaits(population=population, model=model_set)
    if not available:
        raise InputValueError(f"model set {model_set!r} has no {population} model")
    if gait != "auto" and gait not in available:
        raise InputValueError(
            f"model set {model_set!r} has no {population} {gait} model; it has {', '.join(available)}"
        )
    used = available if gait == "auto" else (gait,)
    legs = {g: model.leg_length_m(population=population, model=model_set, gait=g,
                                  height_cm=height_cm, leg_length_m=leg_length_m) for g in available}
    domains = {g: model.speed_domain_mps(population=population, gait=g, model=model_set, leg_length_m=legs[g])
               for g in available}
    # The standing blend applies below the bottom of the auto gait set (the walking domain),
    # whichever gait is asked for; an explicit gait is not faded in below its own domain.
    v_lo = domains[available[0]][0]
    return _Request(population, gait, model_set, height_cm, leg_length_m, bool(extrapolate), method, used,
                    {g: legs[g] for g in used}, {g: domains[g] for g in used}, v_lo)


#: What an explicit ``gait="run"`` does below the running domain (`_walk_into_run`); the plan's notes say it.
WALK_INTO_RUN_RULE = (
    "gait run: below the running model's lowest speed ({run_lo:.4g} m/s for this size; no running was measured "
    "slower) the legs walk, and blend into running over {lo:.4g}-{run_lo:.4g} m/s (the width of the walk -> run "
    "band), so that a start from standing (or a stop) walks its first (last) steps; at and above {run_lo:.4g} m/s "
    "the legs run"
)


def _walk_into_run(model, request: _Request, v_max: float, lowest_moving: float | None) -> _Request:
    """An explicit run that reaches the running domain walks below it (gaitdata's choice; `WALK_INTO_RUN_RULE`).

    A start from standing passes every speed below the running domain, where no running was
    measured: rather than extrapolating the running fits there (which `_check_explicit_gait_floor`
    refuses below the domain's bottom / 1.5, as `GaitModel.params` does, ``extrapolate=True`` or
    not), the plan walks and blends into running over a band of the auto band's width ending at
    the bottom of the running domain. A profile that never reaches the running domain is refused
    as before (there is no run to plan), and so is anything when walking is not available. With
    ``extrapolate=True`` a profile whose moving speeds all lie within the domain's bottom / 1.5 runs
    throughout (extrapolated below the domain, as `GaitModel.params` does).
    """
    if request.gait != "run":
        return request
    available = model.gaits(population=request.population, model=request.model_set)
    run_lo = request.domains["run"][0]
    if request.extrapolate and lowest_moving is not None and lowest_moving >= run_lo / MAX_EXTRAPOLATION:
        return request
    if "walk" not in available or v_max < run_lo:
        return request
    walk_leg = model.leg_length_m(population=request.population, model=request.model_set, gait="walk",
                                  height_cm=request.height_cm, leg_length_m=request.leg_length_m)
    walk_domain = model.speed_domain_mps(population=request.population, gait="walk", model=request.model_set,
                                         leg_length_m=walk_leg)
    return dataclasses.replace(request, used=("walk", "run"), legs={"walk": walk_leg, **request.legs},
                               domains={"walk": walk_domain, **request.domains}, walk_into_run=True)


def _check_extrapolation(request: _Request, v_max: float) -> None:
    """Refuse, even when extrapolating, speeds beyond `MAX_EXTRAPOLATION` times the fastest gait's domain."""
    if not request.extrapolate:
        return
    top = max(hi for _, hi in request.domains.values())
    if not v_max <= MAX_EXTRAPOLATION * top:
        fastest = max(request.domains, key=lambda g: request.domains[g][1])
        raise InputValueError(
            f"speed {v_max:.6g} m/s is beyond {MAX_EXTRAPOLATION:g} times the top of the {request.model_set} "
            f"{request.population} {fastest} model's domain ({top:.6g} m/s): gaitdata does not extrapolate "
            f"that far; give at most {MAX_EXTRAPOLATION * top:.6g} m/s"
        )


def _lowest_moving_speed(speeds_needed: np.ndarray, intervals: list) -> float | None:
    """The lowest speed > 0 the samples reach, m/s (0.0: every speed just above 0; None: they never move)."""
    candidates = [float(v) for v in speeds_needed if v > 0]
    for a, b in intervals:
        lo, hi = min(a, b), max(a, b)
        if hi > 0:
            candidates.append(lo)  # lo == 0: from (or to) standing, every speed in between
    return min(candidates) if candidates else None


def _check_explicit_gait_floor(model, request: _Request, lowest_moving: float | None) -> None:
    """Refuse, for an explicit gait whose domain starts above ``v_lo`` (running), any speed between 0 and its domain.

    What `GaitModel.params` refuses at that speed (below the domain; with ``extrapolate``, below the
    domain's bottom / 1.5 or where an extrapolated value breaks a physical relation) the planner refuses
    too: a runner's cycle faded toward standing at 0.5 m/s is no motion a person makes. Standing (speed 0)
    is allowed; a profile that starts from or stops to standing passes through every speed below the
    domain, so it is refused with that reason.
    """
    gait = request.gait
    if request.walk_into_run:  # a run that reaches its domain walks below it: nothing below is run
        return
    if gait == "auto" or lowest_moving is None or request.domains[gait][0] <= request.lowest_speed_mps:
        return
    lo, hi = request.domains[gait]
    if lowest_moving == 0.0:
        bottom = lo / MAX_EXTRAPOLATION if request.extrapolate else lo
        raise SpeedDomainError(
            f"a start from or stop to standing passes through every speed below {bottom:.6g} m/s, outside the "
            f"{request.model_set} {request.population} {gait} model's domain {lo:.6g}-{hi:.6g} m/s"
            f"{' and beyond what gaitdata extrapolates' if request.extrapolate else ''}: an explicit gait='{gait}' "
            "does not start or stop; use gait='auto' (it walks below the running domain, then runs), or a profile "
            "that stays in the domain"
        )
    if lowest_moving < lo * (1 - 1e-12):
        model.params(lowest_moving, population=request.population, gait=gait, model=request.model_set,
                     height_cm=request.height_cm, leg_length_m=request.leg_length_m, extrapolate=request.extrapolate)


def _evaluated_range(request: _Request, gait: str, transition, lowest_moving: float | None) -> tuple[float, float]:
    """``(floor, ceiling)``, m/s: the speeds a gait is evaluated at; below and above it its values are held.

    Without extrapolation, its domain. With it: an explicit gait from the lowest speed reached (if below
    its domain; never below its bottom / 1.5, `_check_explicit_gait_floor`) to any speed (the planner
    refuses beyond 1.5 x the top); for ``gait="auto"`` walking keeps its domain (standing below it,
    running above), and running reaches down into the walk -> run band only where its domain starts
    above the band (a gap between the two models, e.g. yi2013), up to any speed.
    """
    lo, hi = request.domains[gait]
    if not request.extrapolate or (request.walk_into_run and gait == "walk"):
        return lo, hi
    if request.walk_into_run:  # running from its own domain up; walking below it
        return lo, math.inf
    if request.gait != "auto":
        floor = lo if lowest_moving is None or lowest_moving <= 0 else min(lo, lowest_moving)
        return floor, math.inf
    if gait == "walk" and len(request.used) == 2:
        return lo, hi
    start = transition[0] if transition is not None else lo
    return max(lo / MAX_EXTRAPOLATION, min(lo, start)), math.inf


def _transition_band(model, request: _Request) -> tuple[float, float] | None:
    """The walk -> run blend band (m/s); None for one gait.

    ``gait="auto"``: `GaitModel.transition_band_mps` (ending at the top of walking); an explicit run
    that walks below the running domain (`_walk_into_run`): the same width, ending at the bottom
    of the running domain.
    """
    if len(request.used) != 2:
        return None
    if request.walk_into_run:
        run_lo = request.domains["run"][0]
        width = TRANSITION_BAND_HAT * math.sqrt(G_MPS2 * request.legs["walk"])
        return (max(run_lo - width, request.domains["walk"][0]), run_lo)
    return model.transition_band_mps(population=request.population, model_set=request.model_set,
                                     leg_length_m=request.legs["walk"])


def _marks(request: _Request, transition) -> list:
    """Speeds where a rule changes, m/s: ``v_lo`` first, the band's ends, the gaits' domain ends and floors."""
    marks = [request.lowest_speed_mps] + ([] if transition is None else list(transition))
    for lo, hi in request.domains.values():
        marks += [lo, hi]
    return sorted(set(marks), key=lambda v: (v != request.lowest_speed_mps, v))


def _plan_grid(speeds_needed: np.ndarray, intervals: list, marks: list) -> np.ndarray:
    """The speed grid: the distinct speeds needed (at most `MAX_NODE_SPEEDS`), the intervals, the marks."""
    distinct = np.unique(speeds_needed) if speeds_needed.size else np.array([])
    if distinct.size > MAX_NODE_SPEEDS:
        intervals.append((float(distinct[0]), float(distinct[-1])))
        distinct = distinct[[0, -1]]
    return speed_grid(intervals, distinct, marks[0], marks)


def _check_call(model, request: _Request, grid: np.ndarray, v_max: float, used: frozenset) -> None:
    """Raise exactly params' errors (and its ExtrapolationWarnings, about the parameters ``used``) for what is asked.

    Including, with an explicit gait, the speeds between ``v_lo`` and that gait's own domain.
    """
    v_lo = request.lowest_speed_mps
    if v_max < v_lo:
        return
    asked = np.concatenate([[v_max], grid[grid >= v_lo]])
    options = dict(population=request.population, model=request.model_set, height_cm=request.height_cm,
                   leg_length_m=request.leg_length_m, extrapolate=request.extrapolate, blend=False, warn_for=used)
    if request.walk_into_run:  # walking below the running domain, running in it
        run_lo = request.domains["run"][0]
        model.params(asked[asked >= run_lo], gait="run", **options)
        below = asked[asked < run_lo]
        if below.size:
            model.params(below, gait="walk", **options)
        return
    model.params(asked, gait=request.gait, **options)


def _used_parameters(model, request: _Request, uses_arm: bool) -> frozenset:
    """The parameters the setpoints are made of (whose warnings concern them).

    The step frequency, every extremum's % cycle and angle (or the ranges a model set gives instead of
    angles), and the arm swing's when the measured arm is used.
    """
    names = {"step_frequency_steps_per_s"}
    for gait in request.used:
        given = set(_quiet_params(model, request, gait, request.domains[gait][0]))
        for joint, extrema in JOINT_EXTREMA.items():
            names |= {f"{n}_pct" for n in extrema}
            angles = {f"{n}_deg" for n in extrema}
            ranges = {"hip_range_deg"} if joint == "hip" else {"knee_stance_range_deg", "knee_swing_range_deg"}
            names |= angles if angles <= given else ranges
        if uses_arm:
            names |= set(ARM_PARAMETERS) & given
    return frozenset(names)


def _quiet_params(model, request: _Request, gait: str, speeds):
    """`GaitModel.params` of one gait at its leg length, extrapolating without a warning.

    The check call has already raised or warned for what the plan asks for.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return model.params(speeds, population=request.population, gait=gait, model=request.model_set,
                            height_cm=None, leg_length_m=request.legs[gait], extrapolate=True)


def _gait_plan(model, request: _Request, gait: str, grid: np.ndarray, templates: TemplateLibrary,
                evaluated: tuple[float, float]) -> GaitPlan:
    """One gait's control points, step frequency and template coordinate on the grid.

    ``evaluated`` is ``(floor, ceiling)`` of `_evaluated_range`: below ``floor`` the gait holds
    its values there (the standing rule for walking; the running side of the walk -> run band;
    an explicit running gait, whose moving speeds below it were refused), above ``ceiling`` too
    (walking of a walk -> run plan continued by `_top_bridge`).
    """
    lo, hi = request.domains[gait]
    floor, ceiling = evaluated
    at = np.minimum(np.maximum(grid, floor), ceiling)
    params = _quiet_params(model, request, gait, at)
    speed_hat = at / math.sqrt(G_MPS2 * request.legs[gait])
    chain = templates.chain(gait) if request.method == "template" else None
    # Range-only hips (yi2013 walking): split as the measured thigh curves split it.
    share_chain = templates.chains.get(gait) or templates.chain("walk")
    share = share_chain.hip_flexion_share(speed_hat)
    bridges = [b for b in (_bridge(model, request, gait, grid, at, floor, share_chain),
                           _top_bridge(model, request, gait, grid, ceiling, share_chain)) if b is not None]
    pct, deg, order, rotation = {}, {}, {}, {}
    middle = int(np.argmin(np.abs(at - 0.5 * (lo + min(hi, at.max())))))
    for joint in JOINT_EXTREMA:
        jp, jd = control_points(params, joint, hip_flexion_share=share)
        order[joint] = cyclic_order(jp[:, middle])
        rotation[joint] = template_rotation(order[joint], jp[:, middle], chain, joint)
        for bridge in bridges:
            ep, ed = control_points(bridge.edge, joint, hip_flexion_share=bridge.edge_share)
            jp, jd = bridge.apply(jp, ep), bridge.apply(jd, ed)
        pct[joint] = unwrap_pct(jp)
        deg[joint] = jd
    step_frequency = np.asarray(params["step_frequency_steps_per_s"], dtype=float)
    arm = arm_values(params)
    for bridge in bridges:
        step_frequency = bridge.apply(step_frequency, np.asarray(bridge.edge["step_frequency_steps_per_s"]))
        if arm is not None:
            edge = arm_values(bridge.edge)
            arm = {name: bridge.apply(values, edge[name]) for name, values in arm.items()}
    coordinate = chain.coordinate(speed_hat) if chain is not None else np.zeros_like(grid)
    return GaitPlan(gait, request.legs[gait], request.domains[gait], floor, chain, order, rotation, pct,
                      deg, step_frequency, coordinate, ceiling, arm)


def _bridge(model, request: _Request, gait: str, grid: np.ndarray, at: np.ndarray, floor: float,
            share_chain: ShapeChain) -> Bridge | None:
    """The bridge below ``floor`` (None if no node is held).

    An explicit gait held below ``v_lo`` at a floor above it joins nothing there: held flat.
    """
    held = grid < at
    if not held.any():
        return None
    step = 1e-4 * floor
    edge_speeds = np.array([floor, floor + step])
    edge = _quiet_params(model, request, gait, edge_speeds)
    edge_share = share_chain.hip_flexion_share(edge_speeds / math.sqrt(G_MPS2 * request.legs[gait]))
    if gait == request.used[0] and floor > request.lowest_speed_mps:
        factor = np.zeros(int(held.sum()))
    else:
        factor = (grid[held] - floor) * grid[held] / floor
    return Bridge(held, factor, edge, edge_share, step)


def _top_bridge(model, request: _Request, gait: str, grid: np.ndarray, hi: float,
                share_chain: ShapeChain) -> Bridge | None:
    """Walking (of a walk -> run plan) continued above its domain with its slope there (None if not needed).

    At a constant speed walking has no weight above the band, which ends at the top of its
    domain; while the speed changes, the run weight follows time (`gaitdata.trajectory.transition`)
    and walking keeps some weight for up to half a stride after the speed has passed the band.
    Continued with its slope and then levelling off, ``P(hi) + P'(hi) tau (1 - exp(-(v - hi) / tau))``
    with ``tau = TOP_CONTINUATION_FRACTION x hi``, it joins without a corner (values held flat would
    put a step into the angular velocity there) and stays within ``P'(hi) tau`` of its value at the
    top of the domain, so that control points cannot cross however far the speed goes.
    """
    held = grid > hi
    if gait != "walk" or len(request.used) != 2 or not math.isfinite(hi) or not held.any():
        return None
    step = 1e-4 * hi
    edge_speeds = np.array([hi, hi - step])
    edge = _quiet_params(model, request, gait, edge_speeds)
    edge_share = share_chain.hip_flexion_share(edge_speeds / math.sqrt(G_MPS2 * request.legs[gait]))
    tau = TOP_CONTINUATION_FRACTION * hi
    return Bridge(held, tau * -np.expm1(-(grid[held] - hi) / tau), edge, edge_share, -step)


def _blend_gaits(tables: dict, request: _Request, grid: np.ndarray, transition):
    """Walk/run weight, standing amplitude, and the blended control points in cyclic order.

    Returns
    -------
    run_weight, amplitude : ndarray
        (G,) each.
    order, pct, deg : dict
        Joint -> shared cyclic order, and (K, G) % cycle and deg in that order.
    own : (dict, dict, dict)
        Gait -> joint -> (K, G) each gait's % cycle and unscaled deg in that order (empty for one
        gait), and joint -> the blended deg before the standing amplitude.
    """
    used, grid_lo = request.used, request.lowest_speed_mps
    if transition is not None:
        run_weight = blend_weight((grid - transition[0]) / (transition[1] - transition[0]))
    else:
        run_weight = np.full(grid.shape, 1.0 if used == ("run",) else 0.0)
    first = tables[used[0]]
    order = first.order
    for g in used[1:]:
        for joint in JOINT_EXTREMA:
            if not np.array_equal(tables[g].order[joint], order[joint]):
                raise InputValueError(
                    f"the {request.model_set} walk and run {joint} control points come in different orders "
                    "round the cycle; gait='auto' cannot blend them (choose gait='walk' or 'run')"
                )
    amplitude = np.where(grid < grid_lo, blend_weight(grid / grid_lo), 1.0)
    pct, deg, raw = {}, {}, {}
    own_pct, own_deg = ({g: {} for g in used} for _ in range(2)) if len(used) == 2 else ({}, {})
    for joint in JOINT_EXTREMA:
        stand = STANDING_POSE_DEG[joint]
        if len(used) == 2:
            walk_pct = tables["walk"].pct[joint]
            run_pct = unwrap_pct(tables["run"].pct[joint], walk_pct)
            jp = (1 - run_weight) * walk_pct + run_weight * run_pct
            jd = (1 - run_weight) * tables["walk"].deg[joint] + run_weight * tables["run"].deg[joint]
            for g, gp in (("walk", walk_pct), ("run", run_pct)):
                own_pct[g][joint] = gp[order[joint]]
                own_deg[g][joint] = tables[g].deg[joint][order[joint]]
                check_separation(own_pct[g][joint], joint, grid)
        else:
            jp, jd = first.pct[joint], first.deg[joint]
        raw[joint] = jd[order[joint]]
        jd = stand + amplitude * (jd - stand)
        pct[joint] = jp[order[joint]]
        deg[joint] = jd[order[joint]]
        check_separation(pct[joint], joint, grid)
    return run_weight, amplitude, order, pct, deg, (own_pct, own_deg, raw)


def _stride_frequency(model, request: _Request, tables: dict, grid: np.ndarray,
                      run_weight: np.ndarray) -> tuple[np.ndarray, dict]:
    """Stride frequency (Hz) on the grid: half the blended step frequency, ``f(v_lo) v / v_lo`` below.

    Also each gait's own (same rule below ``v_lo``), for two gaits.
    """
    used, v_lo = request.used, request.lowest_speed_mps
    first = tables[used[0]]
    at_lo = _quiet_params(model, request, used[0], max(v_lo, first.floor_mps))
    stride_lo = 0.5 * float(at_lo["step_frequency_steps_per_s"])

    def with_standing(step):
        stride = np.where(grid < v_lo, stride_lo * grid / v_lo, step / 2.0)
        if not (np.isfinite(stride).all() and (stride[grid > 0] > 0).all()):
            raise InputValueError("the model gives a non-positive step frequency in the requested speed range")
        return stride

    if len(used) == 2:
        step = (1 - run_weight) * tables["walk"].step_frequency + run_weight * tables["run"].step_frequency
        own = {g: with_standing(tables[g].step_frequency) for g in used}
    else:
        step, own = first.step_frequency, {}
    return with_standing(step), own


def _plan_info(request: _Request, transition, templates: TemplateLibrary) -> dict:
    """What a plan reports of itself (``Trajectory.plan``, before the samples add theirs)."""
    return {
        "model_set": request.model_set,
        "population": request.population,
        "gait": request.gait,
        "leg_length_m": dict(request.legs),
        "speed_domains_mps": {g: list(request.domains[g]) for g in request.used},
        "lowest_speed_mps": request.lowest_speed_mps,
        "transition_band_mps": list(transition) if transition else None,
        "gait_rule": (WALK_INTO_RUN_RULE.format(run_lo=transition[1], lo=transition[0])
                      if request.walk_into_run else None),
        "method": request.method,
        "templates": templates.origin if request.method == "template" else None,
        "standing_pose_deg": dict(STANDING_POSE_DEG),
        "standing_rule": _STANDING_RULE,
    }
