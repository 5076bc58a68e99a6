"""A small compact table (the walk to 1.6 m/s, 1 deg): its reader, its files and the `table` command that writes it.

The default tables' accuracy is tests/runtime/test_compact_table.py's (and their C twins the exports'); these
check what does not depend on the table's size -- the reader's reads and derivatives, the stride rule below
``v_lo``, the envelope, the files -- on a table that builds in a fraction of a second, so that the wheel's
run on the oldest numpy executes those lines cheaply (tests/runtime/oldest_numpy.json). Its build's own error
figure (`compact_error_deg`, 2000 speeds x 1024 phases: ~2.5 CPU-s whatever the table's size) is taken
coarsely here (64 phases, the mid-points, 50 even speeds): no check below reads that figure's value.

The build's own evaluations (controller/compact_build.py) are checked against what they replaced, bit
for bit: the planner through one `PlanEvaluator` (`_PlanSampler`) against `plan_angles`, the table's
Fourier sums a few phases per product, the left side rolled from the right (`compact._fourier_sums`),
against one product per side; the error figure against the one taken that way.
"""

from __future__ import annotations

import contextlib
import dataclasses
import functools
import json
import math

import numpy as np
import pytest

from gaitdata.cli import main
from gaitdata.controller import GaitController, build_compact_table, compact, compact_build
from gaitdata.controller.compact import ENVELOPE_STEP_DEG
from gaitdata.errors import InputValueError
from gaitdata.exports import write_table
from gaitdata.trajectory import plan_angles, plan_speed_grid
from gaitdata.trajectory.control_points import STANDING_POSE_DEG
from gaitdata.trajectory.output import JOINTS

#: The small table: the walk up to this speed (m/s), within this of the planner at the refinement checks (deg).
TOP_MPS, TOLERANCE_DEG = 1.6, 1.0


@contextlib.contextmanager
def _coarse_error_check():
    """`build_compact_table`'s error figure taken at 64 phases, the mid-points and 50 even speeds (see the module)."""
    coarse = functools.partial(compact_build.compact_error_deg, phase_points=64, inside=1, even_speeds=50)
    with pytest.MonkeyPatch.context() as patch:
        patch.setattr(compact_build, "compact_error_deg", coarse)
        yield


@pytest.fixture(scope="module")
def small(model):
    """The default adult's compact table to `TOP_MPS` within `TOLERANCE_DEG` (about ten speed nodes)."""
    with _coarse_error_check():
        return build_compact_table(model, max_speed_mps=TOP_MPS, tolerance_deg=TOLERANCE_DEG)


def _speeds(table) -> list:
    """Speeds inside the standing blend, the walk, on a node, and the top (the last interval's end)."""
    lowest = table.lowest_speed_mps
    return [0.3 * lowest, 0.8 * lowest, lowest, 0.5 * (lowest + TOP_MPS), float(table.speeds_mps[-2]),
            1.37, table.top_speed_mps]


def test_the_reader_equals_the_vectorised_evaluation_and_stands_at_zero(small):
    """Per tick as on the grid, in the standing blend, the walk, on a node and at the top; speed 0 stands."""
    reader = small.reader()
    speeds, phases = _speeds(small), [0.0, 0.13, 0.5, 0.77]
    grid = small.evaluate(speeds, phases)
    for n, v in enumerate(speeds):
        for m, p in enumerate(phases):
            assert reader.angles(v, p) == pytest.approx([grid[f"{j}_deg"][n, m] for j in JOINTS], abs=1e-9)
    assert reader.angles(0.0, 0.3) == [0.0] * 6 and reader.stride_frequency_hz(0.0) == 0.0
    assert reader.top_speed_mps == small.top_speed_mps == pytest.approx(TOP_MPS, rel=1e-6)
    assert small.info["tolerance_deg"] == TOLERANCE_DEG and small.speeds_mps.size < 20


