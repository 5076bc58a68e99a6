"""Fixtures of the runtime tests: the controller's default tables, the presets' mannequins' (``built_once``, any table
once per run, is tests/conftest.py's: the report build shares it).

Each is built once per test run, by whichever pytest-xdist worker asks first (`table_once`, `run_once`: a few
CPU-seconds each, 13.5 for the four, which every worker would otherwise build again), and read
from its pickle by the others: the very arrays and info of ``build_compact_table(model, ...)`` /
``build_table(model, ...)``.
"""

from __future__ import annotations

import pytest

from gaitdata.controller import build_compact_table, build_table

#: The child of the track tests, cm (the 1.154 m child of the protocols' child targets).
CHILD_CM = 115.4


@pytest.fixture(scope="session")
def compact_adult(table_once):
    """The default compact table of the default adult."""
    return table_once(build_compact_table, population="adult")


@pytest.fixture(scope="session")
def compact_child(table_once):
    """The default compact table of the default child (no height given: the model's child, not `CHILD_CM`'s)."""
    return table_once(build_compact_table, population="child")


@pytest.fixture(scope="session")
def lookup_adult(table_once):
    """The default lookup table (what `GaitController` reads by default) of the default adult."""
    return table_once(build_table)


@pytest.fixture(scope="session")
def lookup_child(table_once):
    """The default lookup table of the 1.154 m child (`CHILD_CM`; the report's table of that child too)."""
    return table_once(build_table, population="child", height_cm=CHILD_CM)


@pytest.fixture(scope="session")
def compact_adult_180cm(table_once):
    """The compact table of the 1.80 m adult (the presets' adult mannequin; not the default adult's height)."""
    return table_once(build_compact_table, population="adult", height_cm=180.0)


@pytest.fixture(scope="session")
def compact_child_115cm(table_once):
    """The compact table of the 1.154 m child (the presets' child mannequin)."""
    return table_once(build_compact_table, population="child", height_cm=CHILD_CM)
