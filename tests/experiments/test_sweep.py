"""Sweeps: spec expansion and paired seeds, determinism over worker counts, errors, resume, worker death."""

from __future__ import annotations

import functools
import logging
import os
import sys

import cloudpickle
import pyarrow.parquet as pq
import pytest
from distributed import Client, LocalCluster

from pegsn.cli import main
from pegsn.errors import PegsnError
import pegsn
from pegsn.experiments.sweep import (STALL_GRACE_S, SweepSpec, build_sweep, check_versions, dask_client, default_game,
                                    flatten, load_sweep, run_sweep)
from pegsn.sim.result import CLOCKS

SHORT = {"sim.duration_s": 30, "evaders.count": 2, "pursuers.count": 2, "pursuers.model": "double-integrator"}


def spec(seeds: int = 3, **extra) -> SweepSpec:
    data = {"seeds": seeds, "set": SHORT, "grid": {"assignment.method": ["greedy", "bottleneck"]}} | extra
    return SweepSpec.model_validate(data)


def without_timing(rows):
    return [{key: value for key, value in row.items() if key not in CLOCKS} for row in rows]


def read_rows(path):
    return pq.read_table(path).to_pylist()


def direct_rows(sweep):
    """The oracle: every game played directly in a loop, no Dask, no Parquet."""
    return {(game.point, game.seed): default_game(game.config) for game in sweep.games}


def assert_rows_match_direct(rows, sweep):
    expected = direct_rows(sweep)
    assert len(rows) == len(expected) == len({(row["point"], row["seed"]) for row in rows})
    for row in rows:
        summary = expected[(row["point"], row["seed"])]
        assert row["error"] is None
        for key, value in summary.items():
            if key not in CLOCKS:
                assert row[key] == value, (row["point"], row["seed"], key)


def test_points_are_listed_points_times_grid_with_the_same_seeds_everywhere():
    sweep = build_sweep(spec(seeds=4, seed_start=10, points=[{"evaders": {"count": 3}, "pursuers.count": 3},
                                                             {"evaders.count": 5, "pursuers.count": 5}]))
    assert len(sweep.games) == 2 * 2 * 4
    assert sweep.override_keys == ["evaders.count", "pursuers.count", "assignment.method"]
    by_point: dict[int, list[int]] = {}
    for game in sweep.games:
        by_point.setdefault(game.point, []).append(game.seed)
        assert game.config.evaders.count == game.overrides["evaders.count"]
        assert game.config.assignment.method == game.overrides["assignment.method"]
        assert game.config.sim.duration_s == 30  # the [set] table reaches every game
    assert list(by_point.values()) == [[10, 11, 12, 13]] * 4  # common random numbers
    assert len({game.config_hash for game in sweep.games}) == len(sweep.games)
    # two points that differ only in the method: same configuration but that key, same seed
    a, b = sweep.games[0].config.model_dump(), sweep.games[4].config.model_dump()
    assert a.pop("assignment") != b.pop("assignment") and a == b


def test_flatten_turns_toml_tables_into_dotted_keys():
    assert flatten({"a": {"b": 1, "c": {"d": 2}}, "e.f": 3}) == {"a.b": 1, "a.c.d": 2, "e.f": 3}


def test_base_file_is_read_relative_to_the_sweep_file(tmp_path):
    (tmp_path / "base.toml").write_text("[network]\np_d = 0.5\n")
    (tmp_path / "s.toml").write_text('base = "base.toml"\nseeds = 2\n[grid]\nevaders.count = [1, 2]\n')
    sweep = load_sweep(tmp_path / "s.toml")
    assert {game.config.network.p_d for game in sweep.games} == {0.5}
    assert [game.config.evaders.count for game in sweep.games] == [1, 1, 2, 2]


