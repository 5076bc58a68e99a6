"""The carrier's motion estimated from its distance (`CarrierTracker`): distance, speed, acceleration, jerk.

A discrete kinematic observer (an alpha-beta-gamma-delta filter) on the carrier's distance ``D``
(m; the integral of a measured speed, or a measured distance). Each tick of ``dt`` (s):

1. predict by the Taylor series: ``d += v dt + a dt^2 / 2 + j dt^3 / 6``,
   ``v += a dt + j dt^2 / 2``, ``a += j dt``;
2. correct by the residual ``r = D - d``: ``d += g0 r``, ``v += g1 r / dt``,
   ``a += g2 r / dt^2``, ``j += g3 r / dt^3``, with the gains that put all four poles of the
   error at ``rho = exp(-omega dt)`` (critically damped, ``omega = 2 pi speed_filter_hz``):
   ``g0 = 1 - rho^4``, ``g1 = (1 - rho)^2 (11 rho^2 + 14 rho + 11) / 6``,
   ``g2 = 2 (1 - rho)^3 (1 + rho)``, ``g3 = (1 - rho)^4`` (solved symbolically from
   ``det(z I - (I - g h) F) = (z - rho)^4``).

It follows a constant jerk without error (so a speed ramp, an S-curve's middle and a steady speed
exactly); it lags only where the jerk changes, by a speed error that dies out with the poles'
time constant ``1 / omega`` (32 ms at the default 5 Hz). The estimated speed ``v`` is what picks
the gait's shape (it has no white noise of the input in it: its transfer from a measured speed
falls with frequency squared), the legs' distance follows ``d`` (`GaitController`).
"""

from __future__ import annotations

import math

__all__ = ["CarrierTracker"]


class CarrierTracker:
    """Distance (m), speed (m/s), acceleration (m/s^2) and jerk (m/s^3) of the carrier from its measured distance.

    Parameters
    ----------
    omega : float
        Pole frequency, rad/s (``2 pi`` x the speed filter's Hz).

    Attributes
    ----------
    distance_m, speed_mps, accel_mps2, jerk_mps3 : float
        The estimate (the state).
    """

    def __init__(self, omega: float):
        self.omega = omega
        self.distance_m = self.speed_mps = self.accel_mps2 = self.jerk_mps3 = 0.0
        self._dt = -1.0
        self._gains = (0.0, 0.0, 0.0, 0.0)

    def reset(self, distance_m: float, speed_mps: float) -> None:
        """At this distance (m), moving steadily at this speed (m/s)."""
        self.distance_m, self.speed_mps, self.accel_mps2, self.jerk_mps3 = distance_m, speed_mps, 0.0, 0.0

    def update(self, distance_m: float, dt: float) -> None:
        """One tick of ``dt`` s (> 0) with the carrier's distance (m) at its end."""
        if dt != self._dt:
            rho = math.exp(-self.omega * dt)
            q = 1.0 - rho
            self._gains = (1.0 - rho ** 4, q * q * (11.0 * rho * rho + 14.0 * rho + 11.0) / 6.0,
                           2.0 * q * q * q * (1.0 + rho), q ** 4)
            self._dt = dt
        g0, g1, g2, g3 = self._gains
        v, a, j = self.speed_mps, self.accel_mps2, self.jerk_mps3
        d = self.distance_m + dt * (v + dt * (0.5 * a + dt * j / 6.0))
        v = v + dt * (a + 0.5 * dt * j)
        a = a + dt * j
        r = distance_m - d
        self.distance_m = d + g0 * r
        self.speed_mps = v + g1 * r / dt
        self.accel_mps2 = a + g2 * r / (dt * dt)
        self.jerk_mps3 = j + g3 * r / (dt * dt * dt)
