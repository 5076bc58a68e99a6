"""Building a `CompactTable` (`build_compact_table`) and measuring it against the planner (`compact_error_deg`).

The table's form is `gaitdata.controller.compact`'s. The build fits the planner's angles (divided
by the standing amplitude) with `HARMONICS` harmonics at speed nodes, halves the speed intervals
that are further than the tolerance from the planner a quarter, half and three quarters in (256
phases), stops when none is or when the worst check stalls, then records the envelope and its
own error figure: `compact_error_deg`, every phase of a 1024-point cycle, both sides, at every
node, 7 points inside every speed interval and 2000 evenly spaced speeds.

Every evaluation of the planner in one build goes through one `PlanEvaluator` (`_PlanSampler`),
chunk for chunk as `plan_angles` evaluates the same grid (its `CHUNK_SAMPLES`), so the angles are
`plan_angles`'s to the bit; a fresh evaluator per call made its look-ups and work arrays again
(about 0.04 CPU-s each, some twenty calls per default build).
"""

from __future__ import annotations

import math
import warnings

import numpy as np

from .._checks import check_positive
from ..errors import GaitDataWarning, InputValueError
from ..scaling import G_MPS2
from ..trajectory import PlanEvaluator, check_shoulder_factor, plan_speed_grid
from ..trajectory.arm import SHOULDER_RULE_TEXT, fallback_note
from ..trajectory.control_points import STANDING_POSE_DEG
from ..trajectory.evaluate import ANGLE_COLUMNS, COLUMNS, fill_in_chunks
from ..trajectory.output import JOINTS
from ..trajectory.request import PlanRequest
from ..trajectory.writer import coefficients_record
from .compact import CODE_MAX, COMPACT_TOLERANCE_DEG, ENVELOPE_STEP_DEG, HARMONICS, CompactTable, amplitude
from .table import TABLE_FIELDS, TABLE_JOINTS, gait_top_speed_mps, table_request

__all__ = ["build_compact_table", "compact_error_deg"]

#: Samples per cycle of the Fourier analysis (far above twice the highest harmonic: no aliasing).
_ANALYSIS_POINTS = 256
#: Phases per cycle of the refinement check and of the final measurement.
_REFINE_POINTS = 256
_CHECK_POINTS = 1024
#: Start spacing of the speed nodes between two kinks, m/s; most halvings of one interval.
_START_STEP_MPS = 0.25
_MAX_REFINEMENTS = 12
#: Refinement stops when its worst check error has not fallen by this share over two rounds: the
#: harmonics in phase, not the speed nodes, then hold the table back (more nodes only grow it).
_STALL_SHARE = 0.1
#: Refinement checks evaluated at once (speeds), so that memory stays bounded however many nodes.
_CHECK_BLOCK = 768
#: Speed (fraction of v_lo) at which the angles divided by the amplitude are taken for speed 0.
_REST_FRACTION = 1e-6
#: Speeds of the final error figure evaluated at once (with its 1024 phases: four chunks of the planner).
_ERROR_BLOCK = 256


def _f32(values) -> np.ndarray:
    """Values rounded to float32 and held as float64 (what the C tables store)."""
    return np.asarray(values, dtype=np.float32).astype(np.float64)


class _PlanSampler:
    """The planner's six angles on speed x phase grids, every grid through one `PlanEvaluator`.

    ``angles(speeds, phases)`` is ``plan_angles(plan, phases, speeds[:, None], **sampling)`` to the
    bit: the same samples (speed-major), cut into the same chunks (`fill_in_chunks`, which
    `plan_angles` fills with); only the evaluator (its look-ups and
    work arrays) is made once for the build instead of once per call.
    """

    def __init__(self, plan, sampling: dict):
        self.plan = plan
        self.evaluator = PlanEvaluator(plan, sampling["shoulder_factor"], sampling["shoulder"])

    def angles(self, speeds: np.ndarray, phases: np.ndarray) -> dict:
        """``"<joint>_<side>_deg"`` -> (speeds, phases) angles, deg, at every speed (m/s) and phase (cycles)."""
        flat_speeds = np.repeat(np.asarray(speeds, dtype=float), phases.size)
        flat_phases = np.tile(np.asarray(phases, dtype=float), speeds.size)
        out = np.empty((len(COLUMNS), flat_phases.size))
        fill_in_chunks(self.evaluator, flat_speeds, flat_phases, out)
        return {name: out[COLUMNS.index(name)].reshape(speeds.size, phases.size) for name in ANGLE_COLUMNS}


