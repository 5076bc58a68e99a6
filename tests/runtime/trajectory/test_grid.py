"""The speed grid's helpers (`gaitdata.trajectory.grid`): interpolation between grid nodes."""

from __future__ import annotations

import numpy as np

from gaitdata.trajectory.grid import lerp


def test_lerp_of_a_table_at_an_array_of_intervals_is_row_by_row():
    """Each row of a (2, 6) table at intervals [0, 3], weights [0.5, 0.25]: its value plus weight x the next step."""
    table = np.array([[0.0, 2.0, 4.0, 6.0, 8.0, 10.0], [1.0, 1.0, 5.0, 9.0, 13.0, 2.0]])
    out = lerp(table, np.array([0, 3]), np.array([0.5, 0.25]))
    np.testing.assert_array_equal(out, [[1.0, 6.5], [1.0, 10.0]])
    np.testing.assert_array_equal(lerp(table[0], np.array([1, 4]), 0.5), [3.0, 9.0])   # one row alike
