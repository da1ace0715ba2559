"""The game loop: truth, network, base station and pursuers, each on its own clock.

Physics and the pursuers' followers tick every ``sim.dt_s``; sensing, transport slots
and the base station tick every ``sim.scan_period_s``. Reports reach the base station
only once their arrival time has come. Randomness comes from one ``SeedSequence`` per
game, spawned per component, so two games that differ only in one layer's algorithm
see the same network, the same evader paths and the same pursuer starts.
"""

from __future__ import annotations

import time
from collections.abc import Callable

import numpy as np
from scipy.spatial.distance import pdist

from pegsn.assignment import ASSIGNERS, CRITERIA
from pegsn.config import Config
from pegsn.dynamics.rigid_body import make_pursuers
from pegsn.dynamics.evaders import EvaderPopulation
from pegsn.following import make_follower
from pegsn.network import SensorNetwork
from pegsn.network.base import Reports
from pegsn.planning import make_planner
from pegsn.planning.base import References
from pegsn.sim.base_station import BaseStation
from pegsn.sim.link import CommandLink
from pegsn.sim.result import GameResult, History
from pegsn.tracking import make_tracker
from pegsn.tracking.metrics import gospa

STREAMS = ("deployment", "evaders", "evader_motion", "sensing", "pursuers", "link")


def component_rngs(seed: int) -> dict[str, np.random.Generator]:
    """One independent generator per component, spawned from the game's seed."""
    children = np.random.SeedSequence(seed).spawn(len(STREAMS))
    return {name: np.random.default_rng(child) for name, child in zip(STREAMS, children)}


def pursuer_starts(config: Config, rng: np.random.Generator) -> np.ndarray:
    """(P, 4) initial states at rest: evenly along the bottom edge, or uniform over the region."""
    n, region = config.pursuers.count, config.region
    if config.pursuers.start == "edge":
        position = np.column_stack([(np.arange(n) + 0.5) * region.width / max(n, 1), np.zeros(n)])
    else:
        position = rng.uniform([0.0, 0.0], [region.width, region.height], size=(n, 2))
    return np.hstack([position, np.zeros((n, 2))])


def captures_at(pursuers: np.ndarray, evaders: np.ndarray, radius: float, speed: float) -> list[tuple[int, int]]:
    """Capture rule: (pursuer, evader) pairs with |dp| <= radius and |dv| <= speed together.

    pursuers (P, 4), evaders (E, 4). Each evader goes to the nearest qualifying pursuer and
    each pursuer collects at most one evader per step.
    """
    dp = np.linalg.norm(pursuers[:, None, :2] - evaders[None, :, :2], axis=-1)
    dv = np.linalg.norm(pursuers[:, None, 2:] - evaders[None, :, 2:], axis=-1)
    distance = np.where((dp <= radius) & (dv <= speed), dp, np.inf)
    pairs: list[tuple[int, int]] = []
    while np.isfinite(distance).any():
        i, j = np.unravel_index(np.argmin(distance), distance.shape)
        pairs.append((int(i), int(j)))
        distance[i, :] = np.inf
        distance[:, j] = np.inf
    return pairs


