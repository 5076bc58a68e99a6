"""`safe_stop_at` (`gaitdata.trajectory.stop`): the run's phase at the command, what the mutation check found."""

from __future__ import annotations

import pytest

from gaitdata.trajectory import safe_stop_at, stride_frequency_hz


def test_the_swing_left_at_the_command_falls_at_the_stride_frequency_between_samples(model):
    """Commands 0.1 ms apart at 1.4 m/s (both within one 4 kHz sample of the run's phase): the swing left differs by
    f x 0.1 ms. The phase at the command was the last sample's before it, so both gave the same swing.
    """
    first, second = (safe_stop_at(model, 1.4, t_s, 100.0) for t_s in (1.0001, 1.0002))
    assert first.swing.keys() == second.swing.keys() == {"left"}
    falling = (first.swing["left"] - second.swing["left"]) / 1e-4
    assert falling == pytest.approx(stride_frequency_hz(model, 1.4), rel=1e-6)
