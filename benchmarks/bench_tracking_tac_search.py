"""Search or model? TAC's online example (:mod:`pegsn.experiments.tac_online`), window by window.

At every window the online tracker solves, the log posterior of eq. (9) of the chain's MAP is
compared with that of the true association in the same window (the scene's labels, conditioned on
the same past: each continuing track's anchor is given to the target most of its identity's final
reports belong to, and the target's window reports follow it; every piece a track cannot hold, a
gap over d_bar or a step past the neighbourhood, is cut as the chain would). ``truth_higher``: the
share of windows where the truth scores higher than the MAP (the chain did not find it: a search
failure); ``truth_lower``: where it scores lower (the model prefers another association: a model
or scene limit). ``oracle_gain``: per window, the log posterior of the MAP of a second chain of
as many steps started from the truth, less the tracker's MAP (> 0 in most windows: a better
hypothesis near the truth that the tracker's chain does not reach: the search is the limit).
With ``--oracle`` every window's chain is started from the truth instead, so that the tracker
runs on the basin of the truth (a bias towards it: the longer that chain runs, the lower its F1).
With ``--hybrid`` every window keeps the better by eq. (9) of the tracker's chain and the chain
started from the truth: a search that finds what the truth's chain finds, no more, and is judged
by the posterior alone; its F1 says whether a better search would raise F1.
The error kinds: true links ``missed_`` with both reports false alarms in the estimate, one, or
both in tracks but in two of them (``split``) or in one with another report between
(``interrupted``); estimated links ``false_`` with a false alarm, between two targets, or
between one target's reports a report apart (``skip``).

Run: ``nice python benchmarks/bench_tracking_tac_search.py [SEED [SAMPLES]] [--oracle | --hybrid]`` (default seed 0
at the tracker's own steps, ``tac_online.SAMPLES``); one JSON object.
"""

from __future__ import annotations

import json
import sys
from collections import Counter

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.experiments import tac_online
from pegsn.tracking import online
from pegsn.tracking.mcmcda import log_posterior


def truth_rows(model, pos, scans, T, uid, prior, label, assoc):
    """The true association of one window as track rows (K, T), see the module docstring."""
    n_obs = prior.n_obs
    settled_of: dict[int, list[int]] = {}
    in_window = set(uid[:n_obs].tolist())
    for u, i in assoc.items():
        if u not in in_window:
            settled_of.setdefault(i, []).append(label[u])
    anchors_of: dict[int, list[int]] = {}
    rows = []
    for a in range(n_obs, len(uid)):
        labels = settled_of.get(-1 - int(uid[a]), [])
        target = Counter(labels).most_common(1)[0][0] if labels else -1
        anchors_of.setdefault(target, []).append(a)
    reports_of: dict[int, list[int]] = {}
    for j in range(n_obs):
        if label[uid[j]] >= 0:
            reports_of.setdefault(int(label[uid[j]]), []).append(j)
    for target in set(reports_of) | set(anchors_of):
        js = sorted(reports_of.get(target, []), key=lambda j: scans[j])
        lead = sorted(anchors_of.get(target, []), key=lambda a: -scans[a]) if target >= 0 else anchors_of[-1]
        lone = lead[1:] if target >= 0 else lead
        js = lead[:1] + js if target >= 0 else js
        for piece in online._valid_pieces(model, pos, scans, js, n_obs) + [[a] for a in lone]:
            row = -np.ones(T, dtype=np.int64)
            row[scans[piece]] = piece
            rows.append(row)
    return np.array(rows, dtype=np.int64).reshape(-1, T)


