"""Online MCMCDA over a sliding window (TAC 2009, Algorithm 4), with delayed reports.

Each call slides the window to the last ``window`` scans, places every report at the scan it
was *sensed* (``t_sensed`` on the scan grid), so a late report whose scan is still in the
window is re-associated there, and counts in :attr:`MCMCDATracker.dropped_stale` (and drops)
a report whose scan has already left the window. The chain starts from the previous window's
MAP hypothesis restricted to the window, with the reports it did not hold joined by a
multi-scan nearest-neighbour pass (:func:`greedy_seed`: one Hungarian assignment per scan on
the Mahalanobis distance of the innovation, gated by ``tracking.gate`` and the
neighbourhoods), and runs
``samples`` steps. Track identities are kept across windows by the reports two consecutive
MAP hypotheses share (a one-to-one assignment on the number of shared reports).

Delays (issue 12): the chain scores the reports still in transit with the delay law
(:attr:`MCMCDATracker.arrival`, the probability that a report ``age`` scans old has arrived:
the network's eq. (1) in the game, the file's own delays in ``pegsn track``), so a track is
not ended because its newest reports have not arrived (:meth:`MCMCDAModel.late_terms`); a
report's association is final once its scan leaves the window (``lag = window - 1`` scans old),
and ``window`` is derived from the delay law unless set (:func:`window_and_lag`), and with it
the chain's steps per window (:func:`chain_samples`).

Output per scan: the tracks whose MAP track has at least ``confirm_hits`` reports (in the
window and before it, under the same identity) and at most ``max_misses`` misses since its
last report, a scan whose reports may still be in transit counting in proportion to its
evidence (:meth:`MCMCDATracker._misses_after`),
each with the Kalman state and covariance at its last report (``Track.t`` is that report's
scan time; consumers propagate, errata 4), its identity, and its age in scans since the
identity was first given. That state is the posterior mean over the newest report's
association (TAC eq. 9, given the rest of the MAP hypothesis, :func:`newest_log_odds`): the
mixture of the filter with the newest report (its target's, probability ``w``) and without it
(a false alarm, the filter predicted), :func:`mixed`. The MAP decides that report either way;
under clutter and delays the newest report is the one a track most often takes wrongly (one the
target's own report, still in transit or missed, would have beaten), and the mixture is what
eq. (9) says of it. Final associations, the settled filters and the offline estimate
(:meth:`final_tracks`) are the MAP's.

Windows conditioned on the past (issue 12): a report whose scan leaves the window is final,
and it is folded into a filter kept per identity (:class:`SettledTrack`). An identity whose
last final report is at most d_bar scans before the window enters the next window as a
continuing track: an anchor at that scan with the filtered state and covariance there
(:class:`~pegsn.tracking.mcmcda.Prior`), so the chain scores the window's reports of that
target against its whole history, with no birth term and no zero-velocity prior, and a report
is no longer decided as the start of a new piece of track. The window's scan axis is extended
back to the oldest anchor. A track led by an anchor keeps its identity; the other tracks take
theirs from the reports they share with the previous MAP. The published state is that
identity's filter, continued over the window's reports.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from scipy.optimize import linear_sum_assignment
from scipy.special import betainc

from pegsn.config import Config
from pegsn.network.base import Reports
from pegsn.tracking import kalman, mcmcda
from pegsn.tracking.base import Track
from pegsn.tracking.gnn import gated_assignment
from pegsn.tracking.mcmcda import (MCMCDAModel, Prior, filter_track, make_prior, reachable, run_chain,
                                   track_scores)
from pegsn.tracking.mcmcda.model import filter_rows

#: the compiled kernels the tracker calls, loaded before a game (:meth:`pegsn.sim.game.Game.reset`)
KERNELS = mcmcda.KERNELS
#: the share of reports that arrive within ``tracking.max_delay`` when it is derived
DELAY_QUANTILE = 0.99
#: p_bar of TAC's bound on d_bar: the confidence that a live track's gap is at most d_bar
GAP_CONFIDENCE = 0.99
#: the derived d_bar's bounds: the default of a network without delays, and a cap
D_BAR_MIN, D_BAR_MAX = 3, 10
#: the chain's steps per window where ``tracking.samples`` is unset, up to a window of
#: ``SAMPLES_WINDOW`` scans (:func:`chain_samples`)
SAMPLES, SAMPLES_WINDOW = 1000, 10
#: the share of a target's consecutive reports within the default v_bar of each other (:func:`neighbour_speed`)
NEIGHBOUR_CONFIDENCE = 0.999
#: the longest window, derived or set (``tracking.lag`` <= 59), and the ages of a delay law it reads
WINDOW_MAX = 60
AGES = WINDOW_MAX + 1


def network_arrival(config: Config, n: int) -> np.ndarray:
    """(n,) the probability that a report sensed ``age`` = 0..n-1 scans ago has arrived (eq. 1).

    Taken for the farthest node of a supernode's cell (the deployment's near-square cells,
    :func:`pegsn.network.deployment.grid`), about half the cell's diagonal away, ``k =
    ceil(that / r_t)`` hops: its number of delays is negative binomial(k, 1 - p_de), each
    ``delay_step_s`` long. Its CDF at ``d`` delays is the regularized incomplete beta ``I_{1 - p_de}(k,
    d + 1)``, the very function (Boost's) ``scipy.stats.nbinom.cdf`` evaluates, without the import of
    ``scipy.stats`` (about 0.4 s of every process's start)."""
    net, region = config.network, config.region
    side = math.sqrt(region.area / net.n_supernodes)
    hops = max(1, math.ceil(side / math.sqrt(2) / net.r_t))
    delays = np.floor(np.arange(n) * config.sim.scan_period_s / config.delay_step_s + 1e-9)
    return np.ones(n) if net.p_de <= 0 else betainc(hops, delays + 1.0, 1.0 - net.p_de)


def delay_law(config: Config, n: int = AGES) -> np.ndarray:
    """(n,) the delay law the tracker assumes: ``tracking.arrival`` (ages past its end arrived), else
    :func:`network_arrival`."""
    given = config.tracking.arrival
    return network_arrival(config, n) if given is None else np.r_[given, np.ones(n)][:n]


def model_p_d(config: Config) -> float:
    """The detection probability the tracker's model takes: ``network.p_d`` kept inside (0, 1),
    where eq. (9)'s log(p_d) and log(1 - p_d) are finite."""
    return min(max(config.network.p_d, 1e-3), 1 - 1e-3)


def gap_limit(config: Config, arrival: np.ndarray | None = None) -> int:
    """``tracking.d_bar``, derived where unset: TAC section V-A's d_bar >= log(1 - p_bar) /
    log(1 - p_d), with the reports still in transit counted as misses, since a track reaches
    only the reports that have arrived. It is the fewest scans d such that none of a live
    target's d newest scans has a report arrived with probability at most 1 - p_bar,
    ``prod_{age < d} (1 - p_d a_age) <= 1 - GAP_CONFIDENCE`` (``a_age`` the delay law,
    ``arrival``, default :func:`delay_law`), within [D_BAR_MIN, D_BAR_MAX]. With no delay
    it is TAC's bound: 3 at p_d = 0.85."""
    if config.tracking.d_bar is not None:
        return config.tracking.d_bar
    a = delay_law(config, D_BAR_MAX) if arrival is None else np.r_[arrival, np.ones(D_BAR_MAX)][:D_BAR_MAX]
    unseen = np.cumprod(1.0 - model_p_d(config) * np.asarray(a, dtype=float))
    reached = np.flatnonzero(unseen <= 1.0 - GAP_CONFIDENCE + 1e-12)
    return int(np.clip(reached[0] + 1 if len(reached) else D_BAR_MAX, D_BAR_MIN, D_BAR_MAX))


def window_and_lag(config: Config, arrival: np.ndarray | None = None) -> tuple[int, int]:
    """``tracking.window`` and ``tracking.lag``, derived where unset; lag = window - 1.

    A report's association is final when its scan leaves the window (its identity's filter
    takes it, and the chain, conditioned on that past, no longer moves it), so the lag is the
    window's oldest scan: ``lag`` alone sets window = lag + 1, both set take the shorter.
    Unset: max_delay (``tracking.max_delay``, else the first age at which ``arrival``, default
    :func:`delay_law`, reaches ``DELAY_QUANTILE``); window = max(10, max_delay + 2 d_bar + 1):
    by the lag nearly every report of the scan and of the d_bar scans on either side of it
    (those that can precede or follow it in a track) has arrived; at most :data:`WINDOW_MAX`
    (a report arriving later than that is dropped and counted, ``dropped_reports``)."""
    tr = config.tracking
    max_delay = tr.max_delay
    if max_delay is None:
        cdf = delay_law(config) if arrival is None else np.asarray(arrival)
        reached = np.flatnonzero(cdf >= DELAY_QUANTILE - 1e-12)
        max_delay = int(reached[0]) if len(reached) else len(cdf)
    window = tr.window if tr.window is not None else min(WINDOW_MAX, max(10, max_delay + 2 * gap_limit(config, arrival) + 1))
    if tr.lag is not None:
        window = min(window, tr.lag + 1) if tr.window is not None else tr.lag + 1
    return window, window - 1


def neighbour_speed(config: Config) -> float:
    """``tracking.v_bar``, derived where unset: two reports of one target ``d`` scans apart lie within
    ``d v_bar delta`` of each other with probability at least :data:`NEIGHBOUR_CONFIDENCE` = p.

    They differ by the target's motion, at most ``d delta speed_max``, and by the difference of
    their two measurement noises, N(0, 2 r^2 I) in the plane, whose length exceeds ``rho = r
    sqrt(2) sqrt(-2 ln(1 - p))`` with probability 1 - p (a Rayleigh tail); so ``v_bar =
    speed_max + rho / delta`` holds at every gap ``d >= 1``. (``4 r / delta``, one report's four
    sigmas on one axis, left 1.8% of a target's consecutive reports farther apart than v_bar: each
    cut its track in two, or held one of its reports as a false alarm.)"""
    tr = config.tracking
    if tr.v_bar is not None:
        return tr.v_bar
    rho = config.r_std * math.sqrt(2.0) * math.sqrt(-2.0 * math.log1p(-NEIGHBOUR_CONFIDENCE))
    return config.evaders.speed_max + rho / config.sim.scan_period_s


def chain_samples(config: Config, window: int) -> int:
    """``tracking.samples``, derived where unset: :data:`SAMPLES` for a window of up to
    :data:`SAMPLES_WINDOW` scans, growing as the square of a longer one's length. A window made
    long by the delay law holds proportionally more reports, and each reaches farther (d_bar
    grows with the delays): on the delay benchmark (``bench_tracking_delay.py``, windows 16 / 22 /
    32 at mean delays 1 / 2 / 4), 1,000 steps left duplicates the chain had not merged yet."""
    if config.tracking.samples is not None:
        return config.tracking.samples
    return round(SAMPLES * max(window / SAMPLES_WINDOW, 1.0) ** 2)


def model_from_config(config: Config, arrival: np.ndarray | None = None) -> MCMCDAModel:
    """The posterior and proposal model of a scenario (the :class:`~pegsn.config.MCMCDATracking` keys and the network's;
    ``arrival`` the delay law, for d_bar, :func:`gap_limit`).

    lambda_f = tracking.false_alarm_rate (default network.false_alarm_rate) / area;
    lambda_b = tracking.birth_rate / area; lambda_0 = tracking.initial_targets / area, by default
    birth_rate / p_z: the data begin in the middle of the model's own process of births (lambda_b a
    scan) and ends (p_z a scan), whose stationary mean is lambda_b / p_z; v0 =
    tracking.v0_std (default evaders.speed_max); v_bar :func:`neighbour_speed`.
    """
    tr, period = config.tracking, config.sim.scan_period_s
    area = config.region.area
    v0 = tr.v0_std if tr.v0_std is not None else max(config.evaders.speed_max, 0.1)
    clutter = tr.false_alarm_rate if tr.false_alarm_rate is not None else config.network.false_alarm_rate
    return MCMCDAModel(
        scan_period_s=period,
        q_std=tr.accel_noise_std,
        r_std=config.r_std,
        v0_std=v0,
        p_d=model_p_d(config),
        p_z=tr.p_z,
        birth_density=tr.birth_rate / area,
        initial_density=(tr.initial_targets if tr.initial_targets is not None else tr.birth_rate / tr.p_z) / area,
        false_alarm_density=max(clutter, 1e-3) / area,
        v_bar=neighbour_speed(config),
        d_bar=gap_limit(config, arrival),
        gamma=tr.gamma,
    )


def greedy_seed(model: MCMCDAModel, pos: np.ndarray, scans: np.ndarray, n_scans: int,
                fixed: np.ndarray | None = None, gate: float = 13.8, prior: Prior | None = None) -> np.ndarray:
    """Multi-scan nearest neighbour: tracks (K, n_scans) that keep ``fixed`` and join the other reports.

    Scan by scan, every track with a report at most d_bar scans earlier and none at the scan is
    a candidate: one that ends earlier (the report would extend it) or one with a gap there (a
    late report, arrived after the track was drawn past its scan, fills it). Each is predicted
    to the scan (the chain's filter along its reports before it) and assigned the scan's unused
    reports by :func:`gated_assignment` on the squared Mahalanobis distance, gated by ``gate``
    and by the neighbourhoods (the report reachable from the track's report before it, and its
    report after it reachable from the report). A report left over starts a candidate track.
    Candidates with a single report are dropped at the end. Each track's filter is recomputed
    (compiled, :func:`~pegsn.tracking.mcmcda.model.filter_rows`) only where the track has changed
    since and is a candidate again. With a ``prior``, reports ``prior.n_obs..`` are anchors (they
    must lead rows of ``fixed``); a row of an anchor alone is kept. The rows of ``fixed`` come
    first, in order, and every one is kept (:func:`solve_window` tells them from the new
    candidates by their index).
    """
    pos = np.ascontiguousarray(pos, dtype=float).reshape(-1, 2)
    N, n_obs = len(scans), len(scans) if prior is None else prior.n_obs
    fixed = np.zeros((0, n_scans), dtype=np.int64) if fixed is None else np.asarray(fixed, dtype=np.int64).reshape(
        -1, n_scans)
    n_fixed = len(fixed)
    rows = -np.ones((n_fixed + N, n_scans), dtype=np.int64)  # room for a new candidate per report
    rows[:n_fixed] = fixed
    K = n_fixed
    used = np.zeros(N, dtype=bool)
    used[fixed[fixed >= 0]] = True
    # the first report after each scan of a row of ``fixed`` (-1: none): new reports fill only the
    # scan at hand, so these never change, and a new candidate has none
    after_scan = -np.ones((len(rows), n_scans + 1), dtype=np.int64)
    for t in range(n_scans - 1, -1, -1):
        after_scan[:n_fixed, t] = np.where(fixed[:, t] >= 0, fixed[:, t], after_scan[:n_fixed, t + 1])
    last = -np.ones(len(rows), dtype=np.int64)  # each row's last report before the scan at hand
    # the chain's filter along each row (filter_track's), recomputed when the row has changed
    m, prior = model.params(), make_prior(N) if prior is None else prior
    xs, Ps = np.full((len(rows), n_scans, 4), np.nan), np.zeros((len(rows), n_scans, 4, 4))
    stale = np.ones(len(rows), dtype=bool)
    for t in range(n_scans):
        if t > 0:
            held = rows[:K, t - 1] >= 0
            last[:K][held] = rows[:K, t - 1][held]
        free = np.flatnonzero((scans == t) & ~used)
        if len(free) == 0:
            continue
        cands = np.flatnonzero((rows[:K, t] < 0) & (last[:K] >= 0))
        cands = cands[t - scans[last[cands]] <= model.d_bar]
        taken = set()
        if len(cands):
            filter_rows(rows, cands[stale[cands]], n_scans, pos, prior, m, xs, Ps)
            stale[cands] = False
            nu, S = kalman.innovation(xs[cands, t][:, None], Ps[cands, t][:, None], pos[free][None], model.r_std)
            before, after = last[cands], after_scan[cands, t + 1]
            gap_in = (t - scans[before]).astype(float)[:, None]
            gap_out = (scans[after] - t).astype(float)[:, None]
            near = (np.linalg.norm(pos[free][None] - pos[before][:, None], axis=-1) <= gap_in * model.v_bar) & (
                (after < 0)[:, None] | (np.linalg.norm(pos[after][:, None] - pos[free][None], axis=-1)
                                        <= gap_out * model.v_bar))
            for a, b in zip(*gated_assignment(np.where(near, kalman.mahalanobis2(nu, S), np.inf), gate),
                            strict=True):
                rows[cands[a], t] = free[b]
                stale[cands[a]] = True
                taken.add(int(b))
        for b, j in enumerate(free):
            used[j] = True
            if b not in taken:
                rows[K, t] = j
                K += 1
    new = np.arange(n_fixed, K)
    keep = new[((rows[new] >= 0).sum(axis=1) >= 2) | (rows[new].max(axis=1, initial=-1) >= n_obs)]
    return rows[np.r_[np.arange(n_fixed), keep]]


def _valid_pieces(model: MCMCDAModel, pos: np.ndarray, scans: np.ndarray, js: list[int], n_obs: int) -> list[list[int]]:
    """The reports ``js`` (in scan order) cut where one cannot follow the last, or where an
    anchor (index >= ``n_obs``) is not first: the pieces that are tracks (two reports, or led by
    an anchor)."""
    pieces: list[list[int]] = []
    for j in js:
        if pieces and j < n_obs and reachable(model, pos, scans, pieces[-1][-1], j):
            pieces[-1].append(j)
        else:
            pieces.append([j])
    return [p for p in pieces if len(p) >= 2 or p[0] >= n_obs]


@dataclass
class ReportWindow:
    """The reports of the last ``window`` scans, by sensing scan, each with a serial ``uid``;
    ``origin`` is the scan of the first :meth:`add` (the data's first scan)."""

    window: int
    scan_period_s: float
    dropped_stale: int = 0
    uid: list[int] = field(default_factory=list)
    scan: list[int] = field(default_factory=list)
    pos: list[np.ndarray] = field(default_factory=list)
    now: int | None = None
    origin: int | None = None
    _next_uid: int = 0

    def add(self, t: float, reports: Reports) -> None:
        """Slide to ``floor(t / period)`` and add the reports; count those older than the window."""
        now = math.floor(t / self.scan_period_s + 1e-6)
        self.now = now if self.now is None else max(self.now, now)
        self.origin = self.now if self.origin is None else self.origin
        first = self.now - self.window + 1
        for y, s in zip(reports.position, np.rint(reports.t_sensed / self.scan_period_s).astype(int), strict=True):
            if s < first:
                self.dropped_stale += 1
                continue
            self.uid.append(self._next_uid)
            self.scan.append(int(min(s, self.now)))
            self.pos.append(np.asarray(y, dtype=float))
            self._next_uid += 1
        keep = [k for k, s in enumerate(self.scan) if s >= first]
        self.uid = [self.uid[k] for k in keep]
        self.scan = [self.scan[k] for k in keep]
        self.pos = [self.pos[k] for k in keep]

    @property
    def first(self) -> int:
        return self.now - self.window + 1

    def arrays(self) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
        """(uid (N,), window scan 0..window-1 (N,), pos (N, 2)) of the reports."""
        uid = np.array(self.uid, dtype=np.int64)
        scans = np.array(self.scan, dtype=np.int64) - self.first
        return uid, scans, np.array(self.pos).reshape(-1, 2)


def anchor_uid(track_id: int) -> int:
    """The pseudo-uid (negative) of the anchor of identity ``track_id`` in a track's uid array."""
    return -1 - track_id


def with_anchors(uid: np.ndarray, scans: np.ndarray, pos: np.ndarray, continuing: dict[int, SettledTrack],
                 first: int) -> tuple[np.ndarray, np.ndarray, np.ndarray, Prior, int]:
    """The window as its chain sees it: its reports, then one anchor per ``continuing`` track (its
    :func:`anchor_uid`, position and scan), on the window's scan axis extended back by ``depth``
    scans to the oldest anchor (``first`` is the window's first absolute scan). Returns (uid, scans,
    pos, the :class:`Prior` of the anchors, depth)."""
    ids = sorted(continuing)
    depth = max((first - continuing[i].scan for i in ids), default=0)  # the scans before the window in view
    pos = np.vstack([pos.reshape(-1, 2), np.array([continuing[i].x[:2] for i in ids]).reshape(-1, 2)])
    scans = np.r_[scans + depth, [continuing[i].scan - first + depth for i in ids]].astype(np.int64)
    uid = np.r_[uid, [anchor_uid(i) for i in ids]].astype(np.int64)
    prior = make_prior(len(uid) - len(ids), np.array([continuing[i].x for i in ids]),
                       np.array([continuing[i].P for i in ids]))
    return uid, scans, pos, prior, depth


def solve_window(model: MCMCDAModel, uid: np.ndarray, scans: np.ndarray, pos: np.ndarray, n_scans: int,
                 previous: list[np.ndarray], samples: int, rng: np.random.Generator, *,
                 gate: float, arrived: np.ndarray | None = None,
                 continuing: dict[int, SettledTrack] | None = None, first: int = 0,
                 origin: int | None = None,
                 newest_odds: bool = True) -> tuple[list[np.ndarray], np.ndarray | None]:
    """One window of Algorithm 4: warm start from ``previous`` (tracks as uid arrays), greedy
    joins within the chi-square ``gate``, ``samples`` chain steps on the posterior with the
    reports in transit (``arrived`` (n_scans,), see :meth:`MCMCDAModel.late_terms`) and the
    ``continuing`` tracks (identity -> its filter before the window, whose first scan is the
    absolute scan ``first``; each at most d_bar scans before it), the targets present at the
    absolute scan ``origin`` (the data's first) born with the model's ``initial_density``
    (:meth:`MCMCDAModel.birth_terms`); returns the MAP tracks as uid arrays in scan order, a
    track led by an anchor with its :func:`anchor_uid` first, and each track's
    :func:`newest_log_odds` ((K,) array; None with ``newest_odds`` off, which skips them)."""
    uid, scans, pos, prior, depth = with_anchors(uid, scans, pos, continuing or {}, first)
    T = n_scans + depth
    index = {int(u): k for k, u in enumerate(uid)}
    fixed = []
    for track in previous:
        for piece in _valid_pieces(model, pos, scans, [index[int(u)] for u in track if int(u) in index], prior.n_obs):
            row = -np.ones(T, dtype=np.int64)
            row[scans[piece]] = piece
            fixed.append(row)
    for j in sorted(set(range(prior.n_obs, len(uid))) - {int(j) for row in fixed for j in row}):
        row = -np.ones(T, dtype=np.int64)
        row[scans[j]] = j
        fixed.append(row)
    seed = greedy_seed(model, pos, scans, T, np.array(fixed).reshape(-1, T), gate, prior)
    if arrived is not None:
        arrived = np.r_[np.ones(depth), arrived]
    # a new candidate that lowers eq. (9) (its reports score better as false alarms) leaves the seed
    start = None if origin is None else origin - first + depth
    keep = (np.arange(len(seed)) < len(fixed)) | (track_scores(model, pos, scans, T, seed, arrived, prior, start) > 0)
    result = run_chain(model, pos, scans, T, samples, rng, init=seed[keep], arrived=arrived, prior=prior, start=start)
    tracks = [uid[row[row >= 0]] for row in result.tracks]
    if not newest_odds:
        return tracks, None
    return tracks, newest_log_odds(model, pos, scans, T, result.tracks, arrived, prior, start)


def newest_log_odds(model: MCMCDAModel, pos: np.ndarray, scans: np.ndarray, n_scans: int, tracks: np.ndarray,
                    arrived: np.ndarray | None, prior: Prior, start: int | None) -> np.ndarray:
    """(K,) for each track of the hypothesis ``tracks`` (K, n_scans), the log odds of eq. (9) that
    its newest report is its target's, given the rest of the hypothesis: the log posterior of
    the hypothesis minus that of the same with the newest report a false alarm (its track ending
    one report earlier, so the tail term of the reports still in transit, :meth:`MCMCDAModel.late_terms`,
    weighs that the target's report there may not have arrived). The two hypotheses differ in
    that one track, so this is the difference of its :func:`track_scores`. ``inf`` where the
    track would be left with a single report (no hypothesis holds it) or with its anchor alone."""
    tracks = np.asarray(tracks, dtype=np.int64).reshape(-1, n_scans)
    shorter = tracks.copy()
    odds = np.full(len(tracks), np.inf)
    held = (tracks >= 0).sum(axis=1)
    anchored = np.array([row[row >= 0][0] >= prior.n_obs if h else False for row, h in zip(tracks, held, strict=True)],
                        dtype=bool)
    which = np.flatnonzero((held >= 3) | ((held == 2) & anchored))
    if not len(which):
        return odds
    for k in which:
        shorter[k, np.flatnonzero(tracks[k] >= 0)[-1]] = -1
    scores = track_scores(model, pos, scans, n_scans, np.vstack([tracks[which], shorter[which]]), arrived, prior, start)
    odds[which] = scores[:len(which)] - scores[len(which):]
    return odds


@dataclass
class TrackIdentities:
    """Stable identities across windows, by the reports consecutive hypotheses share."""

    next_id: int = 0
    born: dict[int, int] = field(default_factory=dict)  # id -> scan it was first given
    previous: list[tuple[int, set[int]]] = field(default_factory=list)

    def assign(self, tracks: list[np.ndarray], now: int) -> list[int]:
        """An id for each track (uid arrays): its anchor's identity (:func:`anchor_uid`), else the
        id of the previous track it shares most reports with (one-to-one, by
        ``linear_sum_assignment``, among the ids no anchor holds), else a new one."""
        ids = [-1 - int(track[0]) if len(track) and track[0] < 0 else -1 for track in tracks]
        free = [k for k in range(len(tracks)) if ids[k] < 0]
        candidates = [(i, prev) for i, prev in self.previous if i not in set(ids)]
        if free and candidates:
            shared = np.array([[len(prev & set(tracks[k].tolist())) for _, prev in candidates] for k in free])
            rows, cols = linear_sum_assignment(-shared)
            for r, c in zip(rows, cols, strict=True):
                if shared[r, c] > 0:
                    ids[free[r]] = candidates[c][0]
        for k in range(len(ids)):
            if ids[k] < 0:
                ids[k] = self.next_id
                self.born[self.next_id] = now
                self.next_id += 1
        self.previous = [(i, set(track[track >= 0].tolist())) for i, track in zip(ids, tracks, strict=True)]
        self.born = {i: self.born[i] for i in ids}  # an id missing from this hypothesis is never given again
        return ids


@dataclass
class SettledTrack:
    """The filter of one identity over its final reports (those whose scan left the window).

    scan : absolute scan of its last folded report; x (4,), P (4, 4) the filtered state there;
    hits : the number of reports folded in.
    """

    scan: int
    x: np.ndarray
    P: np.ndarray
    hits: int


def predicted(model: MCMCDAModel, settled: SettledTrack, scan: int) -> tuple[np.ndarray, np.ndarray]:
    """``settled``'s state and covariance predicted to absolute ``scan`` (eq. 22, one scan at a time,
    as the chain's filter)."""
    x, P = settled.x, settled.P
    for _ in range(scan - settled.scan):
        x, P = kalman.predict(x, P, model.scan_period_s, model.q_std)
    return x, P


def mixed(w: float, x1: np.ndarray, P1: np.ndarray, x0: np.ndarray, P0: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Mean and covariance of the mixture ``w N(x1, P1) + (1 - w) N(x0, P0)``."""
    d = x1 - x0
    return x0 + w * d, w * P1 + (1 - w) * P0 + w * (1 - w) * np.outer(d, d)


def start_state(model: MCMCDAModel, y: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """The chain's filter start at a track's first report: ``[y, 0, 0]``, ``diag(r^2, r^2, v0^2, v0^2)``."""
    x = np.array([y[0], y[1], 0.0, 0.0])
    P = np.diag([model.r_std**2, model.r_std**2, model.v0_std**2, model.v0_std**2])
    return x, P


def fold(model: MCMCDAModel, settled: SettledTrack | None, scan: int, y: np.ndarray) -> SettledTrack:
    """``settled`` predicted to absolute ``scan`` (after its own) and updated with the report ``y``."""
    if settled is None:
        x, P = start_state(model, y)
        return SettledTrack(scan, x, P, 1)
    x, P = predicted(model, settled, scan)
    x, P, _, _, _ = kalman.update(x, P, y, model.r_std)
    return SettledTrack(scan, x, P, settled.hits + 1)


@dataclass
class FoldChain:
    """The folds of one identity's window reports onto its settled filter, as last published:
    ``steps[i]`` = (uid, the filter after folding it) starting from ``base``. The next scan's
    publishing reuses the common prefix, and the settling of a report moves ``base`` one step on,
    so each report is folded once per identity (the same :func:`fold` calls, bit for bit)."""

    base: SettledTrack
    steps: list[tuple[int, SettledTrack]] = field(default_factory=list)


@dataclass
class MCMCDATracker:
    """Online multi-scan MCMCDA; see the module docstring. ``assoc`` holds, for every report
    uid a track was given, the latest track id (final once its scan left the window: only the
    window's reports are re-associated), and ``positions`` the absolute scan and position of
    the window's reports and of those final in a track; :meth:`final_tracks` reads them, so they
    grow with the reports of tracks, not with the false alarms. ``settled`` holds, per identity
    of the last hypothesis, the filter over its reports that left the window, and
    ``identities.born`` the scan each was first given."""

    model: MCMCDAModel
    window: int = 10
    arrival: np.ndarray | None = None  # (window,) P(arrived) by age in scans; None: every report is on time
    samples: int = 1000
    confirm_hits: int = 3
    max_misses: int = 4
    gate: float = 13.8
    seed: int = 0
    reports: ReportWindow | None = None
    identities: TrackIdentities = field(default_factory=TrackIdentities)
    assoc: dict[int, int] = field(default_factory=dict)  # report uid -> track id
    positions: dict[int, tuple[int, np.ndarray]] = field(default_factory=dict)  # uid -> (scan, pos)
    settled: dict[int, SettledTrack] = field(default_factory=dict)  # track id -> its filter before the window
    _in_window: np.ndarray = field(default_factory=lambda: np.zeros(0, dtype=np.int64))
    _rng: np.random.Generator | None = None
    _tracks: list[np.ndarray] = field(default_factory=list)  # the last MAP's tracks (uid arrays)
    _ids: list[int] = field(default_factory=list)  # and their identities
    _folds: dict[int, FoldChain] = field(default_factory=dict)  # track id -> its published folds

    def __post_init__(self) -> None:
        if self.arrival is not None:  # one probability per window scan; ages past the law's end have arrived
            self.arrival = np.r_[np.asarray(self.arrival, dtype=float), np.ones(self.window)][:self.window]
        if self.reports is None:
            self.reports = ReportWindow(self.window, self.model.scan_period_s)
        if self._rng is None:
            self._rng = np.random.default_rng(np.random.SeedSequence([self.seed, 0x3C3CDA]))

    @classmethod
    def from_config(cls, config: Config, arrival: np.ndarray | None = None, **extra) -> MCMCDATracker:
        """The tracker of a scenario; ``arrival`` (P(arrived) by age in scans 0, 1, ..; ages past its
        end have arrived) the delay law, default :func:`delay_law`."""
        tr = config.tracking
        arrival = delay_law(config) if arrival is None else np.asarray(arrival, dtype=float)
        arrival = np.r_[arrival, np.ones(AGES)][:AGES]
        window, _ = window_and_lag(config, arrival)
        model = model_from_config(config, arrival)
        arrival = arrival[:window]
        if np.all(arrival >= 1.0):
            arrival = None
        return cls(model, window=window, arrival=arrival, samples=chain_samples(config, window),
                   confirm_hits=tr.confirm_hits, max_misses=tr.max_misses, gate=tr.gate, seed=config.sim.seed,
                   **extra)

    @property
    def lag(self) -> int:
        """Scans after which a report's association is final: its scan has left the window."""
        return self.window - 1

    @property
    def dropped_stale(self) -> int:
        """Reports that arrived after their scan had left the window (not used)."""
        return self.reports.dropped_stale

    def update(self, t: float, reports: Reports) -> list[Track]:
        """Take the reports that arrived by ``t``; return the confirmed tracks of the new MAP."""
        self.reports.add(t, reports)
        uid, scans, pos = self.reports.arrays()
        for u, s, y in zip(uid, scans, pos, strict=True):
            self.positions.setdefault(int(u), (int(s) + self.reports.first, y))
        self._settle(np.setdiff1d(self._in_window, uid))
        self._in_window = uid
        first = self.reports.first
        continuing = {i: st for i, st in self.settled.items() if first - self.model.d_bar <= st.scan < first}
        previous = [np.r_[anchor_uid(i), track[track >= 0]] if i in continuing else track[track >= 0]
                    for i, track in zip(self._ids, self._tracks, strict=True)]
        self._tracks, odds = self._solve(uid, scans, pos, previous, continuing)
        return self._publish(self._tracks, odds, uid, scans, pos)

    def place(self, supernodes: np.ndarray) -> None:
        """One chain over the whole window: the supernodes only relay its reports (ignored)."""

    @property
    def idle(self) -> bool:
        """Whether the last update's window held no report and its MAP no track (not even a
        continuing track's anchor alone): the identities it carries over and the settled filters
        are then empty, so an empty scan changes nothing but the clock and the chain's seed stream
        (callers may skip empty stretches)."""
        return not self.reports.uid and not self._tracks

    def diagnostics(self) -> dict[str, int]:
        """``dropped_reports``: reports that arrived after their scan had left the window."""
        return {"dropped_reports": self.dropped_stale}

    def _settle(self, gone: np.ndarray) -> None:
        """Fold the reports that left the window (final now) into their identity's filter, by scan;
        forget the position of one that is final as a false alarm (no final track holds it)."""
        for u in sorted((int(u) for u in gone), key=lambda u: (self.positions[u][0], u)):
            track_id = self.assoc.get(u)
            if track_id is None:
                del self.positions[u]
            else:
                scan, y = self.positions[u]
                before, chain = self.settled.get(track_id), self._folds.get(track_id)
                if chain is not None and chain.base is before and chain.steps and chain.steps[0][0] == u:
                    chain.base = chain.steps.pop(0)[1]  # folded already when it was published
                    self.settled[track_id] = chain.base
                else:
                    self._folds.pop(track_id, None)
                    self.settled[track_id] = fold(self.model, before, scan, y)

    def _solve(self, uid: np.ndarray, scans: np.ndarray, pos: np.ndarray, previous: list[np.ndarray],
               continuing: dict[int, SettledTrack]) -> tuple[list[np.ndarray], np.ndarray | None]:
        """The window's MAP tracks (uid arrays, see :func:`solve_window`) from the ``previous``
        ones and the ``continuing`` tracks, and their :func:`newest_log_odds` (None: each track
        is published at its newest report); the hierarchical tracker replaces this step."""
        return solve_window(self.model, uid, scans, pos, self.window, previous, self.samples, self._rng,
                            gate=self.gate, arrived=self.arrived(), continuing=continuing, first=self.reports.first,
                            origin=self.reports.origin)

    def arrived(self) -> np.ndarray | None:
        """(window,) the probability that a report of each window scan has arrived by now."""
        return None if self.arrival is None else self.arrival[::-1].copy()

    def _publish(self, tracks: list[np.ndarray], odds: np.ndarray | None, uid: np.ndarray, scans: np.ndarray,
                 pos: np.ndarray) -> list[Track]:
        """The confirmed ones of the MAP's ``tracks`` (uid arrays), each at the mixture over its newest
        report weighted by its ``odds`` (:func:`newest_log_odds`; None: at its newest report)."""
        now, first = self.reports.now, self.reports.first
        ids = self._ids = self.identities.assign(tracks, now)
        # an identity missing from this MAP can never be given again (identities pass only through
        # the reports two consecutive MAP hypotheses share): forget its filter
        self.settled = {i: self.settled[i] for i in ids if i in self.settled}
        self._folds = {i: self._folds[i] for i in ids if i in self._folds}
        index = {int(u): k for k, u in enumerate(uid)}
        for u in uid:  # the window's reports are re-associated: false alarms lose their old id
            self.assoc.pop(int(u), None)
        out = []
        odds = np.full(len(tracks), np.inf) if odds is None else odds
        for track_id, track, newest in zip(ids, tracks, odds, strict=True):
            track = track[track >= 0]
            for u in track:
                self.assoc[int(u)] = track_id
            js = np.array([index[int(u)] for u in track], dtype=np.int64)
            js = js[np.argsort(scans[js])]
            before = self.settled.get(track_id)
            last = first + int(scans[js[-1]]) if len(js) else before.scan
            hits = len(js) + (before.hits if before is not None else 0)
            if hits < self.confirm_hits or self._misses_after(last) > self.max_misses:
                continue
            w = 0.5 * (1.0 + math.tanh(newest / 2))  # P(the newest report is its target's), the logistic of its odds
            if before is None:
                row = -np.ones(self.window, dtype=np.int64)
                row[scans[js]] = js
                xs, Ps = filter_track(self.model, pos, row)
                x, P = xs[last - first], Ps[last - first]
                if w < 1.0:
                    row[scans[js[-1]]] = -1
                    xs, Ps = filter_track(self.model, pos, row)
                    x, P = mixed(w, x, P, xs[last - first], Ps[last - first])
            else:
                end = self._fold_window(track_id, before, uid[js], first + scans[js], pos[js])
                x, P = end.x, end.P
                if w < 1.0:
                    steps = self._folds[track_id].steps
                    x, P = mixed(w, x, P, *predicted(self.model, steps[-2][1] if len(steps) >= 2 else before, last))
            out.append(Track(track_id=track_id, state=x, covariance=P, t=last * self.model.scan_period_s,
                             age=now - self.identities.born[track_id]))
        return sorted(out, key=lambda tr: tr.track_id)

    def _fold_window(self, track_id: int, before: SettledTrack, uids: np.ndarray, scans: np.ndarray,
                     pos: np.ndarray) -> SettledTrack:
        """``before`` folded with the reports ``uids`` (absolute ``scans``, in order), reusing the
        identity's :class:`FoldChain` where it agrees."""
        chain = self._folds.get(track_id)
        if chain is None or chain.base is not before:
            chain = self._folds[track_id] = FoldChain(before)
        state = before
        for k, (u, s, y) in enumerate(zip(uids.tolist(), scans.tolist(), pos, strict=True)):
            if k < len(chain.steps) and chain.steps[k][0] == u:
                state = chain.steps[k][1]
                continue
            del chain.steps[k:]
            state = fold(self.model, state, s, y)
            chain.steps.append((u, state))
        del chain.steps[len(uids):]
        return state

    def _misses_after(self, last: int) -> float:
        """The misses of a live track since its report at the absolute scan ``last``: each scan after
        it counts ``log(1 - p_d a) / log(1 - p_d)``, ``a`` the share of its reports arrived by now
        (:meth:`arrived`), its share of the evidence that a scan without delay gives (its log
        likelihood against the track being alive, eq. 9's miss term with reports in transit).
        A scan whose reports have all arrived (``a = 1``, every scan before the window) counts one
        whole miss, as an integer; one whose reports have not arrived counts 0. So a track is not
        ended for scans whose reports are still in transit, and without delay this is
        ``now - last``."""
        now, first = self.reports.now, self.reports.first
        arrived = self.arrived()
        if arrived is None:
            return now - last
        a = arrived[max(last + 1 - first, 0):]
        whole = a >= 1.0  # a whole miss each, counted as an integer: no rounding ends a track early
        partial = np.log1p(-self.model.p_d * a[~whole]) / math.log1p(-self.model.p_d)
        return max(0, first - 1 - last) + int(np.sum(whole)) + float(np.sum(partial))

    def final_associations(self) -> dict[int, list[int]]:
        """Track id -> the uids of its reports, by their latest association (the final estimate)."""
        out: dict[int, list[int]] = {}
        for u, i in sorted(self.assoc.items()):
            out.setdefault(i, []).append(u)
        return out

    def final_tracks(self) -> list[Track]:
        """The final estimate (:meth:`pegsn.tracking.base.Tracker.final_tracks`): per identity with at least
        ``confirm_hits`` reports by :meth:`final_associations`, the filter run along all of them, one
        Track per scan from its first to its last report (``age`` the scans since the first)."""
        out = []
        period = self.model.scan_period_s
        for track_id, uids in self.final_associations().items():
            if len(uids) < self.confirm_hits:
                continue
            scans = np.array([self.positions[u][0] for u in uids])
            pos = np.array([self.positions[u][1] for u in uids])
            s0 = int(scans.min())
            row = -np.ones(int(scans.max()) - s0 + 1, dtype=np.int64)
            row[scans - s0] = np.arange(len(uids))
            x, P = filter_track(self.model, pos, row)
            out += [Track(track_id=track_id, state=x[k], covariance=P[k], t=(s0 + k) * period, age=k)
                    for k in range(len(row))]
        return out
