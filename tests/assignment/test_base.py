"""The helpers every assigner shares: the fewest-unreachable fallback against brute force."""

import itertools

import numpy as np
import pytest

from pegsn.assignment.base import fewest_unreachable, min_sum


def brute_force(c):
    """(inf pairs, finite sum) of the best assignment: fewest inf pairs, then least finite sum."""
    n_p, n_e = c.shape
    best = None
    for cols in itertools.permutations(range(n_e), min(n_p, n_e)) if n_p <= n_e else []:
        picked = c[np.arange(n_p), list(cols)]
        key = (int(np.isinf(picked).sum()), float(picked[np.isfinite(picked)].sum()))
        best = key if best is None or key < best else best
    return best


@pytest.mark.parametrize("scale", [0.01, 1.0, 100.0])
def test_fewest_unreachable_takes_the_fewest_inf_pairs_then_the_least_finite_sum(scale):
    """Small costs (sum under 2) kill a big-M weight that is too small (span - 1), large spreads
    one that is halved; the oracle is every permutation."""
    rng = np.random.default_rng(int(scale * 100))
    for _ in range(40):
        shape = (int(rng.integers(2, 5)), 0)
        shape = (shape[0], shape[0] + int(rng.integers(0, 2)))
        c = rng.lognormal(0.0, 2.0, shape) * scale
        c[rng.random(shape) < 0.45] = np.inf
        rows, cols = fewest_unreachable(c)
        picked = c[rows, cols]
        got = (int(np.isinf(picked).sum()), float(picked[np.isfinite(picked)].sum()))
        want = brute_force(c)
        assert got[0] == want[0] and got[1] == pytest.approx(want[1], rel=1e-9)


@pytest.mark.parametrize("bad", [np.nan, -np.inf])
def test_a_nan_or_minus_inf_cost_is_refused_in_the_documented_line(bad):
    from pegsn.assignment.base import cost_matrix
    from pegsn.errors import PegsnError

    with pytest.raises(PegsnError) as caught:
        cost_matrix([[1.0, bad]])
    assert str(caught.value) == "cost: entries must be finite or +inf (unreachable), got NaN or -inf"


def test_min_sum_falls_back_to_the_fewest_unreachable_pairs_when_no_complete_assignment_is_finite():
    """Pursuer 0 reaches nobody: scipy refuses the matrix as infeasible, and min_sum returns the
    assignment with one inf pair and the least finite sum (pursuer 1 on evader 0, 1 s), as every
    permutation says (killed mutant: the fallback called without the matrix)."""
    c = np.array([[np.inf, np.inf], [1.0, 2.0]])
    rows, cols = min_sum(c)
    picked = c[rows, cols]
    assert rows.tolist() == [0, 1] and cols.tolist() == [1, 0]
    assert (int(np.isinf(picked).sum()), float(picked[np.isfinite(picked)].sum())) == brute_force(c) == (1, 1.0)
