"""The MCMCDA tests' exact posterior by enumeration, and the chain's test against it, shared by
the test modules of this folder.

Eq. (9) evaluated independently, scan by scan (:func:`_oracle_log_posterior`), on every valid
hypothesis of a small window (:func:`_hypotheses`); the move graph, described independently of
the sampler (:func:`_neighbours`, :func:`_component`); the enumerated windows, one per move pair,
also with continuing tracks; and the chain's chi-square against the exact posterior
(:func:`_stationarity`); and a window as the compiled kernels see it (:func:`kernel_window`).

The exactness test: a Metropolis-Hastings kernel made of one move and its reverse keeps the
posterior of eq. (9) invariant on its own, restricted to the hypotheses those moves connect
(found here by a breadth-first search over an independent description of each move). Start
``n`` independent chains from exact draws of that restricted posterior, run each ``L`` steps:
if the kernel is right their end states are exact, independent draws again, so the
chi-square of their counts against the posterior has its textbook law (no thinning, no
autocorrelation, no burn-in). ``n`` is chosen so that every cell expects at least 20 counts.
"""

import itertools
import math

import numpy as np
from scipy import stats

from pegsn.tracking import kalman
from pegsn.tracking.mcmcda import (BIRTH, DEATH, EXCHANGE, EXTENSION, MERGE, REDUCTION, REPLACE, SPLIT, SWITCH, UPDATE,
                                   MCMCDAModel, make_prior, reachable, run_chain)


def _hypotheses(model, pos, scans, n_obs=None):
    """Every valid hypothesis as a tuple of tracks (tuples of report indices in scan order);
    reports ``n_obs..`` are anchors, each leading a track (of any length)."""
    n_obs = len(scans) if n_obs is None else n_obs
    order = sorted(range(n_obs), key=lambda j: (scans[j], j))
    out = []

    def grow(m, tracks):
        if m == len(order):
            if all(len(tr) >= 2 or tr[0] >= n_obs for tr in tracks):
                out.append(tuple(tracks))
            return
        j = order[m]
        grow(m + 1, tracks)  # a false alarm
        grow(m + 1, tracks + [(j,)])  # starts a track
        for k, tr in enumerate(tracks):
            if reachable(model, pos, scans, tr[-1], j):
                grow(m + 1, tracks[:k] + [tr + (j,)] + tracks[k + 1:])

    grow(0, [(a,) for a in range(n_obs, len(scans))])
    return out


def _oracle_end(model, e, arrived):
    """P(no arrived report after scan e | a report at e), by enumerating the hidden futures: the
    track ends at e (p_z), or lives on (1 - p_z a scan), each later scan missed (1 - p_d) or
    detected but in transit (p_d (1 - a_t)), to a last detection in transit at k (ending
    there, p_z, unless k is the window's last scan)."""
    T = len(arrived)
    total = model.p_z if e < T - 1 else 1.0
    for k in range(e + 1, T):
        for states in itertools.product((False, True), repeat=k - e - 1):  # True: in transit
            w = (1 - model.p_z) ** (k - e) * model.p_d * (1 - arrived[k]) * (model.p_z if k < T - 1 else 1.0)
            for t, transit in zip(range(e + 1, k), states, strict=True):
                w *= model.p_d * (1 - arrived[t]) if transit else 1 - model.p_d
            total += w
    return total


