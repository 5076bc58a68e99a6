"""The speed grid's helpers (`gaitdata.trajectory.grid`): interpolation between grid nodes."""

from __future__ import annotations

import numpy as np

from gaitdata.trajectory.grid import lerp, speed_grid


def test_lerp_of_a_table_at_an_array_of_intervals_is_row_by_row():
    """Each row of a (2, 6) table at intervals [0, 3], weights [0.5, 0.25]: its value plus weight x the next step."""
    table = np.array([[0.0, 2.0, 4.0, 6.0, 8.0, 10.0], [1.0, 1.0, 5.0, 9.0, 13.0, 2.0]])
    out = lerp(table, np.array([0, 3]), np.array([0.5, 0.25]))
    np.testing.assert_array_equal(out, [[1.0, 6.5], [1.0, 10.0]])
    np.testing.assert_array_equal(lerp(table[0], np.array([1, 4]), 0.5), [3.0, 9.0])   # one row alike


def test_speed_grid_nodes_are_as_close_as_documented():
    """Reaching 0.1-2 m/s and 2.5 (v_lo 0.5): nodes at most 0.5/1024 apart below v_lo, 2.5/2048 above; ends kept."""
    grid = speed_grid([(0.1, 2.0)], [2.5], 0.5, marks=[1.2345])
    below, above = grid[(grid >= 0.1) & (grid <= 0.5)], grid[(grid >= 0.5) & (grid <= 2.0)]
    assert np.diff(below).max() <= 0.5 / 1024 * (1 + 1e-12) and below.size >= 0.4 / (0.5 / 1024)
    assert np.diff(above).max() <= 2.5 / 2048 * (1 + 1e-12) and above.size >= 1.5 / (2.5 / 2048)
    assert {0.0, 0.1, 0.5, 1.2345, 2.0, 2.5} <= set(grid.tolist())
    assert not ((grid > 0.0) & (grid < 0.1)).any() and not ((grid > 2.0) & (grid < 2.5)).any()   # not reached
