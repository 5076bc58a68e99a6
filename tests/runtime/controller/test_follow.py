"""The limiter's follower (`follow`) where the band and the acceleration limit conflict, and `braking_speed` at 0.

The module docstring's step 3: when the band and the acceleration limit conflict, the acceleration limit
wins -- the velocity changes by ``A dt`` at most, whatever the band asks.
"""

from __future__ import annotations

import pytest

from gaitdata.controller.limits import braking_speed, follow

V, A, DT = 100.0, 1000.0, 0.001


@pytest.mark.parametrize("y, u", [(1e-4, -50.0), (10.0 - 1e-4, 50.0)])
def test_too_fast_toward_an_edge_of_the_band_brakes_at_the_acceleration_limit(y, u):
    """At 50 deg/s a tenth of a millidegree from an edge of [0, 10] deg, the follower slows by exactly ``A dt``."""
    position, velocity, limited = follow(y, u, y, 0.0, V, A, DT, 0.0, 10.0)
    assert limited and velocity == pytest.approx(u - A * DT * (1 if u > 0 else -1), abs=1e-12)
    assert position == pytest.approx(y + velocity * DT, abs=1e-15)


def test_no_braking_speed_within_an_eighth_of_a_ticks_braking():
    """A distance at most ``A dt^2 / 8`` leaves no speed to brake from; an infinite acceleration any speed."""
    assert braking_speed(0.125 * A * DT * DT, A, DT) == 0.0 and braking_speed(1e-12, A, DT) == 0.0
    assert braking_speed(1.0, A, DT) > 0.0
    assert braking_speed(1e-12, float("inf"), DT) == float("inf") and braking_speed(0.0, float("inf"), DT) == 0.0
