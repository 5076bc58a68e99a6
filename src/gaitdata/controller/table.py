"""The planner sampled on a speed x gait-phase grid (`LookupTable`): what the controller and the exports read.

The table holds, at S speed nodes and P equally spaced phases of the right leg, the right hip,
knee and shoulder angles (deg) and their slopes in phase (deg per cycle), all taken from the
planner's own `SpeedPlan` by `plan_angles` (the shoulder with the table's shoulder rule and
factor, `gaitdata.trajectory.arm`): it is a sampling of the gait model, not a second
implementation. Between phase nodes the angle is the cubic Hermite polynomial through the two
values and slopes; between speed nodes it is linear in speed. The left side is the right side
half a cycle later (the left shoulder follows the right hip as the right shoulder follows the
left: ``shoulder_left(phase) = shoulder_right(phase + 0.5)``).

Speed nodes: 0, the bottom ``v_lo`` of the walking domain, the ends of the walk -> run band and
of each gait's domain (where the planner's values have kinks in speed) and the top speed, then
refined by halving every interval whose midpoint, interpolated linearly, is further than
``tolerance_deg`` from the planner at any phase node (so the table is dense where the angles bend
in speed: below ``v_lo`` and in the walk -> run band).

Stride frequency: the planner's own table (`SpeedPlan.grid_mps`, `SpeedPlan.stride_frequency_hz`),
linear between its nodes, exactly as the planner integrates phase, so that a long run does not
drift in phase from the offline plan.
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from .._checks import check_positive
from ..errors import InputValueError
from ..trajectory import PlanEvaluator, check_shoulder_factor, plan_angles, plan_speed_grid
from ..trajectory.arm import SHOULDER_RULE_TEXT, fallback_note
from ..trajectory.request import PlanRequest
from ..trajectory.writer import coefficients_record
from .kept import KeptRead
from .phase_cubics import cubic_angles, hermite_cubics, node_extrema

__all__ = ["LookupTable", "TableReader", "build_table", "table_request", "PHASE_POINTS", "TOLERANCE_DEG",
           "MIN_TOLERANCE_DEG", "MAX_TABLE_CELLS", "LEG_JOINTS", "TABLE_JOINTS", "TABLE_FIELDS"]

#: Phase nodes per gait cycle (cubic Hermite between them: about 0.001 deg from the planner).
PHASE_POINTS = 128
#: Largest deviation (deg) of linear interpolation in speed from the planner, at an interval's midpoint.
TOLERANCE_DEG = 0.003
#: Finest tolerance accepted, deg: a tenth of what the cubic in phase itself deviates (about 0.001 deg
#: at 128 phase nodes), below which more speed nodes buy nothing (1e-9 deg asked for 23 GiB).
MIN_TOLERANCE_DEG = 1e-4
#: Most speed x phase nodes a table may have (as trajectories cap their samples): building and writing
#: cost about 2 kB a node, so the largest table stays near 1 GB (2,178 speeds x 128 phases at the
#: finest tolerance fit; a table on a microcontroller is far smaller).
MAX_TABLE_CELLS = 1 << 19
#: The leg joints (right leg; the left leg follows half a cycle later).
LEG_JOINTS = ("hip", "knee")
#: Joints whose curves the table holds (right side; the left side is half a cycle later).
TABLE_JOINTS = (*LEG_JOINTS, "shoulder")
#: The `PlanRequest` fields a table is built from (the rest shape samples in time, which a table has not).
TABLE_FIELDS = ("population", "gait", "height_cm", "leg_length_m", "model_set", "extrapolate", "method",
                "shoulder_factor", "shoulder")
#: Phase step (cycles) of the central difference that gives the slopes in phase.
_SLOPE_STEP_CYCLES = 1e-6
#: Intervals between two kinks before refinement (below v_lo, the walk -> run band, elsewhere per m/s).
_START_INTERVALS = 8
_START_STEP_MPS = 0.1
#: Most halvings of one interval (the smallest is 2^-12 of its first width).
_MAX_REFINEMENTS = 12


@dataclass(frozen=True)
class LookupTable:
    """Hip, knee and shoulder angles of the right side on a speed x phase grid, and stride frequency.

    Attributes
    ----------
    speeds_mps : ndarray
        (S,) speed nodes, m/s, increasing, from 0 to `top_speed_mps`.
    phase_points : int
        P, phase nodes ``k / P`` (cycles of the right leg, 0 = right heel contact), k = 0 .. P - 1.
    angles_deg : dict
        ``"hip"``, ``"knee"``, ``"shoulder"`` -> (S, P) angle, deg (hip = thigh to the vertical,
        shoulder = upper arm to the vertical; flexion / forward positive).
    slopes_dpc : dict
        The same joints -> (S, P) d angle / d phase, deg per cycle.
    stride_speeds_mps, stride_frequency_hz : ndarray
        (G,) the planner's speed grid, m/s, and stride frequency there, Hz (linear between).
    shoulder_factor : float
        The shoulder factor the shoulder column was sampled with.
    info : dict
        The plan's record (`SpeedPlan.info`), ``coefficients`` (the coefficient file's path,
        ``values_version``, ``content_sha256``, ``values_note``) and the table's options.
    plan : SpeedPlan or None
        The plan sampled (to check the table against it).
    """

    speeds_mps: np.ndarray
    phase_points: int
    angles_deg: dict
    slopes_dpc: dict
    stride_speeds_mps: np.ndarray
    stride_frequency_hz: np.ndarray
    shoulder_factor: float
    info: dict = field(default_factory=dict)
    shoulder: str = "data"
    plan: object = field(default=None, compare=False, repr=False)

    @property
    def top_speed_mps(self) -> float:
        """Highest speed the table covers, m/s."""
        return float(self.speeds_mps[-1])

    def hermite_cubics(self) -> np.ndarray:
        """(S, 3, P, 4) power coefficients of the cubics in phase (`phase_cubics.hermite_cubics`), computed once.

        Speed node, joint (`TABLE_JOINTS`), phase interval, coefficient on t in [0, 1): what `TableReader`
        reads (as plain floats) and `angles_of` (as an array); read-only.
        """
        cached = self.__dict__.get("_cubics")
        if cached is None:
            cached = hermite_cubics(self.angles_deg, self.slopes_dpc, TABLE_JOINTS, self.phase_points)
            object.__setattr__(self, "_cubics", cached)
        return cached

    def angles_of(self, speeds_mps: np.ndarray, phases: np.ndarray) -> np.ndarray:
        """`TableReader.angles` of many points at once, bit for bit: (N, 6) setpoints (deg) in `JOINTS` order.

        ``speeds_mps`` (m/s, in [0, top]) and ``phases`` (cycles) are 1-D float arrays of one length N: the
        reader's speed interval and phase cells and its products in its order, elementwise
        (`phase_cubics.cubic_angles`; `max_error_deg` of `gaitdata.exports.table` checks a table at 10^5 points so).
        """
        return cubic_angles(self.hermite_cubics(), self.speeds_mps, speeds_mps, phases)

    def reader(self) -> "TableReader":
        """The table's plain-float reader (`TableReader`), built once and shared (its reads are pure)."""
        cached = self.__dict__.get("_reader")
        if cached is None:
            cached = TableReader(self)
            object.__setattr__(self, "_reader", cached)
        return cached