def _oracle_log_posterior(model, pos, scans, n_scans, tracks, arrived=None, prior=None, start=None):
    """Eq. (9) scan by scan (z, c, d, g, a, f counts) with the 4-D filter of kalman.py; with
    ``arrived`` (reports in transit), a miss at scan t is ``1 - p_d + p_d (1 - a_t)`` and a
    track's end is :func:`_oracle_end`. ``prior`` (n_obs, x (A, 4), P (A, 4, 4)): reports
    n_obs.. are anchors of continuing tracks, alive at their scan with that filtered state: no
    birth, no detection, no false alarm there. ``start``: the data's first scan, whose targets
    (density lambda_0) not yet seen by scan t are births there too, ``(1 - p_d)^(t - start)``."""
    late = arrived is not None
    n_obs, prior_x, prior_P = prior if prior is not None else (len(scans), [], [])
    total = 0.0
    spans = [(scans[tr[0]], scans[tr[-1]], tr[0] >= n_obs) for tr in tracks]
    for t in range(n_scans):
        alive_before = sum(s <= t - 1 <= e for s, e, _ in spans)
        z = sum(e == t - 1 for s, e, _ in spans)
        c = alive_before - z
        a = sum(s == t and not anchored for s, e, anchored in spans)
        d = sum(scans[j] == t and j < n_obs for tr in tracks for j in tr)
        g = c + a - d
        f = int(np.sum(scans[:n_obs] == t)) - d
        miss = 1 - model.p_d + model.p_d * (1 - arrived[t]) if late else 1 - model.p_d
        unseen = 0.0 if start is None or t < start else model.initial_density * (1 - model.p_d) ** (t - start)
        total += ((0 if late else z * math.log(model.p_z)) + c * math.log1p(-model.p_z) + d * math.log(model.p_d)
                  + g * math.log(miss) + a * math.log(model.birth_density + unseen)
                  + f * math.log(model.false_alarm_density))
    if late:
        total += sum(math.log(_oracle_end(model, e, arrived)) for _, e, _ in spans)
    for tr in tracks:
        if tr[0] >= n_obs:
            x, P = prior_x[tr[0] - n_obs], prior_P[tr[0] - n_obs]
        else:
            x = np.r_[pos[tr[0]], 0.0, 0.0]
            P = np.diag([model.r_std**2] * 2 + [model.v0_std**2] * 2)
        t = scans[tr[0]]
        for j in tr[1:]:
            for _ in range(scans[j] - t):
                x, P = kalman.predict(x, P, model.scan_period_s, model.q_std)
            x, P, _, _, ll = kalman.update(x, P, pos[j], model.r_std)
            total += float(ll)
            t = scans[j]
    return total


def _rows(tracks, scans, n_scans):
    rows = -np.ones((len(tracks), n_scans), dtype=np.int64)
    for k, tr in enumerate(tracks):
        rows[k, scans[list(tr)]] = tr
    return rows


def kernel_window(pos, scans, prior=None):
    """(model, window, n_obs) as the kernels see them (:data:`PAIR_MODEL`'s constants; the
    :class:`~pegsn.tracking.mcmcda.window.Window` of ``pos``, ``scans`` and the continuing tracks
    ``prior``, make_prior's arguments), for tests of the kernels' helpers."""
    from pegsn.tracking.mcmcda.window import Window, neighbourhoods

    m = PAIR_MODEL.params()
    pos, scans = np.ascontiguousarray(pos, dtype=float), np.asarray(scans, dtype=np.int64)
    w = Window(pos, scans, int(scans.max()) + 1, *neighbourhoods(pos, scans, m.v_bar, m.d_bar),
               make_prior(len(scans)) if prior is None else make_prior(*prior))
    return m, w, len(scans) if prior is None else prior[0]


# -- the move graph, described independently of the sampler ------------------------------


def _growths(model, pos, scans, last, free):
    """Every sequence of reports from ``free`` that can follow report ``last`` (the empty one too)."""
    out = [()]
    for j in free:
        if reachable(model, pos, scans, last, j):
            out += [(j, *g) for g in _growths(model, pos, scans, j, [k for k in free if k != j])]
    return out


def _shortest(track, n_obs):
    """A track led by an anchor (report >= n_obs) may hold its anchor alone; others two reports."""
    return 1 if track[0] >= n_obs else 2


def _valid(model, pos, scans, track, n_obs):
    return (len(track) >= _shortest(track, n_obs) and all(j < n_obs for j in track[1:])
            and all(reachable(model, pos, scans, a, b) for a, b in itertools.pairwise(track)))


def _at(track, scans, t):
    """The track's report at scan ``t`` (None: none)."""
    return next((j for j in track if scans[j] == t), None)


def _put(track, scans, t, j):
    """The track with its report at scan ``t`` replaced by ``j`` (None: removed)."""
    return tuple(sorted([k for k in track if scans[k] != t] + ([] if j is None else [j]), key=lambda k: scans[k]))


