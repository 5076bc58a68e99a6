"""The report's first-page numbers are for the bodies of the test protocols, read from data/raw/protocols."""

from __future__ import annotations

import pytest

from gaitdata.pipeline.report import numbers
from gaitdata.pipeline.sources import protocols

#: The Euro NCAP scenarios whose targets the report's adult and child are (near side adult, near side child).
TARGETS = {"adult": "euroncap-cpna", "child": "euroncap-cpnco"}


def test_the_scenario_bodies_are_the_protocols_targets():
    """Each height is its target's in data/raw/protocols/scenarios.csv (not a number the test reads from the report)."""
    heights = dict(numbers.SCENARIOS)
    assert set(heights) == set(TARGETS)
    for population, scenario in TARGETS.items():
        row = protocols.scenario(scenario)
        assert row["target_class"] == population
        assert heights[population] == pytest.approx(100.0 * float(row["target_height_m"]), abs=1e-9), population


def test_the_scenario_table_is_for_those_heights(model):
    """The table `scenario_table` builds holds the parameters at the protocols' heights (as `params` gives them)."""
    for scenario in numbers.scenario_table(model):
        height_cm = 100.0 * float(protocols.scenario(TARGETS[scenario.population])["target_height_m"])
        assert scenario.height_cm == pytest.approx(height_cm)
        column = next(c for c in scenario.columns if c.model_set == "refit" and not c.absent)
        expected = model.params(column.speed_kmh / 3.6, population=scenario.population, height_cm=height_cm)
        assert column.values["step_length_m"] == pytest.approx(float(expected["step_length_m"]), rel=1e-12)
