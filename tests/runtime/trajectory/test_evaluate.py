"""`plan_trajectory`, `plan_angles`, `plan_cycle`, `stride_frequency_hz`: the curve's properties over
speed and body size, speed profiles, errors, notes, and the stride frequency against `params`.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError, SpeedDomainError

FINE = np.linspace(0.0, 1.0, 20001)
PROPERTY = settings(max_examples=20, deadline=None, suppress_health_check=[HealthCheck.function_scoped_fixture])


def _domain(model, population, gait, height_cm):
    leg = model.leg_length_m(population=population, gait=gait, height_cm=height_cm)
    return model.speed_domain_mps(population=population, gait=gait, leg_length_m=leg)


cases = st.tuples(
    st.sampled_from(["adult", "child"]),
    st.sampled_from(["walk", "run"]),
    st.floats(0.0, 1.0),
    st.one_of(st.none(), st.floats(100.0, 200.0)),
    st.floats(0.5, 1.5),
)


@PROPERTY
@given(case=cases)
def test_one_cycle_properties(model, case):
    """At any speed and height in range: exact extrema, periodic, C1, no overshoot, left/right half
    a cycle apart, shoulders = the measured arm (offset + gain x opposite hip at t - lag; the
    factor about its cycle mean) or, as the paper proposes, factor x opposite hip; no NaN, human ranges.
    """
    population, gait, fraction, height, factor = case
    if gait not in model.gaits(population=population):
        return
    lo, hi = _domain(model, population, gait, height)
    speed = lo + fraction * (hi - lo)
    options = dict(population=population, gait=gait, height_cm=height)
    plan = tr.plan_speed_grid(model, [speed], **options)
    params = model.params(speed, **options)
    angles = tr.plan_angles(plan, FINE, speed, shoulder_factor=factor)
    for name, values in angles.items():
        assert np.isfinite(values).all(), name
    for joint in ("hip", "knee"):
        pct, deg = tr.control_points(params, joint)
        # Extrema hit exactly, right leg at phase pct, left leg half a cycle later.
        at = tr.plan_angles(plan, pct / 100.0, speed)
        np.testing.assert_allclose(at[f"{joint}_right_deg"], deg, atol=1e-9)
        at_left = tr.plan_angles(plan, pct / 100.0 - 0.5, speed)
        np.testing.assert_allclose(at_left[f"{joint}_left_deg"], deg, atol=1e-9)
        right = angles[f"{joint}_right_deg"]
        # Periodic, and continuous with continuous slope (C1): small first and second differences.
        assert right[0] == pytest.approx(right[-1], abs=1e-9)
        step = np.abs(np.diff(np.concatenate([right, right[1:2]])))
        assert step.max() < 0.06
        second = np.abs(np.diff(np.concatenate([right[-2:-1], right, right[1:2]]), 2))
        assert second.max() < 2e-4
        # No overshoot: between consecutive control points within their range.
        order = tr.cyclic_order(pct)
        t_sorted, y_sorted = pct[order] % 100.0, deg[order]
        phase_pct = FINE * 100.0
        for i in range(len(order)):
            a, b = t_sorted[i], t_sorted[(i + 1) % len(order)]
            inside = ((phase_pct - a) % 100.0) <= ((b - a) % 100.0)
            low, high = sorted((y_sorted[i], y_sorted[(i + 1) % len(order)]))
            assert right[inside].min() >= low - 1e-9
            assert right[inside].max() <= high + 1e-9
        lo_h, hi_h = tr.HUMAN_RANGE_DEG[joint]
        assert lo_h <= right.min() and right.max() <= hi_h
    # Left = right half a cycle later; shoulders follow the opposite hip.
    shifted = tr.plan_angles(plan, FINE + 0.5, speed)
    np.testing.assert_allclose(angles["hip_left_deg"], shifted["hip_right_deg"], atol=1e-9)
    np.testing.assert_allclose(angles["knee_left_deg"], shifted["knee_right_deg"], atol=1e-9)
    paper = tr.plan_angles(plan, FINE, speed, shoulder_factor=factor, shoulder="paper")
    np.testing.assert_allclose(paper["shoulder_left_deg"], factor * angles["hip_right_deg"], atol=1e-12)
    np.testing.assert_allclose(paper["shoulder_right_deg"], factor * angles["hip_left_deg"], atol=1e-12)
    # The measured arm: params' offset and gain on the opposite hip evaluated at phase - lag.
    lag = float(params["shoulder_lag_pct"]) / 100.0
    lagged = tr.plan_angles(plan, FINE - lag, speed)
    arm = {side: float(params["shoulder_offset_deg"]) + float(params["shoulder_gain_ratio"]) * lagged[f"hip_{hip}_deg"]
           for side, hip in (("left", "right"), ("right", "left"))}
    for side, values in arm.items():
        mean = values[:-1].mean()   # FINE covers one cycle, its last sample the first's
        np.testing.assert_allclose(angles[f"shoulder_{side}_deg"], mean + factor * (values - mean), atol=1e-6)


profiles = st.tuples(
    st.sampled_from(["adult", "child"]),
    st.lists(st.floats(0.0, 1.0), min_size=2, max_size=5),
    st.floats(0.1, 1.0),
)
#: Largest speed change in the generated profiles, m/s^2 (a sprint start is about 3-5 m/s^2).
MAX_ACCEL_MPS2 = 4.0


@PROPERTY
@given(case=profiles)
def test_speed_profile_never_makes_an_angle_jump(model, case):
    """Any piecewise-linear profile from standing up to the top of running, with accelerations up
    to 4 m/s^2: sampling 4x faster makes the largest per-sample step about 4x smaller (at most
    half), which a jump (larger than two fine steps) would not; no NaN, phase never decreases,
    angles in the stated joint ranges.
    """
    population, fractions, pause = case
    top = max(_domain(model, population, g, None)[1] for g in model.gaits(population=population))
    speeds = np.asarray(fractions) * top
    steps = np.maximum(np.abs(np.diff(speeds)) / MAX_ACCEL_MPS2, pause)
    times = np.concatenate([[0.0], np.cumsum(steps)])
    profile = (times, speeds)
    slow = tr.plan_trajectory(model, profile, 500, population=population)
    fast = tr.plan_trajectory(model, profile, 2000, population=population)
    assert list(fast.columns) == list(tr.COLUMNS)
    assert np.isfinite(fast.to_numpy()).all()
    assert (np.diff(fast["phase"]) >= 0).all()
    for column in tr.COLUMNS[3:]:
        coarse = np.abs(np.diff(slow[column])).max()
        fine = np.abs(np.diff(fast[column])).max()
        assert fine <= 0.5 * coarse + 1e-3, column
        lo_h, hi_h = tr.JOINT_RANGE_DEG[column.split("_")[0]]   # the shoulder's own (the arm is no hip)
        assert lo_h <= fast[column].min() and fast[column].max() <= hi_h


def test_varying_and_constant_kernels_agree(model):
    """The two evaluations (one periodic piecewise cubic at a constant speed; per-sample
    interpolation in speed otherwise) give the same angles where both apply: a profile that holds
    a speed, then changes it, against constant-speed plans at the held speeds. (A profile through
    the walk -> run band blends over time instead: `test_transition.py`.)
    """
    profile = (np.array([0.0, 3.0, 3.5, 7.0]), np.array([1.2, 1.2, 1.8, 1.8]))
    held = tr.plan_trajectory(model, profile, 200)
    plan = tr.plan_speed_grid(model, [1.2, 1.8], intervals=[(1.2, 1.8)])
    varying = tr.plan_angles(plan, held.phase, held.speed_mps)
    for column in tr.COLUMNS[3:]:
        np.testing.assert_allclose(held[column], varying[column], atol=1e-9)


def test_out_of_range_inputs_give_the_same_errors_as_params(model):
    for options, speed in ((dict(gait="walk"), 3.0), ({}, 30.0), (dict(population="child"), 9.0)):
        with pytest.raises(SpeedDomainError) as from_params:
            model.params(speed, **options)
        with pytest.raises(SpeedDomainError) as from_plan:
            tr.plan_trajectory(model, speed, 100, duration_s=1.0, **options)
        assert str(from_plan.value) == str(from_params.value)
    for options in (dict(population="elder"), dict(gait="hop"), dict(height_cm=-5.0),
                    dict(height_cm=170.0, leg_length_m=0.9)):
        with pytest.raises(InputValueError) as from_params:
            model.params(1.2, **options)
        with pytest.raises(InputValueError) as from_plan:
            tr.plan_trajectory(model, 1.2, 100, duration_s=1.0, **options)
        assert str(from_plan.value) == str(from_params.value)
    with pytest.raises(InputValueError) as caught:
        tr.plan_trajectory(model, 1.2, 100, duration_s=1.0, model_set="nope")
    assert "nope" in str(caught.value)
    for bad, fragment in ((-1.0, "-1 m/s is negative"), (float("nan"), "nan is not a finite"),
                          (None, "None is not a speed"), ("fast", "speed profile fast not found")):
        with pytest.raises(InputValueError, match=fragment):
            tr.plan_trajectory(model, bad, 100, duration_s=1.0)
    for rate, duration, fragment in ((0, 1.0, "rate 0"), (100, -1.0, "duration -1"), (100, None, "give a duration")):
        with pytest.raises(InputValueError, match=fragment):
            tr.plan_trajectory(model, 1.2, rate, duration_s=duration)


@pytest.mark.parametrize("population, model_set, speed, used, fragment", [
    ("child", "refit", 1.0, ["walk"], None),                       # walks only: no running note
    ("child", "refit", 2.5, ["run"], "child run: adult running scaled to the child"),
    ("child", "refit", ((0.0, 2.0), (1.0, 2.5)), ["walk", "run"], "no child running data"),
    ("adult", "yi2013", 1.3, ["walk"], "yi2013 adult walk: published equations with errata ("),
    ("adult", "refit", 0.0, [], None),                             # standing: no gait model reached
])
def test_plan_notes_are_those_of_the_gaits_reached(model, population, model_set, speed, used, fragment):
    trajectory = tr.plan_trajectory(model, speed, 50, duration_s=2.0, population=population, model_set=model_set)
    info = trajectory.plan
    assert info["gaits_used"] == used
    expected = [n for g in used for n in model.gait_notes(population=population, gait=g, model=model_set)]
    if model_set == "yi2013":   # no measured arm swing in the published set: the paper's rule, said
        expected.append(next(n for n in info["notes"] if n.startswith("shoulder: the yi2013 adult model has no")))
    assert info["notes"] == expected
    assert trajectory.notes == expected
    assert (fragment is None) == (not expected)
    if fragment:
        assert any(fragment in note for note in info["notes"])
    assert "derived_gaits" not in info


def test_shoulder_factor_must_not_be_negative(model):
    with pytest.raises(InputValueError, match=r"shoulder factor -0\.5 is negative.*opposite hip"):
        tr.plan_trajectory(model, 1.2, 50, duration_s=1.0, shoulder_factor=-0.5)
    still = tr.plan_trajectory(model, 1.2, 50, duration_s=1.0, shoulder_factor=0.0, shoulder="paper")
    assert (still["shoulder_left_deg"] == 0.0).all() and (still["shoulder_right_deg"] == 0.0).all()
    assert np.abs(still["hip_right_deg"]).max() > 5.0
    # the measured arm at factor 0: held at its cycle mean (behind the vertical when walking)
    held = tr.plan_trajectory(model, 1.2, 50, duration_s=1.0, shoulder_factor=0.0)
    assert np.ptp(held["shoulder_left_deg"]) < 1e-9 and -15.0 < held["shoulder_left_deg"][0] < -2.0
    with pytest.raises(InputValueError) as caught:
        tr.plan_trajectory(model, 1.2, 50, duration_s=1.0, shoulder_factor=np.float64("nan"))
    assert str(caught.value).startswith("shoulder factor nan is not finite")


# -- the stride frequency, against numbers computed by hand from params ---------------------------
@pytest.mark.parametrize("population, speed", [
    ("adult", 0.8), ("adult", 1.4), ("adult", 1.85), ("adult", 3.0), ("adult", 4.6),
    ("child", 1.0), ("child", 3.0),
])
def test_stride_frequency_is_half_the_step_frequency(model, population, speed):
    """Outside the walk -> run band a stride is two steps: half params' step frequency (Hz), and a
    trajectory's phase advances by exactly that many cycles per second.
    """
    params = model.params(speed, population=population)
    expected = params["step_frequency_steps_per_s"] / 2.0
    assert tr.stride_frequency_hz(model, speed, population=population) == pytest.approx(expected, rel=1e-12)
    assert params["stride_frequency_hz"] == pytest.approx(expected, rel=1e-12)
    trajectory = tr.plan_trajectory(model, speed, 250, duration_s=8.0, population=population)
    assert trajectory.phase[-1] == pytest.approx(expected * trajectory.time_s[-1], rel=1e-12)


def test_stride_frequency_below_the_lowest_speed_scales_with_speed(model):
    """Below v_lo the stride length is held: f(v) = f(v_lo) v / v_lo."""
    lo, _ = model.speed_domain_mps(population="adult", gait="walk")
    at_lo = model.params(lo)["step_frequency_steps_per_s"] / 2.0
    for fraction in (0.25, 0.5, 0.9):
        assert tr.stride_frequency_hz(model, fraction * lo) == pytest.approx(at_lo * fraction, rel=1e-12)
    assert tr.stride_frequency_hz(model, 0.0) == 0.0


def test_plan_cycle_is_one_stride_of_the_right_leg(model):
    cycle = tr.plan_cycle(model, 1.3, points=201)
    assert list(cycle.columns) == ["cycle_pct", "hip_deg", "knee_deg", "shoulder_deg"]
    assert len(cycle) == 201
    assert cycle["cycle_pct"][0] == 0.0 and cycle["cycle_pct"][-1] == 100.0
    np.testing.assert_allclose(np.diff(cycle["cycle_pct"]), 0.5, atol=1e-9)
    params = model.params(1.3)
    pct, deg = tr.control_points(params, "knee")
    plan = tr.plan_speed_grid(model, [1.3])
    on_cycle = tr.plan_angles(plan, cycle["cycle_pct"] / 100.0, 1.3)
    np.testing.assert_allclose(cycle["knee_deg"], on_cycle["knee_right_deg"], atol=1e-9)
    # the left shoulder: the measured arm on the right hip (phase - lag)
    lag = float(params["shoulder_lag_pct"])
    lagged = np.interp((cycle["cycle_pct"] - lag) % 100.0, cycle["cycle_pct"], cycle["hip_deg"], period=100.0)
    expected = float(params["shoulder_offset_deg"]) + float(params["shoulder_gain_ratio"]) * lagged
    np.testing.assert_allclose(cycle["shoulder_deg"], expected, atol=0.01)
    paper = tr.plan_cycle(model, 1.3, points=201, shoulder="paper")
    np.testing.assert_allclose(paper["shoulder_deg"], paper["hip_deg"], atol=1e-12)  # left shoulder = right hip
    assert cycle.plan["gaits_used"] == ["walk"] and cycle.notes == []
    assert max(cycle["knee_deg"]) == pytest.approx(max(deg), abs=0.05)


def test_gait_model_trajectory_is_plan_trajectory(model):
    trajectory = model.trajectory(1.2, 100, duration_s=1.0, population="child", model="refit")
    assert isinstance(trajectory, tr.Trajectory)
    again = tr.plan_trajectory(model, 1.2, 100, duration_s=1.0, population="child")
    np.testing.assert_array_equal(trajectory.to_numpy(), again.to_numpy())
    assert trajectory.plan == again.plan


def test_a_hand_accelerated_piece_reached_in_part_counts_whole():
    """Rows 0 and 1 m/s with accelerations 0 given, cut at 1 s: the samples reach 0-0.5 m/s, the piece's 0-1 counts."""
    from gaitdata.trajectory.evaluate import _speeds_reached

    profile = tr.SpeedProfile([0.0, 2.0], [0.0, 1.0], [0.0, 0.0])
    path_v, intervals = _speeds_reached(profile, 1.0)
    np.testing.assert_allclose(path_v, [0.0, 0.5])
    np.testing.assert_array_equal(intervals, [[0.0, 1.0]])
    monotone = tr.SpeedProfile([0.0, 2.0], [0.0, 1.0])     # the monotone rule: the samples' own range
    np.testing.assert_allclose(_speeds_reached(monotone, 1.0)[1], [[0.0, 0.5]])


