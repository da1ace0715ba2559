"""Faults of `pegsn sweep`: changed specifications on --resume, failed and hung games, lost futures,
corrupt parts, worker bounds, the dashboard, hostile seeds and output folders.

Games are tiny (1 v 1, 4 s simulated) and run on an in-process cluster of threads, so a test's own
game function needs no import on a worker and the suite's CPU stays small.
"""

from __future__ import annotations

import functools
import logging
import time

import pyarrow.parquet as pq
import pytest
from distributed import Client, LocalCluster

from pegsn.cli import main
from pegsn.errors import PegsnError
from pegsn.experiments import sweep as sweeps
from pegsn.experiments.sweep import SweepSpec, build_sweep, default_game, load_sweep, run_sweep

TINY = {"sim.duration_s": 4, "evaders.count": 1, "pursuers.count": 1, "pursuers.model": "double-integrator"}


def spec(seeds=2, grid=("greedy", "bottleneck"), **extra) -> SweepSpec:
    return SweepSpec.model_validate({"seeds": seeds, "set": TINY, "grid": {"assignment.method": list(grid)}} | extra)


def rows(path):
    return pq.read_table(path).to_pylist()


@pytest.fixture(scope="module")
def threads():
    with LocalCluster(n_workers=1, threads_per_worker=2, processes=False, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


def fail_seed_1_once(config, seen=set()):
    if config.sim.seed == 1 and config.assignment.method not in seen:
        seen.add(config.assignment.method)
        raise ValueError("flaky")
    return default_game(config)


def test_resume_with_a_reordered_grid_and_more_seeds_is_refused_naming_the_change(tmp_path, threads):
    run_sweep(build_sweep(spec(seeds=2)), tmp_path, client=threads, progress=False)
    changed = build_sweep(spec(seeds=3, grid=("bottleneck", "greedy")))
    with pytest.raises(PegsnError, match=r'^--resume: .*grid\.assignment\.method: \["greedy", "bottleneck"\] -> '
                                         r'\["bottleneck", "greedy"\]; seeds: 2 -> 3\)') as caught:
        run_sweep(changed, tmp_path, client=threads, resume=True, progress=False)
    assert "\n" not in str(caught.value)
    assert len(rows(tmp_path / "results.parquet")) == 4  # nothing mixed in


def test_resume_refuses_a_changed_duration_and_takes_more_seeds_only_with_extend(tmp_path, threads):
    run_sweep(build_sweep(spec(seeds=2)), tmp_path, client=threads, progress=False)
    longer = build_sweep(spec(seeds=2, set={**TINY, "sim.duration_s": 5}))
    with pytest.raises(PegsnError, match=r"set\.sim\.duration_s: 4 -> 5"):
        run_sweep(longer, tmp_path, client=threads, resume=True, progress=False)
    with pytest.raises(PegsnError, match=r"seeds: 2 -> 1"):
        run_sweep(build_sweep(spec(seeds=1)), tmp_path, client=threads, resume=True, progress=False)
    with pytest.raises(PegsnError, match=r"^--resume: the sweep now has 3 seeds per point, .* 2; pass --extend "
                                         r"to play the 2 new games, or restore seeds = 2$"):
        run_sweep(build_sweep(spec(seeds=3)), tmp_path, client=threads, resume=True, progress=False)
    assert len(rows(tmp_path / "results.parquet")) == 4  # nothing added
    outcome = run_sweep(build_sweep(spec(seeds=3)), tmp_path, client=threads, resume=True, extend=True,
                        progress=False)
    assert (outcome.played, outcome.skipped, outcome.extended) == (2, 4, (2, 3))
    keys = [(row["point"], row["seed"]) for row in rows(outcome.results)]
    assert keys == [(p, s) for p in (0, 1) for s in range(3)]
    assert pq.read_schema(outcome.results).metadata[sweeps.SPEC_HASH_KEY] == build_sweep(spec(seeds=3)).digest().encode()


def test_an_edited_base_file_is_a_changed_sweep(tmp_path, threads):
    (tmp_path / "base.toml").write_text("[network]\np_d = 0.9\n")
    (tmp_path / "s.toml").write_text('base = "base.toml"\nseeds = 1\n[set]\nsim.duration_s = 4\nevaders.count = 1\n'
                                     'pursuers.count = 1\n')
    run_sweep(load_sweep(tmp_path / "s.toml"), tmp_path / "out", client=threads, progress=False)
    (tmp_path / "base.toml").write_text("[network]\np_d = 0.8\n")
    with pytest.raises(PegsnError, match=r"base\.network\.p_d: 0\.9 -> 0\.8"):
        run_sweep(load_sweep(tmp_path / "s.toml"), tmp_path / "out", client=threads, resume=True, progress=False)


def test_failed_games_are_retried_on_resume_listed_and_kept_once(tmp_path, threads):
    sweep = build_sweep(spec(seeds=2))
    first = run_sweep(sweep, tmp_path, client=threads, progress=False, game_fn=fail_seed_1_once)
    assert (first.played, first.failed) == (4, 2)
    again = run_sweep(sweep, tmp_path, client=threads, resume=True, progress=False, game_fn=fail_seed_1_once)
    assert (again.played, again.failed, again.skipped, again.retried) == (2, 0, 2, [(0, 1), (1, 1)])
    recorded = rows(again.results)
    assert [(row["point"], row["seed"]) for row in recorded] == [(0, 0), (0, 1), (1, 0), (1, 1)]
    assert all(row["error"] is None for row in recorded)


def test_a_sweep_with_failed_games_exits_3_and_lists_them(tmp_path, threads, capsys, monkeypatch):
    (tmp_path / "s.toml").write_text("seeds = 2\n[set]\nsim.duration_s = 4\nevaders.count = 1\npursuers.count = 1\n")
    real = sweeps.run_sweep
    monkeypatch.setattr(sweeps, "run_sweep", lambda *a, **k: real(*a, **{**k, "client": threads,
                                                                      "game_fn": fail_seed_1_once}))
    fail_seed_1_once.__defaults__[0].clear()
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 3
    err = capsys.readouterr().err
    assert "failed: point 0 seed 1: ValueError: flaky" in err and "1 failed" in err
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet", "--resume"]) == 0
    assert "retried 1 failed games: point 0 seed 1" in capsys.readouterr().err


def hang(config):
    while True:  # a game that never ends, in Python (the time limit stops it)
        time.sleep(0.01)


def test_a_hung_game_is_stopped_by_its_time_limit_and_recorded_as_failed(tmp_path, threads):
    start = time.monotonic()
    outcome = run_sweep(build_sweep(spec(seeds=1)), tmp_path, client=threads, progress=False, game_fn=hang,
                        game_timeout_s=0.5)
    assert time.monotonic() - start < 60
    assert outcome.failed == 2
    assert all(row["error"].startswith("GameTimeout") for row in rows(outcome.results))


def block_in_c(config):
    time.sleep(3)  # one call the time limit cannot interrupt
    return default_game(config)


def test_a_future_that_will_not_complete_in_time_is_recorded_and_the_sweep_ends(tmp_path, threads, monkeypatch):
    monkeypatch.setattr(sweeps, "STALL_GRACE_S", 0.5)
    outcome = run_sweep(build_sweep(spec(seeds=1)), tmp_path, client=threads, progress=False, game_fn=block_in_c,
                        game_timeout_s=0.2)
    assert outcome.failed == 2 and all("no game finished" in line for line in outcome.errors)
    time.sleep(3)  # let the blocked threads finish before the next test uses the cluster


def stuck_in_c_at_seed_0(config, seconds=7.0):
    if config.sim.seed == 0:
        time.sleep(seconds)  # past the stall limit (5 s), where the time limit cannot interrupt
    return {"captured": 1}


def test_a_stall_fails_the_games_being_executed_not_those_queued_behind_them(tmp_path, monkeypatch):
    # One thread: seed 0 holds it past the stall limit; seeds 1 and 2 wait behind it and then play at
    # once. The stall check, 5 s after the start, must fail only seed 0 (it failed all three). The
    # margins are seconds (seed 0 starts within 5 s; the other two end within 3 s of its return),
    # so a loaded machine's scheduling delays cannot change the outcome; the test mostly sleeps.
    monkeypatch.setattr(sweeps, "STALL_GRACE_S", 4.8)
    with LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None,
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as one_thread:
        outcome = run_sweep(build_sweep(spec(seeds=3, grid=("greedy",))), tmp_path, client=one_thread, progress=False,
                            game_fn=stuck_in_c_at_seed_0, game_timeout_s=0.2)
    by_seed = {row["seed"]: row["error"] for row in rows(outcome.results)}
    assert by_seed[0].startswith("TimeoutError: no game finished in 5 s")
    assert by_seed[1] is None and by_seed[2] is None and outcome.failed == 1


def test_without_a_time_limit_a_long_game_is_never_failed_as_stalled(tmp_path, threads, monkeypatch):
    monkeypatch.setattr(sweeps, "STALL_GRACE_S", 0.3)
    monkeypatch.setattr(sweeps, "GAME_TIMEOUT_S", 0.1)  # the stall limit once took the default in its place
    outcome = run_sweep(build_sweep(spec(seeds=1, grid=("greedy",))), tmp_path, client=threads, progress=False,
                        game_fn=functools.partial(stuck_in_c_at_seed_0, seconds=2.0), game_timeout_s=None)
    assert outcome.failed == 0 and rows(outcome.results)[0]["captured"] == 1


def swallow_everything(config):
    while True:  # a game (or a plug-in layer) that catches every Exception and plays on
        try:
            time.sleep(0.01)
        except Exception:  # noqa: BLE001 - the fault under test
            pass


def test_the_time_limit_is_not_swallowed_by_a_game_that_catches_exception(tmp_path, threads):
    start = time.monotonic()
    outcome = run_sweep(build_sweep(spec(seeds=1, grid=("greedy",))), tmp_path, client=threads, progress=False,
                        game_fn=swallow_everything, game_timeout_s=0.3)
    assert time.monotonic() - start < 60
    assert rows(outcome.results)[0]["error"].startswith("GameTimeout")


def test_a_part_moved_away_does_not_make_the_next_part_replace_another(tmp_path):
    store = sweeps.ResultStore(tmp_path)
    for seed in range(3):
        store.append([{"point": 0, "seed": seed, "error": None}])
    first = next(store.part_paths())
    first.rename(tmp_path / "moved-away.parquet")
    sweeps.ResultStore(tmp_path).append([{"point": 0, "seed": 3, "error": None}])  # as a resumed sweep's store
    assert sorted(row["seed"] for row in sweeps.ResultStore(tmp_path).rows()) == [1, 2, 3]


def test_a_zero_game_timeout_is_refused_not_taken_as_the_default(tmp_path, capsys):
    (tmp_path / "s.toml").write_text("seeds = 1\n")
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--game-timeout", "0"]) == 2
    assert "--game-timeout: must be within (0, " in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


def test_a_corrupt_part_on_resume_is_one_line(tmp_path, threads):
    sweep = build_sweep(spec(seeds=1))
    run_sweep(sweep, tmp_path, client=threads, progress=False)
    (tmp_path / "parts").mkdir()
    (tmp_path / "parts" / "part-000009.parquet").write_bytes(b"PAR1 not really")
    with pytest.raises(PegsnError, match=r"part-000009\.parquet: not a readable Parquet file"):
        run_sweep(sweep, tmp_path, client=threads, resume=True, progress=False)


@pytest.mark.parametrize("text, field", [
    ("seeds = 2\nseed_start = 18446744073709551615", "seed_start"),
    ("seeds = 2\nseed_start = 9223372036854775807", "seed_start"),
    ("seeds = 100000000", "seeds"),
    ("seeds = true", "seeds"),
    ('seeds = "3"', "seeds"),
    ("seeds = 1000\n[grid]\nevaders.count = " + str(list(range(1001))), "seeds"),
])
def test_hostile_seed_counts_are_one_line_before_any_game(tmp_path, capsys, text, field):
    (tmp_path / "s.toml").write_text(text)
    start = time.monotonic()
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--quiet"]) == 2
    err = capsys.readouterr().err.strip()
    assert field in err and "\n" not in err and time.monotonic() - start < 30
    assert not (tmp_path / "out").exists()


def test_more_workers_than_cpus_is_refused(tmp_path, capsys):
    (tmp_path / "s.toml").write_text("seeds = 1\n")
    workers = str(sweeps.max_workers() + 1)
    assert main(["sweep", str(tmp_path / "s.toml"), "--out", str(tmp_path / "out"), "--workers", workers]) == 2
    assert "--workers: must be within [1, " in capsys.readouterr().err
    assert not (tmp_path / "out").exists()


@pytest.mark.parametrize("dashboard", [False, True])
def test_the_local_cluster_listens_on_loopback_and_its_dashboard_is_off_unless_asked(dashboard):
    import urllib.error
    import urllib.request

    with sweeps.dask_client(workers=1, dashboard=dashboard) as client:
        scheduler = client.cluster.scheduler
        assert client.scheduler.address.startswith("tcp://127.0.0.1:")
        hosts = {sock.getsockname()[0] for sock in scheduler.http_server._sockets.values()}
        assert hosts == {"127.0.0.1"}  # the HTTP server too, dashboard or not
        port = client.scheduler_info()["services"]["dashboard"]
        try:
            status = urllib.request.urlopen(f"http://127.0.0.1:{port}/status", timeout=30).status
        except urllib.error.HTTPError as error:
            status = error.code
        assert (status == 200) == dashboard


def test_sweep_refuses_a_folder_with_the_users_sweep_file_and_a_path_under_a_file(tmp_path, capsys):
    (tmp_path / "sweep.toml").write_text("seeds = 1\n")
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path), "--quiet"]) == 2
    (tmp_path / "afile").write_text("x")
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path / "afile"), "--quiet"]) == 2
    assert main(["sweep", str(tmp_path / "sweep.toml"), "--out", str(tmp_path / "afile" / "x"), "--quiet"]) == 2
    assert capsys.readouterr().err.count("pegsn: --out") == 3
    assert (tmp_path / "sweep.toml").read_text() == "seeds = 1\n" and (tmp_path / "afile").read_text() == "x"


def test_extend_without_resume_is_refused_before_anything(tmp_path, capsys):
    (tmp_path / "s.toml").write_text("seeds = 2\n")
    assert main(["sweep", str(tmp_path / "s.toml"), "--extend", "--out", str(tmp_path / "o")]) == 2
    assert capsys.readouterr().err.strip() == "pegsn: --extend: only with --resume (it adds seeds to a recorded sweep)"
    assert not (tmp_path / "o").exists()
    with pytest.raises(PegsnError, match=r"^--extend: only with --resume"):  # the Python API too, not ignored
        run_sweep(build_sweep(spec()), tmp_path / "p", extend=True, progress=False)
    assert not (tmp_path / "p").exists()
