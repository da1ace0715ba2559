"""Apollonius allocation against its geometric definition, on random instances.

The definition, by distances alone: a point ``q`` is the evader's when it gets there first,
``|q - e| / v_e < min_i |q - p_i| / v_p``. Along every ray the boundary that :func:`dominance`
returns must be where that first stops holding (checked on a fine sampling of the ray), and its
owner must reach that interception point first, at the evader's time. Mutants shown to fail here:
the quadratic's ``1 - 1/alpha^2`` written ``1 - alpha^2``, and the owner taken as ``argmax``.
"""

import warnings

import numpy as np
import pytest

from pegsn.assignment.apollonius import (allocate_helpers, crossing, directions, dominance, dominance_area,
                                         interception_points, reach_of)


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


def test_directions_are_k_evenly_spaced_unit_vectors_from_angle_zero():
    for k in (1, 4, 72):
        want = np.exp(2j * np.pi * np.arange(k) / k)
        np.testing.assert_allclose(directions(k), np.column_stack([want.real, want.imag]), atol=1e-15)


@pytest.mark.parametrize("ratio", [0.6, 1.0, 1.5])
def test_the_boundary_at_small_scale_of_full_states_matches_the_brute_force_without_warnings(ratio):
    """Within a 2 m box (crossings under 1 m, the quadratic's discriminant under 1) and with (4,)
    states (only x, y count): the same oracle, on a grid 100 times finer. Numpy warnings are
    errors here: the division by a zero ``b`` on the bisector is silenced on purpose."""
    rng = np.random.default_rng(3)
    u = directions(12)
    with np.errstate(all="warn"), warnings.catch_warnings():
        warnings.simplefilter("error")
        for _ in range(4):
            evader = np.r_[rng.uniform(0, 2, 2), 9.0, -9.0]
            pursuers = np.column_stack([rng.uniform(0, 2, (3, 2)), np.full((3, 2), 7.0)])
            radius, owner = dominance(evader, pursuers, ratio, 12)
            for k in range(12):
                brute = first_loss(evader[:2], pursuers[:, :2], ratio, u[k], r_max=8.0, n=40001)
                if np.isinf(brute) or brute > 7.9:
                    assert np.isinf(radius[k]) or radius[k] > 7.9
                    assert owner[k] == -1 or radius[k] > 7.9
                    continue
                assert radius[k] == pytest.approx(brute, abs=4e-4)
            points, _ = interception_points(evader, pursuers, ratio, 12)
            assert points.shape == (int(np.sum(owner >= 0)), 2)


def test_without_pursuers_the_region_is_open_everywhere():
    radius, owner = dominance(np.zeros(2), np.zeros((0, 2)), 0.8, 10)
    assert radius.tolist() == [np.inf] * 10 and owner.tolist() == [-1] * 10


def test_open_directions_have_no_owner():
    """A faster evader (ratio 1.5) escapes a lone pursuer on the far side: those rays are open (-1)."""
    radius, owner = dominance(np.zeros(2), np.array([[5.0, 0.0]]), 1.5, 8)
    assert np.isinf(radius[4]) and owner[4] == -1 and owner[0] == 0
    assert set(owner.tolist()) == {0, -1}


def test_boundary_share_counts_each_pursuers_rays_by_the_brute_force():
    from pegsn.assignment.apollonius import boundary_share

    rng = np.random.default_rng(5)
    evaders, pursuers = rng.uniform(0, 30, (2, 2)), rng.uniform(0, 30, (3, 4))
    share = boundary_share(evaders, pursuers, 0.7, 36)
    u = directions(36)
    for j, evader in enumerate(evaders):
        owners = []
        for k in range(36):
            each = [first_loss(evader, pursuers[i:i + 1, :2], 0.7, u[k], r_max=200.0) for i in range(3)]
            owners.append(int(np.argmin(each)))
        np.testing.assert_allclose(share[:, j], np.bincount(owners, minlength=3) / 36)
    assert share[0].sum() > 0  # pursuer 0 owns some boundary (the first index counts too)


def test_helpers_keep_assigned_pursuers_skip_useless_ones_and_break_ties_by_cost():
    """Pursuer 0 is assigned to evader 0 and stays; pursuer 1 (hidden behind pursuer 0) helps
    nowhere, yet the free pursuer after it still helps; a free pursuer owning equal shares of two
    evaders goes to the one of lower cost."""
    evaders = np.array([[50.0, 50.0]])
    pursuers = np.array([[40.0, 50.0], [0.0, 50.0], [60.0, 50.0]])
    assert allocate_helpers(evaders, pursuers, np.array([0, -1, -1]), ratio=0.8).tolist() == [0, -1, 0]
    assert allocate_helpers(evaders, pursuers[[0, 2]], np.array([0, -1]), ratio=0.8).tolist() == [0, 0]
    assert allocate_helpers(np.zeros((0, 2)), pursuers, np.array([-1, -1, -1]), ratio=0.8).tolist() == [-1] * 3
    twins = np.array([[40.0, 50.0], [60.0, 50.0]])  # a pursuer midway owns the same share of each
    middle = np.array([[50.0, 50.0]])
    cost = np.array([[5.0, 1.0]])
    assert allocate_helpers(twins, middle, np.array([-1]), ratio=0.8, cost=cost).tolist() == [1]
    assert allocate_helpers(twins, middle, np.array([-1]), ratio=0.8).tolist() == [0]


