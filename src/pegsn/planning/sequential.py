r"""The sequential collision-free planner of section VI.

Given the assignment, every pursuer's unconstrained reference is the minimum-time trajectory of the
sampled double integrator (the discrete-time minimum-time law, errata 6, at the planner's step: the
sampled continuous law (12) chatters at a coarse step and reaches rest late) towards its evader
(propagated at constant velocity, errata 4), sampled every ``h = planning.step_s`` over
``planning.horizon_s``. The pursuers are then ordered by expected time to capture (14), largest
first (unassigned pursuers, which only come to rest, go before all of them), and a pursuer keeps its
rank from one plan to the next while it keeps its evader. The first keeps its minimum-time
trajectory; each next one keeps its own unless it comes closer than the clearance
``epsilon + planning.margin`` to a trajectory already frozen, and then its previous plan (read on in
time, :func:`shifted_plans`) if that is still clear of those ranked higher by the clearance less
``planning.margin / 2`` (the tracking error it may have gathered), else the fastest capture that
keeps the clearance is searched for, by dynamic programming over the discretised input set
(:func:`pegsn.planning.lattice.search`, A* on the lattice of held inputs ``{-U, 0, U}^2``),
warm-started from its previous plan where it has one (whatever its track now). Where not
even the clearance ladder's last rung has a plan (:meth:`Search.joint`), the pursuer keeps its previous
plan if it still keeps that rung from those ranked higher (whatever its track now), and only then flies
the search's deepest safe prefix and its feedback, which nothing keeps clear.

Frozen are the plans of the pursuers ranked higher and, over one ``planning.lookahead_steps`` only,
the braking paths of those ranked lower (:func:`binding`): a pursuer may not plan into the path
along which a lower-ranked one, already at speed, can still stop. Without this a re-planned leader
could cut in front of a follower that has no safe option left; a kept plan needs no such check, as
those ranked lower planned around it. Each pursuer is one single-pursuer problem: ``P`` problems in
all, section VI's ``O(N_p A)``, each bounded by ``planning.budget``. The frozen paths are kept in a
spatial index per time step (:mod:`pegsn.planning.index`), so that each test of a step looks only at
the pursuers near it: a search costs what the local density makes it cost, not ``O(N_p)``.

Separations are checked on the segments between samples, in closed form (the relative motion of two
linearly interpolated trajectories is linear over a step), not only at the samples.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np

from pegsn.control import time_to_capture
from pegsn.dynamics.double_integrator import step
from pegsn.planning import base, index, lattice
from pegsn.planning.base import References, sample_trajectory
from pegsn.planning.index import FrozenIndex
from pegsn.planning.lattice import discrete_rollout
from pegsn.planning.none import NoPlanner
from pegsn.tracking.base import Track

Controller = Callable[[np.ndarray, np.ndarray, float], np.ndarray]


def moving_target(target: np.ndarray, k: int, h: float) -> np.ndarray:
    """Target states (..., 4) moved on at constant velocity by ``k`` steps of ``h`` [s]."""
    return np.concatenate([target[..., :2] + k * h * target[..., 2:], target[..., 2:]], axis=-1)


def rollout(state: np.ndarray, target: np.ndarray, controller: Controller, u_max: float, h: float,
            steps: int) -> tuple[np.ndarray, np.ndarray]:
    """Roll the double integrator (7) forward ``steps`` steps of ``h`` [s] under the capture feedback
    ``controller(e, v, u_max)`` (12) held over each step, for any controller (the compiled
    :func:`~pegsn.planning.lattice.discrete_rollout` serves the discrete law).

    state : (..., 4) start states;  target : (..., 4) the evader at the start time, moving at constant
    velocity. Returns states (..., steps + 1, 4) and inputs (..., steps, 2).
    """
    state = np.asarray(state, dtype=float)
    states = np.empty(state.shape[:-1] + (steps + 1, 4))
    inputs = np.empty(state.shape[:-1] + (steps, 2))
    states[..., 0, :] = state
    for k in range(steps):
        goal = moving_target(target, k, h)
        u = controller(state[..., :2] - goal[..., :2], state[..., 2:] - goal[..., 2:], u_max)
        state = step(state, u, h)
        states[..., k + 1, :] = state
        inputs[..., k, :] = u
    return states, inputs


def segment_distances(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest distance [m] between two sampled paths on each segment, exact for linear motion
    between samples. a, b : (..., S, 2) positions at the same S sample times (broadcast). Returns (..., S - 1)."""
    d0 = a[..., :-1, :] - b[..., :-1, :]
    delta = (a[..., 1:, :] - b[..., 1:, :]) - d0
    return lattice.closest(d0[..., 0], d0[..., 1], delta[..., 0], delta[..., 1])


