r"""The decentralized MPC path follower of section VII, eq. (21), solved for the whole swarm at once.

Each pursuer ``i`` solves, on board, over a horizon of ``T = following.horizon_steps`` steps of
``h = following.step_s`` (inputs held over a step, the exact sampled double integrator (7)):

.. math::

    \min_{u_0..u_{T-1},\ |u|_\infty \le U} \sum_{t=1}^{T} \Big[ \tfrac12 (y_t - C x_t)^T Q (y_t - C x_t)
        + \tfrac12 u_{t-1}^T R u_{t-1} + \sum_{j \in N_i} \frac{K}{(p_t - p_{j,t})^T Q_c (p_t - p_{j,t})} \Big]
        + \tfrac12 (y_T - C x_T)^T P_0 (y_T - C x_T)

with ``C`` the position output of section VIII, ``Q = q I``, ``R = r I``, ``P_0 = p_0 I``,
``Q_c = I`` on positions [m^-2], ``K = following.potential_gain``, and ``N_i`` the other pursuers
within ``following.sensing_radius`` of ``i`` (what its own sensors see: their positions and
velocities, predicted at constant velocity over the horizon). A pursuer that flies the planner's
trajectory keeps in ``N_i`` only the neighbours closer than the planner's clearance epsilon +
``planning.margin`` (:func:`threats`): the plans already keep it, so the field acts only where
tracking has broken it, not on plans that are safe. Static circular obstacles
(``following.obstacles``) whose rim is within the sensing radius add ``K / s^2``, ``s`` the distance
from ``p_t`` to the rim. The paper's ``T`` is this horizon
(errata 5), and its terminal cost on ``x(T + 1)`` is taken on the last predicted state.

The reference ``y`` is the planner's trajectory where one was sent (``References.trajectory``),
else the minimum-time trajectory from the pursuer's own state (the discrete-time minimum-time law
at the MPC's step, errata 6), rolled out over the horizon. Positions are affine in the inputs, ``p = p_free + G u`` with
``G[a, s] = h^2 (a - s + 1/2)`` for ``s <= a``; the problem is solved by accelerated projected
gradient descent (FISTA with backtracking and a monotone restart, projection = the box bounds
(8)), warm-started from the better of the reference's own inputs and the previous solution
shifted by the control step (:func:`shift_inputs`). All pursuers are solved in one compiled (numba) pass. The first
input is applied, and the problem is solved again at the next control step.

Near its evader (expected time to capture (14) below ``following.handover_s``) and with no other
pursuer within ``following.handover_clearance``, now or over the next ``handover_s`` at constant
velocity (:func:`clear_ahead`), the pursuer hands over to the capture feedback
``make_controller(control)``, so that the capture itself is not slowed.
"""

from __future__ import annotations

import functools
from collections.abc import Callable
from dataclasses import dataclass

import numba
import numpy as np

from pegsn.control import capture_error, make_controller, time_to_capture
from pegsn.control.discrete import discrete_min_time
from pegsn.geometry import SLACK, pairs_within
from pegsn.planning import base as planning_base
from pegsn.planning import lattice
from pegsn.planning.base import References, sample_trajectory
from pegsn.planning.lattice import closest, discrete_rollout
from pegsn.planning.sequential import rollout

Controller = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


@dataclass(frozen=True, kw_only=True)
class MPCWeights:
    """Eq. (21)'s parameters: step ``h`` [s], ``horizon`` T [steps], weights q, r, p0, gain K, bound U."""

    h: float
    horizon: int
    q: float
    r: float
    p0: float
    gain: float
    u_max: float
    iterations: int

    def influence(self) -> np.ndarray:
        """G (T, T): position at step a + 1 per unit input held over step s [s^2]."""
        a, s = np.meshgrid(np.arange(self.horizon), np.arange(self.horizon), indexing="ij")
        return np.where(s <= a, self.h**2 * (a - s + 0.5), 0.0)

    def lipschitz(self) -> float:
        """Largest eigenvalue of the quadratic part's Hessian per axis, q G^T G + p0 g g^T + r I."""
        g = self.influence()
        hessian = self.q * g.T @ g + self.p0 * np.outer(g[-1], g[-1]) + self.r * np.eye(self.horizon)
        return float(np.linalg.eigvalsh(hessian)[-1])


