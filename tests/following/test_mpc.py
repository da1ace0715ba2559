"""The MPC follower (21): optimality against scipy (and IPOPT where casadi is installed), no effect of
the potential field where nothing is near, input bounds, the hand-over, neighbours, interpolation."""

import dataclasses
import functools

import numpy as np
import pytest
from scipy.optimize import minimize

from pegsn import config as configuration
from pegsn.control import bang_bang
from pegsn.following import MPCFollower, make_follower
from pegsn.control.discrete import discrete_min_time
from pegsn.following.mpc import MPCWeights, clear_ahead, csr, neighbours, seen, shift_inputs, solve_batch, threats
from pegsn.planning import References
from pegsn.planning.base import sample_trajectory
from pegsn.planning.sequential import discrete_rollout, rollout

W = MPCWeights(h=0.2, horizon=15, q=10.0, r=0.1, p0=10.0, gain=20.0, u_max=0.5, iterations=40)
T = W.horizon


def head_on(offset):
    """Pursuer 0 at +2 m/s along x, a neighbour 6 m ahead at -2 m/s, ``offset`` m aside."""
    p0 = np.array([[0.0, 0.0], [6.0, offset]])
    v0 = np.array([[2.0, 0.0], [-2.0, 0.0]])
    steps = (np.arange(1, T + 1) * W.h)[:, None]
    ref = np.stack([p0[0] + steps * v0[0], p0[1] + steps * v0[1]])
    return p0, v0, ref


def reference_cost(x, p0, v0, ref):
    """Eq. (21) for pursuer 0, written independently of the compiled kernel."""
    u = x.reshape(T, 2)
    steps = (np.arange(1, T + 1) * W.h)[:, None]
    pos = p0[0] + steps * v0[0] + W.influence() @ u
    weight = np.full(T, W.q)
    weight[-1] += W.p0
    d2 = np.sum((pos - (p0[1] + steps * v0[1])) ** 2, axis=1)
    return 0.5 * np.sum(weight[:, None] * (pos - ref[0]) ** 2) + 0.5 * W.r * np.sum(u**2) + np.sum(W.gain / d2)


def solve(p0, v0, ref, gain=W.gain):
    ptr, idx = np.array([0, 1, 2]), np.array([1, 0])
    return solve_batch(p0, v0, ref, np.zeros((1, 2, T, 2)), ptr, idx, W.h, W.q, W.r, W.p0,
                       gain, W.u_max, W.lipschitz(), W.iterations)


@pytest.mark.parametrize("offset", [0.3, 1.0, 2.5])
def test_cost_within_one_percent_of_scipy(offset):
    p0, v0, ref = head_on(offset)
    u, cost = solve(p0, v0, ref)
    assert cost[0] == pytest.approx(reference_cost(u[0].ravel(), p0, v0, ref), rel=1e-9)
    best = minimize(reference_cost, np.zeros(2 * T), args=(p0, v0, ref), method="L-BFGS-B",
                    bounds=[(-W.u_max, W.u_max)] * (2 * T), options={"maxiter": 5000, "ftol": 1e-14})
    assert best.fun <= cost[0] <= 1.01 * best.fun
    assert np.all(np.abs(u) <= W.u_max)


def test_cost_within_a_few_percent_of_ipopt():
    ca = pytest.importorskip("casadi")
    p0, v0, ref = head_on(0.3)
    x = ca.SX.sym("u", 2 * T)
    steps = (np.arange(1, T + 1) * W.h)[:, None]
    G = ca.DM(W.influence())
    ux, uy = x[0::2], x[1::2]
    px, py = G @ ux + (p0[0, 0] + steps[:, 0] * v0[0, 0]), G @ uy + (p0[0, 1] + steps[:, 0] * v0[0, 1])
    ox, oy = p0[1, 0] + steps[:, 0] * v0[1, 0], p0[1, 1] + steps[:, 0] * v0[1, 1]
    weight = np.full(T, W.q)
    weight[-1] += W.p0
    f = 0
    for a in range(T):
        f += 0.5 * weight[a] * ((px[a] - ref[0, a, 0]) ** 2 + (py[a] - ref[0, a, 1]) ** 2)
        f += 0.5 * W.r * (ux[a] ** 2 + uy[a] ** 2) + W.gain / ((px[a] - ox[a]) ** 2 + (py[a] - oy[a]) ** 2)
    ipopt = ca.nlpsol("s", "ipopt", {"x": x, "f": f}, {"ipopt.print_level": 0, "print_time": 0})
    best = float(ipopt(x0=np.zeros(2 * T), lbx=-W.u_max, ubx=W.u_max)["f"])
    cost = solve(p0, v0, ref)[1][0]
    assert cost <= 1.03 * best


