r"""The simultaneous planner of section VI: joint dynamic programming over all assigned pursuers.

The reference against which the sequential planner is measured. It runs the same search
(:func:`pegsn.planning.lattice.search`: the same input lattice, clearance, heuristic and budget)
once over the joint state of all assigned pursuers, ``10^N`` joint inputs per node, with its
heuristic not inflated, minimising the time to capture all, ``max_i``: a pursuer with time to spare
can give way to the critical one whatever the order. Its cost grows as ``O(10^N)`` per node, the
paper's reason for the sequential one: it is for 2-3 pursuers, and refuses more than
:data:`~pegsn.planning.lattice.MAX_JOINT`.

Unassigned pursuers (which only come to rest) are frozen, as in the sequential planner.
"""

from __future__ import annotations

import dataclasses

import numpy as np

from pegsn.errors import PegsnError
from pegsn.planning.base import References
from pegsn.planning.lattice import MAX_JOINT
from pegsn.planning.sequential import KERNELS as SEARCH_KERNELS, Search, assigned_targets, first_conflict, search_from_config, with_trajectories
from pegsn.tracking.base import Track


def joint_conflict(paths: np.ndarray, clearance: float, movable: np.ndarray) -> int | None:
    """First segment index at which a path of ``movable`` (indices into ``paths`` (M, S, 4)) comes
    closer than ``clearance`` to any other path; two paths the search cannot move do not count."""
    hits = [first_conflict(paths[a, :, :2], np.delete(paths, a, axis=0)[:, :, :2], clearance)
            for a in movable]
    hits = [hit for hit in hits if hit is not None]
    return min(hits) if hits else None


#: the compiled kernels the planner calls (its searches are the sequential planner's), loaded before a game
#: (:meth:`pegsn.sim.game.Game.reset`)
KERNELS = SEARCH_KERNELS


class SimultaneousPlanner:
    """Joint search over all assigned pursuers, see the module docstring."""

    def __init__(self, search: Search) -> None:
        self.search = search

    @classmethod
    def from_config(cls, config) -> SimultaneousPlanner:
        """The scenario's search with its heuristic not inflated (``weight = 1``): it is the reference the
        sequential planner's inflated searches are measured against."""
        return cls(dataclasses.replace(search_from_config(config), weight=1.0))

    def plan(self, t: float, pursuers: np.ndarray, tracks: list[Track], assignment: np.ndarray,
             idle: np.ndarray | None = None) -> References:
        """Joint references for the assigned pursuers (the arguments of :meth:`Planner.plan`)."""
        search = self.search
        pursuers = np.asarray(pursuers, dtype=float).reshape(-1, 4)
        references = assigned_targets(t, pursuers, tracks, assignment, idle, search.u_max)
        group = np.flatnonzero(references.track_id >= 0)
        if len(group) > MAX_JOINT:
            raise PegsnError(f"planning.method: 'simultaneous' is exponential in the pursuers and plans at most "
                             f"{MAX_JOINT} at once, got {len(group)}; use 'sequential'")
        paths = search.tail(pursuers, references.target, 0)
        if len(group) and joint_conflict(paths, search.clearance, group) is not None:
            rest = np.setdiff1d(np.arange(len(pursuers)), group)
            paths[group] = search.joint(pursuers[group], references.target[group], paths[rest])[0]
        return with_trajectories(t, references, paths, search)
