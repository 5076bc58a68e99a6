"""`gaitdata.trajectory.tables`, the old name of `gaitdata.trajectory.layout`, still gives its names."""

from __future__ import annotations

import importlib

from gaitdata.trajectory import layout


def test_the_old_module_name_gives_the_layouts_names():
    """Imported (again: its lines run whatever imported it before), it holds layout's ``__all__``, the same objects."""
    tables = importlib.reload(importlib.import_module("gaitdata.trajectory.tables"))
    assert tables.__all__ == layout.__all__ and tables.__all__
    assert all(getattr(tables, name) is getattr(layout, name) for name in layout.__all__)
