"""Every docstring example of the runtime runs as written, and an example is a doctest, never prose."""

from __future__ import annotations

import doctest
import importlib
import inspect
import re
from pathlib import Path

import pytest

import gaitdata

PACKAGE = Path(gaitdata.__file__).parent
#: Every module of the runtime (the pipeline's docstrings need a checkout and are the report's).
RUNTIME_MODULES = sorted(
    ".".join(("gaitdata", *path.relative_to(PACKAGE).with_suffix("").parts)).removesuffix(".__init__")
    for path in PACKAGE.rglob("*.py") if path.relative_to(PACKAGE).parts[0] not in ("pipeline", "__main__.py"))
#: The modules of the package face's names, each with examples of its own.
PUBLIC_API = ("gaitdata.model", "gaitdata.results", "gaitdata.trajectory", "gaitdata.controller",
              "gaitdata.trajectory.output")
FLAGS = doctest.ELLIPSIS | doctest.NORMALIZE_WHITESPACE


@pytest.fixture(scope="module")
def results() -> dict:
    """Module -> (failed, attempted) of its doctests."""
    out = {}
    for name in RUNTIME_MODULES:
        result = doctest.testmod(importlib.import_module(name), optionflags=FLAGS)
        out[name] = (result.failed, result.attempted)
    return out


def test_every_runtime_docstring_example_runs(results):
    """`>>>` examples in every runtime module give what they say."""
    assert {name: failed for name, (failed, _) in results.items() if failed} == {}
    assert len(results) > 40


def test_the_public_api_has_examples(results):
    """The modules of GaitModel, GaitParameters, the planner, the controller and Table show how they are used."""
    assert {name: attempted for name, (_, attempted) in results.items() if name in PUBLIC_API and not attempted} == {}


def _docstrings(module):
    yield module.__name__, module.__doc__ or ""
    for name, value in vars(module).items():
        if (inspect.isclass(value) or inspect.isfunction(value)) and value.__module__ == module.__name__:
            yield f"{module.__name__}.{name}", value.__doc__ or ""
            for attribute, member in vars(value).items() if inspect.isclass(value) else ():
                if inspect.isfunction(member) or isinstance(member, (property, classmethod, staticmethod)):
                    yield f"{module.__name__}.{name}.{attribute}", inspect.getdoc(member) or ""


def test_an_examples_section_holds_doctests():
    """A numpydoc ``Examples`` section is made of ``>>>`` examples (which the tests run), not prose."""
    prose = []
    for name in RUNTIME_MODULES:
        for where, text in _docstrings(importlib.import_module(name)):
            section = re.search(r"^\s*Examples\n\s*-{8,}\n(.*?)(?:\n\s*\n\s*[A-Z][a-z]+\n\s*-{3,}|\Z)", text,
                                flags=re.S | re.M)
            if section and ">>>" not in section.group(1):
                prose.append(where)
    assert prose == []
