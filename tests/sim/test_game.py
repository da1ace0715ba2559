"""The whole loop on small scenarios: capture, determinism, clocks."""

import json
import subprocess
import sys

import numpy as np
import pytest
from scipy.spatial.distance import pdist

from pegsn import config
from pegsn.assignment import greedy
from pegsn.sim import Game, run
from pegsn.sim.game import STREAMS, SafetyCounter, captures_at, component_rngs
from pegsn.sim.result import CLOCKS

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
        for clock in CLOCKS:
            summary.pop(clock)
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
    """Drawing from one component's stream leaves every other stream's draws unchanged, no two
    streams repeat each other, and their draws are uncorrelated (|r| < 5 / sqrt(n) at n = 20,000).
    Fails against one generator shared by all components (checked: the consumed stream shifts the
    others) and against children spawned from one SeedSequence each (identical streams)."""
    n = 20_000
    fresh = {name: rng.random(n) for name, rng in component_rngs(0).items()}
    for used in STREAMS:
        rngs = component_rngs(0)
        rngs[used].random(1000)
        for name in STREAMS:
            if name != used:
                np.testing.assert_array_equal(rngs[name].random(n), fresh[name])
    correlation = np.corrcoef(np.array([fresh[name] for name in STREAMS]))
    assert np.abs(correlation[np.triu_indices(len(STREAMS), 1)]).max() < 5 / np.sqrt(n)
    assert not np.array_equal(component_rngs(1)["evaders"].random(8), fresh["evaders"][:8])


# Definition 1's capture rule, on cases that separate each of its conditions. Each case was run
# against a mutant of captures_at and fails it: the velocity condition dropped, the speed
# tolerance doubled, the radius test made strict or loosened, one pursuer collecting several
# evaders in a step, an evader going to a farther pursuer (pairs taken in index order).

def _at(position, velocity=(0.0, 0.0)):
    return [*position, *velocity]


def test_capture_needs_the_velocity_condition_on_its_own():
    """Same place, too fast: no capture. The evader sits 0.5 m from the pursuer, well inside the
    radius, and only its relative speed (0.9 m/s > 0.5) keeps it free."""
    pursuer = np.array([_at((0.0, 0.0))])
    assert captures_at(pursuer, np.array([_at((0.5, 0.0), (0.9, 0.0))]), radius=2.0, speed=0.5) == []
    assert captures_at(pursuer, np.array([_at((0.5, 0.0), (0.0, 0.45))]), radius=2.0, speed=0.5) == [(0, 0)]


def test_capture_needs_the_position_condition_on_its_own():
    """Same velocity, too far: no capture."""
    pursuer = np.array([_at((0.0, 0.0), (0.3, 0.1))])
    assert captures_at(pursuer, np.array([_at((0.0, 2.1), (0.3, 0.1))]), radius=2.0, speed=0.5) == []


@pytest.mark.parametrize("dv, caught", [(0.5, True), (0.55, False), (0.75, False), (0.99, False)])
def test_the_speed_tolerance_is_exactly_capture_speed(dv, caught):
    """|dv| <= capture_speed, boundary included; 0.55-0.99 m/s (within twice the tolerance) is free."""
    got = captures_at(np.array([_at((0.0, 0.0))]), np.array([_at((1.0, 0.0), (0.0, dv))]), radius=2.0, speed=0.5)
    assert got == ([(0, 0)] if caught else [])


@pytest.mark.parametrize("dp, caught", [(2.0, True), (2.05, False), (3.9, False)])
def test_the_radius_is_exactly_capture_radius(dp, caught):
    got = captures_at(np.array([_at((0.0, 0.0))]), np.array([_at((0.0, dp))]), radius=2.0, speed=0.5)
    assert got == ([(0, 0)] if caught else [])


