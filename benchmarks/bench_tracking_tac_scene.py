"""How F1 on TAC's online example depends on the target dynamics we had to choose.

The paper's region, 100 scans, 380 targets expected, p_d 0.7, 30 false alarms a scan and window
14 stay; the dynamics (:class:`~pegsn.experiments.tac_online.TacScene`), which the paper's
available text does not give, vary one value at a time around ours (r 0.5 m, q 0.1, initial
velocity std 1 m/s per axis, p_z 0.05), by factors of 2 (p_z at 0.01, 0.02 and 0.1, the first
the author's MATLAB code's), the tracker always on the scene's own model. ``matlab_demo`` is a scene after the
author's later MATLAB code (``gen_trajectory``, Oh 2010, not the paper) at the values of its demo
on the same 100 m region (vmin 1, vmax 5 m/s): every target starts at 3 m/s, the middle of
[1, 5], in a uniform direction; Q = R = (3 / 10)^2 per axis; its life is exponential with a mean
of the scene's length, here 100 scans (p_z 0.01, also its tracker's); it ends when its speed
leaves [1, 5] m/s; births over the whole region (the code's central sub-square of births is
min(1, 3 m/s x 100 scans / 100 m) = 1 times the region's side). Not taken from that code: its fixed number of
targets with uniform birth times (ours: 3.8 a scan, Poisson), and its minimum track length,
which rejects every shorter target (30 of 50 scans in the demo; the paper's example's is unknown).

Per setting, over the seeds (the scene's and the tracker's, as in ``tac_online``): F1 mean and per
seed, whether the mean reaches the published 0.91, the tracker's seconds a scene (and as a ratio to
``ours`` in the same run: ``ours`` always runs, the settings take turns seed by seed, after an
untimed scene that loads the compiled kernels), and from ``bench_tracking_tac_errors.py``'s scores
of the whole scene as one window under eq. (9): the MAP's log posterior less the truth's (> 0: eq.
(9) prefers the MAP's errors to the truth), the true tracks scoring below 0 (eq. (9) prefers their
reports as false alarms), and the targets born.

Run: ``nice python benchmarks/bench_tracking_tac_scene.py [SEED ...] [--samples N] [--only NAME,...]``
(quick defaults: seed 0, 4,000 steps a window; the README's row: ``0 1 2 --samples 40000``, about
15 s a scene at load 1.5); one JSON line a setting at the end, and a line a scene on standard
error as it goes.
"""

from __future__ import annotations

import json
import sys
from dataclasses import asdict, replace

import numpy as np

from _args import at_least, names, parser  # this folder: run as a script
from bench_tracking_tac_errors import scene_scores, tracked_scene
from pegsn.experiments import tac_online as tac
from pegsn.experiments.tracking_f1 import f1

OURS = tac.TacScene()
SETTINGS: dict[str, tac.TacScene] = {
    "ours": OURS,
    "r_std=0.25": replace(OURS, r_std=0.25), "r_std=1": replace(OURS, r_std=1.0),
    "q_std=0.05": replace(OURS, q_std=0.05), "q_std=0.2": replace(OURS, q_std=0.2),
    "speed_std=0.5": replace(OURS, speed_std=0.5), "speed_std=2": replace(OURS, speed_std=2.0),
    "p_z=0.01": replace(OURS, p_z=0.01), "p_z=0.02": replace(OURS, p_z=0.02), "p_z=0.1": replace(OURS, p_z=0.1),
    "matlab_demo": replace(OURS, p_z=0.01, q_std=0.3, r_std=0.3, speed=3.0, speed_range=(1.0, 5.0)),
}
PUBLISHED_F1 = 0.91


def measure(dynamics: tac.TacScene, seed: int, samples: int) -> dict:
    """One scene of ``dynamics``, tracked: F1, the tracker's seconds and eq. (9)'s verdicts."""
    s = tracked_scene(seed, samples, dynamics)
    scored = scene_scores(s)
    return {"f1": f1(tac.links(s.groups), tac.links(s.true_groups())), "seconds": s.seconds,
            "map_minus_truth": scored["map_minus_truth"], "true_tracks_below_0": scored["true_tracks_below_0"],
            "targets": s.born}


def summary(name: str, seeds: list[int], samples: int, runs: list[dict], ours_seconds: float) -> dict:
    """The JSON line of setting ``name`` from its ``runs`` (one a seed; the module docstring)."""
    f1s, seconds = [r["f1"] for r in runs], [r["seconds"] for r in runs]
    return {"setting": name, "dynamics": asdict(SETTINGS[name]), "seeds": seeds, "samples": samples,
            "f1": round(float(np.mean(f1s)), 4), "f1_seeds": [round(x, 4) for x in f1s],
            "f1_at_least_0.91": bool(np.mean(f1s) >= PUBLISHED_F1),
            "seconds": round(float(np.mean(seconds)), 2), "seconds_seeds": [round(x, 2) for x in seconds],
            "seconds_vs_ours": round(float(np.mean(seconds)) / ours_seconds, 2),
            **{key: [r[key] for r in runs] for key in ("map_minus_truth", "true_tracks_below_0", "targets")}}


def main(argv: list[str]) -> int:
    command = parser(__doc__, __file__)
    command.add_argument("seeds", type=at_least(0), nargs="*", default=[0], metavar="SEED",
                         help="scene seeds, tac_online's (default 0)")
    command.add_argument("--samples", type=at_least(1), default=4000,
                         help=f"the chain's steps a window (default 4000; tac_online's is {tac.SAMPLES})")
    command.add_argument("--only", type=names(SETTINGS), default=list(SETTINGS), metavar="NAME,...",
                         help=f"the settings besides ours, from: {', '.join(SETTINGS)} (default all)")
    args = command.parse_args(argv)
    chosen = ["ours"] + [n for n in dict.fromkeys(args.only) if n != "ours"]
    measure(OURS, args.seeds[0], 1)  # untimed: numba's kernels load before the first timed scene
    runs: dict[str, list[dict]] = {name: [] for name in chosen}
    for seed in args.seeds:  # the settings take turns, so that each one's time meets ours' load
        for name in chosen:
            runs[name].append(measure(SETTINGS[name], seed, args.samples))
            print(f"{name}, seed {seed}: F1 {runs[name][-1]['f1']:.4f} in {runs[name][-1]['seconds']:.1f} s",
                  file=sys.stderr, flush=True)
    ours_seconds = float(np.mean([r["seconds"] for r in runs["ours"]]))
    for name in chosen:
        print(json.dumps(summary(name, args.seeds, args.samples, runs[name], ours_seconds)))
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