def test_nothing_near_no_effect_of_the_potential_and_small_tracking_error():
    """A feasible reference, flown alone: the follower tracks it to millimetres, the same with or
    without the potential term (no neighbour within the sensing radius)."""
    config = configuration.load(overrides=["following.method=mpc", "following.handover_s=0"])
    state0 = np.array([[10.0, 10.0, 0.0, 0.0], [90.0, 90.0, 0.0, 0.0]])  # 113 m apart, radius 20 m
    times = 0.1 * np.arange(301)
    accel = np.where(times[:, None] < 10, [0.4, 0.25], [-0.4, -0.25])
    vel = np.cumsum(np.vstack([[0, 0], accel[:-1] * 0.1]), axis=0)
    pos = state0[0, :2] + np.cumsum(np.vstack([[0, 0], vel[:-1] * 0.1 + 0.5 * accel[:-1] * 0.01]), axis=0)
    traj = np.stack([np.hstack([pos, vel]), np.tile(state0[1], (301, 1))])
    refs = References(target=traj[:, -1].copy(), t0=np.full(2, 30.0), track_id=np.array([0, 1]),
                      trajectory=traj, trajectory_t=times)
    paths = []
    for gain in (0.0, 20.0):
        follower = make_follower(config.model_copy(update={"following": config.following.model_copy(
            update={"potential_gain": gain})}))
        state, path = state0.copy(), []
        for k in range(250):
            u = follower.control(0.1 * k, state, refs)
            assert np.all(np.abs(u) <= config.pursuers.u_max + 1e-12)
            state = state + np.hstack([0.1 * state[:, 2:] + 0.005 * u, 0.1 * u])
            path.append(state[0, :2].copy())
        paths.append(np.array(path))
    np.testing.assert_array_equal(paths[0], paths[1])
    rms = np.sqrt(np.mean(np.sum((paths[0] - pos[1:251]) ** 2, axis=1)))
    assert rms < 0.05


def test_hand_over_to_the_capture_feedback_near_the_evader():
    follower = MPCFollower(W, bang_bang, sensing_radius=20, handover_s=3.0, handover_clearance=3.0, control_dt=0.1)
    state = np.array([[1.0, 0.5, 0.2, 0.0], [40.0, 40.0, 0.0, 0.0]])
    refs = References(target=np.array([[0.0, 0.0, 0.0, 0.0], [0.0, 40.0, 0, 0]]), t0=np.zeros(2),
                      track_id=np.array([3, 4]))
    u = follower.control(0.0, state, refs)
    np.testing.assert_array_equal(u[0], bang_bang(state[0, :2], state[0, 2:], 0.5))
    np.testing.assert_array_equal(u[1], follower.solve(0.0, state, refs)[0][1, 0])  # far from its evader: MPC
    state[1, :2] = [1.5, 1.5]  # now a neighbour is close: no hand-over
    np.testing.assert_array_equal(follower.control(0.0, state, refs)[0], follower.solve(0.0, state, refs)[0][0, 0])


def test_no_hand_over_while_another_pursuer_closes_in_at_speed():
    """Pursuer 0 is near its evader; pursuer 1 is 10 m away (beyond the 3 m hand-over clearance). Flying
    head-on at it at 5 m/s (within 3 m inside the 3 s hand-over) it rules the hand-over out, flying
    away it does not. Fails against the test of the distance now only (100 v 100 seed 1: a pursuer
    handed over while another's plan passed, ``benchmarks/replay_close_pair.py``)."""
    def marked(e, v, u_max):  # a capture feedback whose inputs are recognisable
        return np.full((len(e), 2), 0.123)

    follower = MPCFollower(W, marked, sensing_radius=20, handover_s=3.0, handover_clearance=3.0, control_dt=0.1)
    refs = References(target=np.array([[0.0, 0.0, 0.0, 0.0], [60.0, 0.0, 0.0, 0.0]]), t0=np.zeros(2),
                      track_id=np.array([3, 4]))
    for vx, hands_over in ((-5.0, False), (5.0, True)):
        state = np.array([[0.5, 0.2, -0.3, 0.0], [11.0, 0.5, vx, 0.0]])
        assert follower.near_capture(0.0, state, refs).tolist() == [True, False]
        assert (follower.control(0.0, state, refs)[0] == 0.123).all() == hands_over


