"""The planner's approximating shape path: joint angles read from (speed, phase) grids (`ShapeGrid`).

``plan_trajectory(..., shapes="grid")`` (`PlanRequest.shapes`) plans as the default exact path does
(the same speed grid, run weight through the walk -> run band, stride frequency and phase integration,
start and stop shaping, limits, cadence and amplitude factors, checks) and replaces only the
evaluation of the model's shapes at each sample of a varying-speed chunk:

- each gait's right hip, right knee and left shoulder (the left leg and the right shoulder are the
  same curves half a cycle on) are sampled once on a grid of ``SPEED_STEP_MPS`` in speed by
  ``PHASE_CELLS`` cells of the cycle, by the exact evaluator itself (`PlanEvaluator`, the same
  plan, shoulder rule and factor), with each value's slope in phase (a central difference over
  ``1e-6`` cycles);
- a sample's angle is the cubic Hermite in phase of its cell (`hermite.cubic_coefficients` of the two
  nodes' values and slopes), linear in speed between the two speed nodes around it: one look-up of
  24 stored numbers (three joints' four coefficients and their steps to the next speed) per leg;
- samples where both gaits have weight (``0 < run weight < 1``: inside the band and the look-ahead
  window about it), or outside a gait grid's speeds, are evaluated exactly, as are constant-speed
  chunks (whose exact kernel is one periodic cubic per cycle already): the grid never blends two
  gaits, so the band's mix of control points is the planner's own.

Error: at most `TOLERANCE_DEG` (0.05 deg) against the exact path on every joint, asserted in
``tests/runtime/trajectory/test_shape_grid.py`` (a 1 -> 4.5 m/s walk/run profile through the band,
a start from standing and a stop, a 1.154 m child and a 1.80 m adult, the data and the paper's
shoulder rule) and printed by ``benchmarks/varying_routes.py``. Memory: 24 floats per grid cell,
about 6 MB for the adult's 0 - 4.5 m/s (`ShapeGrid.memory_bytes`). The grids of the last
`CACHE_SIZE` (model, options, speed grid) are kept, so a second plan of the same request reads
them without building (building costs about the exact path's time for ``3 x cells`` samples).

Only the template method is gridded: the smootherstep and linear methods have corners (linear) or
are cheap already, and are refused with ``shapes="grid"`` (`check_shapes`).
"""

from __future__ import annotations

import hashlib
from collections import OrderedDict

import numpy as np

from .._checks import check_choice
from ..errors import InputValueError
from .hermite import cubic_coefficients
from .kernels import PlanEvaluator
from .layout import SpeedIndex
from .output import COLUMNS

__all__ = ["SHAPES", "TOLERANCE_DEG", "SPEED_STEP_MPS", "PHASE_CELLS", "CACHE_SIZE", "check_shapes", "ShapeGrid",
           "shape_grid_info"]

#: How the planner evaluates the shapes: exactly at every sample (default) or from the grids of this module.
SHAPES = ("exact", "grid")
#: The grid path's largest difference from the exact path, deg, on every joint (the tests assert it).
TOLERANCE_DEG = 0.05
#: Largest spacing of a grid's speed nodes, m/s (linear interpolation in speed between them).
SPEED_STEP_MPS = 0.01
#: Cells of the cycle per grid speed (cubic Hermite in phase in each).
PHASE_CELLS = 64
#: How many grids (one per model, options and speed grid) are kept for later plans.
CACHE_SIZE = 4
#: Half the span of the central difference that gives a node's slope in phase, cycles.
_SLOPE_STEP_CYCLES = 1e-6
#: Samples evaluated at a time while a grid is built (a few MB of the evaluator's workspace).
_BUILD_SAMPLES = 1 << 16
#: The grid's three curves: (row sampled at phase p, (row at p, row at p + 0.5)) of a (9, n) block.
_CURVES = tuple((COLUMNS.index(right), (COLUMNS.index(right), COLUMNS.index(left)))
                for right, left in (("hip_right_deg", "hip_left_deg"), ("knee_right_deg", "knee_left_deg"),
                                    ("shoulder_left_deg", "shoulder_right_deg")))
#: Stored numbers per cell: three curves' cubic coefficients (a, b, c, d), then their steps to the next speed.
_CELL_FLOATS = 2 * len(_CURVES) * 4

_grids: OrderedDict = OrderedDict()


