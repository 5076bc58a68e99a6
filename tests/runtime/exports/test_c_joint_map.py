"""The C controller's drives' map (`gd_motor`, ``table --format c --joint-map``) against `GaitController.motor()`.

One short run (a start from standing, walking at 5 km/h, a stop) through the C controller with a
map that has every kind of entry (sign -1, offsets, gear ratios, encoder counts, a joint in motor
deg, joints left as they are) and through `GaitController(table=..., joint_map=...)`: the C's
motor setpoints follow Python's `motor()` within the C controller's tolerances, scaled by each
joint's map, and in the double build `gd_motor` is `JointMap.position` / `rate_scale` applied to
the C's own setpoints exactly (the same operations in the same order).
"""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import GaitController
from gaitdata.exports.c_controller import c_files
from gaitdata.exports.compact import compact_metadata, write_c_pair
from gaitdata.trajectory.joint_map import read_joint_map
from gaitdata.trajectory.output import JOINTS

DT = 0.001
#: Largest angle difference C - Python, deg, by build (float64, float32), as test_c_controller.py allows.
TOLERANCE_DEG = {True: 0.01, False: 0.05}
#: Largest feed-forward difference C - Python over each column's peak (velocity, acceleration), by build,
#: as test_c_controller.py allows.
RATE_TOLERANCE = {True: (1e-6, 1e-4), False: (5e-3, 5e-2)}
MAP_CSV = """joint,sign,offset_deg,gear_ratio,counts_per_rev
# every kind of entry: counts with sign -1 and an offset, motor deg, counts with a fractional gear
hip_left,-1,5.5,50,4096
knee_right,-1,-12.25,100,
shoulder_left,1,3,2.5,1000
knee_left,1,0,1,
"""
DRIVER = r"""
#include <stdio.h>
#include "gait.h"

/* stdin: "dt speed" per tick, or "-1 T" for gd_stop(T); stdout per tick: the angles, velocities and
   accelerations (deg), then gd_motor's positions, velocities and accelerations, GD_JOINTS each. */
int main(void) {
    static gd_controller c;
    gd_config config;
    gd_setpoints s;
    gd_motor_setpoints m;
    double dt, value;
    int k;
    gd_default_config(&config);
    if (gd_init(&c, &config, (gd_real)0.25) != GD_OK) return 1;
    while (scanf("%lf %lf", &dt, &value) == 2) {
        if (dt < 0.0) { gd_stop(&c, (gd_real)value); continue; }
        if (gd_update_speed(&c, (gd_real)dt, (gd_real)value, &s) != GD_OK) return 2;
        gd_motor(&s, &m);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g ", (double)s.angles_deg[k]);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g ", (double)s.velocity_dps[k]);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g ", (double)s.accel_dps2[k]);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g ", (double)m.position[k]);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g ", (double)m.velocity[k]);
        for (k = 0; k < GD_JOINTS; ++k) printf("%.17g%s", (double)m.accel[k], k + 1 < GD_JOINTS ? " " : "\n");
    }
    return 0;
}
"""
#: The run: standing 0.1 s, to 5 km/h in 0.6 s, walking to 1.2 s, a stop of 0.4 s, standing after it.
SPEEDS = np.concatenate([np.zeros(100), np.linspace(0.0, 5 / 3.6, 601)[1:], np.full(500, 5 / 3.6)])
STOP_AT, STOP_S, AFTER_STOP = 1200, 0.4, 500


@pytest.fixture(scope="module")
def joint_map(tmp_path_factory):
    """The map, read from its CSV by `read_joint_map` (the reader ``--joint-map`` uses)."""
    path = tmp_path_factory.mktemp("joint_map") / "drives.csv"
    path.write_text(MAP_CSV, encoding="utf-8")
    return read_joint_map(path, joints=JOINTS)


def _history() -> str:
    ticks = [f"{DT!r} {float(v)!r}\n" for v in SPEEDS]
    return "".join(ticks) + f"-1 {STOP_S!r}\n" + "".join(f"{DT!r} {float(SPEEDS[-1])!r}\n" for _ in range(AFTER_STOP))


@pytest.fixture(scope="module")
def python_run(compact_adult_180cm, joint_map):
    """The run through `GaitController(joint_map=...)`: per tick the angles, then `motor()`'s three columns."""
    controller = GaitController(table=compact_adult_180cm, start_phase=0.25, joint_map=joint_map)
    rows = []
    speeds = list(SPEEDS)
    for tick, speed in enumerate(speeds + [speeds[-1]] * AFTER_STOP):
        if tick == STOP_AT:
            controller.stop(stop_time_s=STOP_S)
        s = controller.update(DT, speed_mps=float(speed))
        m = controller.motor()
        rows.append([*s.angles_deg, *s.velocity_dps, *s.accel_dps2, *m.position, *m.velocity, *m.accel])
    return np.array(rows)


@pytest.fixture(scope="module", params=[True, False], ids=["float64", "float32"])
def c_run(request, cc, compact_adult_180cm, joint_map, tmp_path_factory):
    """The run through the C controller written with the map (one compile per build), as an array and its build."""
    double = request.param
    directory = tmp_path_factory.mktemp(f"c_joint_map_{int(double)}")
    metadata = compact_metadata(compact_adult_180cm)
    source, _ = write_c_pair(directory / "gait.c", lambda header, stem: c_files(
        compact_adult_180cm, metadata, header, stem, joint_map=joint_map))
    driver = directory / "driver.c"
    driver.write_text(DRIVER, encoding="utf-8")
    program = cc.build([source, driver], directory / "driver", double=double, optimise="-O1")
    return np.loadtxt(cc.run(program, _history()).splitlines(), ndmin=2), double


def _scales(joint_map) -> np.ndarray:
    return np.array([joint_map.rate_scale(joint) for joint in JOINTS])


def test_c_motor_follows_python_motor(c_run, python_run, joint_map):
    """gd_motor's position, velocity, acceleration == GaitController.motor() within the C's tolerances x the map."""
    c, double = c_run
    assert c.shape == python_run.shape
    scale = np.abs(_scales(joint_map))
    position = np.abs(c[:, 18:24] - python_run[:, 18:24])
    assert (position <= TOLERANCE_DEG[double] * scale).all(), position.max(axis=0)
    for columns, tolerance in zip((slice(24, 30), slice(30, 36)), RATE_TOLERANCE[double]):
        peak = np.abs(python_run[:, columns]).max(axis=0)
        assert (peak > 0).all()                      # every joint moves in the run: the check bites
        assert (np.abs(c[:, columns] - python_run[:, columns]) <= tolerance * peak).all(), columns


def test_c_motor_is_the_joint_maps_rule(c_run, joint_map):
    """gd_motor applied to the C's own setpoints is JointMap.position / rate_scale: exact in double, to float's ulp."""
    c, double = c_run
    angles, velocity, accel = c[:, 0:6], c[:, 6:12], c[:, 12:18]
    position = np.column_stack([joint_map.position(joint, angles[:, k]) for k, joint in enumerate(JOINTS)])
    expected = np.column_stack([position, _scales(joint_map) * velocity, _scales(joint_map) * accel])
    if double:
        np.testing.assert_array_equal(c[:, 18:36], expected)
    else:
        np.testing.assert_allclose(c[:, 18:36], expected, rtol=1e-6, atol=1e-3)
    # the map acts: hip_left in counts, reversed, offset (what an identity map would not give)
    assert np.allclose(c[:, 18], (-angles[:, 0] + 5.5) * 50 * 4096 / 360, rtol=1e-6)
