"""Joint angles of a `SpeedPlan` at given phases and speeds, one chunk of samples at a time (`PlanEvaluator`).

Two kernels compute the same curve (see the package docstring) in two ways:

- constant speed in a chunk: the cycle is then one periodic piecewise cubic in phase (each of the
  K segments has ``SEGMENT_POINTS - 1`` cubic pieces of its shape, stretched affinely in time and
  level), so each sample costs one `numpy.interp` to find its piece and a Horner step;
- varying speed: the control points, segment bounds and shape coefficients are interpolated
  linearly in speed per sample (the plan's grid, `lerp`), then the same warp is evaluated. The
  walk -> run blend evaluates both gaits only where their weights are both above 0: the chunk
  is cut into runs of samples by gait (slices, no boolean masks).

Both give the former per-sample evaluation to rounding (about 1e-12 deg).
"""

from __future__ import annotations

import math

import numpy as np

from ..scaling import G_MPS2
from .arm import ArmSwing, check_shoulder
from .control_points import STANDING_POSE_DEG
from .corrections import CorrectionBlocks, add_corrections, correction_amplitudes
from .layout import (
    PIECES,
    Chunk,
    Interpolant,
    JointLayout,
    JointLookup,
    ShapeLayout,
    SpeedIndex,
    TwoSegments,
    Workspace,
    gait_runs,
)
from .node_cycles import NodeCycles
from .output import COLUMNS
from .planner import SpeedPlan, lerp
from .shapes import (
    blend_weight,
    cubic_in_place,
    smootherstep,
)

__all__ = ["SpeedIndex", "PlanEvaluator", "JOINT_ROWS"]

#: Rows of (left, right) angles of each joint in a (9, n) block of `COLUMNS`.
JOINT_ROWS = {"hip": (COLUMNS.index("hip_left_deg"), COLUMNS.index("hip_right_deg")),
              "knee": (COLUMNS.index("knee_left_deg"), COLUMNS.index("knee_right_deg"))}
_SHOULDER_ROWS = (COLUMNS.index("shoulder_left_deg"), COLUMNS.index("shoulder_right_deg"))
#: Most gait runs (walk / band / run) a chunk is cut into before both gaits are evaluated throughout.
_MAX_GAIT_RUNS = 32
#: Most samples of a run evaluated as one stack of a joint's targets (`PlanEvaluator._stack_parts`): the
#: hip's (8, 4, n) look-ups then take 4 MB.
_STACK_SAMPLES = 1 << 14
#: Where a plan keeps its `CorrectionBlocks` (gait, joint -> blocks), shared by its evaluators.
_CORRECTIONS_ATTRIBUTE = "_correction_blocks"


