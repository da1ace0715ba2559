"""The base station's searcher: births and misses over scans, the network's misses, when it searches."""

import numpy as np
import pytest

from pegsn import config as configuration
from pegsn.network import SensorNetwork
from pegsn.network.onboard import Coverage
from pegsn.search import Searcher, network_detection
from pegsn.search.map import grid_centres


def test_mass_is_born_while_evaders_appear_and_searched_only_when_some_are_unknown():
    config = configuration.build({"evaders": {"count": 4, "appear_within_s": 10.0},
                                  "sensing": {"mode": "onboard"}, "search": {"method": "global-max"}})
    searcher = Searcher.from_config(config)
    assert searcher.map.expected == 0.0
    for k in range(10):
        searcher.update(float(k + 1), Coverage.empty())
    assert searcher.map.expected == pytest.approx(4.0, rel=0.05)  # a little has crossed the open edge
    pursuers = np.array([[0.0, 0.0, 0, 0], [90.0, 90.0, 0, 0]])
    idle = np.array([True, False])
    points = searcher.points(10.0, pursuers, idle, known=1)
    assert np.isnan(points[1]).all() and not np.isnan(points[0]).any()
    assert searcher.points(10.0, pursuers, idle, known=4) is None
    before = searcher.map.expected
    searcher.update(11.0, Coverage(position=np.array([[50.0, 50.0]]), t_sensed=np.array([11.0]),
                                   t_arrival=np.array([11.0])))
    assert searcher.map.expected < before


def test_the_network_sees_where_its_nodes_are():
    config = configuration.build({"network": {"n_nodes": 100}, "region": {"width": 100.0, "height": 100.0}})
    network = SensorNetwork.from_config(config)
    detection = network_detection(grid_centres(100.0, 100.0, 5.0), network)
    assert 0.0 <= detection.min() and detection.max() <= 1.0
    dense = network_detection(grid_centres(100.0, 100.0, 5.0),
                              SensorNetwork.from_config(configuration.build({"network": {"n_nodes": 400}})))
    # 400 nodes of R_s = 5 cover the region; 100 nodes 10 m apart leave the area between them unseen
    assert dense.mean() > 0.9 and detection.mean() < 0.7
