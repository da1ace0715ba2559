"""Big swarms: wall time per simulated second against N pursuers and N evaders at constant density.

The scaling of issue 14: region side ``100 sqrt(N / 5)`` m, ``400 N / 5`` nodes, ``max(4, round(sqrt(N /
4))^2)`` supernodes (4 at the default game, 16 at 50, 25 at 100, 49 at 200), ``sim.duration_s = 150``
(a game ends earlier once every evader is caught). Per game: wall time, simulated time, their ratio,
captures, pairs closer than epsilon (collisions) and the smallest separation, and the wall time of each
layer (network scan, tracking, assignment, planning, following; the rest is the loop's bookkeeping:
physics, capture test, recording). Then the exponent ``b`` of ``wall / simulated ~ N^b`` fitted by
least squares in log-log over every game, and the safety at scale over ``--safety-seeds`` seeds at the
``--safety-sizes``. The machine's load average is printed beside each game: other processes share
the cores, so the absolute times are noisy; the exponent and the shares are ratios within one run. A
5 v 5 game is played first and not counted: in a fresh tree, or after a change to a compiled module,
numba compiles its kernels in the first game that calls them (about 130 s of a 173 s flat-tracker
50 v 50 game, counted as tracking), and even with a warm cache it loads them there.

``--versus REVISION`` times instead whole games, this tree against git revision ``REVISION`` (checked
out once as a git worktree under the system's temporary folder and kept there, so that its numba cache
stays warm; ``git worktree remove`` it when done): the default game, or the one ``--set`` makes, played
``--games`` times per process after a warm-up game, in ``--rounds`` rounds of one process per tree,
the tree that goes first alternating. Each game's ``wall_time_s`` (the game's own clock) is kept; the
medians, their ratio and the real-time factors are printed, and the median of each process's first game
(``first_game_wall_s``: what ``pegsn run --json`` reports; in a tree older than ``kernel_load_s``, numba's
loading of its cached kernels included).

With ``--cli`` too, ``--versus`` times instead whole ``pegsn run --json`` processes (``--rounds`` per
tree, alternating, each writing into a fresh temporary folder): per tree the medians of the process's
wall time from start to exit (``process_s``, Python's start-up, imports, the game, the picture and the
files), of its CPU time (``process_cpu_s``, user and system), and of the ``wall_time_s`` and
``kernel_load_s`` it printed (0 for a tree that does not report it); ``ratio`` is this tree's over the
baseline's, for each.

With ``--sizes`` too, ``--versus`` plays the N v N games of ``--sizes`` and ``--seeds`` with their layers
timed (after a 5 v 5 warm-up) in each tree, per round, and prints each game and the medians.

``--bookkeeping REVISION`` times instead the capture test and the separation counter of
``src/pegsn/sim/game.py`` against those of git revision ``REVISION`` (loaded from ``git show``), on
the same N pursuers and N evaders drawn uniformly over the N v N region (the game's density), taking
turns; ``identical`` says whether captures, collisions and smallest separations agree.

    .venv/bin/python benchmarks/bench_scale.py [--sizes 5 10 20 50 100 200] [--seeds 2]
        [--safety-sizes 50 100] [--safety-seeds 5] [--set tracking.method=mcmcda] [--out scale.json]
    .venv/bin/python benchmarks/bench_scale.py --bookkeeping 1d8ab4c [--sizes 50 100 200 400]
    .venv/bin/python benchmarks/bench_scale.py --versus main [--rounds 5] [--games 5] [--set ...]
    .venv/bin/python benchmarks/bench_scale.py --versus main --cli [--rounds 9] [--set ...]
"""

from __future__ import annotations

import json
import math
import importlib.util
import inspect
import os
import platform
import resource
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np
from _args import at_least, check_settings, holding, new_file, parser, revision  # the script's folder is on sys.path

from pegsn import config as configuration
from pegsn.sim import game as this_game
from pegsn.sim.game import Game

ROOT = Path(__file__).resolve().parent.parent
GAME = "src/pegsn/sim/game.py"  # the module --bookkeeping loads from its revision

LAYERS = ("network", "tracking", "assignment", "planning", "following")


