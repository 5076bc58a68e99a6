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
(`hermite.cubic_coefficients`: C1 in phase) and cubic Hermite in speed between the two nodes about it
(the slopes in speed second-order differences of the nodes; C1 in speed):

- walking (run weight 0) and running (run weight 1) each from their own grid, up to the far end of
  the band;
- inside the band and its look-ahead window (0 < run weight < 1) from a grid of the blend itself,
  also over `BAND_WEIGHTS` run weights (bicubic Hermite in speed and run weight, with the cross
  slope): the band's mix of control points is the planner's own, sampled, not a mix of the two
  gaits' angles (which would move the extrema in time differently);
- exactly where a grid does not reach (a band crossing faster than about 0.7 m/s^2 beyond
  ``BAND_MARGIN_MPS``) and in constant-speed chunks (whose exact kernel is one periodic cubic per
  cycle already: a constant speed plans the same bits either way).

Error against the exact path, asserted in ``tests/runtime/trajectory/test_shape_grid.py`` at 1 kHz
(from standing through the band to the top of the running domain, back and to a stop: the default
adult, the 1.154 m child, a 1.80 m adult, the paper's shoulder rule with scaled arm, cadence and
amplitude):

- angles: at most `TOLERANCE_DEG` (0.05 deg) on every joint (largest 0.003 deg);
- acceleration (second differences at 1 kHz): at most `ACCELERATION_TOLERANCE_DPS2` (500 deg/s^2) on
  every joint, against peaks of 5,000 - 23,500 deg/s^2 (largest 357, the child's shoulder in the
  band). The angular velocity is continuous, and the acceleration but at the phase cells (a cubic's
  second derivative steps there) and the seams between the band's grid and a gait's. Before, linear
  interpolation in speed and run weight made the velocity step at every node: the largest
  difference per person 2,500 - 4,860 deg/s^2 (the knee and hip at a start from standing; the hip
  2,160 in the band), and 64 phase cells left the knee's curvature steps of 1,180;
- `motor_requirements` peaks (fourth-order differences): accelerations within
  `PEAK_ACCELERATION_TOLERANCE_PCT` (1 %) of the exact plan's (largest 0.46 %; before, up to 7.5 %,
  the 1.80 m adult's shoulder), velocities within 0.01 %.