def test_the_velocity_condition_is_on_the_relative_velocity():
    """Both moving at 0.4 m/s side by side: relative speed 0, captured; their speeds summed would be
    0.8 m/s (killed mutant, mutmut: ``p_v + e_v`` for ``p_v - e_v``)."""
    pursuer = np.array([_at((0.0, 0.0), (0.4, 0.0))])
    assert captures_at(pursuer, np.array([_at((1.0, 0.0), (0.4, 0.0))]), radius=2.0, speed=0.5) == [(0, 0)]


def test_one_pursuer_collects_at_most_one_evader_per_step_the_nearest():
    pursuer = np.array([_at((10.0, 10.0))])
    evaders = np.array([_at((11.5, 10.0)), _at((10.0, 10.4)), _at((9.0, 9.0))])  # all three qualify
    assert captures_at(pursuer, evaders, radius=2.0, speed=0.5) == [(0, 1)]


def test_an_evader_goes_to_the_nearest_qualifying_pursuer_and_pairs_go_nearest_first():
    """Pursuer 0 qualifies for both evaders, pursuer 1 only for evader 0 and is nearer to it: the
    nearest pair (1, 0) goes first, so pursuer 0 takes evader 1. Index order would give (0, 0) and
    leave evader 1 free; a too-fast pursuer 2 sits nearest of all and takes nothing."""
    pursuers = np.array([_at((0.0, 0.0)), _at((1.2, 0.0)), _at((1.0, 0.1), (0.8, 0.0))])
    evaders = np.array([_at((1.0, 0.0)), _at((-1.5, 0.0))])
    assert captures_at(pursuers, evaders, radius=2.0, speed=0.5) == [(1, 0), (0, 1)]


def test_two_pursuers_on_one_evader_capture_it_once():
    pursuers = np.array([_at((0.0, 0.0)), _at((0.0, 1.0))])
    assert captures_at(pursuers, np.array([_at((0.0, 0.7))]), radius=2.0, speed=0.5) == [(1, 0)]


def test_no_pursuers_or_no_evaders_no_pairs():
    assert captures_at(np.zeros((0, 4)), np.zeros((3, 4)), radius=2.0, speed=0.5) == []
    assert captures_at(np.zeros((3, 4)), np.zeros((0, 4)), radius=2.0, speed=0.5) == []


def _captures_brute_force(pursuers, evaders, radius, speed):
    """The rule over all P x E pairs, as it was written before the k-d tree: repeated argmin."""
    dp = np.linalg.norm(pursuers[:, None, :2] - evaders[None, :, :2], axis=-1)
    dv = np.linalg.norm(pursuers[:, None, 2:] - evaders[None, :, 2:], axis=-1)
    distance = np.where((dp <= radius) & (dv <= speed), dp, np.inf)
    pairs = []
    while np.isfinite(distance).any():
        i, j = np.unravel_index(np.argmin(distance), distance.shape)
        pairs.append((int(i), int(j)))
        distance[i, :] = np.inf
        distance[:, j] = np.inf
    return pairs


def _crowd(rng, n, side, lattice):
    """(n, 4) states; on a lattice of 0.5 m and 0.25 m/s (exact in binary) many pairs sit exactly at
    the radius, the speed tolerance and each other's distances (ties), else uniform."""
    if lattice:
        return np.hstack([rng.integers(0, int(2 * side), (n, 2)) * 0.5, rng.integers(-3, 4, (n, 2)) * 0.25])
    return np.hstack([rng.uniform(0, side, (n, 2)), rng.uniform(-0.6, 0.6, (n, 2))])


