"""What a controller that follows the carrier cannot do is refused when it is made, naming each option."""

from __future__ import annotations

import pytest

from gaitdata.controller import GaitController
from gaitdata.errors import InputValueError
from gaitdata.trajectory.request import PlanRequest


@pytest.mark.parametrize("options, named", [
    ({"lead": "left"}, "no lead"),
    ({"cadence_factor": 1.2}, "no cadence_factor"),
    ({"amplitude_factor": 0.8}, "no amplitude_factor"),
    ({"request": PlanRequest(lead="left", cadence_factor=1.2)}, "no lead, cadence_factor"),
])
def test_lead_cadence_and_amplitude_options_are_refused_before_anything_is_built(model, options, named):
    """The controller follows the carrier from its start phase with the planner's cadence and amplitude: one error."""
    with pytest.raises(InputValueError, match=rf"^GaitController takes {named} \(it follows the carrier"):
        GaitController(model, **options)
