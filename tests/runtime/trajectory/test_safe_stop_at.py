"""Safe stops (`gaitdata.trajectory.stop`): what the mutation check found untested."""

from __future__ import annotations

import pytest

from gaitdata.trajectory import plan_safe_stop, safe_stop_at, stride_frequency_hz


def test_the_swing_left_at_the_command_falls_at_the_stride_frequency_between_samples(model):
    """Commands 0.1 ms apart at 1.4 m/s (both within one 4 kHz sample of the run's phase): the swing left differs by
    f x 0.1 ms. The phase at the command was the last sample's before it, so both gave the same swing.
    """
    first, second = (safe_stop_at(model, 1.4, t_s, 100.0) for t_s in (1.0001, 1.0002))
    assert first.swing.keys() == second.swing.keys() == {"left"}
    falling = (first.swing["left"] - second.swing["left"]) / 1e-4
    assert falling == pytest.approx(stride_frequency_hz(model, 1.4), rel=1e-6)


def test_a_safe_stop_from_standing_is_no_stop(model):
    """Speed 0 at the command: nothing to stop (0 s, 0 m, met), and the trajectory stands at the standing pose."""
    stop = plan_safe_stop(model, speed_mps=0.0, phase=0.3, rate_hz=100.0)
    assert (stop.begins_s, stop.stop_time_s, stop.stop_distance_m, stop.swing, stop.ok, stop.hold_s) == (
        0.0, 0.0, 0.0, {}, True, 0.0)
    assert stop.note == "standing already: nothing to stop"
    angles = stop.trajectory.angles_deg
    assert stop.trajectory.time_s.size >= 2 and all((values == values[0]).all() for values in angles.values())
    assert (stop.trajectory.speed_mps == 0.0).all()
