"""Leg-length scaling (`gaitdata.scaling`): dimensionless lengths and frequencies and back."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import scaling


@pytest.mark.parametrize("kind, value, expected", [
    ("length", 1.8, 1.8 / 0.9),
    ("frequency", 2.0, 2.0 * np.sqrt(0.9 / scaling.G_MPS2)),
    ("none", 7.0, 7.0),
])
def test_to_dimensionless_and_back_for_each_kind(kind, value, expected):
    """A length is divided by L, a frequency multiplied by sqrt(L / g), others pass; from_dimensionless undoes it."""
    hat = scaling.to_dimensionless(value, kind, 0.9)
    assert float(hat) == pytest.approx(expected, rel=1e-14)
    assert float(scaling.from_dimensionless(hat, kind, 0.9)) == pytest.approx(value, rel=1e-14)
