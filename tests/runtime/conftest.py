"""Fixtures of the runtime tests: the default compact tables (built once per session: a few seconds each)."""

from __future__ import annotations

import pytest

from gaitdata.controller import build_compact_table


@pytest.fixture(scope="session")
def compact_adult(model):
    """The default compact table of the default adult (1.80 m)."""
    return build_compact_table(model, population="adult")


@pytest.fixture(scope="session")
def compact_child(model):
    """The default compact table of the default child (1.154 m)."""
    return build_compact_table(model, population="child")
