"""The planning layer's interface: an assignment in, one reference per pursuer out."""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pegsn.tracking.base import Track


@dataclass(frozen=True, kw_only=True)
class References:
    """What the base station sends each pursuer.

    target : (P, 4) [x, y, vx, vy] of the point each pursuer is to meet, valid at ``t0``
             and moving on at constant velocity (Definition 1)
    t0 : (P,) time the targets refer to [s]
    track_id : (P,) the assigned track, -1 for a pursuer without one (it holds still)
    trajectory : optional (P, K, 4) planned states [x, y, vx, vy] sampled at ``trajectory_t``,
                 the collision-free references of section VI (None: the planner sends none,
                 and a follower makes its own from ``target``; a row of NaN: none for that
                 pursuer, e.g. one held after a capture)
    trajectory_t : optional (K,) sample times of ``trajectory`` [s]
    """

    target: np.ndarray
    t0: np.ndarray
    track_id: np.ndarray
    trajectory: np.ndarray | None = None
    trajectory_t: np.ndarray | None = None

    @staticmethod
    def hold(pursuers: np.ndarray, t: float) -> References:
        """Every pursuer brought to rest where it is: the reference of an unassigned pursuer."""
        target = np.hstack([pursuers[:, :2], np.zeros((len(pursuers), 2))])
        n = len(pursuers)
        return References(target=target, t0=np.full(n, float(t)), track_id=np.full(n, -1))


def sample_trajectory(trajectory: np.ndarray, times: np.ndarray, at: np.ndarray) -> np.ndarray:
    """States (P, len(at), 4) of sampled trajectories (P, K, 4) at ``times`` (K,, uniform) interpolated
    linearly at ``at`` [s], continued at constant velocity past the last sample."""
    h = times[1] - times[0] if len(times) > 1 else 1.0
    x = np.clip((np.asarray(at) - times[0]) / h, 0.0, None)
    k = np.minimum(np.floor(x).astype(int), len(times) - 1)
    nxt = np.minimum(k + 1, len(times) - 1)
    frac = (x - k)[None, :, None]
    inside = trajectory[:, k] + np.where(nxt == k, 0.0, 1.0)[None, :, None] * frac * (trajectory[:, nxt] - trajectory[:, k])
    beyond = np.maximum(np.asarray(at) - times[-1], 0.0)[None, :, None]
    last = trajectory[:, -1]
    extrapolated = np.concatenate([last[:, None, :2] + beyond * last[:, None, 2:],
                                   np.broadcast_to(last[:, None, 2:], (len(last), len(x), 2))], axis=-1)
    return np.where((np.asarray(at) > times[-1])[None, :, None], extrapolated, inside)


def shared_tracks(t: float, tracks: list[Track], assignment: np.ndarray):
    """The groups of two or more pursuers sent after one track, for the coordinated planners: yields
    ``(group, track, position)``, the pursuers' indices, the track and its position [m] (2,)
    predicted to ``t``."""
    for j in np.unique(assignment[assignment >= 0]):
        group = np.flatnonzero(assignment == j)
        if len(group) >= 2:
            track = tracks[j]
            yield group, track, track.state[:2] + (t - track.t) * track.state[2:]


class Planner(Protocol):
    """Turns the base station's assignment into references (section VI)."""

    def plan(self, t: float, pursuers: np.ndarray, tracks: list[Track], assignment: np.ndarray,
             idle: np.ndarray | None = None) -> References:
        """``pursuers`` (P, 4); ``assignment`` (P,) index into ``tracks`` or -1; ``idle`` optional (P, 2)
        point [m] where each pursuer without a track is to wait at rest (a stand-by point of
        :mod:`pegsn.assignment.policies`; NaN or None: where it is)."""
        ...
