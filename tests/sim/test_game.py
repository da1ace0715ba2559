"""The whole loop on small scenarios: capture, determinism, clocks."""

import json

import numpy as np
import pytest

from pegsn import config
from pegsn.assignment import greedy
from pegsn.sim import Game, run
from pegsn.sim.game import captures_at, component_rngs

SMALL = ["evaders.count=2", "pursuers.count=2", "sim.duration_s=120"]


def test_the_default_hierarchy_captures_a_small_game():
    result = run(config.load(overrides=SMALL, seed=1))
    summary = result.summary()
    assert summary["captured"] == summary["evaders"] == 2 and summary["all_captured"] is True
    assert summary["time_to_capture_all"] == max(summary["capture_times"])
    assert summary["tracking_gospa_mean"] is not None
    assert len(result.history.t) == int(result.duration_s) + (result.duration_s % 1 > 0)
    assert result.history.end_t == result.duration_s  # the game's last instant, after its last capture
    assert np.isnan(result.history.end_evader_position).all()  # both captured: none left alive


def test_same_seed_same_result_and_other_seed_differs():
    a = run(config.load(overrides=SMALL, seed=4)).summary()
    b = run(config.load(overrides=SMALL, seed=4)).summary()
    c = run(config.load(overrides=SMALL, seed=5)).summary()
    for summary in (a, b, c):
        summary.pop("wall_time_s")
    assert a == b and a != c


def test_common_random_numbers_across_assignment_methods():
    """Evader paths do not depend on the assignment algorithm (paired comparisons)."""
    runs = [run(config.load(overrides=SMALL + ["sim.duration_s=20", f"assignment.method={m}"], seed=2))
            for m in ("greedy", "bottleneck")]
    first = min(runs[0].capture_times + runs[1].capture_times + [20.0])  # captured evaders vanish
    k = int(np.searchsorted(runs[0].history.t, first))
    assert k > 5
    np.testing.assert_array_equal(runs[0].history.evader_position[:k], runs[1].history.evader_position[:k])


def test_component_streams_are_independent():
    rngs = component_rngs(0)
    draws = {name: rng.random() for name, rng in rngs.items()}
    assert len(set(draws.values())) == len(draws)


def test_capture_rule_needs_position_and_velocity_together():
    pursuers = np.array([[0.0, 0, 0, 0], [10.0, 0, 1, 0]])
    evaders = np.array([[1.0, 0, 1.0, 0], [10.5, 0, 1.2, 0], [0.5, 0, 0.1, 0]])
    assert captures_at(pursuers, evaders, radius=2.0, speed=0.5) == [(0, 2), (1, 1)]
    assert captures_at(pursuers, evaders, radius=0.1, speed=0.5) == []


def test_no_evaders_no_captures():
    summary = run(config.load(overrides=["evaders.count=0", "sim.duration_s=5"])).summary()
    assert summary["captured"] == 0 and summary["time_to_capture_all"] is None and not summary["all_captured"]
    assert len(run(config.load(overrides=["evaders.count=0"])).history.t) == 1  # the first scan is kept


def _recorded_games():
    from game_fixture import CASES

    return [(name, seed) for name, (_, seeds) in CASES.items() for seed in seeds]


@pytest.mark.parametrize("name, seed", _recorded_games())
def test_results_are_bit_identical_to_the_recorded_games(name, seed):
    """Every summary, capture list and history array of the recorded games (``game_fixture.py``: the
    default game on 20 seeds, greedy assignment, smart evaders, a lossy delayed link) is reproduced
    exactly (the summary's keys added since, the names of the methods played, aside). A change of any
    number of any game fails this (tried: the capture speed 0.5 -> 0.51 m/s fails 2 of default-0,
    default-2, greedy-0 and greedy-1; the radius 2.0 -> 2.01 m changes none of the four, whose captures
    the speed decides)."""
    from game_fixture import CASES, FIXTURE, fingerprint

    want = json.loads(FIXTURE.read_text())[name][str(seed)]
    got = fingerprint(run(config.load(overrides=CASES[name][0], seed=seed)))
    got["summary"] = {key: got["summary"][key] for key in want["summary"]}  # keys added since: not results
    assert got == want


def _without_wall_time(result):
    summary = result.summary()
    summary.pop("wall_time_s")
    return summary


def test_a_game_stepped_scan_by_scan_is_the_game_run_plays_and_reset_replays_it():
    cfg = config.load(overrides=SMALL + ["sim.duration_s=30"], seed=3)
    game = Game(config.load(overrides=SMALL + ["sim.duration_s=30"], seed=0))
    first = game.reset(seed=3)
    assert first.t == 0.0 and first.tracks == [] and first.assignment.tolist() == [-1, -1]
    scans = 0
    while not game.done:
        game.step_scan()
        scans += 1
        assert game.done or game.scan_due
        view = game.observe()
        assert view.t == pytest.approx(scans * cfg.sim.scan_period_s) or game.done
    assert _without_wall_time(game.result()) == _without_wall_time(run(cfg))
    game.reset()
    while not game.done:
        game.step()
    assert _without_wall_time(game.result()) == _without_wall_time(run(cfg))
    with pytest.raises(RuntimeError, match="game is over"):
        game.step()


def test_observe_is_the_base_stations_view_and_truth_the_evaders():
    game = Game(config.load(overrides=SMALL, seed=1))
    for _ in range(8):
        game.step_scan()
    view, truth = game.observe(), game.truth()
    assert {"evaders", "alive", "captured_at"}.isdisjoint(vars(view))  # no field of the truth
    assert view.tracks == game.station.tracks and view.pursuers.shape == (2, 4)
    assert np.all(view.energy_left <= game.config.pursuers.mass ** 2 * game.config.pursuers.energy_budget)
    assert truth.evaders.shape == (2, 4) and truth.alive.all() and np.isnan(truth.captured_at).all()
    truth.evaders[:] = 0.0  # a copy: the game is not changed through it
    assert np.all(game.evaders.state != 0.0)


def test_on_scan_receives_the_game_at_every_scan():
    times = []
    result = run(config.load(overrides=SMALL + ["sim.duration_s=5"]), on_scan=lambda game: times.append(game.t))
    assert times == pytest.approx(result.history.t.tolist()) and len(times) == 5


def test_a_layer_given_as_an_instance_replaces_the_configured_one():
    """``assignment=greedy`` plays exactly the game of ``assignment.method = "greedy"``, and an
    outside acceleration (``step(u)``) replaces the followers' where it is finite."""
    small = SMALL + ["sim.duration_s=20"]
    by_name = run(config.load(overrides=small + ["assignment.method=greedy"], seed=2))
    by_instance = run(config.load(overrides=small, seed=2), assignment=greedy)
    assert _without_wall_time(by_name) == _without_wall_time(by_instance)
    with pytest.raises(TypeError, match="unknown layer 'tracker'"):
        Game(config.load(overrides=small), tracker=object())
    game = Game(config.load(overrides=small + ["pursuers.model=double-integrator"], seed=2))
    game.step(np.array([[0.5, 0.0], [np.nan, np.nan]]))
    assert game.pursuers.state[0, 2:].tolist() == pytest.approx([0.05, 0.0])
