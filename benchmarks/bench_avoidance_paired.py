"""An avoidance scenario of one tree against another's, paired by seed: the capture penalty of both
layers against none, separations, and the time to capture all (issue 14's "the same penalties or better").

``rows NAME SEEDS`` plays scenario NAME (``pegsn avoidance``'s: swap, cross3, game, ring) at seeds
0..SEEDS-1, modes none and both, in the tree on PYTHONPATH, and prints its per-seed rows as JSON;
``pair OLD.json NEW.json`` prints one JSON object: per tree the median penalty [95% bootstrap
interval], mean penalty, games closer than epsilon and the smallest separation, and NEW - OLD paired
by seed (penalty points and time to capture all, bootstrap intervals).

Run: ``PYTHONPATH=OLD/src python benchmarks/bench_avoidance_paired.py rows game 200 > old.json``, the
same in this tree, then ``python benchmarks/bench_avoidance_paired.py pair old.json new.json``.
"""
import argparse
import json

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

BOOTSTRAP = 4000
EPSILON = 1.0  # pursuers.safe_distance's default [m]


def rows(name: str, seeds: int) -> dict:
    from pegsn.experiments import avoidance

    played = avoidance.monte_carlo(name, range(seeds), modes=["none", "both"])
    keep = ("seed", "time_to_capture_all", "min_separation")
    return {mode: [{key: game[key] for key in keep} for game in games] for mode, games in played.items()}


def penalties(tree: dict) -> dict[int, float]:
    """seed -> time to capture all with both layers over that with none, less 1 (games both finish)."""
    base = {game["seed"]: game["time_to_capture_all"] for game in tree["none"]}
    return {game["seed"]: game["time_to_capture_all"] / base[game["seed"]] - 1 for game in tree["both"]
            if game["time_to_capture_all"] is not None and base.get(game["seed"]) is not None}


def interval(values: np.ndarray, statistic, rng: np.random.Generator) -> list[float]:
    boots = [statistic(rng.choice(values, len(values))) for _ in range(BOOTSTRAP)]
    return [round(float(x), 4) for x in np.percentile(boots, [2.5, 97.5])]


def pair(old: dict, new: dict) -> dict:
    rng = np.random.default_rng(0)
    out = {}
    for label, tree in (("old", old), ("new", new)):
        pen = np.array(list(penalties(tree).values()))
        both = tree["both"]
        out[label] = {"games": len(both), "capture_all": sum(g["time_to_capture_all"] is not None for g in both),
                      "penalty_median": round(float(np.median(pen)), 4), "penalty_median_ci": interval(pen, np.median, rng),
                      "penalty_mean": round(float(pen.mean()), 4),
                      "closer_than_epsilon": sum(g["min_separation"] < EPSILON for g in both),
                      "min_separation": round(min(g["min_separation"] for g in both), 3)}
    p_old, p_new = penalties(old), penalties(new)
    common = sorted(set(p_old) & set(p_new))
    diff = np.array([p_new[s] - p_old[s] for s in common])
    t_old = {g["seed"]: g["time_to_capture_all"] for g in old["both"]}
    t_new = {g["seed"]: g["time_to_capture_all"] for g in new["both"]}
    finished = [s for s in t_new if t_new[s] is not None and t_old.get(s) is not None]
    dt = np.array([t_new[s] - t_old[s] for s in finished])
    out["paired"] = {"games": len(common), "changed": int((diff != 0).sum()),
                     "penalty_mean_diff": round(float(diff.mean()), 4), "penalty_mean_diff_ci": interval(diff, np.mean, rng),
                     "capture_all_games": len(finished), "time_to_capture_all_diff_s": round(float(dt.mean()), 3),
                     "time_to_capture_all_diff_ci": interval(dt, np.mean, rng)}
    return out


def tree_rows(path: str) -> dict:
    """An argparse type: a file of ``rows``'s output."""
    try:
        with open(path) as file:
            tree = json.load(file)
    except OSError as error:
        raise argparse.ArgumentTypeError(f"cannot read {path} ({error.strerror})") from None
    except ValueError:
        raise argparse.ArgumentTypeError(f"{path} is not JSON") from None
    if not (isinstance(tree, dict) and {"none", "both"} <= tree.keys()):
        raise argparse.ArgumentTypeError(f"{path} is not the output of `rows` (modes none and both)")
    return tree


def main(argv: list[str] | None = None) -> None:
    from pegsn.experiments.avoidance import SCENARIOS

    command = parser(__doc__, __file__)
    commands = command.add_subparsers(dest="command", required=True, metavar="{rows,pair}",
                                      parser_class=type(command))
    played = commands.add_parser("rows", help="play a scenario in this tree")
    played.add_argument("name", choices=SCENARIOS, help="the scenario")
    played.add_argument("seeds", type=at_least(1), help="seeds 0..SEEDS-1")
    paired = commands.add_parser("pair", help="pair two trees' rows")
    paired.add_argument("old", type=tree_rows, metavar="OLD.json")
    paired.add_argument("new", type=tree_rows, metavar="NEW.json")
    args = command.parse_args(argv)
    if args.command == "rows":
        print(json.dumps(rows(args.name, args.seeds)))
    else:
        print(json.dumps(pair(args.old, args.new), indent=1))


if __name__ == "__main__":
    main()
