"""Replays one N v N game (``bench_scale.scaled``) and prints the moments before its closest approach.

For the pair of pursuers that came closest, every control step of the ``--before`` seconds up to that
moment: their separation, and for each of the two its speed, whether it flew a planned trajectory,
handed over to the capture feedback or flew the plain minimum-time reference (no plan: held after
a capture, or a planner that sent none), its distance from its own plan, the separation
their two plans promised at that time, and, at each scan, what the planner did for it: its
minimum-time trajectory was clear, it kept its previous plan, or it was searched for (found or not,
nodes expanded of the budget it was given), with its rank in the planning order and the smallest
separation of the two plans over their horizon and when. Prints JSON lines, then the pair, the time and
the smallest separation.

    .venv/bin/python benchmarks/replay_close_pair.py --n 50 --seed 1 [--before 4]
"""

from __future__ import annotations

import json

import numpy as np
from _args import at_least, check_settings, parser  # the script's folder is on sys.path
from bench_scale import scaled

from pegsn import config as configuration
from pegsn.following.mpc import clear_ahead, has_plan
from pegsn.planning.base import sample_trajectory
from pegsn.planning.sequential import segment_distances
from pegsn.sim.game import Game


def instrument(game: Game) -> dict:
    """Wraps the planner's search and the follower so that each scan's and step's decisions are kept."""
    log = {"searches": [], "plans": [], "steps": []}
    planner, follower = game.station.planner, game.follower
    search, plan, control = planner.search, planner.plan, follower.control

    def joint(start, target, frozen, until=None, budget=None, seed=None):
        paths, found, spent = type(search).joint(search, start, target, frozen, until, budget, seed)
        log["searches"].append({"start": start[0].copy(), "found": bool(found), "spent": int(spent),
                                "budget": search.budget if budget is None else int(budget)})
        return paths, found, spent

    def planned(t, pursuers, tracks, assignment, idle=None):
        first = len(log["searches"])
        references = plan(t, pursuers, tracks, assignment, idle)
        searched = {}
        for record in log["searches"][first:]:
            i = int(np.argmin(np.linalg.norm(pursuers - record["start"], axis=1)))
            searched[i] = record
        log["plans"].append({"t": t, "references": references, "searched": searched, "pursuers": pursuers.copy(),
                             "order": planner._order.copy()})
        return references

    def controlled(t, state, references):
        near = follower.near_capture(t, state, references)  # MPCFollower.control's hand-over:
        handover = near & clear_ahead(state, follower.handover_clearance, follower.handover_s)
        u = control(t, state, references)
        log["steps"].append({"t": t, "state": state.copy(), "references": references, "handover": handover})
        return u

    object.__setattr__(search, "joint", joint)
    planner.plan = planned
    follower.control = controlled
    return log


def moments(log: dict, search, before: float, dt: float) -> tuple[list[dict], dict]:
    """The rows of the ``before`` seconds up to the closest approach, and the pair."""
    states = np.array([s["state"][:, :2] for s in log["steps"]])
    gap = np.linalg.norm(states[:, :, None] - states[:, None, :], axis=-1)
    gap[:, np.arange(gap.shape[1]), np.arange(gap.shape[1])] = np.inf
    k, i, j = np.unravel_index(np.argmin(gap), gap.shape)
    rows = []
    for step in range(max(0, k - round(before / dt)), k + 1):
        s = log["steps"][step]
        t, refs = s["t"], s["references"]
        row = {"t": round(t, 2), "gap": round(float(gap[step, i, j]), 3)}
        planned = has_plan(refs)
        for who in (i, j):
            mode = "handover" if s["handover"][who] else ("plan" if planned[who] else "min-time")
            entry = {"mode": mode, "speed": round(float(np.linalg.norm(s["state"][who, 2:])), 2),
                     "track": int(refs.track_id[who])}
            if refs.trajectory is not None:
                at = sample_trajectory(refs.trajectory[who:who + 1], refs.trajectory_t, np.array([t]))[0, 0, :2]
                entry["off_plan"] = round(float(np.linalg.norm(s["state"][who, :2] - at)), 3)
            row[str(who)] = entry
        if refs.trajectory is not None:
            a = sample_trajectory(refs.trajectory[[i, j]], refs.trajectory_t, np.array([t]))[:, 0, :2]
            row["plans_gap"] = round(float(np.linalg.norm(a[0] - a[1])), 3)
        scan = [p for p in log["plans"] if abs(p["t"] - t) < 1e-9]
        if scan:
            row["scan"] = {str(who): scan[0]["searched"].get(who, "clear or kept") for who in (i, j)}
            for who in (i, j):
                record = row["scan"][str(who)]
                if isinstance(record, dict):
                    row["scan"][str(who)] = {key: record[key] for key in ("found", "spent", "budget")}
                row["scan"][f"rank {who}"] = int(np.flatnonzero(scan[0]["order"] == who)[0])
            plans = scan[0]["references"].trajectory[[i, j], :, :2]
            closest = segment_distances(plans[0], plans[1])
            row["scan"]["plans_min"] = [round(float(closest.min()), 3), round(t + search.h * int(np.argmin(closest)), 2)]
        rows.append(row)
    return rows, {"pair": [int(i), int(j)], "t": round(log["steps"][k]["t"], 2), "gap": round(float(gap[k, i, j]), 3),
                  "clearance": search.clearance}


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--n", type=at_least(2), default=50, help="N of the N v N game (default 50)")
    command.add_argument("--seed", type=at_least(0), default=1, help="default 1")
    command.add_argument("--before", type=at_least(0, float), default=4.0,
                         help="seconds before the closest approach (default 4)")
    command.add_argument("--set", action="append", default=[], help="section.key=value")
    args = command.parse_args(argv)
    check_settings(command, args.set)
    config = configuration.load(overrides=scaled(args.n, args.set), seed=args.seed, force=True)
    game = Game(config)
    log = instrument(game)
    while not game.done:
        game.step()
    rows, pair = moments(log, game.station.planner.search, args.before, config.sim.dt_s)
    for row in rows:
        print(json.dumps(row, default=str))
    print(json.dumps(pair))


if __name__ == "__main__":
    main()
