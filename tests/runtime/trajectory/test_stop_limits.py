"""The safe stop's default limits (`default_stop_limits`) are an upper bound that a stop from any start can meet."""

from __future__ import annotations

import pytest
from hypothesis import example, given, settings
from hypothesis import strategies as st

from gaitdata import trajectory as tr
from gaitdata.trajectory.stop import SLOWING_SHARE, default_stop_limits, stop_top_mps

#: Starts of the property: the adult's walking and running domains (0.499-2.216 and 1.928-4.981 m/s at
#: the default 1.80 m, kept inside their ends), speeding up or slowing at up to 1 m/s^2 (`benchmarks/
#: safe_stop_grid.py` maps it). A slowing state was met only down to -0.25 m/s^2 from 0.6 m/s: the single cubic
#: from a fall at the bottom of walking lost the amplitude before the swing ended, and near the top of walking
#: (1.8-2.05 m/s at -0.5 to -1) the state itself asked more than the steady peaks + 3 %; both met now
#: (trajectory/stop.py: the deceleration eased off first, the limits bound that easing). Below walking a steep
#: fall (0.4 m/s at -1 m/s^2) is met by the held stop (tests/runtime/trajectory/test_stop_held.py); below 0.4 m/s
#: at -1 m/s^2 it is not (0.35 m/s keeps 88.3 % of the amplitude).
SPEEDS_MPS = st.floats(0.5, 4.88)
ACCELERATIONS_MPS2 = st.floats(-1.0, 1.0)


def _peaks(sizing) -> dict:
    return {quantity: {row["joint"]: row[f"peak_{quantity}"] for row in sizing.table.rows() if row["phase"] == "all"}
            for quantity in ("velocity_dps", "accel_dps2")}


@settings(max_examples=4)
@given(speed=SPEEDS_MPS, acceleration=ACCELERATIONS_MPS2, phase=st.floats(0.0, 0.999))
@example(speed=2.0, acceleration=0.0, phase=0.3)      # NOT met by the steady peaks at 2.0 m/s (50.8 s searched)
@example(speed=2.0, acceleration=0.5, phase=0.3)      # likewise at the top of its easing, 2.02 m/s
@example(speed=0.6, acceleration=0.25, phase=0.55)    # the easing's jerk: 0.7 % above the steady peaks + 3 %
@example(speed=0.5, acceleration=-0.25, phase=0.0)    # NOT met by the cubic: the swing ended below 90 % amplitude
@example(speed=2.05, acceleration=-1.0, phase=0.25)   # NOT met: the hip at the command above the steady peaks + 3 %
def test_a_default_stop_from_any_start_is_met_within_its_limits(model, speed, acceleration, phase):
    """From any start in the walking and running domains, rising or falling, the default stop is met and
    its own motion (sized again here) keeps within the limits, which bound the steady gait at the stop's top.
    """
    stop = tr.plan_safe_stop(model, speed_mps=speed, acceleration_mps2=acceleration, phase=phase, rate_hz=50)
    assert stop.ok, stop.note
    assert stop.stop_time_s < 15.0                      # found, not the search's 60 s end
    assert f"+{SLOWING_SHARE:.0%} for the slowing" in stop.limits["source"]
    sized = _peaks(tr.motor_sizing(model, stop.profile, start_phase=phase))
    top = stop_top_mps(speed, acceleration)
    steady = _peaks(tr.motor_sizing(model, top, duration_s=2.0))
    for quantity, limits in (("velocity_dps", stop.limits["velocity_dps"]), ("accel_dps2", stop.limits["accel_dps2"])):
        for joint, limit in limits.items():
            assert sized[quantity][joint] <= limit, (quantity, joint)
            assert limit >= steady[quantity][joint] * (1.0 + SLOWING_SHARE), (quantity, joint)


def test_default_limits_take_the_peaks_below_the_top(model):
    """At 2.0 m/s the knee's default acceleration limit is the steady gait's at 1.72 m/s (3 % above its own at 2.0)
    plus the slowing's 3 %; at 1.39 m/s (the peaks still rising with speed) it is the gait's own plus 3 %.
    """
    def steady(speed):
        return _peaks(tr.motor_sizing(model, speed, duration_s=2.0))["accel_dps2"]["knee_right"]

    at_two = default_stop_limits(model, 2.0)["accel_dps2"]["knee_right"]
    assert at_two > steady(2.0) * (1.0 + SLOWING_SHARE) * 1.02      # the peak below the top, not the top's
    assert at_two == pytest.approx(steady(1.72) * (1.0 + SLOWING_SHARE), rel=3e-3)
    assert default_stop_limits(model, 1.39)["accel_dps2"]["knee_right"] == pytest.approx(
        steady(1.39) * (1.0 + SLOWING_SHARE), rel=1e-3)
