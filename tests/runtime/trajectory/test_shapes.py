"""Template shapes: reading them from the coefficient JSON, the chain position, monotone shapes."""

from __future__ import annotations

import numpy as np
import pytest

from gaitdata import trajectory as tr
from gaitdata.errors import InputValueError
from gaitdata.trajectory import shapes


def test_templates_come_from_the_coefficient_json(model):
    library = tr.load_templates(model)
    assert library.origin == "coefficient JSON"
    assert tr.load_templates(model) is library  # built once per document
    walk = library.chain("walk")
    assert walk.ids == tuple(f"schwartz2008/{g}" for g in ("very_slow", "slow", "free", "fast", "very_fast"))
    assert (np.diff(walk.speed_hat) > 0).all()
    for joint, names in (("hip", 2), ("knee", 4)):
        assert walk.values[joint].shape == (5, names, tr.SEGMENT_POINTS)
        np.testing.assert_array_equal(walk.values[joint][..., 0], 0.0)
        np.testing.assert_array_equal(walk.values[joint][..., -1], 1.0)
        assert (np.diff(walk.values[joint], axis=-1) >= 0).all()
    with pytest.raises(InputValueError, match="no hop templates; have run, walk"):
        library.chain("hop")
    with pytest.raises(InputValueError, match="has no trajectory_templates"):
        tr.load_templates({"format": "x"})


def test_chain_position_is_smooth_between_templates(model):
    chain = tr.load_templates(model).chain("walk")
    hat = chain.speed_hat
    np.testing.assert_allclose(chain.coordinate(hat), np.arange(hat.size), atol=1e-12)
    assert chain.coordinate(hat[0] - 1.0) == 0.0 and chain.coordinate(hat[-1] + 1.0) == hat.size - 1
    middle = 0.5 * (hat[1] + hat[2])
    assert chain.coordinate(middle) == pytest.approx(1.5)  # 6 x^5 - 15 x^4 + 10 x^3 at x = 1/2
    quarter = hat[1] + 0.25 * (hat[2] - hat[1])
    assert chain.coordinate(quarter) == pytest.approx(1 + 6 / 4**5 - 15 / 4**4 + 10 / 4**3)


def test_template_file_checks(model):
    document = tr.load_templates(model).document
    for key, value, fragment in (("format", "other", "format must be"), ("version", "2.0.0", "is not 1.0.0"),
                                 ("segment_points", 11, "segment_points must be 51")):
        with pytest.raises(InputValueError, match=fragment):
            tr.TemplateLibrary.from_dict(dict(document, **{key: value}))


def test_monotone_segment_and_smootherstep():
    bumpy = np.array([0.0, 0.3, 0.2, 0.6, 1.0])
    out = shapes.monotone_segment(bumpy)
    assert out[0] == 0.0 and out[-1] == 1.0 and (np.diff(out) >= 0).all()
    s = np.linspace(0.0, 1.0, 5)
    np.testing.assert_allclose(shapes.smootherstep(s), 6 * s**5 - 15 * s**4 + 10 * s**3)
    np.testing.assert_allclose(shapes.smoothstep([-1.0, 0.5, 2.0]), [0.0, 0.5, 1.0])


def test_a_monotone_segment_treats_samples_beyond_its_ends_as_the_ends():
    """Samples above 1 (an overshoot) or below 0 give the shape of the same samples clipped to 0-1 first."""
    u = np.array([0.0, -0.1, 0.2, 0.5, 1.2, 0.9, 1.0])
    np.testing.assert_array_equal(shapes.monotone_segment(u), shapes.monotone_segment(np.clip(u, 0.0, 1.0)))


def test_the_template_library_keeps_its_document_out_of_its_repr(model):
    """The coefficient document a TemplateLibrary was built from is not printed in its repr."""
    library = tr.load_templates(model)
    assert library.document is not None and "document=" not in repr(library)