def table_request(request: PlanRequest | None, options: dict, *, what: str = "a table") -> PlanRequest:
    """The `PlanRequest` a table is built from: ``request`` with the keyword ``options`` replacing its fields.

    Refuses (one line) a field a table cannot hold: a start phase, lead leg, cadence or amplitude
    factor or template library (a table samples the model's own gait over one cycle at every speed).
    """
    request = PlanRequest.of(request, **options)
    defaults = PlanRequest()
    unused = [name for name in ("start_phase", "lead", "cadence_factor", "amplitude_factor", "templates", "shapes")
              if getattr(request, name) != getattr(defaults, name)]
    if unused:
        raise InputValueError(f"{what} takes no {', '.join(unused)} (it samples the model's own gait, with the "
                              f"coefficient file's templates, over a whole cycle at every speed); give only "
                              f"{', '.join(TABLE_FIELDS)}")
    return request


def build_table(model, *, request: PlanRequest | None = None, max_speed_mps=None, phase_points: int = PHASE_POINTS,
                tolerance_deg: float = TOLERANCE_DEG, **options) -> LookupTable:
    """Sample the planner on a speed x phase grid for one population, body size and model set.

    Parameters
    ----------
    model : GaitModel
    request : PlanRequest, optional
        The plan's options (`TABLE_FIELDS`: population, gait, height_cm, leg_length_m, model_set,
        extrapolate, method, shoulder_factor, shoulder; as `plan_trajectory`), as the other
        commands take them.
    **options
        `PlanRequest`'s fields as keywords (``population="child"``, ...), replacing the request's
        (the keywords of before: ``build_table(model, population="child")`` works unchanged).
    max_speed_mps : float, optional
        Top of the table, m/s. Default: the top of the speeds the gaits cover without a gap from 0.
    phase_points : int
        Phase nodes per cycle (>= 16).
    tolerance_deg : float
        Speed-node refinement tolerance, deg (at least `MIN_TOLERANCE_DEG`); the table has at most
        `MAX_TABLE_CELLS` speed x phase nodes.

    Returns
    -------
    LookupTable

    Raises
    ------
    InputValueError, SpeedDomainError
        Bad options; a top speed the planner refuses (the very errors of `plan_trajectory`).
    TypeError
        A keyword that is no `PlanRequest` field (as before).
    """
    request = table_request(request, options)
    options = {name: getattr(request, name) for name in TABLE_FIELDS[:7]}
    height_cm, leg_length_m, extrapolate = request.height_cm, request.leg_length_m, request.extrapolate
    shoulder = request.shoulder
    factor = check_shoulder_factor(request.shoulder_factor)
    points = _phase_points(phase_points)
    tolerance = check_positive(tolerance_deg, "tolerance", "deg")
    if tolerance < MIN_TOLERANCE_DEG:
        raise InputValueError(f"tolerance {tolerance:g} deg is finer than {MIN_TOLERANCE_DEG:g} deg, a tenth of what "
                              f"the table's cubic in phase deviates anyway (about 0.001 deg at {PHASE_POINTS} phase "
                              f"nodes); give a tolerance >= {MIN_TOLERANCE_DEG:g} deg (default {TOLERANCE_DEG:g})")
    top = (gait_top_speed_mps(model, options) if max_speed_mps is None
           else check_positive(max_speed_mps, "top speed", "m/s"))
    plan = plan_speed_grid(model, [0.0, top], intervals=[(0.0, top)], uses_arm=shoulder == "data", **options)
    shoulders = {"shoulder_factor": factor, "shoulder": shoulder}
    rule = PlanEvaluator(plan, factor, shoulder).shoulder_rule   # checks the rule; "paper" without arm data
    phases = np.arange(points) / points
    speeds = _refined_speeds(plan, top, phases, tolerance, shoulders)
    angles = _sample(plan, speeds, phases, shoulders)
    ahead = _sample(plan, speeds, phases + _SLOPE_STEP_CYCLES, shoulders)
    behind = _sample(plan, speeds, phases - _SLOPE_STEP_CYCLES, shoulders)
    slopes = {j: (ahead[j] - behind[j]) / (2 * _SLOPE_STEP_CYCLES) for j in TABLE_JOINTS}
    keep = plan.grid_mps <= top
    info = dict(plan.info, coefficients=coefficients_record(model), shoulder_factor=factor, shoulder=shoulder,
                shoulder_rule=SHOULDER_RULE_TEXT[rule], phase_points=points, tolerance_deg=tolerance,
                top_speed_mps=top, height_cm=height_cm, leg_length_option_m=leg_length_m,
                extrapolate=bool(extrapolate))
    if rule != shoulder:
        info["notes"] = [fallback_note(info)]
    return LookupTable(speeds, points, angles, slopes, plan.grid_mps[keep].copy(),
                       plan.stride_frequency_hz[keep].copy(), factor, info, shoulder, plan)


