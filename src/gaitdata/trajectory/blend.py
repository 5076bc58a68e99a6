"""The walk -> run blend as parameters: what `GaitModel.params` gives inside the band (`blend_parameters`).

Inside the band of `gaitdata.model.GaitModel.transition_band_mps` the planner does not move the
legs as walking or as running but as their blend (`gaitdata.trajectory.planner`): control points
by name, stride frequency and arm swing mixed with the run weight ``w``
(`gaitdata.trajectory.shapes.blend_weight`). So that
a value printed at such a speed is the motion planned there, the blend is read from a plan made
at exactly those speeds (one definition of the blend, the planner's): every control point
(``<extremum>_deg`` and ``_pct``), the step frequency (twice the planned stride frequency) and
the arm swing. Quantities the planner does not move (step length, published fallbacks) are the
two gaits' values mixed with the same weight, running held at the bottom of its domain below it,
as the planner holds its control points; derived ranges are recomputed from the blended points.
Prediction intervals: the value +- the two gaits' half widths mixed with the same weight.
"""

from __future__ import annotations

import numpy as np

from ..parameters import ARM_PARAMETERS, JOINT_EXTREMA
from ..results import GaitParameters
from .planner import MAX_NODE_SPEEDS, plan_speed_grid

__all__ = ["blend_parameters", "merge_blend"]


def _planned(model, speeds: np.ndarray, **options) -> dict:
    """Name -> (n,) planned values at ``speeds`` (control points, step frequency, arm) and ``run_weight``."""
    out: dict = {}
    for start in range(0, speeds.size, MAX_NODE_SPEEDS):
        part = speeds[start:start + MAX_NODE_SPEEDS]
        plan = plan_speed_grid(model, part, **options)
        nodes = np.searchsorted(plan.grid_mps, part)
        columns = {"run_weight": plan.run_weight[nodes],
                   "step_frequency_steps_per_s": 2.0 * plan.stride_frequency_hz[nodes]}
        for joint, names in JOINT_EXTREMA.items():
            order = np.asarray(plan.order[joint])
            for field, table in (("pct", plan.pct[joint]), ("deg", plan.raw_deg[joint])):
                canonical = np.empty((len(names), nodes.size))
                canonical[order] = table[:, nodes]
                columns.update({f"{name}_{field}": canonical[k] for k, name in enumerate(names)})
        columns.update({name: values[nodes] for name, values in plan.arm.items()})
        for name, values in columns.items():
            out.setdefault(name, []).append(values)
    return {name: np.concatenate(parts) for name, parts in out.items()}


def _near(values: np.ndarray, reference) -> np.ndarray:
    """% cycle values moved by whole cycles next to ``reference`` (the walking value's convention)."""
    if reference is None:
        return values
    return values - 100.0 * np.round((values - np.asarray(reference, dtype=float)) / 100.0)


