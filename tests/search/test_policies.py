"""The greedy search policies: the value map against its sum, global- and local-max choices."""

import numpy as np
import pytest

from pegsn.search.map import grid_centres, sensor_detection
from pegsn.search.policies import detection_value, reach_time, search_points

CENTRES = grid_centres(50.0, 50.0, 5.0)  # 10 x 10


def test_detection_value_is_the_footprint_sum():
    rng = np.random.default_rng(0)
    intensity = rng.random((10, 10))
    value = detection_value(intensity, CENTRES, 12.0, 0.7)
    for y, x in [(0, 0), (4, 7), (9, 3)]:
        brute = np.sum(intensity * sensor_detection(CENTRES, CENTRES[y, x][None], 12.0, 0.7))
        assert value[y, x] == pytest.approx(brute)
    assert detection_value(intensity, CENTRES, 0.0, 1.0) == pytest.approx(intensity)


def peaks() -> np.ndarray:
    intensity = np.full((10, 10), 1e-3)
    intensity[9, 9] = 1.0  # the global peak, far from the pursuer
    intensity[1, 2] = 0.3  # a smaller one near it
    return intensity


def test_global_max_goes_to_the_peak_and_local_max_to_the_reachable_one():
    pursuer = np.array([[5.0, 5.0, 0.0, 0.0]])
    kw = dict(radius=0.0, p_d=1.0, u_max=0.5, reach_s=10.0)
    assert search_points("global-max", peaks(), CENTRES, pursuer, **kw)[0] == pytest.approx([47.5, 47.5])
    assert reach_time(pursuer, np.array([[47.5, 47.5]]), 0.5)[0, 0] > 10.0
    assert search_points("local-max", peaks(), CENTRES, pursuer, **kw)[0] == pytest.approx([12.5, 7.5])


def test_the_second_pursuer_leaves_the_first_ones_mass():
    pursuers = np.array([[5.0, 5.0, 0, 0], [10.0, 5.0, 0, 0]])
    points = search_points("global-max", peaks(), CENTRES, pursuers, radius=0.0, p_d=1.0, u_max=0.5, reach_s=10.0)
    assert points[0] == pytest.approx([47.5, 47.5]) and points[1] == pytest.approx([12.5, 7.5])
