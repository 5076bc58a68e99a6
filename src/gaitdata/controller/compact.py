"""A table that fits a microcontroller (`CompactTable`): harmonics in phase, cubic in speed, 16-bit codes.

The same planner as `LookupTable` (`plan_angles` on the table's own `SpeedPlan`), held in far
fewer numbers, for the C export (`gaitdata.exports.c_table`) and any controller short of flash:

- **phase**: the right side's hip, knee and shoulder over one cycle are periodic and smooth (C1),
  so each is a short Fourier series ``a0 + sum_k (a_k cos 2 pi k phase + b_k sin 2 pi k phase)``
  with `HARMONICS` terms (12 hip, 16 knee, 12 shoulder: the planner's coefficients fall below
  ~0.003 deg beyond them); the left side is the right side half a cycle later, which for a
  Fourier series is the sign ``(-1)^k`` on harmonic k (no second set of numbers);
- **speed**: each coefficient is a cubic Hermite in speed between speed nodes, with the planner's
  own node slopes (`gaitdata.trajectory.hermite.centred_slopes`: three-point derivatives, the
  mean of the one-sided ones at a break node where a rule changes); the nodes are the speeds
  where the planner's values may bend sharply (standing, ``v_lo``, the walk -> run band, each
  gait's domain and floor, the templates' speeds), every `_START_STEP_MPS` between them, then
  halved wherever the table is further than ``tolerance_deg`` from the planner;
- **standing, by formula**: below ``v_lo`` the planner scales every angle by the amplitude
  ``a = 6 x^5 - 15 x^4 + 10 x^3``, ``x = v / v_lo`` (the quantity that bends fastest in speed), and the
  stride frequency is ``f(v_lo) v / v_lo``; the table stores the angles *divided by* ``a`` and
  applies both formulas exactly, so speed 0 is exactly the standing pose (0 deg); the stride
  frequency's cubic is used from ``v_lo`` up, with a one-sided slope at ``v_lo`` (it has a
  corner there, `stride_slopes`);
- **numbers**: each coefficient is a 16-bit integer code times a float32 scale per coefficient
  (code = round(value / scale), scale = largest |value| of that coefficient / 32767: a step of
  at most 0.002 deg); speed nodes, scales, stride frequencies and ``v_lo`` are float32; the
  envelope (a bound, not a setpoint) is a 16-bit count of `ENVELOPE_STEP_DEG` (1/128 deg, exact in
  float and double), rounded outward. The Python reader uses exactly the stored numbers, so a C
  build and Python read the same table.

The walk -> run band is sampled as it is (the planner blends control points and shapes, not
angles: blending the walking and running angles with the planner's weight is up to 3.6 deg off
for the adult, so the band gets its own speed nodes).

`compact_error_deg` measures the table against the planner densely (every phase of a 1024-point
cycle, both sides, at every node, 7 points inside every speed interval and 2000 evenly spaced
speeds); `build_compact_table` records it and the data size (``info["max_error_deg"]``,
``info["data_bytes"]``).
"""

from __future__ import annotations

import math
import warnings
from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_positive
from ..errors import GaitDataWarning, InputValueError
from ..scaling import G_MPS2
from ..trajectory import PlanEvaluator, check_shoulder_factor, plan_angles, plan_speed_grid
from ..trajectory.arm import SHOULDER_RULE_TEXT, fallback_note
from ..trajectory.control_points import STANDING_POSE_DEG
from ..trajectory.hermite import centred_slopes, cubic_coefficients
from ..trajectory.output import JOINTS
from ..trajectory.request import PlanRequest
from ..trajectory.shapes import blend_weight
from ..trajectory.writer import coefficients_record
from .table import TABLE_FIELDS, TABLE_JOINTS, gait_top_speed_mps, table_request

__all__ = ["CompactTable", "CompactReader", "build_compact_table", "compact_error_deg", "stride_slopes", "HARMONICS",
           "COMPACT_TOLERANCE_DEG", "CODE_MAX", "ENVELOPE_STEP_DEG"]

