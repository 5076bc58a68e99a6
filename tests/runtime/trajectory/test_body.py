"""`gaitdata.trajectory.body`: the height behind a plan, given or derived by inverting the leg-length rule."""

from __future__ import annotations

import pytest

from gaitdata import GaitModel
from gaitdata.errors import InputValueError
from gaitdata.trajectory.body import body_height_m, height_for_leg_length_m


@pytest.fixture(scope="module")
def model():
    return GaitModel.load()


@pytest.mark.parametrize("population, height_cm", [("adult", 150.0), ("adult", 192.5), ("child", 95.0),
                                                   ("child", 131.0)])
def test_the_height_found_gives_the_leg_length_back(model, population, height_cm):
    """Height -> leg length by the model's rule -> height again, within a micrometre (children's ratio by stature)."""
    leg = model.leg_length_m(population=population, height_cm=height_cm)
    assert height_for_leg_length_m(model, leg, population=population) == pytest.approx(height_cm / 100, abs=2e-6)


def test_body_height_given_derived_or_the_reference(model):
    """As given; from a leg length (labelled derived); else the reference body's (the paper's 169 cm and 108 cm)."""
    assert body_height_m(model, height_cm=175) == (1.75, "175 cm as given")
    height, how = body_height_m(model, leg_length_m=0.9)
    assert model.leg_length_m(height_cm=height * 100) == pytest.approx(0.9, abs=1e-6) and "derived" in how
    assert body_height_m(model)[0] == pytest.approx(1.69, abs=1e-6)
    assert body_height_m(model, population="child")[0] == pytest.approx(1.08, abs=1e-6)
    with pytest.raises(InputValueError, match="leg length"):
        body_height_m(model, leg_length_m=5.0)
