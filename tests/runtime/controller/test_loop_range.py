"""The controller's last guard: whatever its table reads, an ordinary tick's setpoints stay in JOINT_RANGE_DEG."""

from __future__ import annotations

import dataclasses

import numpy as np

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController
from gaitdata.trajectory.output import JOINTS


def test_a_table_reading_past_a_joints_range_is_clamped_there_on_every_tick(lookup_adult):
    """A table whose knee swings past 160 deg (tripled): walking ticks hold each knee at its range's end, no further.

    (Only one joint leaves the range, at its high end, while the others stay inside it: the clamp must
    look at the highest setpoint, not the lowest.)
    """
    angles = dict(lookup_adult.angles_deg, knee=3.0 * lookup_adult.angles_deg["knee"])
    slopes = dict(lookup_adult.slopes_dpc, knee=3.0 * lookup_adult.slopes_dpc["knee"])
    table = dataclasses.replace(lookup_adult, angles_deg=angles, slopes_dpc=slopes)
    controller = GaitController(table=table)
    controller.reset(speed_mps=1.4, phase=0.0)
    rows = np.array([controller.update(0.001, speed_mps=1.4).angles_deg for _ in range(1500)])
    knees = [k for k, joint in enumerate(JOINTS) if joint.startswith("knee")]
    low, high = tr.JOINT_RANGE_DEG["knee"]
    assert rows[:, knees].max() == high and rows[:, knees].min() >= low    # it reached the end and stopped there
    for k, joint in enumerate(JOINTS):
        joint_low, joint_high = tr.JOINT_RANGE_DEG[joint.split("_")[0]]
        assert joint_low <= rows[:, k].min() and rows[:, k].max() <= joint_high, joint
