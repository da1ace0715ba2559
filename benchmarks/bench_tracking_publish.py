"""The online MCMCDA's publishing step: cached folds against re-folding every window report.

Each scan :meth:`~pegsn.tracking.online.MCMCDATracker.update` publishes every confirmed track's
state: its identity's settled filter folded with the track's reports in the window. The
tracker keeps those folds per identity (:class:`~pegsn.tracking.online.FoldChain`), so a report
is folded once; the baseline, measured in the same run on the same reports, re-folds every
window report of every confirmed track at every scan (what the tracker did before). Both must
publish bit-identical tracks. Scene: ``TARGETS`` targets of model (22) over a square of 60 m
per target, p_d 0.9, 1 false alarm per 1000 m^2 per scan, r = 1.25 m, no delay, ``SCANS`` scans;
200 chain steps per window (the publishing step's cost does not depend on them).

Run: ``nice python benchmarks/bench_tracking_publish.py [TARGETS] [SCANS]`` (default 50, 30);
prints one JSON object: seconds spent publishing (and in the whole update) per tracker, their
ratio, and whether the published tracks are identical.
"""

from __future__ import annotations

import json
import time

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.config import build
from pegsn.network.base import Reports
from pegsn.tracking import MCMCDATracker, kalman
from pegsn.tracking.online import FoldChain


class RefoldingTracker(MCMCDATracker):
    """The baseline: every window report folded anew at every scan (a fresh chain each time, which
    the tracker's chain also holds for the mixture over a track's newest report)."""

    def _fold_window(self, track_id, before, uids, scans, pos):
        self._folds[track_id] = FoldChain(before)
        return super()._fold_window(track_id, before, uids, scans, pos)


def scene(targets: int, scans: int, rng: np.random.Generator) -> tuple[float, list[Reports]]:
    side = float(np.sqrt(targets) * 60.0)
    x = np.column_stack([rng.uniform(0, side, (targets, 2)), rng.normal(0, 0.5, (targets, 2))])
    batches = []
    for k in range(scans):
        seen = x[rng.random(targets) < 0.9, :2]
        ys = np.vstack([seen + rng.normal(0, 1.25, seen.shape),
                        rng.uniform(0, side, (rng.poisson(side * side / 1000), 2))])
        batches.append(Reports(position=ys, t_sensed=np.full(len(ys), float(k)), t_arrival=np.full(len(ys), float(k))))
        x = kalman.sample_step(x, 1.0, 0.05, rng)
    return side, batches


def run(cls, config, batches) -> tuple[list, float, float]:
    tracker = cls.from_config(config)
    publish, spent = tracker._publish, [0.0]

    def timed(*args):
        started = time.perf_counter()
        out = publish(*args)
        spent[0] += time.perf_counter() - started
        return out

    tracker._publish = timed
    out, started = [], time.perf_counter()
    for k, batch in enumerate(batches):
        out.append([(tr.track_id, tr.t, tr.state.tobytes(), tr.covariance.tobytes()) for tr in tracker.update(float(k), batch)])
    return out, spent[0], time.perf_counter() - started


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("targets", type=at_least(1), nargs="?", default=50, metavar="TARGETS", help="default 50")
    command.add_argument("scans", type=at_least(1), nargs="?", default=30, metavar="SCANS", help="default 30")
    args = command.parse_args(argv)
    targets, scans = args.targets, args.scans
    side, batches = scene(targets, scans, np.random.default_rng(12))
    config = build({"tracking": {"method": "mcmcda", "samples": 200}, "region": {"width": side, "height": side},
                    "network": {"p_d": 0.9, "false_alarm_rate": side * side / 1000}})
    run(MCMCDATracker, config, batches[:3])  # compile
    cached, t_cached, u_cached = run(MCMCDATracker, config, batches)
    refold, t_refold, u_refold = run(RefoldingTracker, config, batches)
    print(json.dumps({"targets": targets, "scans": scans, "confirmed_at_end": len(cached[-1]),
                      "publish_s": {"cached": round(t_cached, 3), "refolding": round(t_refold, 3)},
                      "update_s": {"cached": round(u_cached, 3), "refolding": round(u_refold, 3)},
                      "publish_ratio_refolding_over_cached": round(t_refold / t_cached, 2),
                      "identical": cached == refold}))


if __name__ == "__main__":
    main()
