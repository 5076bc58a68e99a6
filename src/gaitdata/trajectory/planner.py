"""Everything the planner needs on a grid of speeds (`plan_speed_grid`); rules in the package docstring.

`plan_speed_grid` evaluates `GaitModel.params` once per gait on a grid of speeds covering what a
profile reaches (`_gait_table`), continues each gait below the speed where its values are held
(`Bridge`), and blends walking into running and everything into standing (`_blend_gaits`).
What a call is asked, resolved against the model, and the checks before planning are
`gaitdata.trajectory.resolve`'s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from .._checks import plain
from ..errors import InputValueError
from ..model import TRANSITION_BAND_HAT
from ..parameters import JOINT_EXTREMA
from ..scaling import G_MPS2
from .arm import arm_values, blend_arm
from .control_points import STANDING_POSE_DEG, control_points, cyclic_order
from .cycle import check_separation, template_rotation
from .grid import lerp, speed_grid, unwrap_pct
from .resolve import (
    MAX_EXTRAPOLATION,
    WALK_INTO_RUN_RULE,
    GridRequest,
    check_call,
    check_explicit_gait_floor,
    check_extrapolation,
    evaluated_range,
    lowest_moving_speed,
    quiet_params,
    resolve_request,
    rule_marks,
    transition_band,
    used_parameters,
    walk_into_run,
)
from .shapes import ShapeChain, TemplateLibrary, blend_weight, load_templates

__all__ = ["TRANSITION_BAND_HAT", "MAX_NODE_SPEEDS", "MAX_EXTRAPOLATION", "GaitPlan", "GaitTables", "Bridge",
           "SpeedPlan",
           "plan_speed_grid", "lowest_speed_mps", "lerp"]

#: Walking continued above its domain levels off over this fraction of the domain's top speed
#: (see `_top_bridge`): about 0.2 m/s for the adult.
TOP_CONTINUATION_FRACTION = 0.1
#: Most distinct speeds `plan_speed_grid` keeps as grid nodes (more are covered as one interval).
MAX_NODE_SPEEDS = 4096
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
    request = resolve_request(model, population, gait, model_set, height_cm, leg_length_m, extrapolate, method)
    if templates is not None and not isinstance(templates, TemplateLibrary):
        raise InputValueError(f"templates {plain(templates)} is not a TemplateLibrary; give one "
                              "(e.g. load_templates(model)) or None for the coefficient file's")
    speeds_needed = np.asarray(speeds_needed, dtype=float).ravel()
    intervals = list(intervals)
    v_max = max([float(speeds_needed.max()) if speeds_needed.size else 0.0] + [max(i) for i in intervals])
    lowest_moving = lowest_moving_speed(speeds_needed, intervals)
    request = walk_into_run(model, request, v_max, lowest_moving)
    check_extrapolation(request, v_max)
    check_explicit_gait_floor(model, request, lowest_moving)
    transition = transition_band(model, request)
    marks = rule_marks(request, transition)
    grid = _plan_grid(speeds_needed, intervals, marks)
    check_call(model, request, grid, v_max, used_parameters(model, request, uses_arm))
    if templates is None:
        templates = load_templates(model)
    ranges = {g: evaluated_range(request, g, transition, lowest_moving) for g in request.used}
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
    request = resolve_request(model, population, gait, model_set, height_cm, leg_length_m, extrapolate, method)
    return request.lowest_speed_mps


def _plan_grid(speeds_needed: np.ndarray, intervals: list, marks: list) -> np.ndarray:
    """The speed grid: the distinct speeds needed (at most `MAX_NODE_SPEEDS`), the intervals, the marks."""
    distinct = np.unique(speeds_needed) if speeds_needed.size else np.array([])
    if distinct.size > MAX_NODE_SPEEDS:
        intervals.append((float(distinct[0]), float(distinct[-1])))
        distinct = distinct[[0, -1]]
    return speed_grid(intervals, distinct, marks[0], marks)


def _gait_plan(model, request: GridRequest, gait: str, grid: np.ndarray, templates: TemplateLibrary,
                evaluated: tuple[float, float]) -> GaitPlan:
    """One gait's control points, step frequency and template coordinate on the grid.

    ``evaluated`` is ``(floor, ceiling)`` of `evaluated_range`: below ``floor`` the gait holds
    its values there (the standing rule for walking; the running side of the walk -> run band;
    an explicit running gait, whose moving speeds below it were refused), above ``ceiling`` too
    (walking of a walk -> run plan continued by `_top_bridge`).
    """
    lo, hi = request.domains[gait]
    floor, ceiling = evaluated
    at = np.minimum(np.maximum(grid, floor), ceiling)
    params = quiet_params(model, request, gait, at)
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


def _bridge(model, request: GridRequest, gait: str, grid: np.ndarray, at: np.ndarray, floor: float,
            share_chain: ShapeChain) -> Bridge | None:
    """The bridge below ``floor`` (None if no node is held).

    An explicit gait held below ``v_lo`` at a floor above it joins nothing there: held flat.
    """
    held = grid < at
    if not held.any():
        return None
    step = 1e-4 * floor
    edge_speeds = np.array([floor, floor + step])
    edge = quiet_params(model, request, gait, edge_speeds)
    edge_share = share_chain.hip_flexion_share(edge_speeds / math.sqrt(G_MPS2 * request.legs[gait]))
    if gait == request.used[0] and floor > request.lowest_speed_mps:
        factor = np.zeros(int(held.sum()))
    else:
        factor = (grid[held] - floor) * grid[held] / floor
    return Bridge(held, factor, edge, edge_share, step)


def _top_bridge(model, request: GridRequest, gait: str, grid: np.ndarray, hi: float,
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
    edge = quiet_params(model, request, gait, edge_speeds)
    edge_share = share_chain.hip_flexion_share(edge_speeds / math.sqrt(G_MPS2 * request.legs[gait]))
    tau = TOP_CONTINUATION_FRACTION * hi
    return Bridge(held, tau * -np.expm1(-(grid[held] - hi) / tau), edge, edge_share, -step)


def _blend_gaits(tables: dict, request: GridRequest, grid: np.ndarray, transition):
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


def _stride_frequency(model, request: GridRequest, tables: dict, grid: np.ndarray,
                      run_weight: np.ndarray) -> tuple[np.ndarray, dict]:
    """Stride frequency (Hz) on the grid: half the blended step frequency, ``f(v_lo) v / v_lo`` below.

    Also each gait's own (same rule below ``v_lo``), for two gaits.
    """
    used, v_lo = request.used, request.lowest_speed_mps
    first = tables[used[0]]
    at_lo = quiet_params(model, request, used[0], max(v_lo, first.floor_mps))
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


def _plan_info(request: GridRequest, transition, templates: TemplateLibrary) -> dict:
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
