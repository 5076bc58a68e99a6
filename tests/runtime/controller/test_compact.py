"""`build_compact_table` checks its options before planning (the tables: tests/runtime/test_compact_table.py)."""

from __future__ import annotations

import pytest

from gaitdata.controller import build_compact_table
from gaitdata.errors import InputValueError


@pytest.mark.parametrize("top, words", [(-1.0, "top speed -1 m/s is not positive"), (0.0, "top speed 0 m/s")])
def test_a_top_speed_that_is_not_positive_is_refused(model, top, words):
    """A given top speed of 0 or below is one error naming it (the command line refuses it first: ``--max-speed``)."""
    with pytest.raises(InputValueError, match=words):
        build_compact_table(model, max_speed_mps=top)
