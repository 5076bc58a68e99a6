"""The planner's approximating shape path: joint angles read from (speed, phase) grids (`ShapeGrid`).

``plan_trajectory(..., shapes="grid")`` (`PlanRequest.shapes`) plans as the default exact path does
(the same speed grid, run weight through the walk -> run band and its look-ahead window, stride
frequency and phase integration, start and stop shaping, limits, cadence and amplitude factors,
checks) and replaces only the evaluation of the model's shapes at the samples of a varying-speed
chunk. Each gait's right hip, right knee and left shoulder (the left leg and the right shoulder are
the same curves half a cycle on) are sampled once, by the exact evaluator itself (`PlanEvaluator`:
the same plan, shoulder rule and factor), at nodes ``SPEED_STEP_MPS`` apart in speed and at the
starts of `PHASE_CELLS` cells of the cycle, with each value's slope in phase (a central difference
over 1e-6 cycles). A sample's angle is then the cubic Hermite in phase of its cell
(`hermite.cubic_coefficients`: C1 in phase), linear in speed between the two nodes about it:

- walking (run weight 0) and running (run weight 1) each from their own grid, up to the far end of
  the band;
- inside the band and its look-ahead window (0 < run weight < 1) from a grid of the blend itself,
  also over `BAND_WEIGHTS` run weights (bilinear in speed and run weight): the band's mix of control
  points is the planner's own, sampled, not a mix of the two gaits' angles (which would move the
  extrema in time differently);
- exactly where a grid does not reach (a band crossing faster than about 0.7 m/s^2 beyond
  ``BAND_MARGIN_MPS``) and in constant-speed chunks (whose exact kernel is one periodic cubic per
  cycle already: a constant speed plans the same bits either way).

Error against the exact path: at most `TOLERANCE_DEG` (0.05 deg) on every joint, asserted in
``tests/runtime/trajectory/test_shape_grid.py`` (from standing through the band to the top of the
running domain, back and to a stop: the default adult, the 1.154 m child, a 1.80 m adult, the
paper's shoulder rule with scaled arm, cadence and amplitude; largest 0.014 deg) and printed by
``benchmarks/varying_routes.py`` (the 1 - 4.5 m/s profile: 0.008 deg). The angular velocity stays
continuous; the acceleration (second differences at 1 kHz) steps at the cells and, in the band, at
the run-weight nodes: on that profile within 600 deg/s^2 of the exact path's outside the band and
1,200 deg/s^2 inside it (peaks 7,000 - 21,000 deg/s^2).

Cost: the adult's 0 - 4.5 m/s grids hold 8.1 MB in single precision (walk 223 and run 244 speed
nodes, 1.4 MB; the band's 66 x 33 speed x run-weight nodes, 6.7 MB; `ShapeGrid.memory_bytes`; the
1.154 m child's 7.7 MB, a 1.80 m adult's 8.3 MB) and take about 0.5 s of CPU to build
(``benchmarks/speed.py`` prints both); the grids of the last `CACHE_SIZE` (model, options, speed grid)
are kept, so the next plan of the same request reads them without building.

Only the template method is gridded: a smootherstep or linear plan with ``shapes="grid"`` is refused
(`check_shapes`); the controller and its table (which read their own table of the exact shapes)
refuse it too.
"""

from __future__ import annotations

import hashlib
import threading
from collections import OrderedDict
from dataclasses import dataclass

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
#: Run-weight nodes of the band's grid (0 to 1; bilinear in speed and run weight between them).
BAND_WEIGHTS = 33
#: How far beyond the band the band's grid reaches, m/s: the look-ahead window mixes the gaits there too
#: (a speed changing by up to about 0.7 m/s^2 over half a stride); samples beyond it are evaluated exactly.
BAND_MARGIN_MPS = 0.25
#: How many grids (one per model, options and speed grid) are kept for later plans (the adult's 0 - 4.5 m/s: 8.1 MB
#: each).
CACHE_SIZE = 4
#: Half the span of the central difference that gives a node's slope in phase, cycles.
_SLOPE_STEP_CYCLES = 1e-6
#: Samples read from a grid at a time: the look-ups (12 numbers a sample) stay in the processor's cache.
_READ_SAMPLES = 1 << 14
#: Samples evaluated at a time while a grid is built (a few MB of the evaluator's workspace).
_BUILD_SAMPLES = 1 << 16
#: The grid's three curves: (row sampled at phase p, (row at p, row at p + 0.5)) of a (9, n) block.
_CURVES = tuple((COLUMNS.index(right), (COLUMNS.index(right), COLUMNS.index(left)))
                for right, left in (("hip_right_deg", "hip_left_deg"), ("knee_right_deg", "knee_left_deg"),
                                    ("shoulder_left_deg", "shoulder_right_deg")))
