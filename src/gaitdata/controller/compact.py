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

`build_compact_table` (`gaitdata.controller.compact_build`, importable from here as before) builds
the table; `compact_error_deg` measures it against the planner densely (every phase of a 1024-point
cycle, both sides, at every node, 7 points inside every speed interval and 2000 evenly spaced
speeds), and the build records it and the data size (``info["max_error_deg"]``, ``info["data_bytes"]``).
"""

from __future__ import annotations

import math
from bisect import bisect_right
from dataclasses import dataclass, field

import numpy as np

from ..trajectory.control_points import STANDING_POSE_DEG
from ..trajectory.hermite import centred_slopes, cubic_coefficients
from ..trajectory.output import JOINTS
from ..trajectory.shapes import blend_weight
from .kept import KeptRead
from .table import TABLE_JOINTS

__all__ = ["CompactTable", "CompactReader", "stride_slopes", "HARMONICS",
           "COMPACT_TOLERANCE_DEG", "CODE_MAX", "ENVELOPE_STEP_DEG"]

#: Harmonics per joint (the Fourier series' highest k).
HARMONICS = {"hip": 12, "knee": 16, "shoulder": 12}
#: Speed nodes are added until the table is within this of the planner at the check points (deg).
COMPACT_TOLERANCE_DEG = 0.06
#: Most multiply-adds in one matrix product of `_fourier_sums` (OpenBLAS runs a product of up to 2^18 on one
#: thread, and splits a larger one among threads, whose start and wait cost more than the arithmetic here).
_ONE_THREAD_PRODUCT = 1 << 18
#: Largest code magnitude (16-bit signed).
CODE_MAX = 32767
#: The envelope's step, deg: a power of two, so code x step is exact in float32 (C == Python); it widens
#: each bound by less than one step (outward), and 16 bits hold +-256 deg (every joint range is inside).
#: As float32 the envelope took 24 B per speed interval; as int16 12 B (the adult 1.80 m table: 756 B).
ENVELOPE_STEP_DEG = 1.0 / 128.0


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
        interval (never narrower than the table's curves there; see `gaitdata.controller.compact_build`),
        whole multiples of `ENVELOPE_STEP_DEG` (`envelope_codes`).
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
        """The table's plain-float reader (`CompactReader`), built once and shared (its reads are pure)."""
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
            for side, series in zip(("right", "left"), _fourier_sums(values, phases, self.harmonics[joint])):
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
        self._standing = KeptRead()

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
        rule below ``v_lo``. Nothing more is stored than for `angles` (but the read at speed 0, `KeptRead`).
        """
        if speed_mps == 0.0:    # standing: every tick reads the same point at rest
            return self._standing.read((speed_mps, phase), self._motion, speed_mps, phase)
        return self._motion(speed_mps, phase)

    def _motion(self, speed_mps: float, phase: float) -> tuple[list, list, list, list, list, list]:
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


def _fourier_sums(values: np.ndarray, phases: np.ndarray, order: int) -> tuple[np.ndarray, np.ndarray]:
    """(n, p) right and left sides' series: ``values @ _basis(phases + shift, order)``, shift 0 and 1/2.

    The products are taken a few phases (columns) at a time (`_column_width`): each column of a
    product is its own dot products, the same sums as in one product of every phase, but a
    product this small runs on one thread, where a large one's threads cost more than its
    arithmetic on a loaded machine (9x the CPU of one thread, measured). When the phases are
    a grid that half a cycle maps onto itself (``k / P``, P a multiple of twice the width), the
    left side's basis is the right side's, columns rolled by P / 2 (checked bit for bit), so the
    left side's products are the right side's, rolled: the same columns in the same products.
    """
    right_basis = _basis(phases, order)
    left_basis = _basis(phases + 0.5, order)
    width = _column_width(values.shape[0], values.shape[1], phases.size)
    right = _products(values, right_basis, width)
    half = phases.size // 2
    if width and half % width == 0 and np.array_equal(left_basis, np.roll(right_basis, -half, axis=1)):
        return right, np.roll(right, -half, axis=1)
    return right, _products(values, left_basis, width)


def _column_width(rows: int, inner: int, columns: int) -> int:
    """Columns per product: the most of 32, 16, 8 that divides ``columns`` within `_ONE_THREAD_PRODUCT`; 0: one product.

    At least 8 (a multiple of the products' column blocks, so that every column lies in a whole
    block); with more rows than that allows, one product (whose threads then have work enough).
    """
    for width in (32, 16, 8):
        if columns % width == 0 and rows * inner * width <= _ONE_THREAD_PRODUCT:
            return width
    return 0


def _products(values: np.ndarray, basis: np.ndarray, width: int) -> np.ndarray:
    """``values @ basis``, ``width`` columns of ``basis`` at a time (0: in one product)."""
    if not width:
        return values @ basis
    out = np.empty((values.shape[0], basis.shape[1]))
    for begin in range(0, basis.shape[1], width):
        out[:, begin:begin + width] = values @ basis[:, begin:begin + width]
    return out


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


#: The builder's names, kept importable from here (they live in `gaitdata.controller.compact_build`,
#: which imports this module: a name read when first asked for, so neither module imports the other first).
_BUILDER_NAMES = ("build_compact_table", "compact_error_deg")


def __getattr__(name: str):
    """`build_compact_table` and `compact_error_deg` from `gaitdata.controller.compact_build`, where they live."""
    if name in _BUILDER_NAMES:
        from . import compact_build

        return getattr(compact_build, name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
