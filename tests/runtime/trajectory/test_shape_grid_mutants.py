"""The grid path's layout and its edges (`gaitdata.trajectory.shape_grid`): what the tolerance tests leave out."""

from __future__ import annotations

import re
import warnings

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.trajectory import shape_grid
from gaitdata.trajectory.output import ANGLE_COLUMNS, COLUMNS


def _grid_plan(model, profile, rate_hz: float):
    """The streamed plan with ``shapes="grid"`` and its `ShapeGrid` (the arm data's extrapolation warnings silenced)."""
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        stream = tr.plan_trajectory(model, profile, rate_hz, shapes="grid", stream=True)
    return stream, stream._fill.__self__


def test_the_grids_reach_each_gait_to_the_bands_far_end_and_the_band_about_it(model):
    """Walking's grid to the band's top, running's from its bottom, the band's 0.25 m/s beyond both; nodes 0.01 m/s."""
    _, grids = _grid_plan(model, ([0.0, 4.0], [0.0, 3.5]), 50.0)
    plan = grids.exact.plan
    low, high = (float(v) for v in plan.transition_mps)
    walk, run, band = grids.grids["walk"], grids.grids["run"], grids.grids["band"]
    assert walk.low_mps == plan.grid_mps[0] and walk.high_mps == pytest.approx(high, abs=1e-12)
    assert run.low_mps == low and run.high_mps == pytest.approx(plan.grid_mps[-1], abs=1e-12)
    assert band.low_mps == low - shape_grid.BAND_MARGIN_MPS
    assert band.high_mps == pytest.approx(high + shape_grid.BAND_MARGIN_MPS, abs=1e-12)
    assert all(0.0 < grid.step_mps <= shape_grid.SPEED_STEP_MPS for grid in (walk, run, band))


def test_a_fast_crossing_reads_each_gaits_grid_and_is_exact_beyond_the_bands(model):
    """Walking up, through the band at 4 m/s^2, running up: within tolerance, each gait's stretch read from its grid.

    Half a stride at 4 m/s^2 is over 0.25 m/s (`BAND_MARGIN_MPS`): samples mixing the gaits lie off the band's grid
    and are evaluated exactly; the walking and running stretches away from the band differ from the exact path
    (they were read from their grids, not evaluated).
    """
    profile = ([0.0, 1.0, 1.4, 2.4], [0.8, 1.3, 2.9, 3.4])
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        exact = tr.plan_trajectory(model, profile, 250.0)
        grid = tr.plan_trajectory(model, profile, 250.0, shapes="grid")
    low, high = exact.plan["transition_band_mps"]
    error = np.max([np.abs(grid[name] - exact[name]) for name in ANGLE_COLUMNS], axis=0)
    assert error.max() <= shape_grid.TOLERANCE_DEG
    speeds = exact["speed_mps"]
    walking, running = speeds < low - 2 * shape_grid.BAND_MARGIN_MPS, speeds > high + 2 * shape_grid.BAND_MARGIN_MPS
    assert walking.sum() > 50 and running.sum() > 50
    assert error[walking].max() > 1e-9 and error[running].max() > 1e-9


def test_at_a_node_and_a_cells_start_the_grid_is_the_exact_shape_in_single_precision(model):
    """At each grid's speed nodes and the cells' starts the grid's angle is the evaluator's, to float32 rounding."""
    _, grids = _grid_plan(model, ([0.0, 4.0], [0.0, 3.4]), 50.0)      # its own grids (the cache keys the speed grid)
    phase = np.tile(np.arange(shape_grid.PHASE_CELLS) / shape_grid.PHASE_CELLS, 4)
    for gait, weight in (("walk", 0.0), ("run", 1.0)):
        grid = grids.grids[gait]
        speeds = np.repeat(grid.low_mps + grid.step_mps * np.array([0, 1, grid.speeds // 2, grid.speeds - 2]),
                           shape_grid.PHASE_CELLS)
        located = grids.exact.locate(speeds, np.full(speeds.size, weight))
        read, expected = np.empty((len(COLUMNS), speeds.size)), np.empty((len(COLUMNS), speeds.size))
        grids.fill(located, phase, read)
        grids.exact.fill(located, phase, expected)
        rows = [COLUMNS.index(name) for name in ANGLE_COLUMNS]
        assert np.abs(read[rows] - expected[rows]).max() < 2e-5, gait      # deg (a 100 deg angle rounds to 4e-6)


def test_the_last_cache_size_requests_grids_are_kept_and_more_evict_the_oldest(model):
    """`CACHE_SIZE` requests (shoulder factors) then the first again: its grids are read, not built; as many newer
    requests evict them.
    """
    profile = ([0.0, 1.0], [1.0, 1.3])

    def grids(factor: float):
        return tr.plan_trajectory(model, profile, 50.0, shapes="grid", shoulder_factor=factor, stream=True) \
            ._fill.__self__.grids

    first = grids(0.31)
    for k in range(1, shape_grid.CACHE_SIZE):
        grids(0.31 + 0.01 * k)
    assert grids(0.31) is first                 # kept among the last CACHE_SIZE (and now the newest)
    for k in range(shape_grid.CACHE_SIZE):
        grids(0.41 + 0.01 * k)
    assert grids(0.31) is not first             # evicted by CACHE_SIZE newer requests, built again


def test_two_people_on_the_same_speed_grid_each_read_their_own_grids(model):
    """A 1.50 m and a 1.90 m adult walking 1.0 -> 1.3 m/s share the plan's speed grid, not its grids: each within
    `TOLERANCE_DEG` of its own exact path (the cache is keyed by the request's options too, not the speeds alone).
    """
    profile = ([0.0, 1.0], [1.0, 1.3])
    plans = {}
    for height_cm in (150.0, 190.0):
        with warnings.catch_warnings():
            warnings.simplefilter("ignore")
            exact = tr.plan_trajectory(model, profile, 100.0, height_cm=height_cm)
            grid = tr.plan_trajectory(model, profile, 100.0, height_cm=height_cm, shapes="grid", stream=True)
        plans[height_cm] = grid._fill.__self__
        read = grid.collect()
        assert max(float(np.abs(read[name] - exact[name]).max()) for name in ANGLE_COLUMNS) <= shape_grid.TOLERANCE_DEG
    short, tall = plans[150.0], plans[190.0]
    assert np.array_equal(short.exact.plan.grid_mps, tall.exact.plan.grid_mps)
    assert short.grids is not tall.grids


def test_the_tolerance_a_file_records_is_the_one_the_documentation_states():
    """`TOLERANCE_DEG`, which a grid plan's file records, is the figure the module's documentation gives a reader."""
    stated = re.search(r"at most `TOLERANCE_DEG` \(([0-9.]+) deg\)", shape_grid.__doc__)
    assert stated and float(stated[1]) == shape_grid.TOLERANCE_DEG
    assert shape_grid.shape_grid_info()["shapes_tolerance_deg"] == shape_grid.TOLERANCE_DEG
