"""`build_table` refuses a grid beyond `MAX_TABLE_CELLS` speed x phase nodes while it refines, before sampling more."""

from __future__ import annotations

import pytest

from gaitdata.controller import build_table, table
from gaitdata.errors import InputValueError


def test_a_refinement_beyond_the_cap_is_refused_in_one_line(model, monkeypatch):
    """Capped at a 1 deg walk table's nodes, that table is built; refining it to 1e-4 deg is refused, naming both."""
    options = {"phase_points": 16, "max_speed_mps": 1.2}
    cells = build_table(model, tolerance_deg=1.0, **options).speeds_mps.size * 16
    monkeypatch.setattr(table, "MAX_TABLE_CELLS", cells)
    assert build_table(model, tolerance_deg=1.0, **options).speeds_mps.size * 16 == cells
    words = (rf"^the table would need at least \d+ speeds x 16 phases = \d+ nodes at a tolerance of 0.0001 deg; "
             rf"at most {cells} are built: give a larger tolerance or fewer phase points$")
    with pytest.raises(InputValueError, match=words):
        build_table(model, tolerance_deg=1e-4, **options)