def build_compact_table(model, *, request: PlanRequest | None = None, max_speed_mps=None,
                        harmonics: dict | None = None, tolerance_deg: float = COMPACT_TOLERANCE_DEG,
                        **options) -> CompactTable:
    """Fit the planner with harmonics in phase and cubics in speed for one population and body size.

    Parameters
    ----------
    model : GaitModel
    request : PlanRequest, optional
        The plan's options, as `build_table` (its `TABLE_FIELDS`).
    **options
        `PlanRequest`'s fields as keywords, replacing the request's (the keywords of before work
        unchanged).
    max_speed_mps : float, optional
        Top of the table, m/s (default as `build_table`).
    harmonics : dict, optional
        Joint -> highest harmonic (1-64); default `HARMONICS`.
    tolerance_deg : float
        Speed nodes are added until the table is within this of the planner at the refinement
        checks (a quarter, half and three quarters into every interval, 256 phases), deg (> 0).

    Returns
    -------
    CompactTable
        With ``info["max_error_deg"]`` measured by `compact_error_deg` and ``info["data_bytes"]``.

    Raises
    ------
    InputValueError, SpeedDomainError
        Bad options; a top speed the planner refuses.
    """
    request = table_request(request, options, what="a compact table")
    options = {name: getattr(request, name) for name in TABLE_FIELDS[:7]}
    height_cm, leg_length_m, extrapolate = request.height_cm, request.leg_length_m, request.extrapolate
    shoulder = request.shoulder
    factor = check_shoulder_factor(request.shoulder_factor)
    tolerance = check_positive(tolerance_deg, "tolerance", "deg")
    orders = _harmonics(harmonics)
    top = (gait_top_speed_mps(model, options) if max_speed_mps is None
           else check_positive(max_speed_mps, "top speed", "m/s"))
    plan = plan_speed_grid(model, [0.0, top], intervals=[(0.0, top)], **options)
    sampler = _PlanSampler(plan, {"shoulder_factor": factor, "shoulder": shoulder})
    rule = sampler.evaluator.shoulder_rule   # checks the rule; "paper" without arm data
    top32 = float(np.float32(top))
    if top32 > top:
        top32 = float(np.nextafter(np.float32(top), np.float32(0.0)))
    lowest = float(_f32(plan.lowest_speed_mps))
    if lowest > plan.lowest_speed_mps:
        lowest = float(np.nextafter(np.float32(plan.lowest_speed_mps), np.float32(0.0)))
    kinks = _kinks(plan, top32, lowest)
    nodes = _start_nodes(kinks)
    worst: list[float] = []
    for _ in range(_MAX_REFINEMENTS):
        table = _fit(sampler, nodes, kinks, orders, lowest)
        split, error = _intervals_to_split(table, sampler, tolerance)
        worst.append(error)
        if not split.any() or _stalled(worst):
            break
        nodes = _f32(np.unique(np.concatenate([nodes, 0.5 * (nodes[:-1] + nodes[1:])[split]])))
    info = dict(plan.info, coefficients=coefficients_record(model), shoulder_factor=factor, shoulder=shoulder,
                shoulder_rule=SHOULDER_RULE_TEXT[rule], harmonics=dict(orders), tolerance_deg=tolerance,
                top_speed_mps=top32, height_cm=height_cm, leg_length_option_m=leg_length_m,
                extrapolate=bool(extrapolate))
    notes = [fallback_note(info)] if rule != shoulder else []
    if split.any():
        notes.append(_tolerance_note(orders, tolerance, worst, table.speeds_mps.size))
        warnings.warn(GaitDataWarning(notes[-1]), stacklevel=2)
    if notes:
        info["notes"] = notes
    low, high = _envelope(table)
    table = CompactTable(table.speeds_mps, table.harmonics, table.codes, table.scales, table.stride_frequency_hz,
                         table.break_nodes, table.lowest_speed_mps, low, high, factor, shoulder, info, plan)
    info["max_error_deg"] = compact_error_deg(table, sampler=sampler)
    info["data_bytes"] = table.data_bytes
    return table


def _harmonics(value) -> dict:
    orders = dict(HARMONICS if value is None else value)
    if set(orders) != set(TABLE_JOINTS):
        raise InputValueError(f"harmonics must give each of {', '.join(TABLE_JOINTS)}; got {sorted(orders)}")
    for joint, k in orders.items():
        if isinstance(k, bool) or not isinstance(k, (int, np.integer)) or not 1 <= k <= 64:
            raise InputValueError(f"harmonics of {joint} {k!r} must be a whole number from 1 to 64")
    return {j: int(orders[j]) for j in TABLE_JOINTS}