def _neighbours(model, pos, scans, hyp, move, n_obs):
    """The hypotheses one ``move`` leads to from ``hyp`` (a frozenset of tracks); reports
    ``n_obs..`` are anchors: never freed, always first."""
    tracks = sorted(hyp)
    free = sorted(set(range(len(scans))) - {j for tr in tracks for j in tr})
    out = set()
    for k, tr in enumerate(tracks):
        rest = tracks[:k] + tracks[k + 1:]
        lo = _shortest(tr, n_obs)
        if move == BIRTH:
            for j in free:
                out |= {frozenset([*tracks, (j, *g)]) for g in _growths(model, pos, scans, j,
                                                                          [i for i in free if i != j]) if g}
            break
        if move == DEATH and lo == 2:
            out.add(frozenset(rest))
        elif move == SPLIT:
            out |= {frozenset([*rest, tr[:r], tr[r:]]) for r in range(lo, len(tr) - 1)}
        elif move == REDUCTION:
            out |= {frozenset([*rest, tr[:r]]) for r in range(lo, len(tr))}
        elif move == EXTENSION:
            out |= {frozenset([*rest, tr + g]) for g in _growths(model, pos, scans, tr[-1], free) if g}
        elif move == UPDATE:
            for r in range(1, len(tr) + 1):
                for g in _growths(model, pos, scans, tr[r - 1], sorted(free + list(tr[r:]))):
                    if len(tr[:r] + g) >= lo and tr[:r] + g != tr:
                        out.add(frozenset([*rest, tr[:r] + g]))
        elif move == REPLACE:  # at any scan: a free report or none in its place (its first report too)
            for t in range(int(scans.max()) + 1):
                for j in [k for k in free if scans[k] == t] + ([None] if _at(tr, scans, t) is not None else []):
                    if _at(tr, scans, t) is None or _at(tr, scans, t) < n_obs:
                        new = _put(tr, scans, t, j)
                        if _valid(model, pos, scans, new, n_obs):
                            out.add(frozenset([*rest, new]))
    if move == BIRTH and not tracks:
        out |= {frozenset([(j, *g)]) for j in free for g in _growths(model, pos, scans, j,
                                                                      [i for i in free if i != j]) if g}
    for a, b in itertools.permutations(range(len(tracks)), 2):
        rest = [tr for i, tr in enumerate(tracks) if i not in (a, b)]
        ta, tb = tracks[a], tracks[b]
        if move == MERGE and tb[0] < n_obs and reachable(model, pos, scans, ta[-1], tb[0]):
            out.add(frozenset([*rest, ta + tb]))
        if move == EXCHANGE and a < b:  # their reports at one scan exchanged (a report and none too)
            for t in range(int(scans.max()) + 1):
                ja, jb = _at(ta, scans, t), _at(tb, scans, t)
                if ja != jb and all(j is None or j < n_obs for j in (ja, jb)):
                    xa, xb = _put(ta, scans, t, jb), _put(tb, scans, t, ja)
                    if xa and xb and _valid(model, pos, scans, xa, n_obs) and _valid(model, pos, scans, xb, n_obs):
                        out.add(frozenset([*rest, xa, xb]))
        if move == SWITCH and a < b:
            for c in range(int(scans.max())):
                xa = tuple(j for j in ta if scans[j] <= c) + tuple(j for j in tb if scans[j] > c)
                xb = tuple(j for j in tb if scans[j] <= c) + tuple(j for j in ta if scans[j] > c)
                if (xa and xb and _valid(model, pos, scans, xa, n_obs) and _valid(model, pos, scans, xb, n_obs)
                        and {xa, xb} != {ta, tb}):
                    out.add(frozenset([*rest, xa, xb]))
    return out


def _component(model, pos, scans, start, moves, n_obs):
    """The hypotheses the ``moves`` connect to ``start`` (breadth-first), in a fixed order."""
    seen, todo = {start}, [start]
    while todo:
        hyp = todo.pop()
        for move in moves:
            for nxt in _neighbours(model, pos, scans, hyp, move, n_obs) - seen:
                seen.add(nxt)
                todo.append(nxt)
    return sorted(seen, key=sorted)


# -- windows, one per move pair ------------------------------------------------------------


