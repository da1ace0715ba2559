r"""The planner's compiled kernels: the discrete feedback rollout and the dynamic program of section VI.

Section VI plans a pursuer "by dynamic programming over a discretised input set". The set here is
``{-U, 0, U}^2`` held for one planning step ``h``. From a start ``(p_0, v_0)`` every sequence of
such inputs reaches, at step ``k``, a velocity on ``v_0 + U h Z^2`` and a position on
``p_0 + k h v_0 + (U h^2 / 2) Z^2``: the states form a lattice, and the dynamic program is a
shortest-path search on it in time, weighted A*:

* a node is a state at a step, its cost so far ``k h``;
* its children are the 9 inputs held for one step, kept when their segment keeps the clearance from
  every frozen path while it binds (and, for a joint search, from each other), or, where it starts
  closer than the clearance (a tracking error), does not come closer still;
* the heuristic is the closed-form minimum time (13)-(14) to the evader (propagated at constant
  velocity, errata 4), a lower bound (held inputs cannot beat the continuous-time optimum), inflated
  by ``weight``;
* a node whose discrete minimum-time feedback (errata 6) keeps the clearance to the end is a goal,
  at its exact cost: its step time plus the feedback's time to rest;
* the closed set keeps one node per step, exact velocity and position cell of ``cell`` metres: the
  lattice itself is 6 cm fine, and without the cells the search spends its budget on plans that
  differ by centimetres;
* a replan is warm-started from its previous plan (read on in time, off the lattice by the tracking
  error): the plan's held inputs ``clip((v_{s+1} - v_s) / h, +-U)``, replayed from the start (whose
  velocity is not the plan's), while they keep the clearance, up to the first state whose feedback
  keeps it to the end (where the old detour may rejoin the feedback), are an incumbent goal, a plan
  the pursuer can fly, pushed before the search starts at ``weight`` times its exact cost. It neither
  steers the search (its states are not in the closed set) nor ends it sooner than a cold search
  would end: the search pops what a cold one pops, stops at the first goal popped or at the
  incumbent, whichever comes first, and flies the cheapest goal it holds, so it expands no more nodes
  than a cold search and its plan costs no more than the cold one's. (Pushed at its exact cost, the
  incumbent was popped once nothing open looked cheaper by the inflated ``f``: in a quarter of the 5 v
  5 game's replans it was flown where the cold search finds a cheaper plan.) It is flown too when
  the budget runs out.

The search is joint over ``N <= 4`` pursuers (separations within the group too, the cost the time to
capture all ``max_i``): ``N = 1`` for the sequential planner, the group for the simultaneous one. A
joint search offers each pursuer its feedback input as a tenth option (``10^N`` joint inputs), so
that a pursuer can fly its feedback while another gives way, as the sequential plans do; its
velocities then leave the lattice, and the closed set rounds them to its cells. At most ``budget``
nodes are expanded; when they are spent the pursuers fly the deepest safe prefix found, then their
feedback.

Shapes: ``N`` pursuers planned, ``O`` frozen paths, ``S = length`` samples every ``h`` [s].
"""

from __future__ import annotations

import numba
import numpy as np
from numba import types
from numba.typed import Dict

from pegsn.control.discrete import fhan_scalar
from pegsn.control.min_time import axis_time_scalar
from pegsn.planning.index import FrozenIndex, _slot, _span

MAX_JOINT = 4
"""Most pursuers one search plans jointly (10^4 joint inputs per node)."""

_KEY = types.UniTuple(types.int64, 1 + 2 * MAX_JOINT)


def closest(dx, dy, ex, ey):
    """Smallest norm of ``d + s e`` over ``s`` in [0, 1] [m], on floats or arrays alike: the closest
    approach over one step of two linearly moving points whose offset starts at ``d`` and changes by ``e``."""
    square = ex * ex + ey * ey
    s = np.minimum(np.maximum(-(dx * ex + dy * ey) / (square + (square == 0.0)), 0.0), 1.0)
    cx, cy = dx + s * ex, dy + s * ey
    return np.sqrt(cx * cx + cy * cy)


_closest = numba.njit(cache=True)(closest)


@numba.njit(cache=True)
def _keeps(a0, a1, b0, b1, clearance):
    """Whether the segments ``a0 -> a1`` and ``b0 -> b1``, traversed in the same step, keep the clearance
    [m], or, starting closer than it, do not come closer still (so that a pursuer off its plan by a
    tracking error can always plan its way out)."""
    dx, dy = a0[0] - b0[0], a0[1] - b0[1]
    gap = _closest(dx, dy, a1[0] - b1[0] - dx, a1[1] - b1[1] - dy)
    return gap >= clearance or gap >= np.sqrt(dx * dx + dy * dy)