@pytest.mark.parametrize("lattice", [True, False])
def test_captures_match_the_pairwise_rule_on_random_crowds_with_ties(lattice):
    """The k-d tree version against the brute force over all pairs, pair for pair and in order, on 300
    random crowds (P, E up to 60 in a square where most pursuers have several candidates; every pair
    measured up to ``ALL_PAIRS``, a k-d tree above). On the
    lattice, pairs exactly at the radius (2.0 m) and at the speed tolerance (0.5 m/s) and ties of
    distance are frequent (counted below); checked against mutants that fail it: ``<`` for ``<=`` on
    either bound, and the ties broken in the tree's order rather than (pursuer, evader)."""
    rng = np.random.default_rng(14)
    at_radius = ties = 0
    for _ in range(300):
        pursuers = _crowd(rng, int(rng.integers(0, 60)), 12.0, lattice)
        evaders = _crowd(rng, int(rng.integers(0, 60)), 12.0, lattice)
        assert captures_at(pursuers, evaders, 2.0, 0.5) == _captures_brute_force(pursuers, evaders, 2.0, 0.5)
        dp = np.linalg.norm(pursuers[:, None, :2] - evaders[None, :, :2], axis=-1)
        at_radius += np.count_nonzero(dp == 2.0)
        ties += len(dp[dp <= 2.0]) - len(np.unique(dp[dp <= 2.0]))
    assert not lattice or (at_radius > 1000 and ties > 1000)


