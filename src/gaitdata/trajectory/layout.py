"""A `SpeedPlan` laid out for per-sample evaluation: flat arrays on the speed grid, and a workspace.

The kernels (`gaitdata.trajectory.kernels`) interpolate in speed per sample as a cubic in the
weight at a flat index ``node * K + segment`` (`Interpolant`), take shape coefficients from flat
tables (`ShapeLayout`), and write every intermediate result into arrays they reuse from chunk to
chunk (`Workspace`), so that an hour of setpoints allocates no temporaries per operation.

The values a sample needs at one index are fused into one table (`FusedInterpolant`: a joint's
first control point and segment offsets at the grid interval, its segment's level and rise at
the segment's flat index; both gaits' in the walk -> run band, `JointLookup`; a shape piece's
coefficients and their steps along the template chain, `ShapeLayout.fused`), so that one
look-up per sample gives them all: the same numbers, computed in the same order.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputValueError
from .hermite import centred_slopes, cubic_coefficients
from .shapes import SEGMENT_POINTS, frac

__all__ = ["PIECES", "SpeedIndex", "Chunk", "Interpolant", "FusedInterpolant", "JointLayout",
           "JointLookup", "TwoSegments", "ShapeLayout", "Workspace", "gait_runs", "JointTables", "ShapeTables"]

#: Cubic pieces per segment shape.
PIECES = SEGMENT_POINTS - 1


@dataclass(frozen=True)
class SpeedIndex:
    """Where the samples of a chunk lie on a plan's speed grid.

    Attributes
    ----------
    index : int or ndarray of int
        Grid interval of each sample (a scalar when the speed is constant over the chunk).
    weight : float or ndarray
        Fraction of the way through that interval.
    run_weight : float or ndarray
        Weight of running in the walk -> run blend.
    constant : bool
        Whether every sample of the chunk has the same speed.
    speeds : ndarray or None
        The samples' speeds, m/s (for a varying chunk).
    """

    index: int | np.ndarray
    weight: float | np.ndarray
    run_weight: float | np.ndarray
    constant: bool
    speeds: np.ndarray | None = None


@dataclass(frozen=True)
class Chunk:
    """What the joints of one varying-speed chunk share (`gaitdata.trajectory.kernels`)."""

    index: np.ndarray      # (n,) grid interval
    weight: np.ndarray     # (n,) weight in it
    coords: dict           # gait -> ((n,) template k, (n,) weight to k + 1)
    runs: list             # (slice, gait or None, run weight or None): see `gait_runs`
    amplitude: np.ndarray | None = None   # (n,) standing amplitude, None where it is 1 throughout

    def part(self, part: slice, gait, run_weight) -> "Chunk":
        """The samples ``part`` as a chunk of one run."""
        coords = {g: (k[part], w[part]) for g, (k, w) in self.coords.items()}
        count = part.stop - part.start
        amplitude = None if self.amplitude is None else self.amplitude[part]
        return Chunk(self.index[part], self.weight[part], coords, [(slice(0, count), gait, run_weight)],
                     amplitude)


@dataclass(frozen=True)
class Interpolant:
    """A table on the speed grid, flattened node-major ((G, K) -> G * K), and its interpolation in speed.

    Linear (``low + w * c1``) without a grid; with one, the C1 cubic in speed
    (`gaitdata.trajectory.hermite.centred_slopes`), ``low + w (c1 + w (c2 + w c3))``: a value's slope in speed
    is then continuous across the nodes, so that a sample whose speed changes crosses a node
    without a step in the joint's angular velocity.

    Attributes
    ----------
    low : ndarray
        Values at the nodes.
    c1, c2, c3 : ndarray or None
        Polynomial coefficients in the fraction ``w`` of the way to the next node (0 at the last
        node); ``c2``, ``c3`` None for a linear interpolant, whose ``c1`` is the step to the next node.
    """

    low: np.ndarray
    c1: np.ndarray
    c2: np.ndarray | None = None
    c3: np.ndarray | None = None

    @property
    def slope(self) -> np.ndarray:
        """Value at the next node minus this one (the linear coefficient of a linear interpolant)."""
        return self.c1

    @classmethod
    def of(cls, table: np.ndarray, grid: np.ndarray | None = None, breaks=()) -> "Interpolant":
        """From (K, G) or (G,) values at the G nodes; cubic in speed if the (G,) ``grid`` (m/s) is given.

        ``breaks``: node indices where the values' curvature may step (`centred_slopes`).
        """
        values = np.atleast_2d(np.asarray(table, dtype=float))
        if grid is None or values.shape[1] < 3:
            by_node = np.ascontiguousarray(values.T)      # (G, K)
            slope = np.zeros_like(by_node)
            # The same subtraction `lerp` makes per sample, done once per node.
            slope[:-1] = by_node[1:] - by_node[:-1]
            return cls(by_node.ravel(), slope.ravel())
        grid = np.asarray(grid, dtype=float)
        coefficients = cubic_coefficients(values, centred_slopes(grid, values, breaks), np.diff(grid))
        flat = []
        for c in coefficients:
            padded = np.zeros_like(values)
            padded[:, :-1] = c
            flat.append(np.ascontiguousarray(padded.T).ravel())
        return cls(np.ascontiguousarray(values.T).ravel(), *flat)

    def at(self, flat, weight, out: np.ndarray, scratch: np.ndarray) -> np.ndarray:
        """The value at flat indices ``node * K + column`` and fractions ``weight``, into ``out``."""
        if self.c2 is None or self.c3 is None:
            self.c1.take(flat, out=out, mode="clip")  # every index lies in the table
            out *= weight
        else:
            self.c3.take(flat, out=out, mode="clip")
            out *= weight
            out += self.c2.take(flat, out=scratch, mode="clip")
            out *= weight
            out += self.c1.take(flat, out=scratch, mode="clip")
            out *= weight
        out += self.low.take(flat, out=scratch, mode="clip")
        return out


class FusedInterpolant:
    """Interpolants on one flat index fused: one look-up gives every value of a sample.

    ``table[r * V + v, f]`` is coefficient ``r`` (``low, c1, c2, c3``; ``low, c1`` when linear) of
    value ``v`` at flat index ``f``. `at` takes the column of every sample at once and evaluates every
    value as `Interpolant.at` does, in the same order of operations (the same numbers), on rows
    of the samples (contiguous, so that each operation runs over all values in one pass).

    Parameters
    ----------
    parts : sequence of Interpolant
        Of one length (the same flat index), all linear or all cubic.
    """

    def __init__(self, parts):
        kinds = {part.c3 is not None for part in parts}
        if len(kinds) != 1:
            raise ValueError("a fused table holds interpolants of one kind (linear or cubic)")
        terms = ("low", "c1", "c2", "c3") if kinds.pop() else ("low", "c1")
        self.table = np.ascontiguousarray([getattr(part, term) for term in terms for part in parts])
        self.terms, self.values = len(terms), len(parts)

    @classmethod
    def over(cls, table: np.ndarray, terms: int, values: int) -> "FusedInterpolant":
        """One over an existing (``terms`` x ``values``, F) table, laid out as above (not copied)."""
        fused = cls.__new__(cls)
        fused.table, fused.terms, fused.values = table, terms, values
        return fused

    def at(self, flat, weight, work: "Workspace", name: str) -> np.ndarray:
        """Every value at flat indices ``flat`` (n,) or (T, n) and fractions ``weight`` (n,): (V, n) or (V, T, n).

        (T, n) indices are T evaluations of the same samples (a joint's targets), whose fractions
        broadcast over them.
        """
        shape = flat.shape
        block = work.block(name, (self.terms * self.values,) + shape)
        self.table.take(flat, axis=1, out=block, mode="clip")  # every index lies in the table
        rows = block.reshape((self.terms, self.values) + shape)
        out = rows[-1]                     # Horner in place: c3 w, + c2, x w, + c1, x w (or c1 w), + low
        out *= weight
        for term in range(self.terms - 2, 0, -1):
            out += rows[term]
            out *= weight
        out += rows[0]
        return out


@dataclass(frozen=True)
class JointLayout:
    """One joint's segment geometry on the grid (K segments in cyclic order), in cycles and deg.

    Attributes
    ----------
    count : int
        K, the control points (and segments) round the cycle.
    first : Interpolant
        Phase of the first control point, cycles.
    offsets : tuple of Interpolant
        Where segments 1 .. K - 1 start, cycles after the first control point.
    start : Interpolant
        (G, K) where each segment starts, cycles after the first control point.
    piece_width : Interpolant
        (G, K) segment length / `PIECES`, cycles.
    level, rise : Interpolant
        (G, K) angle at the segment's start and its change over the segment, deg.
    """

    count: int
    first: Interpolant
    offsets: tuple
    start: Interpolant
    piece_width: Interpolant
    level: Interpolant
    rise: Interpolant

    @classmethod
    def of(cls, pct: np.ndarray, deg: np.ndarray, joint: str, grid: np.ndarray | None = None,
           breaks=()) -> "JointLayout":
        """From (K, G) control points in cyclic order (% cycle unwrapped along speed, and deg).

        With the (G,) speed ``grid`` (m/s) every table is cubic in speed (`Interpolant`), with
        curvature steps allowed at the node indices ``breaks``.
        """
        relative = (pct[1:] - pct[0]) * 0.01
        offsets = frac(relative)
        # Interpolating the wrapped offsets between two nodes is exact only if no offset wraps
        # between them (two control points would have to meet; `check_separation` refuses that).
        turns = relative - offsets
        if turns.shape[1] > 1 and (np.abs(np.diff(turns, axis=1)) > 0.5).any():
            raise InputValueError(f"{joint} control points change their order round the cycle between "
                                  "two speeds; the planner needs them in a fixed order")
        ones = np.ones((1, pct.shape[1]))
        bounds = np.concatenate([0.0 * ones, offsets, ones])
        def of(table):
            return Interpolant.of(table, grid, breaks)

        return cls(pct.shape[0], of(pct[0] * 0.01), tuple(of(row) for row in offsets), of(bounds[:-1]),
                   of(np.diff(bounds, axis=0) / PIECES), of(deg), of(np.roll(deg, -1, axis=0) - deg))


class JointLookup:
    """A joint's per-sample geometry from fused tables: one gait's, or both mixed by the samples' run weight.

    ``bounds_at`` gives the first control point and the segment offsets at the grid interval (one
    look-up per sample), ``segment_at`` a segment's level and rise (one look-up). Mixed (``run_weight``
    given): both gaits' values come from one look-up and are mixed, ``(1 - w) walk + w run``, computed
    as ``walk + w (run - walk)``.
    """

    def __init__(self, count: int, bounds: FusedInterpolant, segment: FusedInterpolant, run_weight=None):
        self.count, self.bounds, self.segment, self.run_weight = count, bounds, segment, run_weight

    @classmethod
    def of(cls, tables: JointLayout) -> "JointLookup":
        """One gait's lookup from its `JointLayout`."""
        return cls(tables.count, FusedInterpolant((tables.first, *tables.offsets)),
                   FusedInterpolant((tables.level, tables.rise)))

    @classmethod
    def mixed(cls, walk: JointLayout, run: JointLayout) -> "JointLookup":
        """Both gaits' tables fused (walking's values first), for `with_run_weight`."""
        return cls(walk.count, FusedInterpolant((walk.first, *walk.offsets, run.first, *run.offsets)),
                   FusedInterpolant((walk.level, walk.rise, run.level, run.rise)))

    def with_run_weight(self, run_weight: np.ndarray) -> "JointLookup":
        """The mixed lookup for samples of these run weights (n,)."""
        return JointLookup(self.count, self.bounds, self.segment, run_weight)

    def bounds_at(self, index, weight, work: "Workspace") -> np.ndarray:
        """(K, n): the first control point's phase, then the offsets of segments 1 .. K - 1 (cycles)."""
        return self._mix(self.bounds.at(index, weight, work, "bounds"))

    def segment_at(self, flat, weight, work: "Workspace", name: str) -> np.ndarray:
        """(2, n): the level and the rise (deg) of each sample's segment (flat index ``node * K + segment``)."""
        return self._mix(self.segment.at(flat, weight, work, name))

    def _mix(self, values: np.ndarray) -> np.ndarray:
        if self.run_weight is None:
            return values
        half = values.shape[0] // 2
        walk, run = values[:half], values[half:]
        run -= walk
        run *= self.run_weight
        walk += run
        return walk


