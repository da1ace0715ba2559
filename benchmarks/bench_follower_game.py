"""The MPC follower's time per control step in an N v N game, against another revision's follower in
the same run, on the same inputs; prints one JSON object.

The game (``bench_scale.scaled(N)``: constant density, planner on) is played for ``--seconds``, and
every call of the follower (time, pursuer states, references) is recorded. The calls are then
replayed, in order, into this tree's :class:`~pegsn.following.mpc.MPCFollower` and into the one of
``src/pegsn/following/mpc.py`` at git revision ``--baseline`` (loaded from ``git show``), taking turns
over ``--repeats`` rounds; ``identical`` says whether every acceleration is bit-identical, and
``ratio`` is this tree's median round over the baseline's.

    .venv/bin/python benchmarks/bench_follower_game.py --baseline main [--n 50] [--seconds 20]
"""

from __future__ import annotations

import copy
import json
import os
import sys
import time

import numpy as np
from _args import GAME_SECONDS, at_least, commit, holding, parser, revision  # the script's folder is on sys.path
from bench_scale import module_at, scaled

from pegsn import config as configuration
from pegsn.sim.game import Game

MODULE = "src/pegsn/following/mpc.py"
BASELINES = ("main", "origin/main")  # --baseline's default: the first of these the clone has


def baseline_follower(revision: str, follower):
    """``follower`` rebuilt from the ``MPCFollower`` of ``revision`` (same weights and parameters)."""
    module = module_at(revision, MODULE, "mpc_baseline")
    old = module.MPCFollower.__new__(module.MPCFollower)
    old.__dict__.update(copy.deepcopy(follower.__dict__))
    return old


def record(n: int, seconds: float, seed: int):
    """The follower of an N v N game and every call it got: [(t, state, references)]."""
    config = configuration.load(overrides=scaled(n, [f"sim.duration_s={seconds}"]), seed=seed, force=True)
    game = Game(config)
    fresh = copy.deepcopy(game.follower)
    calls = []
    control = game.follower.control

    def recorded(t, state, references):
        calls.append((t, state.copy(), references))
        return control(t, state, references)

    game.follower.control = recorded
    while not game.done:
        game.step()
    return fresh, calls


def replay(follower, calls) -> tuple[float, np.ndarray]:
    """Seconds to replay ``calls`` into a fresh copy of ``follower``, and every acceleration."""
    follower = copy.deepcopy(follower)
    start = time.perf_counter()
    out = [follower.control(t, state, references) for t, state, references in calls]
    return time.perf_counter() - start, np.concatenate(out)


def default_baseline(command) -> str:
    """The commit to compare with where ``--baseline`` is not given: the branch ``main``'s, else ``origin/main``'s
    (a clone may have no local ``main``); where neither is there, the run asks for one in one line."""
    for name in BASELINES:
        if found := commit(name):
            return found
    command.error(f"argument --baseline: this clone has neither {' nor '.join(BASELINES)}: name the revision to compare "
                  "with (--baseline REVISION)")


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--baseline", type=revision,
                         help="git revision of the follower to compare with (default main, else origin/main)")
    command.add_argument("--n", type=at_least(1), default=50, help="N of the N v N game (default 50)")
    command.add_argument("--seconds", type=GAME_SECONDS, default=20.0,
                         help="simulated seconds of the game (default 20)")
    command.add_argument("--seed", type=at_least(0), default=0)
    command.add_argument("--repeats", type=at_least(1), default=3, help="rounds per follower (default 3)")
    args = command.parse_args(argv)
    args.baseline = args.baseline or default_baseline(command)
    holding(command, "--baseline", args.baseline, MODULE)
    follower, calls = record(args.n, args.seconds, args.seed)
    followers = {"this": follower, "baseline": baseline_follower(args.baseline, follower)}
    replay(followers["this"], calls[:2]), replay(followers["baseline"], calls[:2])  # compiled kernels warm
    times: dict[str, list[float]] = {"this": [], "baseline": []}
    outputs = {}
    for _ in range(args.repeats):
        for name, each in followers.items():
            seconds, outputs[name] = replay(each, calls)
            times[name].append(seconds)
    this, base = float(np.median(times["this"])), float(np.median(times["baseline"]))
    print(json.dumps({"benchmark": "follower in a game", "n": args.n, "calls": len(calls),
                      "baseline": args.baseline, "load_1min": round(os.getloadavg()[0], 1),
                      "this_s": round(this, 3), "baseline_s": round(base, 3), "ratio": round(this / base, 3),
                      "this_per_step_ms": round(1e3 * this / len(calls), 3),
                      "identical": bool(np.array_equal(outputs["this"], outputs["baseline"])),
                      "rounds": times, "python": sys.version.split()[0]}, indent=1))


if __name__ == "__main__":
    main()