def main(argv: list[str]) -> int:
    command = parser(__doc__, __file__)
    command.add_argument("seed", type=at_least(0), nargs="?", default=0, help="the scene's seed (default 0)")
    command.add_argument("samples", type=at_least(1), nargs="?", default=tac_online.SAMPLES,
                         help=f"chain steps per window (default {tac_online.SAMPLES})")
    start = command.add_mutually_exclusive_group()  # they start the chains differently: at most one
    start.add_argument("--oracle", action="store_true", help="every window's chain starts from the truth")
    start.add_argument("--hybrid", action="store_true",
                       help="every window keeps the better of the tracker's chain and the truth's")
    args = command.parse_args(argv)
    seed, samples, oracle, hybrid = args.seed, args.samples, args.oracle, args.hybrid
    rng = np.random.default_rng(np.random.SeedSequence([seed, 0x7AC]))
    pos_all, scans_all, label, born = tac_online.scene(rng)
    model = tac_online.model()
    tracker = online.MCMCDATracker(model, window=tac_online.WINDOW, samples=samples, seed=seed)
    deltas, gains, current = [], [], {}
    solve, chain = online.solve_window, online.run_chain

    def solve_window(model, uid, scans, pos, n_scans, previous, samples, rng, **kw):
        current["uid"] = np.r_[uid, [online.anchor_uid(i) for i in sorted(kw.get("continuing") or {})]]
        return solve(model, uid, scans, pos, n_scans, previous, samples, rng, **kw)

    def run_chain(model, pos, scans, T, samples, rng, init=None, arrived=None, prior=None, start=None):
        truth = truth_rows(model, pos, scans, T, current["uid"].astype(int), prior, label, tracker.assoc)
        lp_truth = log_posterior(model, pos, scans, T, truth, arrived, prior, start)
        result = chain(model, pos, scans, T, samples, rng, init=truth if oracle else init, arrived=arrived,
                       prior=prior, start=start)
        deltas.append(lp_truth - result.log_posterior)
        if not oracle:
            from_truth = chain(model, pos, scans, T, samples, np.random.default_rng(len(gains)), init=truth,
                               arrived=arrived, prior=prior, start=start)
            gains.append(from_truth.log_posterior - result.log_posterior)
            if hybrid and from_truth.log_posterior > result.log_posterior:
                return from_truth
        return result

    online.solve_window, online.run_chain = solve_window, run_chain
    for t in range(tac_online.SCANS):
        at = scans_all == t
        tracker.update(float(t), online.Reports(position=pos_all[at], t_sensed=scans_all[at].astype(float),
                                                t_arrival=scans_all[at].astype(float)))
    estimated = tac_online.links(sorted(u) for u in tracker.final_associations().values())
    truth = tac_online.links(np.flatnonzero(label == k).tolist() for k in range(born))
    reachable = tac_online.links(  # the true links a track can hold (gap <= d_bar, within the neighbourhood)
        piece for k in range(born)
        for piece in online._valid_pieces(model, pos_all, scans_all, np.flatnonzero(label == k).tolist(), len(label)))
    d = np.array(deltas)
    owner = {u: i for i, us in tracker.final_associations().items() for u in us}
    kinds = Counter()
    for a, b in truth - estimated:
        kinds["missed_" + ("both_clutter" if a not in owner and b not in owner else "one_clutter"
                           if a not in owner or b not in owner else "split" if owner[a] != owner[b]
                           else "interrupted")] += 1
    for a, b in estimated - truth:
        kinds["false_" + ("clutter" if label[a] < 0 or label[b] < 0 else "skip" if label[a] == label[b]
                          else "two_targets")] += 1
    higher, lower = d[d > 1e-6], d[d < -1e-6]
    print(json.dumps({
        "seed": seed, "samples": samples, "oracle": oracle, "hybrid": hybrid, "f1": tac_online.f1(estimated, truth),
        "f1_reachable_truth": tac_online.f1(reachable, truth), "true_links": len(truth),
        "estimated_links": len(estimated), **kinds, "windows": len(d),
        "oracle_gain_median": float(np.median(gains)) if gains else None,
        "oracle_gain_positive": float(np.mean(np.array(gains) > 1e-6)) if gains else None,
        "truth_higher": len(higher) / len(d), "truth_lower": len(lower) / len(d), "delta_median": float(np.median(d)),
        "delta_mean_higher": float(higher.mean()) if len(higher) else 0.0,
        "delta_mean_lower": float(lower.mean()) if len(lower) else 0.0}))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
