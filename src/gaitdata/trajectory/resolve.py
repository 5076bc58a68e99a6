"""What one `plan_speed_grid` call is asked, resolved against the model, and the checks that refuse what it cannot plan.

`resolve_request` checks the options and finds the gaits a plan uses, their leg lengths, domains
and the lowest speed ``v_lo``; `walk_into_run` lets an explicit run walk below its domain; the
checks raise exactly `GaitModel.params`' errors (and warnings) for the speeds a profile reaches
(`check_call`) before anything is planned.
"""

from __future__ import annotations

import dataclasses
import math
import warnings
from dataclasses import dataclass

import numpy as np

from ..errors import InputValueError, SpeedDomainError
from ..model import TRANSITION_BAND_HAT
from ..parameters import ARM_PARAMETERS, JOINT_EXTREMA
from ..scaling import G_MPS2
from .cycle import METHODS

__all__ = ["GridRequest", "WALK_INTO_RUN_RULE", "resolve_request", "walk_into_run", "check_extrapolation",
           "lowest_moving_speed", "check_explicit_gait_floor", "evaluated_range", "transition_band", "rule_marks",
           "check_call", "used_parameters", "quiet_params", "MAX_EXTRAPOLATION"]

#: With ``extrapolate=True``, the fastest speed planned: this times the top of the fastest gait's
#: domain (gaitdata's bound; beyond it the polynomials are far from any data and are refused).
MAX_EXTRAPOLATION = 1.5


@dataclass(frozen=True)
class GridRequest:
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
    walk_into_run: bool = False   # gait "run": below the running domain the legs walk (`walk_into_run`)


def resolve_request(model, population, gait, model_set, height_cm, leg_length_m, extrapolate, method) -> GridRequest:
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
    return GridRequest(population, gait, model_set, height_cm, leg_length_m, bool(extrapolate), method, used,
                    {g: legs[g] for g in used}, {g: domains[g] for g in used}, v_lo)


#: What an explicit ``gait="run"`` does below the running domain (`walk_into_run`); the plan's notes say it.
WALK_INTO_RUN_RULE = (
    "gait run: below the running model's lowest speed ({run_lo:.4g} m/s for this size; no running was measured "
    "slower) the legs walk, and blend into running over {lo:.4g}-{run_lo:.4g} m/s (the width of the walk -> run "
    "band), so that a start from standing (or a stop) walks its first (last) steps; at and above {run_lo:.4g} m/s "
    "the legs run"
)


def walk_into_run(model, request: GridRequest, v_max: float, lowest_moving: float | None) -> GridRequest:
    """An explicit run that reaches the running domain walks below it (gaitdata's choice; `WALK_INTO_RUN_RULE`).

    A start from standing passes every speed below the running domain, where no running was
    measured: rather than extrapolating the running fits there (which `check_explicit_gait_floor`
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


def check_extrapolation(request: GridRequest, v_max: float) -> None:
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


def lowest_moving_speed(speeds_needed: np.ndarray, intervals: list) -> float | None:
    """The lowest speed > 0 the samples reach, m/s (0.0: every speed just above 0; None: they never move)."""
    candidates = [float(v) for v in speeds_needed if v > 0]
    for a, b in intervals:
        lo, hi = min(a, b), max(a, b)
        if hi > 0:
            candidates.append(lo)  # lo == 0: from (or to) standing, every speed in between
    return min(candidates) if candidates else None


def check_explicit_gait_floor(model, request: GridRequest, lowest_moving: float | None) -> None:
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


def evaluated_range(request: GridRequest, gait: str, transition, lowest_moving: float | None) -> tuple[float, float]:
    """``(floor, ceiling)``, m/s: the speeds a gait is evaluated at; below and above it its values are held.

    Without extrapolation, its domain. With it: an explicit gait from the lowest speed reached (if below
    its domain; never below its bottom / 1.5, `check_explicit_gait_floor`) to any speed (the planner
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


def transition_band(model, request: GridRequest) -> tuple[float, float] | None:
    """The walk -> run blend band (m/s); None for one gait.

    ``gait="auto"``: `GaitModel.transition_band_mps` (ending at the top of walking); an explicit run
    that walks below the running domain (`walk_into_run`): the same width, ending at the bottom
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


def rule_marks(request: GridRequest, transition) -> list:
    """Speeds where a rule changes, m/s: ``v_lo`` first, the band's ends, the gaits' domain ends and floors."""
    marks = [request.lowest_speed_mps] + ([] if transition is None else list(transition))
    for lo, hi in request.domains.values():
        marks += [lo, hi]
    return sorted(set(marks), key=lambda v: (v != request.lowest_speed_mps, v))


def check_call(model, request: GridRequest, grid: np.ndarray, v_max: float, used: frozenset) -> None:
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


def used_parameters(model, request: GridRequest, uses_arm: bool) -> frozenset:
    """The parameters the setpoints are made of (whose warnings concern them).

    The step frequency, every extremum's % cycle and angle (or the ranges a model set gives instead of
    angles), and the arm swing's when the measured arm is used.
    """
    names = {"step_frequency_steps_per_s"}
    for gait in request.used:
        given = set(quiet_params(model, request, gait, request.domains[gait][0]))
        for joint, extrema in JOINT_EXTREMA.items():
            names |= {f"{n}_pct" for n in extrema}
            angles = {f"{n}_deg" for n in extrema}
            ranges = {"hip_range_deg"} if joint == "hip" else {"knee_stance_range_deg", "knee_swing_range_deg"}
            names |= angles if angles <= given else ranges
        if uses_arm:
            names |= set(ARM_PARAMETERS) & given
    return frozenset(names)


def quiet_params(model, request: GridRequest, gait: str, speeds):
    """`GaitModel.params` of one gait at its leg length, extrapolating without a warning.

    The check call has already raised or warned for what the plan asks for.
    """
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        return model.params(speeds, population=request.population, gait=gait, model=request.model_set,
                            height_cm=None, leg_length_m=request.legs[gait], extrapolate=True)