def test_clear_ahead_matches_the_closest_approach_pair_by_pair():
    """Against the closest approach of every pair over [0, horizon] at constant velocity, in plain Python
    (the closed form ``t* = -d.w / |w|^2`` clipped to the horizon), on a random crowd."""
    rng = np.random.default_rng(12)
    state = np.hstack([rng.uniform(0, 60, (40, 2)), rng.uniform(-3, 3, (40, 2))])
    got = clear_ahead(state, 3.0, 2.0)
    for i in range(40):
        nearest = np.inf
        for j in range(40):
            if j != i:
                d, w = state[i, :2] - state[j, :2], state[i, 2:] - state[j, 2:]
                t = min(max(-(d @ w) / (w @ w), 0.0), 2.0) if w @ w > 0 else 0.0
                nearest = min(nearest, float(np.linalg.norm(d + t * w)))
        assert got[i] == (nearest > 3.0)
    assert 0 < got.sum() < 40


def test_an_unassigned_pursuer_flies_its_plan_and_a_held_one_its_own_reference():
    """The planner plans unassigned pursuers too, and the others around those plans: the follower's
    reference for one is its planned trajectory. A row of NaN (held after a capture) gets the
    minimum-time reference to its target. Fails against the rule that flew plans only for assigned
    pursuers (an unassigned one flew its minimum-time rollout, off the plan the others avoided)."""
    times = 0.1 * np.arange(200)
    state = np.array([[0.0, 0.0, 2.0, 0.0], [20.0, 0.0, 0.0, 0.0]])
    swerve = np.column_stack([2.0 * times, 0.5 * times**2 / 20, np.full(200, 2.0), times / 20])
    traj = np.stack([swerve, np.tile(state[1], (200, 1))])
    refs = References(target=np.array([[0.0, 0.0, 0.0, 0.0], state[1]]), t0=np.zeros(2), track_id=np.array([-1, 5]),
                      trajectory=traj, trajectory_t=times)
    follower = MPCFollower(W, bang_bang, sensing_radius=20, handover_s=0.0, handover_clearance=3.0, control_dt=0.1)
    got = follower.reference(0.0, state, refs)[0]
    np.testing.assert_allclose(got[0], sample_trajectory(traj[:1], times, 0.2 * np.arange(16))[0])
    traj[0] = np.nan
    own = follower.reference(0.0, state, refs)[0][0]
    np.testing.assert_allclose(own[:, 2:], rollout(state[:1], refs.target[:1], bang_bang, 0.5, 0.2, 15)[0][0, :, 2:])


def test_neighbours_match_a_brute_force():
    """Each row is every other pursuer within the radius, inclusive, in ascending order: on a random crowd
    and on a 2 m lattice (many pairs exactly at the radius, 8 m). Fails against ``<`` for ``<=``."""
    rng = np.random.default_rng(7)
    lattice = 2.0 * rng.integers(0, 12, (60, 2)).astype(float)
    for position in (rng.uniform(0, 50, (60, 2)), np.unique(lattice, axis=0)):
        n = len(position)
        ptr, idx = neighbours(position, 8.0)
        distance = np.linalg.norm(position[:, None] - position[None], axis=-1)
        for i in range(n):
            expected = np.flatnonzero((distance[i] <= 8.0) & (np.arange(n) != i))
            assert idx[ptr[i] : ptr[i + 1]].tolist() == expected.tolist()
    assert np.count_nonzero(distance == 8.0) > 40


