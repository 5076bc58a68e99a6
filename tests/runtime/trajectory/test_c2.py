"""The cycle is C2: the acceleration is continuous at every control point (issue 17 item 7)."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import shapes
from gaitdata.trajectory.kernels import PlanEvaluator


def _second_derivatives_at_the_ends(coefficients: np.ndarray, breaks: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Per cubic piece of the cycle (deg per cycle^2): its curvature at its start and at its end."""
    width = np.diff(breaks)
    _, _, c, d = coefficients
    return 2.0 * c / width ** 2, (2.0 * c + 6.0 * d) / width ** 2


@pytest.mark.parametrize("speed, options", [(1.39, {}), (0.6, {}), (3.5, {"gait": "run"}), (2.13, {"height_cm": 180}),
                                            (1.0, {"population": "child", "height_cm": 115})])
def test_the_constant_speed_cycle_has_continuous_acceleration(model, speed, options):
    """Every cubic piece of the cycle ends with the curvature the next one starts with, the control points included.

    Before, the curvature stepped at each control point (two segments' shapes scaled by different warps).
    """
    plan = tr.plan_speed_grid(model, [speed], **options)
    evaluator = PlanEvaluator(plan, 1.0)
    located = evaluator.locate(np.array([speed]))
    for joint in ("hip", "knee"):
        breaks, coefficients, _ = evaluator._cycle_pieces(joint, located)
        start, end = _second_derivatives_at_the_ends(coefficients, breaks)
        scale = np.abs(start).max()
        # piece k ends as piece k + 1 starts, round the cycle
        np.testing.assert_allclose(end, np.roll(start, -1), atol=1e-6 * scale, err_msg=joint)


def test_acceleration_steps_shrink_with_the_rate_and_the_jerk_converges(model):
    """At a steady speed the largest sample-to-sample change of acceleration falls with the rate (no step left),
    and the peak jerk at 1 kHz and 10 kHz agrees within 1 %.
    """
    figures = {}
    for rate in (1000, 10000):
        trajectory = tr.plan_trajectory(model, 1.39, rate, duration_s=3.0, height_cm=180)
        y, h = np.asarray(trajectory["knee_right_deg"]), 1.0 / rate
        accel = (y[2:] - 2 * y[1:-1] + y[:-2]) / h ** 2
        jerk = (y[4:] - 2 * y[3:-1] + 2 * y[1:-3] - y[:-4]) / (2 * h ** 3)
        figures[rate] = (np.abs(np.diff(accel)).max(), np.abs(jerk[5:-5]).max())
    assert figures[10000][0] < 0.2 * figures[1000][0]        # a step would stay the same size
    assert figures[10000][1] == pytest.approx(figures[1000][1], rel=0.01)


def test_corrections_keep_every_segment_monotone_and_the_extrema(model):
    """The corrected shapes stay within their control points: the planned cycle's extrema are the control points."""
    for speed in (0.55, 1.0, 1.6, 2.0):
        params = model.params(speed)
        plan = tr.plan_speed_grid(model, [speed])
        fine = np.linspace(0.0, 1.0, 20001)
        angles = tr.plan_angles(plan, fine, speed)
        hip, knee = angles["hip_right_deg"], angles["knee_right_deg"]
        # never beyond the control points (no overshoot); within the grid's reach of them
        assert params["hip_flexion_deg"] - 1e-4 <= hip.max() <= params["hip_flexion_deg"] + 1e-9
        assert params["hip_extension_deg"] - 1e-9 <= hip.min() <= params["hip_extension_deg"] + 1e-4
        assert params["knee_swing_flexion_deg"] - 1e-4 <= knee.max() <= params["knee_swing_flexion_deg"] + 1e-9


def test_correction_basis_is_zero_at_the_far_end_and_has_unit_curvature():
    """p: zero value and slope at both ends, p''(0) = 1; q its mirror image with q''(1) = 1."""
    p, q = shapes.correction_basis()
    for table in (p, q):
        a, b, c, d = table
        assert a[0] == pytest.approx(0.0, abs=1e-15) and b[0] == pytest.approx(0.0, abs=1e-15)
        assert (a + b + c + d)[-1] == pytest.approx(0.0, abs=1e-12)
        assert (b + 2 * c + 3 * d)[-1] == pytest.approx(0.0, abs=1e-12)
    start, end = shapes.end_curvatures(np.stack([p, q], axis=1))
    assert start == pytest.approx([1.0, 0.0], abs=1e-12) and end == pytest.approx([0.0, 1.0], abs=1e-12)