#: Numbers per corner of a cell: the three curves' cubic coefficients (a, b, c, d).
_CURVE_FLOATS = len(_CURVES) * 4

_grids: OrderedDict = OrderedDict()
_LOCK = threading.Lock()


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
        Gait -> `Grid`: ``"walk"``, ``"run"`` and ``"band"`` (both gaits, by run weight) of a two-gait
        plan, ``None`` of a one-gait plan.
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
        with _LOCK:   # plans in several threads share the cache (a grid is read-only once built)
            entry = _grids.get(key)
            if entry is None:
                entry = _grids[key] = (model, options["templates"], _build(evaluator))
                while len(_grids) > CACHE_SIZE:
                    _grids.popitem(last=False)
            _grids.move_to_end(key)
        self.grids = entry[2]
        self.memory_bytes = sum(grid.table.nbytes for grid in self.grids.values())
        self._two_gaits = len(plan.gaits) > 1
        self._work = Scratch()   # this plan's own: grids are shared, their reads' arrays are not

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
            gait = _KINDS[int(kind[begin])] if self._two_gaits else None
            if gait == "exact":
                self.exact.fill(SpeedIndex(np.broadcast_to(located.index, (n,))[part],
                                           np.broadcast_to(located.weight, (n,))[part], run_weight[part], False,
                                           speeds[part]), phase[part], block[:, part])
            else:
                self.grids[gait].read(speeds[part], run_weight[part], phase[part], block[:, part], self._work)

    def _kinds(self, speeds: np.ndarray, run_weight: np.ndarray) -> np.ndarray:
        """Per sample, the code in `_KINDS` of what gives its angles (a one-gait plan: 0, or 3 off its grid)."""
        if self._two_gaits:
            kind = (run_weight > 0.0).astype(np.int8) + (run_weight >= 1.0)
        else:
            kind = np.zeros(speeds.shape, dtype=np.int8)
        for code, gait in enumerate(_KINDS[:3]) if self._two_gaits else ((0, None),):
            grid = self.grids.get(gait)
            if grid is None:   # a plan whose speeds never reach this gait's side of the band
                kind[kind == code] = _EXACT
            else:
                kind[((speeds < grid.low_mps) | (speeds > grid.high_mps)) & (kind == code)] = _EXACT
        return kind


#: What gives a sample's angles, by code: the walking grid, the band's (0 < run weight < 1), running's, exact.
_KINDS = ("walk", "band", "run", "exact")
_EXACT = _KINDS.index("exact")


