"""Where online MCMCDA loses against the known-association bound on the delay benchmark's scene.

For each scan from 5 on, the GOSPA (c = 10, p = 1) of the tracks the online tracker published
(``bench_tracking_delay.pegsn_online``) and of the bound (``known_association``: the same filter
on each target's own arrived reports) is split into terms, and the online excess is attributed:

* ``missed``: a target unmatched because no track of the MAP is mostly its reports
  (``no_track_seen0``, ``1``, ``2``, ``3``: by how many of its reports had arrived by then, 3
  meaning 3 or more; the bound publishes a target from 2), because such a track is not published (``unpublished``: too few reports or
  too many misses), or because its published estimate is c or more away (``far``);
* ``false``: a published estimate matched to no target, as a track mostly of false alarms
  (``clutter_track``), a second track of a matched target (``duplicate``), or a far estimate;
* ``localisation``: per matched pair, online error minus the bound's error for that target (0
  where the bound has none), split by whether the track's newest report is its target's own
  (``newest_own``) or not, and by the age of that report (scans since it was sensed, 3 meaning
  3 or more); less the bound's error on the targets online misses (``bound_on_missed``).
  ``newest_other_by_own`` splits the ``newest_other`` part again, by the target's own report at
  that newest scan: ``arrived`` (online had it and took another), ``in_transit`` (sensed, not
  arrived yet: information the base station does not have) or ``undetected`` (no report).

Per-scan means over the scans and seeds, so the parts of each term add up to its excess
(``online_minus_bound``); ``no_track_scans`` gives the median and last scan of those misses.

Run: ``nice python benchmarks/bench_tracking_online_loss.py [SEEDS] [DELAY]``; prints one JSON object. The
README's rows use ``20 2`` and ``20 1``; the defaults, 3 seeds at mean delay 2, are a quick look.
"""

from __future__ import annotations

import json
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _args import at_least, parser  # noqa: E402
from bench_tracking_delay import SCANS, TERMS, arrival, config, known_association, scene  # noqa: E402

from pegsn.tracking import MCMCDATracker  # noqa: E402
from pegsn.tracking.metrics import gospa  # noqa: E402
from pegsn.tracking.metrics import _assignment as assignment  # noqa: E402

C, MISS = 10.0, 5.0  # cut-off; the cost of a missed target or a false estimate (c / alpha)


def matched(truth: np.ndarray, est: np.ndarray) -> tuple[dict[int, int], dict[int, float]]:
    """GOSPA's pairs below the cut-off: target -> estimate, and target -> its error."""
    cost, rows, cols = assignment(truth, est, C, 1.0)
    pairs = {int(r): int(c) for r, c in zip(rows, cols, strict=True) if cost[r, c] < C}
    return pairs, {r: float(cost[r, c]) for r, c in pairs.items()}


def one_seed(seed: int, delay: float, out: defaultdict, when: list) -> None:
    truth, reports, label = scene(np.random.default_rng([seed, 12]), delay)
    scan_of = np.rint(reports.t_sensed).astype(int)
    target_of = {tuple(p): int(lab) for p, lab in zip(reports.position, label, strict=True)}
    bound = known_association(reports, label)
    tracker = MCMCDATracker.from_config(config(), arrival(delay))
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
        for u, i in tracker.assoc.items():
            scan, y = tracker.positions[u]
            reports_of[i].append((scan, target_of[tuple(y)]))
        majority = {i: max(set(t for _, t in r), key=[t for _, t in r].count) for i, r in reports_of.items()}
        whose = [majority.get(tr.track_id, -2) for tr in published]
        pairs, err = matched(x, est)
        _, bound_err = matched(x, bound[k])
        for r in set(range(len(x))) - set(pairs):
            why = ("far" if r in whose else "unpublished" if any(majority.get(i) == r for i in tracker._ids)
                   else "no_track")
            if why == "no_track":
                why += f"_seen{min(int(np.sum((label == r) & (reports.t_arrival <= k + 1e-9))), 3)}"
            out[f"missed_{why}"] += MISS
            out["localisation_bound_on_missed"] -= bound_err.get(r, 0.0)
            if why.startswith("no_track"):
                when.append(k)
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


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("seeds", type=at_least(1), nargs="?", default=3, metavar="SEEDS", help="default 3")
    command.add_argument("delay", type=at_least(0, float), nargs="?", default=2.0, metavar="DELAY",
                         help="mean delay [scans] (default 2)")
    args = command.parse_args(argv)
    seeds, delay = args.seeds, args.delay
    out, when = defaultdict(float), []
    for seed in range(seeds):
        one_seed(seed, delay, out, when)
    scans = seeds * (SCANS - 5)
    report = {"seeds": seeds, "delay": delay,
              **{k: round(v / scans, 3) for k, v in sorted(out.items()) if not k.startswith(("pairs_", "by_own_"))},
              "newest_other_by_own": {k[7:]: round(v / scans, 3) for k, v in sorted(out.items())
                                      if k.startswith("by_own_")},
              "pairs": {k[6:]: int(v) for k, v in sorted(out.items()) if k.startswith("pairs_")},
              "no_track_scans": {"median": float(np.median(when)) if when else None, "max": max(when, default=None)}}
    report["online_minus_bound"] = {t: round(report[f"online_{t}"] - report[f"bound_{t}"], 3) for t in TERMS}
    print(json.dumps(report))


if __name__ == "__main__":
    main()