def _kinks(plan, top: float, lowest: float) -> np.ndarray:
    """Speeds (float32 values) where the planner's values may bend sharply, from 0 to ``top``.

    Standing, ``v_lo``, the walk -> run band, each gait's floor and domain, and the templates'
    speeds (where the template blend's curvature steps).
    """
    marks = [0.0, top] + list(plan.transition_mps or ())
    for tables in plan.gaits.values():
        marks += [tables.floor_mps, *tables.domain]
        if tables.chain is not None:
            marks += list(tables.chain.speed_hat * math.sqrt(G_MPS2 * tables.leg_length_m))
    inside = _f32([m for m in marks if 0.0 < m < top])
    return np.unique(np.concatenate([[0.0, lowest, top], inside[np.abs(inside - lowest) > 1e-6]]))


def _start_nodes(kinks: np.ndarray) -> np.ndarray:
    nodes = [kinks]
    for lo, hi in zip(kinks[:-1], kinks[1:]):
        count = max(1, math.ceil((hi - lo) / _START_STEP_MPS))
        nodes.append(np.linspace(lo, hi, count + 1))
    return _f32(np.unique(np.concatenate(nodes)))


def _fit(sampler: _PlanSampler, nodes: np.ndarray, kinks: np.ndarray, orders: dict, lowest: float) -> CompactTable:
    """The table on these nodes: Fourier analysis of the planner divided by the amplitude, coded."""
    nodes = _f32(nodes)
    at = nodes.copy()
    at[0] = _REST_FRACTION * lowest           # the angles / amplitude at 0 are their limit
    plan = sampler.plan
    exact = sampler.angles(at, np.arange(_ANALYSIS_POINTS) / _ANALYSIS_POINTS)
    gain = amplitude(at, lowest)[:, None]
    codes, scales = {}, {}
    for joint in TABLE_JOINTS:
        stand = STANDING_POSE_DEG.get(joint, 0.0)
        raw = stand + (exact[f"{joint}_right_deg"] - stand) / gain
        spectrum = np.fft.rfft(raw, axis=1) / _ANALYSIS_POINTS
        columns = [spectrum[:, 0].real]
        for k in range(1, orders[joint] + 1):
            columns += [2.0 * spectrum[:, k].real, -2.0 * spectrum[:, k].imag]
        values = np.stack(columns, axis=1)
        scale = _f32(np.abs(values).max(axis=0) / CODE_MAX)
        scale[scale == 0.0] = 1.0
        codes[joint] = np.clip(np.round(values / scale), -CODE_MAX, CODE_MAX).astype(np.int16)
        scales[joint] = scale
    breaks = tuple(int(np.argmin(np.abs(nodes - k))) for k in kinks[1:-1])
    stride = _f32(np.interp(nodes, plan.grid_mps, plan.stride_frequency_hz))
    empty = np.zeros((nodes.size - 1, len(TABLE_JOINTS)))
    return CompactTable(nodes, dict(orders), codes, scales, stride, breaks, lowest, empty, empty, 1.0)


def _intervals_to_split(table: CompactTable, sampler: _PlanSampler, tolerance: float) -> tuple[np.ndarray, float]:
    """Intervals further than ``tolerance`` from the planner a quarter, half or 3/4 in; the worst check (deg)."""
    nodes = table.speeds_mps
    inside = np.stack([nodes[:-1] + f * np.diff(nodes) for f in (0.25, 0.5, 0.75)], axis=1).ravel()
    phases = (np.arange(_REFINE_POINTS) + 0.5) / _REFINE_POINTS
    error = np.concatenate([_error(table, sampler, inside[begin:begin + _CHECK_BLOCK], phases)
                            for begin in range(0, inside.size, _CHECK_BLOCK)])
    return error.reshape(-1, 3).max(axis=1) > tolerance, float(error.max())


def _stalled(worst: list) -> bool:
    """Whether the refinement's worst check (deg, one per round) has not fallen by `_STALL_SHARE` over two rounds."""
    return len(worst) >= 3 and worst[-1] > (1.0 - _STALL_SHARE) * worst[-3]