def _phase_points(value) -> int:
    if isinstance(value, bool) or not isinstance(value, (int, np.integer)) or not 16 <= value <= 4096:
        raise InputValueError(f"phase points {value!r} must be a whole number from 16 to 4096")
    return int(value)


def gait_top_speed_mps(model, options: dict) -> float:
    """The highest speed reached from standing without a gap between the gaits' domains, m/s."""
    info = plan_speed_grid(model, [0.0], **options).info
    domains = sorted(tuple(d) for d in info["speed_domains_mps"].values())
    top = domains[0][1]
    for lo, hi in domains[1:]:
        if lo <= top:
            top = max(top, hi)
    return float(top)


def _kinks(plan, top: float) -> np.ndarray:
    """Speeds where the planner's values may bend sharply: standing, domain ends, the walk -> run band."""
    marks = [0.0, plan.lowest_speed_mps, top]
    marks += list(plan.transition_mps or ())
    for tables in plan.gaits.values():
        marks += [tables.floor_mps, *tables.domain]
    return np.unique([m for m in marks if 0.0 <= m <= top])


def _start_nodes(plan, top: float) -> np.ndarray:
    """Nodes between the kinks: `_START_INTERVALS` below v_lo and across the band, else every 0.1 m/s."""
    kinks = _kinks(plan, top)
    band = plan.transition_mps
    nodes = [kinks]
    for lo, hi in zip(kinks[:-1], kinks[1:]):
        special = hi <= plan.lowest_speed_mps or (band is not None and band[0] <= lo and hi <= band[1])
        count = _START_INTERVALS if special else max(1, math.ceil((hi - lo) / _START_STEP_MPS))
        nodes.append(np.linspace(lo, hi, count + 1))
    return np.unique(np.concatenate(nodes))


