"""ORCA's safety in the crossing scenarios (swap, cross3, ring of 20), beside the planner + MPC follower.

On the scenes of :mod:`pegsn.experiments.avoidance` (same seeds, same jittered starts and goals), ORCA
(pyrvo, the RVO2 library) drives the pursuers, with agent radius epsilon / 2 (a collision is then
the same pair closer than epsilon) and, suffixed ``_margin``, (epsilon + planning.margin) / 2 (the
clearance our planner keeps), in two ways:

* ``orca_velocity``: ORCA as published, the agents' velocities set directly (no acceleration bound);
  the preferred velocity points at the goal with speed ``min(v_peak, sqrt(2 U d))`` (the speed from
  which braking at U stops at the goal; ``v_peak = sqrt(U d_0)``, the peak of a rest-to-rest
  bang-bang over the start distance ``d_0``);
* ``orca_double_integrator``: the same ORCA velocities tracked by the pursuers' double integrator
  (7)-(9) with the per-axis bound U, ``u = clip((v_orca - v) / dt, -U, U)``, ORCA re-synchronised to
  the real states every step: how a robotics user would put ORCA on a thrust-bounded vehicle.

Ours is mode ``both`` of the avoidance study (sequential planner + MPC follower). Reported per
scenario and method: games with a collision, collisions (pairs entering epsilon), min separation
(low / median) [m], games where every pursuer reached its goal (capture radius and speed), and the
median time to all. Usage: ``python benchmarks/bench_orca_safety.py [--seeds N] [--scenarios a,b]``.
"""

from __future__ import annotations

import json

import numpy as np
from _args import at_least, names, parser, require  # the script's folder is on sys.path

from pegsn.dynamics.double_integrator import DoubleIntegratorSwarm
from pegsn.experiments.avoidance import SCENARIOS, Scene, play, scenario_config
from pegsn.sim.game import SafetyCounter


def play_orca(scene: Scene, config, bounded: bool, radius: float) -> dict:
    """One scene under ORCA with agents of ``radius`` [m]; ``bounded``: the double integrator tracks
    ORCA's velocities."""
    import pyrvo

    p = config.pursuers
    dt, n = config.sim.dt_s, len(scene.start)
    peak = np.sqrt(p.u_max * np.linalg.norm(scene.goal - scene.start[:, :2], axis=1))
    sim = pyrvo.RVOSimulator(dt, config.following.sensing_radius, n, 3.0, 3.0, radius, float(peak.max()))
    for i, s in enumerate(scene.start):
        sim.add_agent((float(s[0]), float(s[1])))
        sim.set_agent_max_speed(i, float(peak[i]))
    swarm = DoubleIntegratorSwarm(scene.start, u_max=p.u_max, energy_budget=p.energy_budget)
    safety = SafetyCounter(p.safe_distance)
    done_at = np.full(n, np.nan)
    for k in range(int(np.ceil(config.sim.duration_s / dt))):
        state = swarm.state if bounded else np.array(
            [[*sim.get_agent_position(i).to_tuple(), *sim.get_agent_velocity(i).to_tuple()] for i in range(n)])
        away = scene.goal - state[:, :2]
        distance = np.linalg.norm(away, axis=1)
        reached = (distance <= p.capture_radius) & (np.linalg.norm(state[:, 2:], axis=1) <= p.capture_speed)
        done_at[np.isnan(done_at) & reached] = k * dt
        if not np.isnan(done_at).any():
            break
        speed = np.minimum(peak, np.sqrt(2 * p.u_max * distance))
        preferred = np.where(distance[:, None] > 1e-9, away / np.maximum(distance, 1e-9)[:, None], 0.0) * speed[:, None]
        for i in range(n):
            if bounded:
                sim.set_agent_position(i, tuple(state[i, :2].tolist()))
                sim.set_agent_velocity(i, tuple(state[i, 2:].tolist()))
            sim.set_agent_pref_velocity(i, tuple(preferred[i].tolist()))
        sim.do_step()
        if bounded:
            wanted = np.array([sim.get_agent_velocity(i).to_tuple() for i in range(n)])
            swarm.apply(np.clip((wanted - state[:, 2:]) / dt, -p.u_max, p.u_max), dt)
            safety.step(swarm.state)
        else:
            safety.step(np.array([sim.get_agent_position(i).to_tuple() for i in range(n)]))
    return {"collisions": safety.collisions, "min_separation": safety.min_separation,
            "time_to_capture_all": None if np.isnan(done_at).any() else float(np.max(done_at))}


def summary(games: list[dict]) -> dict:
    separation = [g["min_separation"] for g in games]
    times = [g["time_to_capture_all"] for g in games if g["time_to_capture_all"] is not None]
    return {"games": len(games), "games_with_collision": sum(g["collisions"] > 0 for g in games),
            "collisions": sum(g["collisions"] for g in games),
            "min_separation_min": float(np.min(separation)), "min_separation_median": float(np.median(separation)),
            "all_reached": len(times), "time_to_all_median": float(np.median(times)) if times else None}


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--seeds", type=at_least(1), default=20, help="jittered scenes per scenario (default 20)")
    command.add_argument("--scenarios", type=names(["swap", "cross3", "ring"]), default=["swap", "cross3", "ring"],
                         help="comma-separated (default swap,cross3,ring)")
    args = command.parse_args(argv)
    require(command, "pyrvo", "ORCA, the RVO2 library")
    out = {}
    for name in args.scenarios:
        rows: dict[str, list[dict]] = {}
        for seed in range(args.seeds):
            scene = SCENARIOS[name][0](np.random.default_rng(seed))
            config = scenario_config(name, "both", seed)
            for label, margin in (("", 0.0), ("_margin", config.planning.margin)):
                radius = (config.pursuers.safe_distance + margin) / 2
                for model, bounded in (("velocity", False), ("double_integrator", True)):
                    rows.setdefault(f"orca_{model}{label}", []).append(play_orca(scene, config, bounded, radius))
            rows.setdefault("ours_both", []).append(play(name, "both", seed))
        out[name] = {method: summary(games) for method, games in rows.items()}
    print(json.dumps({"seeds": args.seeds, "epsilon": config.pursuers.safe_distance, "scenarios": out}, indent=2))


if __name__ == "__main__":
    main()
