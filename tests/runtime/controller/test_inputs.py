"""The carrier input's faults (gaitdata.controller.inputs): a speed that is not finite or jumps is no tick's input.

Whole histories with faults are tests/runtime/test_controller_track.py's; here the rule, on the input alone
(a cheap test of its lines for the wheel's oldest-numpy run, which need no controller table).
"""

from __future__ import annotations

import math

import pytest

from gaitdata.controller.inputs import SPEED_JUMP_MPS, CarrierInput
from gaitdata.trajectory.profiles import MAX_ACCEL_MPS2


class _Carrier(CarrierInput):
    """The state the input reads: a speed-mode controller whose last speed was 1 m/s, its table's top 5 m/s."""

    def __init__(self):
        self._mode, self._previous_speed, self._top = "speed", 1.0, 5.0


@pytest.mark.parametrize("speed", [math.nan, math.inf, -math.inf, 1.0 + SPEED_JUMP_MPS + MAX_ACCEL_MPS2 * 0.01 + 1e-9])
def test_a_speed_that_is_not_finite_or_jumps_is_a_fault(speed):
    """NaN, +-inf, or more than SPEED_JUMP_MPS + MAX_ACCEL_MPS2 dt from the last speed: None, the last speed kept."""
    carrier = _Carrier()
    assert carrier._measured_or_none(0.01, speed, None) is None
    assert carrier._previous_speed == 1.0


def test_a_speed_within_the_jump_is_read_by_the_trapezoid_and_clipped_to_the_table():
    """1 -> 2 m/s in 10 ms is 15 mm; 2 -> 5.5 m/s would be a jump; 5 -> 5.5 m/s is read as the top, clipped."""
    carrier = _Carrier()
    assert carrier._measured_or_none(0.01, 2.0, None) == (pytest.approx(0.015, rel=1e-12), False, 2.0, False)
    assert carrier._measured_or_none(0.01, 5.5, None) is None
    carrier._previous_speed = 5.0
    assert carrier._measured_or_none(0.01, 5.5, None) == (pytest.approx(0.0525, rel=1e-12), False, 5.0, True)