Cost: the adult's 0 - 4.5 m/s grids hold 39 MB in single precision (walk 223 and run 244 speed nodes,
11.5 MB; the band's 66 x 17 speed x run-weight nodes, 27.6 MB; `ShapeGrid.memory_bytes`; 8.1 MB
with 64 cells, 33 run weights and linear interpolation) and take about 0.8 s of CPU to build
(``benchmarks/speed.py`` prints both); the grids of the last `CACHE_SIZE` (model, options, speed
grid) are kept (2: at most ~80 MB for two people's grids), so the next plan of the same request reads them
without building.
Each sample reads 48 numbers per leg (16 per curve: 4 powers of the speed fraction, or the band's 4
Hermite blocks, x 4 powers of the position in the cell) and sums their products with the sample's
monomials (`numpy.einsum`).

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

__all__ = ["SHAPES", "TOLERANCE_DEG", "ACCELERATION_TOLERANCE_DPS2", "PEAK_ACCELERATION_TOLERANCE_PCT",
           "SPEED_STEP_MPS", "PHASE_CELLS", "CACHE_SIZE", "check_shapes", "ShapeGrid",
           "shape_grid_info"]

#: How the planner evaluates the shapes: exactly at every sample (default) or from the grids of this module.
SHAPES = ("exact", "grid")
#: The grid path's largest difference from the exact path, deg, on every joint (the tests assert it).
TOLERANCE_DEG = 0.05
#: The grid path's largest difference from the exact path's acceleration (second differences at 1 kHz), deg/s^2.
ACCELERATION_TOLERANCE_DPS2 = 500.0
#: The largest difference of a joint's peak acceleration (`motor_requirements`) from the exact plan's, %.
PEAK_ACCELERATION_TOLERANCE_PCT = 1.0
#: Largest spacing of a grid's speed nodes, m/s (cubic Hermite in speed between them).
SPEED_STEP_MPS = 0.01
#: Cells of the cycle per grid speed (cubic Hermite in phase in each): 64 left the knee's curvature steps of up to
#: 1,180 deg/s^2 at the cells (the error of a cubic's second derivative falls with the square of the cell).
PHASE_CELLS = 128
#: Run-weight nodes of the band's grid (0 to 1; bicubic in speed and run weight between them): 9 miss where the blend
#: bends (15,000 deg/s^2 off on the hip), 17 keep the acceleration within 240 deg/s^2 of the exact path's.
BAND_WEIGHTS = 17
#: How far beyond the band the band's grid reaches, m/s: the look-ahead window mixes the gaits there too
#: (a speed changing by up to about 0.7 m/s^2 over half a stride); samples beyond it are evaluated exactly.
BAND_MARGIN_MPS = 0.25
#: How many grids (one per model, options and speed grid) are kept for later plans (the adult's 0 - 4.5 m/s: 39 MB
#: each).
CACHE_SIZE = 2
#: Half the span of the central difference that gives a node's slope in phase, cycles.
_SLOPE_STEP_CYCLES = 1e-6
#: Samples read from a grid at a time (measured from 2^12 to 2^16: fastest at 2^15; the arrays are reused part to part).
_READ_SAMPLES = 1 << 15
#: Samples evaluated at a time while a grid is built (a few MB of the evaluator's workspace).
_BUILD_SAMPLES = 1 << 16
#: The grid's three curves: (row sampled at phase p, (row at p, row at p + 0.5)) of a (9, n) block.
_CURVES = tuple((COLUMNS.index(right), (COLUMNS.index(right), COLUMNS.index(left)))
                for right, left in (("hip_right_deg", "hip_left_deg"), ("knee_right_deg", "knee_left_deg"),
                                    ("shoulder_left_deg", "shoulder_right_deg")))
#: Numbers per corner of a cell: the three curves' cubic coefficients (a, b, c, d).
_CURVE_FLOATS = len(_CURVES) * 4
#: Numbers of one curve per table row: 4 blocks (powers of the speed fraction, or the band's Hermite blocks) x 4
#: powers of the position in the phase cell.
_BLOCK_FLOATS = 16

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
    """What a file planned with ``shapes="grid"`` records: the path, its tolerances (deg, deg/s^2), grid spacing."""
    return {"shapes": "grid", "shapes_tolerance_deg": TOLERANCE_DEG,
            "shapes_acceleration_tolerance_dps2": ACCELERATION_TOLERANCE_DPS2, "shapes_speed_step_mps": SPEED_STEP_MPS,
            "shapes_phase_cells": PHASE_CELLS, "shapes_band_run_weights": BAND_WEIGHTS}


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
    table : ndarray, shape (speeds x weights x PHASE_CELLS, 48)
        Per node (speed, run weight, phase cell) and curve, 4 blocks x 4 powers of the position in the
        cell (the cell's cubic a + b tau + c tau^2 + d tau^3, tau 0 - 1): a one-gait grid's blocks are
        the powers 0 - 3 of the fraction in the speed interval starting at the node, the band's the
        value, slope in speed, slope in run weight and cross slope of the node, per node interval
        (`_table`).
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
        cell = _powers(position, work, "tau")
        if self.weights > 1:
            corners = self._band_corners(fraction, run_fraction, cell, work)
        else:   # one corner: the sample's speed interval, its cubic in the fraction t
            corners = [(0, _outer(_powers(fraction, work, "t"), cell, work.get("monomials", (n, _BLOCK_FLOATS))))]
        at = work.get("at", n, np.intp)
        term = work.get("term", (n, self.table.shape[1]))
        values, part = work.get("values", (n, len(_CURVES))), work.get("part", (n, len(_CURVES)))
        for side in (0, 1):
            if side:           # half a cycle on: the cell PHASE_CELLS / 2 further round the cycle
                index += PHASE_CELLS // 2
                index %= PHASE_CELLS
            for k, (step, monomials) in enumerate(corners):
                np.add(index, node, out=at)
                if step:
                    at += step
                # every index lies in the table (nodes clipped to the last interval, cells below PHASE_CELLS)
                self.table.take(at, axis=0, mode="clip", out=term)
                # each curve's value: its 16 numbers of the corner times the 16 monomials, summed
                np.einsum("nck,nk->nc", term.reshape(n, len(_CURVES), _BLOCK_FLOATS), monomials,
                          out=values if k == 0 else part)
                if k:
                    values += part
            for curve, (_, targets) in enumerate(_CURVES):
                block[targets[side]] = values[:, curve]

    def _band_corners(self, fraction: np.ndarray, run_fraction: np.ndarray, cell: np.ndarray,
                      work: Scratch) -> list:
        """The band's four corners (speed and run-weight node about a sample): (node offset, (n, 16) monomials).

        A corner's four blocks (value, slope in speed, in run weight, cross slope: `_table`) weigh by the
        products of the two axes' cubic Hermite basis functions (`_basis`), each times the powers of the
        position in the phase cell.
        """
        n = fraction.size
        speed, weight = _basis(fraction, work, "speed"), _basis(run_fraction, work, "run")
        corners = []
        for speed_side, weight_side in ((0, 0), (0, 1), (1, 0), (1, 1)):
            (value_s, slope_s), (value_w, slope_w) = speed[speed_side], weight[weight_side]
            factors = work.get(f"factors{speed_side}{weight_side}", (4, n))
            for column, (x, y) in enumerate(((value_s, value_w), (slope_s, value_w), (value_s, slope_w),
                                             (slope_s, slope_w))):
                np.multiply(x, y, out=factors[column])
            step = speed_side * self.weights * PHASE_CELLS + weight_side * PHASE_CELLS
            corners.append((step, _outer(factors, cell, work.get(f"monomials{speed_side}{weight_side}",
                                                                    (n, _BLOCK_FLOATS)))))
        return corners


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


def _powers(fraction: np.ndarray, work: Scratch, name: str) -> np.ndarray:
    """(4, n) single-precision powers 0 - 3 of ``fraction``."""
    powers = work.get(f"{name}_powers", (4, fraction.size))
    powers[0] = 1.0
    np.copyto(powers[1], fraction, casting="same_kind")
    np.multiply(powers[1], powers[1], out=powers[2])
    np.multiply(powers[2], powers[1], out=powers[3])
    return powers


def _outer(factors: np.ndarray, powers: np.ndarray, out: np.ndarray) -> np.ndarray:
    """(n, 16) products ``factors[x] * powers[q]`` (each (4, n)) at ``4 x + q``: a corner's monomials."""
    for x, factor in enumerate(factors):   # rows read whole: 1.5x as fast as one einsum or broadcast of (n, 4)s
        np.multiply(powers, factor, out=out[:, 4 * x:4 * x + 4].T)
    return out


def _basis(fraction: np.ndarray, work: Scratch, name: str) -> tuple:
    """The cubic Hermite basis at ``fraction`` (0 - 1): per node (low, high), its value's and slope's weights.

    Slopes are per node interval, as the table's derivative blocks (`_table`).
    """
    n = fraction.size
    square = np.multiply(fraction, fraction, out=work.get(f"{name}_square", n))
    cube = np.multiply(square, fraction, out=work.get(f"{name}_cube", n))
    high = np.multiply(square, 3.0, out=work.get(f"{name}_h01", n))
    high -= cube
    high -= cube                                                   # 3 t^2 - 2 t^3
    low = np.subtract(1.0, high, out=work.get(f"{name}_h00", n))   # 1 - 3 t^2 + 2 t^3
    high_slope = np.subtract(cube, square, out=work.get(f"{name}_h11", n))   # t^3 - t^2
    low_slope = np.subtract(high_slope, square, out=work.get(f"{name}_h10", n))
    low_slope += fraction                                          # t^3 - 2 t^2 + t
    return (low, low_slope), (high, high_slope)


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
        table = _table(values, slopes, (nodes, weights), np.float32)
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


def _table(values: np.ndarray, slopes: np.ndarray, nodes: tuple, dtype) -> np.ndarray:
    """`Grid.table` from the curves' values and slopes (3, P, PHASE_CELLS) at the P nodes in speed (and run weight).

    ``nodes`` is (speed nodes, run-weight nodes). Per node, the cubic coefficients of each phase cell, then
    their derivatives along the speed axis (and the run weight's, and the cross derivative), per node
    interval: second-order differences of the nodes (one-sided at the ends), the slopes of the
    interpolation in speed (and run weight) that keep the angle's derivatives in time continuous.
    """
    closed = [np.concatenate([array, array[..., :1]], axis=-1) for array in (values, slopes)]  # periodic
    c1, c2, c3 = cubic_coefficients(closed[0], closed[1], np.full(PHASE_CELLS, 1.0 / PHASE_CELLS))
    coefficients = np.stack([values, c1, c2, c3], axis=1)            # (3, 4, P, C)
    grid = coefficients.reshape(_CURVE_FLOATS, *nodes, PHASE_CELLS)  # (12, speeds, weights, C)
    blocks = [grid, _node_slopes(grid, 1)]
    if nodes[1] > 1:   # the band: Hermite in both axes, (value, d/ds, d/dw, d2/dsdw) per node
        blocks += [_node_slopes(block, 2) for block in blocks]
    else:              # one gait: per speed interval the cubic in its fraction (the last node's row is never read)
        delta = np.diff(grid, axis=1, append=grid[:, -1:])
        slope, next_slope = blocks[1], np.roll(blocks[1], -1, axis=1)
        blocks += [3.0 * delta - 2.0 * slope - next_slope, slope + next_slope - 2.0 * delta]
    # row per (node, cell): [curve][block][phase power], as the monomials of `Grid._read`
    table = np.stack(blocks).reshape(len(blocks), len(_CURVES), 4, -1)   # (block, curve, power, node x cell)
    return np.ascontiguousarray(np.moveaxis(table, 3, 0).transpose(0, 2, 1, 3).reshape(table.shape[3], -1),
                                dtype=dtype)


def _node_slopes(grid: np.ndarray, axis: int) -> np.ndarray:
    """The derivative of ``grid`` along node ``axis``, per node interval (`numpy.gradient`, second order)."""
    if grid.shape[axis] < 3:
        return np.gradient(grid, axis=axis)
    return np.gradient(grid, axis=axis, edge_order=2)