@pytest.mark.parametrize("text, field", [
    ("seeds = 0", "seeds"),
    ("seeds = 2\nsedes = 3", "sedes"),
    ("seeds = 2\n[grid]\nnetwork.p_d = [0.5, 1.5]", "network.p_d"),
    ("seeds = 2\n[grid]\nnetwork.p_dd = [0.5]", "network.p_dd"),
    ("seeds = 2\n[grid]\nnetwork = [0.5]", "network"),
    ("seeds = 2\n[grid]\nevaders.count = []", "grid.evaders.count"),
    ("seeds = 2\n[grid]\nevaders.count = [2, 2]", "same configuration as point 0"),
    ('seeds = 2\ncompare = "assignment.method"\n[grid]\nevaders.count = [2, 3]', "compare"),
    ('seeds = 2\nbase = "missing.toml"', "missing.toml"),
    ("seeds = [", "not valid TOML"),
])
def test_bad_sweep_file_is_one_line_exit_2_and_nothing_written(tmp_path, capsys, text, field):
    (tmp_path / "s.toml").write_text(text)
    with pytest.raises(PegsnError):
        load_sweep(tmp_path / "s.toml")
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and "\n" not in err and "Traceback" not in err
    assert sorted(path.name for path in tmp_path.iterdir()) == ["s.toml"]


def test_bad_worker_count_is_exit_2_and_nothing_written(tmp_path, capsys):
    (tmp_path / "s.toml").write_text("seeds = 1\n[set]\nsim.duration_s = 5")
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--workers", "0"]) == 2
    assert "--workers" in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.fixture(scope="module")
def two_processes():
    """A real LocalCluster of two worker processes (each under a nanny that restarts it)."""
    with dask_client(workers=2) as client:
        yield client


def test_one_and_two_workers_give_the_rows_of_the_direct_loop(tmp_path, two_processes):
    sweep = build_sweep(spec(seeds=3))
    one = run_sweep(sweep, tmp_path / "w1", workers=1, progress=False)  # the default: a fresh LocalCluster
    two = run_sweep(sweep, tmp_path / "w2", client=two_processes, progress=False)
    assert [(o.played, o.failed, o.workers) for o in (one, two)] == [(6, 0, 1), (6, 0, 2)]
    rows = {1: read_rows(one.results), 2: read_rows(two.results)}
    assert without_timing(rows[1]) == without_timing(rows[2])
    assert [(row["point"], row["seed"]) for row in rows[1]] == [(p, s) for p in (0, 1) for s in range(3)]
    assert {row["assignment.method"] for row in rows[1]} == {"greedy", "bottleneck"}
    assert {row["config_hash"] for row in rows[1]} == {game.config_hash for game in sweep.games}
    assert_rows_match_direct(rows[1], sweep)


def raise_on_seed_1(config):
    if config.sim.seed == 1:
        raise ValueError("boom")
    return default_game(config)


@pytest.fixture(scope="module")
def threads_client():
    """An in-process cluster (threads), so a test's own game function needs no import on a worker."""
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


class Workers:
    """A client's ``run`` as a cluster answers it: each worker's answer, or a worker's error."""

    def __init__(self, answers=None, error=None):
        self.answers, self.error = answers, error

    def run(self, function):
        if self.error is not None:
            raise self.error
        return self.answers


def test_a_cluster_whose_workers_run_another_pegsn_is_refused_in_one_line(threads_client):
    check_versions(threads_client, "inproc")  # its worker runs this pegsn
    mixed = Workers({"tcp://a:1": pegsn.__version__, "tcp://b:1": "0.0.1"})
    with pytest.raises(PegsnError, match=r"^--scheduler tcp://s:8786: 1 of 2 workers run another pegsn "
                                         rf"\(tcp://b:1: 0.0.1\); install pegsn {pegsn.__version__} on every"):
        check_versions(mixed, "tcp://s:8786")
    with pytest.raises(PegsnError, match=r"a worker cannot run pegsn \(ModuleNotFoundError: No module named"):
        check_versions(Workers(error=ModuleNotFoundError("No module named 'pegsn'")), "tcp://s:8786")


def test_a_game_that_raises_is_recorded_with_its_error_and_the_sweep_goes_on(tmp_path, threads_client):
    sweep = build_sweep(spec(seeds=3))
    outcome = run_sweep(sweep, tmp_path, client=threads_client, game_fn=raise_on_seed_1, progress=False)
    rows = read_rows(outcome.results)
    assert (outcome.played, outcome.failed, len(rows)) == (6, 2, 6)
    failed = [row for row in rows if row["error"] is not None]
    assert [row["seed"] for row in failed] == [1, 1]
    assert all(row["error"].startswith("ValueError: boom") and row["captured"] is None for row in failed)
    assert all(row["captured"] is not None for row in rows if row["error"] is None)