@dataclass(frozen=True)
class ShapeLayout:
    """One gait's cubic shape pieces for one joint, rotated to the target segments, flattened.

    ``pieces[r][(k * K + segment) * (PIECES + 1) + j]`` is coefficient ``r`` (of ``1, tau, tau^2,
    tau^3``) of piece ``j`` of the segment's shape in template ``k``; ``steps[r]`` the difference
    to template ``k + 1`` (the blend along the chain). Piece ``PIECES`` of each segment is the
    constant 1 (``u(1)``), so that ``s = 1`` needs no clipping of the piece number. ``fused`` holds
    the same numbers as rows (``pieces``, then, with more than one template, ``steps``, 0 for the
    last template), so that one look-up takes every coefficient of a sample.

    Attributes
    ----------
    templates : int
        Templates in the chain.
    stride : int
        Entries per template, ``K * (PIECES + 1)``.
    pieces, steps : tuple of ndarray
    fused : ndarray
        (4 or 8, templates x stride).
    """

    templates: int
    stride: int
    pieces: tuple
    steps: tuple
    fused: np.ndarray | None = None

    @classmethod
    def of(cls, coefficients: np.ndarray, rotation: int) -> "ShapeLayout":
        """From `ShapeChain.coefficients` (4, n_templates, K, PIECES) of one joint and its rotation."""
        rotated = np.roll(coefficients, -rotation, axis=2)  # target segment i <- template segment i + r
        end = np.zeros(rotated.shape[:3] + (1,))
        end[0] = 1.0
        padded = np.concatenate([rotated, end], axis=3)
        templates, count = padded.shape[1:3]
        steps = padded[:, 1:] - padded[:, :-1]
        flat = [tuple(np.ascontiguousarray(row).ravel() for row in table) for table in (padded, steps)]
        # the four coefficients of each entry, then (more than one template) their steps (0 after the last)
        rows = flat[0] + (tuple(np.append(row, np.zeros(count * (PIECES + 1))) for row in flat[1])
                          if templates > 1 else ())
        return cls(templates, count * (PIECES + 1), flat[0], flat[1], np.ascontiguousarray(rows))


