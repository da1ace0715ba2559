"""Greedy / bottleneck statistics and the idealised chase they fly."""

import itertools

import numpy as np
import scipy.stats

from pegsn.control import time_to_capture_matrix
from pegsn.experiments.assignment_ratio import ChaseSetup, chase, instances, ratio_statistics


def test_chase_captures_near_the_minimum_time():
    """One pursuer after one evader: caught no later than T_c (13)-(14) plus two steps (errata
    6's sampled bound), and not before the first moment the capture rule can hold."""
    setup = ChaseSetup(capture_radius=0.05, capture_speed=0.05, dt_s=0.01)
    pursuer = np.array([[[0.0, 0.0, 0.0, 0.0]]])
    evader = np.array([[[30.0, 10.0, 0.3, -0.2]]])
    t_c = time_to_capture_matrix(pursuer[0], evader[0], [0.0], 0.0, setup.u_max)[0, 0]
    caught, _, _ = chase(setup, pursuer, evader, np.array([[0]]))
    assert t_c - 0.5 <= caught[0, 0] <= t_c + 2 * setup.dt_s


def test_model_ratio_is_never_below_one_and_its_interval_is_the_t_interval():
    """The model ratio of every instance is recomputed by brute force (greedy written out, the
    bottleneck over all 5! orders) on the same instances, and the reported interval is the 95%
    Student t interval (scipy). Fails against the greedy and bottleneck values swapped, against
    an interval of z = 1.96 or of the standard deviation instead of the standard error."""
    n, count = 5, 40
    stats = ratio_statistics(n, count, seed=1)
    setup = ChaseSetup()
    pursuers, evaders = instances(setup, n, count, np.random.default_rng([1, n]))
    orders = np.array(list(itertools.permutations(range(n))))
    expected = []
    for p, e in zip(pursuers, evaders):
        cost = time_to_capture_matrix(p, e, np.zeros(n), 0.0, setup.u_max)
        free, worst = cost.copy(), 0.0
        for _ in range(n):
            i, j = np.unravel_index(np.argmin(free), free.shape)
            worst = max(worst, cost[i, j])
            free[i, :] = free[:, j] = np.inf
        expected.append(worst / cost[np.arange(n), orders].max(axis=1).min())
    np.testing.assert_allclose(stats["_model"], expected, rtol=1e-12)
    assert stats["model"]["fraction_below_1"] == 0.0 and stats["model"]["fraction_above_1"] > 0.2
    assert stats["model"]["count"] == count
    assert stats["realised"]["count"] + max(stats["realised_uncaptured"].values()) >= count
    half = scipy.stats.t.ppf(0.975, count - 1) * np.std(expected, ddof=1) / np.sqrt(count)
    np.testing.assert_allclose(stats["model"]["ci95"], [np.mean(expected) - half, np.mean(expected) + half],
                               rtol=1e-9)
