"""Wall time of a 200-game sweep on 1 and on 2 local workers, and the runner's per-game overhead.

The sweep: greedy and bottleneck assignment, 100 seeds each, short games (60 s simulated,
3 evaders, 3 pursuers, double integrator). Three arms play the same 200 games:

* ``direct``: ``sim.run(config).summary()`` in a plain loop, this process, no Dask, no Parquet (the
  baseline);
* ``sweep_1`` / ``sweep_2``: ``run_sweep`` as ``pegsn sweep`` runs it (scheduling, Parquet streaming and
  the merge), on a LocalCluster of 1 and of 2 workers.

The machine is shared and its load drifts by the minute, so the games are cut into ``--blocks``
blocks (9 by default, 23 games each and 16 in the last) and the arms take turns block by block, the
order rotating (ABC, BCA, CAB, ...): with a multiple of 3 blocks every arm plays first, second and
third equally often, so a steady drift reaches all three alike, and a block is short beside a drift. Both clusters
are started once, before the blocks, and warmed by two games each (a worker's imports and numba's
cache) with this process, after one uncounted game here that builds numba's cache if it is cold
(else this process's warm-up pays the compile and the fixed cost below comes out negative); those, and the clusters' start and stop (``cluster_start_stop_s``), are
the sweep's fixed cost, paid once per sweep and reported apart. Each block's ``run_sweep`` pays its
own merge, so the per-game figures slightly overstate the runner's cost.

``overhead_ratio`` = sweep_1 / direct over the blocks (the goal is at most 1.1);
``overhead_ratio_with_fixed_cost`` adds once both clusters' start and stop and the 1-worker cluster's
warm-up beyond the loop's (``fixed_cost_s``, an upper bound on one sweep's); ``speedup`` = sweep_1 / sweep_2;
``runner_overhead_ratio`` = sweep_1 over the sum of its games' own ``wall_time_s`` (same runs, so the
load does not enter it). The load average is printed before each block.

``--in-worker`` measures instead only whether a game itself runs slower in a Dask worker than in this
process: games submitted one at a time to a 1-worker cluster and played in a loop here, alternating in
blocks of 10, each game's own ``wall_time_s`` summed.

    .venv/bin/python benchmarks/bench_sweep.py [--seeds 100] [--blocks 9]
    .venv/bin/python benchmarks/bench_sweep.py --in-worker [--seeds 20]
"""

from __future__ import annotations

import dataclasses
import json
import logging
import os
import platform
import tempfile
import time
from contextlib import ExitStack
from pathlib import Path

import distributed
import pyarrow.parquet as pq
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.experiments.sweep import SweepSpec, build_sweep, dask_client, default_game, run_sweep

SEEDS = 100
GAME = {"sim.duration_s": 60, "evaders.count": 3, "pursuers.count": 3, "pursuers.model": "double-integrator"}
ARMS = ("direct", "sweep_1", "sweep_2")


def timed(call) -> tuple[float, float]:
    """(wall seconds, 1-minute load average just before)."""
    load = os.getloadavg()[0]
    start = time.perf_counter()
    call()
    return time.perf_counter() - start, load