@numba.njit(cache=True)
def _hold(state, d, u, h, out):
    """Axis ``d`` of ``state`` (4,) after the input ``u`` [m/s^2] held for ``h`` [s] (7), written to ``out`` (4,)."""
    p, v = state[d], state[2 + d]
    out[d], out[2 + d] = p + v * h + 0.5 * u * h * h, v + u * h


@numba.njit(cache=True)
def _feedback_step(state, target, k, u_max, h, out, u):
    """One step ``h`` of the discrete minimum-time feedback from ``state`` (4,) at step ``k`` towards
    ``target`` (4,) (its step-0 state, moving at constant velocity): writes the next state to ``out``
    and the input to ``u`` (2,), and returns whether ``state`` was already at rest on the target."""
    still = True
    for d in range(2):
        ev = state[2 + d] - target[2 + d]
        e = state[d] - (target[d] + k * h * target[2 + d])
        still &= abs(e) <= 1e-9 and abs(ev) <= 1e-9
        u[d] = fhan_scalar(e - 0.5 * h * ev, ev, u_max, h)
        _hold(state, d, u[d], h, out)
    return still


@numba.njit(cache=True)
def _discrete_rollout(state, target, u_max, h, steps):
    """Compiled kernel of :func:`discrete_rollout`: state, target (N, 4) -> states (N, steps + 1, 4),
    inputs (N, steps, 2)."""
    states = np.empty((state.shape[0], steps + 1, 4))
    inputs = np.empty((state.shape[0], steps, 2))
    for i in range(state.shape[0]):
        states[i, 0] = state[i]
        for k in range(steps):
            _feedback_step(states[i, k], target[i], k, u_max, h, states[i, k + 1], inputs[i, k])
    return states, inputs


def discrete_rollout(state: np.ndarray, target: np.ndarray, u_max: float, h: float,
                     steps: int) -> tuple[np.ndarray, np.ndarray]:
    """The discrete-time minimum-time feedback (errata 6) at the step ``h``, rolled out ``steps`` steps.

    state, target : (..., 4), broadcast; the target is the evader at step 0, moving at constant velocity.
    Returns states (..., steps + 1, 4) and inputs (..., steps, 2) [m/s^2].
    """
    state, target = np.broadcast_arrays(np.asarray(state, dtype=float), np.asarray(target, dtype=float))
    lead = state.shape[:-1]
    states, inputs = _discrete_rollout(np.array(state.reshape(-1, 4)), np.array(target.reshape(-1, 4)),
                                       float(u_max), float(h), int(steps))
    return states.reshape(lead + (steps + 1, 4)), inputs.reshape(lead + (steps, 2))


@numba.njit(cache=True)
def _heuristic(state, target, k, u_max, h):
    """Closed-form time to capture all (13)-(14) [s] of the joint ``state`` (N, 4) at step ``k``, plus
    a tenth of the others' times: among joint states equally late for the last capture, those where
    the others are nearer come first (for ``N = 1`` it is the time to capture)."""
    worst, total = 0.0, 0.0
    for i in range(state.shape[0]):
        own = 0.0
        for d in range(2):
            e = state[i, d] - (target[i, d] + k * h * target[i, 2 + d])
            own = max(own, axis_time_scalar(e, state[i, 2 + d] - target[i, 2 + d], u_max))
        worst, total = max(worst, own), total + own
    return worst + 0.1 * (total - worst)


@numba.njit(cache=True)
def _keeps_frozen(a0, a1, k, frozen, until, clearance, index, strict):
    """Whether the step ``a0 -> a1`` from step ``k`` keeps the clearance (:func:`_keeps`; if ``strict``,
    without its exception for a step that starts closer) from every binding frozen path (O, S, 2),
    tested only against the segments ``index`` files under the cells its bounding box overlaps
    (:mod:`pegsn.planning.index`)."""
    keys, head, entries, size = index
    x0, x1 = _span(min(a0[0], a1[0]), max(a0[0], a1[0]), size[0])
    y0, y1 = _span(min(a0[1], a1[1]), max(a0[1], a1[1]), size[0])
    for cx in range(x0, x1 + 1):
        for cy in range(y0, y1 + 1):
            s = _slot(keys, k, cx, cy)
            e = head[s] if keys[s, 0] != -1 else -1
            while e >= 0:
                o = entries[e, 0]
                if k < until[o]:
                    b0, b1 = frozen[o, k], frozen[o, k + 1]
                    dx, dy = a0[0] - b0[0], a0[1] - b0[1]
                    gap = _closest(dx, dy, a1[0] - b1[0] - dx, a1[1] - b1[1] - dy)
                    if gap < clearance and (strict or gap < np.sqrt(dx * dx + dy * dy)):
                        return False
                e = entries[e, 4]
    return True