#: Harmonics per joint (the Fourier series' highest k).
HARMONICS = {"hip": 12, "knee": 16, "shoulder": 12}
#: Speed nodes are added until the table is within this of the planner at the check points (deg).
COMPACT_TOLERANCE_DEG = 0.06
#: Largest code magnitude (16-bit signed).
CODE_MAX = 32767
#: The envelope's step, deg: a power of two, so code x step is exact in float32 (C == Python); it widens
#: each bound by less than one step (outward), and 16 bits hold +-256 deg (every joint range is inside).
#: As float32 the envelope took 24 B per speed interval; as int16 12 B (the adult 1.80 m table: 756 B).
ENVELOPE_STEP_DEG = 1.0 / 128.0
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


def _f32(values) -> np.ndarray:
    """Values rounded to float32 and held as float64 (what the C tables store)."""
    return np.asarray(values, dtype=np.float32).astype(np.float64)


def amplitude(speed_mps, lowest_mps: float):
    """The planner's standing amplitude ``6 x^5 - 15 x^4 + 10 x^3``, ``x = v / v_lo`` (1 from ``v_lo`` up).

    The planner's own `gaitdata.trajectory.shapes.blend_weight` (quintic: the cycle stays C2 while the
    speed changes), so that the angles divided by it are the smooth shape the table stores.
    """
    return blend_weight(np.asarray(speed_mps, dtype=float) / lowest_mps)


@dataclass(frozen=True)
class CompactTable:
    """Harmonic coefficients of the right side's hip, knee and shoulder at speed nodes, as 16-bit codes.

    Attributes
    ----------
    speeds_mps : ndarray
        (S,) speed nodes, m/s (float32 values), 0 first, `top_speed_mps` last, ``v_lo`` among them.
    harmonics : dict
        Joint -> K, the highest harmonic.
    codes : dict
        Joint -> (S, 2K + 1) int16 codes of ``a0, a1, b1, ..., aK, bK`` (deg / scale), the angle
        divided by the standing amplitude.
    scales : dict
        Joint -> (2K + 1,) float32 scale of each coefficient, deg per code.
    stride_frequency_hz : ndarray
        (S,) stride frequency at the nodes, Hz (float32 values).
    break_nodes : tuple of int
        Nodes where the planner's values may bend sharply (the slopes' one-sided rule there).
    lowest_speed_mps : float
        ``v_lo`` (float32 value): the amplitude and stride-frequency formulas below it.
    envelope_low_deg, envelope_high_deg : ndarray
        (S - 1, 3) per speed interval and joint, the lowest and highest angle over the cycle and the
        interval (never narrower than the table's curves there; see `_envelope`), whole multiples of
        `ENVELOPE_STEP_DEG` (`envelope_codes`).
    shoulder_factor, shoulder : float, str
        The shoulder rule and factor the shoulder column was sampled with.
    info : dict
        The plan's record, the coefficient file, the options, ``max_error_deg`` and ``data_bytes``.
    plan : SpeedPlan or None
        The plan sampled (to check the table against it).
    """

    speeds_mps: np.ndarray
    harmonics: dict
    codes: dict
    scales: dict
    stride_frequency_hz: np.ndarray
    break_nodes: tuple
    lowest_speed_mps: float
    envelope_low_deg: np.ndarray
    envelope_high_deg: np.ndarray
    shoulder_factor: float
    shoulder: str = "data"
    info: dict = field(default_factory=dict)
    plan: object = field(default=None, compare=False, repr=False)

    @property
    def top_speed_mps(self) -> float:
        """Highest speed the table covers, m/s."""
        return float(self.speeds_mps[-1])

    def coefficients(self, joint: str) -> np.ndarray:
        """(S, 2K + 1) coefficients of a joint, deg: code x scale (exact in float64)."""
        return self.codes[joint].astype(np.float64) * self.scales[joint]

    @property
    def data_bytes(self) -> int:
        """Bytes of the numbers a C build stores: codes and envelope (2 each), float32 nodes, scales, strides."""
        codes = sum(c.size for c in self.codes.values()) + self.envelope_low_deg.size + self.envelope_high_deg.size
        floats = self.speeds_mps.size + self.stride_frequency_hz.size + sum(s.size for s in self.scales.values()) + 1
        return 2 * codes + 4 * floats + len(self.break_nodes)

    def envelope_codes(self) -> tuple[np.ndarray, np.ndarray]:
        """The envelope as stored: (S - 1, 3) int16 counts of `ENVELOPE_STEP_DEG`, low and high."""
        return tuple(np.rint(bound / ENVELOPE_STEP_DEG).astype(np.int16)
                     for bound in (self.envelope_low_deg, self.envelope_high_deg))

    def reader(self) -> "CompactReader":
        """The table's plain-float reader (`CompactReader`), built once and shared (it holds no state)."""
        cached = self.__dict__.get("_reader")
        if cached is None:
            cached = CompactReader(self)
            object.__setattr__(self, "_reader", cached)
        return cached

    def evaluate(self, speeds_mps, phases) -> dict:
        """The table's six angles (deg, ``"<joint>_deg"`` of `JOINTS`) on a grid: (speeds, phases) arrays.

        ``speeds_mps`` (n,) m/s (clipped to the table), ``phases`` (p,) cycles; each angle is (n, p).
        """
        speeds = np.clip(np.asarray(speeds_mps, dtype=float).ravel(), 0.0, self.top_speed_mps)
        phases = np.asarray(phases, dtype=float).ravel()
        index, s = _locate(self.speeds_mps, speeds)
        gain = amplitude(speeds, self.lowest_speed_mps)[:, None]
        out = {}
        for joint in TABLE_JOINTS:
            values = _interpolate(self.speeds_mps, self.coefficients(joint), self.break_nodes, index, s)
            stand = STANDING_POSE_DEG.get(joint, 0.0)
            for side, shift in (("right", 0.0), ("left", 0.5)):
                series = values @ _basis(phases + shift, self.harmonics[joint])
                out[f"{joint}_{side}_deg"] = stand + gain * (series - stand)
        return out