@numba.njit(cache=True)
def _cost(i, u, p0, v0, ref, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt, gain, pos, gp, grad,
          want_grad):
    """Cost (21) of pursuer ``i`` for inputs ``u`` (T, 2); with ``want_grad`` its gradient into ``grad``.
    A static obstacle (x, y, radius) adds ``K / s^2``, ``s`` the distance to its rim.

    Positions are rolled forward step by step (exact ZOH, ``O(T)``), and the gradient ``r u + G^T gp``
    is accumulated backwards: with ``S1(s) = sum_{a >= s} gp_a`` and ``S2(s) = sum_{a >= s} (a - s) gp_a``,
    ``(G^T gp)_s = h^2 (S2(s) + S1(s) / 2)`` and ``S2(s) = S2(s + 1) + S1(s + 1)``."""
    T = u.shape[0]
    half = 0.5 * h * h
    cost = 0.0
    for d in range(2):
        p, v = p0[i, d], v0[i, d]
        for a in range(T):
            p += h * v + half * u[a, d]
            v += h * u[a, d]
            pos[a, d] = p
    for a in range(T):
        w = q + (pt if a == T - 1 else 0.0)
        for d in range(2):
            err = pos[a, d] - ref[i, a, d]
            cost += 0.5 * w * err * err + 0.5 * r * u[a, d] * u[a, d]
            gp[a, d] = w * err
        ahead = (a + 1) * h
        for kk in range(nbr_ptr[i], nbr_ptr[i + 1]):
            j = nbr_idx[kk]
            dx = pos[a, 0] - (p0[j, 0] + ahead * v0[j, 0])
            dy = pos[a, 1] - (p0[j, 1] + ahead * v0[j, 1])
            d2 = max(dx * dx + dy * dy, 1e-9)
            inv = gain / d2
            cost += inv
            if want_grad:
                inv *= 2.0 / d2
                gp[a, 0] -= inv * dx
                gp[a, 1] -= inv * dy
        for kk in range(obs_ptr[i], obs_ptr[i + 1]):
            m = obs_idx[kk]
            dx = pos[a, 0] - obstacles[m, 0]
            dy = pos[a, 1] - obstacles[m, 1]
            dist = max(np.sqrt(dx * dx + dy * dy), 1e-9)
            rim = max(dist - obstacles[m, 2], 1e-4)
            cost += gain / (rim * rim)
            if want_grad:
                inv = 2.0 * gain / (rim * rim * rim * dist)
                gp[a, 0] -= inv * dx
                gp[a, 1] -= inv * dy
    if want_grad:
        for d in range(2):
            s1 = 0.0
            s2 = 0.0
            for s in range(T - 1, -1, -1):
                s2 += s1
                s1 += gp[s, d]
                grad[s, d] = r * u[s, d] + h * h * (s2 + 0.5 * s1)
    return cost


@numba.njit(cache=True)
def _solve_one(i, p0, v0, ref, starts, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt, gain, u_max,
               lipschitz, iterations, tolerance, x):
    """FISTA for pursuer ``i`` from the cheapest of ``starts[:, i]``; the solution into ``x`` (T, 2), its cost returned."""
    T = x.shape[0]
    pos = np.empty((T, 2))
    gp = np.empty((T, 2))
    grad = np.empty((T, 2))
    best = np.inf
    for c in range(starts.shape[0]):
        cand = np.minimum(np.maximum(starts[c, i], -u_max), u_max)
        f = _cost(i, cand, p0, v0, ref, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt, gain, pos, gp,
                      grad, False)
        if f < best:
            best = f
            x[:] = cand
    fx = best
    y = x.copy()
    xn = np.empty((T, 2))
    tk = 1.0
    L = lipschitz
    restarted = True  # y == x
    for _ in range(iterations):
        fy = _cost(i, y, p0, v0, ref, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt, gain, pos, gp,
                      grad, True)
        while True:
            model = fy
            for a in range(T):
                for d in range(2):
                    xn[a, d] = min(max(y[a, d] - grad[a, d] / L, -u_max), u_max)
                    diff = xn[a, d] - y[a, d]
                    model += grad[a, d] * diff + 0.5 * L * diff * diff
            fn = _cost(i, xn, p0, v0, ref, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt, gain, pos, gp,
                      grad, False)
            if fn <= model or L > 1e12:
                break
            L *= 2.0
        if fn > fx:  # no progress from the momentum point: restart from x; none from x itself: done
            if restarted:
                break
            tk = 1.0
            y[:] = x
            restarted = True
            continue
        restarted = False
        tn = 0.5 * (1.0 + np.sqrt(1.0 + 4.0 * tk * tk))
        momentum = (tk - 1.0) / tn
        moved = 0.0
        for a in range(T):
            for d in range(2):
                step = xn[a, d] - x[a, d]
                moved = max(moved, abs(step))
                y[a, d] = xn[a, d] + momentum * step
                x[a, d] = xn[a, d]
        decrease = fx - fn
        fx = fn
        tk = tn
        if moved <= tolerance * u_max or decrease <= tolerance * fx:
            break
    return fx


