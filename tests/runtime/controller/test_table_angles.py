"""`LookupTable.angles_of` reads many points as `TableReader.angles` reads one, bit for bit; `max_error_deg` with it."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata.controller import TABLE_JOINTS, GaitController, build_table
from gaitdata.exports.table import check_points, max_error_deg


def _bits(values) -> np.ndarray:
    return np.ascontiguousarray(values, dtype=float).view(np.int64)


@pytest.fixture(scope="module")
def small_table(model):
    """A coarse walk table (16 phase points, 0.1 deg): the point-by-point check is cheap on it."""
    return build_table(model, gait="walk", phase_points=16, tolerance_deg=0.1)


def test_angles_of_is_the_readers_angles_bit_for_bit(lookup_adult):
    """At every speed node and interval middle x phase nodes and middles, and at random and edge points
    (0, the top, phases below 0, above 1 and a hair below a whole cycle), the same bits as `TableReader.angles`.
    """
    table = lookup_adult
    reader = table.reader()
    nodes = table.speeds_mps
    rng = np.random.default_rng(20)
    speeds = np.concatenate([nodes, 0.5 * (nodes[1:] + nodes[:-1]), rng.uniform(0.0, table.top_speed_mps, 4000)])
    phases = rng.uniform(-3.0, 3.0, speeds.size)
    phases[: nodes.size] = np.arange(nodes.size) % table.phase_points / table.phase_points
    edges = np.array([1.0 - 2.0 ** -53, -1e-300, -0.5, 1.0, 0.5 + 2.0 ** -54])
    phases[nodes.size:nodes.size + edges.size] = edges
    points = speeds.size
    expected = np.array([reader.angles(v, p) for v, p in zip(speeds.tolist(), phases.tolist())])
    got = table.angles_of(speeds, phases)
    assert got.shape == (points, 6)
    assert np.array_equal(_bits(got), _bits(expected))


def test_the_readers_cubics_are_the_hermite_formula_of_the_table(lookup_adult):
    """`LookupTable.hermite_cubics` (what the reader reads) is the Hermite formula in plain floats, node by node,
    the last phase interval ending at the first node; computed once and read-only.
    """
    table = lookup_adult
    cubics = table.hermite_cubics()
    points = table.phase_points
    width = 1.0 / points
    flat = table.reader()._coefficients
    for i in (0, 1, table.speeds_mps.size // 2, table.speeds_mps.size - 1):
        for k, joint in enumerate(TABLE_JOINTS):
            y = table.angles_deg[joint][i].tolist()
            m = (table.slopes_dpc[joint][i] * width).tolist()
            expected = []
            for j in range(points):
                n = (j + 1) % points
                dy = y[n] - y[j]
                expected += (y[j], m[j], 3 * dy - 2 * m[j] - m[n], m[j] + m[n] - 2 * dy)
            assert np.array_equal(_bits(cubics[i, k].ravel()), _bits(expected)), (i, joint)
            start = (i * len(TABLE_JOINTS) + k) * points * 4
            assert np.array_equal(_bits(flat[start:start + 4 * points]), _bits(expected)), (i, joint)
    assert table.hermite_cubics() is cubics and not cubics.flags.writeable


def test_max_error_deg_is_the_point_by_point_figure(model, small_table):
    """The table's error against the planner is the figure read point by point through `GaitController.angles_at`
    (as before `angles_of`), to the bit, and no larger than the build's tolerance allows here.
    """
    table = small_table
    grid_speed, grid_phase, exact = check_points(table)
    read = GaitController(table=table, speed_filter_hz=None).angles_at(grid_speed, grid_phase)
    names = [f"{j}_{side}_deg" for j in TABLE_JOINTS for side in ("left", "right")]
    by_points = float(max(np.abs(read[n] - exact[n]).max() for n in names))
    figure = max_error_deg(table)
    assert figure.hex() == by_points.hex()
    assert 0.0 < figure < 1.0