class CompactReader:
    """Plain-float reads of a `CompactTable` (the members of `TableReader`: what `GaitController` calls).

    ``top_speed_mps``, ``angles(speed_mps, phase)`` (six deg, `JOINTS` order),
    ``stride_frequency_hz(speed_mps)``, ``stride_length_m(speed_mps)`` and
    ``envelope_deg(speed_mps)`` and ``motion(speed_mps, phase)`` at a speed in ``[0, top]`` (not
    checked: the controller has).
    Per interval the coefficients' cubics in speed are precomputed (float64, from the stored
    codes), so a read is one cubic per coefficient and two short Fourier sums per joint.
    """

    def __init__(self, table: CompactTable):
        nodes = table.speeds_mps
        self.top_speed_mps = float(nodes[-1])
        self._nodes = nodes.tolist()
        self._inverse = (1.0 / np.diff(nodes)).tolist()
        self._last_node = len(self._nodes) - 2
        self._lowest = float(table.lowest_speed_mps)
        width = max(table.harmonics.values())
        padded = np.zeros((len(TABLE_JOINTS), 2 * width + 1, nodes.size))
        for row, joint in enumerate(TABLE_JOINTS):
            values = table.coefficients(joint)
            padded[row, :values.shape[1]] = values.T
        slopes = centred_slopes(nodes, padded, table.break_nodes)
        c1, c2, c3 = cubic_coefficients(padded, slopes, np.diff(nodes))
        # per interval, (4, J (2W + 1)): the power coefficients in the interval's fraction s
        self._shape = (len(TABLE_JOINTS), 2 * width + 1)
        power = np.stack([padded[..., :-1], c1, c2, c3])          # (4, J, 2W + 1, S - 1)
        self._power = [np.ascontiguousarray(power[..., i].reshape(4, -1)) for i in range(nodes.size - 1)]
        self._k = np.arange(1, width + 1, dtype=float)
        self._odd = np.where(np.arange(1, width + 1) % 2 == 1, -1.0, 1.0)   # cos/sin of k (phase + 1/2)
        # `motion`'s factors of the phase derivatives, 2 pi k, -2 pi k and -(2 pi k)^2 (formed once, the same bits)
        self._turn = 2.0 * math.pi * self._k
        self._turn_down, self._turn_square = -self._turn, -self._turn * self._turn
        self._stand = [STANDING_POSE_DEG.get(j.split("_")[0], 0.0) for j in JOINTS]
        stride = table.stride_frequency_hz
        self._stride_nodes = stride.tolist()
        lowest_index = self._nodes.index(self._lowest)
        s1, s2, s3 = cubic_coefficients(stride, stride_slopes(nodes, stride, table.break_nodes, lowest_index),
                                        np.diff(nodes))
        self._stride_power = list(zip(stride[:-1].tolist(), s1.tolist(), s2.tolist(), s3.tolist()))
        self._stride_lowest = self._stride_nodes[lowest_index]
        self._length_at_rest = self._lowest / self._stride_lowest
        self._low = table.envelope_low_deg.tolist()
        self._high = table.envelope_high_deg.tolist()

    def _locate(self, speed_mps: float) -> tuple[int, float]:
        i = bisect_right(self._nodes, speed_mps) - 1
        if i > self._last_node:
            i = self._last_node
        elif i < 0:
            i = 0
        return i, (speed_mps - self._nodes[i]) * self._inverse[i]

    def angles(self, speed_mps: float, phase: float) -> list:
        """Setpoints (deg) in `JOINTS` order at a speed in [0, top] and right-leg phase (cycles)."""
        i, s = self._locate(speed_mps)
        values = (np.array((1.0, s, s * s, s * s * s)) @ self._power[i]).reshape(self._shape)
        angle = (2.0 * math.pi * (phase - math.floor(phase))) * self._k
        cos, sin = np.cos(angle), np.sin(angle)
        basis = np.empty((self._shape[1], 2))
        basis[0] = 1.0
        basis[1::2, 0], basis[2::2, 0] = cos, sin
        basis[1::2, 1], basis[2::2, 1] = cos * self._odd, sin * self._odd     # the left side: phase + 1/2
        (right_hip, left_hip), (right_knee, left_knee), (right_shoulder, left_shoulder) = (values @ basis).tolist()
        out = [left_hip, right_hip, left_knee, right_knee, left_shoulder, right_shoulder]
        if speed_mps < self._lowest:
            x = speed_mps / self._lowest
            gain = x * x * x * (x * (6.0 * x - 15.0) + 10.0)     # `amplitude`, written out for the tick
            out = [stand + gain * (value - stand) for value, stand in zip(out, self._stand)]
        return out

    def motion(self, speed_mps: float, phase: float) -> tuple[list, list, list, list, list, list]:
        """The setpoints and their partial derivatives at a speed in [0, top] and right-leg phase (cycles).

        Six lists in `JOINTS` order (as `TableReader.motion`): the angle (deg), d/d phase (deg per
        cycle), d^2/d phase^2, d/d speed (deg per m/s), d^2/(d phase d speed), d^2/d speed^2: the
        Fourier series and the cubics in speed differentiated, the standing amplitude by the product
        rule below ``v_lo``. Nothing more is stored than for `angles`.
        """
        i, s = self._locate(speed_mps)
        inverse = self._inverse[i]
        speed_basis = np.array(((1.0, s, s * s, s * s * s), (0.0, inverse, 2.0 * s * inverse, 3.0 * s * s * inverse),
                                (0.0, 0.0, 2.0 * inverse * inverse, 6.0 * s * inverse * inverse)))
        values = (speed_basis @ self._power[i]).reshape((3, *self._shape))     # value, d/dv, d2/dv2
        turn, square = self._turn, self._turn_square
        angle = turn * (phase - math.floor(phase))
        cos, sin = np.cos(angle), np.sin(angle)
        basis = np.zeros((self._shape[1], 6))       # right, left; d/d phase right, left; d2/d phase2 right, left
        basis[0, :2] = 1.0
        orders = ((cos, sin), (self._turn_down * sin, turn * cos), (square * cos, square * sin))
        for column, (c, n) in enumerate(orders):
            basis[1::2, 2 * column], basis[2::2, 2 * column] = c, n
            basis[1::2, 2 * column + 1], basis[2::2, 2 * column + 1] = c * self._odd, n * self._odd
        series = (values @ basis).tolist()          # (3 speed orders, 3 joints, 6), as floats
        order = ((0, 1), (0, 0), (1, 1), (1, 0), (2, 1), (2, 0))   # JOINTS order: (joint, right 0 / left 1)
        out = [[series[m][j][2 * d + side] for j, side in order] for m, d in ((0, 0), (0, 1), (0, 2), (1, 0), (1, 1),
                                                                               (2, 0))]
        if speed_mps < self._lowest:
            x, lowest = speed_mps / self._lowest, self._lowest
            gain = x * x * x * (x * (6.0 * x - 15.0) + 10.0)
            gain1 = 30.0 * x * x * (x - 1.0) * (x - 1.0) / lowest
            gain2 = 60.0 * x * (x - 1.0) * (2.0 * x - 1.0) / (lowest * lowest)
            value, d_phase, d_phase2, d_speed, d_cross, d_speed2 = out
            shape = [v - stand for v, stand in zip(value, self._stand)]
            out = [[stand + gain * h for h, stand in zip(shape, self._stand)], [gain * v for v in d_phase],
                   [gain * v for v in d_phase2], [gain1 * h + gain * v for h, v in zip(shape, d_speed)],
                   [gain1 * p + gain * v for p, v in zip(d_phase, d_cross)],
                   [gain2 * h + 2.0 * gain1 * v + gain * w for h, v, w in zip(shape, d_speed, d_speed2)]]
        return tuple(out)

    def stride_frequency_hz(self, speed_mps: float) -> float:
        """Stride frequency (Hz) at a speed in [0, top]: ``f(v_lo) v / v_lo`` below ``v_lo``, else the cubic."""
        if speed_mps < self._lowest:
            return self._stride_lowest * speed_mps / self._lowest
        i, s = self._locate(speed_mps)
        y0, m0, m1, m2 = self._stride_power[i]
        return y0 + s * (m0 + s * (m1 + s * m2))

    def stride_length_m(self, speed_mps: float) -> float:
        """Stride length (m) at a speed in [0, top]: ``v / f(v)``; ``v_lo / f(v_lo)`` below ``v_lo``."""
        if speed_mps < self._lowest:
            return self._length_at_rest
        frequency = self.stride_frequency_hz(speed_mps)
        return speed_mps / frequency if frequency > 0.0 else self._length_at_rest

    def envelope_deg(self, speed_mps: float) -> tuple[list, list]:
        """Lowest and highest setpoint over a cycle (deg, `JOINTS` order): the speed interval's bounds."""
        i, _ = self._locate(speed_mps)
        low, high = self._low[i], self._high[i]
        return ([low[0], low[0], low[1], low[1], low[2], low[2]],
                [high[0], high[0], high[1], high[1], high[2], high[2]])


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
    rule = PlanEvaluator(plan, factor, shoulder).shoulder_rule   # checks the rule; "paper" without arm data
    sampling = {"shoulder_factor": factor, "shoulder": shoulder}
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
        table = _fit(plan, nodes, kinks, orders, lowest, sampling)
        split, error = _intervals_to_split(table, plan, sampling, tolerance)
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
    info["max_error_deg"] = compact_error_deg(table)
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
    marks = _f32([m for m in marks if 0.0 < m < top])
    return np.unique(np.concatenate([[0.0, lowest, top], marks[np.abs(marks - lowest) > 1e-6]]))