def segment_separation(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Smallest distance [m] between two sampled paths (..., S, 2) over all segments: (...)."""
    return np.min(segment_distances(a, b), axis=-1)


def binding(until: np.ndarray | None, count: int, first: int, segments: int) -> np.ndarray:
    """Which segments ``first .. first + segments - 1`` of each of ``count`` frozen paths bind: (count,
    segments) bool; ``until`` (count,) ends each path's obligation at that segment (None: never)."""
    if until is None:
        return np.ones((count, segments), dtype=bool)
    return (first + np.arange(segments))[None, :] < np.asarray(until)[:, None]


def first_conflict(path: np.ndarray, others: np.ndarray, clearance: float, until: np.ndarray | None = None,
                   first: int = 0) -> int | None:
    """Index (from ``path[0]``) of the first segment where ``path`` (S, 2) comes closer than ``clearance``
    to any of ``others`` (O, S, 2) while it binds (:func:`binding`, ``path[0]`` being sample ``first``);
    None when it never does."""
    if len(others) == 0:
        return None
    close = segment_distances(path[None], others) < clearance
    close &= binding(until, len(others), first, close.shape[1])
    hits = np.flatnonzero(close.any(axis=0))
    return int(hits[0]) if len(hits) else None


@dataclass(frozen=True, kw_only=True)
class Search:
    """The planner's search: step ``h`` [s], ``horizon`` and ``lookahead`` in steps, the clearance
    epsilon + margin [m], the bound U [m/s^2]; the lattice search's ``budget`` of expansions (of which
    a scan's searches share ``scan_budget``, each getting at least a sixteenth of ``budget``), heuristic
    ``weight`` and closed-set ``cell`` [m] (:func:`pegsn.planning.lattice.search`); the ``tolerance`` [m]
    of a kept plan. The capture feedback is the discrete-time minimum-time law at the step ``h``
    (errata 6), rolled out compiled (:func:`~pegsn.planning.lattice.discrete_rollout`)."""

    h: float
    horizon: int
    lookahead: int
    clearance: float
    u_max: float
    budget: int = 10000
    scan_budget: int = 40000
    weight: float = 1.5
    cell: float = 2.0
    tolerance: float = 0.0

    @property
    def kept_clearance(self) -> float:
        """The clearance [m] a plan kept from the scan before must still have: ``tolerance`` less, for
        the tracking error it has gathered since (without it a plan made exactly at the clearance is lost
        to a few centimetres of error and searched again from a state at speed)."""
        return self.clearance - self.tolerance

    @property
    def chord(self) -> float:
        """How much closer [m] two paths of held inputs can come between samples than their chords do,
        which is what the separations are checked on: each path leaves its chord by at most
        ``|a| h^2 / 8`` with ``|a| <= sqrt(2) U``, so the pair by ``sqrt(2) U h^2 / 4``."""
        return np.sqrt(2.0) * self.u_max * self.h**2 / 4

    def ladder(self) -> np.ndarray:
        """The clearances [m] a search tries in turn: the clearance, ``tolerance`` less, then epsilon
        (``2 tolerance`` less) plus :attr:`chord`, so that even the last rung keeps epsilon between the
        paths flown and not only between their chords."""
        if self.tolerance <= 0:
            return np.array([self.clearance])
        epsilon = self.clearance - 2 * self.tolerance
        return np.maximum(self.clearance - self.tolerance * np.arange(3), epsilon + self.chord)

    @property
    def length(self) -> int:
        """Samples kept per trajectory internally: the horizon plus one lookahead of extrapolation."""
        return self.horizon + self.lookahead + 1

    def brake(self, state: np.ndarray) -> np.ndarray:
        """Braking from ``state`` (..., 4) along its path to rest, then holding, over one lookahead: (..., L + 1, 4)
        (the feedback towards its own stopping point ``p + v |v| / (2U)`` per axis)."""
        stop = stopping_point(state, self.u_max)
        rest = np.concatenate([stop, np.zeros_like(stop)], axis=-1)
        return discrete_rollout(state, rest, self.u_max, self.h, self.lookahead)[0]

    def tail(self, state: np.ndarray, target: np.ndarray, k: int) -> np.ndarray:
        """The plain feedback from ``state`` (..., 4) at step ``k`` to the end: (..., length - k, 4)."""
        return discrete_rollout(state, moving_target(target, k, self.h), self.u_max, self.h, self.length - 1 - k)[0]

    def joint(self, start: np.ndarray, target: np.ndarray, frozen: np.ndarray | FrozenIndex,
              until: np.ndarray | None = None, budget: int | None = None,
              seed: np.ndarray | None = None) -> tuple[np.ndarray, bool, int]:
        """The fastest joint capture of ``target`` (N, 4) from ``start`` (N, 4) on the input lattice
        (:func:`pegsn.planning.lattice.search`) that keeps the clearance from ``frozen`` (O, length, >= 2),
        or from the paths of an index padded by the clearance, while they bind, and within the group:
        paths (N, length, 4), whether it was found, and the nodes it expanded (at most ``budget``, None:
        the search's own). Each search is warm-started from ``seed`` (N, M, 4), the previous plan read on
        from ``start``, if given.

        Where no plan keeps the clearance (a pursuer at speed that a change of plans above it has
        boxed in), one that keeps ``tolerance`` less is searched for, then epsilon plus :attr:`chord`
        (:meth:`ladder`), on a quarter of the budget each, before the budget's fallback. A target whose
        own path comes within the clearance of a frozen one at segment ``m``, after the pursuer could
        be there, cannot be followed past it by any plan: goals then keep the
        clearance up to ``m`` (at least a lookahead; later scans replan) instead of spending the budget
        on a goal that does not exist (:func:`blocked_at`)."""
        if not isinstance(frozen, FrozenIndex):
            frozen = FrozenIndex.of(np.asarray(frozen)[:, :, :2], until, pad=self.clearance)
        budget = self.budget if budget is None else budget
        end = max(blocked_at(start, target, frozen, self), self.lookahead)
        spent = 0
        for clearance in self.ladder():
            paths, found, expanded = lattice.search(start, target, frozen, clearance=clearance, u_max=self.u_max,
                                                    h=self.h, length=self.length, budget=max(budget, 1),
                                                    weight=self.weight, cell=self.cell, end=end, seed=seed)
            spent, budget = spent + expanded, budget // 4
            if found:
                break
        return paths, found, spent


def blocked_at(start: np.ndarray, target: np.ndarray, frozen: FrozenIndex, search: Search) -> int:
    """The first segment, from the earliest arrival (the closed-form time to capture (13)-(14) from
    ``start`` (N, 4)) on, at which the path of a ``target`` (N, 4) (moving at constant velocity) comes
    within the clearance of a binding ``frozen`` path; ``search.length - 1`` if none does. A plan that
    rests on its target cannot keep the clearance past it; a conflict before the pursuer can be there
    (one that leaves the target as it comes) does not count."""
    steps = search.h * np.arange(search.length)
    arrive = np.floor(time_to_capture(start[:, :2] - target[:, :2], start[:, 2:] - target[:, 2:], search.u_max)
                      / search.h).astype(int)
    hits = [lattice.conflict(g[:2] + steps[:, None] * g[2:], frozen, search.clearance, first=first)
            for g, first in zip(np.asarray(target), arrive) if first < search.length - 1]
    return min([hit for hit in hits if hit is not None], default=search.length - 1)


def cell_size(paths: np.ndarray, clearance: float) -> float:
    """The side [m] of the frozen-path index's cells for ``paths`` (P, S, >= 2): twice the clearance plus
    their mean step, so that a segment and its clearance overlap at most four cells."""
    step = np.linalg.norm(np.diff(paths[:, :, :2], axis=1), axis=-1).mean() if paths.size else 0.0
    return 2 * clearance + float(step)


def stopping_point(state: np.ndarray, u_max: float) -> np.ndarray:
    """Where ``state`` (..., 4) comes to rest braking at full thrust on each axis: ``p + v |v| / (2U)``, (..., 2)."""
    return state[..., :2] + state[..., 2:] * np.abs(state[..., 2:]) / (2 * u_max)


def assigned_targets(t: float, pursuers: np.ndarray, tracks: list[Track], assignment: np.ndarray,
                     idle: np.ndarray | None, u_max: float) -> References:
    """The plain references (each pursuer its assigned track, the others at their ``idle`` point or at
    rest where they can stop, :func:`stopping_point`) with every target propagated to ``t`` (errata 4).

    An unassigned pursuer at speed is not sent back to where it is now: that plan would turn it round
    and sweep the way ahead twice, a new plan every scan, for those ranked below to avoid."""
    plain = NoPlanner().plan(t, pursuers, tracks, assignment, idle)
    age = (t - plain.t0)[:, None]
    target = np.hstack([plain.target[:, :2] + age * plain.target[:, 2:], plain.target[:, 2:]])
    waiting = np.zeros(len(pursuers), dtype=bool) if idle is None else ~np.isnan(idle).any(axis=1)
    stop = (plain.track_id < 0) & ~waiting
    target[stop, :2] = stopping_point(pursuers[stop], u_max)
    return References(target=target, t0=np.full(len(pursuers), float(t)), track_id=plain.track_id)


def priority(pursuers: np.ndarray, references: References, u_max: float) -> np.ndarray:
    """Planning order: unassigned pursuers first, then by expected time to capture (14), largest first."""
    e, v = pursuers[:, :2] - references.target[:, :2], pursuers[:, 2:] - references.target[:, 2:]
    expected = np.where(references.track_id >= 0, time_to_capture(e, v, u_max), np.inf)
    return np.argsort(-expected, kind="stable")


def keep_order(fresh: np.ndarray, previous: np.ndarray, kept: np.ndarray) -> np.ndarray:
    """The planning order ``fresh`` (P,) with the pursuers where ``kept`` (P,) bool is True put back in
    their relative order of ``previous`` (P,), in the slots ``fresh`` gives them; the others stay put.

    Without it two pursuers with nearly equal times to capture swap ranks from one plan to the next
    (the one that gave way is now the slower one, so it goes first and flies straight again), and each
    swap undoes the avoidance of the plan before, until no avoiding plan is left."""
    slots = kept[fresh]
    order = fresh.copy()
    order[slots] = previous[kept[previous]]
    return order


def with_trajectories(t: float, references: References, paths: np.ndarray, search: Search) -> References:
    """``references`` with the planned ``paths`` (P, length, 4) cut to the horizon attached."""
    return References(target=references.target, t0=references.t0, track_id=references.track_id,
                      trajectory=paths[:, : search.horizon + 1].copy(),
                      trajectory_t=t + search.h * np.arange(search.horizon + 1))


def shifted_plans(paths: np.ndarray, t_paths: float, t: float, start: np.ndarray, h: float) -> np.ndarray:
    """The plans ``paths`` (P, S, 4) made at ``t_paths`` [s], read from ``t`` on every ``h`` [s] (constant
    velocity past their end) and moved by the position each pursuer ``start`` (P, 4) is off its plan."""
    length = paths.shape[1]
    shifted = sample_trajectory(paths, t_paths + h * np.arange(length), t + h * np.arange(length))
    shifted[:, :, :2] += (start[:, :2] - shifted[:, 0, :2])[:, None, :]
    return shifted


#: the compiled kernels the planner calls, loaded before a game (:meth:`pegsn.sim.game.Game.reset`)
KERNELS = (lattice._astar, lattice._conflict, lattice._discrete_rollout, index._cells, index._insert, index._refile,
           base._sample)


class SequentialPlanner:
    """Section VI's sequential planner, see the module docstring."""

    def __init__(self, search: Search) -> None:
        self.search = search
        self._order: np.ndarray | None = None
        self._track_id: np.ndarray | None = None
        self._paths: tuple[float, np.ndarray] | None = None

    @classmethod
    def from_config(cls, config) -> SequentialPlanner:
        return cls(search_from_config(config))

    def plan(self, t: float, pursuers: np.ndarray, tracks: list[Track], assignment: np.ndarray,
             idle: np.ndarray | None = None) -> References:
        """References for ``pursuers`` (P, 4) (the arguments of :meth:`Planner.plan`). The order of (14)
        is taken when a pursuer's assignment is new; pursuers that keep their track keep their order of
        the previous plan (:func:`keep_order`) and, where their minimum-time trajectory conflicts, their
        previous plan if it is still clear (:func:`shifted_plans`), so that those ranked below, who
        planned around it, stay clear too."""
        pursuers = np.asarray(pursuers, dtype=float).reshape(-1, 4)
        references = assigned_targets(t, pursuers, tracks, assignment, idle, self.search.u_max)
        paths = self.search.tail(pursuers, references.target, 0)
        order = priority(pursuers, references, self.search.u_max)
        kept, previous = np.zeros(len(order), dtype=bool), None
        if self._track_id is not None and len(self._track_id) == len(order):
            kept = references.track_id == self._track_id
            order = keep_order(order, self._order, kept)
            previous = shifted_plans(self._paths[1], self._paths[0], t, pursuers, self.search.h)
        search, count, length = self.search, len(order), self.search.length
        brakes = search.brake(pursuers)
        frozen = FrozenIndex(2 * count, length, pad=search.clearance, size=cell_size(paths, search.clearance))
        for i in range(count):  # rows 0 .. P - 1 the braking paths, P .. 2 P - 1 the plans as they are fixed
            frozen.freeze(i, brakes[i, :, :2], search.lookahead)
        above = np.zeros(2 * count, dtype=np.int64)  # the plans fixed so far, without the braking paths
        left = search.scan_budget
        for i in order:
            frozen.release(i)
            if lattice.conflict(paths[i], frozen, search.clearance) is None:
                pass  # its minimum-time trajectory is clear
            elif kept[i] and lattice.conflict(previous[i], frozen, search.kept_clearance, until=above) is None:
                paths[i] = previous[i]  # those ranked below planned around it: no braking obligation
            else:
                budget = max(min(search.budget, left), search.budget // 16)
                plan, found, spent = search.joint(paths[i, None, 0], references.target[i, None], frozen, budget=budget,
                                                  seed=None if previous is None else previous[i, None])
                paths[i], left = plan[0], left - spent
                if not found and previous is not None and \
                        lattice.conflict(previous[i], frozen, search.ladder()[-1], until=above) is None:
                    # not even the last rung has a plan: the one those below it last scan planned around
                    paths[i] = previous[i]
            frozen.freeze(count + i, paths[i, :, :2], length)
            above[count + i] = length
        self._order, self._track_id, self._paths = order, references.track_id.copy(), (float(t), paths.copy())
        return with_trajectories(t, references, paths, self.search)


def search_from_config(config) -> Search:
    """The :class:`Search` of a scenario's ``planning`` section (the clearance is epsilon + margin)."""
    plan = config.planning
    return Search(h=plan.step_s, horizon=max(1, round(plan.horizon_s / plan.step_s)),
                  lookahead=plan.lookahead_steps,
                  clearance=config.pursuers.safe_distance + plan.margin, u_max=config.pursuers.u_max,
                  budget=plan.budget, scan_budget=plan.scan_budget, weight=plan.weight, cell=plan.cell_m, tolerance=plan.margin / 2)