def _window(groups, noise=0.3, seed=1):
    """Reports on straight lines: ``groups`` of (start, velocity, scans, is_track); the starting
    hypothesis holds the groups marked as tracks."""
    rng = np.random.default_rng(seed)
    pos, scans, start = [], [], []
    for y0, v, sensed, is_track in groups:
        ids = []
        for t in sensed:
            ids.append(len(pos))
            pos.append(np.array(y0) + t * np.array(v) + rng.normal(0, noise, 2))
            scans.append(t)
        if is_track:
            start.append(tuple(ids))
    return np.array(pos), np.array(scans), frozenset(start)


PAIR_MODEL = MCMCDAModel(scan_period_s=1.0, q_std=0.5, r_std=1.0, v0_std=1.0, p_d=0.7, p_z=0.3,
                         birth_density=0.05, false_alarm_density=0.02, v_bar=3.0, d_bar=2, gamma=0.3)
# two tracks of 6 and 5 reports, far apart: splits and merges of 4, 5 and 6 reports
SPLIT_MERGE = _window([([0, 0], [1.5, 0], range(6), True), ([0, 20], [1.5, 0], range(5), True)])
# a track's first two reports, three more of its target and a false alarm to extend through
EXTEND = _window([([0, 0], [1.5, 0], range(2), True), ([0, 0], [1.5, 0], [2, 3, 4], False),
                  ([3, 1.5], [0, 0], [2], False)])
# two short crossing targets, 20 hypotheses in all: birth and death, and every move together
SMALL = _window([([0, 0], [1.5, 0.6], range(3), False), ([0, 3], [1.5, -0.6], [0, 2], False)])
# two crossing targets, one seen at every scan, one with gaps (several cuts give one switch)
CROSSING = _window([([0, 0], [1.5, 0.6], range(6), True), ([0, 3], [1.5, -0.6], [0, 1, 3, 5], True)])
# three parallel tracks 2 m apart: the middle one can exchange tails with either, the outer two
# only with it (4 m is out of reach), so the switch's proposal depends on the partners (27 hypotheses)
THREE_LANES = _window([([0, 0], [1.5, 0], range(4), True), ([0, 2], [1.5, 0], range(4), True),
                       ([0, -2], [1.5, 0], range(4), True)])
# two crossing targets, one ending and one starting a scan early: tracks with no head before a
# cut or no tail after it, a report to exchange against the scan after a track's end
STAGGERED = _window([([0, 0], [1.5, 0.6], range(5), True), ([0, 3], [1.5, -0.6], range(1, 6), True)])
# a track that starts late, without its target's first two reports, and a false alarm beside the
# first: the replacement changes the track's start (a report before it, or its first replaced or dropped)
HEAD = _window([([0, 0], [1.5, 0], range(2), False), ([0, 0], [1.5, 0], [2, 3, 4], True),
                ([0, 1.5], [0, 0], [1], False)])


def _continuing(groups, anchor_x, anchor_p, noise=0.3, seed=1):
    """:func:`_window` with continuing tracks: anchors (at scan 0, before every report, which
    are shifted one scan later) with states ``anchor_x`` (A, 4) and covariances ``anchor_p``
    (A, 4, 4); anchor ``a`` leads group ``a`` in the starting hypothesis. Returns (pos, scans,
    start, prior)."""
    pos, scans, start = _window(groups, noise, seed)
    n = len(scans)
    led = [tuple(ids) for ids in sorted(start)][: len(anchor_x)]
    start = frozenset((n + a, *ids) for a, ids in enumerate(led)) | (start - set(led))
    return (np.vstack([pos, anchor_x[:, :2]]), np.r_[scans + 1, np.zeros(len(anchor_x), dtype=int)], start,
            (n, anchor_x, anchor_p))


def _isotropic(p00, p01, p11):
    return np.array([[p00, 0, p01, 0], [0, p00, 0, p01], [p01, 0, p11, 0], [0, p01, 0, p11]])


_ANCHOR_P = _isotropic(0.5, 0.2, 0.3)
# a target continuing from before the window (its anchor) and another crossing it: every move
CONTINUING = _continuing([([0, 0], [1.5, 0.6], [0, 2], True), ([0, 3], [1.5, -0.6], [0, 1], False)],
                         np.array([[-1.5, -0.6, 1.5, 0.6]]), np.array([_ANCHOR_P]))