def _start_nodes(kinks: np.ndarray) -> np.ndarray:
    nodes = [kinks]
    for lo, hi in zip(kinks[:-1], kinks[1:]):
        count = max(1, math.ceil((hi - lo) / _START_STEP_MPS))
        nodes.append(np.linspace(lo, hi, count + 1))
    return _f32(np.unique(np.concatenate(nodes)))


def _fit(plan, nodes: np.ndarray, kinks: np.ndarray, orders: dict, lowest: float, sampling: dict) -> CompactTable:
    """The table on these nodes: Fourier analysis of the planner divided by the amplitude, coded."""
    nodes = _f32(nodes)
    at = nodes.copy()
    at[0] = _REST_FRACTION * lowest           # the angles / amplitude at 0 are their limit
    phases = np.arange(_ANALYSIS_POINTS) / _ANALYSIS_POINTS
    grid_phase = np.broadcast_to(phases, (at.size, phases.size))
    exact = plan_angles(plan, grid_phase, np.broadcast_to(at[:, None], grid_phase.shape), **sampling)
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


def _intervals_to_split(table: CompactTable, plan, sampling: dict, tolerance: float) -> tuple[np.ndarray, float]:
    """Intervals further than ``tolerance`` from the planner a quarter, half or 3/4 in; the worst check (deg)."""
    nodes = table.speeds_mps
    inside = np.stack([nodes[:-1] + f * np.diff(nodes) for f in (0.25, 0.5, 0.75)], axis=1).ravel()
    phases = (np.arange(_REFINE_POINTS) + 0.5) / _REFINE_POINTS
    error = np.concatenate([_error(table, plan, sampling, inside[begin:begin + _CHECK_BLOCK], phases)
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


def _error(table: CompactTable, plan, sampling: dict, speeds: np.ndarray, phases: np.ndarray) -> np.ndarray:
    """Largest deviation (deg) from the planner over the phases and the six joints, per speed."""
    grid_phase = np.broadcast_to(phases, (speeds.size, phases.size))
    grid_speed = np.broadcast_to(speeds[:, None], grid_phase.shape)
    exact = plan_angles(plan, grid_phase, grid_speed, **sampling)
    mine = table.evaluate(speeds, phases)
    return np.max([np.abs(mine[f"{j}_deg"] - exact[f"{j}_deg"]).max(axis=1) for j in JOINTS], axis=0)


def compact_error_deg(table: CompactTable, *, phase_points: int = _CHECK_POINTS, inside: int = 7,
                      even_speeds: int = 2000) -> float:
    """Largest deviation (deg) of the table from the planner it samples, both sides, every joint.

    Checked at ``phase_points`` phases ``k / P`` at every speed node, at ``inside`` evenly spaced
    points inside every speed interval and at ``even_speeds`` evenly spaced speeds from 0 to the top.
    """
    if table.plan is None:
        raise InputValueError("this compact table carries no plan to check it against; build it with "
                              "build_compact_table")
    nodes = table.speeds_mps
    fractions = np.arange(1, inside + 1) / (inside + 1)
    speeds = np.unique(np.concatenate([nodes, (nodes[:-1, None] + fractions * np.diff(nodes)[:, None]).ravel(),
                                       np.linspace(0.0, table.top_speed_mps, even_speeds)]))
    phases = np.arange(phase_points) / phase_points
    sampling = {"shoulder_factor": table.shoulder_factor, "shoulder": table.shoulder}
    worst = 0.0
    for begin in range(0, speeds.size, 256):
        part = speeds[begin:begin + 256]
        worst = max(worst, float(_error(table, table.plan, sampling, part, phases).max()))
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


def stride_slopes(nodes: np.ndarray, stride: np.ndarray, breaks: tuple, lowest_index: int) -> np.ndarray:
    """Node slopes of the stride frequency: the planner's rule, one-sided from above at ``v_lo``.

    The planner's stride frequency has a corner at ``v_lo`` (``f(v_lo) v / v_lo`` below, the gait's
    own above), so the slope there is the derivative of the parabola through ``v_lo`` and the next
    two nodes (the cubic is used only from ``v_lo`` up).
    """
    slopes = centred_slopes(nodes, stride, breaks)
    n = lowest_index
    h = np.diff(nodes)
    secant = np.diff(stride) / h
    slopes[n] = secant[n] - (secant[n + 1] - secant[n]) * h[n] / (h[n] + h[n + 1])
    return slopes


def _basis(phases: np.ndarray, order: int) -> np.ndarray:
    """(2K + 1, p) rows 1, cos 2 pi k phase, sin 2 pi k phase (k = 1 .. K), interleaved as the coefficients."""
    angle = 2.0 * np.pi * np.outer(np.arange(1, order + 1), phases - np.floor(phases))
    rows = np.empty((2 * order + 1, phases.size))
    rows[0] = 1.0
    rows[1::2], rows[2::2] = np.cos(angle), np.sin(angle)
    return rows


def _locate(nodes: np.ndarray, speeds: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    index = np.clip(np.searchsorted(nodes, speeds, side="right") - 1, 0, nodes.size - 2)
    return index, (speeds - nodes[index]) / (nodes[index + 1] - nodes[index])


def _interpolate(nodes: np.ndarray, values: np.ndarray, breaks: tuple, index: np.ndarray, s: np.ndarray):
    """(n, C) cubic Hermite of the (S, C) node values at intervals ``index`` and fractions ``s``."""
    slopes = centred_slopes(nodes, values.T, breaks)
    c1, c2, c3 = cubic_coefficients(values.T, slopes, np.diff(nodes))
    y0 = values[index]
    s = s[:, None]
    return y0 + s * (c1.T[index] + s * (c2.T[index] + s * c3.T[index]))
