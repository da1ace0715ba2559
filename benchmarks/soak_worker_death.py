"""Soak the worker-death test: run it ``--runs`` times while other processes keep every core busy.

The test (``tests/experiments/test_sweep.py::test_a_killed_worker_s_games_are_retried_elsewhere_and_
recorded_once``) kills a Dask worker process in the middle of a game and checks that the sweep
still ends with every game recorded once. On a loaded machine it once hung inside
``as_completed``; the sweep now gives up on futures that cannot complete, so every run must end,
pass or fail, within the test's own limit (600 s). Each run is a fresh ``pytest`` process (a fresh
cluster), with ``--busy`` burner processes spinning on the CPU meanwhile (default one per core).

Prints JSON: runs, passed (the goal is all of them), each run's outcome, wall time and load, the
whole pytest output of every run that did not pass (so a failure says why), and the nice level
the soak ran at. The burners are its children, at its nice level: run it niced, so that it yields
to everyone else's work while the test and its load compete as equals:

    nice -n 10 .venv/bin/python benchmarks/soak_worker_death.py [--runs 20] [--busy N]
"""

from __future__ import annotations

import json
import multiprocessing
import os
import subprocess
import sys
import time
from pathlib import Path

from _args import at_least, parser  # the script's folder is on sys.path

ROOT = Path(__file__).resolve().parents[1]
TEST = ("tests/experiments/test_sweep.py::"
        "test_a_killed_worker_s_games_are_retried_elsewhere_and_recorded_once")
#: A run still going this long after its start is counted as hung (the test's own limit is 600 s).
RUN_LIMIT_S = 720


def burn(stop) -> None:
    """Spin on the CPU until ``stop`` is set: one busy core."""
    while not stop.is_set():
        sum(i * i for i in range(10_000))


def text_of(stream: str | bytes | None) -> str:
    return stream.decode(errors="replace") if isinstance(stream, bytes) else stream or ""


def run_once() -> dict:
    """One pytest process on the test: its outcome (passed, failed or hung), wall time and load.

    A run that did not pass keeps its whole output (stdout, then stderr) under ``output``.
    """
    start, load = time.perf_counter(), os.getloadavg()[0]
    try:
        done = subprocess.run([sys.executable, "-m", "pytest", TEST, "-q", "-p", "no:cacheprovider"], cwd=ROOT,
                              capture_output=True, text=True, timeout=RUN_LIMIT_S)
        outcome, stdout, stderr = "passed" if done.returncode == 0 else "failed", done.stdout, done.stderr
    except subprocess.TimeoutExpired as hung:
        outcome, stdout, stderr = "hung", text_of(hung.stdout), text_of(hung.stderr)
    run = {"outcome": outcome, "wall_s": round(time.perf_counter() - start, 1), "load_1min_at_start": round(load, 2)}
    if outcome != "passed":
        run["output"] = stdout + stderr
    return run


def main(argv: list[str] | None = None) -> int:
    command = parser(__doc__, __file__)
    command.add_argument("--runs", type=at_least(1), default=20, help="default 20")
    command.add_argument("--busy", type=at_least(0), default=os.cpu_count() or 1,
                         help="burner processes (default: one per CPU)")
    args = command.parse_args(argv)
    stop = multiprocessing.Event()
    burners = [multiprocessing.Process(target=burn, args=(stop,), daemon=True) for _ in range(args.busy)]
    for burner in burners:
        burner.start()
    load_before = os.getloadavg()[0]
    runs = []
    try:
        for k in range(args.runs):
            runs.append(run_once())
            print(f"run {k + 1}/{args.runs}: {runs[-1]['outcome']} in {runs[-1]['wall_s']} s", file=sys.stderr, flush=True)
    finally:
        stop.set()
        for burner in burners:
            burner.join(timeout=5)
    print(json.dumps({"test": TEST, "runs": len(runs), "passed": sum(r["outcome"] == "passed" for r in runs),
                      "goal": args.runs, "busy_processes": args.busy, "cpus": os.cpu_count(), "nice": os.nice(0),
                      "load_1min_before": round(load_before, 2), "load_1min_after": round(os.getloadavg()[0], 2),
                      "wall_s": [r["wall_s"] for r in runs],
                      "load_1min": [r["load_1min_at_start"] for r in runs],
                      "not_passed": [dict(run=k, **r) for k, r in enumerate(runs) if r["outcome"] != "passed"]},
                     indent=2))
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
