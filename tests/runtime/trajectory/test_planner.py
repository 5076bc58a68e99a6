"""`plan_speed_grid`: standing blend, the slope bridge, the walk -> run band, explicit gaits below their domain."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.errors import SpeedDomainError


def test_standing_and_blend_below_the_domain(model):
    """Speed 0 stands (every joint 0 deg); below the lowest speed the control points of that speed,
    continued by the slope bridge, are scaled toward standing by 3x^2 - 2x^3, and the stride
    frequency by v / v_lo.
    """
    still = tr.plan_trajectory(model, 0.0, 100, duration_s=2.0)
    assert all((still[c] == 0.0).all() for c in tr.COLUMNS[3:])
    assert (still["phase"] == 0.0).all()
    lo, _ = model.speed_domain_mps(population="adult", gait="walk")
    plan = tr.plan_speed_grid(model, [0.5 * lo, lo])
    h = 1e-4 * lo
    at_lo, above = (tr.control_points(model.params(v, gait="walk"), "knee") for v in (lo, lo + h))
    # P(v) = P(lo) + P'(lo) (v - lo) v / lo; at v = lo / 2 the factor is -lo / 4.
    pct, deg = (a + (b - a) / h * (-lo / 4) for a, b in zip(at_lo, above))
    half = tr.plan_angles(plan, pct / 100.0, 0.5 * lo)["knee_right_deg"]
    np.testing.assert_allclose(half, 0.5 * deg, atol=1e-6)  # a(1/2) = 1/2
    stride = np.interp([0.5 * lo, lo], plan.grid_mps, plan.stride_frequency_hz)
    assert stride[0] == pytest.approx(0.5 * stride[1])


def test_bridge_joins_the_model_with_its_slope(model):
    """`Bridge.apply` replaces the held nodes by P(f) + P'(f) (v - f) v / f (by hand: a line)."""
    grid = np.array([0.0, 0.25, 0.5, 1.0, 1.5])
    held = grid < 1.0
    factor = (grid[held] - 1.0) * grid[held] / 1.0
    bridge = tr.Bridge(held, factor, edge=None, edge_share=None, step_mps=0.01)
    values = np.array([9.0, 9.0, 9.0, 3.0, 4.0])
    edge = np.array([3.0, 3.02])        # P(f) = 3, P'(f) = 2 per m/s
    out = bridge.apply(values, edge)
    np.testing.assert_allclose(out, [3.0, 3.0 + 2 * (-0.75) * 0.25, 3.0 + 2 * (-0.5) * 0.5, 3.0, 4.0])
    assert values[0] == 9.0  # the input is not modified


def test_walk_run_blend_band(model):
    """gait='auto' blends walking into running over the documented band and runs above it."""
    plan = tr.plan_speed_grid(model, [1.0], intervals=[(0.0, 3.0)])
    band = plan.transition_mps
    _, walk_hi = model.speed_domain_mps(population="adult", gait="walk")
    assert band[1] == pytest.approx(walk_hi)
    leg = plan.info["leg_length_m"]["walk"]
    assert band[1] - band[0] == pytest.approx(tr.TRANSITION_BAND_HAT * np.sqrt(9.80665 * leg))
    weight = np.interp([band[0] - 0.01, 0.5 * sum(band), band[1] + 0.01], plan.grid_mps, plan.run_weight)
    assert weight[0] == 0.0 and weight[1] == pytest.approx(0.5, abs=0.01) and weight[2] == 1.0
    above = band[1] + 0.2
    run_plan = tr.plan_speed_grid(model, [above])
    params = model.params(above)
    assert params.gait == "run"
    pct, deg = tr.control_points(params, "hip")
    np.testing.assert_allclose(tr.plan_angles(run_plan, pct / 100, above)["hip_right_deg"], deg, atol=1e-9)