@numba.njit(cache=True)
def _clear(before, after, k, frozen, until, clearance, index):
    """Whether the joint step ``before -> after`` (N, 4) from step ``k`` keeps the clearance (:func:`_keeps`)
    from every binding frozen path (O, S, 2) and within the group."""
    n = before.shape[0]
    for i in range(n):
        if not _keeps_frozen(before[i], after[i], k, frozen, until, clearance, index, False):
            return False
        for j in range(i + 1, n):
            if not _keeps(before[i], after[i], before[j], after[j], clearance):
                return False
    return True


@numba.njit(cache=True)
def _conflict(path, frozen, until, clearance, index, first):
    """Compiled kernel of :func:`conflict`."""
    for k in range(first, path.shape[0] - 1):
        if not _keeps_frozen(path[k], path[k + 1], k, frozen, until, clearance, index, True):
            return k
    return -1


def conflict(path: np.ndarray, frozen: FrozenIndex, clearance: float, until: np.ndarray | None = None,
             first: int = 0) -> int | None:
    """Index of the first segment from ``first`` on where ``path`` (S, >= 2) comes closer than ``clearance``
    [m] (at most the index's ``pad``) to a segment of a ``frozen`` path while it binds (``until`` (F,) in
    place of the index's own); None when it never does (:func:`pegsn.planning.sequential.first_conflict`,
    indexed)."""
    until = frozen.until if until is None else np.asarray(until, dtype=np.int64)
    hit = _conflict(np.ascontiguousarray(path[:, :2], dtype=float), frozen.paths, until, float(clearance),
                    frozen.arrays, int(first))
    return None if hit < 0 else int(hit)


@numba.njit(cache=True)
def _tail(state, target, k, frozen, until, clearance, u_max, h, length, whole, index, end):
    """The joint feedback from ``state`` (N, 4) at step ``k`` to the end: its states (length - k, N, 4),
    whether it keeps the clearance on the segments before ``end``, and its time to rest [s] from step 0
    (the horizon's end plus the closed form where it does not reach rest). Unless ``whole``, it stops at
    the first segment that breaks the clearance (the goal test needs no more; the states past it and
    the cost are then left unset)."""
    n = state.shape[0]
    states = np.empty((length - k, n, 4))
    states[0] = state
    rest = np.full(n, -1)
    clear = True
    u = np.empty(2)
    for step in range(k, length - 1):
        now, nxt = states[step - k], states[step - k + 1]
        for i in range(n):
            if _feedback_step(now[i], target[i], step, u_max, h, nxt[i], u) and rest[i] < 0:
                rest[i] = step
        if clear and step < end and not _clear(now, nxt, step, frozen, until, clearance, index):
            clear = False
            if not whole:
                return states, clear, np.inf
    cost = 0.0
    for i in range(n):
        cost = max(cost, rest[i] * h if rest[i] >= 0 else
                   (length - 1) * h + _heuristic(states[-1, i : i + 1], target[i : i + 1], length - 1, u_max, h))
    return states, clear, cost


@numba.njit(cache=True)
def _before(f, k, index, a):
    """Heap order: lower f first, then deeper, then older."""
    return f[a] < f[index] or (f[a] == f[index] and (k[a] > k[index] or (k[a] == k[index] and a < index)))


@numba.njit(cache=True)
def _push(heap, size, node, f, k):
    heap[size] = node
    child = size
    while child > 0:
        parent = (child - 1) // 2
        if not _before(f, k, heap[parent], heap[child]):
            break
        heap[parent], heap[child] = heap[child], heap[parent]
        child = parent
    return size + 1


@numba.njit(cache=True)
def _pop(heap, size, f, k):
    top = heap[0]
    size -= 1
    heap[0] = heap[size]
    parent = 0
    while True:
        best, left = parent, 2 * parent + 1
        for child in (left, left + 1):
            if child < size and _before(f, k, heap[best], heap[child]):
                best = child
        if best == parent:
            return top, size
        heap[parent], heap[best] = heap[best], heap[parent]
        parent = best


