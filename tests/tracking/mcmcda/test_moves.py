"""The eight moves of TAC section V-A and the move types' registry (``moves.py``): the chain
restricted to each move pair, and to every move together, against the exact posterior by
enumeration (the exactness test of ``mcmcda_enumeration``; its power against planted bugs:
``test_mutants.py``), also with continuing tracks; and the partner searches of the switch (with
the exchange's, whose partner counts are the switch's) and the merge's pairs against their
all-pairs definitions."""

import itertools

import numpy as np
import pytest
# the windows MERGE_WINDOWS names are looked up in this module's globals (HEAD only there)
from mcmcda_enumeration import (CONTINUING, CONTINUING_CROSSING, CONTINUING_EXTEND, CONTINUING_SPLIT,
                                CROSSING, EXTEND, HEAD, PAIR_MODEL, SMALL, SPLIT_MERGE, STAGGERED, THREE_LANES,
                                _component, _hypotheses, _rows, _valid, assert_keeps_posterior, kernel_window)

from pegsn.tracking.mcmcda import (BIRTH, DEATH, EXCHANGE, EXTENSION, MERGE, REDUCTION, SPLIT, SWITCH, UPDATE,
                                   make_prior, reachable)
from pegsn.tracking.mcmcda.moves import N_MOVES

PAIRS = {
    "birth-death": (PAIR_MODEL, SMALL, (BIRTH, DEATH)),
    "split-merge": (PAIR_MODEL, SPLIT_MERGE, (SPLIT, MERGE)),
    "extension-reduction": (PAIR_MODEL, EXTEND, (EXTENSION, REDUCTION)),
    "update": (PAIR_MODEL, EXTEND, (UPDATE,)),
    "switch": (PAIR_MODEL, CROSSING, (SWITCH,)),
    "switch-three": (PAIR_MODEL, THREE_LANES, (SWITCH,)),
    "all": (PAIR_MODEL, SMALL, tuple(range(N_MOVES))),
}


@pytest.mark.parametrize("pair", PAIRS)
def test_each_move_pair_keeps_the_exact_posterior(pair):
    """See the module docstring (:func:`assert_keeps_posterior`); no pooling."""
    assert_keeps_posterior(pair, *PAIRS[pair], min_cells=11)


PRIOR_CASES = {"all-continuing": (PAIR_MODEL, CONTINUING, tuple(range(N_MOVES)), None),
               "all-continuing-incomplete": (PAIR_MODEL, CONTINUING, tuple(range(N_MOVES)), [1.0, 1.0, 1.0, 0.6]),
               "split-merge-continuing": (PAIR_MODEL, CONTINUING_SPLIT, (SPLIT, MERGE), None),
               "extension-reduction-continuing": (PAIR_MODEL, CONTINUING_EXTEND, (EXTENSION, REDUCTION), None),
               "update-continuing": (PAIR_MODEL, CONTINUING_EXTEND, (UPDATE,), None),
               "switch-continuing": (PAIR_MODEL, CONTINUING_CROSSING, (SWITCH,), None)}


@pytest.mark.parametrize("case", PRIOR_CASES)
def test_the_chain_keeps_the_posterior_with_continuing_tracks(case):
    """The stationarity test with tracks entering the window from before it (their anchors'
    rules: never freed, always first, alone a valid track), also with scans in transit."""
    assert_keeps_posterior(case, *PRIOR_CASES[case])


def _owner(rows, n):
    """(n,) the slot of each report in ``rows`` (K, T), -1 where none holds it (the chain's ``owner``)."""
    owner = -np.ones(n, dtype=np.int64)
    for k, row in enumerate(rows):
        owner[row[row >= 0]] = k
    return owner


