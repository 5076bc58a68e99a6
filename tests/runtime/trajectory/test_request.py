"""One `PlanRequest` carries the options to the planner, the motion services, the scenarios and the controller."""

from __future__ import annotations

import dataclasses
import warnings

import numpy as np
import pytest

from gaitdata import scenarios as sc
from gaitdata import trajectory as tr
from gaitdata.errors import ExtrapolationWarning, InputValueError
from gaitdata.trajectory import evaluate
from gaitdata.trajectory.request import GRID_OPTIONS, PLAN_OPTIONS, PlanRequest

CHILD = PlanRequest(population="child", height_cm=120.0, shoulder_factor=0.5, lead="right")


def _values(run) -> np.ndarray:
    """Every column of a trajectory, (9, n)."""
    return np.array([run[column] for column in tr.COLUMNS])


def test_request_is_frozen_and_keywords_replace_its_fields():
    """`PlanRequest.of` applies keywords over a request; an unknown keyword is a TypeError naming it."""
    with pytest.raises(dataclasses.FrozenInstanceError):
        CHILD.population = "adult"
    assert PlanRequest.of(CHILD) is CHILD
    changed = PlanRequest.of(CHILD, gait="walk")
    assert changed.gait == "walk" and changed.population == "child" and CHILD.gait == "auto"
    assert CHILD.replace(lead=None).lead is None
    with pytest.raises(TypeError, match="'duration'"):
        PlanRequest.of(CHILD, duration=3.0)
    with pytest.raises(TypeError, match="PlanRequest"):
        PlanRequest.of({"population": "child"})
    assert set(GRID_OPTIONS) < set(PLAN_OPTIONS) and tuple(CHILD.options()) == PLAN_OPTIONS


def test_the_planner_takes_a_request_or_its_keywords_alike(model):
    """``plan_trajectory(request=r)`` gives the very samples of the old keywords; a keyword overrides the request."""
    by_request = tr.plan_trajectory(model, 1.0, 200, duration_s=1.5, request=CHILD)
    by_keywords = tr.plan_trajectory(model, 1.0, 200, duration_s=1.5, population="child", height_cm=120.0,
                                     shoulder_factor=0.5, lead="right")
    assert np.array_equal(_values(by_request), _values(by_keywords))
    assert by_request.plan == by_keywords.plan
    walked = tr.plan_trajectory(model, 1.0, 200, duration_s=1.5, request=CHILD, shoulder_factor=0.0,
                                shoulder="paper")
    assert np.all(walked["shoulder_left_deg"] == 0.0) and walked.plan["population"] == "child"
    assert model.trajectory(1.0, 200, duration_s=1.5, request=CHILD).plan["population"] == "child"


def test_motion_services_take_the_request(model):
    """Sizing, cycles, requirements against speed and limits fitting answer a request as its keywords."""
    kwargs = CHILD.replace(lead=None).options()
    request = CHILD.replace(lead=None)
    sized = tr.motor_sizing(model, 1.0, duration_s=2.0, request=request)
    again = tr.motor_sizing(model, 1.0, duration_s=2.0, **kwargs)
    assert [r["peak_accel_dps2"] for r in sized.table.rows()] == [r["peak_accel_dps2"] for r in again.table.rows()]
    cycle = tr.plan_cycle(model, 1.0, request=request)
    assert np.array_equal(cycle["knee_deg"], tr.plan_cycle(model, 1.0, **kwargs)["knee_deg"])
    table = tr.motor_requirements_vs_speed(model, [1.0], request=request)
    assert np.array_equal(table["peak_velocity_dps"],
                          tr.motor_requirements_vs_speed(model, [1.0], **kwargs)["peak_velocity_dps"])
    fit = tr.fit_to_limits(model, 1.0, duration_s=2.0, max_velocity_dps=100.0, request=request)
    assert fit.after.ok and fit.after.plan["population"] == "child"


def test_scenarios_carry_their_request(model):
    """A preset's request has its target and gait; `run_preset` plans it, keywords replacing its fields."""
    preset = sc.get_preset("CPNC")
    request = preset.plan_request(model=model)
    assert (request.population, request.height_cm) == (preset.target_class, preset.height_m * 100.0)
    assert preset.plan_request(model=model, request=PlanRequest(extrapolate=True)).extrapolate
    run = sc.run_preset(model, "CPNC", rate_hz=100.0, request=PlanRequest(lead="right"))
    assert run.trajectory.plan["lead"] == "right" and run.trajectory.plan["population"] == preset.target_class
    assert sc.run_preset(model, "CPNC", rate_hz=100.0, lead="right").trajectory.plan == run.trajectory.plan


def test_the_controller_takes_the_request(model):
    """`GaitController(request=...)` builds the table of its fields; what a controller cannot do is refused."""
    from gaitdata.controller import GaitController

    request = PlanRequest(population="child", height_cm=120.0, start_phase=0.25)
    controller = GaitController(model, request=request, phase_points=64)
    assert controller.request == request and controller.table.info["population"] == "child"
    assert controller.phase_fraction == pytest.approx(0.25)
    with pytest.raises(InputValueError, match="no lead"):
        GaitController(model, lead="left")
    with pytest.raises(TypeError, match="'speed'"):
        GaitController(model, speed=1.0)


def test_a_safe_stop_plans_the_speed_grid_once_and_warns_once(model, monkeypatch):
    """`plan_safe_stop` (steady sizing, every candidate stop, the result) plans one grid: one warning.

    A stop passes every speed below the command, under the measured arm swing's data (a warning).
    Before, it planned the grid 20 times and said the same warning 17 times.
    """
    calls = []
    planned = evaluate.plan_speed_grid

    def counting(*args, **kwargs):
        calls.append(args[1])
        return planned(*args, **kwargs)

    monkeypatch.setattr(evaluate, "plan_speed_grid", counting)
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        stop = tr.plan_safe_stop(model, speed_mps=1.4, phase=0.3, rate_hz=500)
    said = [str(w.message) for w in caught if issubclass(w.category, ExtrapolationWarning)]
    assert stop.stop_time_s > 0 and len(calls) == 1
    assert len(said) == 1 and "shoulder" in said[0], said


def test_a_safe_stop_on_its_one_grid_gives_the_stop_as_planned_alone(model):
    """The stop's result, evaluated on the shared grid, is the plan of its own profile (within 1e-9 deg)."""
    stop = tr.plan_safe_stop(model, speed_mps=1.4, phase=0.3, rate_hz=500)
    alone = tr.plan_trajectory(model, stop.profile, 500, start_phase=0.3)
    assert np.abs(_values(stop.trajectory) - _values(alone)).max() < 1e-9


def test_a_reused_speed_plan_must_cover_the_profile(model):
    """A `SetpointStream` given a speed plan for slower speeds refuses, naming both ranges."""
    plan = evaluate.speed_plan_for(model, [1.0])
    with pytest.raises(InputValueError, match="covers 0-1 m/s"):
        tr.SetpointStream(model, 1.5, 100, duration_s=1.0, speed_plan=plan)
