"""Is MCMCDA's F1 on TAC's V-C scene limited by the search or by the model?

Per case of :mod:`pegsn.experiments.tracking_f1` (K = 10, p_d = 0.9, false alarms per scan as
given), the chain is run from the multi-scan nearest-neighbour seed at each number of samples,
and its MAP is scored by eq. (9) against the true association (every target's reports as one
track, cut where two consecutive reports are farther apart than v_bar allows, so that it is a
hypothesis the chain can reach; ``unreachable_links`` counts those cuts: the scene's velocity
random walk outruns v_bar = 100 m/s, so even a perfect search scores F1 below 1).
``map_minus_truth`` < 0: the posterior prefers the truth and the chain did not find it
(search-limited); > 0: the model prefers a wrong association (model-limited).

Run: ``nice python benchmarks/bench_tracking_vc_search.py CASES FALSE_ALARMS... [--samples N...]``;
prints one JSON object, one entry per (false alarms, samples) with means over the cases.
"""

from __future__ import annotations

import json

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.experiments import tracking_f1 as vc
from pegsn.tracking.mcmcda import run_chain
from pegsn.tracking.mcmcda.model import log_posterior
from pegsn.tracking.online import _valid_pieces, greedy_seed

K = 10


def truth_tracks(model, pos: np.ndarray, scans: np.ndarray, label: np.ndarray) -> tuple[np.ndarray, int]:
    """The reachable truth: (tracks, SCANS) rows of report indices (-1 where unseen), each
    target's reports cut where a track cannot follow them (:func:`pegsn.tracking.online._valid_pieces`),
    pieces of one report left as false alarms; and the number of cuts."""
    rows, cuts = [], 0
    for target in np.unique(label[label >= 0]):
        js = np.flatnonzero(label == target)
        js = js[np.argsort(scans[js], kind="stable")].tolist()
        pieces = _valid_pieces(model, pos, scans, js, len(scans))
        cuts += len(js) - 1 - sum(len(piece) - 1 for piece in pieces)  # links not kept in a piece
        for piece in pieces:
            row = np.full(vc.SCANS, -1)
            row[scans[piece]] = piece
            rows.append(row)
    return np.array(rows).reshape(-1, vc.SCANS), cuts


def one_case(seed: int, false_alarms: float, samples: int) -> dict[str, float]:
    pos, scans, label, rng = vc.case_scene(K, seed, false_alarms)
    model = vc.model_for(K, false_alarms)
    truth, cuts = truth_tracks(model, pos, scans, label)
    found = run_chain(model, pos, scans, vc.SCANS, samples, rng, init=greedy_seed(model, pos, scans, vc.SCANS))
    score = lambda tracks: log_posterior(model, pos, scans, vc.SCANS, tracks)  # noqa: E731
    return {"f1": vc.f1(vc.links_of_tracks(found.tracks), vc.true_links(scans, label)),
            "map_minus_truth": score(found.tracks) - score(truth),
            "f1_reachable_truth": vc.f1(vc.links_of_tracks(truth), vc.true_links(scans, label)),
            "unreachable_links": cuts}


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("cases", type=at_least(1), help="seeded scenes per point")
    most = (1000, f"{1000 * vc.SCANS:,} false reports a window: the neighbourhood tables take time in the square "
                  "of the reports")
    command.add_argument("false_alarms", type=at_least(0, float, at_most=most), nargs="+", metavar="FALSE_ALARMS",
                         help="false alarms per scan, one point each")
    command.add_argument("--samples", type=at_least(1), nargs="+", default=[50_000, 500_000],
                         help="the chain's steps, one point each (default 50000 500000)")
    args = command.parse_args(argv)
    out = []
    for false_alarms in args.false_alarms:
        for samples in args.samples:
            runs = [one_case(seed, false_alarms, samples) for seed in range(args.cases)]
            gap = np.array([r["map_minus_truth"] for r in runs])
            out.append({"false_alarms": false_alarms, "samples": samples, "cases": args.cases,
                        "f1": float(np.mean([r["f1"] for r in runs])),
                        "map_minus_truth": float(gap.mean()), "truth_preferred": int((gap < 0).sum()),
                        "f1_reachable_truth": float(np.mean([r["f1_reachable_truth"] for r in runs])),
                        "unreachable_links": float(np.mean([r["unreachable_links"] for r in runs]))})
    print(json.dumps({"K": K, "points": out}, indent=1))


if __name__ == "__main__":
    main()
