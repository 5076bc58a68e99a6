"""Issue 8 items 3 and 7 (and 13's planner parts): nothing impossible or blank is returned, no overflow."""

from __future__ import annotations

import copy
import math

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError
from gaitdata.trajectory.evaluate import MAX_SHOULDER_FACTOR, check_setpoints
from gaitdata.trajectory.planner import MAX_EXTRAPOLATION


@pytest.mark.parametrize("factor, fragment", [
    (1e308, "above 1.5"), (1000.0, "above 1.5"), (1.6, "above 1.5"), (float("nan"), "not finite"), (-1.0, "negative"),
])
def test_shoulder_factor_is_bounded(model, factor, fragment):
    with pytest.raises(InputValueError, match=fragment):
        tr.plan_trajectory(model, 1.2, 100, duration_s=1.0, shoulder_factor=factor)


def test_the_largest_shoulder_factor_keeps_the_arms_in_range(model):
    """At the bound, the fastest run the model covers still swings the arms inside the stated range."""
    _, top = model.speed_domain_mps(gait="run")
    lo, hi = tr.JOINT_RANGE_DEG["shoulder"]
    for shoulder in ("data", "paper"):
        run = tr.plan_trajectory(model, top, 500, duration_s=2.0, shoulder_factor=MAX_SHOULDER_FACTOR,
                                 shoulder=shoulder)
        assert lo <= run["shoulder_left_deg"].min() and run["shoulder_left_deg"].max() <= hi


def test_extrapolation_has_a_stated_limit(model):
    """`--extrapolate --speed 1e6` wrote hip +-5.4e6 deg; now refused in one line, without numpy warnings."""
    _, top = model.speed_domain_mps(gait="run")
    for speed in (1e6, 1e308, MAX_EXTRAPOLATION * top * 1.01):
        with _no_warnings():
            with pytest.raises(InputValueError, match=f"beyond {MAX_EXTRAPOLATION:g} times the top"):
                tr.plan_trajectory(model, speed, 10, duration_s=0.5, extrapolate=True)


class _no_warnings:
    """Fail if a numpy RuntimeWarning is emitted inside."""

    def __enter__(self):
        self._old = np.seterr(all="raise")

    def __exit__(self, *exc):
        np.seterr(**self._old)
        return False


def test_start_phase_must_be_finite_and_templates_a_library(model):
    """start_phase=nan returned all-NaN setpoints; templates='bogus' an AttributeError."""
    for bad in (float("nan"), float("inf")):
        with pytest.raises(InputValueError, match="start phase .* is not finite"):
            model.trajectory(1.2, 100, duration_s=1.0, start_phase=bad)
    with pytest.raises(InputValueError, match="templates 'bogus' is not a TemplateLibrary"):
        model.trajectory(1.2, 100, duration_s=1.0, templates="bogus")
    with pytest.raises(InputValueError, match="a leading leg or a start phase, not both"):
        model.trajectory(1.2, 100, duration_s=1.0, start_phase=0.3, lead="right")


def test_lead_picks_the_leg_that_swings_first(model):
    """Right lead: the right leg half a cycle on, so the right knee starts its swing first."""
    left = model.trajectory(1.2, 200, duration_s=1.0)
    right = model.trajectory(1.2, 200, duration_s=1.0, lead="right")
    assert left.plan["lead"] == "left" and right.plan["lead"] == "right"
    np.testing.assert_allclose(right["knee_right_deg"], left["knee_left_deg"], atol=1e-9)
    assert "starts mid-stride at full amplitude" in left.plan["motion_notes"][0]
    standing = model.trajectory(([0.0, 2.0], [0.0, 1.2]), 200, lead="right")
    assert standing.plan["motion_notes"] == ["starts from standing; the right leg swings first"]


@pytest.mark.parametrize("duration, rate", [(1e308, 1e308), (1e308, 100.0), (1e9, 1e6)])
def test_overflow_of_samples_is_one_line(model, duration, rate):
    with pytest.raises(InputValueError, match="at most 50000000 per call"):
        tr.plan_trajectory(model, 1.2, rate, duration_s=duration)


