"""Fixtures of the runtime tests: the controller's default tables (built once per session: a few seconds each)."""

from __future__ import annotations

import pytest

from gaitdata.controller import build_compact_table, build_table

#: The child of the track tests, cm (the 1.154 m child of the protocols' child targets).
CHILD_CM = 115.4


@pytest.fixture(scope="session")
def compact_adult(model):
    """The default compact table of the default adult (1.80 m)."""
    return build_compact_table(model, population="adult")


@pytest.fixture(scope="session")
def compact_child(model):
    """The default compact table of the default child (1.154 m)."""
    return build_compact_table(model, population="child")


@pytest.fixture(scope="session")
def lookup_adult(model):
    """The default lookup table (what `GaitController` reads by default) of the default adult."""
    return build_table(model)


@pytest.fixture(scope="session")
def lookup_child(model):
    """The default lookup table of the 1.154 m child (`CHILD_CM`)."""
    return build_table(model, population="child", height_cm=CHILD_CM)
