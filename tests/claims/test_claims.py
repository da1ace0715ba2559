"""The README's headline properties, each at a small but sufficient sample with a statistical criterion.

The headline numbers themselves come from ``benchmarks/`` and ``pegsn figure`` / ``avoidance`` at
hundreds of seeds; these tests guard the property each number supports, at the fewest seeds that
still decide it, so that a regression fails CI instead of passing silently. About 70 s of CPU in all.
"""

from __future__ import annotations

import importlib.util
from pathlib import Path

import numpy as np
import pytest
import scipy.stats

from pegsn import config
from pegsn.assignment import bottleneck, bottleneck_value, greedy
from pegsn.control import time_to_capture_matrix
from pegsn.experiments import fig4
from pegsn.experiments.assignment_ratio import ChaseSetup, assign_batch, instances
from pegsn.experiments.avoidance import play
from pegsn.sim import run


def _t_interval(x: np.ndarray, level: float = 0.95) -> tuple[float, float]:
    """The two-sided Student t interval of the mean of ``x``."""
    half = scipy.stats.t.ppf(0.5 + level / 2, len(x) - 1) * np.std(x, ddof=1) / np.sqrt(len(x))
    return float(np.mean(x) - half), float(np.mean(x) + half)


def test_robust_captures_faster_than_discrete_at_unit_noise():
    """Fig. 4 at k = 1: over 30 paired seeds (the same evader paths and noise draws) the 95% interval
    of robust minus discrete capture time lies below 0 (measured: -3.8 s [-4.5, -3.1]; the README's
    200 seeds give 18.2 against 22.0 s), and both capture in every seed. Fails against a robust
    factory that drops W, Z, N (checked: the law is then level with discrete)."""
    scenario = fig4.Scenario()
    draws = fig4.Draws.sample(0, 30, scenario)
    robust, discrete = (fig4.simulate(name, 1.0, draws, scenario) for name in ("robust", "discrete"))
    assert not np.isnan(robust["capture_time"]).any() and not np.isnan(discrete["capture_time"]).any()
    low, high = _t_interval(robust["capture_time"] - discrete["capture_time"])
    assert high < 0, (low, high)


@pytest.mark.parametrize("seed", range(5))
def test_the_default_game_captures_every_evader_without_a_collision(seed):
    """``pegsn run`` at seeds 0-4: all 5 evaders captured, no pair of pursuers closer than epsilon."""
    summary = run(config.load(seed=seed)).summary()
    assert summary["captured"] == summary["evaders"] == 5 and summary["all_captured"]
    assert summary["collisions"] == 0 and summary["min_separation"] >= config.load().pursuers.safe_distance


@pytest.mark.parametrize("scenario", ["swap", "cross3", "ring", "game"])
def test_both_safety_layers_keep_every_pair_apart(scenario):
    """The head-on swap, the 3-way crossing, the ring of 20 and the 5 v 5 game with the planner and the
    MPC follower, 10 seeds each: 0 pairs closer than epsilon in any game. Without the layers the swap
    collides in every seed (``tests/experiments/test_avoidance.py``); 0/10 bounds the rate of games
    with a collision below 26% (one-sided 95%, 1 - 0.05^(1/10)); the README's 200 seeds below 1.5%."""
    epsilon = config.load().pursuers.safe_distance
    rows = [play(scenario, "both", seed) for seed in range(10)]
    assert [row["collisions"] for row in rows] == [0] * 10
    assert min(row["min_separation"] for row in rows) >= epsilon
    assert all(row["time_to_capture_all"] is not None for row in rows)


def test_greedy_over_bottleneck_is_at_least_one_and_grows_with_the_number_of_pairs():
    """The model ratio (section V.B) of greedy's to the bottleneck's time to capture all, on 200 random
    instances each of 3, 5 and 10 pairs: never below 1, and its mean grows from 3 to 5 and from 5 to
    10 pairs (Welch 95% intervals of the differences above 0; measured means 1.11, 1.19, 1.34, the
    README's 1.10, 1.19, 1.34). Fails against the bottleneck assigner replaced by greedy (checked)."""
    setup, ratios = ChaseSetup(), {}
    for n in (3, 5, 10):
        pursuers, evaders = instances(setup, n, 200, np.random.default_rng([0, n]))
        cost = np.array([time_to_capture_matrix(p, e, np.zeros(n), 0.0, setup.u_max)
                         for p, e in zip(pursuers, evaders)])
        value = {name: np.array([bottleneck_value(c, np.arange(n), t) for c, t in zip(cost, assign_batch(cost, f))])
                 for name, f in (("greedy", greedy), ("bottleneck", bottleneck))}
        ratios[n] = value["greedy"] / value["bottleneck"]
        assert ratios[n].min() >= 1.0 - 1e-12
    for small, large in ((3, 5), (5, 10)):
        a, b = ratios[small], ratios[large]
        se = np.sqrt(a.var(ddof=1) / len(a) + b.var(ddof=1) / len(b))
        dof = se**4 / ((a.var(ddof=1) / len(a)) ** 2 / (len(a) - 1) + (b.var(ddof=1) / len(b)) ** 2 / (len(b) - 1))
        assert b.mean() - a.mean() - scipy.stats.t.ppf(0.975, dof) * se > 0, (small, large)


def _bench_tracking(monkeypatch):
    """``benchmarks/bench_tracking.py``, whose dense scene and Stone Soup GNN the README's figure uses,
    loaded as ``python benchmarks/bench_tracking.py`` runs it: its folder first on ``sys.path``, where
    its ``_args`` is."""
    path = Path(__file__).parents[2] / "benchmarks" / "bench_tracking.py"
    monkeypatch.syspath_prepend(str(path.parent))
    spec = importlib.util.spec_from_file_location("bench_tracking", path)
    module = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(module)
    return module


def test_mcmcda_is_no_worse_than_gnn_in_the_dense_scene(monkeypatch):
    """The dense scene of ``bench_tracking`` (10 crossing targets, 10 false alarms per scan, delays),
    5 paired runs: the 95% interval of MCMCDA's mean GOSPA (p = 1) minus Stone Soup GNN's lies below
    0 (the README's 20 runs: 13.5 against 18.8). Stone Soup gets every report on time, MCMCDA as
    they arrive."""
    bench = _bench_tracking(monkeypatch)
    difference = []
    for seed in range(5):
        truth, batches, p_d, density = bench.scenario("dense", np.random.default_rng([seed, 17]))
        ours = bench.score(truth, bench.run_pegsn("mcmcda", batches, p_d, density, 100.0)[0])["gospa_p1"]
        theirs = bench.score(truth, bench.run_stonesoup("gnn", batches, p_d, density)[0])["gospa_p1"]
        difference.append(ours - theirs)
    low, high = _t_interval(np.array(difference))
    assert high < 0, difference
