"""The controller's tick (`gaitdata.controller.loop`): behaviour the mutation check found untested."""

from __future__ import annotations

import math

import numpy as np
import pytest

from gaitdata.controller import GaitController
from gaitdata.trajectory.scurves import stop_profile

DT = 0.001


def test_the_phase_is_whole_cycles_and_a_fraction_in_0_1_at_every_tick(lookup_adult):
    """Walking 3 s at 1.4 m/s: `phase_fraction` stays in [0, 1) and `phase_cycles` + it is the setpoints' phase."""
    controller = GaitController(table=lookup_adult)
    controller.reset(speed_mps=1.4)
    for _ in range(3000):
        tick = controller.update(DT, speed_mps=1.4)
        assert 0.0 <= controller.phase_fraction < 1.0
        assert tick.phase == controller.phase_cycles + controller.phase_fraction
    assert controller.phase_cycles >= 2 and math.floor(tick.phase) == controller.phase_cycles


def test_a_held_stop_without_input_reads_the_held_stop_profiles_speed_at_every_tick(lookup_adult):
    """From 0.9 m/s at -0.5 m/s^2, `stop(stop_time_s=3, hold_s=0.4)` with no input: the shape speed is the profile's.

    The carrier taken to follow the profile, each tick's shape speed is the lower of the tracked speed and
    `stop_profile`'s held stop (easing, hold, S-curve): within the tracker's lag of it (measured at most 6.8 mm/s, in
    the 0.07 s easing; a wrong piece of the profile is off by up to its 0.89 m/s held level), then 0 and standing.
    """
    controller = GaitController(table=lookup_adult)
    controller.reset(speed_mps=1.4)
    for k in range(1, 2001):
        tick = controller.update(DT, speed_mps=1.4 if k <= 1000 else 1.4 - 0.5 * DT * (k - 1000))
    v0, a0 = tick.speed_mps, controller.acceleration_mps2
    controller.stop(stop_time_s=3.0, hold_s=0.4)
    profile = stop_profile(v0, a0, 3.0, hold_s=0.4)
    assert profile.speed_mps[1] > 0.8            # the held level: the pieces' end speeds are not all 0
    speeds = [controller.update(DT).speed_mps for _ in range(3200)]
    expected = profile.speed_at(DT * np.arange(1, 3201))
    gap = np.abs(np.array(speeds) - expected)
    assert gap.max() < 0.01
    assert speeds[-1] == 0.0 and controller.standing


def test_a_start_from_a_noisy_standstill_eases_the_shape_speed_in_over_0_1_s(lookup_adult):
    """Unfiltered, after 0.5 s of speed noise (sigma 0.02 m/s) then 2 m/s^2: the shape speed is the measured one times
    the smoothstep of the time since the start over 0.1 s (`START_BLEND_S`), and the measured one from 0.1 s on.
    """
    rng = np.random.default_rng(1)
    controller = GaitController(table=lookup_adult, speed_filter_hz=None)
    speeds = np.concatenate([rng.normal(0.0, 0.02, 500), np.minimum(1.2, 2.0 * DT * np.arange(1, 600))])
    ticks = [controller.update(DT, speed_mps=float(v)) for v in speeds]
    first = next(k for k in range(500, speeds.size) if ticks[k].speed_mps > 0.0)
    ratios = np.array([t.speed_mps / t.measured_speed_mps for t in ticks[first:first + 150]])
    x = np.arange(1, 100) / 100.0
    assert np.abs(ratios[:99] - (3.0 * x * x - 2.0 * x ** 3)).max() < 1e-9
    assert (ratios[99:] == 1.0).all()


def test_a_reset_gives_setpoints_neither_limited_nor_clipped(lookup_adult):
    """`reset` at rest and moving, with motor limits: its setpoints say no limit acted and no speed was clipped."""
    controller = GaitController(table=lookup_adult, max_velocity_dps=300.0, max_accel_dps2=5000.0)
    for speed in (0.0, 1.4):
        tick = controller.reset(speed_mps=speed)
        assert not tick.limited and not tick.clipped and tick.speed_mps == speed


@pytest.mark.parametrize("limits", [{}, {"emergency_velocity_dps": 120.0, "emergency_accel_dps2": 3000.0}])
def test_an_emergency_stand_keeps_to_the_emergency_limits_and_reaches_the_standing_pose(lookup_adult, limits):
    """Walking at 1.4 m/s, `emergency_stop("stand")`: with emergency limits no joint moves faster than their velocity
    (a tick's change); without, the stand is made (any motion); both end at the standing pose.
    """
    controller = GaitController(table=lookup_adult, **limits)
    controller.reset(speed_mps=1.4)
    for _ in range(500):
        controller.update(DT, speed_mps=1.4)
    controller.emergency_stop("stand")
    angles = np.array([controller.update(DT).angles_deg for _ in range(2500)])
    pose = np.array(controller.reset().angles_deg)
    assert np.abs(angles[-1] - pose).max() < 1e-9
    if limits:
        assert np.abs(np.diff(angles, axis=0)).max() / DT <= 120.0 * (1.0 + 1e-9)


def test_the_filter_frequency_is_said_as_given_and_a_reset_moving_has_the_steady_gaits_feed_forward(lookup_adult):
    """`speed_filter_hz` reads back the Hz given; `reset(speed_mps=1.4, phase=p)` gives the velocities and
    accelerations (deg/s, deg/s^2) that 2 s of steady walking at 1.4 m/s reach at phase p (within 1e-6 of their scale).
    """
    walking = GaitController(table=lookup_adult, speed_filter_hz=5.0)
    assert walking.speed_filter_hz == pytest.approx(5.0, rel=1e-12)
    walking.reset(speed_mps=1.4)
    for _ in range(2000):
        tick = walking.update(DT, speed_mps=1.4)
    reset = GaitController(table=lookup_adult).reset(speed_mps=1.4, phase=tick.phase)
    for name in ("velocity_dps", "accel_dps2"):
        steady, given = np.array(getattr(tick, name)), np.array(getattr(reset, name))
        assert np.abs(given - steady).max() <= 1e-6 * np.abs(steady).max(), name
