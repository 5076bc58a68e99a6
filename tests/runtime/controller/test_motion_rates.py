"""The tick's fused reads (`TableReader.motion_rates`, `MotorLimiter.step`) give the bits of the plain ones.

`GaitController.update` reads the angles and the feed-forward in one pass (`motion_rates`) and
steps the motor limits with the follower's tests formed once per tick; these are speed-ups only, so
each must be bit for bit what `motion` + `target_motion` and `follow` joint by joint give.
"""

from __future__ import annotations

import math

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from gaitdata.controller import GaitController
from gaitdata.controller.feedforward import motion_rates_of, target_motion
from gaitdata.controller.limits import MotorLimiter, follow
from gaitdata.trajectory.output import JOINTS


def _bits(values) -> list:
    """Every float of nested lists or tuples as its hex form (so that -0.0 and 0.0 differ)."""
    out = []
    for value in values:
        out.extend(_bits(value) if isinstance(value, (list, tuple)) else [float(value).hex()])
    return out


def _points(table) -> list:
    """(speed, phase) at random, at every speed node and a hair either side, at the top and below the walk."""
    rng = np.random.default_rng(3)
    top = table.top_speed_mps
    nodes = np.asarray(table.speeds_mps, dtype=float)
    speeds = np.concatenate([rng.uniform(0.0, top, 200), nodes, np.nextafter(nodes, -1.0).clip(0.0, top),
                             np.nextafter(nodes, 10.0).clip(0.0, top), [0.0, 0.05, top]])
    phases = rng.uniform(-2.0, 2.0, speeds.size)
    phases[:4] = (0.0, 0.5, math.nextafter(1.0, 0.0), 1.0)
    return list(zip(speeds.tolist(), phases.tolist()))


def test_motion_rates_are_the_chain_rule_of_motion_bit_for_bit(lookup_adult):
    """At 200 random points, every speed node and either side of it: angles, velocities, accelerations as before."""
    reader = lookup_adult.reader()
    rng = np.random.default_rng(4)
    for (speed, phase), rates in zip(_points(lookup_adult), rng.normal(0.0, 2.0, (10_000, 4)).tolist()):
        rates[1] = 0.0 if speed < 0.3 else rates[1]       # a steady shape speed too
        motion = reader.motion(speed, phase)
        expected = (motion[0], *target_motion(motion, *rates))
        assert _bits(reader.motion_rates(speed, phase, *rates)) == _bits(expected), (speed, phase, rates)


class _PlainReader:
    """A reader with only `TableReader`'s documented members (no ``motion_rates``): the controller's fallback."""

    def __init__(self, reader):
        self.top_speed_mps = reader.top_speed_mps
        for name in ("angles", "stride_frequency_hz", "stride_length_m", "envelope_deg", "motion"):
            setattr(self, name, getattr(reader, name))


class _PlainTable:
    """The table as the controller reads it (its ``info`` too: the walk -> run band's slew), with a `_PlainReader`."""

    def __init__(self, table):
        self.info = table.info
        self._reader = _PlainReader(table.reader())

    def reader(self):
        return self._reader


@pytest.mark.parametrize("kind", ["lookup", "compact"])
def test_a_reader_without_motion_rates_drives_the_controller_to_the_same_bits(lookup_adult, compact_adult, kind):
    """Start, steady walk, a crossing into running and a stop, limits on: the fused and the plain read agree."""
    table = lookup_adult if kind == "lookup" else compact_adult
    assert not hasattr(motion_rates_of(_PlainReader(table.reader())), "__self__")     # the fallback, not a method
    t = np.arange(1, 2501) * 0.001
    speeds = np.clip(np.minimum(3.0 * t, 2.6 - 3.0 * np.maximum(t - 1.6, 0.0)), 0.0, None).tolist()
    runs = []
    for source in (table, _PlainTable(table)):
        controller = GaitController(table=source, max_velocity_dps=400.0, max_accel_dps2=8000.0)
        runs.append(_bits([controller.update(0.001, speed_mps=v) for v in speeds]))
    assert runs[0] == runs[1]


_finite = st.floats(-50.0, 50.0, allow_nan=False)


@settings(max_examples=60, deadline=None)
@given(st.lists(st.tuples(_finite, _finite, _finite, _finite, st.sampled_from([30.0, 400.0, math.inf]),
                          st.sampled_from([500.0, 8000.0, math.inf]), st.floats(0.0, 3.0)),
                min_size=len(JOINTS), max_size=len(JOINTS)),
       st.sampled_from([0.001, 0.0005, 0.002]))
def test_the_limiters_tick_is_follow_joint_by_joint(joints, dt):
    """Random setpoints, velocities, targets and limits (infinite too), two ticks of another dt: `follow`'s bits."""
    velocity = [v for _, _, _, _, v, _, _ in joints]
    accel = [a for _, _, _, _, _, a, _ in joints]
    limiter = MotorLimiter(velocity, accel)
    limiter.reset([y for y, *_ in joints])
    limiter.velocity = [10.0 * u for _, u, *_ in joints]
    lows = [min(y, r) - w for y, _, r, *_, w in joints]       # a band of 0 width too: the braking test's usable < 0
    highs = [max(y, r) + w for y, _, r, *_, w in joints]
    for tick in (1.0, 3.0):
        targets = [r + tick * b / 100.0 for _, _, r, b, *_ in joints]
        before = list(limiter.previous_targets)
        expected = [follow(y, u, r, (r - p) / (tick * dt), v, a, tick * dt, lo, hi)
                    for y, u, r, p, v, a, lo, hi in zip(limiter.output, limiter.velocity, targets, before, velocity,
                                                        accel, lows, highs)]
        new, limited = limiter.step(targets, tick * dt, lows, highs)
        assert _bits(new) == _bits([y for y, _, _ in expected])
        assert _bits(limiter.velocity) == _bits([u for _, u, _ in expected])
        assert limiter.acted == [acted for _, _, acted in expected] and limited == any(limiter.acted)
