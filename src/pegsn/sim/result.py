"""What a game returns: its summary metrics and the history that plots and replays read."""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np


@dataclass(frozen=True, kw_only=True)
class History:
    """The game sampled once per scan (S scans, E evaders in all, P pursuers).

    t : (S,) [s]
    evader_position : (S, E, 2), NaN where an evader is not alive
    pursuer_position : (S, P, 2)
    assignment : (S, P) the track id each pursuer is sent after, -1 for none
    reference_position : (S, P, 2) where each pursuer's reference point is at the scan time
    track_scan, track_id : (M,) scan index and identity of each reported track
    track_state : (M, 4) the track's estimate propagated to the scan time
    track_covariance : (M, 2, 2) its position covariance (at the track's own time)
    report_t, report_position, report_false : arrivals at the base station
    gospa : (S,) GOSPA between alive evaders and tracks at each scan
    end_t, end_evader_position (E, 2), end_pursuer_position (P, 2) : the game's last instant
        (its end time, after the last capture), which falls between scans when the game ends
        early; ``None`` when only the scans were recorded. :meth:`with_end` appends it as a row.
    """

    t: np.ndarray
    evader_position: np.ndarray
    pursuer_position: np.ndarray
    assignment: np.ndarray
    reference_position: np.ndarray
    track_scan: np.ndarray
    track_id: np.ndarray
    track_state: np.ndarray
    track_covariance: np.ndarray
    report_t: np.ndarray
    report_position: np.ndarray
    report_false: np.ndarray
    gospa: np.ndarray
    end_t: float | None = None
    end_evader_position: np.ndarray | None = None
    end_pursuer_position: np.ndarray | None = None

    def with_end(self) -> History:
        """The history with the game's last instant as a final row, so that pictures and replays
        end where the game did, with every capture (S + 1 rows; unchanged when the game ended on a
        scan or no end was recorded). The final row keeps the last scan's assignment, references
        and tracks, the tracks predicted to the end time; its GOSPA repeats the last scan's."""
        if self.end_t is None or self.end_t <= self.t[-1] + 1e-9:
            return self
        last = len(self.t) - 1
        mine = self.track_scan == last
        lead = self.end_t - self.t[-1]
        states = self.track_state[mine] + lead * np.c_[self.track_state[mine, 2:], np.zeros((mine.sum(), 2))]
        return replace(
            self,
            t=np.r_[self.t, self.end_t],
            evader_position=np.concatenate([self.evader_position, self.end_evader_position[None]]),
            pursuer_position=np.concatenate([self.pursuer_position, self.end_pursuer_position[None]]),
            assignment=np.concatenate([self.assignment, self.assignment[-1:]]),
            reference_position=np.concatenate([self.reference_position, self.reference_position[-1:]]),
            track_scan=np.r_[self.track_scan, np.full(mine.sum(), last + 1)],
            track_id=np.r_[self.track_id, self.track_id[mine]],
            track_state=np.concatenate([self.track_state, states]),
            track_covariance=np.concatenate([self.track_covariance, self.track_covariance[mine]]),
            gospa=np.r_[self.gospa, self.gospa[-1]],
            end_t=None, end_evader_position=None, end_pursuer_position=None,
        )

    def pursuer_position_at(self, t: float, pursuer: int) -> np.ndarray:
        """(2,) where ``pursuer`` was at ``t`` [s], interpolated linearly between the scans around it
        (held at the ends): where plots and replays mark a capture that fell between scans."""
        path = self.pursuer_position[:, pursuer]
        return np.array([np.interp(t, self.t, path[:, axis]) for axis in range(2)])


#: the summary's timings, which differ from run to run (everything else is fixed by the configuration)
CLOCKS = ("wall_time_s", "kernel_load_s")


@dataclass(frozen=True, kw_only=True)
class GameResult:
    """One game's outcome. ``summary()`` is the JSON of ``pegsn run --json``."""

    seed: int
    evaders: int
    captures: list[tuple[float, int, int]]  # (t, pursuer, evader)
    energy_used: np.ndarray  # (P,)
    min_separation: float
    collisions: int
    duration_s: float
    wall_time_s: float  # the game's own clock, from reset to result, less kernel_load_s
    kernel_load_s: float  # compiled kernels loaded from numba's cache while the layers were built
    dropped_reports: int
    nodes: np.ndarray  # (n, 2)
    supernodes: np.ndarray  # (k,) node indices
    history: History = field(repr=False)
    reassignments: int = 0  # pursuers switched off a still-tracked evader (pegsn.assignment.dynamic)
    methods: dict[str, str] = field(default_factory=dict)  # layer -> the name of the algorithm played

    @property
    def capture_times(self) -> list[float]:
        """When each capture happened [s], in the order they happened."""
        return [t for t, _, _ in self.captures]

    @property
    def captured(self) -> int:
        return len(self.capture_times)

    @property
    def time_to_capture_all(self) -> float | None:
        if self.evaders and self.captured == self.evaders:
            return max(self.capture_times)
        return None

    def summary(self) -> dict:
        gospa = self.history.gospa
        return {
            "seed": self.seed,
            "captured": self.captured,
            "all_captured": self.time_to_capture_all is not None,
            "evaders": self.evaders,
            "time_to_capture_all": self.time_to_capture_all,
            "capture_times": sorted(self.capture_times),
            "energy_used": float(np.sum(self.energy_used)),
            "energy_used_per_pursuer": [float(e) for e in self.energy_used],
            "min_separation": self.min_separation if math.isfinite(self.min_separation) else None,
            "collisions": self.collisions,
            "tracking_gospa_mean": float(np.mean(gospa)) if len(gospa) else None,
            "dropped_reports": self.dropped_reports,
            "reassignments": self.reassignments,
            "duration_s": self.duration_s,
            "wall_time_s": self.wall_time_s,
            "kernel_load_s": self.kernel_load_s,
            **{f"{layer}_method": name for layer, name in self.methods.items()},
        }