class SafetyCounter:
    """The safety metrics of a run, step by step: the smallest pursuer separation [m] and the collisions
    (a pair entering the ``safe_distance`` ball, epsilon of section VI; counted once per entry)."""

    def __init__(self, n_pursuers: int, safe_distance: float) -> None:
        self.safe_distance = safe_distance
        self.min_separation = np.inf
        self.collisions = 0
        self._close = np.zeros(n_pursuers * (n_pursuers - 1) // 2, dtype=bool)

    def step(self, pursuers: np.ndarray) -> None:
        """``pursuers`` (P, >= 2): positions first."""
        if len(self._close) == 0:
            return
        distance = pdist(pursuers[:, :2])
        self.min_separation = min(self.min_separation, float(distance.min()))
        close = distance < self.safe_distance
        self.collisions += int(np.count_nonzero(close & ~self._close))
        self._close = close


class _Recorder(SafetyCounter):
    """Collects the per-scan history and the safety metrics of a game as it runs."""

    def __init__(self, n_pursuers: int, safe_distance: float) -> None:
        super().__init__(n_pursuers, safe_distance)
        self.rows: dict[str, list] = {key: [] for key in ("t", "evader", "pursuer", "assignment", "reference", "gospa")}
        self.tracks: list[tuple[int, int, np.ndarray, np.ndarray]] = []
        self.reports: list[Reports] = []

    def scan(self, t, evaders, alive, pursuers, station, references, c, p) -> None:
        scan = len(self.rows["t"])
        self.rows["t"].append(t)
        self.rows["evader"].append(np.where(alive[:, None], evaders[:, :2], np.nan))
        self.rows["pursuer"].append(pursuers[:, :2].copy())
        self.rows["assignment"].append(references.track_id.copy())
        self.rows["reference"].append(references.target[:, :2] + (t - references.t0)[:, None] * references.target[:, 2:])
        estimates = np.array([track.state + (t - track.t) * np.r_[track.state[2:], 0, 0]
                              for track in station.tracks]).reshape(-1, 4)
        for track, state in zip(station.tracks, estimates):
            self.tracks.append((scan, track.track_id, state, track.covariance[:2, :2]))
        self.rows["gospa"].append(gospa(evaders[alive, :2], estimates[:, :2], c=c, p=p)["distance"])

    def finish(self, t, evaders, alive, pursuers) -> None:
        """The game's last instant (its end time), drawn as the final frame of every time view."""
        self.end = (t, np.where(alive[:, None], evaders[:, :2], np.nan), pursuers[:, :2].copy())

    def history(self, n_evaders: int, n_pursuers: int) -> History:
        end_t, end_evaders, end_pursuers = self.end
        reports = Reports.concatenate(self.reports)
        scans = len(self.rows["t"])
        return History(
            t=np.array(self.rows["t"]),
            evader_position=np.array(self.rows["evader"]).reshape(scans, n_evaders, 2),
            pursuer_position=np.array(self.rows["pursuer"]).reshape(scans, n_pursuers, 2),
            assignment=np.array(self.rows["assignment"]).reshape(scans, n_pursuers),
            reference_position=np.array(self.rows["reference"]).reshape(scans, n_pursuers, 2),
            track_scan=np.array([row[0] for row in self.tracks], dtype=int),
            track_id=np.array([row[1] for row in self.tracks], dtype=int),
            track_state=np.array([row[2] for row in self.tracks]).reshape(-1, 4),
            track_covariance=np.array([row[3] for row in self.tracks]).reshape(-1, 2, 2),
            report_t=reports.t_arrival,
            report_position=reports.position,
            report_false=reports.false_alarm,
            gospa=np.array(self.rows["gospa"]),
            end_t=end_t,
            end_evader_position=end_evaders.reshape(n_evaders, 2),
            end_pursuer_position=end_pursuers.reshape(n_pursuers, 2),
        )


def run(config: Config, on_scan: Callable[[float], None] | None = None) -> GameResult:
    """Play one game of ``config`` and return its result; ``on_scan(t)`` reports progress."""
    started = time.perf_counter()
    rngs = component_rngs(config.sim.seed)
    network = SensorNetwork.from_config(config, rngs["deployment"])
    evaders = EvaderPopulation.sample(config, rngs["evaders"])
    pursuers = make_pursuers(config, pursuer_starts(config, rngs["pursuers"]), rngs["pursuers"])
    station = BaseStation(
        tracker=make_tracker(config),
        assigner=ASSIGNERS[config.assignment.method],
        planner=make_planner(config),
        u_max=config.pursuers.u_max,
        retire_s=(config.tracking.max_misses + 1) * config.sim.scan_period_s,
        criterion=CRITERIA[config.assignment.method],
        hysteresis_s=config.assignment.hysteresis_s,
        shortage=config.assignment.shortage,
        surplus=config.assignment.surplus,
        region=(config.region.width, config.region.height),
    )
    follower = make_follower(config)
    link = CommandLink(held=References.hold(pursuers.state, 0.0), p_loss=config.link.p_loss,
                       delay_s=config.link.delay_s, rng=rngs["link"])
    recorder = _Recorder(len(pursuers.state), config.pursuers.safe_distance)
    in_flight = Reports.empty()
    captures: list[tuple[float, int, int]] = []

    dt, steps_per_scan = config.sim.dt_s, config.sim.steps_per_scan
    n_steps = int(np.ceil(config.sim.duration_s / dt - 1e-9))
    t = 0.0
    for k in range(n_steps):
        t = k * dt
        if k and evaders.finished(t):  # the first scan is always recorded
            break
        if k % steps_per_scan == 0:
            alive = evaders.alive(t)
            evaders.new_scan(rngs["evader_motion"])
            sensed = network.scan(t, evaders.state[alive, :2], rngs["sensing"])
            in_flight = Reports.concatenate([in_flight, sensed])
            arrived = in_flight.t_arrival <= t + 1e-9
            delivered, in_flight = in_flight.select(arrived), in_flight.select(~arrived)
            recorder.reports.append(delivered)
            references = station.update(t, delivered, pursuers.state)
            link.send(t, references)
            recorder.scan(t, evaders.state, alive, pursuers.state, station, references,
                          config.tracking.gospa_c, config.tracking.gospa_p)
            if on_scan is not None:
                on_scan(t)
        seen = pursuers.state[:, :2].copy()  # what the evaders see at t, before anyone moves
        pursuers.apply(follower.control(t, pursuers.state, link.receive(t)), dt)
        evaders.advance(t, dt, seen)
        recorder.step(pursuers.state)
        alive = np.flatnonzero(evaders.alive(t + dt))
        for i, j in captures_at(pursuers.state, evaders.state[alive],
                                config.pursuers.capture_radius, config.pursuers.capture_speed):
            evaders.capture(alive[j], t + dt)
            captures.append((round(t + dt, 9), i, int(alive[j])))
            station.retire(int(link.held.track_id[i]), t + dt)
            link.hold(i, pursuers.state[i], t + dt)
    else:
        t = n_steps * dt
    recorder.finish(round(t, 9), evaders.state, evaders.alive(t), pursuers.state)

    return GameResult(
        seed=config.sim.seed,
        evaders=int(np.count_nonzero(evaders.t_birth <= t)),
        captures=captures,
        energy_used=pursuers.energy_used.copy(),
        min_separation=recorder.min_separation,
        collisions=recorder.collisions,
        duration_s=round(t, 9),
        wall_time_s=time.perf_counter() - started,
        dropped_reports=station.tracker.dropped_stale,
        reassignments=station.keeper.reassignments,
        nodes=network.nodes,
        supernodes=network.supernode_index,
        history=recorder.history(len(evaders), len(pursuers.state)),
    )
