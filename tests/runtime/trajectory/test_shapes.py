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