class Workspace:
    """Named arrays the kernels write into, reused from chunk to chunk.

    ``workspace.floats("rel", n)`` is the first ``n`` values of a float array kept under that name
    (made, or enlarged, when first asked for); ``ints`` and ``flags`` likewise (int64, bool).
    """

    def __init__(self) -> None:
        self._arrays: dict[tuple[str, str], np.ndarray] = {}
        self._views: dict[tuple[str, str, int | tuple], np.ndarray] = {}  # the first n of each, as asked for
        self._counting = np.arange(0)

    def _array(self, name: str, kind: str, shape: int | tuple) -> np.ndarray:
        view = self._views.get((name, kind, shape))
        if view is not None:
            return view
        size = math.prod(shape) if isinstance(shape, tuple) else shape
        array = self._arrays.get((name, kind))
        if array is None or array.size < size:
            array = np.empty(size, dtype=kind)
            self._arrays[(name, kind)] = array
            self._views = {key: v for key, v in self._views.items() if key[:2] != (name, kind)}
        if len(self._views) > 4096:  # many chunk lengths (a stream read in odd sizes): start over
            self._views.clear()
        view = array[:size].reshape(shape) if isinstance(shape, tuple) else array[:size]
        self._views[(name, kind, shape)] = view
        return view

    def floats(self, name: str, n: int | tuple) -> np.ndarray:
        """A float64 array of length ``n``, or C-contiguous of shape ``n`` if a tuple (contents undefined)."""
        return self._array(name, "float64", n)

    def block(self, name: str, shape: tuple) -> np.ndarray:
        """A C-contiguous float64 array of this shape (contents undefined)."""
        return self._array(name, "float64", tuple(shape))

    def ints(self, name: str, n: int | tuple) -> np.ndarray:
        """An int64 array of length (or shape) ``n`` (contents undefined)."""
        return self._array(name, "int64", n)

    def flags(self, name: str, n: int | tuple) -> np.ndarray:
        """A bool array of length (or shape) ``n`` (contents undefined)."""
        return self._array(name, "bool", n)

    def counting(self, n: int) -> np.ndarray:
        """``0, 1, ..., n - 1`` (int64; do not write to it)."""
        if self._counting.size < n:
            self._counting = np.arange(n)
        return self._counting[:n]


