"""GOSPA and OSPA against Stone Soup's metric generators, and on a brute-force oracle."""

import datetime
import itertools

import numpy as np
import pytest
from stonesoup.metricgenerator.ospametric import GOSPAMetric, OSPAMetric
from stonesoup.types.array import StateVector
from stonesoup.types.state import State

from pegsn.tracking.metrics import gospa, ospa

_T0 = datetime.datetime(2005, 4, 18)


def _states(points):
    return [State(StateVector(list(p)), timestamp=_T0) for p in points]


def _random_sets(seed):
    rng = np.random.default_rng(seed)
    for _ in range(120):
        m, n = rng.integers(0, 6, size=2)
        yield rng.uniform(0, 30, (m, 2)), rng.uniform(0, 30, (n, 2))


@pytest.mark.parametrize("p", [1.0, 2.0, 3.0])
def test_gospa_matches_stone_soup(p):
    c = 10.0
    oracle = GOSPAMetric(c=c, p=p)
    for truth, est in _random_sets(int(p)):
        if len(truth) == len(est) == 0:
            continue  # Stone Soup needs a state to read a timestamp from
        want = oracle.compute_gospa_metric(_states(est), _states(truth))[0].value
        got = gospa(truth, est, c, p)
        for key in ("distance", "localisation", "missed", "false"):
            assert got[key] == pytest.approx(want[key], rel=1e-9, abs=1e-9), (key, truth, est)


@pytest.mark.parametrize("p", [1.0, 2.0])
def test_ospa_matches_stone_soup_and_brute_force(p):
    """Stone Soup's OSPA solves the assignment on min(d, c), not on min(d, c)^p: the same
    optimum for p = 1, but for p > 1 it can miss the minimum and read high. So: equal for
    p = 1; for p > 1 equal to a brute-force minimum and never above Stone Soup."""
    c = 10.0
    oracle = OSPAMetric(c=c, p=p)
    for truth, est in _random_sets(10 + int(p)):
        if len(truth) == len(est) == 0:
            continue
        want = oracle.compute_OSPA_distance(_states(est), _states(truth)).value
        got = ospa(truth, est, c, p)
        if p == 1:
            assert got == pytest.approx(want, rel=1e-9, abs=1e-12)
        else:
            assert got <= want + 1e-12
            size = max(len(truth), len(est))
            assert got == pytest.approx((_gospa_brute_force(truth, est, c, p, 1.0) ** p / size) ** (1 / p))


def test_empty_sets():
    none, three = np.zeros((0, 2)), np.arange(6.0).reshape(3, 2)
    assert ospa(none, none, 5.0, 2.0) == 0.0
    assert ospa(none, three, 5.0, 2.0) == 5.0
    assert gospa(none, none, 5.0, 2.0) == {"distance": 0.0, "localisation": 0.0, "missed": 0.0, "false": 0.0}
    assert gospa(three, none, 5.0, 2.0)["missed"] == 3 * 25 / 2
    assert gospa(none, three, 5.0, 2.0)["false"] == 3 * 25 / 2


def _gospa_brute_force(truth, est, c, p, alpha):
    best = np.inf
    m, n = len(truth), len(est)
    for k in range(min(m, n) + 1):
        for rows in itertools.combinations(range(m), k):
            for cols in itertools.permutations(range(n), k):
                d = np.linalg.norm(truth[list(rows)] - est[list(cols)], axis=1) if k else np.zeros(0)
                best = min(best, np.sum(np.minimum(d, c) ** p) + c**p / alpha * (m + n - 2 * k))
    return best ** (1 / p)


@pytest.mark.parametrize("alpha", [0.5, 1.0, 2.0])
def test_gospa_matches_brute_force_for_any_alpha(alpha):
    rng = np.random.default_rng(7)
    for _ in range(40):
        truth, est = rng.uniform(0, 20, (rng.integers(0, 4), 2)), rng.uniform(0, 20, (rng.integers(0, 4), 2))
        got = gospa(truth, est, 8.0, 2.0, alpha)
        assert got["distance"] == pytest.approx(_gospa_brute_force(truth, est, 8.0, 2.0, alpha))
        total = got["localisation"] + got["missed"] + got["false"]
        assert got["distance"] == pytest.approx(total**0.5)


def test_gospa_swaps_missed_and_false_when_sets_swap():
    rng = np.random.default_rng(8)
    truth, est = rng.uniform(0, 20, (4, 2)), rng.uniform(0, 20, (2, 2))
    a, b = gospa(truth, est, 6.0, 1.0), gospa(est, truth, 6.0, 1.0)
    assert a["distance"] == pytest.approx(b["distance"])
    assert (a["missed"], a["false"]) == pytest.approx((b["false"], b["missed"]))


def test_bad_parameters_are_rejected():
    with pytest.raises(ValueError):
        gospa(np.zeros((1, 2)), np.zeros((1, 2)), 1.0, 2.0, alpha=3.0)
    with pytest.raises(ValueError):
        ospa(np.zeros((1, 2)), np.zeros((1, 2)), 0.0, 2.0)


@pytest.mark.parametrize("alpha", [0.0, -1.0, 2.0001])
def test_alpha_outside_0_2_is_refused_by_name(alpha):
    """Killed mutants (mutmut): ``0 < alpha`` made ``0 <= alpha``, and the message dropped."""
    with pytest.raises(ValueError, match=r"alpha must be in \(0, 2\]"):
        gospa(np.zeros((1, 2)), np.zeros((1, 2)), 1.0, 2.0, alpha=alpha)


@pytest.mark.parametrize("c, p", [(0.0, 2.0), (-1.0, 1.0), (1.0, 0.5), (1.0, np.inf)])
def test_cut_off_and_order_outside_their_ranges_are_refused(c, p):
    """c > 0 and 1 <= p < inf (p = inf is refused, not silently taken). Killed mutants: ``p < inf``
    made ``p <= inf``, and the message dropped."""
    with pytest.raises(ValueError, match="need c > 0 and 1 <= p < inf"):
        ospa(np.zeros((1, 2)), np.zeros((1, 2)), c, p)


def test_a_cut_off_below_one_metre_is_allowed():
    """Any c > 0 works (killed mutant: ``c <= 0`` made ``c <= 1``): one pair 3 m apart at c = 0.5
    costs the cut-off, a miss and a false at alpha = 2 (0.5^2 / 2 each)."""
    out = gospa(np.zeros((1, 2)), np.array([[3.0, 0.0]]), 0.5, 2.0)
    assert out["distance"] == pytest.approx(0.5) and out["missed"] == out["false"] == pytest.approx(0.125)
    assert ospa(np.zeros((1, 2)), np.array([[0.3, 0.4]]), 0.75, 1.0) == pytest.approx(0.5)
