"""`GaitController.resume`: the shape speed eased back in as a start from standing eases it, the carrier already moving.

After `GaitController.stop` the legs follow the lower of the carrier and the stop profile; when the
profile ends first, they stand while the carrier goes on. Lifting the stop at once made the shape
speed jump from its value then (0 when standing) to the carrier's speed in one tick: the gait's
whole amplitude within a millisecond (61,000-99,000 deg/s at 5 and 8 km/h, the 1.80 m adult and
the 1.154 m child, 1 kHz, 8 phases: `benchmarks/track.py`). `ResumeEasing` instead runs **the rest
of a start from standing**, with the shape speed's slope at the resume faded into the start's:

    v_shape = v smoothstep(x) + k s (1 - s / F)^2  (the second term for s < F only),
    x = x0 + s / T,  s = t - t_resume,  T = v_1 / RESUME_ACCEL_MPS2,  F = SLOPE_FADE_S,

``v`` the tick's tracked speed clipped to ``[0, top]`` (as step 6 of `gaitdata.controller.loop`
takes it: the easing follows a carrier whose speed changes), ``v_1`` that speed on the first tick
after the resume, and ``x0 = smoothstep^-1(v_shape_0 / v_1)``, ``v_shape_0`` the shape speed when
`GaitController.resume` was called: 0 after a finished stop (a whole start, mean acceleration
`RESUME_ACCEL_MPS2`, which reaches 5 km/h after 0.96 m, as the protocols' starts within about 1 m
do), the stop profile's speed during a stop (where that start would be at this speed: the shape
speed is continuous, and near the carrier's speed it levels off as a start does). ``k`` is the
shape speed's slope at the resume (the last tick's, ``v'`` of step 8) less the start's at ``x0``
(``6 RESUME_ACCEL_MPS2 x0 (1 - x0)``): so the slope is continuous too, and the feed-forward
velocity does not step (the stop's deceleration turns into the start's rise within ``F``; the
term is 0 from standing, where both slopes are 0). The sum is kept within ``[0, v]``. A shape speed
already at or above ``v_1`` ends the easing at once (the stop did not hold it back). The easing
ends when ``x`` reaches 1 and ``s`` reaches ``F``, and with a new `GaitController.stop`, a stop of
the carrier (the standstill detector's), or `GaitController.reset`.

Meanwhile the legs' distance gains at most the shape speed's (``(v_shape_previous + v_shape) dt /
2`` a tick, as the stop profile caps it during a stop): the cadence is the gait's own at the shape
speed, so the joints move exactly as in a start along that speed profile, and within a start's peak
velocities. The legs' distance falls behind the carrier's by the integral of ``v - v_shape`` over
the easing (``v T / 2`` from standing at a steady speed: 0.96 m at 5 km/h, 2.47 m at 8 km/h) and
follows it again tick by tick once the easing ends. (Following the carrier's distance all through,
the phase advancing by the carrier's distance over the shorter stride of the eased speed, took the
joints to 1.2-1.3x a start's peak velocity at 5 km/h: the legs shuffled.)
"""

from __future__ import annotations

import math

__all__ = ["RESUME_ACCEL_MPS2", "SLOPE_FADE_S", "ResumeEasing", "smoothstep", "inverse_smoothstep"]

#: Mean acceleration of the shape speed in a resume from standing, m/s^2 (its peak is 1.5x this).
RESUME_ACCEL_MPS2 = 1.0
#: Time over which the shape speed's slope at a resume fades into the start's, s.
SLOPE_FADE_S = 0.1


def smoothstep(x: float) -> float:
    """``3 x^2 - 2 x^3`` for x in [0, 1] (clipped)."""
    if x >= 1.0:
        return 1.0
    return x * x * (3.0 - 2.0 * x) if x > 0.0 else 0.0


def inverse_smoothstep(y: float) -> float:
    """The x in [0, 1] with ``smoothstep(x) == y``, for y in [0, 1] (the cubic's trigonometric root)."""
    return 0.5 - math.sin(math.asin(1.0 - 2.0 * y) / 3.0)


class ResumeEasing:
    """The shape speed after a resume (the module docstring's rule); ``active`` while it eases."""

    __slots__ = ("active", "_from_mps", "_slope_mps2", "_x", "_rate_per_s", "_since_s")

    def __init__(self) -> None:
        self.end()

    def begin(self, shape_mps: float, slope_mps2: float) -> None:
        """Ease from the shape speed (m/s) and its slope (m/s^2) at the resume (the next tick sets the length)."""
        self.active, self._from_mps, self._slope_mps2 = True, shape_mps, slope_mps2
        self._x, self._rate_per_s, self._since_s = 0.0, 0.0, 0.0

    def end(self) -> None:
        """No easing (a stop, the carrier's stop, a reset)."""
        self.active, self._from_mps, self._slope_mps2 = False, 0.0, 0.0
        self._x, self._rate_per_s, self._since_s = 1.0, 0.0, SLOPE_FADE_S

    def shape_mps(self, target_mps: float, dt: float) -> float:
        """The shape speed of this tick, m/s, from the clipped tracked speed (m/s) and the tick (s)."""
        if self._rate_per_s == 0.0:     # the first tick after the resume: where in a start the shape speed is
            if target_mps <= self._from_mps:
                self.active = False
                return target_mps
            self._x = inverse_smoothstep(self._from_mps / target_mps)
            self._rate_per_s = RESUME_ACCEL_MPS2 / target_mps
            self._slope_mps2 -= 6.0 * RESUME_ACCEL_MPS2 * self._x * (1.0 - self._x)     # k: less the start's slope
        self._x += dt * self._rate_per_s
        self._since_s += dt
        shape = target_mps * smoothstep(self._x)
        if self._since_s < SLOPE_FADE_S:
            rest = 1.0 - self._since_s / SLOPE_FADE_S
            shape += self._slope_mps2 * self._since_s * rest * rest
            return 0.0 if shape < 0.0 else (target_mps if shape > target_mps else shape)
        if self._x >= 1.0:
            self.active = False
        return shape
