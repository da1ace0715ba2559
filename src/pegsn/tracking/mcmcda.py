r"""Multi-scan MCMC data association (Oh, Russell, Sastry, IEEE TAC 54(3), 2009, section V).

A *window* holds ``N`` reports sensed over ``T`` scans. A hypothesis ``omega`` partitions
them into tracks (at most one report per scan, at least two reports, consecutive reports
``d <= d_bar`` scans apart and at most ``d * v_bar`` metres apart) and false alarms. Its
log posterior is TAC eq. (9),

.. math::

    \log P(\omega | Y) = \text{const} + \sum_t \bigl[z_t \log p_z + c_t \log(1-p_z)
        + d_t \log p_d + g_t \log(1-p_d) + a_t \log\lambda_b + f_t \log\lambda_f\bigr]
        + \sum_\tau \log P(Y_\tau | \tau),

which is a sum over tracks: a track with first scan ``s``, last scan ``e`` and ``n`` reports
adds ``log lambda_b + (e-s) log(1-p_z) + [e < T-1] log p_z + n log p_d + (e-s+1-n) log(1-p_d)
- n log lambda_f`` plus its Kalman innovation log-likelihood, to ``N log lambda_f``. The
filter runs on the model of eq. (22), one predict per scan, from ``x = [y_1, 0, 0]``,
``P = diag(r^2, r^2, v0^2, v0^2)`` (a proper velocity prior: the first report is not scored,
every later one is). The two axes decouple (same covariance), so the filter is 2 x 2. (The
authors' released MATLAB code starts a track instead at ``[y_1, (y_2 - y_1) / (d dt)]`` with
``P = I``, so the second report is scored at zero innovation, and weights each birth by
``1 / (2 pi v_bar)``; on the TAC V-C scene of :mod:`pegsn.experiments.tracking_f1` that start
lowers F1 at 50 false alarms per scan from 0.27 to 0.09 (6 cases, 20,000 samples), so the
proper prior is kept.)

The chain uses the eight moves of TAC section V-A (birth, death, split, merge, extension,
reduction, track update, track switch) with their forward and reverse proposal
probabilities computed exactly; where two routes lead to the same hypothesis (an update
cut at different reports, a switch at different times) their probabilities are summed.
The move type is uniform over the moves allowed with ``K`` tracks (birth only for K = 0,
no merge or switch for K = 1). "Growing" a track (birth, extension, update) repeats: stop
with probability ``gamma`` once the track has two reports; draw a gap ``d`` uniform on
1..d_bar; pick uniformly an unused report at scan ``+d`` in the neighbourhood; stop if there
is none. The inner loop is compiled with numba; a move rescores only the tracks it changes.

Arrays: ``pos`` (N, 2) [m]; ``scans`` (N,) int in 0..T-1; a track is a row (T,) of report
indices, -1 where the scan has none; ``owner`` (N,) the track slot of each report, -1 for a
false alarm.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numba import njit

BIRTH, DEATH, SPLIT, MERGE, EXTENSION, REDUCTION, UPDATE, SWITCH = range(8)
_NEG_INF = -np.inf


@dataclass(frozen=True, kw_only=True)
class MCMCDAModel:
    """The model of the posterior and of the proposals.

    scan_period_s : delta of eq. (22) [s]
    q_std, r_std : sqrt(Q) [m/s^2] and sqrt(R) [m] of eq. (22)
    v0_std : per-axis std of the velocity prior of a new track [m/s]
    p_d, p_z : detection and per-scan termination probabilities, in (0, 1)
    birth_density, false_alarm_density : lambda_b and lambda_f [1 / (m^2 scan)]
    v_bar : the largest speed of the neighbourhoods, noise included [m/s]
    d_bar : the longest gap between consecutive reports of a track [scans]
    gamma : stop probability of a growing track, in (0, 1)

    The gap of a growing track is drawn from ``zeta(d)`` proportional to ``(1 - p_d)^(d - 1)``
    on 1..d_bar (the law of the gap between two detections of a target), not uniformly: the
    chain then finds the MAP many times faster, and the proposal stays exact.
    """

    scan_period_s: float = 1.0
    q_std: float = 0.15
    r_std: float = 1.25
    v0_std: float = 0.6
    p_d: float = 0.9
    p_z: float = 0.01
    birth_density: float = 1e-5
    false_alarm_density: float = 1e-4
    v_bar: float = 6.0
    d_bar: int = 3
    gamma: float = 0.1

    def vector(self) -> np.ndarray:
        """The constants the compiled code reads, in one float array."""
        return np.array(
            [
                self.scan_period_s,
                self.q_std,
                self.r_std,
                self.v0_std,
                math.log(self.p_d),
                math.log1p(-self.p_d),
                math.log(self.p_z),
                math.log1p(-self.p_z),
                math.log(self.birth_density),
                math.log(self.false_alarm_density),
                self.v_bar,
                self.gamma,
                *self.zeta(),
            ]
        )

    def zeta(self) -> np.ndarray:
        """(d_bar,) the distribution of the gap d = 1..d_bar drawn when a track grows."""
        z = (1.0 - self.p_d) ** np.arange(self.d_bar)
        return z / z.sum()


@dataclass(frozen=True)
class ChainResult:
    """The outcome of one chain.

    tracks : (K, T) report indices of the MAP hypothesis (-1: no report at that scan)
    log_posterior : its log posterior (up to the constant of eq. 9)
    accepted : (8,) accepted proposals per move type; proposed : (8,) proposals per type
    visits : (n_samples, N) int16 canonical hypothesis after each step (each report's label is
        the index of its track's first report, -1 a false alarm), only when recorded
    final : (K', T) the chain's last state
    """

    tracks: np.ndarray
    log_posterior: float
    accepted: np.ndarray
    proposed: np.ndarray
    visits: np.ndarray | None
    final: np.ndarray


# -- the posterior ------------------------------------------------------------------------


@njit(cache=True)
def _reachable(pos, scans, i, j, v_bar, d_bar):
    """Whether report ``j`` may follow report ``i`` in a track: 1 <= gap <= d_bar, dist <= gap v_bar."""
    d = scans[j] - scans[i]
    if d < 1 or d > d_bar:
        return False
    dx = pos[j, 0] - pos[i, 0]
    dy = pos[j, 1] - pos[i, 1]
    return dx * dx + dy * dy <= (d * v_bar) ** 2


@njit(cache=True)
def _start(j, pos, par, state, P):
    """A track's state at its first report ``j``: ``x = [y, 0]``, ``P = diag(r^2, v0^2)`` per axis."""
    state[0], state[1], state[2], state[3] = pos[j, 0], pos[j, 1], 0.0, 0.0
    P[0], P[1], P[2] = par[2] * par[2], 0.0, par[3] * par[3]


@njit(cache=True)
def _predict_scan(state, P, dt, q2):
    """One scan of eq. (22) per axis on ``state`` (4,) and ``P`` = (p00, p01, p11)."""
    state[0] += dt * state[2]
    state[1] += dt * state[3]
    P[0] += 2 * dt * P[1] + dt * dt * P[2] + q2 * dt**4 / 4
    P[1] += dt * P[2] + q2 * dt**3 / 2
    P[2] += q2 * dt * dt


@njit(cache=True)
def _correct(j, pos, r2, state, P):
    """Kalman update at report ``j``; returns its innovation log-likelihood."""
    S = P[0] + r2
    k0, k1 = P[0] / S, P[1] / S
    n0, n1 = pos[j, 0] - state[0], pos[j, 1] - state[1]
    state[0] += k0 * n0
    state[1] += k0 * n1
    state[2] += k1 * n0
    state[3] += k1 * n1
    P[2] -= k1 * P[1]
    P[1] *= 1 - k0
    P[0] *= 1 - k0
    return -0.5 * ((n0 * n0 + n1 * n1) / S + 2 * math.log(2 * math.pi * S))


@njit(cache=True)
def _track_score(row, T, pos, par):
    """The track's additive term of log eq. (9) (see the module docstring); row (T,)."""
    dt, q2 = par[0], par[1] * par[1]
    s, e, n = -1, -1, 0
    state = np.zeros(4)
    P = np.zeros(3)
    loglik = 0.0
    for t in range(T):
        j = row[t]
        if s >= 0 and t > s:
            _predict_scan(state, P, dt, q2)
        if j < 0:
            continue
        n += 1
        e = t
        if s < 0:
            s = t
            _start(j, pos, par, state, P)
            continue
        loglik += _correct(j, pos, par[2] * par[2], state, P)
    score = par[8] + (e - s) * par[7] + n * par[4] + (e - s + 1 - n) * par[5] - n * par[9] + loglik
    if e < T - 1:
        score += par[6]
    return score


@njit(cache=True)
def _filter_row(row, T, pos, par, out_x, out_P):
    """Kalman filter along a track, eq. (22): state (T, 4) and covariance (T, 4, 4) at every scan
    from its first report on (filtered where it has a report, predicted elsewhere)."""
    dt, q2 = par[0], par[1] * par[1]
    s = -1
    x = np.zeros(4)
    P = np.zeros(3)  # p00, p01, p11 shared by both axes
    for t in range(T):
        j = row[t]
        if s >= 0:
            _predict_scan(x, P, dt, q2)
        if j >= 0:
            if s < 0:
                s = t
                _start(j, pos, par, x, P)
            else:
                _correct(j, pos, par[2] * par[2], x, P)
        if s >= 0:
            out_x[t] = x
            for a in range(2):
                out_P[t, a, a] = P[0]
                out_P[t, a, a + 2] = P[1]
                out_P[t, a + 2, a] = P[1]
                out_P[t, a + 2, a + 2] = P[2]


# -- neighbourhoods and growing a track ---------------------------------------------------


@njit(cache=True)
def _neighbourhoods(pos, scans, T, v_bar, d_bar):
    """L(y, t, d) of TAC section V-A: (N, d_bar, width) report indices (-1 padded), (N, d_bar) counts."""
    N = len(scans)
    count = np.zeros((N, d_bar), dtype=np.int64)
    for i in range(N):
        for j in range(N):
            if _reachable(pos, scans, i, j, v_bar, d_bar):
                count[i, scans[j] - scans[i] - 1] += 1
    width = 1
    if N > 0:
        width = max(1, count.max())
    idx = -np.ones((N, d_bar, width), dtype=np.int64)
    fill = np.zeros((N, d_bar), dtype=np.int64)
    for i in range(N):
        for j in range(N):
            if _reachable(pos, scans, i, j, v_bar, d_bar):
                d = scans[j] - scans[i] - 1
                idx[i, d, fill[i, d]] = j
                fill[i, d] += 1
    return idx, count


@njit(cache=True)
def _free_in(nbr, cnt, owner, i, d):
    """Number of unused reports in L(y_i, d) (d is 1-based)."""
    c = 0
    for m in range(cnt[i, d - 1]):
        if owner[nbr[i, d - 1, m]] < 0:
            c += 1
    return c


@njit(cache=True)
def _grow_logprob(last, length, tail, n_tail, owner, nbr, cnt, scans, d_bar, gamma, zeta):
    """log probability that growing from report ``last`` (track of ``length`` reports) appends
    exactly ``tail[:n_tail]`` and stops, with ``owner < 0`` marking the usable reports."""
    lp = 0.0
    cur, L = last, length
    for m in range(n_tail):
        y = tail[m]
        if L >= 2:
            lp += math.log1p(-gamma)
        d = scans[y] - scans[cur]
        if d < 1 or d > d_bar or owner[y] >= 0:
            return _NEG_INF
        found = False
        for k in range(cnt[cur, d - 1]):
            if nbr[cur, d - 1, k] == y:
                found = True
        if not found:
            return _NEG_INF
        lp += math.log(zeta[d - 1]) - math.log(_free_in(nbr, cnt, owner, cur, d))
        cur = y
        L += 1
    if L < 2:
        return _NEG_INF
    empty = 0.0
    for d in range(1, d_bar + 1):
        if _free_in(nbr, cnt, owner, cur, d) == 0:
            empty += zeta[d - 1]
    return lp + math.log(gamma + (1 - gamma) * empty)


@njit(cache=True)
def _grow_sample(last, length, out, owner, nbr, cnt, d_bar, gamma, zeta):
    """Grow as described in the module: writes the appended reports to ``out``, returns how many."""
    cur, L, m = last, length, 0
    y = -1
    while True:
        if L >= 2 and np.random.random() < gamma:
            break
        u = np.random.random()
        d = 1
        while d < d_bar and u >= zeta[d - 1]:
            u -= zeta[d - 1]
            d += 1
        c = _free_in(nbr, cnt, owner, cur, d)
        if c == 0:
            break
        pick = np.random.randint(0, c)
        for k in range(cnt[cur, d - 1]):
            y = nbr[cur, d - 1, k]
            if owner[y] < 0:
                if pick == 0:
                    break
                pick -= 1
        out[m] = y
        m += 1
        cur = y
        L += 1
    return m


# -- hypothesis bookkeeping ---------------------------------------------------------------


@njit(cache=True)
def _reports_of(row, T, out):
    n = 0
    for t in range(T):
        if row[t] >= 0:
            out[n] = row[t]
            n += 1
    return n


@njit(cache=True)
def _row_from(reports, n, scans, T):
    row = -np.ones(T, dtype=np.int64)
    for m in range(n):
        row[scans[reports[m]]] = reports[m]
    return row


@njit(cache=True)
def _replace(tr, ntr, owner, score, rem, n_rem, new_rows, new_scores, n_new, slots_out):
    """Remove the tracks in slots ``rem[:n_rem]`` and add ``new_rows[:n_new]``; returns the new
    count and writes the slots of the added tracks to ``slots_out``."""
    T = tr.shape[1]
    for a in range(n_rem):
        for t in range(T):
            if tr[rem[a], t] >= 0:
                owner[tr[rem[a], t]] = -1
    free_slots = np.empty(2, dtype=np.int64)
    nf = 0
    for a in range(n_rem):
        free_slots[nf] = rem[a]
        nf += 1
    # remove the highest freed slots first so that moving the last track never moves a freed one
    if nf == 2 and free_slots[0] < free_slots[1]:
        free_slots[0], free_slots[1] = free_slots[1], free_slots[0]
    for b in range(n_new):
        if b < nf:
            k = free_slots[nf - 1 - b]  # lowest freed slot first
        else:
            k = ntr
            ntr += 1
        tr[k] = new_rows[b]
        score[k] = new_scores[b]
        for t in range(T):
            if tr[k, t] >= 0:
                owner[tr[k, t]] = k
        slots_out[b] = k
    for a in range(n_new, nf):  # freed slots left over: fill with the last track
        k = free_slots[a - n_new]  # highest first
        last = ntr - 1
        if k != last:
            tr[k] = tr[last]
            score[k] = score[last]
            for t in range(T):
                if tr[k, t] >= 0:
                    owner[tr[k, t]] = k
            for b in range(n_new):
                if slots_out[b] == last:
                    slots_out[b] = k
        ntr -= 1
    return ntr


@njit(cache=True)
def _n_mergeable(tr, ntr, T, pos, scans, v_bar, d_bar):
    """Ordered pairs (a, b) whose join is a valid track: b's first report follows a's last."""
    first = np.empty(ntr, dtype=np.int64)
    last = np.empty(ntr, dtype=np.int64)
    for k in range(ntr):
        first[k] = -1
        for t in range(T):
            if tr[k, t] >= 0:
                if first[k] < 0:
                    first[k] = tr[k, t]
                last[k] = tr[k, t]
    m = 0
    for a in range(ntr):
        for b in range(ntr):
            if a != b and _reachable(pos, scans, last[a], first[b], v_bar, d_bar):
                m += 1
    return m, first, last


@njit(cache=True)
def _swap(ra, rb, c, T, pos, scans, v_bar, d_bar, out_a, out_b):
    """Exchange the parts after scan ``c`` of rows ``ra`` and ``rb``; False if a result is invalid."""
    for t in range(T):
        if t <= c:
            out_a[t], out_b[t] = ra[t], rb[t]
        else:
            out_a[t], out_b[t] = rb[t], ra[t]
    return _valid_row(out_a, T, pos, scans, v_bar, d_bar) and _valid_row(out_b, T, pos, scans, v_bar, d_bar)


@njit(cache=True)
def _valid_row(row, T, pos, scans, v_bar, d_bar):
    prev, n = -1, 0
    for t in range(T):
        if row[t] >= 0:
            if prev >= 0 and not _reachable(pos, scans, prev, row[t], v_bar, d_bar):
                return False
            prev = row[t]
            n += 1
    return n >= 2


@njit(cache=True)
def _same_pair(a, b, x, y, T):
    ab = True
    ba = True
    for t in range(T):
        if a[t] != x[t] or b[t] != y[t]:
            ab = False
        if a[t] != y[t] or b[t] != x[t]:
            ba = False
    return ab or ba


@njit(cache=True)
def _switch_routes(ra, rb, xa, xb, T, pos, scans, v_bar, d_bar):
    """How many cut scans c in 0..T-2 turn the pair (ra, rb) into the pair {xa, xb}."""
    oa = np.empty(T, dtype=np.int64)
    ob = np.empty(T, dtype=np.int64)
    routes = 0
    for c in range(T - 1):
        if _swap(ra, rb, c, T, pos, scans, v_bar, d_bar, oa, ob) and _same_pair(oa, ob, xa, xb, T):
            routes += 1
    return routes


@njit(cache=True)
def _update_logq(old, n_old, new, n_new, owner, nbr, cnt, scans, d_bar, gamma, zeta):
    """log q of a track update from track ``old`` to ``new`` (both in scan order), summed over
    every cut r (1..common prefix) that leads there; ``owner`` is that of the state holding
    ``old``. The move picks r uniformly in 1..n_old and regrows from the r-th report."""
    common = 0
    while common < min(n_old, n_new) and old[common] == new[common]:
        common += 1
    total = _NEG_INF
    saved = np.empty(n_old, dtype=np.int64)
    for m in range(n_old):
        saved[m] = owner[old[m]]
    for r in range(1, common + 1):
        for m in range(r, n_old):
            owner[old[m]] = -1
        lp = _grow_logprob(new[r - 1], r, new[r:], n_new - r, owner, nbr, cnt, scans, d_bar, gamma, zeta)
        for m in range(n_old):
            owner[old[m]] = saved[m]
        if lp > _NEG_INF:
            hi = max(total, lp)
            total = hi + math.log(math.exp(total - hi) + math.exp(lp - hi))
    return total - math.log(n_old)


@njit(cache=True)
def _log_xi(K, move):
    """log of the move-type distribution: uniform over the moves allowed with K tracks."""
    if K == 0:
        return 0.0 if move == BIRTH else _NEG_INF
    if K == 1:
        return _NEG_INF if move == MERGE or move == SWITCH else -math.log(6.0)
    return -math.log(8.0)


@njit(cache=True)
def _draw_move(K):
    if K == 0:
        return BIRTH
    if K == 1:
        return (BIRTH, DEATH, SPLIT, EXTENSION, REDUCTION, UPDATE)[np.random.randint(0, 6)]
    return np.random.randint(0, 8)


# -- the chain ----------------------------------------------------------------------------


@njit(cache=True)
def _chain(pos, scans, T, par, d_bar, tr, ntr, n_samples, seed, record, allowed):
    N = len(scans)
    v_bar, gamma = par[10], par[11]
    zeta = par[12:12 + d_bar]
    np.random.seed(seed)
    nbr, cnt = _neighbourhoods(pos, scans, T, v_bar, d_bar)
    owner = -np.ones(N, dtype=np.int64)
    score = np.zeros(tr.shape[0])
    for k in range(ntr):
        score[k] = _track_score(tr[k], T, pos, par)
        for t in range(T):
            if tr[k, t] >= 0:
                owner[tr[k, t]] = k
    logpost = N * par[9] + score[:ntr].sum()
    best = tr[:ntr].copy()
    best_lp = logpost
    accepted = np.zeros(8, dtype=np.int64)
    proposed = np.zeros(8, dtype=np.int64)
    visits = np.zeros((n_samples if record else 0, N), dtype=np.int16)

    buf_a = np.empty(T, dtype=np.int64)
    buf_b = np.empty(T, dtype=np.int64)
    buf_c = np.empty(T, dtype=np.int64)
    grown = np.empty(T, dtype=np.int64)
    new_rows = -np.ones((2, T), dtype=np.int64)
    old_rows = -np.ones((2, T), dtype=np.int64)
    new_scores = np.zeros(2)
    old_scores = np.zeros(2)
    rem = np.empty(2, dtype=np.int64)
    slots = np.empty(2, dtype=np.int64)

    for it in range(n_samples):
        K = ntr
        move = _draw_move(K)
        proposed[move] += 1
        log_fwd = _log_xi(K, move)
        n_rem = 0
        n_new = 0
        ok = True
        if not allowed[move]:  # a move type left out (the tests of one move pair): stay
            ok = False
        elif move == BIRTH:
            n_free = 0
            for j in range(N):
                if owner[j] < 0:
                    n_free += 1
            if n_free == 0:
                ok = False
            else:
                pick = np.random.randint(0, n_free)
                y0 = -1
                for j in range(N):
                    if owner[j] < 0:
                        if pick == 0:
                            y0 = j
                            break
                        pick -= 1
                m = _grow_sample(y0, 1, grown, owner, nbr, cnt, d_bar, gamma, zeta)
                if m == 0:
                    ok = False
                else:
                    log_fwd += -math.log(n_free) + _grow_logprob(y0, 1, grown, m, owner, nbr, cnt, scans,
                                                                 d_bar, gamma, zeta)
                    buf_a[0] = y0
                    buf_a[1:m + 1] = grown[:m]
                    new_rows[0] = _row_from(buf_a, m + 1, scans, T)
                    n_new = 1
        elif move == DEATH:
            rem[0] = np.random.randint(0, K)
            n_rem = 1
            log_fwd -= math.log(K)
        elif move == SPLIT:
            k = np.random.randint(0, K)
            n = _reports_of(tr[k], T, buf_a)
            if n < 4:
                ok = False
            else:
                r = np.random.randint(2, n - 1)
                log_fwd += -math.log(K) - math.log(n - 3)
                rem[0] = k
                n_rem = 1
                new_rows[0] = _row_from(buf_a, r, scans, T)
                new_rows[1] = _row_from(buf_a[r:], n - r, scans, T)
                n_new = 2
        elif move == MERGE:
            M, first, last = _n_mergeable(tr, ntr, T, pos, scans, v_bar, d_bar)
            if M == 0:
                ok = False
            else:
                pick = np.random.randint(0, M)
                for a in range(ntr):
                    for b in range(ntr):
                        if a != b and _reachable(pos, scans, last[a], first[b], v_bar, d_bar):
                            if pick == 0:
                                rem[0], rem[1] = a, b
                            pick -= 1
                log_fwd -= math.log(M)
                n_rem = 2
                for t in range(T):
                    new_rows[0, t] = max(tr[rem[0], t], tr[rem[1], t])
                n_new = 1
        elif move == EXTENSION:
            k = np.random.randint(0, K)
            n = _reports_of(tr[k], T, buf_a)
            m = _grow_sample(buf_a[n - 1], n, grown, owner, nbr, cnt, d_bar, gamma, zeta)
            if m == 0:
                ok = False
            else:
                log_fwd += -math.log(K) + _grow_logprob(buf_a[n - 1], n, grown, m, owner, nbr, cnt, scans,
                                                        d_bar, gamma, zeta)
                buf_a[n:n + m] = grown[:m]
                rem[0] = k
                n_rem = 1
                new_rows[0] = _row_from(buf_a, n + m, scans, T)
                n_new = 1
        elif move == REDUCTION:
            k = np.random.randint(0, K)
            n = _reports_of(tr[k], T, buf_a)
            if n < 3:
                ok = False
            else:
                r = np.random.randint(2, n)
                log_fwd += -math.log(K) - math.log(n - 2)
                rem[0] = k
                n_rem = 1
                new_rows[0] = _row_from(buf_a, r, scans, T)
                n_new = 1
        elif move == UPDATE:
            k = np.random.randint(0, K)
            n = _reports_of(tr[k], T, buf_a)
            r = np.random.randint(1, n + 1)
            for m in range(r, n):
                owner[buf_a[m]] = -1
            m = _grow_sample(buf_a[r - 1], r, grown, owner, nbr, cnt, d_bar, gamma, zeta)
            for q in range(r, n):
                owner[buf_a[q]] = k
            buf_b[:r] = buf_a[:r]
            buf_b[r:r + m] = grown[:m]
            nb = r + m
            same = nb == n
            if same:
                for q in range(n):
                    if buf_b[q] != buf_a[q]:
                        same = False
            if nb < 2 or same:
                ok = False
            else:
                log_fwd += -math.log(K) + _update_logq(buf_a, n, buf_b, nb, owner, nbr, cnt, scans, d_bar,
                                                       gamma, zeta)
                rem[0] = k
                n_rem = 1
                new_rows[0] = _row_from(buf_b, nb, scans, T)
                n_new = 1
        else:  # SWITCH
            a = np.random.randint(0, K)
            b = np.random.randint(0, K - 1)
            if b >= a:
                b += 1
            c = np.random.randint(0, T - 1)
            if not _swap(tr[a], tr[b], c, T, pos, scans, v_bar, d_bar, buf_a, buf_b) or _same_pair(
                buf_a, buf_b, tr[a], tr[b], T
            ):
                ok = False
            else:
                routes = _switch_routes(tr[a], tr[b], buf_a, buf_b, T, pos, scans, v_bar, d_bar)
                log_fwd += math.log(2.0 / (K * (K - 1))) + math.log(routes / (T - 1))
                rem[0], rem[1] = a, b
                n_rem = 2
                new_rows[0] = buf_a
                new_rows[1] = buf_b
                n_new = 2
        if ok:
            delta = 0.0
            for a in range(n_rem):
                old_rows[a] = tr[rem[a]]
                old_scores[a] = score[rem[a]]
                delta -= score[rem[a]]
            for b in range(n_new):
                new_scores[b] = _track_score(new_rows[b], T, pos, par)
                delta += new_scores[b]
            ntr = _replace(tr, ntr, owner, score, rem, n_rem, new_rows, new_scores, n_new, slots)
            # the reverse proposal, evaluated in the proposed state
            K2 = ntr
            log_rev = 0.0
            if move == BIRTH:
                log_rev = _log_xi(K2, DEATH) - math.log(K2)
            elif move == DEATH:
                n = _reports_of(old_rows[0], T, buf_a)
                log_rev = _log_xi(K2, BIRTH) + _grow_logprob(buf_a[0], 1, buf_a[1:], n - 1, owner, nbr, cnt,
                                                             scans, d_bar, gamma, zeta)
                n_free = 0
                for j in range(N):
                    if owner[j] < 0:
                        n_free += 1
                log_rev -= math.log(n_free)
            elif move == SPLIT:
                M, first, last = _n_mergeable(tr, ntr, T, pos, scans, v_bar, d_bar)
                log_rev = _log_xi(K2, MERGE) - math.log(M)
            elif move == MERGE:
                n = _reports_of(new_rows[0], T, buf_a)
                log_rev = _log_xi(K2, SPLIT) - math.log(K2) - math.log(n - 3)
            elif move == EXTENSION:
                n = _reports_of(old_rows[0], T, buf_a)
                n2 = _reports_of(new_rows[0], T, buf_b)
                log_rev = _log_xi(K2, REDUCTION) - math.log(K2) - math.log(n2 - 2)
            elif move == REDUCTION:
                n = _reports_of(old_rows[0], T, buf_a)
                r = _reports_of(new_rows[0], T, buf_b)
                log_rev = _log_xi(K2, EXTENSION) - math.log(K2) + _grow_logprob(
                    buf_a[r - 1], r, buf_a[r:], n - r, owner, nbr, cnt, scans, d_bar, gamma, zeta)
            elif move == UPDATE:
                n = _reports_of(old_rows[0], T, buf_a)
                n2 = _reports_of(new_rows[0], T, buf_b)
                log_rev = _log_xi(K2, UPDATE) - math.log(K2) + _update_logq(
                    buf_b, n2, buf_a, n, owner, nbr, cnt, scans, d_bar, gamma, zeta)
            else:
                routes = _switch_routes(new_rows[0], new_rows[1], old_rows[0], old_rows[1], T, pos, scans,
                                        v_bar, d_bar)
                log_rev = _log_xi(K2, SWITCH) + math.log(2.0 / (K2 * (K2 - 1))) + math.log(routes / (T - 1))
            log_alpha = delta + log_rev - log_fwd
            if log_alpha >= 0 or np.random.random() < math.exp(log_alpha):
                accepted[move] += 1
                logpost += delta
                if logpost > best_lp + 1e-12:
                    best_lp = logpost
                    best = tr[:ntr].copy()
            else:  # undo: remove what was added, put back what was removed
                for b in range(n_new):
                    buf_c[b] = slots[b]
                ntr = _replace(tr, ntr, owner, score, buf_c, n_new, old_rows, old_scores, n_rem, slots)
        if record:
            for j in range(N):
                visits[it, j] = -1
            for k in range(ntr):
                lead = -1
                for t in range(T):
                    if tr[k, t] >= 0:
                        if lead < 0:
                            lead = tr[k, t]
                        visits[it, tr[k, t]] = lead
    return best, best_lp, accepted, proposed, visits, tr[:ntr].copy()


def run_chain(
    model: MCMCDAModel,
    pos: np.ndarray,
    scans: np.ndarray,
    n_scans: int,
    n_samples: int,
    rng: np.random.Generator,
    init: np.ndarray | None = None,
    record: bool = False,
    moves: tuple[int, ...] = tuple(range(8)),
) -> ChainResult:
    """Run the MCMCDA chain on one window and return its MAP hypothesis.

    pos : (N, 2) [m]; scans : (N,) int in 0..n_scans-1; init : (K, n_scans) starting tracks
    (valid ones: at least two reports, consecutive ones reachable; default: no tracks);
    n_samples : chain steps; rng : the source of the chain's seed (same seed, same result);
    record : keep the canonical hypothesis after every step (for tests on small windows);
    moves : the move types used; a step that draws another type stays where it is (the move
    type is still drawn from the full distribution, so a chain of one move pair is the full
    chain with the other moves rejected, and keeps the posterior invariant on its own).
    """
    pos = np.ascontiguousarray(pos, dtype=float).reshape(-1, 2)
    scans = np.ascontiguousarray(scans, dtype=np.int64)
    N = len(scans)
    capacity = N // 2 + 2
    tr = -np.ones((capacity, n_scans), dtype=np.int64)
    ntr = 0
    if init is not None and len(init):
        init = np.asarray(init, dtype=np.int64).reshape(-1, n_scans)
        tr[: len(init)] = init
        ntr = len(init)
    if n_scans < 2:
        return ChainResult(tr[:0], N * model.vector()[9], np.zeros(8, int), np.zeros(8, int), None, tr[:0])
    seed = int(rng.integers(0, 2**31 - 1))
    allowed = np.zeros(8, dtype=np.bool_)
    allowed[list(moves)] = True
    best, best_lp, accepted, proposed, visits, final = _chain(
        pos, scans, n_scans, model.vector(), model.d_bar, tr, ntr, n_samples, seed, record, allowed
    )
    return ChainResult(best, float(best_lp), accepted, proposed, visits if record else None, final)


def log_posterior(model: MCMCDAModel, pos: np.ndarray, scans: np.ndarray, n_scans: int,
                  tracks: np.ndarray) -> float:
    """Log of eq. (9) (up to its constant) of the hypothesis ``tracks`` (K, n_scans)."""
    par = model.vector()
    pos = np.ascontiguousarray(pos, dtype=float).reshape(-1, 2)
    total = len(scans) * par[9]
    for row in np.asarray(tracks, dtype=np.int64).reshape(-1, n_scans):
        total += _track_score(row, n_scans, pos, par)
    return float(total)


def filter_track(model: MCMCDAModel, pos: np.ndarray, row: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Kalman filter along one track row (T,): states (T, 4) and covariances (T, 4, 4), NaN
    before its first report; filtered at its reports, predicted between and after them."""
    T = len(row)
    x = np.full((T, 4), np.nan)
    P = np.zeros((T, 4, 4))
    _filter_row(np.asarray(row, dtype=np.int64), T, np.ascontiguousarray(pos, dtype=float).reshape(-1, 2),
                model.vector(), x, P)
    return x, P


def reachable(model: MCMCDAModel, pos: np.ndarray, scans: np.ndarray, i: int, j: int) -> bool:
    """Whether report ``j`` may follow report ``i`` in a track (the neighbourhood test)."""
    return bool(_reachable(np.asarray(pos, dtype=float), np.asarray(scans, dtype=np.int64), i, j,
                           model.v_bar, model.d_bar))
