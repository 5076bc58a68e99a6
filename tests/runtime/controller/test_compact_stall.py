"""A compact table whose harmonics cannot reach its tolerance stops refining, and says why (no endless halving)."""

from __future__ import annotations

import pytest

from gaitdata import GaitModel
from gaitdata.controller.compact import build_compact_table
from gaitdata.errors import GaitDataWarning

TOO_FEW = {"hip": 2, "knee": 2, "shoulder": 2}


def test_too_few_harmonics_stop_the_refinement_with_a_warning_that_says_what_to_give():
    """Two harmonics each cannot come within 5 deg: a small table and one warning naming the numbers, not 80k nodes."""
    with pytest.warns(GaitDataWarning) as caught:
        table = build_compact_table(GaitModel.load(), harmonics=TOO_FEW, tolerance_deg=5.0, max_speed_mps=1.3)
    said = [str(w.message) for w in caught if "compact table" in str(w.message)]
    assert len(said) == 1 and said == table.info["notes"]
    assert "more than the tolerance 5 deg" in said[0] and "the harmonics in phase limit it" in said[0]
    assert "now hip 2, knee 2, shoulder 2" in said[0]
    assert table.speeds_mps.size < 200 and table.info["max_error_deg"] > 5.0


def test_a_table_that_reaches_its_tolerance_says_nothing(recwarn):
    """The same harmonics with a tolerance they reach: no note, no warning."""
    table = build_compact_table(GaitModel.load(), harmonics=TOO_FEW, tolerance_deg=30.0, max_speed_mps=1.3)
    assert "notes" not in table.info and not [w for w in recwarn if "compact table" in str(w.message)]