def check_shapes(shapes, method: str) -> str:
    """Check ``shapes`` (one of `SHAPES`) and that the grid path can honour the plan's ``method``.

    Raises
    ------
    InputValueError
        An unknown value, or ``"grid"`` with a method other than ``"template"``.
    """
    check_choice("shapes", shapes, SHAPES)
    if shapes == "grid" and method != "template":
        raise InputValueError(f"shapes 'grid' samples the template method's shapes, not method {method!r}; "
                              "give method 'template' or shapes 'exact'")
    return shapes


def shape_grid_info() -> dict:
    """What a file planned with ``shapes="grid"`` records: the path, its tolerance (deg) and grid spacing."""
    return {"shapes": "grid", "shapes_tolerance_deg": TOLERANCE_DEG, "shapes_speed_step_mps": SPEED_STEP_MPS,
            "shapes_phase_cells": PHASE_CELLS}


class ShapeGrid:
    """`PlanEvaluator.fill` with the shapes of varying-speed chunks read from grids (see the module docstring).

    Parameters
    ----------
    evaluator : PlanEvaluator
        The exact evaluator of the plan: sampled for the grids, and used where the grid is not.
    model : GaitModel
    request : PlanRequest
        The plan's options: with the model, the shoulder rule and factor and the plan's speed grid
        (its hash), the cache key (the model and templates are kept alive with the grid they keyed).

    Attributes
    ----------
    grids : dict
        Gait (None for a one-gait plan) -> (lowest speed m/s, speed step m/s, speed nodes, (cells, 24) table).
    memory_bytes : int
        The tables' size, bytes.
    """

    def __init__(self, evaluator: PlanEvaluator, model, request):
        self.exact = evaluator
        plan = evaluator.plan
        options = request.grid_options()
        key = (id(model), id(options["templates"]), tuple((name, value) for name, value in options.items()
                                                          if name != "templates"),
               evaluator.shoulder_factor, evaluator.shoulder_rule,
               hashlib.sha1(np.ascontiguousarray(plan.grid_mps).tobytes()).hexdigest())
        entry = _grids.get(key)
        if entry is None:
            entry = _grids[key] = (model, options["templates"], _build(evaluator))
            while len(_grids) > CACHE_SIZE:
                _grids.popitem(last=False)
        _grids.move_to_end(key)
        self.grids = grids = entry[2]
        self.memory_bytes = sum(table.nbytes for *_, table in grids.values())
        self._two_gaits = len(plan.gaits) > 1

    def fill(self, located: SpeedIndex, phase: np.ndarray, block: np.ndarray) -> None:
        """Write the angle rows of ``block`` (9, n) for right-leg phases ``phase`` (cycles), as `PlanEvaluator.fill`."""
        if located.constant or located.speeds is None:
            self.exact.fill(located, phase, block)
            return
        n = phase.size
        speeds = np.broadcast_to(located.speeds, (n,))
        run_weight = np.broadcast_to(located.run_weight, (n,))
        kind = self._kinds(speeds, run_weight)
        cuts = np.flatnonzero(kind[1:] != kind[:-1]) + 1
        for begin, end in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [n]])):
            part = slice(int(begin), int(end))
            if kind[begin] == _EXACT:
                self.exact.fill(SpeedIndex(np.broadcast_to(located.index, (n,))[part],
                                           np.broadcast_to(located.weight, (n,))[part], run_weight[part], False,
                                           speeds[part]), phase[part], block[:, part])
            else:
                _read(self.grids[_GAIT_OF_KIND[kind[begin]] if self._two_gaits else None], speeds[part],
                      phase[part], block[:, part])

    def _kinds(self, speeds: np.ndarray, run_weight: np.ndarray) -> np.ndarray:
        """Per sample: 0 walking grid, 2 running grid (or the one gait's), 1 exact (both gaits, or off the grid)."""
        if self._two_gaits:
            kind = (run_weight > 0.0).astype(np.int8) + (run_weight >= 1.0)
        else:
            kind = np.zeros(speeds.shape, dtype=np.int8)
        for code, gait in ((0, "walk"), (2, "run")) if self._two_gaits else ((0, None),):
            low, step, nodes, _ = self.grids[gait]
            outside = (speeds < low) | (speeds > low + step * (nodes - 1))
            kind[outside & (kind == code)] = _EXACT
        return kind


_EXACT = 1
_GAIT_OF_KIND = {0: "walk", 2: "run"}


