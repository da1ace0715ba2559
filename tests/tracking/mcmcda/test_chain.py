"""The Metropolis-Hastings loop over a window (``chain.py``): the chain of pi^beta against the
exact pi^2 and the chain with scans in transit, against the exact posterior by enumeration (the
exactness test of ``mcmcda_enumeration``; its power against planted bugs: ``test_mutants.py``);
and the same seed giving the same chain, whose MAP is the truth on a clear scene."""

import dataclasses

import numpy as np
import pytest
from mcmcda_enumeration import PAIR_MODEL, SMALL, SPLIT_MERGE, assert_keeps_posterior

from pegsn.tracking.mcmcda import MERGE, SPLIT, MCMCDAModel, log_posterior, run_chain
from pegsn.tracking.mcmcda.moves import N_MOVES

PAIRS = {
    # the chain of pi^beta (:class:`MCMCDAModel` ``beta``) against the exact pi^2
    "split-merge-beta-2": (dataclasses.replace(PAIR_MODEL, beta=2.0), SPLIT_MERGE, (SPLIT, MERGE)),
}


@pytest.mark.parametrize("pair", PAIRS)
def test_each_move_pair_keeps_the_exact_posterior(pair):
    """See the module docstring (:func:`assert_keeps_posterior`); no pooling."""
    assert_keeps_posterior(pair, *PAIRS[pair], min_cells=11)


#: the window's last scans still partly in transit (share of their reports arrived)
INCOMPLETE = {"all-incomplete": (PAIR_MODEL, SMALL, tuple(range(N_MOVES)), [1.0, 0.6, 0.2]),
              "split-merge-incomplete": (PAIR_MODEL, SPLIT_MERGE, (SPLIT, MERGE), [1.0, 1.0, 1.0, 0.9, 0.5, 0.1])}


@pytest.mark.parametrize("case", INCOMPLETE)
def test_the_chain_keeps_the_posterior_with_scans_in_transit(case):
    """The test above on eq. (9) with the late-report terms (:meth:`MCMCDAModel.late_terms`)."""
    assert_keeps_posterior(case, *INCOMPLETE[case], min_cells=15)


def test_same_seed_same_result_and_valid_map():
    rng = np.random.default_rng(3)
    truth = np.array([[10.0, 10.0, 1.0, 0.5], [40.0, 20.0, -0.5, 1.0]])
    pos, scans = [], []
    for t in range(8):
        for x in truth:
            pos.append(x[:2] + t * x[2:] + rng.normal(0, 0.5, 2))
            scans.append(t)
        pos.append(rng.uniform(0, 50, 2))
        scans.append(t)
    pos, scans = np.array(pos), np.array(scans)
    model = MCMCDAModel(r_std=0.5, v0_std=1.5, v_bar=3.0, false_alarm_density=1 / 2500, birth_density=1e-4)
    truth_rows = np.array([np.arange(0, 24, 3), np.arange(1, 24, 3)])
    start = truth_rows.copy()
    start[:, 5:] = -1  # the chain must extend both tracks through the clutter
    a = run_chain(model, pos, scans, 8, 5000, np.random.default_rng(1), init=start)
    b = run_chain(model, pos, scans, 8, 5000, np.random.default_rng(1), init=start)
    np.testing.assert_array_equal(a.tracks, b.tracks)
    assert a.log_posterior == pytest.approx(log_posterior(model, pos, scans, 8, a.tracks))
    assert a.log_posterior >= log_posterior(model, pos, scans, 8, truth_rows) - 1e-9
    assert sorted(map(tuple, a.tracks)) == sorted(map(tuple, truth_rows))