@numba.njit(cache=True)
def _solve_batch(p0, v0, ref, starts, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt, gain, u_max,
                 lipschitz, iterations, tolerance):
    P, T = ref.shape[0], ref.shape[1]
    out = np.empty((P, T, 2))
    costs = np.empty(P)
    for i in range(P):
        costs[i] = _solve_one(i, p0, v0, ref, starts, nbr_ptr, nbr_idx, obstacles, obs_ptr, obs_idx, h, q, r, pt,
                              gain, u_max, lipschitz, iterations, tolerance, out[i])
    return out, costs


def solve_batch(p0, v0, ref, starts, nbr_ptr, nbr_idx, h, q, r, pt, gain, u_max, lipschitz, iterations,
                tolerance=1e-5, obstacles=None, obstacle_ptr=None, obstacle_idx=None):
    """Solve (21) for every pursuer: FISTA with backtracking, monotone restart, box projection (compiled).

    p0, v0 : (P, 2) positions [m] and velocities [m/s];  ref : (P, T, 2) reference positions;
    starts : (S, P, T, 2) candidate warm starts (the cheapest is used);  nbr_ptr (P + 1,), nbr_idx:
    the neighbours of each pursuer (CSR);  obstacles : optional (M, 3) static circles (x, y, radius)
    [m] with the ones each pursuer sees in ``obstacle_ptr``, ``obstacle_idx`` (CSR, :func:`seen`);
    at most ``iterations`` steps, stopping early once a step moves no input by more than
    ``tolerance u_max`` or lowers the cost by less than ``tolerance`` of it.
    Returns inputs (P, T, 2) and costs (P,).
    """
    if obstacles is None:
        obstacles, obstacle_ptr, obstacle_idx = np.zeros((0, 3)), np.zeros(len(p0) + 1, dtype=np.int64), \
            np.zeros(0, dtype=np.int64)
    return _solve_batch(p0, v0, ref, starts, nbr_ptr, nbr_idx, np.asarray(obstacles, dtype=float), obstacle_ptr,
                        obstacle_idx, h, q, r, pt, gain, u_max, lipschitz, iterations, tolerance)


def csr(rows: np.ndarray, cols: np.ndarray, n: int) -> tuple[np.ndarray, np.ndarray]:
    """The pairs ``(rows[k], cols[k])`` as CSR over ``n`` rows: ptr (n + 1,) and the cols grouped by
    row, in their given order within a row (the form the compiled solver reads)."""
    return _csr(np.asarray(rows, dtype=np.int64), np.asarray(cols, dtype=np.int64), int(n), False)


@numba.njit(cache=True)
def _csr(rows, cols, n, both):
    """:func:`csr` compiled, a counting sort (stable): the one CSR builder from pairs, of the obstacle
    lists (:func:`seen`) and of the neighbour sweep (:func:`_within`, whose pairs are its lists and go
    into both rows: ``both``, each ``(rows[k], cols[k])`` followed by ``(cols[k], rows[k])``)."""
    ptr = np.zeros(n + 1, dtype=np.int64)
    for k in range(len(rows)):
        ptr[rows[k] + 1] += 1
        if both:
            ptr[cols[k] + 1] += 1
    for i in range(n):
        ptr[i + 1] += ptr[i]
    idx = np.empty(ptr[n], dtype=np.int64)
    fill = ptr[:n].copy()
    for k in range(len(rows)):
        idx[fill[rows[k]]] = cols[k]
        fill[rows[k]] += 1
        if both:
            idx[fill[cols[k]]] = rows[k]
            fill[cols[k]] += 1
    return ptr, idx