def scaled(n: int, extra: list[str] = ()) -> list[str]:
    """The overrides of the N v N game at the default game's density."""
    side = 100 * math.sqrt(n / 5)
    return [f"evaders.count={n}", f"pursuers.count={n}", f"region.width={side:.6g}", f"region.height={side:.6g}",
            f"network.n_nodes={400 * n // 5}", f"network.n_supernodes={max(4, round(math.sqrt(n / 4)) ** 2)}",
            "sim.duration_s=150", *extra]


class Timer:
    """Wraps callables so that the seconds spent in them add up per layer (nested calls subtracted from
    the outer layer, so the shares add up to the game's wall time)."""

    def __init__(self) -> None:
        self.seconds = dict.fromkeys(LAYERS, 0.0)
        self._stack: list[str] = []

    def wrap(self, layer: str, call):
        def timed(*args, **kwargs):
            start = time.perf_counter()
            self._stack.append(layer)
            try:
                return call(*args, **kwargs)
            finally:
                spent = time.perf_counter() - start
                self._stack.pop()
                self.seconds[layer] += spent
                if self._stack:
                    self.seconds[self._stack[-1]] -= spent
        return timed


def play(n: int, seed: int, extra: list[str]) -> dict:
    """One N v N game with its layers timed."""
    config = configuration.load(overrides=scaled(n, extra), seed=seed, force=True)
    load = os.getloadavg()[0]
    start = time.perf_counter()
    game = Game(config)
    timer = Timer()
    station = game.station
    object.__setattr__(game.network, "scan", timer.wrap("network", game.network.scan))
    station.update = timer.wrap("assignment", station.update)
    station.tracker.update = timer.wrap("tracking", station.tracker.update)
    station.planner.plan = timer.wrap("planning", station.planner.plan)
    game.follower.control = timer.wrap("following", game.follower.control)
    while not game.done:
        game.step()
    result = game.result()
    wall = time.perf_counter() - start
    timer.seconds["bookkeeping"] = wall - sum(timer.seconds.values())
    return {"n": n, "seed": seed, "nodes": config.network.n_nodes, "load_1min": round(load, 1),
            "wall_s": round(wall, 3), "simulated_s": result.duration_s,
            "wall_per_simulated_s": round(wall / result.duration_s, 5),
            "real_time_factor": round(result.duration_s / wall, 2),
            "captured": len(result.captures), "evaders": result.evaders, "collisions": result.collisions,
            "tracking_gospa_mean": result.summary()["tracking_gospa_mean"],
            "min_separation": round(float(result.min_separation), 3),
            "share": {layer: round(s / wall, 3) for layer, s in timer.seconds.items()}}


def module_at(revision: str, path: str, name: str):
    """The module ``path`` (relative to the repository) as it is at git ``revision``, imported as ``name``."""
    source = subprocess.run(["git", "show", f"{revision}:{path}"], cwd=ROOT, check=True, capture_output=True,
                            text=True).stdout
    with tempfile.NamedTemporaryFile("w", suffix=f"_{name}.py", delete=False) as file:
        file.write(source)
    spec = importlib.util.spec_from_file_location(name, file.name)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module  # dataclasses look their module up
    spec.loader.exec_module(module)
    os.unlink(file.name)
    return module


def safety_counter(module, n: int, epsilon: float):
    """``module``'s SafetyCounter at epsilon [m]: revisions before it dropped its unread pursuer count
    took ``(n, epsilon)``."""
    takes_count = len(inspect.signature(module.SafetyCounter).parameters) == 2
    return module.SafetyCounter(*([n] if takes_count else []), epsilon)


