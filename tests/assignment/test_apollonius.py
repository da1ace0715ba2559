"""Apollonius allocation against its geometric definition, on random instances.

The definition, by distances alone: a point ``q`` is the evader's when it gets there first,
``|q - e| / v_e < min_i |q - p_i| / v_p``. Along every ray the boundary that :func:`dominance`
returns must be where that first stops holding (checked on a fine sampling of the ray), and its
owner must reach that interception point first, at the evader's time. Mutants shown to fail here:
the quadratic's ``1 - 1/alpha^2`` written ``1 - alpha^2``, and the owner taken as ``argmax``.
"""

import numpy as np
import pytest

from pegsn.assignment.apollonius import allocate_helpers, directions, dominance, interception_points


def first_loss(evader, pursuers, ratio, u, r_max=400.0, n=20001):
    """Brute force: the first sampled distance along the ray where some pursuer is no later."""
    r = np.linspace(0.0, r_max, n)[1:]
    q = evader[None] + r[:, None] * u[None]
    evader_time = r / ratio  # v_p = 1, v_e = ratio
    pursuer_time = np.linalg.norm(q[:, None] - pursuers[None], axis=-1).min(axis=1)
    lost = np.flatnonzero(pursuer_time <= evader_time)
    return r[lost[0]] if len(lost) else np.inf


@pytest.mark.parametrize("ratio", [0.6, 1.0, 1.5])
def test_the_boundary_is_where_the_evader_stops_arriving_first(ratio):
    rng = np.random.default_rng(int(ratio * 10))
    u = directions(24)
    for _ in range(6):
        evader = rng.uniform(0, 50, 2)
        pursuers = rng.uniform(0, 50, (int(rng.integers(1, 5)), 2))
        radius, owner = dominance(evader, pursuers, ratio, 24)
        for k in range(24):
            brute = first_loss(evader, pursuers, ratio, u[k])
            if np.isinf(brute) or brute > 390:  # the ray leaves the sampled range unbounded
                assert np.isinf(radius[k]) or radius[k] > 390
                continue
            assert radius[k] == pytest.approx(brute, abs=0.021)


@pytest.mark.parametrize("ratio", [0.6, 1.0, 1.5])
def test_the_owner_reaches_the_interception_point_first(ratio):
    rng = np.random.default_rng(7)
    for _ in range(20):
        evader = rng.uniform(0, 50, 2)
        pursuers = rng.uniform(0, 50, (int(rng.integers(2, 6)), 2))
        points, owner = interception_points(evader, pursuers, ratio)
        times = np.linalg.norm(points[:, None] - pursuers[None], axis=-1)  # v_p = 1
        assert np.all(times[np.arange(len(owner)), owner] <= times.min(axis=1) + 1e-9)
        assert times[np.arange(len(owner)), owner] == pytest.approx(np.linalg.norm(points - evader, axis=1) / ratio)
        if ratio < 1:
            assert len(owner) == 72  # a slower evader's region is bounded in every direction


def test_helpers_join_only_where_they_own_boundary():
    evader = np.array([[50.0, 50.0]])
    pursuers = np.array([[40.0, 50.0, 0, 0], [60.0, 50.0, 0, 0], [50.0, 62.0, 0, 0], [0.0, 50.0, 0, 0]])
    # pursuer 3 is behind pursuer 0 as the evader sees it: pursuer 0's circle hides it everywhere
    assignment = allocate_helpers(evader, pursuers, np.array([0, -1, -1, -1]), ratio=0.8)
    assert assignment.tolist() == [0, 0, 0, -1]
