import numpy as np
import pytest
from scipy.spatial import cKDTree

from pegsn.config import NetworkConfig
from pegsn.network import deployment
from pegsn.network.fusion import elect_and_fuse
from pegsn.network.sensing import sense

P = NetworkConfig()
R_AXIS = P.r_s**2 / 16  # the tracker's per-axis measurement variance, section VIII


def _brute(positions, z, radius):
    leaders, estimates = [], []
    for i in range(len(z)):
        near = np.flatnonzero(np.hypot(*(positions - positions[i]).T) <= radius)
        if all(z[i] > z[j] or (z[i] == z[j] and i < j) for j in near if j != i):
            leaders.append(i)
            estimates.append(z[near] @ positions[near] / z[near].sum())
    return np.array(leaders, dtype=int), np.array(estimates).reshape(-1, 2)


@pytest.mark.parametrize("seed", range(6))
def test_matches_brute_force(seed):
    rng = np.random.default_rng(seed)
    positions = rng.uniform(0, 60, (50, 2))
    z = rng.choice([2.0, 3.0, 5.0, 8.0], 50) if seed % 2 else rng.uniform(2, 50, 50)  # ties on odd seeds
    leaders, estimates = elect_and_fuse(positions, z, 10.0)
    expected_leaders, expected_estimates = _brute(positions, z, 10.0)
    np.testing.assert_array_equal(leaders, expected_leaders)
    np.testing.assert_allclose(estimates, expected_estimates)


def test_one_leader_per_isolated_cluster_with_its_weighted_centroid():
    positions = np.array([[0.0, 0.0], [4.0, 0.0], [0.0, 3.0], [50.0, 50.0]])
    z = np.array([3.0, 9.0, 2.0, 4.0])
    leaders, estimates = elect_and_fuse(positions, z, 10.0)
    np.testing.assert_array_equal(leaders, [1, 3])
    np.testing.assert_allclose(estimates, [[36.0 / 14.0, 6.0 / 14.0], [50.0, 50.0]])


def test_equal_readings_elect_the_lower_index():
    leaders, estimates = elect_and_fuse(np.array([[0.0, 0.0], [2.0, 0.0]]), np.array([5.0, 5.0]), 10.0)
    np.testing.assert_array_equal(leaders, [0])
    np.testing.assert_allclose(estimates, [[1.0, 0.0]])


def test_nothing_reported_nothing_fused():
    leaders, estimates = elect_and_fuse(np.zeros((0, 2)), np.zeros(0), 10.0)
    assert leaders.shape == (0,) and estimates.shape == (0, 2)


def _variance_and_se(e):
    """Per-axis sample variance and its standard error from the sample fourth moment (heavy tails)."""
    var = e.var(axis=0, ddof=1)
    return var, np.sqrt((((e - e.mean(axis=0)) ** 4).mean(axis=0) - var**2) / len(e))


def _lone_target_errors(n, rng, spacing=5.0):
    """The error of the fused estimate for one lone object, uniform over a cell of an unbounded square
    lattice of nodes, computed from section II.A directly: each node within R_s detects with p_d,
    reads beta / (1 + gamma d^alpha) + N(0, 1) and reports when z >= eta; the reporting nodes all lie
    within 2 R_s of each other, so the strongest leads and the estimate is the z-weighted centroid of
    all of them. Returns (m, 2) errors of the m objects that some node reported."""
    k = np.arange(-2, 4) * spacing
    lattice = np.stack(np.meshgrid(k, k), -1).reshape(-1, 2)  # 36 nodes around the cell [0, spacing)^2
    target = rng.uniform(0, spacing, (n, 1, 2))
    d = np.linalg.norm(lattice[None] - target, axis=-1)
    z = P.beta_value / (1 + P.gamma * d**P.alpha) + rng.standard_normal(d.shape)
    reports = (d <= P.r_s) & (rng.random(d.shape) < P.p_d) & (z >= P.eta)
    weight = np.where(reports, z, 0.0)
    seen = weight.sum(axis=1) > 0
    estimate = (weight[seen] @ lattice) / weight[seen].sum(axis=1, keepdims=True)
    return estimate - target[seen, 0]


def test_fused_error_is_unbiased_and_its_variance_is_the_models():
    """Objects uniform over a grid cell (the grid's period), far from the border and from each other,
    sensed and fused by the network's code: the error is unbiased and its per-axis variance equals
    that of the estimator computed from the sensor model directly (:func:`_lone_target_errors`, 40,000
    objects), within 5 standard errors of the difference.

    Measured (seed 0, 20,428 fused reports): per-axis variance 0.458 and 0.473 m^2, 0.29 and 0.30 of
    R = R_s^2 / 16, so R is conservative for this fusion. The error has heavy tails (kurtosis ~11:
    some estimates come from a single node), so the standard errors come from the fourth moment.
    Fails against an unweighted centroid (variance 0.58 of R) and weights z^2 (0.50 of R), each checked.
    """
    nodes = deployment.grid(10_000, 500.0, 500.0)  # spacing 5 m, like the default 400 over [0, 100]^2
    tree = cKDTree(nodes)
    lattice = np.stack(np.meshgrid(np.arange(20.0, 481, 30), np.arange(20.0, 481, 30)), -1).reshape(-1, 2)
    rng, errors, targets_seen = np.random.default_rng(0), [], 0
    for _ in range(80):  # lattice spacing 30 > 4 R_s: the objects' neighbourhoods never interact
        targets = lattice + rng.uniform(0, 5, lattice.shape)
        index, z = sense(tree, targets, rng, r_s=P.r_s, p_d=P.p_d, alpha=P.alpha, beta=P.beta_value,
                         gamma=P.gamma, eta=P.eta)
        _, estimates = elect_and_fuse(nodes[index], z, 2 * P.r_s)
        distance, which = cKDTree(targets).query(estimates)
        assert distance.max() <= P.r_s and len(np.unique(which)) == len(which)  # one report per object
        errors.append(estimates - targets[which])
        targets_seen += len(targets)
    e = np.concatenate(errors)
    n = len(e)
    assert n > 0.99 * targets_seen
    assert np.all(np.abs(e.mean(axis=0)) <= 5 * e.std(axis=0) / np.sqrt(n))
    var, var_se = _variance_and_se(e)
    model, model_se = _variance_and_se(_lone_target_errors(40_000, np.random.default_rng(1)))
    print(f"fused error: n={n} variance/R per axis = {(var / R_AXIS).round(3)} (+- {(var_se / R_AXIS).round(3)}),"
          f" the model's {(model / R_AXIS).round(3)} (+- {(model_se / R_AXIS).round(3)})")
    assert np.all(np.abs(var - model) <= 5 * np.hypot(var_se, model_se))
    assert np.all(var + 5 * var_se < R_AXIS)  # R is conservative for this fusion