def bookkeeping(n: int, revision_module, steps: int = 200, seed: int = 0) -> dict:
    """Seconds per step of the capture test and the separation counter at N v N, this tree against
    ``revision_module``'s, on the same ``steps`` random crowds: pursuers uniform over the N v N region,
    each evader within 3 m of a pursuer (so that captures happen), velocities uniform in [-1, 1] m/s."""
    config = configuration.load(overrides=scaled(n), force=True)
    rng = np.random.default_rng(seed)
    crowds = []
    for _ in range(steps):
        pursuers = np.hstack([rng.uniform(0, [config.region.width, config.region.height], (n, 2)),
                              rng.uniform(-1, 1, (n, 2))])
        crowds.append((pursuers, pursuers[rng.permutation(n)] + rng.uniform([-3, -3, -1, -1], [3, 3, 1, 1], (n, 4))))
    cfg = config.pursuers
    radius, speed, epsilon = cfg.capture_radius, cfg.capture_speed, cfg.safe_distance
    times, outputs = {"this": [], "baseline": []}, {}
    for _ in range(3):
        for name, module in (("this", this_game), ("baseline", revision_module)):
            counter, captures = safety_counter(module, n, epsilon), []
            start = time.perf_counter()
            for pursuers, evaders in crowds:
                captures.append(module.captures_at(pursuers, evaders, radius, speed))
                counter.step(pursuers)
            times[name].append((time.perf_counter() - start) / steps)
            outputs[name] = (captures, counter.collisions, counter.min_separation)
    this, base = float(np.median(times["this"])), float(np.median(times["baseline"]))
    return {"n": n, "load_1min": round(os.getloadavg()[0], 1), "this_ms_per_step": round(1e3 * this, 4),
            "baseline_ms_per_step": round(1e3 * base, 4), "ratio": round(this / base, 3),
            "identical": outputs["this"] == outputs["baseline"]}


GAMES_IN_A_PROCESS = """
import json, sys
from pegsn import config, sim
overrides, games, sizes, seeds = json.loads(sys.argv[1])
if sizes:  # N v N games with their layers timed, by this benchmark's play() on the tree's pegsn
    sys.path.insert(0, sys.argv[2])
    from bench_scale import play
    play(5, 0, overrides)  # warm-up: imports, numba's cache, first-call costs
    print(json.dumps({"games": [play(n, seed, overrides) for n in sizes for seed in range(seeds)]}))
else:
    cfg = config.load(overrides=overrides, force=True)
    first = sim.run(cfg)  # warm-up; its time is what a process's one game (pegsn run --json) reports
    results = [sim.run(cfg) for _ in range(games)]
    print(json.dumps({"wall_s": [r.wall_time_s for r in results], "first_wall_s": first.wall_time_s,
                      "first_kernel_load_s": getattr(first, "kernel_load_s", 0.0),
                      "simulated_s": results[0].duration_s, "captured": len(results[0].captures)}))
"""


def worktree_at(commit: str) -> Path:
    """A git worktree of ``commit`` (a hash, as :func:`_args.revision` gives it) under the temporary folder,
    made on first use."""
    path = Path(tempfile.gettempdir()) / f"pegsn-bench-{commit[:12]}"
    if not path.exists():
        subprocess.run(["git", "worktree", "add", "--detach", str(path), commit], cwd=ROOT, check=True,
                       capture_output=True)
    return path


def games_in(tree: Path, overrides: list[str], games: int, sizes: list[int] = (), seeds: int = 1) -> dict:
    """``games`` games of ``overrides`` (or the N v N games of ``sizes`` and ``seeds``, layers timed) played
    after a warm-up in a fresh Python process on ``tree``'s ``src``."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    out = subprocess.run([sys.executable, "-c", GAMES_IN_A_PROCESS, json.dumps([overrides, games, list(sizes), seeds]),
                          str(ROOT / "benchmarks")], env=env, check=True, capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])


def versus_scaled(revision: str, overrides: list[str], rounds: int, sizes: list[int], seeds: int) -> dict:
    """The N v N games of ``sizes``, layers timed, this tree against ``revision``'s in alternating processes."""
    trees = {"this": ROOT, "baseline": worktree_at(revision)}
    rows: dict[str, list[dict]] = {"this": [], "baseline": []}
    for r in range(rounds):
        for name in (("this", "baseline") if r % 2 == 0 else ("baseline", "this")):
            rows[name] += games_in(trees[name], overrides, 0, sizes, seeds)["games"]
            for game in rows[name][-len(sizes) * seeds:]:
                print(json.dumps({"tree": name, **game}), flush=True)
    summary = {name: {n: {"wall_s": float(np.median([g["wall_s"] for g in games if g["n"] == n])),
                          "share": {layer: float(np.median([g["share"][layer] for g in games if g["n"] == n]))
                                    for layer in games[0]["share"]}}
                      for n in sizes} for name, games in rows.items()}
    return {"versus": revision, "set": overrides, "rounds": rounds, "sizes": sizes, "seeds": seeds,
            "median": summary, "ratio": {n: round(summary["this"][n]["wall_s"] / summary["baseline"][n]["wall_s"], 3)
                                         for n in sizes}}


