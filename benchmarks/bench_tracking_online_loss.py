"""Where online MCMCDA loses against the known-association bound on the delay benchmark's scene.

For each scan from 5 on, the GOSPA (c = 10, p = 1) of the tracks the online tracker published
(``bench_tracking_delay.pegsn_online``) and of the bound (``known_association``: the same filter
on each target's own arrived reports) is split into terms, and the online excess is attributed:

* ``missed``: a target unmatched because no track of the MAP is mostly its reports
  (``no_track_seen0``, ``1``, ``2``, ``3``: by how many of its reports had arrived by then, 3
  meaning 3 or more; the bound publishes a target from 2), because such a track is not published (``unpublished``: too few reports or
  too many misses), or because its published estimate is c or more away (``far``); less the bound's own
  misses (``bound_also``, negative);
* ``false``: a published estimate matched to no target, as a track mostly of false alarms
  (``clutter_track``), a second track of a matched target (``duplicate``), or a far estimate;
* ``localisation``: per matched pair, online error minus the bound's error for that target (0
  where the bound has none), split by whether the track's newest report is its target's own
  (``newest_own``) or not, and by the age of that report (scans since it was sensed, 3 meaning
  3 or more); less the bound's error on the targets online misses (``bound_on_missed``).
  ``newest_other_by_own`` splits the ``newest_other`` part again, by the target's own report at
  that newest scan: ``arrived`` (online had it and took another), ``in_transit`` (sensed, not
  arrived yet: information the base station does not have) or ``undetected`` (no report).

``newest_own_split`` and ``newest_other_split`` split those two parts by what the track holds
against its target's arrived reports (``by_track``: ``same``, all of them and no other; ``late``,
all since its first report but some before; ``gap``, not all since its first report, none of
another; ``wrong``, a report of another target or a false alarm); ``mixture`` is what the
published state (the mixture over the newest report) adds to the filter along the track's
reports, and ``eq9`` the verdict of eq. (9) on the window for the tracks that are not ``same``
(:func:`verdict`: the model prefers the MAP's track, the search missed the corrected one, the
corrected one is no hypothesis, or the window part is right and the error is final).
``no_track_eq9``: for the targets missed with no track while 2 or more of their reports had
arrived (none held by a MAP track), eq. (9)'s log odds of those reports as a track given the rest
of the MAP, and how many a GOSPA-optimal publisher would publish: P(target) above 5 / (10 - the
bound's error).

Per-scan means over the scans and seeds, so the parts of each term add up to its excess
(``online_minus_bound``); ``no_track_scans`` gives the median and last scan of those misses.

Run: ``nice python benchmarks/bench_tracking_online_loss.py [SEEDS] [DELAY] [--set tracking.KEY=NUMBER ...]``;
prints one JSON object. The README's rows use ``20 2`` and ``20 1``; the defaults, 3 seeds at mean
delay 2, are a quick look.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _args import at_least, parser  # noqa: E402
from bench_tracking_delay import (MEAN_DELAY, SCANS, TERMS, arrival, config, filtered, known_association,  # noqa: E402
                                  scene, set_tracking, tracking_setting)

from pegsn.tracking import MCMCDATracker  # noqa: E402
from pegsn.tracking.mcmcda import reachable, track_scores  # noqa: E402
from pegsn.tracking.online import with_anchors  # noqa: E402
from pegsn.tracking.metrics import gospa  # noqa: E402
from pegsn.tracking.metrics import _assignment as assignment  # noqa: E402

C, MISS = 10.0, 5.0  # cut-off; the cost of a missed target or a false estimate (c / alpha)


def matched(truth: np.ndarray, est: np.ndarray) -> tuple[dict[int, int], dict[int, float]]:
    """GOSPA's pairs below the cut-off: target -> estimate, and target -> its error."""
    cost, rows, cols = assignment(truth, est, C, 1.0)
    pairs = {int(r): int(c) for r, c in zip(rows, cols, strict=True) if cost[r, c] < C}
    return pairs, {r: float(cost[r, c]) for r, c in pairs.items()}


class Recording(MCMCDATracker):
    """The online tracker, keeping the last window its chain solved (:meth:`view`)."""

    def _solve(self, uid, scans, pos, previous, continuing):
        self.last = (uid, scans, pos, continuing)
        return super()._solve(uid, scans, pos, previous, continuing)

    def view(self):
        """The last window as its chain saw it: (uid, scans, pos, prior, T, arrived, start) (:func:`with_anchors`)."""
        uid, scans, pos, prior, depth = with_anchors(*self.last, self.reports.first)
        arrived = self.arrived()
        return (uid, scans, pos, prior, self.window + depth, None if arrived is None else np.r_[np.ones(depth), arrived],
                self.reports.origin - self.reports.first + depth)


