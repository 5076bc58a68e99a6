"""The logs of the run-check tests: what a controller-driven mannequin records on a preset's speed profile."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import GaitModel
from gaitdata import scenarios as sc
from gaitdata.controller import GaitController
from gaitdata.trajectory.output import JOINTS

DT = 0.01


@pytest.fixture(scope="module")
def model():
    return GaitModel.load()


@pytest.fixture(scope="module", autouse=True)
def tables_built_once(built_once):
    """Each `GaitController(model, ...)` here (a log's, and `check_recorded_run`'s replay of it) builds its table once.

    The logs' controller and the check's replay ask for the same preset's table: built each time, that was 12
    builds of three tables in test_checks.py alone. Both files ignore the builds' ExtrapolationWarning.
    """
    from gaitdata.controller import loop

    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(loop, "build_table", built_once(loop.build_table))
        yield


@pytest.fixture(scope="module")
def controller_log(model):
    """``controller_log(name)``: the carrier's speed and the joints a `GaitController` (filter off) commands, 100 Hz.

    Each preset's log is made once per module; every call gets its own copy (the tests inject faults in place).
    """
    made = {}

    def make(name: str) -> dict:
        preset = sc.get_preset(name)
        profile, phases = preset.profile()
        time = np.arange(0.0, phases["duration_s"] + 1.0, DT)
        speed = profile.speed_at(np.minimum(time, phases["duration_s"]))
        options = preset.plan_options()
        controller = GaitController(model, population=options["population"], height_cm=options["height_cm"],
                                    shoulder_factor=options["shoulder_factor"], shoulder=options["shoulder"],
                                    speed_filter_hz=None)
        rows = [controller.update(DT, speed_mps=float(v)) for v in speed]
        log = {"time_s": time, "speed_mps": speed}
        log.update({f"{j}_deg": np.array([getattr(r, f"{j}_deg") for r in rows]) for j in JOINTS})
        return log

    def copied(name: str) -> dict:
        if name not in made:
            made[name] = make(name)
        return {key: values.copy() for key, values in made[name].items()}

    return copied
