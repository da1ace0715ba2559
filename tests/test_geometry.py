"""Shared geometry: the radius pairs against a brute force over all pairs."""

import numpy as np
import pytest

from pegsn.geometry import ALL_PAIRS, cross_pairs, pairs_within, separations


def test_pairs_within_match_the_brute_force_in_both_directions():
    points = np.random.default_rng(3).uniform(0, 20, size=(60, 2))
    i, j = pairs_within(points, 4.0)
    distance = np.linalg.norm(points[:, None] - points[None], axis=-1)
    expected = {(a, b) for a, b in zip(*np.nonzero(distance <= 4.0)) if a != b}
    assert set(zip(i.tolist(), j.tolist())) == expected and len(i) == len(expected)


def test_fewer_than_two_points_have_no_pairs():
    for points in (np.zeros((0, 2)), np.ones((1, 2))):
        i, j = pairs_within(points, 1.0)
        assert len(i) == len(j) == 0 and i.dtype.kind == "i"


@pytest.mark.parametrize("n", [40, 80])
def test_separations_and_cross_pairs_are_the_pairwise_values_to_the_bit(n):
    """Against ``pdist``/``cdist`` over all pairs, every pair measured (40 points, 40 x 20 across) and
    from a k-d tree (80, 80 x 80), on random points and on a 0.5 m lattice where pairs sit exactly at the radius (the bound is
    inclusive) and points coincide. The tree's own distances differ from ``pdist`` in the last place
    for about 8% of pairs; these must not. The smallest separation is checked with and without a pair
    inside the radius (the tree path bounds it by the nearest neighbours in the second case)."""
    from scipy.spatial.distance import cdist, pdist

    rng = np.random.default_rng(4)
    side = n / 4
    k = n // 2 if n == 40 else n  # 40 x 20 points: every pair measured; 80 x 80: the tree
    for points, others in ((rng.uniform(0, side, (n, 2)), rng.uniform(0, side, (k, 2))),
                           (rng.integers(0, int(side), (n, 2)) * 0.5, rng.integers(0, int(side), (k, 2)) * 0.5)):
        gap = pdist(points)
        i, j = np.triu_indices(n, 1)
        for radius in (2.0, 0.5 * gap.min()):
            pairs, found, nearest = separations(points, radius)
            assert pairs.tolist() == np.column_stack([i, j])[gap <= radius].tolist()
            assert np.array_equal(found, gap[gap <= radius]) and nearest == gap.min()
        cross = cdist(points, others)
        a, b, found = cross_pairs(points, others, 2.0)
        assert set(zip(a.tolist(), b.tolist())) == set(zip(*np.nonzero(cross <= 2.0)))
        assert len(a) == np.count_nonzero(cross <= 2.0) and np.array_equal(found, cross[a, b])
    assert (n * (n - 1) // 2 <= ALL_PAIRS and n * k <= ALL_PAIRS) or n * (n - 1) // 2 > ALL_PAIRS
    assert separations(np.ones((1, 2)), 1.0)[2] == np.inf and len(cross_pairs(np.zeros((0, 2)), points, 1.0)[0]) == 0


def test_a_pair_exactly_at_the_radius_is_found_whatever_the_tree_rounds():
    """The radius set to the exact distance of one pair, for 300 pairs of random points (the k-d tree
    path): that pair and every pair as close are found. Without ``SLACK`` the tree, whose rounding
    differs from ``pdist``'s, misses such pairs (tried: 300 radii, the mutant ``SLACK = 0`` fails)."""
    from scipy.spatial.distance import cdist, pdist

    rng = np.random.default_rng(5)
    points, others = rng.uniform(0, 1000, (80, 2)), rng.uniform(0, 1000, (80, 2))
    gap, cross = pdist(points), cdist(points, others)
    for radius in rng.choice(gap, 150):
        assert len(separations(points, radius)[1]) == np.count_nonzero(gap <= radius)
    for radius in rng.choice(cross.ravel(), 150):
        assert len(cross_pairs(points, others, radius)[2]) == np.count_nonzero(cross <= radius)
