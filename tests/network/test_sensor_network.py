import numpy as np
import pytest

from pegsn.config import build
from pegsn.network import Network, Reports, SensorNetwork

TARGETS = np.array([[30.0, 40.0], [60.0, 61.0], [12.0, 88.0]])


def _network(*overrides: str) -> SensorNetwork:
    return SensorNetwork.from_config(build(overrides=list(overrides)))


def test_default_network_is_the_papers():
    net = _network()
    as_protocol: Network = net  # SensorNetwork satisfies the Network protocol (for type checkers)
    assert callable(as_protocol.scan)
    assert net.nodes.shape == (400, 2) and len(net.supernode_index) == 4
    assert np.all(net.hops >= 0) and np.all(net.hops[net.supernode_index] == 0)
    assert net.delay_step_s == 1.0


def test_same_seed_same_reports():
    net = _network()
    a = [net.scan(float(t), TARGETS, np.random.default_rng(42)) for t in range(3)]
    b = [net.scan(float(t), TARGETS, np.random.default_rng(42)) for t in range(3)]
    for x, y in zip(a, b, strict=True):
        for name in ("position", "t_sensed", "t_arrival", "false_alarm"):
            np.testing.assert_array_equal(getattr(x, name), getattr(y, name))


def test_uniform_deployment_uses_the_rng():
    config = build(overrides=["network.deployment=uniform"])
    a = SensorNetwork.from_config(config, np.random.default_rng(1))
    b = SensorNetwork.from_config(config, np.random.default_rng(1))
    np.testing.assert_array_equal(a.nodes, b.nodes)
    with pytest.raises(ValueError, match="needs an rng"):
        SensorNetwork.from_config(config)


def test_ideal_network_reports_each_isolated_target_once_and_instantly():
    net = _network("network.p_d=1.0", "network.p_te=0.0", "network.p_de=0.0", "network.false_alarm_rate=0.0")
    targets = net.nodes[[21, 210, 378]] + 0.3  # next to a node: its signal (~50) always passes eta = 2
    reports = net.scan(5.0, targets, np.random.default_rng(0))
    assert len(reports) == 3 and not reports.false_alarm.any()
    np.testing.assert_array_equal(reports.t_arrival, 5.0)
    assert np.all(np.hypot(*(reports.position - targets).T) < 2.0)


def test_reports_carry_delays_and_flag_false_alarms():
    net = _network("network.p_de=0.5", "network.false_alarm_rate=4.0", "network.delay_step_s=0.25")
    rng = np.random.default_rng(3)
    reports = Reports.concatenate([net.scan(2.0, TARGETS, rng) for _ in range(50)])
    assert reports.false_alarm.any() and (~reports.false_alarm).any()
    steps = (reports.t_arrival - reports.t_sensed) / 0.25
    assert np.all(steps >= 0) and np.allclose(steps, np.round(steps)) and steps.max() >= 1


def test_false_alarms_survive_transport_at_the_mean_delivery_rate():
    """False alarms fall uniformly and each travels from the node nearest it; on a grid every node's
    Voronoi cell has the same area, so the delivered count per scan is Poisson with mean
    ``rate * mean_i P_i``, where node i, k_i hops from its supernode, delivers over k_i disjoint
    k_i-hop paths: P = 1 - (1 - (1 - p_te)^k)^k, written out here from section II.A (1 at a
    supernode). Fails against false alarms that skip transport, that start at the supernode, and
    against a transport with one path instead of k (each checked)."""
    net = _network("network.p_te=0.3", "network.false_alarm_rate=5.0")
    rng, scans = np.random.default_rng(7), 1500
    delivered = sum(int(net.scan(0.0, np.zeros((0, 2)), rng).false_alarm.sum()) for _ in range(scans))
    assert np.all(net.hops >= 0) and net.hops.max() >= 2  # so that k paths differ from one
    k = net.hops.astype(float)
    per_node = np.where(k == 0, 1.0, 1.0 - (1.0 - 0.7 ** k) ** k)
    rate = 5.0 * per_node.mean()
    assert abs(delivered / scans - rate) <= 5 * np.sqrt(rate / scans)
