"""The causal band window's parts (`gaitdata.trajectory.band_slew`): histories and cases the first tests leave out."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import GaitController
from gaitdata.trajectory.band_slew import (
    BAND_APPROACH_MPS,
    CausalReadSpeeds,
    causal_read_speeds,
    stride_rate_at_distance,
)
from gaitdata.trajectory.planner import plan_speed_grid
from gaitdata.trajectory.request import PlanRequest

DT = 0.001


def _ramp(start: float, end: float, rate_mps2: float) -> np.ndarray:
    """From ``start`` (excluded) to ``end`` m/s at ``rate_mps2`` (its size), one sample a tick."""
    n = int(np.ceil(abs(end - start) / (rate_mps2 * DT)))
    return np.linspace(start, end, n + 1)[1:]


def _histories(band) -> dict:
    """Shape speeds (m/s) that start inside the band, enter it fast from far below, and leave it far above."""
    low, high = band
    middle = 0.5 * (low + high)
    return {
        "from inside the band": np.concatenate([[middle], _ramp(middle, high + 1.0, 3.0), np.full(200, high + 1.0),
                                                _ramp(high + 1.0, 0.0, 6.0), np.zeros(50)]),
        "fast from far below": np.concatenate([np.full(100, 1.0), _ramp(1.0, high + 1.0, 9.0),
                                               np.full(300, high + 1.0),
                                               _ramp(high + 1.0, middle, 9.0), np.full(300, middle),
                                               _ramp(middle, 0.5, 2.0), _ramp(0.5, middle, 8.0)]),
        # braking at 12 m/s^2 from far above with no lag: the approach's cap binds at the first sample near the band
        "braking hard from far above": np.concatenate([np.full(100, high + 1.0), _ramp(high + 1.0, middle, 12.0),
                                                       np.full(100, middle), _ramp(middle, high + 1.0, 12.0),
                                                       np.full(20, high + 1.0), _ramp(high + 1.0, 0.0, 12.0)]),

        # samples exactly at the near region's edges (BAND_APPROACH_MPS from the band), from far and back
        "at the edges": np.concatenate([[1.0], _ramp(1.0, low - BAND_APPROACH_MPS, 2.0), [low - BAND_APPROACH_MPS],
                                        _ramp(low - BAND_APPROACH_MPS, high + 1.0, 2.0),
                                        _ramp(high + 1.0, high + BAND_APPROACH_MPS, 2.0),
                                        _ramp(high + BAND_APPROACH_MPS, high + 1.0, 2.0)]),
    }


@pytest.fixture(scope="module")
def band_and_stride(lookup_adult):
    """The default adult's band (m/s) and one stride at its top (s), as the controller reads them from its table."""
    band = lookup_adult.info["transition_band_mps"]
    return band, 1.0 / lookup_adult.reader().stride_frequency_hz(float(band[1]))


@pytest.mark.parametrize("name", ["from inside the band", "fast from far below", "braking hard from far above",
                                  "at the edges"])
def test_the_offline_read_is_the_controllers_from_inside_the_band_and_after_a_fast_entry(lookup_adult,
                                                                                         band_and_stride, name):
    """Bit for bit the unfiltered controller's read speed, whole or chunked, from inside the band or a fast entry."""
    band, stride_s = band_and_stride
    speeds = _histories(band)[name]
    controller = GaitController(table=lookup_adult, speed_filter_hz=None)
    controller.reset(speed_mps=float(speeds[0]))
    online = np.array([controller.update(DT, speed_mps=float(v)).speed_mps for v in speeds[1:]])
    whole = CausalReadSpeeds(band, stride_s, DT).read(speeds)
    chunked = CausalReadSpeeds(band, stride_s, DT)
    cuts = [1, 2, 3, 97, 101, 260, 261, 700, 1200, 1201]
    parts = np.concatenate([chunked.read(part) for part in np.split(speeds, [c for c in cuts if c < speeds.size])])
    assert whole[0] == speeds[0] and np.array_equal(whole[1:], online)
    assert np.array_equal(whole, parts)
    assert name == "at the edges" or np.abs(whole - speeds).max() > 0.01      # the slew acted (m/s)


def _plan(model, top_mps: float):
    """The default adult's speed grid up to ``top_mps`` (m/s), as the planner plans it for a run."""
    return plan_speed_grid(model, np.linspace(0.0, top_mps, 5), **PlanRequest().grid_options())


def test_the_causal_read_is_made_only_for_a_causal_request_through_a_band(model, lookup_adult, band_and_stride):
    """None for the default window and for one speed; a causal request's read has the tick and the band's stride."""
    band, stride_s = band_and_stride
    plan = lookup_adult.plan       # the table's plan: the controller's stride at the band's top is read from it
    assert causal_read_speeds(model, plan, PlanRequest(), 1000.0) is None
    assert causal_read_speeds(model, plan, PlanRequest(band_window="causal"), 1000.0, constant=True) is None
    read = causal_read_speeds(model, plan, PlanRequest(band_window="causal"), 500.0)
    assert read.dt_s == 1.0 / 500.0
    speeds = _histories(band)["fast from far below"]
    expected = CausalReadSpeeds(band, stride_s, 1.0 / 500.0).read(speeds)
    assert np.array_equal(read.read(speeds), expected)
    # a run that ends inside the band (the plan's grid stops below its top) still crosses in a stride at the top
    inside = causal_read_speeds(model, _plan(model, 0.5 * (band[0] + band[1])), PlanRequest(band_window="causal"),
                                500.0)
    assert np.abs(inside.read(speeds) - expected).max() < 1e-6
    # a plan whose grid passes the band's top between two nodes: its own stride there (linear between them)
    coarse = plan_speed_grid(model, [0.0, 3.0], **PlanRequest().grid_options())
    stride_hz = float(np.interp(band[1], coarse.grid_mps, coarse.stride_frequency_hz))
    read = causal_read_speeds(model, coarse, PlanRequest(band_window="causal"), 500.0)
    assert np.array_equal(read.read(speeds), CausalReadSpeeds(band, 1.0 / stride_hz, 1.0 / 500.0).read(speeds))


def test_a_read_speed_of_zero_leaves_the_stride_frequency_and_a_slow_lag_scales_it():
    """At a read speed of 0 the rate is the stride frequency (no division by 0); a lagging 0.5 m/s read scales it."""
    shape, read = np.array([0.5, 0.6]), np.array([0.0, 0.5])
    rate = stride_rate_at_distance(np.array([1.0, 1.0]), shape, read)
    assert rate[0] == 1.0 and rate[1] == pytest.approx(1.2, rel=1e-15)
