"""The package face's lazy names (PEP 562 ``__getattr__``): the planner's names and the sub-packages on first use."""

from __future__ import annotations

import importlib

import pytest

import gaitdata


@pytest.mark.parametrize("name, module", [("plan_trajectory", "gaitdata.trajectory"),
                                          ("PlanRequest", "gaitdata.trajectory")])
def test_a_lazy_name_is_the_planners_and_kept_once_looked_up(name, module):
    """``gaitdata.plan_trajectory`` is `gaitdata.trajectory`'s, found by the hook and then held by the face."""
    value = gaitdata.__getattr__(name)
    assert value is getattr(importlib.import_module(module), name)
    assert vars(gaitdata)[name] is value and name in dir(gaitdata)


def test_a_sub_package_is_reachable_before_it_is_imported_and_an_unknown_name_is_refused():
    """``gaitdata.exports`` imports the sub-package; a name the face does not have is an AttributeError naming it."""
    assert gaitdata.__getattr__("exports") is importlib.import_module("gaitdata.exports")
    with pytest.raises(AttributeError, match=r"^module 'gaitdata' has no attribute 'plan'$"):
        gaitdata.__getattr__("plan")