@numba.njit(cache=True)
def _key(state, start, k, u_max, h, cell):
    """The closed-set address of the joint ``state`` (N, 4) at step ``k``: its lattice velocity (exact
    while it is on the lattice) and its position's ``cell`` [m], both relative to the drift from ``start``."""
    key = np.zeros(1 + 2 * MAX_JOINT, dtype=np.int64)
    key[0] = k
    dv = u_max * h
    for i in range(state.shape[0]):
        for d in range(2):
            place = np.int64(np.round((state[i, d] - start[i, d] - k * h * start[i, 2 + d]) / cell))
            step = np.int64(np.round((state[i, 2 + d] - start[i, 2 + d]) / dv))
            key[1 + 2 * i] = key[1 + 2 * i] * 2_000_003 + place
            key[2 + 2 * i] = key[2 + 2 * i] * 2_003 + step
    return (key[0], key[1], key[2], key[3], key[4], key[5], key[6], key[7], key[8])


@numba.njit(cache=True)
def _astar(start, target, frozen, until, clearance, u_max, h, length, budget, weight, cell, index, end, seed):
    """Compiled kernel of :func:`search` (``seed`` (N, M, 4), M = 0 for none): returns paths (N, length,
    4), whether they keep the clearance and the nodes expanded."""
    n = start.shape[0]
    options = 9 if n == 1 else 10  # a joint search may also keep a pursuer on its feedback
    fan = options**n
    held = np.empty(2)
    states = np.empty((1024, n, 4))
    f = np.empty(1024)
    k = np.empty(1024, dtype=np.int64)
    parent = np.empty(1024, dtype=np.int64)
    goal = np.zeros(1024, dtype=np.bool_)
    heap = np.empty(1024, dtype=np.int64)
    seen = Dict.empty(key_type=_KEY, value_type=types.int64)
    states[0], k[0], parent[0], f[0] = start, 0, -1, weight * _heuristic(start, target, 0, u_max, h)
    count, size = 1, _push(heap, 0, 0, f, k)
    seen[_key(start, start, 0, u_max, h, cell)] = 0
    deepest, expanded, best, incumbent, bound = 0, 0, -1, -1, np.inf
    child = np.empty((n, 4))
    for step in range(1, min(seed.shape[1], length, len(f) - 1)):  # the seed's inputs from start, while clear
        for i in range(n):
            for d in range(2):
                u = min(max((seed[i, step, 2 + d] - seed[i, step - 1, 2 + d]) / h, -u_max), u_max)
                _hold(states[count - 1, i], d, u, h, child[i])
        if not _clear(states[count - 1], child, step - 1, frozen, until, clearance, index):
            break
        states[count], k[count], parent[count] = child, step, count - 1
        count += 1
    for node in range(1, count):  # its first node whose feedback keeps the clearance: the incumbent
        _, clear, cost = _tail(states[node], target, k[node], frozen, until, clearance, u_max, h, length, False, index, end)
        if clear:
            states[count], k[count], parent[count], f[count], goal[count] = states[node], k[node], node, weight * cost, True
            best = incumbent = count
            bound, size = cost, _push(heap, size, count, f, k)
            count += 1
            break
    while size > 0 and expanded < budget:
        node, size = _pop(heap, size, f, k)
        if goal[node]:  # the cheapest goal: this one (ties as the heap breaks them) unless the incumbent
            if node != incumbent and f[node] <= bound:
                best = node
            break
        if k[node] > k[deepest] or (k[node] == k[deepest] and f[node] < f[deepest]):
            deepest = node
        _, clear, cost = _tail(states[node], target, k[node], frozen, until, clearance, u_max, h, length, False, index, end)
        if count + fan + 1 > len(f):  # grow every node array, and the heap, to fit this expansion
            more = 2 * (count + fan + 1) - len(f)
            states = np.concatenate((states, np.empty((more, n, 4))))
            f = np.concatenate((f, np.empty(more)))
            k = np.concatenate((k, np.empty(more, dtype=np.int64)))
            parent = np.concatenate((parent, np.empty(more, dtype=np.int64)))
            goal = np.concatenate((goal, np.zeros(more, dtype=np.bool_)))
            heap = np.concatenate((heap, np.empty(more, dtype=np.int64)))
        if clear:  # a goal at its exact cost, popped when nothing cheaper is left
            states[count], k[count], parent[count], f[count], goal[count] = states[node], k[node], node, cost, True
            if cost < bound:
                best, bound = count, cost
            size = _push(heap, size, count, f, k)
            count += 1
            continue
        expanded += 1
        if k[node] >= length - 1:
            continue
        for joint in range(fan):
            code = joint
            for i in range(n):
                option = code % options
                code //= options
                if option == 9:
                    _feedback_step(states[node, i], target[i], k[node], u_max, h, child[i], held)
                    continue
                _hold(states[node, i], 0, (option % 3 - 1) * u_max, h, child[i])
                _hold(states[node, i], 1, (option // 3 - 1) * u_max, h, child[i])
            if not _clear(states[node], child, k[node], frozen, until, clearance, index):
                continue
            key = _key(child, start, k[node] + 1, u_max, h, cell)
            if key in seen:
                continue
            seen[key] = count
            states[count], k[count], parent[count] = child, k[node] + 1, node
            f[count] = (k[node] + 1) * h + weight * _heuristic(child, target, k[node] + 1, u_max, h)
            size = _push(heap, size, count, f, k)
            count += 1
    found = best >= 0  # the cheapest goal pushed, when one is popped or the budget runs out
    node = parent[best] if found else deepest
    paths = np.empty((n, length, 4))
    tail, _, _ = _tail(states[node], target, k[node], frozen, until, clearance, u_max, h, length, True, index, end)
    for step in range(k[node], length):
        paths[:, step] = tail[step - k[node]]
    back = node
    while back >= 0:
        paths[:, k[back]] = states[back]
        back = parent[back]
    return paths, found, expanded


def search(start: np.ndarray, target: np.ndarray, frozen: np.ndarray | FrozenIndex,
           until: np.ndarray | None = None, *, clearance: float, u_max: float, h: float, length: int,
           budget: int, weight: float, cell: float, end: int | None = None,
           seed: np.ndarray | None = None) -> tuple[np.ndarray, bool, int]:
    """The fastest joint capture of ``target`` (N, 4) from ``start`` (N, 4) that keeps ``clearance`` [m]
    from every ``frozen`` (O, length, 2) path while it binds (segments before ``until`` (O,), None: all)
    and within the group, over the input lattice (see the module docstring). ``frozen`` may come
    already indexed (a :class:`~pegsn.planning.index.FrozenIndex` with a ``pad`` of at least
    ``clearance``, its own ``until``), as the sequential planner keeps it over a scan.

    ``weight`` >= 1 inflates the heuristic (the plan costs at most ``weight`` times the optimum, and the
    search dives instead of widening over the many near-optimal plans); ``cell`` [m] sizes the closed
    set's position cells. A goal's feedback must keep the clearance on the segments before ``end``
    (None: all of them). A ``seed`` (N, M, 4), the previous plan read on from ``start`` (its first
    sample stands for ``start``), warm-starts the search with an incumbent: its inputs, replayed from
    ``start`` while they keep the clearance, up to the first state whose feedback keeps it to the end,
    are a goal from the outset, keyed at ``weight`` times its exact cost, so that the search pops what
    a cold one pops, stops no later, and returns the cheaper of the cold plan and the incumbent (the
    incumbent when the budget runs out first): it expands at most the nodes a cold search expands, and
    its plan costs at most the cold plan's. Returns paths
    (N, length, 4) sampled every ``h`` [s], whether they keep the clearance (False: ``budget`` expansions were spent;
    the deepest safe prefix, then the feedback), and the nodes expanded."""
    start = np.ascontiguousarray(start, dtype=float).reshape(-1, 4)
    if len(start) > MAX_JOINT:
        raise ValueError(f"search: at most {MAX_JOINT} pursuers jointly, got {len(start)}")
    seed = np.empty((len(start), 0, 4)) if seed is None else np.ascontiguousarray(seed, dtype=float)
    if seed.ndim != 3 or seed.shape[0] != len(start) or seed.shape[2] != 4:
        raise ValueError(f"search: seed must be (N, M, 4) with N = {len(start)}, the pursuers of start; "
                         f"got {seed.shape}")
    if not isinstance(frozen, FrozenIndex):
        frozen = FrozenIndex.of(np.asarray(frozen, dtype=float).reshape(-1, length, 2), until, pad=clearance)
    return _astar(start, np.ascontiguousarray(target, dtype=float).reshape(-1, 4), frozen.paths, frozen.until,
                  float(clearance), float(u_max), float(h), int(length), int(budget), float(weight), float(cell),
                  frozen.arrays, length - 1 if end is None else int(end), seed)