def test_the_three_lane_moves_change_the_partner_counts():
    """Why the three-lane windows test the partner counts n_a, n_b of the exchange and the switch
    (1 / n_a + 1 / n_b, both routes) and the crossing ones do not: an error in the counts of the
    same form forward and back (``2 / n_b``, the partner's partners only) cancels in every move
    that leaves (n_a, n_b) as they were, as every exchange and switch does in the crossing
    windows; here most moves change them (the middle track, holding an outer lane's report, can
    no longer exchange with the other outer lane)."""
    from pegsn.tracking.mcmcda.moves import _partners, _swap
    from pegsn.tracking.mcmcda.single_scan import _exchange_partners

    pos, scans, start = THREE_LANES
    m, w, n_obs = kernel_window(pos, scans)
    found = np.empty(len(start), dtype=np.int64)
    for move, found_by in ((EXCHANGE, _exchange_partners), (SWITCH, _partners)):
        def partners(m, w, rows, ntr, a, t, out, found_by=found_by):
            return found_by(m, w, rows, ntr, _owner(rows, len(scans)), a, t, out)

        routes = changed = 0
        for hyp in _component(PAIR_MODEL, pos, scans, start, (move,), n_obs):
            rows = _rows(hyp, scans, w.T)
            for a, t in itertools.product(range(len(rows)), range(w.T - (move == SWITCH))):
                for b in found[:partners(m, w, rows, len(rows), a, t, found)].copy():
                    new = rows.copy()
                    if move == EXCHANGE:
                        new[[a, b], t] = rows[[b, a], t]
                    else:
                        _swap(m, w, rows[a], rows[b], t, new[a], new[b])
                    counts = [partners(m, w, x, len(rows), k, t, found) for x in (rows, new) for k in (a, b)]
                    routes += 1
                    changed += counts[:2] != counts[2:]
        assert changed > routes / 2 > 50, (move, changed, routes)


def _switchable(m, w, rows, a, b, c):
    """The all-pairs reference of the switch's partner test: whether exchanging the parts of rows ``a``
    and ``b`` of ``rows`` after scan ``c`` gives two valid tracks other than the pair itself
    (:func:`~pegsn.tracking.mcmcda.moves._switchable_ends` on the two rows' ends)."""
    from pegsn.tracking.mcmcda.moves import _ends, _switchable_ends

    return _switchable_ends(w.pos, w.scans, w.prior.n_obs, m.v_bar, m.d_bar, _ends(rows, a, c), _ends(rows, b, c))


def test_the_partners_are_every_track_that_can_exchange():
    """``_partners`` (switch) and ``_exchange_partners`` test only the owners of the reports near
    the cut or scan (in the neighbourhoods of track a's reports next to it, or of its report
    there): on every hypothesis each move connects in the crossing, three-lane and staggered
    windows (with and without a continuing track), for every track and scan, they find exactly the tracks that
    their test accepts among all of them (``_switchable``; ``_fits`` both ways), in slot order."""
    from pegsn.tracking.mcmcda.moves import _partners
    from pegsn.tracking.mcmcda.single_scan import _exchange_partners, _fits

    def exchangeable(m, w, rows, a, b, t):
        y, z = rows[a, t], rows[b, t]
        fits = (w.pos, w.scans, w.prior.n_obs, m.v_bar, m.d_bar, rows)
        return z != y and _fits(*fits, a, t, z) and _fits(*fits, b, t, y)

    checked = {SWITCH: 0, EXCHANGE: 0}
    for (pos, scans, start, *prior) in (CROSSING, THREE_LANES, STAGGERED, CONTINUING_CROSSING):
        m, w, n_obs = kernel_window(pos, scans, prior[0] if prior else None)
        for move, partners, test in ((SWITCH, _partners, _switchable), (EXCHANGE, _exchange_partners, exchangeable)):
            for hyp in _component(PAIR_MODEL, pos, scans, start, (move,), n_obs):
                rows = _rows(hyp, scans, w.T)
                owner, found = _owner(rows, len(scans)), np.empty(len(rows), dtype=np.int64)
                for a, t in itertools.product(range(len(rows)), range(w.T - (move == SWITCH))):
                    every = [b for b in range(len(rows)) if b != a and test(m, w, rows, a, b, t)]
                    assert found[:partners(m, w, rows, len(rows), owner, a, t, found)].tolist() == every
                    checked[move] += len(every)
    assert min(checked.values()) > 100, checked