def test_threats_match_a_brute_force():
    """A pair that both fly plans is kept exactly when closer than the clearance; every other pair seen
    is kept, in the row's order (checked pair by pair, in plain Python)."""
    rng = np.random.default_rng(11)
    position, planned = rng.uniform(0, 30, (25, 2)), rng.random(25) < 0.6
    ptr, idx = neighbours(position, 12.0)
    kept_ptr, kept_idx = threats(position, planned, ptr, idx, 4.0)
    for i in range(25):
        seen_by_i = idx[ptr[i] : ptr[i + 1]]
        expected = [j for j in seen_by_i
                    if not (planned[i] and planned[j]) or np.hypot(*(position[i] - position[j])) < 4.0]
        assert kept_idx[kept_ptr[i] : kept_ptr[i + 1]].tolist() == expected
    assert 0 < len(kept_idx) < len(idx)


def test_csr_groups_the_pairs_by_row_in_their_given_order():
    """The compiled counting sort against numpy's stable argsort (the form it replaced), on random pairs
    with an empty last row and repeated columns."""
    rng = np.random.default_rng(3)
    rows, cols = rng.integers(0, 9, 200), rng.integers(0, 50, 200)
    ptr, idx = csr(rows, cols, 10)
    np.testing.assert_array_equal(ptr, np.r_[0, np.cumsum(np.bincount(rows, minlength=10))])
    np.testing.assert_array_equal(idx, cols[np.argsort(rows, kind="stable")])
    assert ptr.dtype == idx.dtype == np.int64 and ptr[-2] == ptr[-1] == 200


def test_a_plan_that_keeps_the_clearance_is_not_pushed_off_and_one_that_breaks_it_is():
    """Two planned pursuers, parallel at 2 m/s, their evaders 39.8 m ahead (18 s to capture): 2 m apart (more than the 1.5 m clearance) the follower's
    inputs are those of gain 0, where the plain field (infinite clearance) pushes them apart; 1.2 m apart
    (the clearance broken) the field acts. Without plans, or when one of them hands over to the capture
    feedback (it leaves its plan), the field acts at 2 m too."""
    times = 0.1 * np.arange(200)

    def inputs(weights, clearance, gap, plan=True, handover_s=0.0):
        state = np.array([[0.0, 0.0, 2.0, 0.0], [0.0, gap, 2.0, 0.0]])
        traj = np.stack([np.column_stack([s[0] + s[2] * times, np.full(200, s[1]), np.full(200, 2.0),
                                          np.zeros(200)]) for s in state])
        refs = References(target=traj[:, -1].copy(), t0=np.zeros(2), track_id=np.array([0, 1]),
                          trajectory=traj if plan else None, trajectory_t=times if plan else None)
        follower = MPCFollower(weights, bang_bang, sensing_radius=20, handover_s=handover_s, handover_clearance=3.0,
                               control_dt=0.1, threat_clearance=clearance)
        return follower.solve(0.0, state, refs)[0]

    blind = dataclasses.replace(W, gain=0.0)
    np.testing.assert_array_equal(inputs(W, 1.5, 2.0), inputs(blind, 1.5, 2.0))
    assert np.max(np.abs(inputs(W, np.inf, 2.0) - inputs(blind, np.inf, 2.0))) > 0.05
    assert np.max(np.abs(inputs(W, 1.5, 1.2) - inputs(blind, 1.5, 1.2))) > 0.05
    assert np.max(np.abs(inputs(W, 1.5, 2.0, plan=False) - inputs(blind, 1.5, 2.0, plan=False))) > 0.05
    assert np.max(np.abs(inputs(W, 1.5, 2.0, handover_s=30) - inputs(blind, 1.5, 2.0, handover_s=30))) > 0.05