class TwoSegments:
    """`PlanEvaluator`'s segment look-up for a joint of two segments (the hip), by arithmetic.

    Instead of table look-ups, from the segment flag ``f`` (1 in the second segment): start
    ``o1 * f``, length ``o1 + f (1 - 2 o1)``, level ``y0 + f r0``, rise ``r0 (1 - 2 f)``. The same
    numbers as the look-ups, to rounding.
    """

    def __init__(self, offset, piece_width, piece_width_step, level, rise, work: Workspace):
        self.offset, self.piece_width, self.piece_width_step = offset, piece_width, piece_width_step
        self.level, self.rise, self.work = level, rise, work

    @classmethod
    def of(cls, tables: JointLookup, node, weight, offset: np.ndarray, work: Workspace) -> "TwoSegments":
        """From the joint's tables at the samples (``node`` = grid interval x 2) and its interpolated offset."""
        n = offset.size
        piece_width = np.multiply(offset, 1.0 / PIECES, out=work.floats("two_width", n))
        step = np.multiply(offset, -2.0 / PIECES, out=work.floats("two_width_step", n))
        step += 1.0 / PIECES
        level, rise = tables.segment_at(node, weight, work, "two_segment")
        return cls(offset, piece_width, step, level, rise, work)

    def locate(self, rel: np.ndarray):
        """Each sample's segment, its start angle and rise (deg); ``rel`` becomes the position in pieces.

        ``rel``: (n,) phases, or (T, n): T targets of the same samples (the tables broadcast).
        """
        work, shape = self.work, rel.shape
        flag = np.greater_equal(rel, self.offset, out=work.flags("two_flag", shape))
        # the flag as 0.0 / 1.0 once: a product with a bool array converts it to these floats each time
        on = work.floats("two_on", shape)
        np.copyto(on, flag)
        scratch = work.floats("two_scratch", shape)
        rel -= np.multiply(self.offset, on, out=scratch)
        width = np.multiply(self.piece_width_step, on, out=scratch)
        width += self.piece_width
        rel /= width
        level = np.multiply(self.rise, on, out=work.floats("level", shape))
        level += self.level
        rise = np.multiply(self.rise, on, out=work.floats("rise", shape))
        rise *= -2.0
        rise += self.rise
        segment = work.ints("segment", shape)
        np.copyto(segment, flag, casting="unsafe")
        return segment, level, rise