def _speed_ranges(evaluator: PlanEvaluator) -> dict:
    """Gait -> (lowest, highest) speed its grid covers, m/s: each gait up to the far end of the band."""
    plan = evaluator.plan
    low, high = float(plan.grid_mps[0]), float(plan.grid_mps[-1])
    band = plan.transition_mps
    if len(plan.gaits) == 1 or band is None:
        return {None: (low, high)}
    ranges = {"walk": (low, min(high, float(band[1]))), "run": (max(low, float(band[0])), high)}
    return {gait: (lo, hi) for gait, (lo, hi) in ranges.items() if hi > lo}


def _build(evaluator: PlanEvaluator) -> dict:
    """Gait -> (lowest speed m/s, speed step m/s, speed nodes, table (cells, 24)) of each gait's grid."""
    grids = {}
    for gait, (low, high) in _speed_ranges(evaluator).items():
        nodes = max(2, int(np.ceil((high - low) / SPEED_STEP_MPS)) + 1)
        speeds = np.linspace(low, high, nodes)
        step = (high - low) / (nodes - 1) if high > low else 1.0
        values, slopes = _sample(evaluator, gait, speeds)
        grids[gait] = (low, step, nodes, _table(values, slopes))
    return grids


def _sample(evaluator: PlanEvaluator, gait, speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The three curves' values (deg) and slopes in phase (deg/cycle) at (speeds, cell starts): (3, S, C) each."""
    phases = np.arange(PHASE_CELLS) / PHASE_CELLS
    offsets = np.array([-_SLOPE_STEP_CYCLES, 0.0, _SLOPE_STEP_CYCLES])
    speed = np.repeat(speeds, offsets.size * PHASE_CELLS)
    phase = np.tile((phases[:, None] + offsets).ravel(), speeds.size)
    weight = None if gait is None else np.full(speed.size, 0.0 if gait == "walk" else 1.0)
    block = np.empty((len(COLUMNS), speed.size))
    for begin in range(0, speed.size, _BUILD_SAMPLES):
        rows = slice(begin, min(begin + _BUILD_SAMPLES, speed.size))
        located = evaluator.locate(speed[rows], None if weight is None else weight[rows])
        evaluator.fill(located, phase[rows], block[:, rows])
    curves = block[[row for row, _ in _CURVES]].reshape(len(_CURVES), speeds.size, PHASE_CELLS, offsets.size)
    return curves[..., 1], (curves[..., 2] - curves[..., 0]) / (2.0 * _SLOPE_STEP_CYCLES)


def _table(values: np.ndarray, slopes: np.ndarray) -> np.ndarray:
    """(S - 1) * C rows of 24: per cell the curves' cubic coefficients at a speed node, then the steps to the next."""
    closed = [np.concatenate([array, array[..., :1]], axis=-1) for array in (values, slopes)]  # periodic
    c1, c2, c3 = cubic_coefficients(closed[0], closed[1], np.full(PHASE_CELLS, 1.0 / PHASE_CELLS))
    coefficients = np.stack([values, c1, c2, c3], axis=-1)           # (3, S, C, 4)
    coefficients = coefficients.transpose(1, 2, 0, 3).reshape(values.shape[1], PHASE_CELLS, -1)  # (S, C, 12)
    table = np.concatenate([coefficients[:-1], coefficients[1:] - coefficients[:-1]], axis=-1)
    return np.ascontiguousarray(table.reshape(-1, _CELL_FLOATS))


def _read(grid: tuple, speeds: np.ndarray, phase: np.ndarray, block: np.ndarray) -> None:
    """The six angle rows of ``block`` from one gait's grid at ``speeds`` (m/s) and right-leg ``phase`` (cycles)."""
    low, step, nodes, table = grid
    position = np.subtract(speeds, low)
    position *= 1.0 / step
    node = position.astype(np.intp)
    np.clip(node, 0, nodes - 2, out=node)
    position -= node
    weight = position[:, None]
    node *= PHASE_CELLS
    half = _CELL_FLOATS // 2
    for side in (0, 1):
        cell = np.add(phase, 0.5 * side)
        cell -= np.floor(cell)
        cell *= PHASE_CELLS
        index = cell.astype(np.intp)
        np.minimum(index, PHASE_CELLS - 1, out=index)
        cell -= index
        index += node
        rows = table.take(index, axis=0)
        coefficients = rows[:, half:] * weight
        coefficients += rows[:, :half]
        c = coefficients.reshape(-1, len(_CURVES), 4)
        tau = cell[:, None]
        value = c[:, :, 3] * tau
        value += c[:, :, 2]
        value *= tau
        value += c[:, :, 1]
        value *= tau
        value += c[:, :, 0]
        for k, (_, targets) in enumerate(_CURVES):
            block[targets[side]] = value[:, k]