def test_resume_after_an_interruption_plays_each_game_once(tmp_path, threads_client):
    small, large = build_sweep(spec(seeds=2)), build_sweep(spec(seeds=3))
    seen = []

    def interrupt_after_two(row):
        seen.append(row)
        if len(seen) == 2:
            raise KeyboardInterrupt

    with pytest.raises(KeyboardInterrupt):
        run_sweep(small, tmp_path, client=threads_client, on_row=interrupt_after_two, progress=False)
    assert len(read_rows(tmp_path / "results.parquet")) == 2  # what finished is kept, merged
    with pytest.raises(PegsnError, match="--resume"):
        run_sweep(small, tmp_path, client=threads_client, progress=False)
    outcome = run_sweep(small, tmp_path, client=threads_client, resume=True, progress=False)
    assert (outcome.played, outcome.skipped) == (2, 2)
    outcome = run_sweep(large, tmp_path, client=threads_client, resume=True, extend=True, progress=False)
    assert (outcome.played, outcome.skipped) == (2, 4)
    assert not (tmp_path / "parts").exists()
    assert_rows_match_direct(read_rows(outcome.results), large)


def die_the_first_time(config, marker: str):
    """A game whose worker process dies (``os._exit``) the first time it plays seed 0 with greedy."""
    if config.sim.seed == 0 and config.assignment.method == "greedy":
        try:
            with open(marker, "x") as first:
                first.write(str(os.getpid()))
        except FileExistsError:
            pass
        else:
            os._exit(1)
    return default_game(config)


#: The worker-death test's deadline (pytest-timeout) and its games' time limit [s]. Both are wall time, as
#: the sweep's limits must be: a hung game may wait without using any CPU, and the client sees only wall
#: time. The test takes about 16 s of CPU (three processes start, one restarts, 16 games), and 286 s of
#: wall time at a load of 10 on 2 cores, so its deadline is 600 s. Each game takes under 1 s of CPU, so
#: 300 s stops a progressing game only below 0.3% of a core, where the test could not end in 600 s
#: anyway; and the sweep gives up on futures once no game ends for 300 + STALL_GRACE_S = 420 s, inside the
#: deadline, so the test fails rather than hangs.
KILLED_WORKER_DEADLINE_S, KILLED_WORKER_GAME_TIMEOUT_S = 600, 300.0


@pytest.mark.timeout(KILLED_WORKER_DEADLINE_S)
def test_a_killed_worker_s_games_are_retried_elsewhere_and_recorded_once(tmp_path, two_processes):
    """Fails against a sweep that loses the killed worker's game (the dead task recorded as failed, or given
    up while it is rescheduled) and against one that plays it twice (the client resubmitting the games of a
    worker that died while the scheduler retries them): both checked by planting each in ``sweep.py``."""
    cloudpickle.register_pickle_by_value(sys.modules[__name__])  # the workers cannot import this module
    sweep = build_sweep(spec(seeds=4))
    marker = tmp_path / "died"
    assert KILLED_WORKER_GAME_TIMEOUT_S + STALL_GRACE_S < KILLED_WORKER_DEADLINE_S
    outcome = run_sweep(sweep, tmp_path / "out", client=two_processes, progress=False,
                        game_timeout_s=KILLED_WORKER_GAME_TIMEOUT_S,
                        game_fn=functools.partial(die_the_first_time, marker=str(marker)))
    assert marker.read_text().isdigit()  # a worker process did die in the middle of a game
    assert (outcome.played, outcome.failed) == (8, 0), outcome.errors
    assert_rows_match_direct(read_rows(outcome.results), sweep)


def test_cli_sweep_on_a_scheduler_address_shows_progress_and_resumes(tmp_path, capsys, two_processes):
    (tmp_path / "s.toml").write_text("seeds = 2\n[set]\nsim.duration_s = 10\nevaders.count = 1\n"
                                     "pursuers.count = 1\npursuers.model = 'double-integrator'\n"
                                     "[grid]\nassignment.method = ['greedy', 'bottleneck']\n")
    out = tmp_path / "out"
    address = two_processes.scheduler.address
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--scheduler", address]) == 0
    err = capsys.readouterr().err
    assert "4/4" in err and "failed 0" in err and "games/s" in err
    assert (out / "sweep.toml").read_text() == (tmp_path / "s.toml").read_text()
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(out), "--resume", "--quiet"]) == 0
    assert "0 games played" in capsys.readouterr().err
    assert len(read_rows(out / "results.parquet")) == 4
