"""The stand's timing rules (gaitdata.controller.emergency) by hand: cruising at the velocity limit, either end.

The stand's behaviour over whole histories is tests/runtime/test_controller_track.py's; here the rules
`_stand_accel` chooses by, on numbers whose answers are worked out by hand (and cheap: the wheel's
oldest-numpy run can choose these for the lines rather than a history of ticks).
"""

from __future__ import annotations

import math

import pytest

from gaitdata.controller import emergency


def test_a_long_way_at_a_low_velocity_limit_accelerates_cruises_and_brakes():
    """100 deg from rest at 1000 deg/s^2 within 100 deg/s: 0.1 s up (5 deg), 0.9 s at 100 deg/s, 0.1 s down."""
    assert emergency._time_to_stand(100.0, 0.0, 1000.0, 100.0) == pytest.approx(1.1, rel=1e-12)
    # moving away at 50 deg/s first brakes (0.05 s, 1.25 deg further), then the same rules
    assert emergency._time_to_stand(100.0, -50.0, 1000.0, 100.0) == pytest.approx(
        0.05 + 0.1 + (101.25 - 10.0) / 100.0 + 0.1, rel=1e-12)


def test_a_stand_that_cannot_be_made_in_time_or_without_passing_takes_the_top_acceleration():
    """Too far for the time (1.1 s > 0.3 s), too fast to stop short (floor 2500 > 1000 deg/s^2): a_max and its time.

    Standing already: a_max and no time.
    """
    assert emergency._stand_accel(0.0, 0.0, 100.0, 1000.0, 0.3, 0.001) == (1000.0, 0.0)  # standing already
    accel, seconds = emergency._stand_accel(100.0, 0.0, 100.0, 1000.0, 0.3, 0.001)
    assert accel == 1000.0 and seconds == pytest.approx(1.1, rel=1e-12)
    # 10 deg to go at 200 deg/s toward it, 10 ms ticks: stopping short needs 200^2 / (2 (10 - 2)) = 2500 deg/s^2
    accel, seconds = emergency._stand_accel(-10.0, 200.0, 400.0, 1000.0, 0.3, 0.01)
    assert accel == 1000.0
    assert seconds == pytest.approx((2.0 * math.sqrt(1000.0 * 10.0 + 0.5 * 200.0 ** 2) - 200.0) / 1000.0, rel=1e-12)
