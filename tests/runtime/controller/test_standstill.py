"""The standstill detector (`gaitdata.controller.standstill`) on its own, tick by tick."""

from __future__ import annotations

from gaitdata.controller import StandstillDetector, StandstillThresholds


def test_exact_zeros_stop_a_moving_detector_after_the_zero_dwell():
    """Moving, then exact zeros at 5 ms ticks: standing at the tick where they have lasted zero_dwell_s (10 ms)."""
    limits = StandstillThresholds()
    detector = StandstillDetector(limits)
    detector.reset(moving=True)
    ticks = [detector.update(0.0, True, 0.005) for _ in range(4)]
    assert ticks == [False, True, False, False] and not detector.moving
    assert detector.zero_s == detector.quiet_s == 4 * 0.005 and limits.zero_dwell_s == 0.01