def test_the_readers_motion_is_its_angles_and_their_derivatives(small):
    """`CompactReader.motion`: the angle and its five partial derivatives, below and above ``v_lo`` (by differences)."""
    reader = small.reader()
    lowest = small.lowest_speed_mps
    h_phase, h_speed = 1e-5, 1e-6

    def angles(v, p):
        return np.array(reader.angles(v, p))

    def by_speed(f, v, p):
        return (np.array(f(v + h_speed, p)) - np.array(f(v - h_speed, p))) / (2 * h_speed)

    for v, p in ((0.4 * lowest, 0.21), (0.5 * (lowest + TOP_MPS) + 0.013, 0.64)):
        value, d_phase, d_phase2, d_speed, d_cross, d_speed2 = map(np.array, reader.motion(v, p))
        scale = np.abs(value).max() + 1.0
        assert value == pytest.approx(angles(v, p), abs=1e-9)
        assert d_phase == pytest.approx((angles(v, p + h_phase) - angles(v, p - h_phase)) / (2 * h_phase),
                                        abs=1e-4 * scale)
        step = 1e-4
        assert d_phase2 == pytest.approx((angles(v, p + step) - 2 * angles(v, p) + angles(v, p - step)) / step ** 2,
                                         abs=1e-2 * scale)
        assert d_speed == pytest.approx(by_speed(angles, v, p), abs=1e-4 * scale)
        assert d_cross == pytest.approx(by_speed(lambda s, q: reader.motion(s, q)[1], v, p), abs=1e-3 * scale)
        assert d_speed2 == pytest.approx(by_speed(lambda s, q: reader.motion(s, q)[3], v, p), abs=1e-3 * scale)
        assert np.abs(d_phase).max() > 10.0      # a moving gait, not zeros compared with zeros


def test_stride_frequency_is_linear_below_the_lowest_speed_and_the_length_its_rest_value_there(small):
    """Below ``v_lo``: ``f(v_lo) v / v_lo``, the length ``v_lo / f(v_lo)``; above, ``v / f(v)``, f near the plan's."""
    reader, lowest = small.reader(), small.lowest_speed_mps
    at_lowest = reader.stride_frequency_hz(lowest)
    assert reader.stride_frequency_hz(0.5 * lowest) == pytest.approx(0.5 * at_lowest, rel=1e-12)
    rest = reader.stride_length_m(0.0)
    assert rest == pytest.approx(lowest / at_lowest, rel=1e-12) and reader.stride_length_m(0.7 * lowest) == rest
    for v in (1.0, 1.37, small.top_speed_mps):
        frequency = reader.stride_frequency_hz(v)
        assert reader.stride_length_m(v) == pytest.approx(v / frequency, rel=1e-12)
        assert frequency == pytest.approx(np.interp(v, small.plan.grid_mps, small.plan.stride_frequency_hz), rel=1e-3)


def test_the_envelope_holds_the_curves_and_is_whole_steps(small):
    """At every speed the angles over a cycle lie in the envelope there; it is stored as int16 counts of its step."""
    reader = small.reader()
    speeds = np.linspace(0.0, small.top_speed_mps, 97)
    grid = small.evaluate(speeds, np.arange(256) / 256)
    for n, v in enumerate(speeds.tolist()):
        low, high = reader.envelope_deg(v)
        for k, joint in enumerate(JOINTS):
            assert low[k] <= grid[f"{joint}_deg"][n].min() and grid[f"{joint}_deg"][n].max() <= high[k], (v, joint)
    low_codes, high_codes = small.envelope_codes()
    assert low_codes.dtype == np.int16 and np.array_equal(low_codes * ENVELOPE_STEP_DEG, small.envelope_low_deg)
    assert np.array_equal(high_codes * ENVELOPE_STEP_DEG, small.envelope_high_deg)


def test_gait_controller_reads_the_compact_table_at_its_speed_and_phase(small):
    """GaitController(table=compact): every tick's angles are the reader's at the tick's speed and phase.

    The carrier speeds up at 2 m/s^2 to 1.2 m/s and keeps it (a jump from standing would be a fault).
    """
    controller = GaitController(table=small, speed_filter_hz=None)
    reader = small.reader()
    for n in range(1, 1001):
        tick = controller.update(0.002, speed_mps=min(1.2, 0.004 * n))
        assert list(tick[3:9]) == pytest.approx(reader.angles(tick.speed_mps, tick.phase), abs=1e-9)
    assert tick.speed_mps == pytest.approx(1.2) and tick.phase > 1.0
    assert not (tick.standing or tick.emergency or tick.limited)


def test_gait_controller_on_it_answers_angles_stride_and_distances(small):
    """`angles_at` (one point or arrays, speeds clipped), `stride_frequency_hz`, the legs' and carrier's distances.

    After 3 s at up to 1.2 m/s the legs have walked the carrier's distance (within a millimetre); without a
    speed filter there is no delay, with one its time constant ``1 / (2 pi f)``; without limits no stop delay.
    """
    controller = GaitController(table=small, speed_filter_hz=None)
    reader = small.reader()
    at = controller.angles_at(1.2, 0.3)
    assert [at[f"{j}_deg"] for j in JOINTS] == reader.angles(1.2, 0.3)
    grid = controller.angles_at([1.2, 5.0], [0.3, 0.1])
    assert [grid[f"{j}_deg"][1] for j in JOINTS] == reader.angles(small.top_speed_mps, 0.1)    # 5 m/s: the top
    assert controller.stride_frequency_hz(1.2) == reader.stride_frequency_hz(1.2) > 0.5
    for n in range(1, 1501):
        controller.update(0.002, speed_mps=min(1.2, 0.004 * n))
    assert controller.carrier_distance_m == pytest.approx(0.5 * 1.2 * 0.6 + 1.2 * 2.4, abs=1e-6)
    assert controller.legs_distance_m == pytest.approx(controller.carrier_distance_m, abs=1e-3)
    assert controller.delay_s == 0.0 and controller.limits_delay_s == 0.0
    assert GaitController(table=small, speed_filter_hz=2.0).delay_s == pytest.approx(1.0 / (2.0 * math.pi * 2.0))