def _refined_speeds(plan, top: float, phases: np.ndarray, tolerance: float, shoulders: dict) -> np.ndarray:
    """Halve every interval whose linearly interpolated midpoint is further than ``tolerance`` from the plan.

    Or whose envelope there (the nodes' lowest and highest setpoints, interpolated: `envelope_deg`)
    is further than ``tolerance`` from the interpolated cycle's own: where two extrema of a joint
    swap which is the lower (the knee's two extensions), a node interval's envelope is loose by
    about a quarter of their difference's change across it. Only the halves of the intervals
    split in a round are checked in the next.
    """
    nodes = _start_nodes(plan, top)
    _check_cells(nodes.size, phases.size, tolerance)
    values = _sample(plan, nodes, phases, shoulders)
    check = np.ones(nodes.size - 1, dtype=bool)
    for _ in range(_MAX_REFINEMENTS):
        index = np.flatnonzero(check)
        mids = 0.5 * (nodes[index] + nodes[index + 1])
        exact = _sample(plan, mids, phases, shoulders)
        error = np.zeros(mids.size)
        for joint in TABLE_JOINTS:
            left, right = values[joint][index], values[joint][index + 1]
            linear = 0.5 * (left + right)
            error = np.maximum(error, np.abs(linear - exact[joint]).max(axis=1))
            loose_low = linear.min(axis=1) - 0.5 * (left.min(axis=1) + right.min(axis=1))
            loose_high = 0.5 * (left.max(axis=1) + right.max(axis=1)) - linear.max(axis=1)
            error = np.maximum(error, np.maximum(loose_low, loose_high))
        split = error > tolerance
        if not split.any():
            break
        _check_cells(nodes.size + int(split.sum()), phases.size, tolerance)
        order = np.argsort(np.concatenate([nodes, mids[split]]), kind="stable")
        nodes = np.concatenate([nodes, mids[split]])[order]
        values = {j: np.concatenate([values[j], exact[j][split]])[order] for j in TABLE_JOINTS}
        fresh = np.concatenate([np.zeros(order.size - int(split.sum()), dtype=bool),
                                np.ones(int(split.sum()), dtype=bool)])[order]
        check = fresh[:-1] | fresh[1:]
    return nodes


