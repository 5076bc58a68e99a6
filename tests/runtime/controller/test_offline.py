"""The offline file against the controller on the track: `gaitdata.controller.offline` (the presets page's figures)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController, build_table
from gaitdata.controller.offline import (
    STEADY_AFTER_START_S,
    STEADY_BEFORE_STOP_S,
    offline_online,
    preset_offline_online,
)
from gaitdata.errors import InputValueError
from gaitdata.scenarios import get_preset, presets

RATE_HZ = 100.0  # coarse and cheap: the figures are compared with the same function's, not with a 1 kHz value


@pytest.fixture(scope="module")
def preset_table(model, built_once):
    """``preset_table(preset)``: the controller's table of the preset's own request, once per run (`built_once`)."""
    build = built_once(build_table)
    return lambda preset: build(model, request=preset.plan_request(model=model))


def _short(name: str):
    """The preset with a steady part of 3 s (beyond the 2 s + 0.5 s the steady gait leaves out), to plan cheaply."""
    return get_preset(name).with_length(steady_m=3.0 * get_preset(name).speed_mps)


def test_offline_online_reads_the_largest_difference_of_each_part(model, preset_table):
    """A plan moved by 2 deg on one knee in the steady gait only shows 2 deg more there, not through start and stop."""
    preset = _short("euroncap-cpna")
    profile, phases = preset.profile()
    request = preset.plan_request(model=model)
    planned = tr.plan_trajectory(model, profile, RATE_HZ, duration_s=phases["duration_s"], request=request)
    plain = offline_online(planned, GaitController(table=preset_table(preset)), steady_s=phases["steady_s"])
    values = planned.to_numpy().copy()
    start, end = phases["steady_s"]
    middle = (planned.time_s > start + STEADY_AFTER_START_S) & (planned.time_s < end - STEADY_BEFORE_STOP_S)
    values[middle, tr.COLUMNS.index("knee_left_deg")] += 2.0
    moved = type(planned)(values.T, planned.plan)
    shifted = offline_online(moved, GaitController(table=preset_table(preset)), steady_s=phases["steady_s"])
    assert plain.steady_deg < 0.05 and plain.start_stop_deg < 1.0
    assert shifted.steady_deg == pytest.approx(2.0, abs=0.05) and shifted.start_stop_deg == plain.start_stop_deg
    assert (plain.rate_hz, plain.speed_filter_hz, plain.band_window) == (RATE_HZ, 5.0, "centred")


def test_below_the_band_both_windows_plan_the_same_samples(model, preset_table):
    """CPNA stays below the walk -> run band: its causal plan is the centred one, byte for byte, and says so."""
    preset = _short("euroncap-cpna")
    profile, phases = preset.profile()
    request = preset.plan_request(model=model)
    plans = [tr.plan_trajectory(model, profile, RATE_HZ, duration_s=phases["duration_s"],
                                request=request.replace(band_window=w)) for w in ("centred", "causal")]
    assert np.array_equal(plans[0].to_numpy(), plans[1].to_numpy()) and np.array_equal(plans[0].phase, plans[1].phase)
    centred, causal = preset_offline_online(model, preset, rate_hz=RATE_HZ, table=preset_table(preset),
                                            plans={"centred": plans[0]})
    assert causal.same_plan_as == "centred" and centred.same_plan_as is None
    assert (causal.start_stop_deg, causal.steady_deg) == (centred.start_stop_deg, centred.steady_deg)


def test_at_8_kmh_the_causal_file_is_the_controllers_motion_and_the_default_is_not(model, preset_table):
    """CPFA (the 1.80 m adult ends inside its band): the default file misses the controller, the causal one is near."""
    preset = _short("euroncap-cpfa")
    centred, causal = preset_offline_online(model, preset, rate_hz=RATE_HZ, table=preset_table(preset))
    assert causal.same_plan_as is None and causal.band_window == "causal"
    assert centred.start_stop_deg > 10.0 and causal.start_stop_deg < 1.0 and causal.steady_deg < 0.5


@pytest.mark.parametrize("keywords, message", [
    ({"band_windows": ("centred", "ahead")}, "band window 'ahead' is not one of centred, causal"),
    ({"band_windows": ()}, "band window () is not one of"),
    ({"rate_hz": 0.0}, "rate"),
])
def test_bad_options_are_refused_before_anything_is_built(model, keywords, message):
    """An unknown band window or a rate not > 0: one message naming it (no table is built first: it is cheap)."""
    with pytest.raises(InputValueError, match=message.replace("(", r"\(").replace(")", r"\)")):
        preset_offline_online(model, get_preset("euroncap-cpna"), **keywords)


def test_a_standing_preset_or_a_plan_at_another_rate_is_refused(model, preset_table):
    """The standing preset has no gait to compare; a given plan must be at the comparison's rate."""
    standing = next(p for p in presets() if not p.moving)
    with pytest.raises(InputValueError, match=f"preset {standing.name} stands"):
        preset_offline_online(model, standing)
    preset = _short("euroncap-cpna")
    profile, phases = preset.profile()
    planned = tr.plan_trajectory(model, profile, 50.0, duration_s=phases["duration_s"],
                                 request=preset.plan_request(model=model))
    with pytest.raises(InputValueError, match="the given centred plan is at 50 Hz, not 100 Hz"):
        preset_offline_online(model, preset, rate_hz=RATE_HZ, plans={"centred": planned})
