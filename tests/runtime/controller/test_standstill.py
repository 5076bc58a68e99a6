"""The standstill detector (`gaitdata.controller.standstill`) on its own, tick by tick."""

from __future__ import annotations

import pytest

from gaitdata.controller import StandstillDetector, StandstillThresholds
from gaitdata.errors import InputValueError


def test_exact_zeros_stop_a_moving_detector_after_the_zero_dwell():
    """Moving, then exact zeros at 5 ms ticks: standing at the tick where they have lasted zero_dwell_s (10 ms)."""
    limits = StandstillThresholds()
    detector = StandstillDetector(limits)
    detector.reset(moving=True)
    ticks = [detector.update(0.0, True, 0.005) for _ in range(4)]
    assert ticks == [False, True, False, False] and not detector.moving
    assert detector.zero_s == detector.quiet_s == 4 * 0.005 and limits.zero_dwell_s == 0.01


def test_a_clean_sensor_starts_after_a_tenth_of_a_millimetre():
    """After 0.125 s of exact zeros (quiet_s 0.1 s), increments of 0.03 mm start it at the fourth (0.12 mm)."""
    detector = StandstillDetector(StandstillThresholds())
    assert [detector.update(0.0, True, 0.0625) for _ in range(2)] == [False, False]
    ticks = [detector.update(3e-5, False, 0.0625) for _ in range(5)]
    assert ticks == [False, False, False, True, False] and detector.moving and detector.clean


def test_a_noisy_sensor_starts_after_five_millimetres_net_of_the_drift():
    """No quiet spell: 1 mm a millisecond (1 m/s), less the drift 0.02 m/s, crosses h = 5 mm at the sixth tick."""
    detector = StandstillDetector(StandstillThresholds())
    ticks = [detector.update(1e-3, False, 1e-3) for _ in range(7)]
    assert ticks == [False] * 5 + [True, False] and not detector.clean


def test_a_sensor_that_stops_moving_without_exact_zeros_stops_after_the_stop_cusum():
    """Moving, then a creep of 1 um a millisecond: standing at the 106th tick, when the shortfall reaches 2 mm."""
    detector = StandstillDetector(StandstillThresholds())
    detector.reset(moving=True)
    ticks = [detector.update(1e-6, False, 1e-3) for _ in range(110)]
    assert ticks.index(True) == 105 and not detector.moving       # 106 x (0.02 mm - 1 um) >= 2 mm > 105 x ...


def test_thresholds_of_a_preset_name_or_an_instance():
    """``of`` takes an instance as it is and a preset by name; an unknown name is refused naming the known ones."""
    own = StandstillThresholds(start_distance_m=0.5)
    assert StandstillThresholds.of(own) is own
    assert StandstillThresholds.of("gnss-10hz") == StandstillThresholds.gnss_10hz() != StandstillThresholds()
    with pytest.raises(InputValueError, match="standstill preset 'gps' is not known; use gnss-10hz"):
        StandstillThresholds.of("gps")
