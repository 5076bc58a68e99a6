"""`cycle_angles`: one cycle through the control points, by method."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr

FINE = np.linspace(0.0, 1.0, 20001)
PARAMS = {"hip_flexion_deg": 25.0, "hip_flexion_pct": 90.0, "hip_extension_deg": -18.0, "hip_extension_pct": 52.0}


def test_smootherstep_fallback_is_exact_and_c2():
    y = tr.cycle_angles(PARAMS, FINE * 100, joint="hip", method="smootherstep")
    assert y.max() == pytest.approx(25.0) and y.min() == pytest.approx(-18.0)
    np.testing.assert_allclose(tr.cycle_angles(PARAMS, [90.0, 52.0], joint="hip", method="smootherstep"),
                               [25.0, -18.0], atol=1e-12)
    third = np.abs(np.diff(np.concatenate([y[-3:-1], y, y[1:3]]), 3))
    assert third.max() < 1e-6  # continuous second derivative


def test_linear_method_is_straight_between_the_extrema():
    """By hand: from -18 deg at 52 % to 25 deg at 90 %, the midpoint 71 % is at 3.5 deg."""
    y = tr.cycle_angles(PARAMS, [71.0, 52.0 + 0.25 * 38.0], joint="hip", method="linear")
    np.testing.assert_allclose(y, [3.5, -18.0 + 0.25 * 43.0], atol=1e-12)


def test_template_cycle_needs_a_speed(model):
    chain = tr.load_templates(model).chain("walk")
    with pytest.raises(Exception, match="needs speed_hat"):
        tr.cycle_angles(PARAMS, [0.0], joint="hip", chain=chain)
    y = tr.cycle_angles(PARAMS, [90.0, 52.0, 190.0], joint="hip", chain=chain, speed_hat=0.4)
    np.testing.assert_allclose(y, [25.0, -18.0, 25.0], atol=1e-9)


def test_template_cycle_defaults_to_the_packaged_walking_chain(model):
    """Without ``chain`` the template method uses the packaged file's walking chain (it raised a TypeError)."""
    chain = tr.load_templates(model).chain("walk")
    pct = np.linspace(0.0, 100.0, 41)
    np.testing.assert_array_equal(tr.cycle_angles(PARAMS, pct, joint="hip", speed_hat=0.4),
                                  tr.cycle_angles(PARAMS, pct, joint="hip", chain=chain, speed_hat=0.4))


@pytest.mark.parametrize("speed, gait", [(1.2, "walk"), (3.0, "run")])
def test_one_template_cycle_is_the_planner_s_cycle(model, speed, gait):
    """cycle_angles (templates, the planner's leg length) gives plan_cycle's hip and knee to rounding."""
    from gaitdata.scaling import dimensionless_speed

    cycle = tr.plan_cycle(model, speed, points=101)
    pct = np.asarray(cycle["cycle_pct"])
    speed_hat = float(dimensionless_speed(speed, cycle.plan["leg_length_m"][gait]))
    chain = tr.load_templates(model).chain(gait)
    for joint in ("hip", "knee"):
        angles = tr.cycle_angles(model.params(speed, gait=gait), pct, joint=joint, method="template", chain=chain,
                                 speed_hat=speed_hat)
        np.testing.assert_allclose(angles, np.asarray(cycle[f"{joint}_deg"]), rtol=0, atol=1e-9)


def test_template_rotation_picks_the_nearest_shift_either_way_round_the_cycle(model):
    """The templates' own points rotated by r and moved 10 % (knee) or 20 % (hip) earlier or later: rotation r."""
    from gaitdata.trajectory.cycle import template_rotation

    chain = tr.load_templates(model).chain("walk")
    for joint, move in (("hip", 20.0), ("knee", 10.0)):
        mean = chain.mean_pct(joint)
        for r in range(mean.size):
            for shift in (-move, move):
                assert template_rotation(list(range(mean.size)), np.roll(mean, -r) + shift, chain, joint) == r