def brute_area(evader, pursuers, ratio, extent, cell=0.25, samples=160):
    """Brute force: the area of the grid cells of ``[0, extent]`` whose centre the evader reaches
    first along the straight segment, every sampled point of it (the region the rays see)."""
    x = np.arange(cell / 2, extent[0], cell)
    y = np.arange(cell / 2, extent[1], cell)
    q = np.stack(np.meshgrid(x, y), axis=-1).reshape(-1, 2)
    s = np.linspace(0.0, 1.0, samples)[1:]
    inside = np.ones(len(q), dtype=bool)
    for f in s:  # the evader is at least as far ahead as every pursuer at each point of the segment
        point = evader + f * (q - evader)
        evader_time = np.linalg.norm(point - evader, axis=1) / ratio
        pursuer_time = np.linalg.norm(point[:, None] - pursuers[None], axis=-1).min(axis=1)
        inside &= evader_time < pursuer_time
    return inside.sum() * cell * cell


def held_area(evader, pursuers, ratio, extent, owner, bound, k):
    """The area over ``k`` rays with each ray's owner (k,) and whether it bounds it (k,) held."""
    u = directions(k)
    reach = reach_of(evader, extent, 100.0, u)
    r = crossing(evader, pursuers, ratio, u)[owner, np.arange(k)]
    return np.pi / k * np.sum(np.where(bound, np.minimum(r, reach), reach) ** 2)


@pytest.mark.parametrize("ratio", [0.7, 1.0, 1.2, 1.5])
def test_the_dominance_area_is_the_brute_force_area_and_its_gradient_the_finite_difference(ratio):
    """The area against the brute-force grid over 2,000 rays, and the gradient against central
    differences of the area with each ray's owner held (at ``alpha <= 1`` the area itself: no ray
    changes hands under a 1 mm step but the few at the circles' meeting points). Mutants shown to
    fail here: the slope's denominator with ``1 - alpha^2`` for ``1 - 1/alpha^2``, the ``r_k`` weight
    left out, and the walls not cutting the rays (the area)."""
    rng = np.random.default_rng(int(ratio * 10) + 1)
    extent = np.array([40.0, 30.0])
    evader = rng.uniform(5, 25, 2)
    pursuers = rng.uniform(0, 40, (3, 2)) * [1.0, 0.75]
    area, grad = dominance_area(evader, pursuers, ratio, extent, 100.0, k=2000)
    assert area == pytest.approx(brute_area(evader, pursuers, ratio, extent), rel=0.02)
    r = crossing(evader, pursuers, ratio, directions(2000))
    owner = np.argmin(r, axis=0)
    bound = r[owner, np.arange(2000)] < reach_of(evader, extent, 100.0, directions(2000))
    assert bound.any()
    fd = np.zeros_like(pursuers)
    for i in range(len(pursuers)):
        for a in range(2):
            step = np.zeros_like(pursuers)
            step[i, a] = 1e-3
            fd[i, a] = (held_area(evader, pursuers + step, ratio, extent, owner, bound, 2000)
                        - held_area(evader, pursuers - step, ratio, extent, owner, bound, 2000)) / 2e-3
            if ratio <= 1.0:  # nothing is held: the area's own difference
                whole = (dominance_area(evader, pursuers + step, ratio, extent, 100.0, k=2000)[0]
                         - dominance_area(evader, pursuers - step, ratio, extent, 100.0, k=2000)[0]) / 2e-3
                assert whole == pytest.approx(fd[i, a], rel=0.01, abs=0.05)
    assert grad == pytest.approx(fd, rel=2e-3, abs=1e-3)  # a ray at a tangent has a steep crossing


def test_reach_is_the_distance_to_the_walls_or_the_horizon():
    u = directions(4)  # +x, +y, -x, -y
    assert reach_of(np.array([10.0, 5.0]), np.array([40.0, 30.0]), 100.0, u) == pytest.approx([30, 25, 10, 5])
    assert reach_of(np.array([10.0, 5.0]), np.array([40.0, 30.0]), 12.0, u) == pytest.approx([12, 12, 10, 5])
    assert reach_of(np.array([10.0, 5.0]), None, 70.0, u) == pytest.approx([70] * 4)


def test_a_ray_along_the_bisector_or_a_pursuer_on_the_evader_raise_no_numpy_warning():
    """``b = 0`` exactly (a ray perpendicular to the pursuer's direction, ratio 1) and ``|d| = 0``:
    the division and the 0/0 are silenced on purpose; those rays are open."""
    with np.errstate(all="warn"), warnings.catch_warnings():
        warnings.simplefilter("error")
        radius, _ = dominance(np.zeros(2), np.array([[0.0, 1.0]]), 1.0, 4)
        assert np.isinf(radius[0]) and radius[1] == pytest.approx(0.5)
        assert np.isinf(dominance(np.zeros(2), np.zeros((1, 2)), 1.0, 4)[0]).all()


@pytest.mark.parametrize("ratio", [0.8, 1.5])
def test_a_pursuer_on_the_evader_has_no_crossing_at_a_positive_distance(ratio):
    """Unequal speeds, ``d = 0``: both roots of the quadratic are 0, and the crossing is the least
    ``r > 0``, so none (killed mutant: ``candidates >= 0``, which gives a region of radius 0)."""
    with np.errstate(all="raise"):
        assert np.isinf(crossing(np.zeros(2), np.zeros((1, 2)), ratio, directions(8))).all()


def test_assigned_pursuers_are_never_moved_even_to_evader_0():
    """Pursuer 0 chases evader 0 but owns most of evader 1's boundary: it is not free, so it stays."""
    evaders = np.array([[50.0, 50.0], [80.0, 50.0]])
    pursuers = np.array([[75.0, 50.0], [45.0, 50.0]])
    assert allocate_helpers(evaders, pursuers, np.array([0, 1]), ratio=0.8).tolist() == [0, 1]