@dataclass(frozen=True)
class Grid:
    """One grid of the three curves: nodes in speed (and run weight) and `PHASE_CELLS` cells of the cycle.

    Attributes
    ----------
    low_mps, step_mps : float
        The first speed node and the spacing, m/s.
    speeds : int
        Speed nodes.
    weights : int
        Run-weight nodes from 0 to 1 (1: one gait, no run-weight axis).
    table : ndarray, shape (12, speeds x weights x PHASE_CELLS)
        Per node (speed, run weight, phase cell) the three curves' cubic Hermite coefficients in the
        cell (a + b tau + c tau^2 + d tau^3, tau the position in the cell, 0 - 1): linear in speed between
        nodes (bilinear in speed and run weight in the band).
    """

    low_mps: float
    step_mps: float
    speeds: int
    weights: int
    table: np.ndarray

    @property
    def high_mps(self) -> float:
        """The last speed node, m/s."""
        return self.low_mps + self.step_mps * (self.speeds - 1)

    def read(self, speeds: np.ndarray, run_weight: np.ndarray, phase: np.ndarray, block: np.ndarray,
             work: Scratch) -> None:
        """The six angle rows of ``block`` at ``speeds`` (m/s), run weights and right-leg ``phase`` (cycles).

        In parts of `_READ_SAMPLES`, whose look-ups and coefficients stay in the processor's cache, in
        the arrays of ``work`` (reused from part to part, as the exact kernels reuse theirs).
        """
        for begin in range(0, phase.size, _READ_SAMPLES):
            part = slice(begin, min(begin + _READ_SAMPLES, phase.size))
            self._read(speeds[part], run_weight[part], phase[part], block[:, part], work)

    def _read(self, speeds: np.ndarray, run_weight: np.ndarray, phase: np.ndarray, block: np.ndarray,
              work: Scratch) -> None:
        n = phase.size
        fraction, node = _fractions(speeds, self.low_mps, self.step_mps, self.speeds, work, "speed")
        if self.weights > 1:
            run_fraction, run_node = _fractions(run_weight, 0.0, 1.0 / (self.weights - 1), self.weights, work, "run")
            node *= self.weights
            node += run_node
        node *= PHASE_CELLS
        position = np.floor(phase, out=work.get("phase_floor", n, np.float64))
        np.subtract(phase, position, out=position)
        position *= PHASE_CELLS
        index = work.get("cell", n, np.intp)
        np.copyto(index, position, casting="unsafe")   # truncation: position >= 0
        np.minimum(index, PHASE_CELLS - 1, out=index)
        position -= index
        # the position in the cell (single precision, as the tables); the left leg's, half a cycle on, is the same
        cell = work.get("tau", n)
        np.copyto(cell, position, casting="same_kind")
        at = work.get("at", n, np.intp)
        for side in (0, 1):
            if side:           # half a cycle on: the cell PHASE_CELLS / 2 further round the cycle
                index += PHASE_CELLS // 2
                index %= PHASE_CELLS
            np.add(index, node, out=at)
            # every index lies in the table (nodes clipped to the last interval, cells below PHASE_CELLS): no check
            if self.weights > 1:
                coefficients = self._bilinear(at, fraction, run_fraction, work)
            else:              # linear in speed: low + fraction (high - low)
                coefficients = self.table.take(at, axis=1, mode="clip", out=work.get("low", (_CURVE_FLOATS, n)))
                at += PHASE_CELLS
                high = self.table.take(at, axis=1, mode="clip", out=work.get("high", (_CURVE_FLOATS, n)))
                high -= coefficients
                high *= fraction
                coefficients += high
            value = work.get("value", n)
            for curve, (_, targets) in enumerate(_CURVES):
                a, b, c, d = coefficients[4 * curve:4 * curve + 4]
                np.multiply(d, cell, out=value)
                value += c
                value *= cell
                value += b
                value *= cell
                np.add(value, a, out=block[targets[side]])

    def _bilinear(self, at: np.ndarray, fraction: np.ndarray, run_fraction: np.ndarray, work: Scratch) -> np.ndarray:
        """(12, n) coefficients bilinear in speed and run weight from the four nodes about each sample."""
        shape = (_CURVE_FLOATS, at.size)
        coefficients, term = work.get("low", shape), work.get("high", shape)
        speed_low, weight_low = 1.0 - fraction, 1.0 - run_fraction
        to_next_speed = self.weights * PHASE_CELLS
        corners = ((0, speed_low * weight_low), (PHASE_CELLS, speed_low * run_fraction),
                   (to_next_speed, fraction * weight_low), (to_next_speed + PHASE_CELLS, fraction * run_fraction))
        for k, (step, share) in enumerate(corners):
            corner = self.table.take(at + step if step else at, axis=1, mode="clip", out=term if k else coefficients)
            corner *= share
            if k:
                coefficients += term
        return coefficients


class Scratch:
    """Arrays the grid reads of one plan write into, by name, reused from part to part (`Grid.read`)."""

    def __init__(self) -> None:
        self._arrays: dict = {}

    def get(self, name: str, shape, dtype=np.float32) -> np.ndarray:
        """A C-contiguous array of ``shape`` (an int or a tuple) and ``dtype`` (contents undefined)."""
        size = int(np.prod(shape))
        array = self._arrays.get((name, dtype))
        if array is None or array.size < size:
            array = self._arrays[name, dtype] = np.empty(max(size, _READ_SAMPLES), dtype=dtype)
        return array[:size].reshape(shape)


def _fractions(values: np.ndarray, low: float, step: float, nodes: int, work: Scratch,
               name: str) -> tuple[np.ndarray, np.ndarray]:
    """Each value's interval (0 .. nodes - 2) of the uniform nodes ``low + k step`` and its fraction in it."""
    position = np.subtract(values, low, out=work.get(f"{name}_position", values.size, np.float64))
    position *= 1.0 / step
    node = work.get(f"{name}_node", values.size, np.intp)
    np.copyto(node, position, casting="unsafe")   # truncation toward 0, clipped next
    np.clip(node, 0, nodes - 2, out=node)
    position -= node
    fraction = work.get(f"{name}_fraction", values.size)
    np.copyto(fraction, position, casting="same_kind")
    return fraction, node