class PlanEvaluator:
    """Evaluate a `SpeedPlan`: joint angles into rows of a (9, n) block of `COLUMNS`.

    Parameters
    ----------
    plan : SpeedPlan
    shoulder_factor : float
        Scales the arm swing (checked by the caller; see `gaitdata.trajectory.arm`).
    shoulder : {"data", "paper"}
        The shoulder rule asked for (`gaitdata.trajectory.arm`); ``"data"`` on a plan without arm
        parameters evaluates the paper's rule (``shoulder_rule`` says which is used).

    Attributes
    ----------
    shoulder_rule : str
        The rule evaluated: ``"data"`` or ``"paper"``.
    """

    def __init__(self, plan: SpeedPlan, shoulder_factor: float, shoulder: str = "data"):
        self.plan = plan
        self.shoulder_factor = shoulder_factor
        self.shoulder_rule = "data" if check_shoulder(shoulder) == "data" and plan.arm else "paper"
        self._workspace = Workspace()
        self._joints: dict | None = None
        self._gait_joints: dict | None = None
        self._lookup: dict | None = None
        self._shapes: dict | None = None
        # The corrections depend on the plan alone, and a table build evaluates one plan a few dozen
        # times (its fits and checks, one evaluator each): they are kept on the plan, as the arm's
        # centre tables are (`gaitdata.trajectory.arm`), each block computed once.
        self._corrections: dict = vars(plan).setdefault(_CORRECTIONS_ATTRIBUTE, {})
        self._node_cycles = NodeCycles(plan)   # constant-speed cycles and the hip's cycle means
        self._arm = (ArmSwing(plan, shoulder_factor, self._node_cycles.hip_cycle_mean_deg,
                              self._node_cycles.node_hip_cycle_means_deg)
                     if self.shoulder_rule == "data" else None)
        self._cycles: dict = {}     # (joint, grid interval, weight, run weight) -> `_cycle_pieces` (constant chunks)
        # The stride frequency only enters the phase through its integral, which is C1 with a
        # linear stride frequency already; the run weight and the template coordinates, which the
        # angles depend on, are evaluated exactly per sample (`_run_weight_at`, `_coordinates`).
        self._stride = Interpolant.of(plan.stride_frequency_hz, plan.grid_mps)
        self._gait_stride = {g: Interpolant.of(values, plan.grid_mps) for g, values in plan.gait_stride_hz.items()}

    # -- where the speeds are on the grid ------------------------------------------------------
    def locate(self, speeds: np.ndarray, run_weight: np.ndarray | None = None) -> SpeedIndex:
        """Grid interval, weight and run weight of each speed (m/s) of a chunk.

        ``run_weight`` (per sample) replaces the weight of running at a constant speed, ``w(v)``
        (`gaitdata.trajectory.transition`); the chunk is then evaluated as a varying one.
        """
        grid = self.plan.grid_mps
        if run_weight is None and speeds[0] == speeds[-1] and (speeds == speeds[0]).all():
            index = int(min(max(np.searchsorted(grid, speeds[0], side="right") - 1, 0), grid.size - 2))
            weight = float((speeds[0] - grid[index]) / (grid[index + 1] - grid[index]))
            return SpeedIndex(index, weight, float(lerp(self.plan.run_weight, index, weight)), True)
        # Fractional node number by linear interpolation: the interval and the weight in one pass
        # (numpy.interp searches from the previous sample's interval, fast for a smooth profile).
        position = np.interp(speeds, grid, np.arange(grid.size, dtype=float))
        index = position.astype(np.int64)
        np.minimum(index, grid.size - 2, out=index)
        weight = position - index
        if run_weight is None:
            run_weight = self._run_weight_at(speeds)
        return SpeedIndex(index, weight, run_weight, False, speeds)

    def _run_weight_at(self, speeds: np.ndarray) -> np.ndarray:
        """Weight of running at each speed: `blend_weight` across the walk -> run band (as the grid's)."""
        band = self.plan.transition_mps
        if band is None:
            return np.full(speeds.shape, 1.0 if tuple(self.plan.gaits) == ("run",) else 0.0)
        return blend_weight((speeds - band[0]) / (band[1] - band[0]))

    def stride_frequency_hz(self, located: SpeedIndex):
        """Stride frequency (Hz) at the samples: a float for a constant-speed chunk, else an array."""
        if located.constant:
            return lerp(self.plan.stride_frequency_hz, located.index, located.weight)
        n = np.size(located.index)
        if not self._gait_stride:
            return self._stride.at(located.index, located.weight, np.empty(n), self._scratch(n))
        # Two gaits: each one's stride frequency mixed by the samples' run weight, as the angles are.
        walk = self._gait_stride["walk"].at(located.index, located.weight, np.empty(n), self._scratch(n))
        run = self._gait_stride["run"].at(located.index, located.weight, np.empty(n), self._scratch(n))
        run -= walk
        run *= located.run_weight
        walk += run
        return walk

    def _scratch(self, n: int) -> np.ndarray:
        return self._workspace.floats("scratch", n)

    def gaits_reached(self, speeds: np.ndarray, located: SpeedIndex) -> set:
        """Gaits whose models have weight > 0 at some of these samples.

        The standing amplitude is 0 only at speed 0; walking's weight is 1 - run weight, running's
        the run weight.
        """
        if located.constant and speeds.size > 1:   # one speed: its first sample says it
            return self.gaits_reached(speeds[:1], located)
        moving = speeds > 0
        if not moving.any():
            return set()
        if len(self.plan.gaits) == 1:
            return set(self.plan.gaits)
        run_w = np.broadcast_to(located.run_weight, speeds.shape)
        out = set()
        if ((run_w < 1.0) & moving).any():
            out.add("walk")
        if (run_w > 0.0).any():
            out.add("run")
        return out

    # -- the angles ----------------------------------------------------------------------------
    def fill(self, located: SpeedIndex, phase: np.ndarray, block: np.ndarray) -> None:
        """Write the angle rows of ``block`` (9, n) for right-leg phases ``phase`` (cycles)."""
        arm = None
        if located.constant and self.plan.method == "template":
            if self._arm is not None:
                arm = self._arm.constant(located)
            for joint in JOINT_ROWS:
                self._fill_constant(joint, located, phase, self._targets(joint, block, arm, slice(None)))
        else:
            chunk = self._chunk(located, phase.size)
            if self._arm is not None:
                arm = self._arm.varying(chunk.index, chunk.weight, located.run_weight, chunk.amplitude,
                                        self._workspace)
                arm["shift_right"] = np.subtract(0.5, arm["lag"], out=self._workspace.floats("arm_shift", phase.size))
                arm["lag"] = np.negative(arm["lag"], out=arm["lag"])
            for part, gait, run_weight, sub in self._stack_parts(chunk):
                for joint in JOINT_ROWS:
                    self._fill_varying(joint, sub, phase[part], self._targets(joint, block, arm, part),
                                       self._tables_for(joint, gait, run_weight),
                                       self._corrections_for(joint, gait, sub.index))
        left, right = _SHOULDER_ROWS
        if arm is not None and self._arm is not None:
            self._arm.finish(arm, block[left], block[right])
            return
        hip_left, hip_right = JOINT_ROWS["hip"]
        np.multiply(block[hip_right], self.shoulder_factor, out=block[left])   # opposite hip
        np.multiply(block[hip_left], self.shoulder_factor, out=block[right])

    @staticmethod
    def _stack_parts(chunk: Chunk):
        """(slice, gait, run weight, sub-chunk) of each run of a chunk, cut into parts of at most `_STACK_SAMPLES`.

        Each part is evaluated as one stack of targets (`_fill_varying`); a part of a run is evaluated as
        the run is (every operation is per sample), in a workspace that stays a few MB.
        """
        whole = len(chunk.runs) == 1 and chunk.index.size <= _STACK_SAMPLES
        for part, gait, run_weight in chunk.runs:
            for begin in range(part.start, part.stop, _STACK_SAMPLES):
                piece = slice(begin, min(begin + _STACK_SAMPLES, part.stop))
                weight = None if run_weight is None else run_weight[begin - part.start:piece.stop - part.start]
                yield piece, gait, weight, chunk if whole else chunk.part(piece, gait, weight)

    @staticmethod
    def _targets(joint: str, block: np.ndarray, arm, part: slice) -> list:
        """(row, phase shift in cycles) pairs a joint's evaluation writes: right leg, left leg (+ 0.5).

        With the measured arm the hip also writes the lagged opposite hips into the shoulder rows:
        the left shoulder from the right hip at ``phase - lag``, the right from the left hip. A
        varying chunk's arm holds the shifts per sample (``lag`` negated, ``shift_right``).
        """
        left_row, right_row = JOINT_ROWS[joint]
        targets = [(block[right_row, part], 0.0), (block[left_row, part], 0.5)]
        if arm is not None and joint == "hip":
            left, right = _SHOULDER_ROWS
            if np.ndim(arm["lag"]):
                targets += [(block[left, part], arm["lag"][part]), (block[right, part], arm["shift_right"][part])]
            else:
                targets += [(block[left, part], -arm["lag"]), (block[right, part], 0.5 - arm["lag"])]
        return targets

    def hip_cycle_mean_deg(self, located: SpeedIndex, gait: str | None = None, *, raw: bool = False) -> float:
        """The right hip's mean over one cycle (deg) at one speed: `NodeCycles.hip_cycle_mean_deg`."""
        return self._node_cycles.hip_cycle_mean_deg(located, gait, raw=raw)

    def node_hip_cycle_means_deg(self, gait: str | None = None) -> np.ndarray:
        """The right hip's raw cycle mean (deg) at every grid node: `NodeCycles.node_hip_cycle_means_deg`."""
        return self._node_cycles.node_hip_cycle_means_deg(gait)

    def _fill_constant(self, joint: str, located: SpeedIndex, phase, targets: list) -> None:
        """One speed: the cycle as one periodic piecewise cubic in phase, evaluated per (row, shift)."""
        breaks, coefficients, first = self._constant_cycle(joint, located)
        positions = np.arange(breaks.size, dtype=float)
        work, n = self._workspace, phase.size
        for target, shift in targets:
            rel = np.add(phase, shift - first, out=work.floats("rel", n))
            rel -= np.floor(rel, out=work.floats("scratch", n))
            position = np.interp(rel, breaks, positions)
            piece = work.ints("piece", n)
            np.copyto(piece, position, casting="unsafe")  # truncation: position >= 0
            position -= piece    # at the cycle's end (position K m) the terminal piece, at 0 (`_constant_cycle`)
            a, b, c, d = (row.take(piece, out=work.floats(name, n), mode="clip")  # pieces lie in the rows
                          for row, name in zip(coefficients, "abcd"))
            cubic_in_place(a, b, c, d, position, out=target)

    def _constant_cycle(self, joint: str, located: SpeedIndex):
        """`_cycle_pieces` of the plan's joint at one speed, made once per speed and reused by later chunks.

        A constant speed's chunks all have the same cycle (about 6 % of an hour's planning when
        rebuilt per chunk); the last few speeds are kept (a profile of constant stretches). The
        coefficients get one terminal piece, the constant value of the last piece at its end
        (Horner's ``((d + c) + b) + a`` at tau = 1, the same operations): a sample at the cycle's end
        (position K m) takes it at tau = 0 and gets those bits, as the last piece at tau = 1 gave
        them, so that its piece needs no clipping.
        """
        key = (joint, located.index, located.weight, located.run_weight)
        cycle = self._cycles.get(key)
        if cycle is None:
            if len(self._cycles) >= 16:
                self._cycles.clear()
            breaks, coefficients, first = self._cycle_pieces(joint, located)
            a, b, c, d = (float(row[-1]) for row in coefficients)
            terminal = np.array([[((d + c) + b) + a], [0.0], [0.0], [0.0]])
            cycle = self._cycles[key] = (breaks, np.concatenate([coefficients, terminal], axis=1), first)
            for array in cycle[:2]:
                array.flags.writeable = False
        return cycle

    def _cycle_pieces(self, joint: str, located: SpeedIndex, points=None):
        """The cycle at one speed as a piecewise cubic in phase.

        Returns break points (cycles after the first control point, K * m + 1), the cubic
        coefficients in deg of each piece (4, K * m), and the first control point's phase (cycles).
        ``points``: (pct, deg) (K, G) control points instead of the plan's ``pct``, ``deg``.
        """
        index, weight, run_weight = (np.array([value]) for value in (located.index, located.weight,
                                                                      located.run_weight))
        breaks, coefficients, first = self._node_cycles.pieces_at(joint, index, weight, run_weight, points)
        return breaks[0], coefficients[:, 0], first[0]

    def _chunk(self, located: SpeedIndex, n: int) -> Chunk:
        """What every joint of a varying-speed chunk shares: grid position, chain positions, gait runs."""
        index = np.broadcast_to(located.index, (n,))
        weight = np.broadcast_to(located.weight, (n,))
        runs = gait_runs(np.broadcast_to(located.run_weight, (n,)), tuple(self.plan.gaits), _MAX_GAIT_RUNS)
        grid = self.plan.grid_mps
        speeds = located.speeds if located.speeds is not None else grid[index] + weight * (
            grid[index + 1] - grid[index])
        speeds = np.broadcast_to(speeds, (n,))
        v_lo = self.plan.lowest_speed_mps
        amplitude = blend_weight(speeds / v_lo) if speeds.min() < v_lo else None
        if self.plan.method != "template":
            coords = {}
        elif len(runs) == 1 and runs[0][1] is not None:
            coords = self._coordinates(speeds, (runs[0][1],))
        else:
            # per gait only over the runs where it has weight (walk-only runs need no running shapes)
            coords = self._coordinates_by_run(speeds, runs)
        return Chunk(index, weight, coords, runs, amplitude)

    def _coordinates_by_run(self, speeds: np.ndarray, runs: list) -> dict:
        """`_coordinates` of each gait, computed only on the runs that use it (zeros elsewhere), in place."""
        n = speeds.size
        out = {g: (np.zeros(n, dtype=np.int64), np.zeros(n)) for g in self.plan.gaits}
        for part, gait, _ in runs:
            for g in (gait,) if gait else self.plan.gaits:
                self._coordinates(speeds[part], (g,), out={g: (out[g][0][part], out[g][1][part])})
        return out

    def _tables_for(self, joint: str, gait, run_weight) -> JointLookup:
        """The joint's tables for a run of samples: one gait's, or both mixed by the samples' run weight."""
        lookups = self._lookups()
        if not self.plan.gait_pct:
            return lookups[None][joint]
        if gait is not None:
            return lookups[gait][joint]
        return lookups["mixed"][joint].with_run_weight(np.ascontiguousarray(run_weight))

    def _fill_varying(self, joint: str, chunk: Chunk, phase, targets: list, tables: JointLookup,
                      corrections=None) -> None:
        """Speeds varying per sample: geometry and shapes interpolated per sample, all (row, shift) targets at once.

        The targets are evaluated as one (T, n) stack (each operation one pass over all of them; the
        per-sample tables broadcast over the targets): the same operations on the same numbers as
        one target at a time, in T times fewer calls. ``corrections``: the C2 curvature corrections
        (A0, A1) of the joint's segments, interpolated in speed like the geometry
        (`_corrections_for`), or None.
        """
        work, n = self._workspace, phase.size
        index, weight = chunk.index, chunk.weight
        bounds = tables.bounds_at(index, weight, work)   # the first control point, then the offsets
        first, offsets = bounds[0], list(bounds[1:])
        node = np.multiply(index, tables.count, out=work.ints("node", n))
        two = TwoSegments.of(tables, node, weight, offsets[0], work) if tables.count == 2 else None
        rel = self._relative_phases(phase, first, targets)
        if two is not None:
            segment, level, rise = two.locate(rel)
        else:
            segment, level, rise = self._locate(tables, node, weight, (offsets, self._segment_steps(offsets)), rel)
        if chunk.amplitude is not None:
            # stand + a (Y - stand), exactly per sample (the tables hold Y before the amplitude)
            stand = STANDING_POSE_DEG[joint]
            rise *= chunk.amplitude
            level -= stand
            level *= chunk.amplitude
            level += stand
        piece = None
        if corrections is not None:  # the template method's; before `_shape`, which reuses ``segment`` and ``rel``
            amplitudes = correction_amplitudes(corrections, node, segment, weight, work, two=two is not None)
            piece, correction_piece, correction_tau = self._pieces(rel)
        u = self._shape(joint, segment, rel, chunk, self._template_bases(joint, chunk), piece)
        u *= rise
        if corrections is None:
            for (target, _), values, levels in zip(targets, u, level):
                np.add(values, levels, out=target)
            return
        u += level
        add_corrections(amplitudes, (correction_piece, correction_tau), chunk.amplitude, u,
                        [target for target, _ in targets], work)

    def _relative_phases(self, phase, first, targets: list) -> np.ndarray:
        """(T, n): each target's phase after the first control point, in [0, 1) cycles (phase + shift - first).

        The first target is the right leg's, unshifted (`_targets`); the others' shifts are added to
        ``phase - first``, as one target at a time added them.
        """
        work, n = self._workspace, phase.size
        rel = work.floats("rel_stack", (len(targets), n))
        base = np.subtract(phase, first, out=rel[0])
        for row, (_, shift) in zip(rel[1:], targets[1:]):
            np.add(base, shift, out=row)
        rel -= np.floor(rel, out=work.floats("floor_stack", rel.shape))
        return rel

    def _pieces(self, x: np.ndarray):
        """Shape piece of each sample (``x = s * m`` truncated), and the corrections' piece and position in it.

        The corrections' piece is the shape's clipped to the last piece (at ``s = 1`` the shape has
        one constant piece more); ``x`` >= 0 here (within rounding of a segment's start, never below
        -1), so its truncation is >= 0 and needs no clipping from below.
        """
        work, shape = self._workspace, x.shape
        piece = work.ints("piece", shape)
        np.copyto(piece, x, casting="unsafe")  # truncation: x >= 0
        correction_piece = np.minimum(piece, PIECES - 1, out=work.ints("correction_piece", shape))
        tau = np.subtract(x, correction_piece, out=work.floats("correction_tau", shape))
        return piece, correction_piece, tau

    def _corrections_for(self, joint: str, gait, index):
        """The joint's (A0, A1) corrections at the grid intervals ``index`` of a run of samples, or None.

        None: not the template method. One gait alone: its own corrections; both (the band): those of
        the plan's blend by the grid's run weight at the nodes, exact at constant speed; while the
        run weight follows time (`gaitdata.trajectory.transition`) the acceleration keeps a small
        step at the control points there. Computed where first reached (`CorrectionBlocks`).
        """
        if self.plan.method != "template":
            return None
        key = (None if not self.plan.gait_pct else gait, joint)
        blocks = self._corrections.get(key)
        if blocks is None:
            blocks = self._corrections[key] = CorrectionBlocks(self.plan, joint, key[0])
        return blocks.covering(index)

    def _locate(self, tables: JointLookup, node, weight, bounds: tuple, rel: np.ndarray):
        """Each sample's segment, its start angle and rise (deg); ``rel`` (T, n) becomes the position.

        The position is in the segment's shape pieces: ``s * m``, ``s = (rel - start) / length``.
        ``bounds`` are the segments' starts after the first (the offsets) and their steps
        (`_segment_steps`): the segment's start and end follow from the flags ``rel >= offset``
        by arithmetic, which the tables of starts and lengths would give by two look-ups more.
        """
        offsets, steps = bounds
        work, shape = self._workspace, rel.shape
        scratch = work.floats("locate_scratch", shape)
        flag, on = work.flags("locate_flag", shape), work.floats("locate_on", shape)
        segment, flat = work.ints("segment", shape), work.ints("flat", shape)
        start = work.floats("start", shape)
        end = work.floats("end", shape)
        segment[:] = 0
        start[:] = 0.0
        np.copyto(end, offsets[0])
        for k, offset in enumerate(offsets):
            np.greater_equal(rel, offset, out=flag)
            segment += flag
            np.copyto(on, flag)   # 0.0 / 1.0 once: a product with a bool array converts it each time
            start += np.multiply(steps[k], on, out=scratch)
            end += np.multiply(steps[k + 1], on, out=scratch)
        np.add(node, segment, out=flat)
        rel -= start
        end -= start
        end *= 1.0 / PIECES
        rel /= end
        level, rise = tables.segment_at(flat, weight, work, "segment")
        return segment, level, rise

    def _segment_steps(self, offsets: list) -> list:
        """Differences of the segment bounds ``0, offset_0, ..., offset_{K-2}, 1`` (cycles), per sample."""
        work, n = self._workspace, offsets[0].size
        steps = [offsets[0]]
        for k in range(1, len(offsets)):
            steps.append(np.subtract(offsets[k], offsets[k - 1], out=work.floats(f"step{k}", n)))
        steps.append(np.subtract(1.0, offsets[-1], out=work.floats("step_last", n)))
        return steps

    def _template_bases(self, joint: str, chunk: Chunk) -> dict:
        """Gait -> first table entry of each sample's template (k * K * (m + 1)), for this joint."""
        if self.plan.method != "template":
            return {}
        shapes, n = self._shape_tables(), chunk.index.size
        return {g: np.multiply(template, shapes[g][joint].stride, out=self._workspace.ints(f"base_{g}", n))
                for g, (template, _) in chunk.coords.items()}

    def _shape(self, joint: str, segment: np.ndarray, x: np.ndarray, chunk: Chunk,
               bases: dict, piece=None) -> np.ndarray:
        """Normalised shape ``u`` (0 -> 1) of each sample's segment at ``x = s * m`` pieces, over the gaits.

        ``x`` (T, n) is overwritten; the result may be ``x`` itself. ``piece``: ``x`` truncated
        (`_pieces`; the template method's, which always has its corrections, made with them).
        """
        if self.plan.method == "linear":
            x *= 1.0 / PIECES
            return x
        if self.plan.method == "smootherstep":
            return smootherstep(x * (1.0 / PIECES))
        work, shape = self._workspace, x.shape
        x -= piece
        segment *= PIECES + 1
        piece += segment
        u = work.floats("u", shape)
        for part, gait, run_w in chunk.runs:
            args = (joint, piece[..., part], x[..., part], chunk, bases, part)
            if gait is not None:
                self._template_shape(gait, *args, out=u[..., part])
                continue
            mixed = self._template_shape("walk", *args, out=u[..., part])
            mixed *= 1.0 - run_w
            mixed += self._template_shape("run", *args, out=work.floats("mixed", shape)[..., part]) * run_w
        return u

    def _template_shape(self, gait: str, joint: str, piece, tau, chunk: Chunk, bases: dict,
                        part: slice, *, out: np.ndarray) -> np.ndarray:
        """One gait's shape at piece ``piece`` (segment * (m + 1) + j) and ``tau`` (T, n), into ``out``.

        Blended between the gait's templates at the samples' chain positions (``chunk.coords[gait]``,
        over the whole chunk, of which ``piece`` and ``tau`` are the samples ``part``).
        """
        shapes = self._shape_tables()[gait][joint]
        work, shape = self._workspace, piece.shape
        if shapes.templates == 1:
            rows = work.block("shape_rows", (4,) + shape)
            shapes.fused.take(piece, axis=1, out=rows, mode="clip")  # every piece lies in the table
            return cubic_in_place(rows[0], rows[1], rows[2], rows[3], tau, out=out)
        index = np.add(piece, bases[gait][part], out=work.ints("shape_index", shape))
        rows = work.block("shape_rows", (8,) + shape)   # one look-up: the coefficients and their steps
        shapes.fused.take(index, axis=1, out=rows, mode="clip")
        coefficients = rows[4:]                   # step x weight + coefficient, in place
        coefficients *= chunk.coords[gait][1][part]
        coefficients += rows[:4]
        a, b, c, d = coefficients
        return cubic_in_place(a, b, c, d, tau, out=out)

    def _coordinates(self, speeds: np.ndarray, gaits=None, out: dict | None = None) -> dict:
        """Gait -> (template k, weight to template k + 1) of each sample on the gait's chain.

        Exactly `ShapeChain.coordinate` at the speed the gait's values are taken at (held below its
        floor and, without extrapolation, above its domain), as the grid's coordinates are:
        ``k + blend_weight(x)`` with ``x`` the fraction of the way from template k to k + 1.
        ``out``: gait -> (int, float) arrays of the speeds' shape to write into (the same numbers).
        """
        out = {} if out is None else out
        for g, tables in self.plan.gaits.items():
            if gaits is not None and g not in gaits:
                continue
            template, weight = out.get(g) or (np.empty(speeds.shape, dtype=np.int64), np.empty(speeds.shape))
            out[g] = (template, weight)
            template_mps = tables.chain.speed_hat * math.sqrt(G_MPS2 * tables.leg_length_m)
            count = template_mps.size
            if count == 1:
                template.fill(0)
                weight.fill(0.0)
                continue
            held = np.clip(speeds, tables.floor_mps, tables.ceiling_mps, out=weight)
            position = np.interp(held, template_mps, np.arange(count, dtype=float))
            np.copyto(template, position, casting="unsafe")   # truncation: position >= 0
            np.minimum(template, count - 2, out=template)
            position -= template
            _blend_weight_in_place(position, weight)
        return out

    def _joint_tables(self) -> dict:
        if self._joints is None:
            self._joints = {joint: JointLayout.of(self.plan.pct[joint], self.plan.raw_deg[joint], joint,
                                                  self.plan.grid_mps, self.plan.break_nodes)
                            for joint in JOINT_ROWS}
        return self._joints

    def _gait_tables(self) -> dict:
        """Gait -> joint -> `JointLayout` of each gait's own control points (two-gait plans)."""
        if self._gait_joints is None:
            plan = self.plan
            self._gait_joints = {g: {joint: JointLayout.of(plan.gait_pct[g][joint], plan.gait_deg[g][joint], joint,
                                                           plan.grid_mps, plan.break_nodes)
                                     for joint in JOINT_ROWS}
                                 for g in plan.gait_pct}
        return self._gait_joints

    def _lookups(self) -> dict:
        """Gait (None: the plan's own; ``"mixed"``: both gaits fused) -> joint -> `JointLookup`."""
        if self._lookup is None:
            if not self.plan.gait_pct:
                self._lookup = {None: {j: JointLookup.of(t) for j, t in self._joint_tables().items()}}
            else:
                own = self._gait_tables()
                self._lookup = {g: {j: JointLookup.of(t) for j, t in joints.items()} for g, joints in own.items()}
                self._lookup["mixed"] = {j: JointLookup.mixed(own["walk"][j], own["run"][j]) for j in JOINT_ROWS}
        return self._lookup

    def _shape_tables(self) -> dict:
        if self._shapes is None:
            self._shapes = {g: {joint: ShapeLayout.of(tables.chain.coefficients[joint],
                                                      tables.rotation[joint])
                                for joint in JOINT_ROWS}
                            for g, tables in self.plan.gaits.items() if tables.chain is not None}
        return self._shapes


def _blend_weight_in_place(x: np.ndarray, out: np.ndarray) -> np.ndarray:
    """`shapes.blend_weight` of ``x`` into ``out``, the same operations in the same order (``x`` is overwritten)."""
    np.clip(x, 0.0, 1.0, out=x)
    np.multiply(x, x, out=out)
    out *= x
    polynomial = np.multiply(6.0, x)
    polynomial -= 15.0
    polynomial *= x
    polynomial += 10.0
    out *= polynomial
    return out