def test_an_idle_pursuer_the_planner_planned_is_kept_out_of_the_field_like_a_planned_one():
    """The sequential planner plans unassigned pursuers too (to rest where they can stop) and the others
    around them, so a pursuer passing an idle one 2 m aside keeps its plan (the inputs of gain 0), where
    the plain field (infinite clearance) pushes it off."""
    times = 0.1 * np.arange(200)
    state = np.array([[0.0, 0.0, 2.0, 0.0], [4.0, 2.0, 0.0, 0.0]])
    traj = np.stack([np.column_stack([2.0 * times, np.zeros(200), np.full(200, 2.0), np.zeros(200)]),
                     np.tile(state[1], (200, 1))])
    refs = References(target=np.array([traj[0, -1], state[1]]), t0=np.zeros(2), track_id=np.array([0, -1]),
                      trajectory=traj, trajectory_t=times)

    def inputs(weights, clearance):
        follower = MPCFollower(weights, bang_bang, sensing_radius=20, handover_s=0.0, handover_clearance=3.0,
                               control_dt=0.1, threat_clearance=clearance)
        return follower.solve(0.0, state, refs)[0]

    blind = dataclasses.replace(W, gain=0.0)
    np.testing.assert_array_equal(inputs(W, 1.5)[0], inputs(blind, 1.5)[0])
    assert np.max(np.abs(inputs(W, np.inf)[0] - inputs(blind, np.inf)[0])) > 0.05


def test_sample_trajectory_is_exact_on_uniform_motion_and_extrapolates():
    times = np.array([2.0, 2.5, 3.0])
    traj = np.array([[[0.0, 0, 1, 2], [0.5, 1, 1, 2], [1.0, 2, 1, 2]]])
    at = np.array([2.0, 2.2, 2.9, 4.0])
    expected = np.column_stack([at - 2, 2 * (at - 2), np.ones(4), 2 * np.ones(4)])
    np.testing.assert_allclose(sample_trajectory(traj, times, at)[0], expected)


def test_compiled_reference_rollout_equals_the_numpy_rollout():
    rng = np.random.default_rng(3)
    state = np.hstack([rng.uniform(0, 50, (40, 2)), rng.uniform(-3, 3, (40, 2))])
    target = np.hstack([rng.uniform(0, 50, (40, 2)), rng.uniform(-1, 1, (40, 2))])
    compiled = discrete_rollout(state, target, 0.5, 0.2, 25)
    plain = rollout(state, target, functools.partial(discrete_min_time, dt=0.2), 0.5, 0.2, 25)
    for a, b in zip(compiled, plain):
        np.testing.assert_allclose(a, b, rtol=0, atol=1e-12)


def test_warm_started_from_a_solution_the_cost_does_not_rise():
    p0, v0, ref = head_on(1.0)
    u, cost = solve(p0, v0, ref)
    ptr, idx = np.array([0, 1, 2]), np.array([1, 0])
    again, cost_again = solve_batch(p0, v0, ref, u[None], ptr, idx, W.h, W.q, W.r, W.p0, W.gain, W.u_max,
                                    W.lipschitz(), W.iterations)
    assert np.all(cost_again <= cost)
    assert np.all(np.abs(again) <= W.u_max)


def test_warm_start_shifted_by_the_elapsed_time_starts_and_stays_closer_to_the_optimum():
    """Half a step after a solve on a curved reference (no neighbour: a convex problem), the previous
    solution interpolated to the new step grid costs less above the new optimum than the same solution
    shifted by floor(dt / h) = 0 steps, both as a start and after a few iterations."""
    ptr, idx = np.array([0, 0]), np.array([], dtype=np.int64)
    ahead = lambda t0: t0 + np.arange(1, T + 1) * W.h  # noqa: E731
    curve = lambda t: np.column_stack([3 * np.sin(0.8 * t), 2 * np.cos(0.5 * t)])  # noqa: E731

    def solve_from(p, v, t0, start, iterations):
        return solve_batch(p, v, curve(ahead(t0))[None], start[None], ptr, idx, W.h, W.q, W.r, W.p0, 0.0,
                           W.u_max, W.lipschitz(), iterations, 0.0)[1][0]

    p0, v0, dt = np.array([[0.5, 2.0]]), np.array([[2.0, 0.0]]), 0.1
    u = solve_batch(p0, v0, curve(ahead(0.0))[None], np.zeros((1, 1, T, 2)), ptr, idx, W.h, W.q, W.r, W.p0, 0.0,
                    W.u_max, W.lipschitz(), 3000, 0.0)[0]
    p1, v1 = p0 + dt * v0 + 0.5 * dt**2 * u[:, 0], v0 + dt * u[:, 0]
    best = solve_from(p1, v1, dt, u, 3000)
    for iterations in (0, 2, 10):
        floor = solve_from(p1, v1, dt, u, iterations) - best
        shifted = solve_from(p1, v1, dt, shift_inputs(u, dt, W.h), iterations) - best
        assert 0 <= shifted < 0.2 * floor