def _speed_ranges(evaluator: PlanEvaluator) -> dict:
    """Gait -> (lowest, highest) speed its grid covers, m/s: each gait to the band's far end, the band's about it."""
    plan = evaluator.plan
    low, high = float(plan.grid_mps[0]), float(plan.grid_mps[-1])
    band = plan.transition_mps
    if len(plan.gaits) == 1 or band is None:
        return {None: (low, high)}
    ranges = {"walk": (low, min(high, float(band[1]))), "run": (max(low, float(band[0])), high),
              "band": (max(low, float(band[0]) - BAND_MARGIN_MPS), min(high, float(band[1]) + BAND_MARGIN_MPS))}
    return {gait: (lo, hi) for gait, (lo, hi) in ranges.items() if hi > lo}


def _build(evaluator: PlanEvaluator) -> dict:
    """Gait -> `Grid` of each gait (and of the band) the plan reaches."""
    grids = {}
    for gait, (low, high) in _speed_ranges(evaluator).items():
        nodes = max(2, int(np.ceil((high - low) / SPEED_STEP_MPS)) + 1)
        speeds = np.linspace(low, high, nodes)
        weights = BAND_WEIGHTS if gait == "band" else 1
        if gait is None:
            run_weight = None
        elif weights > 1:
            speeds, run_weight = (grid.ravel() for grid in np.meshgrid(speeds, np.linspace(0.0, 1.0, weights),
                                                                       indexing="ij"))
        else:
            run_weight = np.full(nodes, 0.0 if gait == "walk" else 1.0)
        values, slopes = _sample(evaluator, speeds, run_weight)
        # in single precision (a 70 deg angle rounds to 4e-6 deg, far below the tolerance): half the memory and
        # twice the numbers per vector instruction of the reads
        table = _table(values, slopes, np.float32)
        grids[gait] = Grid(low, (high - low) / (nodes - 1), nodes, weights, table)
    return grids


def _sample(evaluator: PlanEvaluator, speeds: np.ndarray, run_weight) -> tuple[np.ndarray, np.ndarray]:
    """The three curves' values (deg) and slopes in phase (deg/cycle) at the cell starts: (3, P, PHASE_CELLS) each.

    ``speeds`` (m/s) and ``run_weight`` (or None: the plan's own) are the (P,) points.
    """
    phases = np.arange(PHASE_CELLS) / PHASE_CELLS
    offsets = np.array([0.0, -_SLOPE_STEP_CYCLES, _SLOPE_STEP_CYCLES])
    repeat = offsets.size * PHASE_CELLS
    speed = np.repeat(speeds, repeat)
    weight = None if run_weight is None else np.repeat(run_weight, repeat)
    phase = np.tile((phases[:, None] + offsets).ravel(), speeds.size)
    block = np.empty((len(COLUMNS), speed.size))
    for begin in range(0, speed.size, _BUILD_SAMPLES):
        rows = slice(begin, min(begin + _BUILD_SAMPLES, speed.size))
        located = evaluator.locate(speed[rows], None if weight is None else weight[rows])
        evaluator.fill(located, phase[rows], block[:, rows])
    curves = block[[row for row, _ in _CURVES]].reshape(len(_CURVES), speeds.size, PHASE_CELLS, offsets.size)
    return curves[..., 0], (curves[..., 2] - curves[..., 1]) / (2.0 * _SLOPE_STEP_CYCLES)


def _table(values: np.ndarray, slopes: np.ndarray, dtype) -> np.ndarray:
    """`Grid.table` from the curves' values and slopes (3, P, PHASE_CELLS) at the P nodes in speed (and run weight)."""
    closed = [np.concatenate([array, array[..., :1]], axis=-1) for array in (values, slopes)]  # periodic
    c1, c2, c3 = cubic_coefficients(closed[0], closed[1], np.full(PHASE_CELLS, 1.0 / PHASE_CELLS))
    coefficients = np.stack([values, c1, c2, c3], axis=-1)           # (3, P, C, 4)
    return np.ascontiguousarray(np.moveaxis(coefficients, (0, 3), (0, 1)).reshape(_CURVE_FLOATS, -1), dtype=dtype)
