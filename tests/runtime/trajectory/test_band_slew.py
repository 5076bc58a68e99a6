"""The planner's ``band_window`` (`gaitdata.trajectory.band_slew`): the controller's read speed offline, checked."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController
from gaitdata.errors import InputValueError
from gaitdata.trajectory.band_slew import CausalReadSpeeds, stride_rate_at_distance
from gaitdata.trajectory.scurves import motion_profile

DT = 0.001
KMH8 = 8 / 3.6


def _history() -> np.ndarray:
    """1 m/s (far below the band), up at 2 m/s^2 to 8 km/h, 0.4 s there, then braking at 4 m/s^2 to standing, m/s."""
    rising = np.minimum(KMH8, 1.0 + 2.0 * DT * np.arange(1, 700))
    return np.concatenate([np.full(200, 1.0), rising, np.full(400, KMH8),
                           np.maximum(0.0, KMH8 - 4.0 * DT * np.arange(1, 700))])


def test_the_offline_read_speed_is_the_controllers_bit_for_bit_read_in_any_chunks(lookup_adult):
    """Up, down through the band: `CausalReadSpeeds` is the unfiltered controller's read speed exactly, in any chunks.

    One definition (`BandSlew`) read tick by tick: a copy of the rule, or a state lost between the planner's
    chunks, would differ in the last bits at least.
    """
    speeds = _history()
    band = lookup_adult.info["transition_band_mps"]
    stride_s = 1.0 / lookup_adult.reader().stride_frequency_hz(float(band[1]))
    controller = GaitController(table=lookup_adult, speed_filter_hz=None)
    controller.reset(speed_mps=float(speeds[0]))
    online = np.array([controller.update(DT, speed_mps=float(v)).speed_mps for v in speeds[1:]])
    whole = CausalReadSpeeds(band, stride_s, DT).read(speeds)
    chunked = CausalReadSpeeds(band, stride_s, DT)
    parts = np.concatenate([chunked.read(part) for part in np.split(speeds, [1, 7, 150, 450, 451, 1300, 1301, 1700])])
    assert np.array_equal(whole, parts)
    assert np.array_equal(whole[1:], online)
    assert np.abs(whole - speeds).max() > 0.01      # the slew acted (m/s): the read speed lags the braking


def test_the_stride_rule_covers_the_carriers_distance_at_the_read_speeds_stride_length():
    """The phase's rate is f(u) v / u where the read speed u lags the shape speed v, f(u) where they agree."""
    shape, read = np.array([2.0, 2.0, 0.0]), np.array([2.5, 2.0, 0.0])
    rate = stride_rate_at_distance(np.array([1.5, 1.4, 0.0]), shape, read)
    assert rate[0] == pytest.approx(1.2, rel=1e-15) and rate[1] == 1.4 and rate[2] == 0.0
    assert stride_rate_at_distance(1.5, shape, shape) == 1.5


def test_the_option_is_checked_and_said_and_far_from_the_band_changes_nothing(model):
    """A bad ``band_window`` is refused with its choices; a 5 km/h start keeps the default's bits, said in the file."""
    with pytest.raises(InputValueError, match="band window 'ahead' is not known; choose one of centred, causal"):
        tr.plan_trajectory(model, 1.0, 100.0, duration_s=1.0, band_window="ahead")
    profile, _ = motion_profile(5 / 3.6, duration_s=3.0, start_distance_m=1.0, stand_before_s=0.2)
    centred = tr.plan_trajectory(model, profile, 1000.0, duration_s=3.0)
    causal = tr.plan_trajectory(model, profile, 1000.0, duration_s=3.0, band_window="causal")
    assert np.array_equal(centred.to_numpy(), causal.to_numpy())
    assert "band_window" not in centred.plan and causal.plan["band_window"] == "causal"
    assert "read speed" in causal.plan["band_window_rule"]