def rows_of(view, tracks) -> np.ndarray:
    """(K, T) the rows of ``tracks`` (uid arrays) on the window ``view``."""
    uid, scans, T = view[0], view[1], view[4]
    index = {int(u): n for n, u in enumerate(uid)}
    rows = -np.ones((len(tracks), T), dtype=np.int64)
    for row, track in zip(rows, tracks, strict=True):
        js = [index[int(u)] for u in track if int(u) in index]
        row[scans[js]] = js
    return rows


def scores(model, view, rows) -> np.ndarray:
    """eq. (9)'s track scores of ``rows`` on the window ``view`` (:func:`track_scores`)."""
    _, scans, pos, prior, T, arrived, start = view
    return track_scores(model, pos, scans, T, rows, arrived, prior, start)


def verdict(tracker: Recording, view, rows: np.ndarray, labels: np.ndarray, target: int, k: int) -> str:
    """eq. (9) on the window: the MAP's track ``k`` (of ``rows``, the MAP's tracks on ``view``,
    :func:`rows_of`) against it corrected to ``target``'s reports in
    the window (its anchor kept), the other MAP tracks giving those reports up: ``model`` (the
    MAP scores higher), ``search`` (the corrected one does), ``unreachable`` (no hypothesis holds
    the corrected track: two of its reports are not neighbours, v_bar and d_bar), ``settled``
    (its window part is right: what is wrong is final)."""
    pos, scans, prior = view[2], view[1], view[3]
    mine = np.flatnonzero(labels == target)
    fixed = np.where(rows[k] >= prior.n_obs, rows[k], -1)
    fixed[scans[mine]] = mine
    if np.array_equal(fixed, rows[k]):
        return "settled"
    held = fixed[fixed >= 0]
    if len(held) < 2 or not all(reachable(tracker.model, pos, scans, a, b) for a, b in zip(held[:-1], held[1:])):
        return "unreachable"
    others = [o for o in range(len(rows)) if o != k and np.isin(rows[o], mine).any()]
    given = rows[others].copy()
    given[np.isin(given, mine)] = -1
    alone = ((given >= 0).sum(axis=1) < 2) & ~(given >= prior.n_obs).any(axis=1)  # left as false alarms
    before, after = scores(tracker.model, view, np.vstack([rows[k], rows[others]])), scores(
        tracker.model, view, np.vstack([fixed, given]))
    gain = after[0] - before[0] + np.sum(np.where(alone, 0.0, after[1:]) - before[1:])
    return "search" if gain > 0 else "model"


