"""The exact bottleneck solver (20) and its tie-breaks, against brute force and scipy's milp."""

from __future__ import annotations

import numpy as np
import pytest
from assignment_oracles import brute_force, check_format, milp_bottleneck, milp_min_sum, random_cost
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays
from scipy.optimize import linear_sum_assignment

from pegsn.assignment import bottleneck, bottleneck_value, greedy, solve_bottleneck
from pegsn.control import time_to_capture_matrix
from pegsn.errors import PegsnError

SHAPES = [(1, 1), (2, 2), (3, 3), (4, 4), (5, 5), (6, 6), (7, 7), (2, 5), (3, 7), (6, 4), (7, 3), (5, 1)]
KINDS = ["uniform", "ties", "inf"]
TIE_BREAKS = ["none", "min-sum", "lexicographic"]


def descending(cost, rows, cols):
    return tuple((-np.sort(-cost[rows, cols])).tolist())


@pytest.mark.parametrize("shape", SHAPES)
@pytest.mark.parametrize("kind", KINDS)
def test_bottleneck_and_tie_breaks_equal_brute_force(shape, kind):
    rng = np.random.default_rng([*shape, KINDS.index(kind)])
    for _ in range(5):
        cost = random_cost(rng, shape, kind)
        best = brute_force(cost)
        for tie_break in TIE_BREAKS:
            rows, cols = bottleneck(cost, tie_break)
            check_format(cost, rows, cols)
            assert bottleneck_value(cost, rows, cols) == best["max"]
            if not np.isfinite(best["max"]):
                continue
            if tie_break == "min-sum":
                assert cost[rows, cols].sum() == pytest.approx(best["min_sum"], rel=1e-12)
            if tie_break == "lexicographic":
                assert descending(cost, rows, cols) == best["lex"]


@pytest.mark.parametrize("shape", [(30, 30), (20, 30), (30, 17)])
def test_bottleneck_and_min_sum_equal_milp_up_to_30x30(shape):
    rng = np.random.default_rng(shape)
    for kind in ("uniform", "ties"):
        cost = random_cost(rng, shape, kind)
        value = bottleneck_value(cost, *bottleneck(cost))
        assert value == pytest.approx(milp_bottleneck(cost), abs=1e-9)
        rows, cols = bottleneck(cost, "min-sum")
        assert cost[rows, cols].sum() == pytest.approx(milp_min_sum(np.where(cost <= value, cost, np.inf)), abs=1e-7)


@pytest.mark.parametrize("shape", [(30, 30), (25, 30)])
def test_lexicographic_equals_milp_with_lexicographic_weights(shape):
    """With L integer levels and at most n <= 30 pairs, weights 31**level make the least sum the
    lexicographic least (the count at a level outweighs every count below it): exact in float."""
    rng = np.random.default_rng(7)
    for levels in (3, 5):
        cost = rng.integers(0, levels, shape).astype(float)
        rows, cols = bottleneck(cost, "lexicographic")
        check_format(cost, rows, cols)
        weights = 31.0 ** cost
        assert weights[rows, cols].sum() == milp_min_sum(weights)


def test_paper_example_bottleneck_beats_greedy():
    cost = np.array([[1.0, 2.0], [3.0, 4.0]])
    for tie_break in TIE_BREAKS:
        rows, cols = bottleneck(cost, tie_break)
        assert (rows.tolist(), cols.tolist()) == ([0, 1], [1, 0])
        assert bottleneck_value(cost, rows, cols) == 3.0
    assert bottleneck_value(cost, *greedy(cost)) == 4.0


def test_all_unreachable_assignments_use_fewest_inf_pairs():
    inf = np.inf
    cost = np.array([[1.0, inf, inf], [2.0, inf, inf], [inf, 5.0, 3.0]])
    for tie_break in TIE_BREAKS:
        rows, cols = bottleneck(cost, tie_break)
        check_format(cost, rows, cols)
        picked = cost[rows, cols]
        assert np.isinf(picked).sum() == 1  # (2, 0) or (1, 0) must be given up; the rest is finite
        assert picked[np.isfinite(picked)].sum() == 4.0  # 1 + 3, the least finite sum
    assert solve_bottleneck(cost) is None
    assert bottleneck(np.full((2, 3), inf))[0].size == 2


def test_unknown_tie_break_is_a_user_error():
    with pytest.raises(PegsnError, match=r"^tie_break: must be one of none, min-sum, lexicographic, got 'fastest'$"):
        bottleneck(np.ones((2, 2)), "fastest")


@pytest.mark.parametrize("seed", range(3))
def test_large_time_to_capture_matrices_match_the_threshold_definition(seed):
    """On 300 x 300 and 200 x 350 time-to-capture matrices (the layered case of errata 7): a
    complete matching exists within the value and none strictly below it (checked by scipy's
    min-sum solver on the 0/1 matrix), and greedy and min-sum are no better."""
    rng = np.random.default_rng(seed)
    for p, e in ((300, 300), (200, 350)):
        pursuers = np.c_[rng.uniform(0, 100, (p, 2)), np.zeros((p, 2))]
        evaders = np.c_[rng.uniform(0, 100, (e, 2)), rng.uniform(-1, 1, (e, 2))]
        cost = time_to_capture_matrix(pursuers, evaders, np.zeros(e), 0.0, 0.5)
        rows, cols = bottleneck(cost)
        check_format(cost, rows, cols)
        value = bottleneck_value(cost, rows, cols)
        below = (cost >= value).astype(float)
        r, c = linear_sum_assignment(below)
        assert below[r, c].sum() == 1  # exactly one pair must reach the bottleneck value
        assert value <= bottleneck_value(cost, *greedy(cost))
        assert value <= bottleneck_value(cost, *linear_sum_assignment(cost))


entries = st.floats(0, 20, allow_nan=False).map(lambda x: round(x, 1))  # rounded: many ties
shapes = st.tuples(st.integers(1, 6), st.integers(1, 6))
costs = shapes.flatmap(lambda shape: arrays(np.float64, shape, elements=entries))


@settings(max_examples=60, deadline=None)
@given(cost=costs, seed=st.integers(0, 2**32 - 1))
def test_optima_invariant_under_row_and_column_permutations(cost, seed):
    """Bottleneck value, least sum among min-max and the lexicographic vector do not depend on
    the order of pursuers or evaders, nor on transposing."""
    rng = np.random.default_rng(seed)
    shuffled = cost[rng.permutation(cost.shape[0])][:, rng.permutation(cost.shape[1])]
    for variant in (shuffled, cost.T):
        assert bottleneck_value(variant, *bottleneck(variant)) == bottleneck_value(cost, *bottleneck(cost))
        assert variant[bottleneck(variant, "min-sum")].sum() == pytest.approx(cost[bottleneck(cost, "min-sum")].sum())
        assert descending(variant, *bottleneck(variant, "lexicographic")) == descending(cost, *bottleneck(cost, "lexicographic"))
        check_format(variant, *bottleneck(variant, "lexicographic"))
