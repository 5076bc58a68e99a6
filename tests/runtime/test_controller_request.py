"""The controller's tables take a `PlanRequest` as the other commands do (issue 20's leftover); old keywords work."""

from __future__ import annotations

import json

import numpy as np
import pytest

import gaitdata.cli.table as table_command
from gaitdata.cli import main
from gaitdata.controller import build_compact_table, build_table
from gaitdata.errors import InputValueError
from gaitdata.trajectory.request import PlanRequest

#: The paper's shoulder rule (shoulder = factor x opposite hip): what these tests check, that a request and its keywords
#: build one table, does not depend on the rule, and the measured arm's centre tables are ~90 % of a build's CPU
#: (measured: 4.5 -> 0.49 CPU-s a table); the rule is one more field the request carries.
CHILD = PlanRequest(population="child", height_cm=120.0, shoulder_factor=0.5, shoulder="paper")
SMALL = {"phase_points": 32, "tolerance_deg": 0.05}


def _same_lookup(a, b) -> bool:
    return (np.array_equal(a.speeds_mps, b.speeds_mps) and a.info == b.info
            and all(np.array_equal(a.angles_deg[j], b.angles_deg[j]) for j in a.angles_deg))


@pytest.fixture(scope="module")
def child_by_request(model):
    """``build_table(model, request=CHILD, **SMALL)``: compared by the first test, handed on by the command's spy."""
    return build_table(model, request=CHILD, **SMALL)


def test_build_table_takes_a_request_or_its_keywords_alike(model, child_by_request):
    """``build_table(request=r)`` is the table of the old keywords; a keyword replaces the request's field."""
    by_request = child_by_request
    by_keywords = build_table(model, population="child", height_cm=120.0, shoulder_factor=0.5, shoulder="paper",
                              **SMALL)
    assert _same_lookup(by_request, by_keywords) and by_request.info["population"] == "child"
    adult = build_table(model, request=CHILD, population="adult", **SMALL)
    assert adult.info["population"] == "adult" and adult.info["height_cm"] == 120.0 and adult.shoulder_factor == 0.5
    assert by_request.info["shoulder"] == adult.info["shoulder"] == "paper"


def test_build_compact_table_takes_a_request_or_its_keywords_alike(model, compact_child):
    """The compact table too: from ``request=PlanRequest(population="child")`` the very codes and nodes of the
    session's ``build_compact_table(model, population="child")``.
    """
    by_request = build_compact_table(model, request=PlanRequest(population="child"))
    assert np.array_equal(by_request.speeds_mps, compact_child.speeds_mps)
    assert all(np.array_equal(by_request.codes[j], compact_child.codes[j]) for j in by_request.codes)
    assert by_request.info == compact_child.info


@pytest.mark.parametrize("field, value", [("start_phase", 0.25), ("lead", "left"), ("cadence_factor", 0.5),
                                          ("amplitude_factor", 0.5)])
def test_a_table_refuses_what_it_cannot_hold(model, field, value):
    """A start phase, lead leg, cadence or amplitude factor is refused in one line naming it; a non-field is a
    TypeError as before.
    """
    with pytest.raises(InputValueError, match=field):
        build_table(model, request=PlanRequest(**{field: value}), **SMALL)
    with pytest.raises(TypeError, match="speed_mps"):
        build_table(model, speed_mps=1.0)


def test_the_table_command_hands_the_planner_a_request(child_by_request, tmp_path, monkeypatch):
    """``gaitdata table`` builds its table from a `PlanRequest` (``plan_request``), as ``trajectory`` does."""
    seen = []
    real = table_command.build_table
    # the very options of `child_by_request` (the default method and top speed): that table, not a second build
    expected = {"request": CHILD, "max_speed_mps": None, **SMALL}

    def spy(model, **options):
        seen.append(options)
        return child_by_request if options == expected else real(model, **options)

    monkeypatch.setattr(table_command, "build_table", spy)
    out = tmp_path / "child.json"
    assert main(["table", "--out", str(out), "--population", "child", "--height-cm", "120", "--shoulder-factor",
                 "0.5", "--shoulder", "paper", "--phase-points", "32", "--tolerance-deg", "0.05"]) == 0
    (options,) = seen
    assert options["request"] == CHILD.replace(method="template")
    assert set(options) == {"request", "max_speed_mps", "tolerance_deg", "phase_points"}
    document = json.loads(out.read_text())
    assert document["table"]["population"] == "child" and document["table"]["shoulder_factor"] == 0.5