def test_the_safety_counter_matches_the_pairwise_count_on_random_walks_with_ties():
    """Collisions and the smallest separation against ``pdist`` over all pairs, on random walks of 20
    and 60 pursuers (every pair measured; a k-d tree) on a 0.5 m lattice (pairs exactly at epsilon =
    1 m are frequent and are not inside) and off it. Fails against ``<=`` for ``<`` and a counter that
    forgets the pairs already inside."""
    rng = np.random.default_rng(15)
    for n, lattice in ((20, True), (60, True), (20, False), (60, False)):
        counter = SafetyCounter(safe_distance=1.0)
        points = _crowd(rng, n, 8.0, lattice)[:, :2]
        before = np.zeros(n * (n - 1) // 2, dtype=bool)
        collisions, smallest, at_epsilon = 0, np.inf, 0
        for _ in range(200):
            step = rng.integers(-1, 2, (n, 2)) * 0.5 if lattice else rng.normal(0, 0.3, (n, 2))
            points = np.clip(points + step, 0, 8.0 * n / 40)
            counter.step(np.hstack([points, np.zeros((n, 2))]))
            gap = pdist(points)
            close = gap < 1.0
            collisions += np.count_nonzero(close & ~before)
            before, smallest = close, min(smallest, gap.min())
            at_epsilon += np.count_nonzero(gap == 1.0)
        assert counter.collisions == collisions and counter.min_separation == smallest
        assert not lattice or at_epsilon > 1000


def _positions(*xy):
    return np.array([[*p, 0.0, 0.0] for p in xy])


def test_a_collision_is_counted_once_per_entry_into_the_safe_ball():
    """Pair (0, 1) is inside epsilon for three steps, leaves, and comes back for two: 2 collisions.
    Counting every step gives 5 (checked against that mutant); a pair exactly at epsilon is not inside."""
    counter = SafetyCounter(safe_distance=1.0)
    far = (50.0, 50.0)
    gaps = [3.0, 0.9, 0.5, 0.8, 1.0, 2.0, 0.99, 0.3, 4.0]
    for gap in gaps:
        counter.step(_positions((0.0, 0.0), (gap, 0.0), far))
    assert counter.collisions == 2
    assert counter.min_separation == pytest.approx(0.3)


def test_a_pair_that_comes_exactly_to_epsilon_is_not_a_collision_and_velocities_do_not_count():
    """Separation is |p_i - p_j| in the plane only: a pair 0.9 m apart with velocities 3 m/s apart is
    inside, one at exactly epsilon is not (killed mutants, mutmut: ``<=`` for ``<``, and the distance
    taken over position and velocity columns)."""
    counter = SafetyCounter(safe_distance=1.0)
    counter.step(np.array([[0.0, 0.0, 0.0, 0.0], [3.0, 0.0, 0.0, 0.0]]))
    counter.step(np.array([[0.0, 0.0, 0.0, 0.0], [1.0, 0.0, 0.0, 0.0]]))
    counter.step(np.array([[0.0, 0.0, 0.0, 0.0], [3.0, 0.0, 0.0, 0.0]]))
    assert counter.collisions == 0 and counter.min_separation == 1.0
    counter.step(np.array([[0.0, 0.0, 3.0, 0.0], [0.9, 0.0, 0.0, 0.0]]))
    assert counter.collisions == 1 and counter.min_separation == pytest.approx(0.9)


def test_collisions_of_different_pairs_count_separately_even_when_simultaneous():
    counter = SafetyCounter(safe_distance=1.0)
    counter.step(_positions((0, 0), (5, 0), (10, 0), (15, 0)))
    counter.step(_positions((0, 0), (0.5, 0), (10, 0), (10.2, 0)))  # pairs (0, 1) and (2, 3) enter
    counter.step(_positions((0, 0), (0.6, 0), (10, 0), (10.2, 0)))  # both stay inside: nothing new
    counter.step(_positions((0.4, 0), (0.6, 0), (10, 0), (10.2, 0)))  # ... (0, 1) stays, nothing new
    assert counter.collisions == 2 and counter.min_separation == pytest.approx(0.2)


def test_one_pursuer_has_no_pairs():
    counter = SafetyCounter(safe_distance=1.0)
    counter.step(_positions((0.0, 0.0)))
    assert counter.collisions == 0 and counter.min_separation == np.inf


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
    return {key: value for key, value in result.summary().items() if key not in CLOCKS}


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


KERNEL_CHECK = """
import gc, json, sys
from numba.core.dispatcher import Dispatcher
from pegsn import config
from pegsn.sim import Game

def overloads():
    return {f"{d.py_func.__module__}.{d.py_func.__qualname__}": len(d.signatures) for d in gc.get_objects()
            if isinstance(d, Dispatcher) and d.py_func.__module__.startswith("pegsn")}

game = Game(config.load(overrides=json.loads(sys.argv[1])))
built = overloads()
while not game.done:
    game.step()
played = overloads()
print(json.dumps({"loaded": sorted(k for k, n in built.items() if n),
                  "in_game": sorted(k for k, n in played.items() if n > built.get(k, 0)),
                  "kernel_load_s": game.result().kernel_load_s}))
"""

#: one game per compiled part a configuration can choose: each tracker with kernels, each planner, the
#: follower with obstacles, each control law and pursuer model (short games: only which kernels run counts)
KERNEL_GAMES = {
    "default": {},
    "hierarchical tracker": {"tracking.method": "mcmcda-hierarchical"},
    "gnn tracker": {"tracking.method": "gnn"},
    "simultaneous planner": {"planning.method": "simultaneous", "evaders.count": 3, "pursuers.count": 3},
    "encircle planner": {"planning.method": "encircle"},
    "min-area planner": {"planning.method": "min-area"},
    "obstacles": {"following.obstacles": [[50.0, 50.0, 3.0]]},
    "double integrator, bang-bang": {"pursuers.model": "double-integrator", "control.method": "bang-bang"},
    "discrete control": {"control.method": "discrete"},
}


@pytest.mark.parametrize("overrides", KERNEL_GAMES.values(), ids=KERNEL_GAMES.keys())
def test_a_game_loads_every_kernel_it_calls_before_its_clock_starts(overrides):
    """The parts' ``KERNELS`` (of their classes' modules, inherited ones included) cover what each game
    calls: in a fresh process, every compiled kernel it calls is loaded from numba's cache while the
    game is built (``kernel_load_s``, outside ``wall_time_s``), and none is loaded or compiled while it
    plays. The game played here first fills the cache where it is cold. Before the inherited lists and
    the simultaneous planner's, the hierarchical tracker and the simultaneous planner loaded 5
    kernels each inside the game, and the obstacles case ``mpc._csr``."""
    overrides = [f"{key}={json.dumps(value)}" for key, value in {"sim.duration_s": 8.0, **overrides}.items()]
    run(config.load(overrides=overrides))
    out = subprocess.run([sys.executable, "-c", KERNEL_CHECK, json.dumps(overrides)], capture_output=True,
                         text=True, timeout=300, check=True)
    report = json.loads(out.stdout)
    assert report["in_game"] == []
    assert report["loaded"] and report["kernel_load_s"] > 0