def test_its_json_csv_and_c_files_hold_the_stored_numbers(small, tmp_path):
    """JSON codes x scales and the CSV's columns are the coefficients exactly; the C pair is written alike twice."""
    write_table(small, tmp_path / "t.json", "json")
    document = json.loads((tmp_path / "t.json").read_text(encoding="utf-8"))
    assert document["format"] == "gaitdata-compact-table" and document["speed_nodes"] == small.speeds_mps.size
    for joint in ("hip", "knee", "shoulder"):
        block = document["joints"][joint]
        values = np.asarray(block["codes"], dtype=float) * np.asarray(block["scales_deg"])
        np.testing.assert_array_equal(values, small.coefficients(joint))
    write_table(small, tmp_path / "t.csv", "csv")
    lines = [line for line in (tmp_path / "t.csv").read_text(encoding="utf-8").splitlines() if not line.startswith("#")]
    names, rows = lines[0].split(","), np.loadtxt(lines[1:], delimiter=",", ndmin=2)
    assert names[:3] == ["speed_mps", "stride_frequency_hz", "hip_a0_deg"] and "knee_b16_deg" in names
    np.testing.assert_array_equal(rows[:, names.index("knee_a3_deg")], small.coefficients("knee")[:, 5])
    np.testing.assert_array_equal(rows[:, 0], small.speeds_mps)
    first = [p.read_bytes() for p in write_table(small, tmp_path / "gait.c", "c")]
    second = [p.read_bytes() for p in write_table(small, tmp_path / "gait", "c")]
    assert first == second and len(first) == 2 and b'#include "gait.h"' in first[0]


def test_the_table_command_writes_the_compact_c_pair_for_a_c_name(tmp_path, capsys):
    """``table --out NAME.c`` builds the compact table and says its shape; ``--phase-points`` with it is refused.

    For the default child, whose lowest walking speed lies just below a float32 (the table's nodes are
    float32 values: its ``v_lo`` is the next float32 down).
    """
    with _coarse_error_check():
        status = main(["table", "--out", str(tmp_path / "gait.c"), "--population", "child", "--max-speed",
                       str(TOP_MPS), "--tolerance-deg", str(TOLERANCE_DEG)])
    out = capsys.readouterr().out
    assert status == 0
    assert f"wrote {tmp_path / 'gait.c'}, {tmp_path / 'gait.h'}: compact table" in out
    assert "harmonics hip 12, knee 16, shoulder 12, within " in out and "bytes of data" in out
    assert "refit child" in out
    status = main(["table", "--out", str(tmp_path / "x.c"), "--table", "compact", "--phase-points", "32"])
    err = capsys.readouterr().err
    assert status == 2 and err.startswith("gaitdata: error: --phase-points shapes the accurate table"), err
    assert not (tmp_path / "x.c").exists()


def test_the_builds_sampler_gives_plan_angles_to_the_bit(model):
    """`_PlanSampler.angles` is `plan_angles` bit for bit over three chunks: standing to running, a lone last speed.

    The default adult's plan to 4.9 m/s: 129 speeds x 1024 phases are two chunks of 64 speeds and one of a
    single speed (`plan_angles`'s constant-speed path), evaluated by one evaluator after another grid (its
    work arrays reused).
    """
    plan = plan_speed_grid(model, [0.0, 4.9], intervals=[(0.0, 4.9)])
    sampling = {"shoulder_factor": 1.0, "shoulder": "data"}
    sampler = compact_build._PlanSampler(plan, sampling)
    sampler.angles(np.array([0.0, 1.0, 3.0]), np.arange(256) / 256)
    speeds, phases = np.linspace(0.0, 4.9, 129), np.arange(1024) / 1024
    assert speeds[1] < plan.lowest_speed_mps and plan.transition_mps[0] < speeds[55] < plan.transition_mps[1] < 4.9
    mine = sampler.angles(speeds, phases)
    grid = np.broadcast_to(phases, (speeds.size, phases.size))
    exact = plan_angles(plan, grid, np.broadcast_to(speeds[:, None], grid.shape), **sampling)
    for joint in JOINTS:
        assert np.array_equal(mine[f"{joint}_deg"], exact[f"{joint}_deg"]), joint


