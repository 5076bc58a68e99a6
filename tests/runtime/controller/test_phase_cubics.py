"""A lookup table's cubics as arrays (`gaitdata.controller.phase_cubics`): what the mutation check found untested."""

from __future__ import annotations

import numpy as np

from gaitdata.controller.phase_cubics import node_extrema


def test_node_extrema_are_each_speed_nodes_lowest_and_highest_value_of_its_cubics(lookup_adult):
    """Per speed node and joint, the extrema of the cyclic cubics: at or beyond a dense sampling's, by < 1e-3 deg."""
    cubics = lookup_adult.hermite_cubics()
    lows, highs = node_extrema(cubics)
    t = np.linspace(0.0, 1.0, 65)
    c = cubics[..., None]
    dense = c[..., 0, :] + t * (c[..., 1, :] + t * (c[..., 2, :] + t * c[..., 3, :]))    # (S, J, P, 65)
    dense_low, dense_high = dense.min(axis=(2, 3)), dense.max(axis=(2, 3))
    lows, highs = np.array(lows), np.array(highs)
    assert lows.shape == highs.shape == cubics.shape[:2]
    assert (lows <= dense_low).all() and (lows >= dense_low - 1e-3).all()
    assert (highs >= dense_high).all() and (highs <= dense_high + 1e-3).all()


def test_node_extrema_of_a_quadratic_piece_take_its_vertex():
    """A phase interval whose cubic term is 0 (``t - t^2``): its highest value is the vertex's 0.25, its lowest 0."""
    cubics = np.array([0.0, 1.0, -1.0, 0.0]).reshape(1, 1, 1, 4)
    lows, highs = node_extrema(cubics)
    assert lows == [[0.0]] and highs == [[0.25]]