def test_plan_angles_allow_the_plan_range_1e_12_of_rounding_and_no_more(model):
    """Speeds within 1e-12 m/s beyond the plan's grid are evaluated (rounding), 1.25e-12 beyond are refused."""
    plan = tr.plan_speed_grid(model, [1.0, 1.4])
    lo, hi = plan.grid_mps[0], plan.grid_mps[-1]
    for speed in (lo - 0.75e-12, hi + 0.75e-12):
        assert np.isfinite(tr.plan_angles(plan, [0.25], speed)["knee_right_deg"]).all()
    for speed in (lo - 1.25e-12, hi + 1.25e-12):
        with pytest.raises(InputValueError, match="outside the plan's"):
            tr.plan_angles(plan, [0.25], speed)


def test_a_run_longer_than_one_chunk_keeps_its_phase_and_says_every_gait_it_reaches(model):
    """70 s at 1 kHz (two chunks of 65,536): walking to 66 s, then running; the phase steps evenly across chunks."""
    from gaitdata.trajectory.evaluate import CHUNK_SAMPLES

    run = tr.plan_trajectory(model, ((0.0, 66.0, 69.0, 70.0), (1.2, 1.2, 3.5, 3.5)), 1000)
    assert run.phase.size > CHUNK_SAMPLES and run.speed_mps[CHUNK_SAMPLES] == 1.2
    assert run.plan["gaits_used"] == ["walk", "run"]            # the run is reached in the second chunk only
    steps = np.diff(run.phase[CHUNK_SAMPLES - 3:CHUNK_SAMPLES + 3])   # walking at 1.2 m/s: one stride rate
    np.testing.assert_allclose(steps, steps[0], rtol=1e-9)
    constant = tr.plan_trajectory(model, 1.2, 1000, duration_s=1.0)
    assert steps[0] == pytest.approx(np.diff(constant.phase)[0], rel=1e-9)