@pytest.mark.parametrize("rows, phases", [(256, np.arange(1024) / 1024), (256, np.arange(96) / 96 + 0.01),
                                          (256, np.arange(100) / 100), (1000, np.arange(512) / 512)],
                         ids=["256x1024", "256x96-shifted", "256x100", "1000x512"])
def test_the_fourier_sums_are_one_products_to_the_bit(small, rows, phases):
    """`_fourier_sums` equals ``values @ _basis(phases + shift)`` in one product, for each joint and side.

    The grids: half a cycle onto itself (the left side rolled, 16 or 32 phases a product), one that is not (two
    products of pieces), one that no width divides and, at 1000 speeds, the hip's 8 phases a product and the
    knee's products too large for one thread (one product each).
    """
    speeds = np.linspace(0.0, small.top_speed_mps, rows)
    index, s = compact._locate(small.speeds_mps, speeds)
    for joint in ("hip", "knee", "shoulder"):
        values = compact._interpolate(small.speeds_mps, small.coefficients(joint), small.break_nodes, index, s)
        order = small.harmonics[joint]
        right, left = compact._fourier_sums(values, phases, order)
        assert np.array_equal(right, values @ compact._basis(phases, order)), joint
        assert np.array_equal(left, values @ compact._basis(phases + 0.5, order)), joint


def test_the_error_figure_is_the_one_of_plan_angles_and_one_products(small):
    """`compact_error_deg` (coarse: 64 phases, the mid-points, 50 even speeds) equals that figure taken as before.

    Before: `plan_angles` and each side's series in one product, on blocks of 256 speeds.
    """
    nodes = small.speeds_mps
    speeds = np.unique(np.concatenate([nodes, 0.5 * (nodes[:-1] + nodes[1:]), np.linspace(0.0, small.top_speed_mps,
                                                                                            50)]))
    phases = np.arange(64) / 64
    grid = np.broadcast_to(phases, (speeds.size, phases.size))
    exact = plan_angles(small.plan, grid, np.broadcast_to(speeds[:, None], grid.shape),
                        shoulder_factor=small.shoulder_factor, shoulder=small.shoulder)
    index, s = compact._locate(nodes, speeds)
    gain = compact.amplitude(speeds, small.lowest_speed_mps)[:, None]
    worst = 0.0
    for joint in ("hip", "knee", "shoulder"):
        values = compact._interpolate(nodes, small.coefficients(joint), small.break_nodes, index, s)
        stand = STANDING_POSE_DEG.get(joint, 0.0)
        for side, shift in (("right", 0.0), ("left", 0.5)):
            mine = stand + gain * (values @ compact._basis(phases + shift, small.harmonics[joint]) - stand)
            worst = max(worst, float(np.abs(mine - exact[f"{joint}_{side}_deg"]).max()))
    assert speeds.size < 256 and worst > 0.0
    assert compact_build.compact_error_deg(small, phase_points=64, inside=1, even_speeds=50) == worst


def test_the_error_figure_needs_the_tables_plan(small):
    """A compact table without its plan (as read back from a file) has no error figure: one error saying so."""
    with pytest.raises(InputValueError, match="carries no plan to check it against"):
        compact_build.compact_error_deg(dataclasses.replace(small, plan=None))


def test_an_envelope_beyond_256_deg_is_refused(small):
    """Coefficients 10,000 times too large would reach beyond what 16 bits of 1/128 deg hold: an error, not a wrap."""
    huge = dataclasses.replace(small, scales={joint: scale * 1e4 for joint, scale in small.scales.items()})
    with pytest.raises(InputValueError, match="beyond \\+-256 deg"):
        compact_build._envelope(huge)
    low, high = compact_build._envelope(small)
    assert np.array_equal(low, small.envelope_low_deg) and np.array_equal(high, small.envelope_high_deg)


def test_the_builders_names_are_still_importable_from_compact():
    """``from gaitdata.controller.compact import build_compact_table, compact_error_deg`` works as before the move."""
    from gaitdata.controller.compact import build_compact_table, compact_error_deg

    assert build_compact_table is compact_build.build_compact_table
    assert compact_error_deg is compact_build.compact_error_deg
    with pytest.raises(AttributeError, match="no attribute 'no_such_name'"):
        compact.no_such_name  # noqa: B018
