"""Fixtures of the runtime tests: the controller's default tables, the presets' mannequins', any table once per run.

Each is built once per test run, by whichever pytest-xdist worker asks first (`table_once`, `run_once`: a few
CPU-seconds each, 13.5 for the four, which every worker would otherwise build again), and read
from its pickle by the others: the very arrays and info of ``build_compact_table(model, ...)`` /
``build_table(model, ...)``.
"""

from __future__ import annotations

import hashlib
import inspect

import pytest

from gaitdata.controller import build_compact_table, build_table
from gaitdata.trajectory.request import PlanRequest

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


@pytest.fixture(scope="session")
def built_once(run_once):
    """``built_once(build)``: ``build`` (`build_table`, `build_compact_table`) making each distinct table once per run.

    A table is known by its builder, the model's content hash and its inputs as the builder reads them: the
    `PlanRequest` of ``request`` and the field keywords (``PlanRequest.of``, a frozen dataclass of plain values, by
    its repr) and every other argument with its default, so ``build_table(model, **options)`` and
    ``GaitController``'s ``build_table(model, request=..., phase_points=...)`` of the same options are one table.
    The same inputs build the same table (the export's determinism), so a later call reads the first one's
    (`run_once`, shared by every worker), and a worker keeps what it read (a default table's pickle is 5 MB, 0.2
    CPU-s to read; no test changes a table). What it does not repeat is a build's warnings: patch it in only where
    no test counts them.
    """
    kept = {}

    def wrap(real):
        signature = inspect.signature(real)

        def built(model, **keywords):
            bound = signature.bind(model, **keywords)
            bound.apply_defaults()
            arguments = {name: value for name, value in bound.arguments.items() if name != "model"}
            fields = arguments.pop(next(name for name, p in signature.parameters.items() if p.kind is p.VAR_KEYWORD))
            request = PlanRequest.of(arguments.pop("request"), **fields)
            key = f"{real.__name__} {model.content_sha256} {request!r} {sorted(arguments.items())!r}"
            if key not in kept:
                name = f"{real.__name__}-{hashlib.sha256(key.encode()).hexdigest()[:20]}"
                kept[key] = run_once(name, lambda directory: real(model, **keywords))
            return kept[key]
        return built
    return wrap
