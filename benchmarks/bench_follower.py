"""The MPC follower's time per pursuer per control step, with 10, 100 and 500 pursuers in one scene;
prints one JSON object.

Anchors in the same run: the same MPC problem (21) for one pursuer solved by casadi + IPOPT, and ORCA
(pyrvo, the RVO2 library) stepping 100 agents; each is reported only where its package is installed
(the ``bench`` extra). The scene keeps the density constant: pursuers uniform over a square of side
10 sqrt(n) m, velocities uniform in [-1, 1]^2 m/s, each sent to a point 30 m away, so each sees about
12 others within the 20 m sensing radius. Times are medians over repeats, in seconds: ``step_s``
in the control loop (each call solves, applies the first input and advances the scene by one control
step, so the warm start is the previous solution shifted by dt), ``cold_step_s`` from the reference
alone (a fresh follower each call, on the first state).

    .venv/bin/python benchmarks/bench_follower.py
"""

from __future__ import annotations

import json
import platform

import numpy as np
from _args import parser
from bench_time_to_capture import median_time  # the script's folder is on sys.path

from pegsn import config as configuration
from pegsn.following import make_follower
from pegsn.planning import References

CONFIG = configuration.load(overrides=["following.method=mpc", "following.handover_s=0"])


def scene(n: int, rng: np.random.Generator) -> tuple[np.ndarray, References]:
    side = 10.0 * np.sqrt(n)
    state = np.hstack([rng.uniform(0, side, (n, 2)), rng.uniform(-1, 1, (n, 2))])
    heading = rng.uniform(0, 2 * np.pi, n)
    goal = state[:, :2] + 30.0 * np.column_stack([np.cos(heading), np.sin(heading)])
    refs = References(target=np.hstack([goal, np.zeros((n, 2))]), t0=np.zeros(n), track_id=np.arange(n))
    return state, refs


def bench_follower(n: int, rng: np.random.Generator) -> dict:
    state, refs = scene(n, rng)
    follower = make_follower(CONFIG)
    repeats = max(3, 300 // n)
    dt = CONFIG.sim.dt_s
    loop = {"t": 0.0, "state": state.copy()}

    def control_step() -> None:  # the control loop: solve, apply, advance the double integrator by dt
        x = loop["state"]
        u = follower.control(loop["t"], x, refs)
        loop["state"] = np.hstack([x[:, :2] + dt * x[:, 2:] + 0.5 * dt**2 * u, x[:, 2:] + dt * u])
        loop["t"] += dt

    control_step()
    seconds = median_time(control_step, repeats=repeats)
    cold = median_time(lambda: make_follower(CONFIG).control(0.0, state, refs), repeats=repeats)
    return {"pursuers": n, "step_s": seconds, "per_pursuer_s": seconds / n, "cold_step_s": cold}


def bench_ipopt(rng: np.random.Generator) -> dict | None:
    try:
        import casadi as ca
    except ImportError:
        return None
    f = CONFIG.following
    T, h, u_max = f.horizon_steps, f.step_s, CONFIG.pursuers.u_max
    state, refs = scene(10, rng)
    follower = make_follower(CONFIG)
    ref = follower.reference(0.0, state, refs)[0][0, 1:, :2]
    from pegsn.following.mpc import neighbours

    ptr, idx = neighbours(state[:, :2], f.sensing_radius)
    others = state[idx[ptr[0] : ptr[1]]]
    x = ca.SX.sym("u", 2 * T)
    G = ca.DM(follower.weights.influence())
    steps = h * np.arange(1, T + 1)
    px = G @ x[0::2] + (state[0, 0] + steps * state[0, 2])
    py = G @ x[1::2] + (state[0, 1] + steps * state[0, 3])
    cost = 0
    for a in range(T):
        w = f.q_track + (f.p_terminal if a == T - 1 else 0.0)
        cost += 0.5 * w * ((px[a] - ref[a, 0]) ** 2 + (py[a] - ref[a, 1]) ** 2)
        cost += 0.5 * f.r_input * (x[2 * a] ** 2 + x[2 * a + 1] ** 2)
        for o in others:
            cost += f.potential_gain / ((px[a] - o[0] - steps[a] * o[2]) ** 2 + (py[a] - o[1] - steps[a] * o[3]) ** 2)
    solver = ca.nlpsol("mpc", "ipopt", {"x": x, "f": cost}, {"ipopt.print_level": 0, "ipopt.sb": "yes", "print_time": 0})
    seconds = median_time(lambda: solver(x0=np.zeros(2 * T), lbx=-u_max, ubx=u_max), repeats=20)
    return {"pursuers": 1, "per_pursuer_s": seconds, "neighbours": len(others)}


def bench_orca(rng: np.random.Generator, n: int = 100) -> dict | None:
    try:
        import pyrvo
    except ImportError:
        return None
    state, refs = scene(n, rng)
    sim = pyrvo.RVOSimulator(CONFIG.sim.dt_s, CONFIG.following.sensing_radius, 12, 3.0, 3.0,
                             CONFIG.pursuers.safe_distance / 2, 5.0)
    for s in state:
        sim.add_agent((float(s[0]), float(s[1])))
    for i, g in enumerate(refs.target):
        d = g[:2] - state[i, :2]
        sim.set_agent_pref_velocity(i, tuple((d / np.linalg.norm(d)).tolist()))
    seconds = median_time(sim.do_step, repeats=50)
    return {"agents": n, "step_s": seconds, "per_agent_s": seconds / n}


def main(argv: list[str] | None = None) -> None:
    parser(__doc__, __file__).parse_args(argv)
    rng = np.random.default_rng(0)
    rows = [bench_follower(n, rng) for n in (10, 100, 500)]
    ipopt, orca = bench_ipopt(rng), bench_orca(rng)
    hundred = rows[1]["cold_step_s"]
    print(json.dumps({
        "machine": platform.processor() or platform.machine(),
        "follower": rows,
        "ipopt_one_pursuer": ipopt,
        "orca_100": orca,
        "ratio_swarm100_cold_step_over_ipopt_one": hundred / ipopt["per_pursuer_s"] if ipopt else None,
        "ratio_swarm100_cold_step_over_orca100_step": hundred / orca["step_s"] if orca else None,
    }, indent=2))


if __name__ == "__main__":
    main()