def one_seed(seed: int, delay: float, out: defaultdict, when: list, odds: list) -> None:
    truth, reports, label = scene(np.random.default_rng([seed, 12]), delay)
    scan_of = np.rint(reports.t_sensed).astype(int)
    target_of = {tuple(p): int(lab) for p, lab in zip(reports.position, label, strict=True)}
    bound = known_association(reports, label)
    tracker = Recording.from_config(config(), arrival(delay))
    index_of = {tuple(p): j for j, p in enumerate(reports.position)}
    for k in range(SCANS):
        batch = reports.select((reports.t_arrival > k - 1 + 1e-9) & (reports.t_arrival <= k + 1e-9))
        published = tracker.update(float(k), batch)
        if k < 5:
            continue
        est = np.array([tr.state[:2] + (k - tr.t) * tr.state[2:] for tr in published]).reshape(-1, 2)
        x = truth[k][:, :2]
        for name, e in (("online", est), ("bound", bound[k])):
            for term, value in gospa(x, e, c=C, p=1.0).items():
                out[f"{name}_{term}"] += value
        reports_of = defaultdict(list)  # identity -> (scan, target) of its reports, by their latest association
        held_by = defaultdict(list)  # identity -> its reports (indices into ``reports``)
        for u, i in tracker.assoc.items():
            scan, y = tracker.positions[u]
            reports_of[i].append((scan, target_of[tuple(y)]))
            held_by[i].append(index_of[tuple(y)])
        view = tracker.view()
        labels = np.array([target_of[tuple(y)] for y in view[2][:view[3].n_obs]] + [-2] * (len(view[0]) - view[3].n_obs))
        rows = rows_of(view, tracker._tracks)
        majority = {i: max(set(t for _, t in r), key=[t for _, t in r].count) for i, r in reports_of.items()}
        whose = [majority.get(tr.track_id, -2) for tr in published]
        pairs, err = matched(x, est)
        _, bound_err = matched(x, bound[k])
        out["missed_bound_also"] -= MISS * (len(x) - len(bound_err))  # the bound's own misses
        for r in set(range(len(x))) - set(pairs):
            why = ("far" if r in whose else "unpublished" if any(majority.get(i) == r for i in tracker._ids)
                   else "no_track")
            if why == "no_track":
                why += f"_seen{min(int(np.sum((label == r) & (reports.t_arrival <= k + 1e-9))), 3)}"
            out[f"missed_{why}"] += MISS
            out["localisation_bound_on_missed"] -= bound_err.get(r, 0.0)
            if why.startswith("no_track"):
                when.append(k)
            mine = np.flatnonzero(labels == r)
            if why in ("no_track_seen2", "no_track_seen3") and r in bound_err and not np.isin(rows, mine).any():
                row = -np.ones(view[4], dtype=np.int64)
                row[view[1][mine]] = mine
                odds.append((scores(tracker.model, view, row[None])[0], MISS / (C - bound_err[r])))
        for c in set(range(len(published))) - set(pairs.values()):
            why = ("clutter_track" if whose[c] == -1 else
                   "duplicate" if any(whose[pairs[r]] == whose[c] for r in pairs) else "far")
            out[f"false_{why}"] += MISS
        for r, c in pairs.items():
            at, newest = max(reports_of[published[c].track_id])
            age = min(k - round(published[c].t), 3)
            key = f"localisation_{'newest_own' if newest == r else 'newest_other'}_age{age}"
            out[key] += err[r] - bound_err.get(r, 0.0)
            if newest != r:
                own = np.flatnonzero((label == r) & (scan_of == at))
                why = ("undetected" if not len(own) else
                       "arrived" if reports.t_arrival[own[0]] <= k + 1e-9 else "in_transit")
                out[f"by_own_{why}"] += err[r] - bound_err.get(r, 0.0)
            out["pairs_" + key[13:]] += 1
            group = "own" if newest == r else "other"
            js = np.array(held_by[published[c].track_id])
            missing = np.setdiff1d(np.flatnonzero((label == r) & (reports.t_arrival <= k + 1e-9)), js)
            held = ("same" if not len(missing) and np.all(label[js] == r) else "wrong" if np.any(label[js] != r)
                    else "gap" if np.any(scan_of[missing] >= scan_of[js].min()) else "late")
            out[f"{group}_track_{held}"] += err[r] - bound_err.get(r, 0.0)
            out[f"{group}_count_{held}"] += 1
            out[f"{group}_mixture"] += err[r] - min(float(np.linalg.norm(filtered(tracker.model, reports, js, k) - x[r])), C)
            if held != "same":
                why = verdict(tracker, view, rows, labels, r, tracker._ids.index(published[c].track_id))
                out[f"{group}_verdict_{why}"] += err[r] - bound_err.get(r, 0.0)


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("seeds", type=at_least(1), nargs="?", default=3, metavar="SEEDS", help="default 3")
    command.add_argument("delay", type=MEAN_DELAY, nargs="?", default=2.0, metavar="DELAY",
                         help="mean delay [scans] (default 2)")
    command.add_argument("--set", type=tracking_setting, action="append", default=[], metavar="tracking.KEY=NUMBER",
                         help="one of MCMCDA's keys (repeatable), as bench_tracking_delay.py's")
    args = command.parse_args(argv)
    set_tracking(command, args.set)
    seeds, delay = args.seeds, args.delay
    out, when, odds = defaultdict(float), [], []
    for seed in range(seeds):
        one_seed(seed, delay, out, when, odds)
    scans = seeds * (SCANS - 5)
    def part(prefix: str, scale: float = scans) -> dict:
        return {k[len(prefix):]: round(v / scale, 3) for k, v in sorted(out.items()) if k.startswith(prefix)}

    log_odds, threshold = np.array(odds).reshape(-1, 2).T
    report = {"seeds": seeds, "delay": delay,
              **{k: round(v / scans, 3) for k, v in sorted(out.items())
                 if not k.startswith(("pairs_", "by_own_", "own_", "other_"))},
              "newest_other_by_own": part("by_own_"),
              **{f"newest_{group}_split": {"by_track": part(f"{group}_track_"), "mixture": round(out[f"{group}_mixture"] / scans, 3),
                                           "eq9": part(f"{group}_verdict_"),
                                           "tracks": {k: int(v) for k, v in part(f"{group}_count_", 1).items()}}
                 for group in ("own", "other")},
              "no_track_eq9": {"cases": len(odds), "median_log_odds": float(np.median(log_odds)) if odds else None,
                               "above_gospa_threshold": int(np.sum(1 / (1 + np.exp(-log_odds)) > threshold))},
              "pairs": {k[6:]: int(v) for k, v in sorted(out.items()) if k.startswith("pairs_")},
              "no_track_scans": {"median": float(np.median(when)) if when else None, "max": max(when, default=None)}}
    report["online_minus_bound"] = {t: round(report[f"online_{t}"] - report[f"bound_{t}"], 3) for t in TERMS}
    print(json.dumps(report))


if __name__ == "__main__":
    main()