#: the enumerated windows whose every hypothesis the merge's pairs are checked on (THREE_LANES,
#: 125,764 hypotheses, is left out for time); CROSSING and STAGGERED have gaps of two scans
MERGE_WINDOWS = ("SMALL", "EXTEND", "HEAD", "CROSSING", "STAGGERED", "SPLIT_MERGE", "CONTINUING", "CONTINUING_EXTEND",
                 "CONTINUING_CROSSING", "CONTINUING_SPLIT")


def test_the_mergeable_pairs_are_every_pair_that_can_join():
    """``_mergeable`` looks for the b of each track a only among the owners of the reports in the
    neighbourhoods L(y, d), d = 1..d_bar, of a's last report y: on every valid hypothesis of the
    enumerated windows (:data:`MERGE_WINDOWS`, with and without continuing tracks), its ordered
    pairs, in slot order, are exactly those of the all-pairs definition (b's first report
    reachable from a's last, the joined track valid, b not led by an anchor). Looking only at
    d = 1 (``range(1)`` for ``range(m.d_bar)``, a mutant run by hand on 2026-12-16) fails it on
    the windows with gaps (first on EXTEND's ((0, 1), (3, 4)), a join across a scan)."""
    from pegsn.tracking.mcmcda.moves import _mergeable

    checked = gapped = 0
    for name in MERGE_WINDOWS:
        pos, scans, _, *prior = globals()[name]
        m, w, n_obs = kernel_window(pos, scans, prior[0] if prior else None)
        for hyp in _hypotheses(PAIR_MODEL, pos, scans, n_obs):
            rows, tracks = _rows(hyp, scans, w.T), list(hyp)
            owner = _owner(rows, len(scans))
            every = [(a, b) for a, b in itertools.permutations(range(len(tracks)), 2)
                     if tracks[b][0] < n_obs and reachable(PAIR_MODEL, pos, scans, tracks[a][-1], tracks[b][0])
                     and _valid(PAIR_MODEL, pos, scans, tracks[a] + tracks[b], n_obs)]
            M = _mergeable(m, w, rows, len(rows), owner, -1)[0]
            assert [_mergeable(m, w, rows, len(rows), owner, k)[1:] for k in range(M)] == every, (name, hyp)
            checked += len(every)
            gapped += sum(scans[tracks[b][0]] - scans[tracks[a][-1]] > 1 for a, b in every)
    assert checked > 1000 and gapped > 100, (checked, gapped)


def test_the_switch_partner_test_agrees_with_building_the_rows():
    """``_switchable`` (the switch's partner test, which does not build the rows) says exactly what
    ``_swap`` and ``_same_pair`` say: on every hypothesis the switch connects in the crossing and
    three-lane windows (with and without a continuing track), for every ordered pair and cut."""
    from pegsn.tracking.mcmcda.moves import _same_pair, _swap

    checked = 0
    for (pos, scans, start, *prior) in (CROSSING, THREE_LANES, CONTINUING_CROSSING):
        m, w, n_obs = kernel_window(pos, scans, prior[0] if prior else None)
        T = w.T
        oa, ob = np.empty(T, dtype=np.int64), np.empty(T, dtype=np.int64)
        for hyp in _component(PAIR_MODEL, pos, scans, start, (SWITCH,), n_obs):
            rows = _rows(hyp, scans, T)
            for a, b in itertools.permutations(range(len(rows)), 2):
                for c in range(T - 1):
                    built = _swap(m, w, rows[a], rows[b], c, oa, ob) and not _same_pair(oa, ob, rows[a], rows[b])
                    assert _switchable(m, w, rows, a, b, c) == built, (hyp, a, b, c)
                    checked += built
    assert checked > 100