def versus(revision: str, overrides: list[str], rounds: int, games: int) -> dict:
    """Whole games, this tree against ``revision``'s, in alternating processes: medians of ``wall_time_s``."""
    trees = {"this": ROOT, "baseline": worktree_at(revision)}
    walls: dict[str, list[float]] = {"this": [], "baseline": []}
    firsts: dict[str, list[float]] = {"this": [], "baseline": []}
    first_loads: dict[str, list[float]] = {"this": [], "baseline": []}
    outcome, loads = {}, []
    for r in range(rounds):
        for name in (("this", "baseline") if r % 2 == 0 else ("baseline", "this")):
            loads.append(os.getloadavg()[0])
            played = games_in(trees[name], overrides, games)
            walls[name] += played["wall_s"]
            firsts[name].append(played["first_wall_s"])
            first_loads[name].append(played["first_kernel_load_s"])
            outcome[name] = (played["simulated_s"], played["captured"])
    this, base = float(np.median(walls["this"])), float(np.median(walls["baseline"]))
    simulated = outcome["this"][0]
    return {"versus": revision, "set": overrides, "rounds": rounds, "games_per_process": games,
            "load_1min": [round(min(loads), 1), round(max(loads), 1)],
            "this_wall_s": round(this, 4), "baseline_wall_s": round(base, 4), "ratio": round(this / base, 3),
            "simulated_s": simulated, "real_time_factor": {"this": round(simulated / this, 1),
                                                           "baseline": round(outcome["baseline"][0] / base, 1)},
            "same_outcome": outcome["this"] == outcome["baseline"],
            "first_game_wall_s": {name: round(float(np.median(values)), 4) for name, values in firsts.items()},
            "first_game_kernel_load_s": {name: round(float(np.median(values)), 4)
                                         for name, values in first_loads.items()},
            "wall_s": {name: [round(w, 4) for w in values] for name, values in walls.items()}}


def cli_process(tree: Path, overrides: list[str]) -> dict:
    """One ``pegsn run --json`` process on ``tree``'s ``src``, writing into a fresh temporary folder: its
    wall and CPU time from start to exit and the summary's clocks."""
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    sets = [part for item in overrides for part in ("--set", item)]
    with tempfile.TemporaryDirectory() as scratch:
        before, start = resource.getrusage(resource.RUSAGE_CHILDREN), time.perf_counter()
        out = subprocess.run([sys.executable, "-m", "pegsn.cli", "run", "--json", "--quiet", "--out",
                              str(Path(scratch) / "run"), *sets], env=env, check=True, capture_output=True,
                             text=True).stdout
        wall, after = time.perf_counter() - start, resource.getrusage(resource.RUSAGE_CHILDREN)
    summary = json.loads(out.splitlines()[-1])
    return {"process_s": wall, "process_cpu_s": after.ru_utime - before.ru_utime + after.ru_stime - before.ru_stime,
            "wall_time_s": summary["wall_time_s"], "kernel_load_s": summary.get("kernel_load_s", 0.0),
            "outcome": [summary["duration_s"], summary["captured"]]}


def versus_cli(revision: str, overrides: list[str], rounds: int) -> dict:
    """Whole ``pegsn run --json`` processes, this tree against ``revision``'s, alternating: medians and ratios."""
    trees = {"this": ROOT, "baseline": worktree_at(revision)}
    runs: dict[str, list[dict]] = {"this": [], "baseline": []}
    loads = []
    for name in trees:  # one uncounted process each: a cold numba cache is built here, not in a timed one
        cli_process(trees[name], overrides)
    for r in range(rounds):
        for name in (("this", "baseline") if r % 2 == 0 else ("baseline", "this")):
            loads.append(os.getloadavg()[0])
            runs[name].append(cli_process(trees[name], overrides))
            print(json.dumps({"tree": name, **runs[name][-1]}), flush=True)
    keys = ("process_s", "process_cpu_s", "wall_time_s", "kernel_load_s")
    median = {name: {key: round(float(np.median([run[key] for run in rows])), 4) for key in keys}
              for name, rows in runs.items()}
    return {"versus": revision, "cli": True, "set": overrides, "rounds": rounds,
            "load_1min": [round(min(loads), 1), round(max(loads), 1)], "median": median,
            "ratio": {key: round(median["this"][key] / median["baseline"][key], 3) if median["baseline"][key] else None
                      for key in keys},
            "same_outcome": len({json.dumps(run["outcome"]) for rows in runs.values() for run in rows}) == 1}