def test_shift_inputs_is_the_step_average_of_the_held_input():
    u = np.arange(8.0).reshape(1, 4, 2)
    shifted = shift_inputs(u, 0.25, 1.0)
    np.testing.assert_allclose(shifted[0, :3], 0.75 * u[0, :3] + 0.25 * u[0, 1:])
    np.testing.assert_allclose(shifted[0, 3], u[0, 3])
    np.testing.assert_allclose(shift_inputs(u, 2.0, 1.0)[0], u[0, [2, 3, 3, 3]])


def test_obstacle_term_is_the_rim_potential_and_the_solution_near_scipy():
    """One pursuer at 2 m/s past a static circle (radius 1 m) 4 m ahead whose rim is 0.5 m from its
    straight reference: the kernel's cost is K / s^2 summed with (21) (s the distance to the rim, written here
    independently), and its optimum is within 1% of L-BFGS-B's."""
    p0, v0 = np.array([[0.0, 0.0]]), np.array([[2.0, 0.0]])
    steps = (np.arange(1, T + 1) * W.h)[:, None]
    ref = (p0[0] + steps * v0[0])[None]
    obstacle = np.array([[4.0, 1.5, 1.0]])
    ptr, idx = np.array([0, 0]), np.array([], dtype=np.int64)
    obs_ptr, obs_idx = seen(p0, obstacle, 20.0)

    def cost(x):
        u = x.reshape(T, 2)
        pos = p0[0] + steps * v0[0] + W.influence() @ u
        weight = np.full(T, W.q)
        weight[-1] += W.p0
        rim = np.linalg.norm(pos - obstacle[0, :2], axis=1) - obstacle[0, 2]
        return 0.5 * np.sum(weight[:, None] * (pos - ref[0]) ** 2) + 0.5 * W.r * np.sum(u**2) + np.sum(W.gain / rim**2)

    u, got = solve_batch(p0, v0, ref, np.zeros((1, 1, T, 2)), ptr, idx, W.h, W.q, W.r, W.p0, W.gain, W.u_max,
                         W.lipschitz(), 500, 0.0, obstacles=obstacle, obstacle_ptr=obs_ptr, obstacle_idx=obs_idx)
    assert got[0] == pytest.approx(cost(u[0].ravel()), rel=1e-9)
    best = minimize(cost, np.zeros(2 * T), method="L-BFGS-B", bounds=[(-W.u_max, W.u_max)] * (2 * T),
                    options={"maxiter": 5000, "ftol": 1e-14})
    assert best.fun <= got[0] * (1 + 1e-9) and got[0] <= 1.01 * best.fun
    assert list(seen(np.array([[0.0, 0.0], [30.0, 0.0]]), obstacle, 3.5)[0]) == [0, 1, 1]  # rim 3.27 m / 25.0 m


def test_configured_obstacle_is_flown_around_and_not_through():
    """A straight reference through a circle of radius 2 m: the follower that sees it keeps out of it."""
    base = ["following.method=mpc", "following.handover_s=0"]
    times = 0.5 * np.arange(61)
    traj = np.zeros((1, 61, 4))
    traj[0, :, 0], traj[0, :, 2] = 10.0 + 1.5 * times, 1.5
    refs = References(target=traj[:, -1].copy(), t0=np.full(1, 30.0), track_id=np.array([0]),
                      trajectory=traj, trajectory_t=times)
    closest = {}
    for name, extra in (("blind", []), ("seeing", ["following.obstacles=[[25.0, 0.2, 2.0]]"])):
        follower = make_follower(configuration.load(overrides=base + extra))
        state, distance = np.array([[10.0, 0.0, 1.5, 0.0]]), []
        for k in range(200):
            u = follower.control(0.1 * k, state, refs)
            state = state + np.hstack([0.1 * state[:, 2:] + 0.005 * u, 0.1 * u])
            distance.append(np.linalg.norm(state[0, :2] - [25.0, 0.2]))
        closest[name] = min(distance)
    assert closest["blind"] < 0.5 and closest["seeing"] > 2.0
