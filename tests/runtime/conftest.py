"""Fixtures of the runtime tests: the controller's default tables.

Each is built once per test run, by whichever pytest-xdist worker asks first (`run_once`: a few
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
def compact_adult(model, run_once):
    """The default compact table of the default adult."""
    return run_once("compact-adult", lambda directory: build_compact_table(model, population="adult"))


@pytest.fixture(scope="session")
def compact_child(model, run_once):
    """The default compact table of the default child (1.154 m)."""
    return run_once("compact-child", lambda directory: build_compact_table(model, population="child"))


@pytest.fixture(scope="session")
def lookup_adult(model, run_once):
    """The default lookup table (what `GaitController` reads by default) of the default adult."""
    return run_once("lookup-adult", lambda directory: build_table(model))


@pytest.fixture(scope="session")
def lookup_child(model, run_once):
    """The default lookup table of the 1.154 m child (`CHILD_CM`)."""
    return run_once("lookup-child", lambda directory: build_table(model, population="child", height_cm=CHILD_CM))
