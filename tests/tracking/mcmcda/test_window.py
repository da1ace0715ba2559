"""The window the chain runs on (``window.py``): the neighbourhood tables L(y, t, d) and their
reverse against the definition of TAC section V-A written out over all pairs, and the growing of a
track (birth, extension, update), ``grow_sample``'s draws against ``grow_logprob``'s
probabilities, which sum to one over every tail the window allows (``mcmcda_enumeration._growths``)."""

import itertools

import numpy as np
from mcmcda_enumeration import CROSSING, PAIR_MODEL, STAGGERED, THREE_LANES, _growths, kernel_window
from numba import njit
from scipy import stats

from pegsn.tracking.mcmcda.window import grow_logprob, grow_sample, neighbourhoods


def test_the_neighbourhoods_are_every_pair_within_reach():
    """``neighbourhoods``: report j is in L(y_i, d) (and i in its reverse) exactly when j is d in
    1..d_bar scans after i and within d v_bar of it, each list in report order and -1 padded; on a
    cluttered random window and on pairs exactly at the bound (in) and just past it (out). A strict
    bound (``<`` for ``<=`` in ``model.reachable_ij``, a mutant run by hand on 2026-12-17) fails it."""
    rng = np.random.default_rng(3)
    scans = np.sort(rng.integers(0, 6, 60))
    pos = rng.uniform(0, 12, (60, 2))
    v_bar, d_bar = PAIR_MODEL.v_bar, PAIR_MODEL.d_bar
    edge = np.array([[0.0, 0.0], [v_bar, 0.0], [0.0, 20.0], [2 * v_bar * (1 + 1e-12), 20.0]])
    pos, scans = np.vstack([pos, edge]), np.r_[scans, 0, 1, 0, 2]
    nbr, cnt, back, back_cnt = neighbourhoods(pos, scans, v_bar, d_bar)
    gap = scans[None, :] - scans[:, None]  # [i, j]: scans from i to j
    near = np.linalg.norm(pos[None, :] - pos[:, None], axis=2) <= gap * v_bar
    for i, d in itertools.product(range(len(scans)), range(1, d_bar + 1)):
        after = np.flatnonzero((gap[i] == d) & near[i])
        before = np.flatnonzero((gap[:, i] == d) & near[:, i])
        assert nbr[i, d - 1, :cnt[i, d - 1]].tolist() == after.tolist(), (i, d)
        assert back[i, d - 1, :back_cnt[i, d - 1]].tolist() == before.tolist(), (i, d)
        assert (nbr[i, d - 1, cnt[i, d - 1]:] == -1).all() and (back[i, d - 1, back_cnt[i, d - 1]:] == -1).all()
    assert 60 in back[61, 0] and 62 not in back[63, 1]  # at the bound in, past it out
    assert cnt.sum() == back_cnt.sum() > 200


@njit
def _grown(m, w, owner, last, length, draws, seed):
    """(draws, T) the tails ``grow_sample`` appends to report ``last`` (-1 padded), seeded."""
    np.random.seed(seed)
    out = -np.ones((draws, w.T), dtype=np.int64)
    for k in range(draws):
        grow_sample(m, w, owner, last, length, out[k])
    return out


def test_growing_draws_each_tail_with_the_probability_it_is_scored():
    """From a report of a birth (a track of one report) and of an extension (two), with one lane's
    report already used: ``grow_logprob``'s probabilities of every tail the window allows (every
    chain of unused reports within reach, the empty one too) sum to one, and 20,000 draws of
    ``grow_sample`` fall on them as those probabilities say (chi-square, p > 1e-3). Counting the
    used reports in a neighbourhood's size (``w.cnt`` for ``_free_in`` in ``grow_logprob``) breaks
    the sum; a birth that may stop after one report (``L >= 1`` in ``grow_sample``) draws a tail
    scored impossible; never picking the last unused report of a neighbourhood fails the
    chi-square (mutants run by hand on 2026-12-17)."""
    checked = 0
    for (pos, scans, _), last, length in ((THREE_LANES, 0, 1), (THREE_LANES, 4, 2), (CROSSING, 0, 1),
                                          (STAGGERED, 0, 2)):
        m, w, _ = kernel_window(pos, scans)
        owner = -np.ones(len(scans), dtype=np.int64)
        owner[np.flatnonzero(scans == 2)[-1]] = 0  # used by another track
        free = [j for j in range(len(scans)) if owner[j] < 0 and scans[j] > scans[last]]
        tails = _growths(PAIR_MODEL, pos, scans, last, free)
        buffer = np.zeros(w.T, dtype=np.int64)

        def p(tail):
            buffer[:len(tail)] = tail
            return np.exp(grow_logprob(m, w, owner, last, length, buffer, len(tail), 1))
        probability = np.array([p(tail) for tail in tails])
        np.testing.assert_allclose(probability.sum(), 1.0, rtol=1e-12)
        assert tails[0] == () and (probability[1:] > 0).all(), tails  # a birth stops at once only where nothing is in reach
        drawn = _grown(m, w, owner, last, length, 20_000, 11)
        index = {tail: k for k, tail in enumerate(tails)}
        counts = np.bincount([index[tuple(row[row >= 0].tolist())] for row in drawn], minlength=len(tails))
        assert counts[probability == 0].sum() == 0, (last, length, counts)  # none scored impossible
        expected = probability * len(drawn)
        big, rest = expected >= 5, (expected < 5) & (probability > 0)
        observed, wanted = counts[big].tolist(), expected[big].tolist()
        if rest.any():  # the rest in one cell
            observed.append(counts[rest].sum())
            wanted.append(expected[rest].sum())
        assert stats.chisquare(observed, wanted).pvalue > 1e-3, (last, length, counts, probability)
        checked += len(tails)
    assert checked > 40
