"""The controller's stateless table reads (`gaitdata.controller.queries`): arrays, clipping and bad input."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import GaitController
from gaitdata.errors import InputValueError
from gaitdata.trajectory.output import JOINTS


def test_angles_at_reads_arrays_as_each_point_alone_and_clips_the_speed(lookup_adult):
    """Arrays of speeds and phases give each point's scalar read, in the inputs' shape; speeds clip to [0, top]."""
    controller = GaitController(table=lookup_adult)
    speeds = np.array([[-1.0, 0.7], [1.4, controller.top_speed_mps + 5.0]])
    phases = np.array([[0.1, 0.35], [0.6, 0.9]])
    got = controller.angles_at(speeds, phases)
    assert set(got) == {f"{joint}_deg" for joint in JOINTS}
    for (i, j), v in np.ndenumerate(speeds):
        alone = controller.angles_at(float(min(max(v, 0.0), controller.top_speed_mps)), float(phases[i, j]))
        assert [got[name][i, j] for name in alone] == list(alone.values())
    assert controller.angles_at(-1.0, 0.1) == controller.angles_at(0.0, 0.1)


@pytest.mark.parametrize("bad", [float("nan"), float("inf")])
def test_angles_at_refuses_non_finite_arrays_in_one_line(lookup_adult, bad):
    """A NaN or infinite speed or phase among arrays: InputValueError naming both inputs and their units."""
    controller = GaitController(table=lookup_adult)
    for speeds, phases in (([1.0, bad], [0.1, 0.2]), ([1.0, 1.2], [bad, 0.2])):
        with pytest.raises(InputValueError, match=r"speeds and phases must be finite numbers \(m/s, cycles\)"):
            controller.angles_at(np.array(speeds), np.array(phases))
