"""Our two moves that change one scan of a track (``single_scan.py``: the exchange and the
replacement): the chain restricted to each against the exact posterior by enumeration (the
exactness test of ``mcmcda_enumeration``; its power against planted bugs: ``test_mutants.py``),
on the crossing, three-lane and ``HEAD`` windows and with a continuing track. The exchange's
partner search is tested with the switch's (``test_moves.py``)."""

import pytest
from mcmcda_enumeration import (CONTINUING_CROSSING, CONTINUING_EXTEND, CROSSING, EXTEND, HEAD, PAIR_MODEL,
                                THREE_LANES, assert_keeps_posterior)

from pegsn.tracking.mcmcda import EXCHANGE, REPLACE

PAIRS = {
    "exchange": (PAIR_MODEL, CROSSING, (EXCHANGE,)),
    "exchange-three": (PAIR_MODEL, THREE_LANES, (EXCHANGE,)),
    "replace": (PAIR_MODEL, EXTEND, (REPLACE,)),
    "replace-head": (PAIR_MODEL, HEAD, (REPLACE,)),
}


@pytest.mark.parametrize("pair", PAIRS)
def test_each_move_pair_keeps_the_exact_posterior(pair):
    """See the module docstring (:func:`assert_keeps_posterior`); no pooling."""
    assert_keeps_posterior(pair, *PAIRS[pair], min_cells=11)


PRIOR_CASES = {"exchange-continuing": (PAIR_MODEL, CONTINUING_CROSSING, (EXCHANGE,), None),
               "replace-continuing": (PAIR_MODEL, CONTINUING_EXTEND, (REPLACE,), None)}


@pytest.mark.parametrize("case", PRIOR_CASES)
def test_the_chain_keeps_the_posterior_with_continuing_tracks(case):
    """The stationarity test with tracks entering the window from before it (their anchors'
    rules: never freed, always first, alone a valid track), also with scans in transit."""
    assert_keeps_posterior(case, *PRIOR_CASES[case])