def test_a_shape_whose_spline_stays_non_monotone_keeps_limited_slopes():
    """With no smoothing passes left, a steep step keeps Fritsch-Carlson slopes: 3 x its smaller neighbouring step."""
    values, slopes = shapes.c2_shapes(np.array([[0.0, 0.0, 0.01, 0.02, 0.98, 0.99, 1.0, 1.0]]), passes=0, max_passes=0)
    np.testing.assert_allclose(slopes, [[0.0, 0.0, 0.0, 0.03, 0.03, 0.0, 0.0, 0.0]], atol=1e-15)   # spline's: 0.61
    assert not shapes._pieces_decrease(shapes._cubic_coefficients(values, slopes), 1e-12).any()


def test_the_slope_floor_leaves_the_first_and_last_three_steps_alone():
    """A shape flat over its first and last four of ten steps: only the fourth from each end is raised to the floor."""
    values = np.array([0.0, 0.0, 0.0, 0.0, 0.0, 0.3, 0.7, 1.0, 1.0, 1.0, 1.0])
    steps = np.diff(shapes._slope_floor(values, floor=0.5))
    assert (steps[:3] == 0).all() and (steps[-3:] == 0).all() and steps[3] > 0 and steps[-4] > 0


def test_a_point_symmetric_shape_with_bumps_stays_point_symmetric():
    """A shape that turns back (smoothed by the binomial kernel) and is point-symmetric: out[::-1] == 1 - out."""
    half = np.concatenate([np.linspace(0.0, 0.3, 15), [0.33], np.full(10, 0.3)])
    u = np.concatenate([half, [0.5], 1.0 - half[::-1]])
    out = shapes.monotone_segment(u)
    assert np.abs(out - u).max() > 1e-3                         # the smoothing path, not only clipping
    np.testing.assert_allclose(out[::-1], 1.0 - out, rtol=0, atol=1e-12)


def test_cubic_coefficients_are_the_hermite_cubic_of_the_values_and_slopes():
    """Each piece a + b t + c t^2 + d t^3 has the given value and slope at both of its ends (t = 0, 1)."""
    rng = np.random.default_rng(7)
    values, slopes = rng.normal(size=(3, 9)), rng.normal(size=(3, 9))
    a, b, c, d = shapes._cubic_coefficients(values, slopes)
    np.testing.assert_allclose(a, values[:, :-1], rtol=0, atol=1e-14)
    np.testing.assert_allclose(a + b + c + d, values[:, 1:], rtol=0, atol=1e-13)
    np.testing.assert_allclose(b, slopes[:, :-1], rtol=0, atol=1e-14)
    np.testing.assert_allclose(b + 2 * c + 3 * d, slopes[:, 1:], rtol=0, atol=1e-13)


def test_a_smoothing_pass_keeps_a_point_symmetric_shape_point_symmetric():
    """The binomial kernel is symmetric: a shape with u(1 - s) = 1 - u(s) keeps it through c2_shapes' smoothing."""
    s = np.linspace(0.0, 1.0, 21)
    u = shapes.smoothstep(s) + 0.03 * np.sin(4 * np.pi * s)       # point-symmetric about (0.5, 0.5)
    out = shapes._smooth_samples(u[None, :])[0]
    assert np.abs(out - u).max() > 1e-3
    np.testing.assert_allclose(out[::-1], 1.0 - out, rtol=0, atol=1e-12)


def test_the_monotone_scale_is_the_largest_keeping_the_shape_monotone_to_rounding():
    """With u' = 1 - 2 k t, the extra's k = 1 + 1.25e-12: scale 1/2 turns back by 1.25e-12 (> 1e-12), so just under."""
    pieces = np.array([0.0, 1.0, 0.0, 0.0]).reshape(4, 1, 1)
    extra = np.array([0.0, 0.0, -(1.0 + 1.25e-12), 0.0]).reshape(4, 1, 1)
    scale = shapes._monotone_scale(pieces, extra)
    assert scale.shape == (1,) and 0.5 - 2.0**-39 <= scale[0] < 0.5
    assert not shapes._pieces_decrease(pieces + scale[0] * extra, 1e-12).any()
    np.testing.assert_array_equal(shapes._monotone_scale(pieces, -extra), [1.0])   # rising more: kept whole