def exponent(games: list[dict]) -> float:
    """b of wall / simulated ~ N^b, least squares in log-log."""
    x = np.log([g["n"] for g in games])
    y = np.log([g["wall_per_simulated_s"] for g in games])
    return float(np.polyfit(x, y, 1)[0])


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--sizes", type=at_least(1), nargs="*", help="N of the N v N games (default 5 10 20 50 100 200); "
                        "with --versus: play these, layers timed, instead of the default game")
    command.add_argument("--seeds", type=at_least(1), default=2)
    command.add_argument("--safety-sizes", type=at_least(1), nargs="*", default=[50, 100])
    command.add_argument("--safety-seeds", type=at_least(1), default=5)
    command.add_argument("--set", action="append", default=[], help="section.key=value for every game")
    command.add_argument("--bookkeeping", type=revision, metavar="REVISION",
                        help="time the capture test and separation counter against this git revision's")
    command.add_argument("--versus", type=revision, metavar="REVISION",
                        help="time whole games (the default game, or --set's) against this git revision's")
    command.add_argument("--rounds", type=at_least(1), default=5, help="--versus: processes per tree, alternating")
    command.add_argument("--games", type=at_least(1), default=5, help="--versus: games per process, after a warm-up")
    command.add_argument("--cli", action="store_true", help="--versus: time whole `pegsn run --json` processes")
    command.add_argument("--out", type=new_file, help="also write the JSON here (a file in a folder that exists)")
    args = command.parse_args(argv)
    check_settings(command, args.set)
    if args.bookkeeping:
        holding(command, "--bookkeeping", args.bookkeeping, GAME)
    sizes_given = args.sizes is not None
    args.sizes = args.sizes if sizes_given else [5, 10, 20, 50, 100, 200]
    if args.versus:
        report = (versus_cli(args.versus, args.set, args.rounds) if args.cli
                  else versus_scaled(args.versus, args.set, args.rounds, args.sizes, args.seeds) if sizes_given
                  else versus(args.versus, args.set, args.rounds, args.games))
        print(json.dumps(report, indent=1))
        return
    if args.bookkeeping:
        baseline = module_at(args.bookkeeping, GAME, "game_baseline")
        rows = [bookkeeping(n, baseline) for n in args.sizes]
        print(json.dumps({"bookkeeping": rows, "baseline": args.bookkeeping}, indent=1))
        return
    if args.sizes or args.safety_sizes:
        play(5, 0, args.set)  # warm-up, not counted: numba compiles (a fresh tree) or loads its kernels here
    games = []
    for n in args.sizes:
        for seed in range(args.seeds):
            games.append(play(n, seed, args.set))
            print(json.dumps(games[-1]), flush=True)
    safety = {}
    for n in args.safety_sizes:
        rows = [g for g in games if g["n"] == n][: args.safety_seeds]
        for seed in range(len(rows), args.safety_seeds):
            rows.append(play(n, seed, args.set))
            print(json.dumps(rows[-1]), flush=True)
        safety[n] = {"games": len(rows), "collisions": sum(g["collisions"] for g in rows),
                     "min_separation": min(g["min_separation"] for g in rows),
                     "capture_rate": [round(g["captured"] / max(g["evaders"], 1), 3) for g in rows],
                     "real_time_factor": [g["real_time_factor"] for g in rows]}
    report = {"machine": platform.processor() or platform.machine(), "cores": os.cpu_count(), "set": args.set,
              "games": games, "exponent": round(exponent(games), 3) if len({g["n"] for g in games}) > 1 else None,
              "safety": safety}
    text = json.dumps(report, indent=1)
    print(text)
    if args.out:
        with open(args.out, "w") as out:
            out.write(text + "\n")


if __name__ == "__main__":
    main()