def test_explicit_gait_below_its_own_domain_raises_params_error(model):
    """Standing blend only below the bottom of the walking domain; with gait='run', a profile that never
    reaches running's own domain raises params' very SpeedDomainError (issue 16 item 4: also below the
    bottom of walking; extrapolation reaches down to the domain's bottom / 1.5 only); one that does (a
    start from standing) walks below it and blends into running just below its lowest speed, with or
    without extrapolation (issue 17 item 1).
    """
    walk_lo, _ = model.speed_domain_mps(population="adult", gait="walk")
    run_lo, _ = model.speed_domain_mps(population="adult", gait="run")
    for options, speed in ((dict(gait="run"), 1.39), (dict(gait="run"), walk_lo), (dict(gait="run"), 0.5),
                           (dict(gait="run"), 0.5 * walk_lo), (dict(gait="run", population="child"), 1.0),
                           (dict(gait="run", extrapolate=True), 0.3)):
        with pytest.raises(SpeedDomainError) as from_params:
            model.params(speed, **options)
        with pytest.raises(SpeedDomainError) as from_plan:
            tr.plan_trajectory(model, speed, 50, duration_s=1.0, **options)
        assert str(from_plan.value) == str(from_params.value)
    ramp = ((0.0, 2.0), (0.0, 3.0))  # a start from standing passes through the gap
    started = tr.plan_trajectory(model, ramp, 50, gait="run")
    assert started.plan["gaits_used"] == ["walk", "run"] and started.plan["transition_band_mps"][1] == run_lo
    assert any("gait run: below the running model's lowest speed" in note for note in started.notes)
    # at and above the bottom of the running domain the legs run: the angles are running's own
    above = started.speed_mps >= run_lo
    alone = tr.plan_trajectory(model, 2.5, 50, duration_s=2.0, gait="run")
    assert above.any() and not np.allclose(started["knee_right_deg"][~above], alone["knee_right_deg"][~above])
    # extrapolation cannot run from standing (bottom / 1.5): the start walks as without it
    extrapolated = tr.plan_trajectory(model, ramp, 50, gait="run", extrapolate=True)
    np.testing.assert_array_equal(extrapolated.to_numpy(), started.to_numpy())
    standing = tr.plan_trajectory(model, 0.0, 50, duration_s=1.0, gait="run")   # standing is no motion
    assert (standing.to_numpy()[:, 3:] == 0).all()
    tr.plan_trajectory(model, run_lo, 50, duration_s=1.0, gait="run")
    # extrapolate=True: running extrapolated below its domain where params extrapolates it, with its warning.
    with pytest.warns(Warning, match="outside the refit adult run model's domain"):
        trajectory = tr.plan_trajectory(model, ((0.0, 2.0), (1.8, 3.0)), 50, gait="run", extrapolate=True)
    assert np.isfinite(trajectory.to_numpy()).all() and trajectory.plan["gaits_used"] == ["run"]


def test_unknown_method_is_refused(model):
    with pytest.raises(Exception, match="method 'cubic' is not known; choose one of template, smootherstep, linear"):
        tr.plan_speed_grid(model, [1.2], method="cubic")


def test_extrapolate_does_not_break_what_needs_no_extrapolation(model):
    """Issue 16 item 10: with --extrapolate, running at 3.4-4.98 m/s and a 0 -> 3.5 m/s profile plan exactly as without.

    Walking (of a walk -> run plan) is not extrapolated above its domain: running takes over there.
    """
    import warnings

    with warnings.catch_warnings():
        warnings.simplefilter("ignore")
        for profile in (3.4, 4.0, 4.98, ((0.0, 1.0, 3.0), (0.0, 3.5, 3.5))):
            duration = None if isinstance(profile, tuple) else 1.0
            plain = tr.plan_trajectory(model, profile, 50, duration_s=duration)
            extrapolating = tr.plan_trajectory(model, profile, 50, duration_s=duration, extrapolate=True)
            np.testing.assert_array_equal(extrapolating.to_numpy(), plain.to_numpy())
        above = tr.plan_trajectory(model, 5.3, 50, duration_s=1.0, extrapolate=True)   # running extrapolated
    assert above.plan["gaits_used"] == ["run"] and np.isfinite(above.to_numpy()).all()


def test_a_lookup_table_with_extrapolate_is_built(model):
    """Issue 16 item 10: `table --extrapolate` always failed (walking was extrapolated to the table's top)."""
    from gaitdata.controller import build_table

    table = build_table(model, extrapolate=True, phase_points=16, tolerance_deg=0.05)
    plain = build_table(model, phase_points=16, tolerance_deg=0.05)
    np.testing.assert_array_equal(table.speeds_mps, plain.speeds_mps)
    np.testing.assert_array_equal(table.angles_deg["knee"], plain.angles_deg["knee"])


