"""Safe stops (`gaitdata.trajectory.stop`): what the mutation check found untested."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.trajectory import plan_safe_stop, plan_trajectory, safe_stop_at, stride_frequency_hz
from gaitdata.trajectory.scurves import shortest_stop_s, stop_profile
from gaitdata.trajectory.shapes import blend_weight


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


def _amplitude_at_swing_end(model, trajectory, end_phase: float) -> float:
    """The standing amplitude (the planner's blend of speed / lowest walking speed) where the phase reaches
    ``end_phase``, as a share of the first sample's; 0 if the trajectory ends first.
    """
    lowest = model.speed_domain_mps(population="adult", gait="walk")[0]
    amplitude = np.where(trajectory.speed_mps < lowest, blend_weight(trajectory.speed_mps / lowest), 1.0)
    reached = int(np.searchsorted(trajectory.phase, end_phase))
    return float(amplitude[reached] / amplitude[0]) if reached < amplitude.size else 0.0


@pytest.mark.parametrize("phase", [0.1, 0.6])
def test_a_stop_from_slow_walking_is_the_shortest_whose_swing_ends_at_the_amplitude_kept(model, phase):
    """From 0.9 m/s (where the swing, not the limits, sets the length): the stop is met, its swinging leg ends its
    swing at >= 90 % of the amplitude, and the search's previous length (1 / 1.25 of it) would end it below.
    """
    stop = plan_safe_stop(model, speed_mps=0.9, phase=phase, rate_hz=1000.0)
    assert stop.ok and len(stop.swing) == 1 and stop.stop_time_s > 1.2 * shortest_stop_s(0.9)
    end = phase + next(iter(stop.swing.values()))
    assert _amplitude_at_swing_end(model, stop.trajectory, end) >= 0.9 - 2e-3
    shorter = plan_trajectory(model, stop_profile(0.9, 0.0, stop.stop_time_s / 1.25), 1000.0, start_phase=phase)
    assert _amplitude_at_swing_end(model, shorter, end) < 0.9


def test_a_fall_too_steep_to_ease_off_is_searched_only_up_to_the_cubics_bound(model):
    """From (0.3 m/s, -3 m/s^2), which cannot ease off: the search ends at the last length within 3 v0 / -a0 = 0.3 s
    (0.2, 0.25 s), and the note names that as the longest stop searched (not a length beyond the cubic's bound).
    """
    stop = plan_safe_stop(model, speed_mps=0.3, acceleration_mps2=-3.0, phase=0.0, rate_hz=200.0)
    assert not stop.ok and stop.stop_time_s == pytest.approx(0.25)
    assert "NOT met even by a 0.25 s stop" in stop.note
