"""The game with MCMCDA against the game with GNN on paired seeds: tracking GOSPA and time to capture all.

Cases: ``harsh`` (network.p_te = 0.2, p_de = 0.3, false_alarm_rate = 3; issue 12) and ``default``.
Prints one JSON object: per tracker mean [95% t interval] of the tracking GOSPA and of the time to
capture all (games that captured all), the paired differences MCMCDA - GNN, and each game's
GOSPA and time to capture all (``per_seed``) to pair two runs (code before and after a change).

Run: ``nice python benchmarks/bench_game_trackers.py harsh 40`` or ``... default 20`` (the README's
rows); with no arguments ``default 3``, a quick look.
"""
import json

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path
from scipy import stats

from pegsn import config, sim

CASES = {"harsh": ["network.p_te=0.2", "network.p_de=0.3", "network.false_alarm_rate=3"], "default": []}


def ci(x):
    x = np.asarray(x, float); h = stats.t.ppf(0.975, len(x) - 1) * x.std(ddof=1) / np.sqrt(len(x))
    return [round(x.mean(), 3), round(x.mean() - h, 3), round(x.mean() + h, 3)]


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("case", nargs="?", choices=CASES, default="default", help="default: default")
    command.add_argument("seeds", type=at_least(2), nargs="?", default=3,
                         help="paired seeds 0..SEEDS-1 (default 3; at least 2, for the intervals)")
    args = command.parse_args(argv)
    name, seeds = args.case, args.seeds
    rows = {m: [] for m in ("mcmcda", "gnn")}
    for seed in range(seeds):
        for m in rows:
            s = sim.run(config.load(overrides=CASES[name] + [f"tracking.method={m}"], seed=seed)).summary()
            rows[m].append(s)
    out = {"case": name, "seeds": seeds}
    for m, r in rows.items():
        ttc = [s["time_to_capture_all"] for s in r]
        out[m] = {"gospa": ci([s["tracking_gospa_mean"] for s in r]), "all_captured": sum(t is not None for t in ttc),
                  "ttc": ci([t for t in ttc if t is not None]) if any(t is not None for t in ttc) else None}
    out["paired_gospa_mcmcda_minus_gnn"] = ci([a["tracking_gospa_mean"] - b["tracking_gospa_mean"] for a, b in zip(rows["mcmcda"], rows["gnn"])])
    both = [(a["time_to_capture_all"], b["time_to_capture_all"]) for a, b in zip(rows["mcmcda"], rows["gnn"]) if a["time_to_capture_all"] and b["time_to_capture_all"]]
    out["paired_ttc_mcmcda_minus_gnn"] = ci([a - b for a, b in both]) if len(both) > 1 else None
    out["paired_ttc_n"] = len(both)
    out["per_seed"] = {m: [[round(s["tracking_gospa_mean"], 4), s["time_to_capture_all"]] for s in r] for m, r in rows.items()}
    print(json.dumps(out))


if __name__ == "__main__":
    main()