def test_a_ramp_of_exactly_one_metre_per_second_moves(model):
    """Standing to 1 m/s over 2 s: the samples follow the ramp and the legs move (a range of 1 m/s is no constant)."""
    run = tr.plan_trajectory(model, ((0.0, 2.0), (0.0, 1.0)), 100, duration_s=3.0)
    assert run.speed_mps[0] == 0.0 and run.speed_mps[-1] == 1.0
    assert np.ptp(run["knee_right_deg"][-100:]) > 10.0


def test_constant_chunks_reuse_their_speeds_cycle_bit_for_bit(model):
    """Constant-speed chunks at speeds met before, in the same grid interval and in others, give exactly the
    angles of an evaluator that builds each cycle afresh (the cycle kept per joint, grid interval and weight).
    """
    from gaitdata.trajectory.kernels import PlanEvaluator

    plan = tr.plan_speed_grid(model, [0.0, 4.5], intervals=[(0.0, 4.5)])
    grid = plan.grid_mps
    low, high = grid.size // 5, grid.size // 3                 # both walking (run weight 0)
    phase = np.linspace(-0.3, 2.7, 997)
    reused = PlanEvaluator(plan, 0.8)
    near = reused.locate(np.full(phase.size, 0.5 * (grid[low] + grid[low + 1])))
    other = reused.locate(np.full(phase.size, grid[low] + 0.75 * (grid[low + 1] - grid[low])))
    # a speed in another interval with the very same weight and run weight, the first again, one in the walk -> run band
    cases = [near, other, dataclasses.replace(near, index=high), near, reused.locate(np.full(phase.size, 2.1))]
    # then more speeds than the evaluator keeps cycles for (two joints each): the store starts over, bounded
    cases += [reused.locate(np.full(phase.size, speed)) for speed in np.linspace(0.3, 4.2, 9)] + [near]
    assert near.run_weight == 0.0 and plan.run_weight[high] == plan.run_weight[high + 1] == 0.0
    for located in cases:
        assert located.constant
        block, fresh_block = np.zeros((9, phase.size)), np.zeros((9, phase.size))
        reused.fill(located, phase, block)
        fresh = PlanEvaluator(plan, 0.8)
        fresh._cycles = _KeepsNothing()
        fresh.fill(located, phase, fresh_block)
        assert np.array_equal(block[3:], fresh_block[3:]) and np.ptp(block[5]) > 10.0
        assert 2 <= len(reused._cycles) <= 16


