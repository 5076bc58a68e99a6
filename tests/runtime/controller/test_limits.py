"""The motors' limiter (`gaitdata.controller.limits`) on its own, tick by tick."""

from __future__ import annotations

import pytest

from gaitdata.controller import GaitController
from gaitdata.controller.limits import MotorLimiter
from gaitdata.trajectory.output import JOINTS


def test_a_ramp_within_the_limits_is_caught_up_and_then_followed_exactly():
    """Targets rising at 50 deg/s from rest (limits 100 deg/s, 1000 deg/s^2): after 1 s every setpoint is its target."""
    limiter = MotorLimiter.of(max_velocity_dps=100.0, max_accel_dps2=1000.0)
    limiter.reset([0.0] * len(JOINTS))
    acted = []
    for k in range(1, 201):
        targets = [50.0 * k * 0.01] * len(JOINTS)
        output, limited = limiter.step(targets, 0.01)
        acted.append(limited)
    assert acted[0] and not any(acted[100:])                  # the start from rest is limited, the ramp is not
    assert all(abs(o - 100.0) < 1e-9 for o in output) and all(abs(v - 50.0) < 1e-9 for v in limiter.velocity)


def test_a_limit_for_a_joint_pair_applies_to_both_sides_only():
    """A velocity limit given for "knee" limits knee_left and knee_right and no other joint."""
    limiter = MotorLimiter.of(max_velocity_dps={"knee": 100.0})
    limits = dict(zip(JOINTS, limiter.velocity_limits))
    assert {j: v for j, v in limits.items() if v != float("inf")} == {"knee_left": 100.0, "knee_right": 100.0}


def test_the_braking_speed_of_a_whole_number_of_braking_ticks():
    """A distance of m (m + 1) / 2 ticks of A dt^2 plus A dt^2 / 8 gives exactly m A dt (m = 5, 1000 deg/s^2, 1 ms)."""
    from gaitdata.controller.limits import braking_speed

    accel, dt = 1000.0, 1e-3
    distance = accel * dt * dt * (5 * 6 / 2 + 1 / 8)
    assert braking_speed(distance, accel, dt) == pytest.approx(5 * accel * dt, rel=1e-12)
    assert braking_speed(accel * dt * dt / 8, accel, dt) == 0.0


@pytest.mark.parametrize(("u", "target", "target_velocity"), [
    (-10.0, -5.0, -10.0),   # wanted -10 deg/s: exactly -v_max
    (10.0, 5.0, 10.0),      # exactly +v_max
    (3.0, 1.0, 2.0),        # wanted 2 from u = 3: exactly -A dt
    (1.0, 1.0, 2.0),        # from u = 1: exactly +A dt
    (2.0, 1.0, 3.0),        # 1 below the target's own velocity: exactly -A dt
    (2.0, 1.0, 1.0),        # 1 above it: exactly +A dt
])
def test_a_target_at_exactly_a_limit_is_followed_not_limited(u, target, target_velocity):
    """Limits are inclusive: a target needing exactly v_max or exactly A dt more or less is reached and not reported."""
    from gaitdata.controller.limits import follow

    # dt = 0.5 s, v_max = 10 deg/s, A = 2 deg/s^2 (A dt = 1 deg/s): every figure exact in binary
    y, velocity, limited = follow(0.0, u, target, target_velocity, 10.0, 2.0, 0.5, -100.0, 100.0)
    assert (y, velocity, limited) == (target, target / 0.5, False)


def test_without_motor_limits_a_stop_is_not_delayed(lookup_adult):
    """A controller without limits brakes from 1.4 m/s at 4 m/s^2 to standing: ``limits_delay_s`` is 0."""
    controller, dt = GaitController(table=lookup_adult), 0.001
    controller.reset(speed_mps=1.4)
    ticks = [controller.update(dt, speed_mps=max(0.0, 1.4 - 4.0 * k * dt)) for k in range(1, 1001)]
    assert ticks[-1].standing and controller.standing and controller.limits_delay_s == 0.0
