"""`build_compact_table`'s own evaluations (controller/compact_build.py): `plan_angles`'s bits and one product's.

The build evaluates the planner through one `PlanEvaluator` (`_PlanSampler`) and the table's Fourier sums a few
phases per product, the left side rolled from the right (`compact._fourier_sums`); its tables, notes and error
figure were byte for byte those of before (benchmarks/compact_build.py's digests). These check the two
equalities that rest on, on the session's default adult table (its plan spans standing, the walk, the walk ->
run band and running), and the builder's guards.
"""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from gaitdata.controller import compact, compact_build
from gaitdata.errors import InputValueError
from gaitdata.trajectory import plan_angles
from gaitdata.trajectory.control_points import STANDING_POSE_DEG
from gaitdata.trajectory.output import JOINTS


def test_the_sampler_gives_plan_angles_to_the_bit(compact_adult):
    """`_PlanSampler.angles` is `plan_angles` bit for bit over three chunks: standing to running, a lone last speed.

    129 speeds x 1024 phases are two chunks of 64 speeds and one of a single speed (`plan_angles`'s constant-speed
    path), evaluated by one evaluator after the grid of the Fourier analysis (its work arrays reused).
    """
    table = compact_adult
    sampling = {"shoulder_factor": table.shoulder_factor, "shoulder": table.shoulder}
    sampler = compact_build._PlanSampler(table.plan, sampling)
    sampler.angles(table.speeds_mps, np.arange(256) / 256)
    speeds, phases = np.linspace(0.0, table.top_speed_mps, 129), np.arange(1024) / 1024
    assert speeds[1] < table.lowest_speed_mps and table.plan.transition_mps[1] < speeds[-1]
    mine = sampler.angles(speeds, phases)
    grid = np.broadcast_to(phases, (speeds.size, phases.size))
    exact = plan_angles(table.plan, grid, np.broadcast_to(speeds[:, None], grid.shape), **sampling)
    for joint in JOINTS:
        assert np.array_equal(mine[f"{joint}_deg"], exact[f"{joint}_deg"]), joint


@pytest.mark.parametrize("rows, phases", [(256, np.arange(1024) / 1024), (256, np.arange(96) / 96 + 0.01),
                                          (256, np.arange(100) / 100), (1000, np.arange(512) / 512)],
                         ids=["256x1024", "256x96-shifted", "256x100", "1000x512"])
def test_the_fourier_sums_are_one_products_to_the_bit(compact_adult, rows, phases):
    """`_fourier_sums` equals ``values @ _basis(phases + shift)`` in one product, for each joint and side.

    The grids: half a cycle onto itself (the left side rolled, 16 or 32 phases a product), one that is not (two
    products of pieces), one that no width divides and, at 1000 speeds, the hip's 8 phases a product and the
    knee's products too large for one thread (one product each).
    """
    table = compact_adult
    speeds = np.linspace(0.0, table.top_speed_mps, rows)
    index, s = compact._locate(table.speeds_mps, speeds)
    for joint in ("hip", "knee", "shoulder"):
        values = compact._interpolate(table.speeds_mps, table.coefficients(joint), table.break_nodes, index, s)
        order = table.harmonics[joint]
        right, left = compact._fourier_sums(values, phases, order)
        assert np.array_equal(right, values @ compact._basis(phases, order)), joint
        assert np.array_equal(left, values @ compact._basis(phases + 0.5, order)), joint


def test_the_error_figure_is_the_one_of_plan_angles_and_one_products(compact_adult):
    """`compact_error_deg` (coarse: 64 phases, the mid-points, 50 even speeds) equals that figure taken as before.

    Before: `plan_angles` and each side's series in one product, on blocks of 256 speeds.
    """
    table = compact_adult
    nodes = table.speeds_mps
    speeds = np.unique(np.concatenate([nodes, 0.5 * (nodes[:-1] + nodes[1:]), np.linspace(0.0, table.top_speed_mps,
                                                                                            50)]))
    phases = np.arange(64) / 64
    grid = np.broadcast_to(phases, (speeds.size, phases.size))
    exact = plan_angles(table.plan, grid, np.broadcast_to(speeds[:, None], grid.shape),
                        shoulder_factor=table.shoulder_factor, shoulder=table.shoulder)
    index, s = compact._locate(nodes, speeds)
    gain = compact.amplitude(speeds, table.lowest_speed_mps)[:, None]
    worst = 0.0
    for joint in ("hip", "knee", "shoulder"):
        values = compact._interpolate(nodes, table.coefficients(joint), table.break_nodes, index, s)
        stand = STANDING_POSE_DEG.get(joint, 0.0)
        for side, shift in (("right", 0.0), ("left", 0.5)):
            mine = stand + gain * (values @ compact._basis(phases + shift, table.harmonics[joint]) - stand)
            worst = max(worst, float(np.abs(mine - exact[f"{joint}_{side}_deg"]).max()))
    assert speeds.size < 256 and worst > 0.0
    assert compact_build.compact_error_deg(table, phase_points=64, inside=1, even_speeds=50) == worst


def test_the_error_figure_needs_the_tables_plan(compact_adult):
    """A compact table without its plan (as read back from a file) has no error figure: one error saying so."""
    with pytest.raises(InputValueError, match="carries no plan to check it against"):
        compact_build.compact_error_deg(dataclasses.replace(compact_adult, plan=None))


def test_an_envelope_beyond_256_deg_is_refused(compact_adult):
    """Coefficients 10,000 times too large would reach beyond what 16 bits of 1/128 deg hold: an error, not a wrap."""
    table = compact_adult
    huge = dataclasses.replace(table, scales={joint: scale * 1e4 for joint, scale in table.scales.items()})
    with pytest.raises(InputValueError, match="beyond \\+-256 deg"):
        compact_build._envelope(huge)
    low, high = compact_build._envelope(table)
    assert np.array_equal(low, table.envelope_low_deg) and np.array_equal(high, table.envelope_high_deg)


def test_the_builders_names_are_still_importable_from_compact():
    """``from gaitdata.controller.compact import build_compact_table, compact_error_deg`` works as before the move."""
    from gaitdata.controller.compact import build_compact_table, compact_error_deg

    assert build_compact_table is compact_build.build_compact_table
    assert compact_error_deg is compact_build.compact_error_deg
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        compact.no_such_name  # noqa: B018