def neighbours(position: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """Each pursuer's others within ``radius`` [m] of ``position`` (P, 2) (inclusive, the distance
    ``sqrt(dx^2 + dy^2)`` exactly as :func:`pegsn.geometry.distance`), as CSR (ptr (P + 1,), idx), each
    row in ascending order, so that the potential's sum over them is the same however they are found.
    A compiled sweep along x: O(P log P) for the swarm's spread."""
    return _within(np.ascontiguousarray(position, dtype=float), float(radius), float(radius) * (1.0 + SLACK))


@numba.njit(cache=True)
def _within(position, radius, reach):
    """:func:`neighbours`: points sorted by x; each is paired with the later ones up to ``reach`` (``radius``
    widened, so that no pair the exact distance admits is lost to rounding) further along x; each pair
    found goes into both of its rows (:func:`_csr`), and each row is sorted."""
    n = len(position)
    order = np.argsort(position[:, 0])
    first, second = [], []
    for a in range(n):
        i = order[a]
        for b in range(a + 1, n):
            j = order[b]
            if position[j, 0] - position[i, 0] > reach:
                break
            dx, dy = position[i, 0] - position[j, 0], position[i, 1] - position[j, 1]
            if np.sqrt(dx * dx + dy * dy) <= radius:
                first.append(i)
                second.append(j)
    ptr, idx = _csr(first, second, n, True)
    for i in range(n):
        idx[ptr[i]:ptr[i + 1]].sort()
    return ptr, idx


def threats(position: np.ndarray, planned: np.ndarray, ptr: np.ndarray, idx: np.ndarray,
            clearance: float) -> tuple[np.ndarray, np.ndarray]:
    """The neighbours (CSR ``ptr``, ``idx``) kept in each pursuer's potential field. Between two pursuers
    that the planner planned (``planned`` (P,) bool: with plans, every pursuer not handing over to the
    capture feedback, idle ones included, as the planner plans them too), only a pair closer than
    ``clearance`` [m] (the planner's epsilon + margin) at ``position`` (P, 2): their plans already keep
    that clearance from each other (section VI), so the potential of (21) acts only where tracking has
    broken it, instead of pushing a pursuer off a safe plan. Every other pair seen stays.
    Returns the kept CSR (ptr (P + 1,), idx), each row in its given order."""
    return _threats(np.ascontiguousarray(position, dtype=float), np.asarray(planned, dtype=np.bool_),
                    np.asarray(ptr, dtype=np.int64), np.asarray(idx, dtype=np.int64), float(clearance) ** 2)


@numba.njit(cache=True)
def _threats(position, planned, ptr, idx, clearance2):
    """:func:`threats`: a subset of a CSR kept in one pass, which builds nothing from pairs (through
    :func:`_csr` it measured 1.3-2.4x the time, at 5 to 500 pursuers: ``bench_neighbours.py``)."""
    n = len(ptr) - 1
    kept_ptr = np.zeros(n + 1, dtype=np.int64)
    kept = np.empty(len(idx), dtype=np.int64)
    m = 0
    for i in range(n):
        for k in range(ptr[i], ptr[i + 1]):
            j = idx[k]
            dx, dy = position[i, 0] - position[j, 0], position[i, 1] - position[j, 1]
            if not (planned[i] and planned[j]) or dx * dx + dy * dy < clearance2:
                kept[m] = j
                m += 1
        kept_ptr[i + 1] = m
    return kept_ptr, kept[:m].copy()


def seen(position: np.ndarray, obstacles: np.ndarray, radius: float) -> tuple[np.ndarray, np.ndarray]:
    """The obstacles (M, 3) whose rim is within ``radius`` [m] of each of ``position`` (P, 2), as CSR."""
    if len(obstacles) == 0:
        return np.zeros(len(position) + 1, dtype=np.int64), np.zeros(0, dtype=np.int64)
    rim = np.linalg.norm(position[:, None, :] - obstacles[None, :, :2], axis=-1) - obstacles[None, :, 2]
    return csr(*np.nonzero(rim <= radius), len(position))


def clear_ahead(state: np.ndarray, clearance: float, horizon: float) -> np.ndarray:
    """(P,) bool: the pursuers ``state`` (P, 4) that no other comes within ``clearance`` [m] of, now or
    over the next ``horizon`` [s], both moving on at constant velocity (the closest approach of their
    linear relative motion). The hand-over's test: the capture feedback ignores the others for up to
    ``handover_s``, so a pursuer closing in at speed must rule it out before it is near, not once it is
    (tested on the pairs within ``clearance + horizon`` times twice the fastest speed: O(P log P))."""
    speed = float(np.linalg.norm(state[:, 2:], axis=1).max(initial=0.0))
    i, j = pairs_within(state[:, :2], clearance + 2 * speed * horizon)
    d, e = state[i, :2] - state[j, :2], (state[i, 2:] - state[j, 2:]) * horizon
    blocked = np.zeros(len(state), dtype=bool)
    blocked[i[closest(d[:, 0], d[:, 1], e[:, 0], e[:, 1]) <= clearance]] = True
    return ~blocked


def has_plan(references: References) -> np.ndarray:
    """(P,) bool: the pursuers with a planned trajectory (a finite row of ``references.trajectory``;
    a pursuer held after a capture has none until the next plan reaches it)."""
    if references.trajectory is None:
        return np.zeros(len(references.track_id), dtype=bool)
    return np.isfinite(references.trajectory[:, 0, 0])


def shift_inputs(u: np.ndarray, elapsed: float, h: float) -> np.ndarray:
    """The held inputs ``u`` (P, T, 2) of a plan made ``elapsed`` [s] ago, on the step grid of now: each new
    step's input is the mean of the old piecewise-constant input over that step (its least-squares
    projection), the last input held past the end. The warm start of (21) after a control step."""
    n, f = divmod(elapsed / h, 1.0)
    return _shift(np.asarray(u, dtype=float), int(n), f)


@numba.njit(cache=True)
def _shift(u, n, f):
    """``(1 - f) u[:, a + n] + f u[:, a + n + 1]`` per step ``a``, indices past the end on the last input."""
    P, T = u.shape[0], u.shape[1]
    out = np.empty((P, T, 2))
    for a in range(T):
        now, after = min(a + n, T - 1), min(a + n + 1, T - 1)
        for p in range(P):
            for d in range(2):
                out[p, a, d] = (1.0 - f) * u[p, now, d] + f * u[p, after, d]
    return out


#: the compiled kernels the follower calls, loaded before a game (:meth:`pegsn.sim.game.Game.reset`)
KERNELS = (_solve_batch, _within, _threats, _csr, _shift, lattice._discrete_rollout, planning_base._sample)


class MPCFollower:
    """Section VII's follower for the whole swarm; it keeps the previous solution for the warm start."""

    def __init__(self, weights: MPCWeights, controller: Controller, *, sensing_radius: float, handover_s: float,
                 handover_clearance: float, control_dt: float, planning_controller: Controller | None = None,
                 obstacles: np.ndarray | None = None, threat_clearance: float = np.inf) -> None:
        """``controller``: the capture feedback at the control step ``control_dt`` [s] (the hand-over);
        ``planning_controller``: the same law for the MPC step (the reference rollout), default it;
        ``obstacles``: (M, 3) static circles (x, y, radius) [m], in the potential field where seen;
        ``threat_clearance`` [m]: two planned pursuers (not handing over) have each other in their
        potential fields only this close (:func:`threats`); infinite: always, when seen."""
        self.weights = weights
        self.controller = controller
        self.planning_controller = planning_controller or controller
        self.sensing_radius = sensing_radius
        self.handover_s = handover_s
        self.handover_clearance = handover_clearance
        self.control_dt = control_dt
        self.threat_clearance = threat_clearance
        self._lipschitz = weights.lipschitz()
        law = self.planning_controller
        self._compiled_step = law.keywords.get("dt") if isinstance(law, functools.partial) and \
            law.func is discrete_min_time and not law.args else None
        self.obstacles = np.zeros((0, 3)) if obstacles is None else np.asarray(obstacles, dtype=float).reshape(-1, 3)
        self._previous: np.ndarray | None = None

    @classmethod
    def from_config(cls, config) -> MPCFollower:
        f = config.following
        weights = MPCWeights(h=f.step_s, horizon=f.horizon_steps, q=f.q_track, r=f.r_input, p0=f.p_terminal,
                             gain=f.potential_gain, u_max=config.pursuers.u_max, iterations=f.iterations)
        return cls(weights, make_controller(config.control, config.sim.dt_s), sensing_radius=f.sensing_radius,
                   handover_s=f.handover_s, handover_clearance=f.handover_clearance, control_dt=config.sim.dt_s,
                   planning_controller=functools.partial(discrete_min_time, dt=f.step_s), obstacles=f.obstacles or None,
                   threat_clearance=config.pursuers.safe_distance + config.planning.margin)

    def reference(self, t: float, state: np.ndarray, references: References) -> tuple[np.ndarray, np.ndarray]:
        """Reference states (P, T + 1, 4) at ``t + h (0..T)`` and their inputs (P, T, 2): the planned
        trajectory where one was sent (:func:`has_plan`: unassigned pursuers too, whose plans the
        planner made for the others to plan around), else the minimum-time rollout (only those are
        rolled out)."""
        w = self.weights
        states = np.empty((len(state), w.horizon + 1, 4))
        inputs = np.empty((len(state), w.horizon, 2))
        planned = has_plan(references)
        free = ~planned
        if free.any():
            e, v = capture_error(state[free], references.target[free], references.t0[free], t)
            target_now = np.hstack([state[free, :2] - e, state[free, 2:] - v])
            if self._compiled_step == w.h:
                states[free], inputs[free] = discrete_rollout(state[free], target_now, float(w.u_max), w.h, w.horizon)
            else:
                states[free], inputs[free] = rollout(state[free], target_now, self.planning_controller, w.u_max, w.h,
                                                     w.horizon)
        if planned.any():
            at = t + w.h * np.arange(w.horizon + 1)
            sampled = sample_trajectory(references.trajectory[planned], references.trajectory_t, at)
            states[planned] = sampled
            inputs[planned] = np.clip(np.diff(sampled[:, :, 2:], axis=1) / w.h, -w.u_max, w.u_max)
        return states, inputs

    def solve(self, t: float, state: np.ndarray, references: References,
              near: np.ndarray | None = None) -> tuple[np.ndarray, np.ndarray]:
        """The MPC inputs (P, T, 2) of every pursuer and their costs (P,); ``near`` (P,) bool, if the
        caller has it: :meth:`near_capture`."""
        w = self.weights
        state = np.asarray(state, dtype=float).reshape(-1, 4)
        ref_states, ref_inputs = self.reference(t, state, references)
        starts = [ref_inputs]
        if self._previous is not None and self._previous.shape == ref_inputs.shape:
            starts.append(shift_inputs(self._previous, self.control_dt, w.h))
        ref = np.ascontiguousarray(ref_states[:, 1:, :2])
        ptr, idx = neighbours(state[:, :2], self.sensing_radius)
        if references.trajectory is not None:
            near = self.near_capture(t, state, references) if near is None else near
            planned = ~near  # idle pursuers are planned too
            ptr, idx = threats(state[:, :2], planned, ptr, idx, self.threat_clearance)
        obstacle_ptr, obstacle_idx = seen(state[:, :2], self.obstacles, self.sensing_radius)
        u, costs = solve_batch(state[:, :2].copy(), state[:, 2:].copy(), ref,
                               np.ascontiguousarray(np.stack(starts)), ptr, idx, w.h, w.q, w.r, w.p0,
                               w.gain, w.u_max, self._lipschitz, w.iterations, obstacles=self.obstacles,
                               obstacle_ptr=obstacle_ptr, obstacle_idx=obstacle_idx)
        self._previous = u
        return u, costs

    def near_capture(self, t: float, state: np.ndarray, references: References) -> np.ndarray:
        """(P,) bool: the pursuers whose expected time to capture (14) is within ``handover_s``."""
        return self._near_capture(t, state, references)[0]

    def _near_capture(self, t: float, state: np.ndarray, references: References) -> tuple[np.ndarray, ...]:
        """:meth:`near_capture`, and the capture errors ``e``, ``v`` (P, 2) it is computed from."""
        e, v = capture_error(state, references.target, references.t0, t)
        return (references.track_id >= 0) & (time_to_capture(e, v, self.weights.u_max) <= self.handover_s), e, v

    def control(self, t: float, state: np.ndarray, references: References) -> np.ndarray:
        """Acceleration (P, 2) [m/s^2] for the pursuers ``state`` (P, 4) at time ``t``."""
        state = np.asarray(state, dtype=float).reshape(-1, 4)
        if len(state) == 0:
            return np.zeros((0, 2))
        near, e, v = self._near_capture(t, state, references)
        u = self.solve(t, state, references, near)[0][:, 0]
        if near.any():
            near &= clear_ahead(state, self.handover_clearance, self.handover_s)
            u[near] = self.controller(e[near], v[near], self.weights.u_max)
        return u
