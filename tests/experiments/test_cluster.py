"""A sweep on a real cluster: ``dask scheduler`` and two ``dask worker`` processes on loopback, each its
own process as on a cluster of machines, and ``pegsn sweep --scheduler`` as a third. The rows are those
of the games played directly, and the scheduler, not a local cluster, ran them (a mutant that ignores
``--scheduler`` gets the same rows from a ``LocalCluster`` and fails the scheduler's count). Every wait
has a deadline, so a loaded machine fails the test, never hangs it."""

from __future__ import annotations

import socket
import subprocess
import sys
import time
from pathlib import Path

import pyarrow.parquet as pq
import pytest
from distributed import Client

from pegsn.experiments.sweep import default_game, load_sweep
from pegsn.sim.result import CLOCKS

SPEC = ("seeds = 2\n[set]\nsim.duration_s = 10\nevaders.count = 1\npursuers.count = 1\n"
        "pursuers.model = 'double-integrator'\n[grid]\nassignment.method = ['greedy', 'bottleneck']\n")
DEADLINE_S = 240
"""Everything up to the sweep's rows; stopping the processes then takes at most 3 x 10 s more."""


def free_port() -> int:
    with socket.socket() as probe:
        probe.bind(("127.0.0.1", 0))
        return probe.getsockname()[1]


def dask(*args: str, log: Path) -> subprocess.Popen:
    """``dask scheduler|worker ...`` as its own process, this interpreter's (``python -m dask``), its
    output to ``log``."""
    return subprocess.Popen([sys.executable, "-m", "dask", *args], stdout=log.open("w"), stderr=subprocess.STDOUT)


def games_on(address: str) -> dict[str, int]:
    """How many tasks of each key prefix the scheduler at ``address`` has seen reach memory."""
    with Client(address, timeout="30s") as client:
        return client.run_on_scheduler(lambda dask_scheduler: {
            name: prefix.state_counts["memory"] for name, prefix in dask_scheduler.task_prefixes.items()})


@pytest.mark.timeout(DEADLINE_S + 60)
def test_pegsn_sweep_on_a_scheduler_and_two_worker_processes_gives_the_rows_of_the_direct_loop(tmp_path):
    address = f"tcp://127.0.0.1:{free_port()}"
    deadline = time.monotonic() + DEADLINE_S
    started = [dask("scheduler", "--host", "127.0.0.1", "--port", address.rsplit(":", 1)[1],
                    "--dashboard-address", "127.0.0.1:0", log=tmp_path / "scheduler.log")]
    try:
        started += [dask("worker", address, "--nthreads", "1", "--no-nanny", "--no-dashboard",
                         "--death-timeout", str(DEADLINE_S), log=tmp_path / f"worker{w}.log") for w in range(2)]
        with Client(address, timeout=f"{DEADLINE_S}s") as client:
            client.wait_for_workers(2, timeout=max(deadline - time.monotonic(), 1))
        (tmp_path / "s.toml").write_text(SPEC)
        out = tmp_path / "out"
        sweep = subprocess.run([sys.executable, "-m", "pegsn.cli", "sweep", str(tmp_path / "s.toml"),
                                "--scheduler", address, "--out", str(out), "--quiet"],
                               capture_output=True, text=True, timeout=max(deadline - time.monotonic(), 1))
        assert sweep.returncode == 0, sweep.stderr
        assert "4 games played (0 failed)" in sweep.stderr and "on 2 workers" in sweep.stderr, sweep.stderr
        assert games_on(address).get("pegsn-game") == 4
        rows = pq.read_table(out / "results.parquet").to_pylist()
        games = load_sweep(tmp_path / "s.toml").games
        assert sorted((row["point"], row["seed"]) for row in rows) == [(p, s) for p in (0, 1) for s in (0, 1)]
        played = {(row["point"], row["seed"]): row for row in rows}
        for game in games:
            row = played[(game.point, game.seed)]
            assert row["error"] is None
            for key, value in default_game(game.config).items():
                if key not in CLOCKS:
                    assert row[key] == value, (game.point, game.seed, key)
    finally:
        for process in reversed(started):
            process.terminate()
        for process in reversed(started):
            try:
                process.wait(timeout=10)
            except subprocess.TimeoutExpired:
                process.kill()
                process.wait(timeout=10)
