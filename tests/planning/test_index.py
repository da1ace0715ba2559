"""The spatial index over frozen paths: the indexed conflict test gives the brute-force answer, whatever
the cell size, as paths are frozen, released and the table grows."""

import numpy as np
import pytest

from pegsn.planning.index import FrozenIndex
from pegsn.planning.lattice import conflict, search
from pegsn.planning.sequential import first_conflict

S = 40


def random_paths(rng, count, spread):
    """``count`` random walks (count, S, 2) of 0-2 m steps inside a square of side ``spread`` [m]."""
    start = rng.uniform(0, spread, (count, 1, 2))
    steps = rng.normal(0, 1.0, (count, S - 1, 2))
    return np.concatenate([start, start + np.cumsum(steps, axis=1)], axis=1)


@pytest.mark.parametrize("size", [0.3, 3.0, 50.0])
def test_indexed_conflicts_match_the_brute_force_at_any_cell_size(size):
    """Against :func:`first_conflict` over all paths on 300 random queries in a crowd (about a third of
    them conflict, at every index from the first segment on). Filing segments unwidened (``pad = 0``, a
    mutant) misses conflicts here: checked once, it fails."""
    rng = np.random.default_rng(3)
    frozen = random_paths(rng, 30, 40.0)
    until = rng.integers(0, S + 1, 30)
    index = FrozenIndex.of(frozen, until, pad=2.0, size=size)
    hits = 0
    for query in random_paths(rng, 300, 40.0):
        for clearance in (2.0, 1.0):
            expected = first_conflict(query, frozen, clearance, until)
            assert conflict(query, index, clearance) == expected
            hits += expected is not None
    assert 100 < hits < 500


def test_released_rows_do_not_bind_and_freezing_grows_the_table():
    rng = np.random.default_rng(4)
    frozen = random_paths(rng, 60, 20.0)
    index = FrozenIndex(60, S, pad=1.5, size=0.5)  # small cells: many entries, the table grows often
    queries = random_paths(rng, 50, 20.0)
    for o in range(60):
        index.freeze(o, frozen[o], S)
    index.release(7)
    index.release(30)
    until = np.full(60, S)
    until[[7, 30]] = 0
    for query in queries:
        assert conflict(query, index, 1.5) == first_conflict(query, frozen, 1.5, until)
    above = np.where(np.arange(60) < 20, S, 0)
    for query in queries:
        assert conflict(query, index, 1.0, until=above) == first_conflict(query, frozen[:20], 1.0)


def test_a_short_path_rests_at_its_last_sample():
    index = FrozenIndex(1, S, pad=1.0, size=2.0)
    index.freeze(0, np.array([[0.0, 0.0], [1.0, 0.0]]), S)
    np.testing.assert_array_equal(index.paths[0, -1], [1.0, 0.0])
    assert conflict(np.tile([1.5, 0.0], (S, 1)), index, 1.0) == 0


def test_search_gives_the_same_plan_from_arrays_and_from_an_index():
    length = 12
    start, target = np.array([[0.0, 0.0, 0.0, 0.0]]), np.array([[6.0, 0.0, 0.0, 0.0]])
    t = 0.5 * np.arange(length)
    frozen = np.stack([np.column_stack([np.full(length, 3.0), 1.4 * (t - 2.0)]),
                       np.column_stack([np.full(length, 40.0), t])])
    kw = dict(clearance=1.0, u_max=2.0, h=0.5, length=length, budget=10**5, weight=1.0, cell=1e-6)
    plain, found, _ = search(start, target, frozen, None, **kw)
    indexed, found_indexed, _ = search(start, target, FrozenIndex.of(frozen, None, pad=1.0, size=0.7), **kw)
    assert found and found_indexed
    np.testing.assert_array_equal(plain, indexed)