def test_a_profile_time_of_1e308_without_a_duration(model):
    with pytest.raises(InputValueError, match="more samples than a float can count"):
        tr.plan_trajectory(model, ([0.0, 1e308], [1.0, 1.0]), 100)


def test_nan_is_a_violation_in_motor_reports():
    """`motor_requirements(...).ok` was True for NaN setpoints: NaN never exceeded a limit."""
    t = np.arange(100) / 100.0
    table = {"time_s": t, **{f"{j}_deg": np.sin(t) for j in tr.MOTOR_JOINTS}}
    table["knee_left_deg"] = np.full(100, np.nan)
    report = tr.motor_requirements(table)
    assert not report.ok
    assert any(v.startswith("knee_left: velocity is nan") for v in report.violations)
    assert math.isnan(report.joint("knee_left")["peak_velocity_dps"])


def test_nan_templates_are_never_returned(model):
    """A coefficient document with NaN template shapes (loaded past its checks): the plan is refused
    before anything is returned (issue 8: empty joint cells were written).
    """
    document = copy.deepcopy(model.document)
    for template in document[tr.TEMPLATES_KEY]["gaits"]["walk"]["templates"]:
        template["joints"]["knee"]["segments"][1] = [float("nan")] * tr.SEGMENT_POINTS
    broken = GaitModel(document, _checked=True)
    with pytest.raises(InputValueError, match="not finite|nan"):
        tr.plan_trajectory(broken, 1.2, 100, duration_s=1.0)


def test_check_setpoints_names_column_time_and_value():
    block = np.zeros((len(tr.COLUMNS), 4))
    block[0] = [0.0, 0.1, 0.2, 0.3]
    block[tr.COLUMNS.index("hip_right_deg"), 2] = 123.0
    with pytest.raises(InputValueError, match="hip_right_deg is 123 deg at t = 0.2 s"):
        check_setpoints(block)
    block[tr.COLUMNS.index("hip_right_deg"), 2] = np.nan
    with pytest.raises(InputValueError, match="hip_right_deg is nan at t = 0.2 s"):
        check_setpoints(block)


def _refusal(block) -> str:
    """`check_setpoints`' message for ``block`` ("" if it passes)."""
    try:
        check_setpoints(block)
    except InputValueError as error:
        return str(error)
    return ""


_BAD_VALUES = ([(row, value) for row in range(len(tr.COLUMNS)) for value in (np.nan, np.inf, -np.inf)]
               + [(row, side) for row in range(3, len(tr.COLUMNS)) for side in ("below", "above")])


@pytest.mark.parametrize("row, value", _BAD_VALUES)
def test_check_setpoints_refuses_every_bad_value_in_every_row(row, value):
    """A NaN, an infinity, or (angle rows) a value just outside the joint's range, in any row, is refused
    naming that column and the sample's time, as the value-by-value search of the message finds it.
    """
    block = np.zeros((len(tr.COLUMNS), 5))
    block[0] = [0.0, 0.1, 0.2, 0.3, 0.4]
    if isinstance(value, str):
        lo, hi = tr.JOINT_RANGE_DEG[tr.COLUMNS[row].split("_")[0]]
        value = np.nextafter(lo, -np.inf) if value == "below" else np.nextafter(hi, np.inf)
    block[row, 3] = value
    message = _refusal(block)
    assert f"{tr.COLUMNS[row]} is " in message and ("at t = 0.3 s" in message or row == 0)
    block[row, 3] = 0.3 if row == 0 else 0.0
    assert _refusal(block) == ""


def test_check_setpoints_passes_finite_values_whose_sum_overflows():
    """Finite values are never refused for their sum (the quick check's sum overflowing sends it to the full search)."""
    block = np.zeros((len(tr.COLUMNS), 4))
    block[1] = 1.5e308      # phase, cycles: finite, each pair sums past the largest float
    block[2] = 1e308
    assert _refusal(block) == ""
    block[4, 2] = np.inf
    assert "hip_right_deg is inf at t = 0.0 s" in _refusal(block)
