"""Hierarchical MCMCDA (one chain per supernode area) against the flat chain in N v N games, per node count.

Each N of ``--sizes`` is the game of ``bench_scale.scaled(N)`` (400 N / 5 nodes: 4,000 at N = 50, 8,000
at 100, 16,000 at 200) played once with ``tracking.method = mcmcda`` and once with
``mcmcda-hierarchical`` on the same seed, the two in turn (the order alternating per seed, so that a
drift of the machine's load falls on both), for ``--seconds`` of simulated time. Per pair: each
tracker's seconds in the tracking layer and the game's wall time, their ratios (hierarchical over
flat: below 1 the hierarchy is faster), the mean tracking GOSPA and the captures. A short game under
each tracker first pays numba's compile. Prints JSON lines,
then a summary per size: the crossover is the smallest node count whose tracking ratio is below 1.

    .venv/bin/python benchmarks/bench_hierarchical.py [--sizes 50 100 200] [--seeds 1] [--seconds 30]
"""

from __future__ import annotations

import json

import numpy as np
from _args import GAME_SECONDS, at_least, parser  # the script's folder is on sys.path
from bench_scale import play

METHODS = ("mcmcda", "mcmcda-hierarchical")


def pair(n: int, seed: int, seconds: float) -> dict:
    """One seed of the N v N game under both trackers, in turn."""
    order = METHODS if seed % 2 == 0 else METHODS[::-1]
    games = {method: play(n, seed, [f"tracking.method={method}", f"sim.duration_s={seconds}"]) for method in order}
    flat, hier = games["mcmcda"], games["mcmcda-hierarchical"]
    tracking = {method: g["share"]["tracking"] * g["wall_s"] for method, g in games.items()}
    return {"n": n, "nodes": flat["nodes"], "seed": seed, "load_1min": [flat["load_1min"], hier["load_1min"]],
            "tracking_s": {m: round(t, 2) for m, t in tracking.items()},
            "wall_s": {m: g["wall_s"] for m, g in games.items()},
            "tracking_ratio": round(tracking["mcmcda-hierarchical"] / tracking["mcmcda"], 3),
            "wall_ratio": round(hier["wall_s"] / flat["wall_s"], 3),
            "gospa": {m: g["tracking_gospa_mean"] and round(g["tracking_gospa_mean"], 3) for m, g in games.items()},
            "captured": {m: g["captured"] for m, g in games.items()}, "evaders": flat["evaders"]}


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--sizes", type=at_least(1), nargs="*", default=[50, 100, 200], metavar="N",
                         help="N of the N v N games (default 50 100 200)")
    command.add_argument("--seeds", type=at_least(1), default=1)
    command.add_argument("--seconds", type=GAME_SECONDS, default=30.0,
                         help="simulated seconds per game (default 30)")
    args = command.parse_args(argv)
    for method in METHODS:  # numba's compile (or cache load) is paid here, not by the first pair
        play(5, 0, [f"tracking.method={method}", "sim.duration_s=3"])
    rows = []
    for n in args.sizes:
        for seed in range(args.seeds):
            rows.append(pair(n, seed, args.seconds))
            print(json.dumps(rows[-1]), flush=True)
    summary = {}
    for n in args.sizes:
        mine = [r for r in rows if r["n"] == n]
        summary[mine[0]["nodes"]] = {"tracking_ratio": float(np.median([r["tracking_ratio"] for r in mine])),
                                     "wall_ratio": float(np.median([r["wall_ratio"] for r in mine]))}
    faster = [nodes for nodes, s in summary.items() if s["tracking_ratio"] < 1]
    print(json.dumps({"per_nodes": summary, "crossover_nodes": min(faster) if faster else None}, indent=1))


if __name__ == "__main__":
    main()
