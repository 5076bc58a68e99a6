"""The carrier tracker (`gaitdata.controller.tracker`): what the mutation check found untested."""

from __future__ import annotations

import math

from gaitdata.controller.tracker import CarrierTracker


def test_the_tracker_follows_a_constant_jerk_without_error():
    """Distances of a constant jerk of 3 m/s^3 from a steady 1 m/s, at 1 kHz: the estimate is the motion's exactly.

    The module's claim (the Taylor prediction holds a constant jerk): from the tracker reset at the true state,
    distance, speed, acceleration and jerk stay within 1e-9 of the motion's for 2 s (a wrong term of the
    prediction leaves an error of the jerk's size).
    """
    jerk, dt = 3.0, 0.001
    tracker = CarrierTracker(2.0 * math.pi * 5.0)
    tracker.reset(0.0, 1.0)
    tracker.jerk_mps3 = jerk
    for k in range(1, 2001):
        t = k * dt
        tracker.update(t + jerk * t ** 3 / 6.0, dt)
    assert abs(tracker.distance_m - (t + jerk * t ** 3 / 6.0)) < 1e-9
    assert abs(tracker.speed_mps - (1.0 + jerk * t * t / 2.0)) < 1e-9
    assert abs(tracker.accel_mps2 - jerk * t) < 1e-9 and abs(tracker.jerk_mps3 - jerk) < 1e-9
