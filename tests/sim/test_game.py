"""The whole loop on small scenarios: capture, determinism, clocks."""

import numpy as np
import pytest

from pegsn import config
from pegsn.sim import run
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
