"""`control_points`, `cyclic_order`, `segment_bounds_pct`: names, the yi2013 ranges, plain numbers in messages."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError
from gaitdata.trajectory.control_points import segment_bounds_pct


def test_yi2013_ranges_use_the_papers_assumptions(model):
    """yi2013 walking gives ranges only: knee 0 at heel contact and heel off, hip split as measured."""
    params = model.params(1.3, model="yi2013")
    pct, deg = tr.control_points(params, "knee")
    assert deg[1] == 0.0 and deg[3] == 0.0
    assert deg[0] == pytest.approx(params["knee_stance_range_deg"])
    trajectory = tr.plan_trajectory(model, 1.3, 200, duration_s=2.0, model_set="yi2013")
    assert np.isfinite(trajectory.to_numpy()).all()
    hip = trajectory["hip_right_deg"]
    assert hip.max() - hip.min() == pytest.approx(params["hip_range_deg"], abs=0.5)


def test_hip_range_split_by_share():
    pct, deg = tr.control_points({"hip_range_deg": 40.0, "hip_flexion_pct": 85.0, "hip_extension_pct": 50.0},
                                 "hip", hip_flexion_share=0.6)
    np.testing.assert_allclose(deg, [24.0, -16.0])
    np.testing.assert_allclose(pct, [85.0, 50.0])


def test_cyclic_order_keeps_or_sorts():
    np.testing.assert_array_equal(tr.cyclic_order([10.0, 30.0, 60.0, 95.0]), [0, 1, 2, 3])
    np.testing.assert_array_equal(tr.cyclic_order([60.0, 95.0, 110.0, 40.0]), [0, 1, 2, 3])  # 110 = 10 next cycle
    np.testing.assert_array_equal(tr.cyclic_order([30.0, 10.0, 60.0, 95.0]), [1, 0, 2, 3])


def test_error_messages_show_plain_numbers():
    with pytest.raises(InputValueError) as caught:
        tr.control_points({"hip_flexion_deg": np.array([20.0, np.nan]), "hip_flexion_pct": 85.0,
                           "hip_extension_deg": -10.0, "hip_extension_pct": 50.0}, "hip")
    assert "(nan in 1 of 2 speeds)" in str(caught.value) and "np." not in str(caught.value)
    with pytest.raises(InputValueError, match="knee_stance_flexion_pct"):
        tr.control_points({"hip_flexion_deg": 1.0}, "knee")
    with pytest.raises(InputValueError, match="joint 'elbow' is not known"):
        tr.control_points({}, "elbow")


def test_standing_is_thigh_vertical_and_knee_straight(model):
    """At speed 0 the planner's hip and knee setpoints are exactly 0 deg (thigh vertical, knee straight)."""
    run = tr.plan_trajectory(model, 0.0, 100, duration_s=0.1)
    for joint in ("hip_left", "hip_right", "knee_left", "knee_right"):
        assert (run[f"{joint}_deg"] == 0.0).all(), joint


def test_segment_bounds_are_the_later_points_after_the_first_modulo_100():
    """`segment_bounds_pct`: 0, each later control point after the first modulo 100 (a point past 100 % wraps), 100."""
    pct = np.array([[10.0, 40.0, 75.0], [80.0, 110.0, 140.0], [60.0, 95.0, 20.0]])
    assert segment_bounds_pct(pct).tolist() == [[0.0, 30.0, 65.0, 100.0],
                                                                         [0.0, 30.0, 60.0, 100.0],
                                                                         [0.0, 35.0, 60.0, 100.0]]