# two continuing tracks, of 5 and 4 reports with their anchors: splits at lo = 1 and merges back
CONTINUING_SPLIT = _continuing([([0, 0], [1.5, 0], range(4), True), ([0, 20], [1.5, 0], range(3), True)],
                               np.array([[-1.5, 0, 1.5, 0], [-1.5, 20, 1.5, 0]]), np.array([_ANCHOR_P] * 2))
# a continuing track, two more reports of its target and a false alarm to extend through
CONTINUING_EXTEND = _continuing([([0, 0], [1.5, 0], range(2), True), ([0, 0], [1.5, 0], [2, 3], False),
                                 ([3, 1.5], [0, 0], [2], False)], np.array([[-1.5, 0, 1.5, 0]]), np.array([_ANCHOR_P]))
# a continuing track crossing a new one, the new one with a gap
CONTINUING_CROSSING = _continuing([([0, 0], [1.5, 0.6], range(5), True), ([0, 3], [1.5, -0.6], [0, 1, 3, 4], True)],
                                  np.array([[-1.5, -0.6, 1.5, 0.6]]), np.array([_ANCHOR_P]))


# -- the chain against the exact posterior ------------------------------------------------

#: the smallest expected count per cell where 20 is too few to see a factor of 2: an error in
#: the extension's reverse changes only extensions that are sometimes rejected (where the
#: honest ratio is below 1), here mainly (0, 1) -> (0, 1, 3), a cell of 0.8% (see the docstring
#: of ``test_mutants.py``)
LEAST = {"extension-reduction": 200}
STEPS = 100  # per chain


def _stationarity(model, pos, scans, start, moves, seed=7, steps=STEPS, arrived=None, prior=None, least=20):
    """(p-value, cells, chains, smallest expected count) of the chi-square test of the module
    docstring for the chain of ``moves`` started at exact draws of the restricted posterior,
    with enough chains that every cell expects at least ``least`` counts; ``prior`` (n_obs,
    x, P) the continuing tracks (see :func:`_oracle_log_posterior`)."""
    T = int(scans.max()) + 1
    n_obs = len(scans) if prior is None else prior[0]
    hyps = _component(model, pos, scans, start, moves, n_obs)
    logp = model.beta * np.array([_oracle_log_posterior(model, pos, scans, T, h, arrived, prior) for h in hyps])
    prob = np.exp(logp - logp.max())
    prob /= prob.sum()
    n = int(math.ceil(least / prob.min()))
    index = {h: k for k, h in enumerate(hyps)}
    rng = np.random.default_rng(seed)
    counts = np.zeros(len(hyps), dtype=np.int64)
    for k in rng.choice(len(hyps), size=n, p=prob):
        end = run_chain(model, pos, scans, T, steps, rng, init=_rows(hyps[k], scans, T), moves=moves,
                        arrived=arrived, prior=None if prior is None else make_prior(*prior)).final
        counts[index[frozenset(tuple(int(j) for j in row[row >= 0]) for row in end)]] += 1  # KeyError: left
    expected = prob * n
    chi2 = ((counts - expected) ** 2 / expected).sum()
    return stats.chi2.sf(chi2, len(hyps) - 1), len(hyps), n, expected.min()


def assert_keeps_posterior(name, model, window, moves, arrived=None, min_cells=8):
    """The test of the module docstring on one case: the chain of ``moves`` on ``window``
    ((pos, scans, start), with continuing tracks (pos, scans, start, prior)) keeps the exact
    posterior (chi-square p above 1e-3) over at least ``min_cells`` hypotheses, every cell
    expecting at least 20 counts (:data:`LEAST` where a case needs more); ``arrived`` the share of
    each scan's reports arrived (None: every report)."""
    pos, scans, start, *prior = window
    p_value, cells, n, least = _stationarity(model, pos, scans, start, moves, prior=prior[0] if prior else None,
                                             arrived=None if arrived is None else np.array(arrived),
                                             least=LEAST.get(name, 20))
    assert cells >= min_cells and least >= 20, (name, cells, n)
    assert p_value > 1e-3, (name, p_value, cells, n)
