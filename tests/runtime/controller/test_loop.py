"""The controller's tick (`gaitdata.controller.loop`): behaviour the mutation check found untested."""

from __future__ import annotations

import math

from gaitdata.controller import GaitController

DT = 0.001


def test_the_phase_is_whole_cycles_and_a_fraction_in_0_1_at_every_tick(lookup_adult):
    """Walking 3 s at 1.4 m/s: `phase_fraction` stays in [0, 1) and `phase_cycles` + it is the setpoints' phase."""
    controller = GaitController(table=lookup_adult)
    controller.reset(speed_mps=1.4)
    for _ in range(3000):
        tick = controller.update(DT, speed_mps=1.4)
        assert 0.0 <= controller.phase_fraction < 1.0
        assert tick.phase == controller.phase_cycles + controller.phase_fraction
    assert controller.phase_cycles >= 2 and math.floor(tick.phase) == controller.phase_cycles