def _check_cells(speeds: int, phases: int, tolerance: float) -> None:
    """Refuse (one line) a table of more than `MAX_TABLE_CELLS` speed x phase nodes, before it is sampled."""
    if speeds * phases > MAX_TABLE_CELLS:
        raise InputValueError(
            f"the table would need at least {speeds} speeds x {phases} phases = {speeds * phases} nodes at a tolerance "
            f"of {tolerance:g} deg; at most {MAX_TABLE_CELLS} are built: give a larger tolerance or fewer phase points"
        )


def _sample(plan, speeds: np.ndarray, phases: np.ndarray, shoulders: dict) -> dict:
    """Right hip, knee and shoulder angles (deg) of the plan, (len(speeds), len(phases)) each."""
    grid_phase = np.broadcast_to(phases, (speeds.size, phases.size))
    grid_speed = np.broadcast_to(speeds[:, None], grid_phase.shape)
    angles = plan_angles(plan, grid_phase, grid_speed, **shoulders)
    return {j: np.ascontiguousarray(angles[f"{j}_right_deg"]) for j in TABLE_JOINTS}


class TableReader:
    """Plain-float reads of a `LookupTable`, one per control tick (what `GaitController` calls).

    The controller reads a table only through these members, so that any table with a
    ``reader()`` giving them (the compact harmonic table of the C export too) drives it:

    - ``top_speed_mps``: the highest speed covered, m/s;
    - ``angles(speed_mps, phase)``: the six setpoints (deg) in `JOINTS` order at a speed in
      ``[0, top]`` and the right leg's phase (cycles; only its fraction is used);
    - ``stride_frequency_hz(speed_mps)``: stride frequency, Hz, at a speed in ``[0, top]``;
    - ``stride_length_m(speed_mps)``: stride length ``v / f(v)``, m, at a speed in ``[0, top]``
      (at 0 its limit, the slope of ``v`` over ``f`` on the first grid interval);
    - ``envelope_deg(speed_mps)``: the lowest and highest setpoint over a whole cycle (two lists
      of six, deg, `JOINTS` order) at a speed in ``[0, top]``, never narrower than the table's
      own curves there;
    - ``motion(speed_mps, phase)``: the setpoints and their derivatives in phase and speed (the
      controller's feed-forward, `GaitController`).

    Interpolation: cubic Hermite in phase (the table's values and slopes), linear in speed;
    stride frequency linear on the planner's grid. The envelope is linear in speed between the
    extrema of each speed node's cubics (found exactly), which can only be wider than the true
    envelope of the interpolated curves (the extremum of a weighted mean is within the weighted
    mean of the extrema). No argument is checked: a reader is called with values the controller
    has already checked.
    """

    def __init__(self, table: "LookupTable"):
        points = table.phase_points
        self.top_speed_mps = float(table.speeds_mps[-1])
        self._points = points
        self._nodes = [float(v) for v in table.speeds_mps]
        self._inverse = [1.0 / (b - a) for a, b in zip(self._nodes[:-1], self._nodes[1:])]
        self._last_node = len(self._nodes) - 2
        self._neighbours = _neighbours(self._nodes, self._inverse)
        cubics = table.hermite_cubics()
        coefficients = cubics.ravel().tolist()
        self._coefficients = coefficients
        # the same cubics as tuples (one index each), for `motion`: (node, joint, phase interval) -> c0, c1, c2,
        # c3 and the derivatives' 2 c2 and 3 c3 (the very products `motion` would form each tick: the same bits)
        c2, c3 = cubics[..., 2], cubics[..., 3]
        self._cubics = list(map(tuple, np.stack([cubics[..., 0], cubics[..., 1], c2, c3, 2.0 * c2, 3.0 * c3],
                                                axis=-1).reshape(-1, 6).tolist()))
        self._node_stride = 4 * points * len(TABLE_JOINTS)
        self._standing = KeptRead()
        self._half_cycle = 0.5 * points
        self._knee_offset = 4 * points   # the knee's coefficients follow the hip's at each speed node
        self._shoulder_offset = 8 * points   # and the shoulder's the knee's
        self._grid = [float(v) for v in table.stride_speeds_mps]
        values = [float(v) for v in table.stride_frequency_hz]
        self._stride_low = values
        self._stride_slope = [(b - a) / (h - g) for a, b, g, h in zip(values[:-1], values[1:], self._grid[:-1],
                                                                      self._grid[1:])]
        self._last_grid = len(self._grid) - 2
        first = next((s for s in self._stride_slope if s > 0.0), 0.0)
        self._length_at_rest = 1.0 / first if first > 0.0 else 0.0
        self._lows, self._highs = node_extrema(cubics)

    def stride_frequency_hz(self, speed_mps: float) -> float:
        """Stride frequency (Hz) at a speed in [0, top], linear on the planner's grid."""
        grid = self._grid
        i = bisect_right(grid, speed_mps) - 1
        if i > self._last_grid:
            i = self._last_grid
        return self._stride_low[i] + (speed_mps - grid[i]) * self._stride_slope[i]

    def stride_length_m(self, speed_mps: float) -> float:
        """Stride length (m) at a speed in [0, top]: ``v / f(v)``, its limit at 0."""
        if speed_mps <= 0.0:
            return self._length_at_rest
        frequency = self.stride_frequency_hz(speed_mps)
        return speed_mps / frequency if frequency > 0.0 else self._length_at_rest

    def envelope_deg(self, speed_mps: float) -> tuple[list, list]:
        """Lowest and highest setpoint over a cycle (deg, `JOINTS` order) at a speed in [0, top]."""
        i, w = self._interval(speed_mps)
        a, b = self._lows[i], self._lows[i + 1]
        hip, knee, shoulder = a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])
        low = [hip, hip, knee, knee, shoulder, shoulder]      # JOINTS order: a side's envelope is the other's
        a, b = self._highs[i], self._highs[i + 1]
        hip, knee, shoulder = a[0] + w * (b[0] - a[0]), a[1] + w * (b[1] - a[1]), a[2] + w * (b[2] - a[2])
        return low, [hip, hip, knee, knee, shoulder, shoulder]

    def angles(self, speed_mps: float, phase: float) -> list:
        """Setpoints (deg) in `JOINTS` order at a speed in [0, top] and right-leg phase (cycles).

        Written out joint by joint (no inner loop): `reset`, `angles_at` and the standing pose read it; a
        tick reads `motion`, which shares its speed interval and phase cells (`_interval`, `_cells`).
        """
        i, w = self._interval(speed_mps)
        c, up = self._coefficients, self._node_stride
        j, t, jl, tl = self._cells(phase)
        # Each joint: the cubic at speed node i, then at node i + 1 (``up`` further), then linear in speed.
        o = i * up + 4 * jl
        a = c[o] + tl * (c[o + 1] + tl * (c[o + 2] + tl * c[o + 3]))
        o += up
        hip_left = a + w * (c[o] + tl * (c[o + 1] + tl * (c[o + 2] + tl * c[o + 3])) - a)
        o = i * up + 4 * j
        a = c[o] + t * (c[o + 1] + t * (c[o + 2] + t * c[o + 3]))
        o += up
        hip_right = a + w * (c[o] + t * (c[o + 1] + t * (c[o + 2] + t * c[o + 3])) - a)
        o = i * up + self._knee_offset + 4 * jl
        a = c[o] + tl * (c[o + 1] + tl * (c[o + 2] + tl * c[o + 3]))
        o += up
        knee_left = a + w * (c[o] + tl * (c[o + 1] + tl * (c[o + 2] + tl * c[o + 3])) - a)
        o = i * up + self._knee_offset + 4 * j
        a = c[o] + t * (c[o + 1] + t * (c[o + 2] + t * c[o + 3]))
        o += up
        knee_right = a + w * (c[o] + t * (c[o + 1] + t * (c[o + 2] + t * c[o + 3])) - a)
        o = i * up + self._shoulder_offset + 4 * jl
        a = c[o] + tl * (c[o + 1] + tl * (c[o + 2] + tl * c[o + 3]))
        o += up
        shoulder_left = a + w * (c[o] + tl * (c[o + 1] + tl * (c[o + 2] + tl * c[o + 3])) - a)
        o = i * up + self._shoulder_offset + 4 * j
        a = c[o] + t * (c[o + 1] + t * (c[o + 2] + t * c[o + 3]))
        o += up
        shoulder_right = a + w * (c[o] + t * (c[o + 1] + t * (c[o + 2] + t * c[o + 3])) - a)
        return [hip_left, hip_right, knee_left, knee_right, shoulder_left, shoulder_right]


    def motion(self, speed_mps: float, phase: float) -> tuple[list, list, list, list, list, list]:
        """The setpoints and their partial derivatives at a speed in [0, top] and right-leg phase (cycles).

        Returns six lists in `JOINTS` order: the angle (deg), d/d phase (deg per cycle), d^2/d phase^2
        (deg per cycle^2), d/d speed (deg per m/s), d^2/(d phase d speed) (deg per cycle per m/s) and
        d^2/d speed^2 (deg per (m/s)^2). The same cubics as `angles` (the angle
        is `angles`' to rounding), differentiated: what the controller's feed-forward needs. Linear
        in speed, the table's curvature in speed is the step of the speed slope to the nearer
        neighbouring interval over the distance between the intervals' middles.
        """
        return self._read(speed_mps, phase, None)

    def motion_rates(self, speed_mps: float, phase: float, phase_rate: float, shape_rate: float,
                     phase_accel: float, shape_accel: float) -> tuple[list, list, list]:
        """The setpoints (deg), their velocities (deg/s) and accelerations (deg/s^2) at a speed and phase.

        Bit for bit ``target_motion(motion(speed_mps, phase), phase_rate, shape_rate, phase_accel,
        shape_accel)`` with the angles first (`gaitdata.controller.feedforward`: the rates in cycles/s,
        m/s^2, cycles/s^2 and m/s^3), without building the six lists of partials: what a tick reads.
        """
        rates = (phase_rate, shape_rate, phase_accel, shape_accel)
        if speed_mps == 0.0:    # standing: every tick reads the same point at rest (kept: `KeptRead`)
            return self._standing.read((speed_mps, phase, *rates), self._read, speed_mps, phase, rates)
        return self._read(speed_mps, phase, rates)

    def _read(self, speed_mps: float, phase: float, rates: tuple | None) -> tuple:
        """`motion` (``rates`` None: the six partials) or `motion_rates` (the angles and the chain rule's rates).

        One pass over the six joints for both, so that the arithmetic is written once: per joint the
        cubic at speed nodes i and i + 1 (and the neighbour's, for d^2/d speed^2), then either form.
        """
        i, w = self._interval(speed_mps)
        inverse = self._inverse[i]
        points = self._points
        j, t, jl, tl = self._cells(phase)
        square = 2.0 * points * points    # d^2/dt^2 of the cubic is 2 (c2 + 3 c3 t)
        extra, sign, curvature_scale, other_inverse = self._neighbours[w >= 0.5][i]
        cubics, up = self._cubics, self._node_stride // 4
        cells = ((jl, tl, tl * tl), (j, t, t * t))     # JOINTS order: the left side first
        base, shift = i * up, (extra - i) * up
        if rates is None:
            out: tuple = ([], [], [], [], [], [])
        else:       # the chain rule of `target_motion`, its products in its order
            phase_rate, shape_rate, phase_accel, shape_accel = rates
            p2, pv, v2 = phase_rate * phase_rate, 2.0 * phase_rate * shape_rate, shape_rate * shape_rate
            out = ([], [], [])
        for offset in (0, points, 2 * points):
            for cell, x, xx in cells:
                o = base + offset + cell
                c0, c1, c2, c3, d2, d3 = cubics[o]
                a = c0 + x * (c1 + x * (c2 + x * c3))      # as `angles` (the same rounding)
                da = c1 + d2 * x + d3 * xx
                dda = c2 + d3 * x
                c0, c1, c2, c3, d2, d3 = cubics[o + up]
                b = c0 + x * (c1 + x * (c2 + x * c3))
                db = c1 + d2 * x + d3 * xx
                ddb = c2 + d3 * x
                step, slope_step = b - a, db - da
                slope = (da + w * slope_step) * points
                curvature = (dda + w * (ddb - dda)) * square
                here = step * inverse
                slope_by_speed = slope_step * points * inverse
                if sign:
                    c0, c1, c2, c3, _, _ = cubics[o + shift]
                    e = c0 + x * (c1 + x * (c2 + x * c3))
                    there = ((e - b) if sign > 0.0 else (a - e)) * other_inverse
                    by_speed2 = (there - here) * curvature_scale
                else:
                    by_speed2 = 0.0
                if rates is None:
                    for column, value in zip(out, (a + w * step, slope, curvature, here, slope_by_speed, by_speed2)):
                        column.append(value)
                else:
                    out[0].append(a + w * step)
                    out[1].append(slope * phase_rate + here * shape_rate)
                    out[2].append(curvature * p2 + slope_by_speed * pv + by_speed2 * v2 + slope * phase_accel
                                  + here * shape_accel)
        return out

    def _interval(self, speed_mps: float) -> tuple[int, float]:
        """The speed interval ``i`` holding a speed in [0, top] and the fraction ``w`` of the way through it."""
        nodes = self._nodes
        i = bisect_right(nodes, speed_mps) - 1
        if i > self._last_node:
            i = self._last_node
        return i, (speed_mps - nodes[i]) * self._inverse[i]

    def _cells(self, phase: float) -> tuple[int, float, int, float]:
        """The phase cell and the fraction through it of the right leg (``j``, ``t``) and the left (half a cycle on)."""
        points = self._points
        right = (phase - math.floor(phase)) * points
        j = int(right)
        if j >= points:            # a phase a hair below a whole cycle
            j, right = points - 1, float(points)
        t = right - j
        left = right + self._half_cycle
        if left >= points:
            left -= points
        jl = int(left)
        tl = left - jl
        return j, t, jl, tl


def _neighbours(nodes: list, inverse: list) -> tuple[list, list]:
    """For `TableReader.motion`'s d^2/d speed^2: per speed interval, its neighbour below and above.

    Linear in speed, the table's curvature in speed sits in the slopes' steps at the nodes (dense
    where it is large): the step to the nearer neighbour (below in the interval's lower half,
    above in its upper half) over the distance between the two intervals' middles. The neighbour
    shares a node with interval i; each entry is its other node ``extra``, the side (+1 above, -1
    below, 0 none: the first interval has none below, the last none above), 1 / that distance
    (signed) and the neighbour's 1 / width. Indexed ``[w >= 0.5][i]``.
    """
    last = len(nodes) - 2
    below, above = [], []
    for i in range(last + 1):
        for side, other, extra, out in ((-1.0, i - 1, i - 1, below), (1.0, i + 1, i + 2, above)):
            if 0 <= other <= last:
                scale = side / (0.5 * (nodes[max(i, other) + 1] - nodes[min(i, other)]))
                out.append((extra, side, scale, inverse[other]))
            else:
                out.append((i, 0.0, 0.0, 0.0))
    return below, above
