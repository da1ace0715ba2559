"""The base station of Fig. 3: tracking -> time-to-capture matrix -> assignment -> planning.

It sees only what the network delivered and what the pursuers report of themselves
(their own states, and which of them made a capture); never the evaders' truth.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass, field

import numpy as np

from pegsn.assignment import COST_MATRICES
from pegsn.assignment.dynamic import OBJECTIVES, AssignmentKeeper
from pegsn.assignment.policies import double_up, nearest_evaders, send_to_standby, standby_points
from pegsn.network.base import Reports
from pegsn.network.onboard import Coverage
from pegsn.planning.base import Planner, References
from pegsn.search import Searcher
from pegsn.tracking.base import Track, Tracker

Assigner = Callable[[np.ndarray], tuple[np.ndarray, np.ndarray]]


@dataclass
class BaseStation:
    """Runs once per scan.

    ``retired`` maps the id of a track whose evader a pursuer collected to the time until
    which it is ignored (``retire_s`` after the capture): long enough for the tracker to
    delete a track that no longer gets reports. A track that outlives it is still being
    fed by something (a second evader that shared it), so it is chased again.

    Assignment (section V.B): ``criterion`` names the cost matrix (``time`` or ``energy``),
    ``hysteresis_s`` the margin of :class:`~pegsn.assignment.dynamic.AssignmentKeeper` (None:
    re-solve every scan), ``shortage`` and ``surplus`` the policies of
    :mod:`pegsn.assignment.policies` for unequal numbers (``region`` (width, height) [m] places the
    stand-by points). ``keeper.log`` lists every change of assignment with its reason.

    Several pursuers per evader (``helpers``, :func:`pegsn.assignment.helpers`): after the one-to-one
    assignment, ``helpers(evaders (E, 2), pursuers (P, 4), assignment, ratio, cost)`` sends the
    pursuers left over where they help, ``ratio`` the evaders' speed over the pursuers' as the
    station models it. Search (``searcher``, :class:`pegsn.search.Searcher`): the map of undetected
    evaders is updated every scan with what arrived (``coverage``), and while fewer evaders are known
    (tracks plus captures) than expected, the pursuers without a track go where it says.
    """

    tracker: Tracker
    assigner: Assigner
    planner: Planner
    u_max: float
    retire_s: float
    retired: dict[int, float] = field(default_factory=dict)
    tracks: list[Track] = field(default_factory=list)
    references: References | None = None
    criterion: str = "time"
    hysteresis_s: float | None = None
    shortage: str = "subset"
    surplus: str = "hold"
    region: tuple[float, float] = (100.0, 100.0)
    keeper: AssignmentKeeper | None = None
    helpers: Callable | None = None
    speed_ratio: float = 1.0
    searcher: Searcher | None = None
    captured: int = 0
    _standby_points: dict = field(default_factory=dict, repr=False)

    def __post_init__(self) -> None:
        if self.keeper is None:
            self.keeper = AssignmentKeeper(self.assigner, self.hysteresis_s, OBJECTIVES[self.criterion])

    def update(self, t: float, reports: Reports, pursuers: np.ndarray, coverage: Coverage | None = None) -> References:
        """Digest the reports (and on-board ``coverage``) that arrived by ``t`` and send each pursuer
        (P, 4) its reference."""
        self.retired = {track_id: until for track_id, until in self.retired.items() if until > t}
        self.tracks = [track for track in self.tracker.update(t, reports) if track.track_id not in self.retired]
        assignment = self._assign(t, pursuers)
        idle = self._standby(pursuers, assignment)
        if self.searcher is not None:
            self.searcher.update(t, coverage if coverage is not None else Coverage.empty(), first=self.references is None)
            searching = self.searcher.points(t, pursuers, assignment < 0, len(self.tracks) + self.captured)
            idle = searching if searching is not None else idle
        self.references = self.planner.plan(t, pursuers, self.tracks, assignment, idle)
        return self.references

    def _assign(self, t: float, pursuers: np.ndarray) -> np.ndarray:
        """(P,) index into ``self.tracks`` or -1: the kept or re-solved assignment, the shortage
        and surplus policies applied."""
        n_p, n_e = len(pursuers), len(self.tracks)
        if n_p == 0:
            return np.full(0, -1)
        states = np.array([track.state for track in self.tracks]).reshape(-1, 4)
        times = np.array([track.t for track in self.tracks])
        track_ids = np.array([track.track_id for track in self.tracks], dtype=int)
        cost = COST_MATRICES[self.criterion](pursuers, states, times, t, self.u_max)
        eligible = cost
        if self.shortage == "nearest" and n_p < n_e:  # the others are still tracks, just not to be chased yet
            eligible = np.full_like(cost, np.inf)
            nearest = nearest_evaders(cost, n_p)
            eligible[:, nearest] = cost[:, nearest]
        assignment = self.keeper.step(t, eligible, track_ids)
        if self.helpers is not None:
            now = states[:, :2] + (t - times)[:, None] * states[:, 2:]
            assignment = self.helpers(now, pursuers, assignment, self.speed_ratio, cost)
        if self.surplus == "double":
            assignment = double_up(cost, assignment)
        return assignment

    def _standby(self, pursuers: np.ndarray, assignment: np.ndarray) -> np.ndarray | None:
        """(P, 2) the stand-by point of each pursuer left without a track under ``surplus = "standby"``
        (NaN for the others), planned like any other target; None under the other policies."""
        idle = np.flatnonzero(assignment < 0)
        if self.surplus != "standby" or len(idle) == 0:
            return None
        key = (len(idle), *self.region, self.u_max)
        if key not in self._standby_points:
            self._standby_points[key] = standby_points(*key)
        points = self._standby_points[key]
        standby = np.full((len(pursuers), 2), np.nan)
        standby[idle] = points[send_to_standby(pursuers[idle], points, self.u_max)]
        return standby

    def diagnostics(self) -> dict[str, int]:
        """The tracker's counters (:meth:`~pegsn.tracking.base.Tracker.diagnostics`) and ``reassignments``,
        the pursuers switched off a still-tracked evader (:class:`~pegsn.assignment.dynamic.AssignmentKeeper`)."""
        return {**self.tracker.diagnostics(), "reassignments": self.keeper.reassignments}

    def retire(self, track_id: int, t: float) -> None:
        """A pursuer reports that it collected the evader of track ``track_id`` (-1: none) at ``t``."""
        self.captured += 1
        if track_id >= 0:
            self.retired[track_id] = t + self.retire_s
        self.keeper.release(t, track_id)