def test_an_extrapolating_speed_plan_over_both_gaits_within_their_domains_is_the_plain_one(model):
    """`extrapolate` (gait auto, walking and running): walking keeps its domain, running reaches down to the band.

    Within the domains nothing changes: the grid, the stride frequencies, the band and every gait's angles are
    the plain plan's, bit for bit (the speed plan of the lookup table's test above, without its table).
    """
    plan = tr.plan_speed_grid(model, [1.2, 3.0], extrapolate=True)
    plain = tr.plan_speed_grid(model, [1.2, 3.0])
    assert plan.transition_mps == plain.transition_mps and set(plan.gait_deg) == {"walk", "run"}
    np.testing.assert_array_equal(plan.grid_mps, plain.grid_mps)
    np.testing.assert_array_equal(plan.stride_frequency_hz, plain.stride_frequency_hz)
    for gait in plan.gait_deg:
        for joint in plan.gait_deg[gait]:
            np.testing.assert_array_equal(plan.gait_deg[gait][joint], plain.gait_deg[gait][joint])


def test_the_plan_says_its_templates_and_its_walk_run_band(model):
    """A template plan names its templates' origin (linear: none); an explicit run's walk band: 0.05 sqrt(g L)."""
    from gaitdata.scaling import G_MPS2

    plan = tr.plan_trajectory(model, 1.2, 100, duration_s=1.0).plan
    assert plan["method"] == "template" and plan["templates"] == "coefficient JSON"
    assert tr.plan_trajectory(model, 1.2, 100, duration_s=1.0, method="linear").plan["templates"] is None
    run = tr.plan_trajectory(model, ([0.0, 3.0], [1.0, 3.0]), 100, gait="run").plan   # starts below the run's domain
    lo, hi = run["transition_band_mps"]
    assert run["gaits_used"] == ["walk", "run"] and hi == model.speed_domain_mps(population="adult", gait="run")[0]
    assert hi - lo == pytest.approx(0.05 * (G_MPS2 * run["leg_length_m"]["walk"]) ** 0.5, rel=1e-12)
    assert f"blend into running over {lo:.4g}-{hi:.4g} m/s" in run["gait_rule"]


def test_an_explicit_run_from_standing_names_the_lowest_speed_it_could_reach(model):
    """Standing to 1 m/s with gait='run' is refused naming running's bottom, or bottom / 1.5 when extrapolating."""
    run_lo, _ = model.speed_domain_mps(population="adult", gait="run")
    ramp = ((0.0, 2.0), (0.0, 1.0))
    for extrapolate, bottom in ((False, run_lo), (True, run_lo / 1.5)):
        with pytest.raises(SpeedDomainError, match=f"passes through every speed below {bottom:.6g} m/s"):
            tr.plan_trajectory(model, ramp, 50, gait="run", extrapolate=extrapolate)


def test_the_plan_grid_is_finest_below_the_lowest_walking_speed(model):
    """From standing to 1.2 m/s: nodes at most v_lo / 1024 apart below v_lo (the standing blend), 1.2 / 2048 above."""
    plan = tr.plan_speed_grid(model, [0.0, 1.2], intervals=[(0.0, 1.2)])
    v_lo, grid = plan.lowest_speed_mps, plan.grid_mps
    assert 0.0 < v_lo < 1.2 and grid[0] == 0.0 and grid[-1] == 1.2 and v_lo in grid
    assert np.diff(grid[grid <= v_lo]).max() <= v_lo / 1024 * (1 + 1e-12)
    assert np.diff(grid[grid >= v_lo]).max() <= 1.2 / 2048 * (1 + 1e-12)


def test_range_only_hips_join_their_bridge_below_walking_without_a_step(model):
    """yi2013 gives the hip as a range (split by the templates' share): its angles are continuous in speed at the
    walking domain's bottom, below which the values are bridged from the edge's own.
    """
    lo, _ = model.speed_domain_mps(population="adult", gait="walk", model_set="yi2013")
    phase = np.linspace(0.0, 1.0, 401)
    plan = tr.plan_speed_grid(model, [lo], intervals=[(0.9 * lo, 1.05 * lo)], model_set="yi2013", gait="walk")
    below, above = (tr.plan_angles(plan, phase, lo * (1 + d))["hip_right_deg"] for d in (-1e-7, 1e-7))
    assert np.abs(below - above).max() < 1e-4


def test_an_explicit_walk_starts_from_standing(model):
    """gait='walk' from standing to 1.2 m/s plans (walking's domain reaches down to the standing blend), walk only."""
    run = tr.plan_trajectory(model, ((0.0, 2.0), (0.0, 1.2)), 50, duration_s=3.0, gait="walk")
    assert run.plan["gaits_used"] == ["walk"] and run.speed_mps[0] == 0.0 and run.speed_mps[-1] == pytest.approx(1.2)
