"""Learn a small acceleration policy in pegsn's PettingZoo environment, and set it beside the paper's stack.

The policy flies every pursuer after the base station's nearest track (slot 0 of its observation,
:mod:`pegsn.envs.parallel`), per axis ``u = u_max tanh(a dp + b dv)`` with ``dp`` [m], ``dv`` [m/s]
the track's position and velocity relative to the pursuer; with no track it brakes. The two gains
``(a, b)`` are learned by a cross-entropy search (a Gaussian over (log a, log b), the best fifth
refitted each iteration) on the mean episode return over the training seeds, with the environment's
default reward weights. It is then played on ``--seeds`` evaluation seeds (disjoint from the training
ones) beside ``sim.run`` with greedy and with bottleneck assignment, both with the sequential planner
and the MPC follower below them, all with the same tracker (GNN) and the same seeds, so that the
comparison is paired. Prints one JSON object: per policy the capture-all rate, the median time to
capture all and the mean number captured; and the paired differences of the learned policy's time
against each baseline.

    .venv/bin/python examples/learn_pursuit.py [--seeds 50] [--iterations 6] [--population 10]

An honest result is the point: the learned policy has no assignment, so pursuers may crowd one evader.
"""

from __future__ import annotations

import argparse
import json
import time

import numpy as np

from pegsn import config as configuration
from pegsn.envs import parallel_env
from pegsn.sim import run

GAME = dict(evaders__count=5, pursuers__count=5, sim__duration_s=150.0, tracking__method="gnn",
            planning__method="none", following__method="none")
BASELINE = ["evaders.count=5", "pursuers.count=5", "sim.duration_s=150", "tracking.method=gnn"]


def policy(observations: dict[str, np.ndarray], gains: np.ndarray, width: float, u_max: float) -> dict:
    """Every agent's acceleration from its observation: chase slot 0, brake without a track."""
    a, b = gains
    actions = {}
    for agent, obs in observations.items():
        own, track = obs[:4], obs[5:12]
        if track[6] > 0:
            dp, dv = (track[:2] - own[:2]) * width, track[2:4] - own[2:4]
            actions[agent] = u_max * np.tanh(a * dp + b * dv)
        else:
            actions[agent] = -u_max * np.tanh(own[2:4] / 0.1)
    return actions


def episode(env, gains: np.ndarray, seed: int):
    """(return summed over the agents, the game's result) of one game."""
    observations, _ = env.reset(seed=seed)
    width, u_max = env.config.region.width, env.config.pursuers.u_max
    total = 0.0
    while env.agents:
        observations, rewards, *_ = env.step(policy(observations, gains, width, u_max))
        total += sum(rewards.values())
    return total, env.game.result()


def cross_entropy(env, seeds: list[int], iterations: int, population: int, rng: np.random.Generator):
    mean, std = np.log([0.5, 1.0]), np.array([1.0, 1.0])
    for _ in range(iterations):
        samples = rng.normal(mean, std, (population, 2))
        scores = [np.mean([episode(env, np.exp(s), seed)[0] for seed in seeds]) for s in samples]
        elite = samples[np.argsort(scores)[-max(2, population // 5):]]
        mean, std = elite.mean(axis=0), elite.std(axis=0) + 0.05
    return np.exp(mean)


def paired(a: list, b: list) -> dict:
    both = [(x, y) for x, y in zip(a, b) if x is not None and y is not None]
    d = np.array([x - y for x, y in both])
    return {"pairs": len(both), "median_s": float(np.median(d)) if len(d) else None,
            "mean_s": float(d.mean()) if len(d) else None}


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--seeds", type=int, default=50)
    parser.add_argument("--train-seeds", type=int, default=3)
    parser.add_argument("--iterations", type=int, default=6)
    parser.add_argument("--population", type=int, default=10)
    args = parser.parse_args()
    started = time.perf_counter()
    env = parallel_env(**GAME)
    train = list(range(1000, 1000 + args.train_seeds))
    gains = cross_entropy(env, train, args.iterations, args.population, np.random.default_rng(0))
    learned_s = time.perf_counter() - started
    seeds = list(range(args.seeds))
    results = {"learned": [episode(env, gains, seed)[1] for seed in seeds]}
    for method in ("greedy", "bottleneck"):
        results[method] = [run(configuration.load(overrides=[*BASELINE, f"assignment.method={method}"], seed=seed))
                           for seed in seeds]
    times = {name: [r.time_to_capture_all for r in rs] for name, rs in results.items()}
    table = {name: {"captured_mean": float(np.mean([r.captured for r in results[name]])),
                    "capture_all_rate": float(np.mean([t is not None for t in ts])),
                    "time_to_capture_all_median_s": float(np.median([t for t in ts if t is not None]))
                    if any(t is not None for t in ts) else None} for name, ts in times.items()}
    print(json.dumps({"gains_a_b": gains.tolist(), "training_s": learned_s, "seeds": args.seeds,
                      "policies": table,
                      "learned_minus_greedy": paired(times["learned"], times["greedy"]),
                      "learned_minus_bottleneck": paired(times["learned"], times["bottleneck"]),
                      "wall_time_s": time.perf_counter() - started}, indent=2))


if __name__ == "__main__":
    main()