def games_in_worker(sweep) -> dict:
    """The games' own wall time in a 1-worker cluster (one game submitted at a time) and in this
    process's loop, alternating in blocks of 10 games after one warm-up game each."""
    configs = [game.config for game in sweep.games]
    inner: dict[str, list[float]] = {"loop": [], "worker": []}
    loads = []
    with dask_client(workers=1) as client:
        default_game(configs[0]), client.submit(default_game, configs[0], pure=False).result()
        for b in range(0, len(configs), 10):
            for arm in (("loop", "worker") if b % 20 == 0 else ("worker", "loop")):
                loads.append(os.getloadavg()[0])
                inner[arm] += [default_game(c)["wall_time_s"] if arm == "loop" else
                               client.submit(default_game, c, pure=False).result()["wall_time_s"]
                               for c in configs[b:b + 10]]
    return {"benchmark": "sweep --in-worker", "games": len(configs),
            "games_own_s": {arm: round(sum(v), 3) for arm, v in inner.items()},
            "worker_over_loop": round(sum(inner["worker"]) / sum(inner["loop"]), 3),
            "load_average": [round(min(loads), 1), round(max(loads), 1)]}


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--seeds", type=at_least(1), default=SEEDS, help=f"seeds per assignment method (default {SEEDS})")
    command.add_argument("--blocks", type=at_least(1), default=9,
                         help="blocks the arms take turns on (a multiple of 3; default 9)")
    command.add_argument("--in-worker", action="store_true", help="only: is a game slower inside a worker?")
    args = command.parse_args(argv)
    logging.getLogger("distributed").setLevel(logging.ERROR)
    sweep = build_sweep(SweepSpec.model_validate(
        {"seeds": args.seeds, "set": GAME, "grid": {"assignment.method": ["greedy", "bottleneck"]}}))
    if args.in_worker:
        print(json.dumps(games_in_worker(sweep), indent=2))
        return
    games = len(sweep.games)
    size = -(-games // args.blocks)
    blocks = [dataclasses.replace(sweep, games=sweep.games[k:k + size]) for k in range(0, games, size)]
    warm = dataclasses.replace(sweep, games=sweep.games[:2])
    runs: dict[str, list[tuple[float, float]]] = {arm: [] for arm in ARMS}
    in_worker = 0.0
    default_game(sweep.games[0].config)  # numba's kernels built or loaded once, before anything is timed
    with tempfile.TemporaryDirectory() as scratch, ExitStack() as stack:
        start = time.perf_counter()
        clients = {"sweep_1": stack.enter_context(dask_client(workers=1)),
                   "sweep_2": stack.enter_context(dask_client(workers=2))}
        started = time.perf_counter() - start
        direct_warm, _ = timed(lambda: [default_game(game.config) for game in warm.games])
        warm_s = {arm: timed(lambda: run_sweep(warm, Path(scratch) / f"warm-{arm}", client=client,
                                               progress=False))[0] for arm, client in clients.items()}
        for b, block in enumerate(blocks):
            for arm in ARMS[b % 3:] + ARMS[:b % 3]:
                if arm == "direct":
                    runs[arm].append(timed(lambda: [default_game(game.config) for game in block.games]))
                    continue
                out = Path(scratch) / f"{arm}-{b}"
                runs[arm].append(timed(lambda: run_sweep(block, out, client=clients[arm], progress=False)))
                if arm == "sweep_1":
                    in_worker += sum(pq.read_table(out / "results.parquet").column("wall_time_s").to_pylist())
        start = time.perf_counter()
    stopped = time.perf_counter() - start
    total = {arm: sum(t for t, _ in runs[arm]) for arm in ARMS}
    fixed = started + stopped + warm_s["sweep_1"] - direct_warm  # both clusters' start and stop: an upper bound
    result = {
        "benchmark": "sweep",
        "games": games,
        "game": GAME,
        "blocks": len(blocks),
        "cpus": os.cpu_count(),
        "seconds": {arm: round(total[arm], 2) for arm in ARMS},
        "block_seconds": {arm: [round(t, 2) for t, _ in runs[arm]] for arm in ARMS},
        "load_average_before": {arm: [round(load, 1) for _, load in runs[arm]] for arm in ARMS},
        "overhead_ratio": round(total["sweep_1"] / total["direct"], 3),
        "overhead_per_game_s": round((total["sweep_1"] - total["direct"]) / games, 4),
        "fixed_cost_s": round(fixed, 2),
        "overhead_ratio_with_fixed_cost": round((total["sweep_1"] + fixed) / total["direct"], 3),
        "speedup": round(total["sweep_1"] / total["sweep_2"], 3),
        "speedup_per_block": [round(a[0] / b[0], 3) for a, b in zip(runs["sweep_1"], runs["sweep_2"])],
        "runner_overhead_ratio": round(total["sweep_1"] / in_worker, 3),
        "cluster_start_stop_s": round(started + stopped, 2),
        "python": platform.python_version(),
        "distributed": distributed.__version__,
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
