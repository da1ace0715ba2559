"""How much the sequential planner loses against the simultaneous one (section VI), on 2 and 3 pursuers.

On the jittered head-on swap (2 pursuers) and three-way crossing (3) of
:mod:`pegsn.experiments.avoidance`, both planners plan once from rest (the scenario's configuration,
``planning.*`` defaults; the simultaneous search exact, the sequential one inflated by
``planning.weight``). Two times to capture all of a plan: ``rest``, the first sample from which every
planned pursuer rests on its goal (the planners' objective, (14)), and ``capture``, the first sample
at which every one is within the capture radius of its goal and below the capture speed. Reported for
each: the median, mean, smallest and largest relative gap ``T_sequential / T_simultaneous - 1``, and
the same against the unconstrained plans; the plans' smallest separations, and the mean wall time per
plan of each planner (same run, after a warm-up).
Usage: ``python benchmarks/bench_planner_gap.py [--seeds N]``.
"""

from __future__ import annotations

import json
import time

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.experiments.avoidance import SCENARIOS, scenario_config
from pegsn.planning import SequentialPlanner, SimultaneousPlanner
from pegsn.planning.sequential import segment_separation
from pegsn.tracking.base import Track


def plan_times(trajectory: np.ndarray, goal: np.ndarray, h: float, radius: float, speed: float) -> dict[str, float]:
    """The ``rest`` and ``capture`` times [s] (see the module docstring) of a plan (P, K, 4) towards its
    resting goals (P, 2); inf if never."""
    at_goal = np.concatenate([goal, np.zeros_like(goal)], axis=1)[:, None]
    rest = np.all(np.abs(trajectory - at_goal) <= 1e-6, axis=2).all(axis=0)
    rest = rest & np.flip(np.cumprod(np.flip(rest))).astype(bool)  # rests from there to the end
    there = (np.linalg.norm(trajectory[:, :, :2] - goal[:, None], axis=-1) <= radius) & \
            (np.linalg.norm(trajectory[:, :, 2:], axis=-1) <= speed)
    first = {name: np.flatnonzero(hit) for name, hit in (("rest", rest), ("capture", there.all(axis=0)))}
    return {name: float(hit[0] * h) if len(hit) else np.inf for name, hit in first.items()}


def gap_stats(gaps: list[float]) -> dict[str, float]:
    return {"median": float(np.median(gaps)), "mean": float(np.mean(gaps)), "min": float(np.min(gaps)),
            "max": float(np.max(gaps))}


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--seeds", type=at_least(1), default=50, help="jittered scenes per scenario (default 50)")
    args = command.parse_args(argv)
    out = {}
    for name in ("swap", "cross3"):
        gaps = {(versus, metric): [] for versus in ("simultaneous", "unconstrained") for metric in ("rest", "capture")}
        separation, wall = {"sequential": [], "simultaneous": []}, {"sequential": 0.0, "simultaneous": 0.0}
        for seed in range(args.seeds):
            scene = SCENARIOS[name][0](np.random.default_rng(seed))
            config = scenario_config(name, "both", seed)
            tracks = [Track(track_id=j, state=np.r_[g, 0.0, 0.0], covariance=np.eye(4), t=0.0, age=1)
                      for j, g in enumerate(scene.goal)]
            times = {}
            for method, cls in (("sequential", SequentialPlanner), ("simultaneous", SimultaneousPlanner)):
                if seed == 0:  # warm up (the compiled kernels load their cache on the first call)
                    cls.from_config(config).plan(0.0, scene.start, tracks, np.arange(len(tracks)))
                start = time.perf_counter()
                plan = cls.from_config(config).plan(0.0, scene.start, tracks, np.arange(len(tracks)))
                wall[method] += time.perf_counter() - start
                tr = plan.trajectory
                times[method] = plan_times(tr, scene.goal, config.planning.step_s, config.pursuers.capture_radius,
                                           config.pursuers.capture_speed)
                separation[method].append(min(segment_separation(tr[a, :, :2], tr[b, :, :2])
                                              for a in range(len(tr)) for b in range(a + 1, len(tr))))
            search = SequentialPlanner.from_config(config).search
            targets = np.hstack([scene.goal, np.zeros_like(scene.goal)])
            free = search.tail(scene.start, targets, 0)[:, : search.horizon + 1]
            times["unconstrained"] = plan_times(free, scene.goal, config.planning.step_s,
                                                config.pursuers.capture_radius, config.pursuers.capture_speed)
            for versus, metric in gaps:
                gaps[versus, metric].append(times["sequential"][metric] / times[versus][metric] - 1)
        out[name] = {"pursuers": len(scene.start), "seeds": args.seeds,
                     **{f"gap_vs_{versus}": {metric: gap_stats(gaps[versus, metric]) for metric in ("rest", "capture")}
                        for versus in ("simultaneous", "unconstrained")},
                     "min_separation": {m: float(np.min(v)) for m, v in separation.items()},
                     "wall_s_per_plan": {m: v / args.seeds for m, v in wall.items()}}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