def gait_runs(run_weight: np.ndarray, gaits: tuple, max_runs: int) -> list:
    """Cut a chunk of samples into runs of one kind, by their run weight.

    ``(slice, gait, None)`` for one gait alone, or ``(slice, None, run_weight)`` where both
    gaits have weight (the walk -> run band); one run of both gaits throughout when there would be
    ``max_runs`` or more.
    """
    n = run_weight.size
    if len(gaits) == 1:
        return [(slice(0, n), gaits[0], None)]
    kind = (run_weight > 0.0).astype(np.int8) + (run_weight >= 1.0)
    cuts = np.flatnonzero(kind[1:] != kind[:-1]) + 1
    if cuts.size >= max_runs:
        return [(slice(0, n), None, run_weight)]
    runs: list[tuple[slice, str | None, np.ndarray | None]] = []
    for begin, end in zip(np.concatenate([[0], cuts]), np.concatenate([cuts, [n]])):
        part = slice(int(begin), int(end))
        if kind[begin] == 0:
            runs.append((part, "walk", None))
        elif kind[begin] == 2:
            runs.append((part, "run", None))
        else:
            runs.append((part, None, run_weight[part]))
    return runs


#: The old names of `JointLayout` and `ShapeLayout` (this module was ``gaitdata.trajectory.tables``).
JointTables = JointLayout
ShapeTables = ShapeLayout