def test_curvature_corrections_are_scaled_down_where_a_shape_would_turn_back():
    """A shape that rises fast then creeps cannot take its whole correction: it gets a fraction in (0, 1), monotone."""
    s = np.linspace(0.0, 1.0, tr.SEGMENT_POINTS)
    rise = 1.0 - np.exp(-s / 0.1) + 0.2 * s
    u, du = rise / rise[-1], (np.exp(-s / 0.1) / 0.1 + 0.2) / rise[-1]
    piece = shapes._cubic_coefficients(u, du / (s.size - 1))
    pieces, widths, rises = np.stack([piece, piece], axis=1), np.array([1.0, 0.5]), np.array([10.0, -10.0])
    a0, a1 = shapes.curvature_corrections(pieces, widths, rises)
    # the whole corrections: each side reaches the joint target
    u0, u1 = shapes.end_curvatures(pieces)
    target = shapes._joint_targets(rises * u0 / widths**2, rises * u1 / widths**2, rises, rises / widths**2)
    whole0 = (target - rises * u0 / widths**2) * widths**2
    whole1 = (np.roll(target, -1) - rises * u1 / widths**2) * widths**2
    fraction = a0 / whole0
    assert ((0.05 < fraction) & (fraction < 0.95)).all()
    np.testing.assert_allclose(a1 / whole1, fraction, rtol=1e-12)   # one scale per segment
    p, q = shapes.correction_basis()
    for k in range(2):
        corrected = pieces[:, k] + (a0[k] * p + a1[k] * q) / rises[k]
        whole = pieces[:, k] + (whole0[k] * p + whole1[k] * q) / rises[k]
        assert not shapes._pieces_decrease(corrected, 1e-12) and shapes._pieces_decrease(whole, 1e-12)


def test_joint_targets_scale_with_the_rises():
    """Targets are homogeneous: every rise and acceleration x 1e-3 (deg -> millideg) gives the targets x 1e-3."""
    start, end = np.array([30.0, -200.0, 5.0, -80.0]), np.array([-60.0, 40.0, -90.0, -10.0])
    rises = np.array([2.0, -3.0, 1.5, -0.5])
    stiffness = rises / np.array([0.3, 0.2, 0.4, 0.1]) ** 2
    target = shapes._joint_targets(start, end, rises, stiffness)
    assert (np.abs(target) > 1.0).all()
    np.testing.assert_allclose(shapes._joint_targets(1e-3 * start, 1e-3 * end, 1e-3 * rises, 1e-3 * stiffness),
                               1e-3 * target, rtol=1e-12)


def test_a_blended_chain_gives_each_template_at_its_own_position(model):
    """A chain blended at coordinate k gives template k's pieces: for the whole chain, two templates and one."""
    chain = tr.load_templates(model).chain("walk")
    table = chain.coefficients["knee"]
    for k in (0, 2, 4):
        np.testing.assert_allclose(chain.blended("knee", float(k)), table[:, k].reshape(4, -1), rtol=0, atol=1e-15)
    two = chain.subset(exclude=chain.ids[2:])
    np.testing.assert_allclose(two.blended("knee", 1.0), table[:, 1].reshape(4, -1), rtol=0, atol=1e-15)
    one = chain.subset(exclude=chain.ids[1:])
    np.testing.assert_array_equal(one.blended("knee", 0.6), table[:, 0].reshape(4, -1))


def test_chain_evaluate_with_a_coordinate_per_sample_is_the_scalar_blend_of_each(model):
    """Arrays of coordinates (the top template's end included) give what each sample's own scalar blend gives."""
    chain = tr.load_templates(model).chain("walk")
    rng = np.random.default_rng(3)
    coord = np.array([0.0, 0.35, 1.0, 2.7, 3.999, 4.0])
    segment = rng.integers(0, 4, coord.size)
    s = np.array([0.0, 0.2, 0.5, 0.93, 1.0, 0.61])
    together = chain.evaluate("knee", segment, s, coord)
    alone = [chain.evaluate("knee", segment[i:i + 1], s[i:i + 1], float(coord[i]))[0] for i in range(coord.size)]
    np.testing.assert_allclose(together, alone, rtol=0, atol=1e-13)
    assert np.ptp(together) > 0.1