class _KeepsNothing(dict):
    """A dict that stores nothing: an evaluator with it builds every constant-speed cycle afresh."""

    def __setitem__(self, key, value):
        pass


def test_a_sample_at_the_end_of_the_constant_cycle_has_the_last_pieces_end_value(model):
    """Samples whose place in the cycle rounds to exactly 1 (a hair before the first control point) get the
    last cubic piece at its end, bit for bit, as from the piece clipped to the last one.
    """
    from gaitdata.trajectory.kernels import PlanEvaluator
    from gaitdata.trajectory.shapes import cubic_in_place

    plan = tr.plan_speed_grid(model, [0.0, 4.5], intervals=[(0.0, 4.5)])
    evaluator = PlanEvaluator(plan, 1.0)
    for speed, joint in itertools.product((0.4, 1.3, 2.1, 3.7), ("hip", "knee")):
        located = evaluator.locate(np.full(6, speed))
        breaks, coefficients, first = evaluator._cycle_pieces(joint, located)
        # shifted by the first control point: the place in the cycle is the phase's fraction, -1e-17 -> 1.0
        phase = np.array([-1e-17, -5e-17, 1.0, 0.5, 1.0 - 2.0 ** -52, 0.0])
        rel = phase - np.floor(phase)
        assert (rel == 1.0).sum() == 2
        position = np.interp(rel, breaks, np.arange(breaks.size, dtype=float))
        piece = np.minimum(position.astype(np.int64), breaks.size - 2)   # clipped to the last piece
        a, b, c, d = (row[piece] for row in coefficients)
        expected = cubic_in_place(a, b, c.copy(), d.copy(), position - piece)
        got = np.empty(phase.size)
        evaluator._fill_constant(joint, located, phase, [(got, first)])
        assert np.array_equal(got, expected)


@pytest.mark.parametrize("stride_hz, rate_hz, start, before", [
    (0.9, 1000.0, 0.0, None), (1.37, 333.0, 0.0, 1.2), (3e-300, 7.0, 0.0, 0.5), (0.1 + 0.2, 1e4, 0.25, 0.3)])
def test_a_constant_stride_frequency_integrates_as_the_array_of_it(stride_hz, rate_hz, start, before):
    """The phase of one stride frequency (a float: constant chunks) has the bits of the same frequency given per
    sample (at 0.9 Hz and 1 kHz, 0.9 / 1000 and 0.9 x (1 / 1000) differ in their last bit).
    """
    from gaitdata.trajectory.evaluate import _integrate_phase

    n = 4097
    scalar, array = np.empty(n), np.empty(n)
    ends_scalar = _integrate_phase(stride_hz, rate_hz, start, before, scalar)
    ends_array = _integrate_phase(np.full(n, stride_hz), rate_hz, start, before, array)
    assert np.array_equal(scalar, array) and ends_scalar == ends_array and scalar[-1] > start