def blend_parameters(model, walk: GaitParameters, run: GaitParameters, *, population: str, model_set: str,
                     leg_length_m: float, scalar: bool) -> GaitParameters:
    """The planner's walk -> run blend at the speeds of ``walk`` (all inside the band).

    Parameters
    ----------
    model : GaitModel
    walk, run : GaitParameters
        Array results of each gait at those speeds (running held at the bottom of its domain).
    population, model_set : str
    leg_length_m : float
        Leg length of both gaits, m.
    scalar : bool
        Return plain floats (one speed).

    Returns
    -------
    GaitParameters
        ``gait`` ``"walk+run"``, ``run_weight`` (``blend_run_weight``) the planner's weight.
    """
    speeds = np.asarray(walk.speed_mps, dtype=float)
    planned = _planned(model, speeds, population=population, gait="auto", model_set=model_set,
                       leg_length_m=leg_length_m)
    weight = planned.pop("run_weight")
    values, units, provenance = {}, dict(run.units), dict(run.provenance)
    units.update(walk.units)
    for name, value in walk.data.items():
        if provenance.get(name) == "derived" or walk.provenance.get(name) == "derived":
            continue  # recomputed below from the blended values
        if name in planned:
            values[name] = _near(planned[name], value) if name.endswith("_pct") else planned[name]
            how = "the planner's blend"
        elif name in run.data:
            values[name] = (1.0 - weight) * np.asarray(value, dtype=float) + weight * np.asarray(run[name], dtype=float)
            how = "walk and run mixed by the run weight"
        else:
            values[name] = np.asarray(value, dtype=float)
            how = "walking's (running has none)"
        provenance[name] = f"{how}: walk {walk.provenance[name]}; run {run.provenance.get(name, 'none')}"
    for name in (n for n in planned if n not in values and n in ARM_PARAMETERS + _control_point_names()):
        values[name] = planned[name]
        units.setdefault(name, run.units.get(name, "deg" if name.endswith("_deg") else "%cycle"))
        provenance[name] = "the planner's blend (derived from the gaits' control points)"
    model._add_derived(values, units, provenance, model_set)
    overrides = _blended_intervals(walk, run, values, weight)
    extrapolated = np.asarray(walk.extrapolated) | np.asarray(run.extrapolated)
    outside = dict(run.outside_data)
    outside.update(walk.outside_data)
    if scalar:
        values = {k: float(np.asarray(v).ravel()[0]) for k, v in values.items()}
        overrides = {k: (None, float(lo[0]), float(hi[0])) for k, (_, lo, hi) in overrides.items()}
        return GaitParameters(values, float(speeds[0]), "walk+run", population, model_set, leg_length_m, units,
                              provenance, bool(extrapolated.ravel()[0]), (), outside, float(weight[0]), overrides)
    overrides = {k: (None, lo, hi) for k, (_, lo, hi) in overrides.items()}
    return GaitParameters(values, speeds, np.full(speeds.shape, "walk+run"), population, model_set, leg_length_m,
                          units, provenance, extrapolated, (), outside, weight, overrides)


def _control_point_names() -> tuple:
    return tuple(f"{name}_{field}" for names in JOINT_EXTREMA.values() for name in names for field in ("deg", "pct"))


def _blended_intervals(walk: GaitParameters, run: GaitParameters, values: dict, weight: np.ndarray) -> dict:
    """Name -> (None, low, high): the blended value +- the gaits' half widths mixed by the run weight."""
    out = {}
    walk_bands, run_bands = walk.prediction_intervals, run.prediction_intervals
    for name in walk_bands.keys() & run_bands.keys() & values.keys():
        half = ((1.0 - weight) * (np.asarray(walk_bands[name][1]) - np.asarray(walk_bands[name][0]))
                + weight * (np.asarray(run_bands[name][1]) - np.asarray(run_bands[name][0]))) / 2.0
        centre = np.asarray(values[name], dtype=float)
        out[name] = (None, centre - half, centre + half)
    return out


def merge_blend(result: GaitParameters, blend: GaitParameters, inside: np.ndarray) -> GaitParameters:
    """An array result with the speeds ``inside`` the band replaced by ``blend`` (values, gait, weights, intervals)."""
    n = inside.size
    values = {}
    for name in result.data.keys() | blend.data.keys():
        column = np.array(result.data[name], dtype=float) if name in result.data else np.full(n, np.nan)
        if name in blend.data:
            column[inside] = blend.data[name]
        values[name] = column
    units = dict(result.units, **blend.units)
    provenance = dict(result.provenance)
    for name, text in blend.provenance.items():
        provenance[name] = text if name not in provenance else f"{provenance[name]}; in the walk -> run band: {text}"
    gait = np.array(result.gait, dtype=object)
    gait[inside] = "walk+run"
    weight = np.array(result.run_weight, dtype=float)
    weight[inside] = blend.run_weight
    extrapolated = np.array(result.extrapolated, dtype=bool)
    extrapolated[inside] |= np.asarray(blend.extrapolated, dtype=bool)
    overrides = {name: (inside, low, high) for name, (_, low, high) in blend._interval_overrides.items()}
    return GaitParameters(values, result.speed_mps, gait.astype(str), result.population, result.model_set,
                          result.leg_length_m, units, provenance, extrapolated, result._intervals,
                          dict(result.outside_data, **blend.outside_data), weight, overrides)