def _tolerance_note(orders: dict, tolerance: float, worst: list, nodes: int) -> str:
    """Why a compact table stays further than its tolerance from the planner, and what would bring it closer."""
    given = ", ".join(f"{joint} {k}" for joint, k in orders.items())
    how = (f"more speed nodes no longer bring it closer (the worst check {worst[-3]:.3g} -> {worst[-1]:.3g} deg "
           "over the last two refinements): the harmonics in phase limit it" if _stalled(worst)
           else f"after {len(worst)} refinements")
    return (f"the compact table is {worst[-1]:.3g} deg from the planner at its refinement checks, more than the "
            f"tolerance {tolerance:g} deg, with {nodes} speed nodes: {how}; give more harmonics (now {given}) "
            f"or a tolerance of at least {worst[-1]:.2g} deg")


def _error(table: CompactTable, sampler: _PlanSampler, speeds: np.ndarray, phases: np.ndarray) -> np.ndarray:
    """Largest deviation (deg) from the planner over the phases and the six joints, per speed."""
    exact = sampler.angles(speeds, phases)
    mine = table.evaluate(speeds, phases)
    return np.max([np.abs(mine[f"{j}_deg"] - exact[f"{j}_deg"]).max(axis=1) for j in JOINTS], axis=0)


def compact_error_deg(table: CompactTable, *, phase_points: int = _CHECK_POINTS, inside: int = 7,
                      even_speeds: int = 2000, sampler: _PlanSampler | None = None) -> float:
    """Largest deviation (deg) of the table from the planner it samples, both sides, every joint.

    Checked at ``phase_points`` phases ``k / P`` at every speed node, at ``inside`` evenly spaced
    points inside every speed interval and at ``even_speeds`` evenly spaced speeds from 0 to the top.
    ``sampler``: the build's own planner evaluations (`_PlanSampler` of the table's plan and shoulder
    rule), the same angles as a new one's.
    """
    if table.plan is None:
        raise InputValueError("this compact table carries no plan to check it against; build it with "
                              "build_compact_table")
    nodes = table.speeds_mps
    fractions = np.arange(1, inside + 1) / (inside + 1)
    speeds = np.unique(np.concatenate([nodes, (nodes[:-1, None] + fractions * np.diff(nodes)[:, None]).ravel(),
                                       np.linspace(0.0, table.top_speed_mps, even_speeds)]))
    phases = np.arange(phase_points) / phase_points
    if sampler is None:
        sampler = _PlanSampler(table.plan, {"shoulder_factor": table.shoulder_factor, "shoulder": table.shoulder})
    worst = 0.0
    for begin in range(0, speeds.size, _ERROR_BLOCK):
        part = speeds[begin:begin + _ERROR_BLOCK]
        worst = max(worst, float(_error(table, sampler, part, phases).max()))
    return worst


def _envelope(table: CompactTable) -> tuple[np.ndarray, np.ndarray]:
    """Per speed interval and joint, the lowest and highest angle, widened by the sampling step's change.

    Sampled at 17 speeds (ends included) x 512 phases per interval; the bounds are widened by the
    largest change between two neighbouring samples (in phase or speed), which bounds what a
    smooth curve can reach between them. Rounded outward to whole `ENVELOPE_STEP_DEG` (stored as int16).
    """
    nodes = table.speeds_mps
    fractions = np.linspace(0.0, 1.0, 17)
    speeds = (nodes[:-1, None] + fractions * np.diff(nodes)[:, None]).ravel()
    phases = np.arange(512) / 512
    values = table.evaluate(speeds, phases)
    low, high = [], []
    for joint in TABLE_JOINTS:
        grid = values[f"{joint}_right_deg"].reshape(nodes.size - 1, fractions.size, phases.size)
        step = np.maximum(np.abs(np.diff(grid, axis=2, append=grid[..., :1])).max(axis=(1, 2)),
                          np.abs(np.diff(grid, axis=1)).max(axis=(1, 2)))
        low.append(grid.min(axis=(1, 2)) - step)
        high.append(grid.max(axis=(1, 2)) + step)
    low_codes = np.floor(np.stack(low, 1) / ENVELOPE_STEP_DEG)
    high_codes = np.ceil(np.stack(high, 1) / ENVELOPE_STEP_DEG)
    if max(np.abs(low_codes).max(), np.abs(high_codes).max()) > CODE_MAX:
        raise InputValueError("the table's envelope reaches beyond +-256 deg; no joint of the gait can")
    return low_codes * ENVELOPE_STEP_DEG, high_codes * ENVELOPE_STEP_DEG
