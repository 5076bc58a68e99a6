"""The drive map (``--joint-map``: sign, offset, gear, counts) on the controller, as the file exports apply it."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.controller import GaitController
from gaitdata.errors import InputValueError
from gaitdata.trajectory.output import JOINTS
from gaitdata.trajectory.writer import read_joint_map

MAP_CSV = """joint,sign,offset_deg,gear_ratio,counts_per_rev
# a geared knee drive in counts, a reversed hip in motor deg
knee_left,-1,5,100,4096
knee_right,1,-2,100,4096
hip_left,-1,0,50,
"""


@pytest.fixture(scope="module")
def table(lookup_adult):
    return lookup_adult


@pytest.fixture()
def mapping(tmp_path):
    path = tmp_path / "drives.csv"
    path.write_text(MAP_CSV)
    return path


def test_a_joint_map_reads_gear_and_counts(mapping):
    """The optional gear_ratio and counts_per_rev columns: counts where given, motor deg where only the gear is."""
    joint_map = read_joint_map(mapping, joints=JOINTS)
    assert joint_map.in_counts("knee_left") and not joint_map.in_counts("hip_left")
    assert joint_map.position("knee_left", 10.0) == pytest.approx((-10.0 + 5.0) * 100 * 4096 / 360)
    assert joint_map.rate_scale("hip_left") == -50.0 and joint_map.rate_scale("shoulder_left") == 1.0


@pytest.mark.parametrize("row, message", [("knee_left,1,0,0,4096", "gear ratio"), ("knee_left,1,0,2,-1", "counts"),
                                          ("knee_left,1,0,2", "give joint")])
def test_a_bad_gear_or_count_is_one_line_naming_it(tmp_path, row, message):
    """A gear ratio or count that is not a positive number, or a short row: InputValueError naming it."""
    path = tmp_path / "bad.csv"
    path.write_text("joint,sign,offset_deg,gear_ratio,counts_per_rev\n" + row + "\n")
    with pytest.raises(InputValueError, match=message):
        read_joint_map(path, joints=JOINTS)


def test_the_controllers_motor_setpoints_are_the_maps_of_its_setpoints(table, mapping):
    """`GaitController.motor` is `JointMap.position` / `rate_scale` of each tick's angles and feed-forward."""
    controller = GaitController(table=table, joint_map=mapping)
    joint_map = controller.joint_map
    for tick in range(1500):
        s = controller.update(0.001, speed_mps=1.39 * min(1.0, tick / 1000))
    motor = controller.motor()
    k = JOINTS.index("knee_left")
    assert motor.units[k] == "counts" and motor.units[JOINTS.index("hip_left")] == "deg"
    assert motor.position[k] == joint_map.position("knee_left", s.knee_left_deg)
    assert motor.velocity[k] == pytest.approx(s.knee_left_velocity_dps * -100 * 4096 / 360, rel=1e-12)
    assert motor.accel[k] == pytest.approx(s.knee_left_accel_dps2 * -100 * 4096 / 360, rel=1e-12)
    assert motor.velocity[k] != 0.0 and motor.accel[k] != 0.0
    plain = GaitController(table=table)
    s = plain.update(0.001, speed_mps=0.5)
    assert plain.motor().position == s.angles_deg and plain.motor().velocity == s.velocity_dps
    assert plain.motor().units == ("deg",) * 6


def test_motor_setpoints_equal_a_file_written_with_the_same_map(model, table, mapping, tmp_path):
    """Steady gait: the controller's drive numbers are the CSV's (``--joint-map --derivatives``) for the same motion.

    Positions within 0.005 deg (the table's 0.003 deg and its cubic in phase) and velocities within 0.5 % of the
    peak (the CSV's are differences), both times sign x gear x counts / 360; the CSV names the counts columns
    ``_counts``, ``_velocity_cps``, ``_accel_cps2``.
    """
    speed = 1.39
    planned = tr.plan_trajectory(model, speed, 1000.0, duration_s=4.0)
    out = tmp_path / "motion.csv"
    planned.to_csv(out, joint_map=read_joint_map(mapping, joints=JOINTS), derivatives=True)
    names = out.read_text().splitlines()[0].split(",")
    data = np.loadtxt(out, delimiter=",", skiprows=1)
    assert "knee_left_counts" in names and "knee_left_velocity_cps" in names and "hip_left_deg" in names
    controller = GaitController(table=table, joint_map=mapping)
    controller.reset(speed_mps=speed)
    rows = []
    for _ in range(data.shape[0] - 1):
        controller.update(0.001, speed_mps=speed)
        rows.append(controller.motor())
    inside = slice(3, -3)
    for k, joint in enumerate(JOINTS):
        position = data[1:, names.index(controller.joint_map.column(f"{joint}_deg", joint))]
        velocity = data[1:, names.index(controller.joint_map.column(f"{joint}_velocity_dps", joint))]
        scale = abs(controller.joint_map.rate_scale(joint))
        mine = np.array([r.position[k] for r in rows])
        mine_velocity = np.array([r.velocity[k] for r in rows])
        assert np.abs(mine - position)[inside].max() <= 0.005 * scale
        assert np.abs(mine_velocity - velocity)[inside].max() <= 0.005 * np.abs(velocity).max()
