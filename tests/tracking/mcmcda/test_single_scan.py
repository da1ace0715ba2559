"""Our two moves that change one scan of a track (``single_scan.py``: the exchange and the
replacement): the chain restricted to each against the exact posterior by enumeration (the
exactness test of ``mcmcda_enumeration``; its power against planted bugs: ``test_mutants.py``),
on the crossing, three-lane and ``HEAD`` windows and with a continuing track. The exchange's
partner search is tested with the switch's (``test_moves.py``)."""

import numpy as np
import pytest
from mcmcda_enumeration import (CONTINUING_CROSSING, CONTINUING_EXTEND, CROSSING, EXTEND, HEAD, LEAST,
                                PAIR_MODEL, THREE_LANES, _stationarity)

from pegsn.tracking.mcmcda import EXCHANGE, REPLACE

PAIRS = {
    "exchange": (PAIR_MODEL, CROSSING, (EXCHANGE,)),
    "exchange-three": (PAIR_MODEL, THREE_LANES, (EXCHANGE,)),
    "replace": (PAIR_MODEL, EXTEND, (REPLACE,)),
    "replace-head": (PAIR_MODEL, HEAD, (REPLACE,)),
}


@pytest.mark.parametrize("pair", PAIRS)
def test_each_move_pair_keeps_the_exact_posterior(pair):
    """See the module docstring; every cell expects at least 20 counts (:data:`LEAST`), no pooling."""
    model, (pos, scans, start), moves = PAIRS[pair]
    p_value, cells, n, least = _stationarity(model, pos, scans, start, moves, least=LEAST.get(pair, 20))
    assert cells >= 11 and least >= 20
    assert p_value > 1e-3, (pair, p_value, cells, n)


PRIOR_CASES = {"exchange-continuing": (PAIR_MODEL, CONTINUING_CROSSING, (EXCHANGE,), None),
               "replace-continuing": (PAIR_MODEL, CONTINUING_EXTEND, (REPLACE,), None)}


@pytest.mark.parametrize("case", PRIOR_CASES)
def test_the_chain_keeps_the_posterior_with_continuing_tracks(case):
    """The stationarity test with tracks entering the window from before it (their anchors'
    rules: never freed, always first, alone a valid track), also with scans in transit."""
    model, (pos, scans, start, prior), moves, arrived = PRIOR_CASES[case]
    p_value, cells, n, least = _stationarity(model, pos, scans, start, moves, prior=prior,
                                             arrived=None if arrived is None else np.array(arrived))
    assert cells >= 8 and least >= 20, (cells, n)
    assert p_value > 1e-3, (case, p_value, cells, n)
