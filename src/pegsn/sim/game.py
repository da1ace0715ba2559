"""The game: truth, network, base station and pursuers, each on its own clock, in one loop.

:class:`Game` owns the loop's state and plays it a control step at a time: physics and the
pursuers' followers tick every ``sim.dt_s``; sensing, transport slots and the base station
tick every ``sim.scan_period_s``. Reports reach the base station through a
:class:`~pegsn.sim.link.ReportChannel` once their arrival time has come; references reach the
pursuers through a :class:`~pegsn.sim.link.CommandLink`. Observers (the recorder of the
history, progress bars) are told of every scan and step. :func:`run` is the loop over a game.

Randomness comes from one ``SeedSequence`` per game, spawned per component, so two games that
differ only in one layer's algorithm see the same network, the same evader paths and the same
pursuer starts.
"""

from __future__ import annotations

import copy
import time
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from typing import Any, Protocol

import numpy as np

from pegsn.assignment import criterion, helpers
from pegsn.config import Config
from pegsn.dynamics.rigid_body import make_pursuers
from pegsn.dynamics.evaders import EvaderPopulation
from pegsn.following import make_follower
from pegsn.geometry import cross_pairs, distance, separations
from pegsn.network import SensorNetwork
from pegsn.network.base import Reports
from pegsn.network.onboard import Coverage, OnboardSensors
from pegsn.numba_cache import kernels_of, load
from pegsn.planning import make_planner
from pegsn.planning.base import References
from pegsn.registry import entry, load_plugins
from pegsn.search import Searcher
from pegsn.sim.base_station import BaseStation
from pegsn.sim.link import CommandLink, ReportChannel
from pegsn.sim.result import GameResult, History
from pegsn.tracking import make_tracker
from pegsn.tracking.base import Track
from pegsn.tracking.metrics import gospa

STREAMS = ("deployment", "evaders", "evader_motion", "sensing", "pursuers", "link", "onboard")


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


def modelled_speed_ratio(config: Config) -> float:
    """The evaders' speed over the pursuers' that the base station plans with (Apollonius circles):
    ``evaders.speed_ratio``, else the smart evaders' bound over ``pursuers.max_speed``, else 1."""
    if config.evaders.speed_ratio is not None:
        return config.evaders.speed_ratio
    if config.pursuers.max_speed is not None and config.evaders.model in ("smart", "escape"):
        return config.evaders.max_speed / config.pursuers.max_speed
    return 1.0


def captures_at(pursuers: np.ndarray, evaders: np.ndarray, radius: float, speed: float) -> list[tuple[int, int]]:
    """Capture rule: (pursuer, evader) pairs with |dp| <= radius and |dv| <= speed together.

    pursuers (P, 4), evaders (E, 4). Each evader goes to the nearest qualifying pursuer and
    each pursuer collects at most one evader per step: the qualifying pairs are taken nearest
    first (ties in (pursuer, evader) order), skipping a pair whose pursuer or evader is taken.
    Only the pairs within the radius are looked at (a k-d tree): O((P + E) log(P + E)).
    """
    i, j, dp = cross_pairs(pursuers[:, :2], evaders[:, :2], radius)
    if len(i) == 0:  # most steps: nobody within the radius
        return []
    slow = distance(pursuers[i, 2:], evaders[j, 2:]) <= speed
    i, j, dp = i[slow], j[slow], dp[slow]
    pairs: list[tuple[int, int]] = []
    free_pursuer, free_evader = np.ones(len(pursuers), dtype=bool), np.ones(len(evaders), dtype=bool)
    for k in np.lexsort((j, i, dp)):
        if free_pursuer[i[k]] and free_evader[j[k]]:
            pairs.append((int(i[k]), int(j[k])))
            free_pursuer[i[k]] = free_evader[j[k]] = False
    return pairs


class SafetyCounter:
    """The safety metrics of a run, step by step: the smallest pursuer separation [m] and the collisions
    (a pair entering the ``safe_distance`` ball, epsilon of section VI; counted once per entry).

    Per step the pairs inside the ball and the nearest pair (:func:`~pegsn.geometry.separations`): O(P log P)."""

    def __init__(self, safe_distance: float) -> None:
        self.safe_distance = safe_distance
        self.min_separation = np.inf
        self.collisions = 0
        self._close: set[tuple[int, int]] = set()

    def step(self, pursuers: np.ndarray) -> None:
        """``pursuers`` (P, >= 2): positions first."""
        pairs, gap, nearest = separations(pursuers[:, :2], self.safe_distance)
        self.min_separation = min(self.min_separation, nearest)
        close = set(map(tuple, pairs[gap < self.safe_distance].tolist()))
        self.collisions += len(close - self._close)
        self._close = close


class Observer(Protocol):
    """Told of every scan (after the base station has sent its references) and of every control
    step (after the pursuers and evaders moved and captures were made) of a :class:`Game`."""

    def scan(self, game: Game) -> None: ...

    def step(self, game: Game) -> None: ...


class Recorder(SafetyCounter):
    """Observes a game: its per-scan history (:class:`~pegsn.sim.result.History`) and, step by step,
    its safety metrics."""

    def __init__(self, safe_distance: float, gospa_c: float, gospa_p: float) -> None:
        super().__init__(safe_distance)
        self.gospa_c, self.gospa_p = gospa_c, gospa_p
        self.rows: dict[str, list] = {key: [] for key in ("t", "evader", "pursuer", "assignment", "reference", "gospa")}
        self.tracks: list[tuple[int, int, np.ndarray, np.ndarray]] = []
        self.reports: list[Reports] = []

    def scan(self, game: Game) -> None:
        t, evaders, pursuers = game.t, game.evaders.state, game.pursuers.state
        alive, references, tracks = game.evaders.alive(t), game.station.references, game.station.tracks
        scan = len(self.rows["t"])
        self.reports.append(game.delivered)
        self.rows["t"].append(t)
        self.rows["evader"].append(np.where(alive[:, None], evaders[:, :2], np.nan))
        self.rows["pursuer"].append(pursuers[:, :2].copy())
        self.rows["assignment"].append(references.track_id.copy())
        self.rows["reference"].append(references.target[:, :2] + (t - references.t0)[:, None] * references.target[:, 2:])
        estimates = np.array([track.state + (t - track.t) * np.r_[track.state[2:], 0, 0]
                              for track in tracks]).reshape(-1, 4)
        for track, state in zip(tracks, estimates):
            self.tracks.append((scan, track.track_id, state, track.covariance[:2, :2]))
        self.rows["gospa"].append(gospa(evaders[alive, :2], estimates[:, :2], c=self.gospa_c, p=self.gospa_p)["distance"])

    def step(self, game: Game) -> None:
        SafetyCounter.step(self, game.pursuers.state)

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


@dataclass(frozen=True, kw_only=True)
class Observation:
    """What the base station knows at ``t``: never the truth.

    tracks : its current confirmed tracks (state, covariance, time of the estimate, age)
    pursuers : (P, 4) each pursuer's own state [x, y, vx, vy], as it reports it
    energy_left : (P,) each pursuer's energy budget left (eq. 9; the rigid body's in N^2 s)
    assignment : (P,) the track id each pursuer is flying after, -1 for none
    references : what each pursuer flies now (the newest reference that reached it)
    """

    t: float
    tracks: list[Track]
    pursuers: np.ndarray
    energy_left: np.ndarray
    assignment: np.ndarray
    references: References


@dataclass(frozen=True, kw_only=True)
class Truth:
    """The evaders' real states at ``t``, for metrics and oracles (never the base station's input).

    evaders : (E, 4) [x, y, vx, vy] of every evader of the game (born or not); alive : (E,) bool;
    captured_at : (E,) capture time [s], NaN while free.
    """

    t: float
    evaders: np.ndarray
    alive: np.ndarray
    captured_at: np.ndarray


#: The layers a game is built from, by keyword: each takes an instance in place of the one the
#: configuration names (for ``assignment`` the function ``cost (P, E) -> (rows, cols)``).
LAYERS = ("tracking", "assignment", "planning", "following")


def name_of(part: Any) -> str:
    """The name a part given as an instance is recorded under: its function's or its class's."""
    target = getattr(part, "func", part)  # a functools.partial records its function
    return getattr(target, "__name__", type(part).__name__)


class Game:
    """One game of ``config``, stepped by its caller.

    ``Game(config, tracking=..., assignment=..., planning=..., following=...)`` plays with the given
    instances in place of the ones the configuration names; each is copied afresh at every
    :meth:`reset`, so a game restarts from the same parts. ``observers`` are told of every scan and
    control step (:class:`Observer`); the game's own :class:`Recorder` is always the first.

    Like a live base station, :meth:`reset` loads the compiled kernels its parts call (their modules'
    ``KERNELS``) from numba's cache as it builds them, before the first scan: ``kernel_load_s``, which
    the game's clock ``wall_time_s`` (reset to result) leaves out; numba would otherwise load each at
    its first call, inside the game.

    >>> game = Game(config); game.reset(seed=3)
    >>> while not game.done: game.step_scan()
    >>> game.result().summary()
    """

    def __init__(self, config: Config, *, observers: Iterable[Observer] = (), **layers: Any) -> None:
        unknown = sorted(set(layers) - set(LAYERS))
        if unknown:
            raise TypeError(f"Game: unknown layer {unknown[0]!r}; the layers are {', '.join(LAYERS)}")
        self.config = config
        self.layers = layers
        self.observers = list(observers)
        self.reset()

    def reset(self, seed: int | None = None) -> Observation:
        """Start the game afresh (at ``seed`` if given, else ``config.sim.seed``); return the first view."""
        if seed is not None:
            self.config = self.config.model_copy(update={"sim": self.config.sim.model_copy(update={"seed": seed})})
        config = self.config
        load_plugins(config.sim.plugins)  # a sweep's worker gets the configuration, not the registrations
        self._started = time.perf_counter()
        self.methods = {"evaders": config.evaders.model, "control": config.control.method}
        self.rngs = component_rngs(config.sim.seed)
        mode = config.sensing.mode  # who senses: the network, the pursuers on board, or both
        self.network = SensorNetwork.from_config(config, self.rngs["deployment"]) if mode != "onboard" else None
        self.onboard = OnboardSensors.from_config(config) if mode != "network" else None
        self.evaders = EvaderPopulation.sample(config, self.rngs["evaders"])
        self.pursuers = make_pursuers(config, pursuer_starts(config, self.rngs["pursuers"]), self.rngs["pursuers"])
        assigner = self._part("assignment", lambda c: entry("assignment", c.assignment.method).obj)
        self.station = BaseStation(
            tracker=self._part("tracking", lambda c: make_tracker(
                c, self.network.supernode_position if self.network is not None else None)),
            assigner=assigner,
            planner=self._part("planning", make_planner),
            u_max=config.pursuers.u_max,
            retire_s=(config.tracking.max_misses + 1) * config.sim.scan_period_s,
            criterion=criterion(assigner),
            hysteresis_s=config.assignment.hysteresis_s,
            shortage=config.assignment.shortage,
            surplus=config.assignment.surplus,
            region=(config.region.width, config.region.height),
            helpers=helpers(assigner),
            speed_ratio=modelled_speed_ratio(config),
            searcher=Searcher.from_config(config, self.network) if config.search.method != "none" else None,
        )
        self.follower = self._part("following", make_follower)
        parts = (self.station.tracker, assigner, self.station.planner, self.follower, self.pursuers)
        self.kernel_load_s = load(kernel for part in parts for kernel in kernels_of(part))
        self._started += self.kernel_load_s  # the game's clock leaves the loading out: it is reported apart
        self.link = CommandLink(held=References.hold(self.pursuers.state, 0.0), p_loss=config.link.p_loss,
                                delay_s=config.link.delay_s, rng=self.rngs["link"])
        self.uplink = ReportChannel()
        self.coverage = ReportChannel(in_flight=Coverage.empty())  # where the pursuers' scans looked
        self.delivered = Reports.empty()
        self.recorder = Recorder(config.pursuers.safe_distance, config.tracking.gospa_c, config.tracking.gospa_p)
        self.captures: list[tuple[float, int, int]] = []
        self.k = 0
        self._n_steps = int(np.ceil(config.sim.duration_s / config.sim.dt_s - 1e-9))
        return self.observe()

    def _part(self, layer: str, build: Callable[[Config], Any]) -> Any:
        """The layer's part: a fresh copy of the instance given, else the one the configuration names;
        ``methods`` records the name used (the configured method, or the instance's name)."""
        given = self.layers.get(layer)
        if given is None:
            self.methods[layer] = getattr(self.config, layer).method
            return build(self.config)
        self.methods[layer] = name_of(given)
        return copy.deepcopy(given)

    @property
    def t(self) -> float:
        """The game's time [s]: the start of the next control step."""
        return self.k * self.config.sim.dt_s

    @property
    def scan_due(self) -> bool:
        """True when the next :meth:`step` begins with a scan."""
        return self.k % self.config.sim.steps_per_scan == 0

    @property
    def done(self) -> bool:
        """The horizon ``sim.duration_s`` is reached, or no evader is alive or still to be born (after the
        first scan, which is always played)."""
        return self.k >= self._n_steps or (self.k > 0 and self.evaders.finished(self.t))

    def step(self, u: np.ndarray | None = None, evader_u: np.ndarray | None = None) -> None:
        """Play one control step, with the scan first when one is due.

        ``u`` : optional (P, 2) accelerations [m/s^2] that replace the followers' where they are finite
        (an outside controller flying some pursuers); the others fly their follower.
        ``evader_u`` : optional (E, 2) accelerations of the evaders flown from outside where finite
        (:meth:`pegsn.dynamics.evaders.EvaderPopulation.advance`); the others move by their model.
        """
        if self.done:
            raise RuntimeError("Game.step: the game is over; reset() it")
        t, dt = self.t, self.config.sim.dt_s
        if self.scan_due:
            self._scan(t)
        references = self.link.receive(t)
        seen = self.pursuers.state[:, :2].copy()  # what the evaders see at t, before anyone moves
        if u is None or not np.isfinite(u).all():
            command = self.follower.control(t, self.pursuers.state, references)
            u = command if u is None else np.where(np.isfinite(u), u, command)
        self.pursuers.apply(u, dt)
        self.evaders.advance(t, dt, seen, evader_u)
        self.k += 1
        self._capture(t + dt)
        for observer in (self.recorder, *self.observers):
            observer.step(self)

    def step_scan(self) -> None:
        """Play control steps up to the next scan, or to the end of the game."""
        self.step()
        while not self.done and not self.scan_due:
            self.step()

    def _scan(self, t: float) -> None:
        """Sense, deliver what has arrived, and let the base station send its references (Fig. 3)."""
        alive = self.evaders.alive(t)
        self.evaders.new_scan(self.rngs["evader_motion"])
        if self.network is not None:
            self.uplink.send(self.network.scan(t, self.evaders.state[alive, :2], self.rngs["sensing"]))
        if self.onboard is not None:
            seen, covered = self.onboard.scan(t, self.evaders.state[alive, :2], self.pursuers.state[:, :2],
                                              self.rngs["onboard"])
            self.uplink.send(seen)
            self.coverage.send(covered)
        self.delivered = self.uplink.receive(t)
        self.link.send(t, self.station.update(t, self.delivered, self.pursuers.state, self.coverage.receive(t)))
        for observer in (self.recorder, *self.observers):
            observer.scan(self)

    def _capture(self, t: float) -> None:
        """Apply the capture rule at ``t``: the evader is collected, its track retired, its pursuer held."""
        alive = np.flatnonzero(self.evaders.alive(t))
        cfg = self.config.pursuers
        for i, j in captures_at(self.pursuers.state, self.evaders.state[alive], cfg.capture_radius, cfg.capture_speed):
            self.evaders.capture(alive[j], t)
            self.captures.append((round(t, 9), i, int(alive[j])))
            self.station.retire(int(self.link.held.track_id[i]), t)
            self.link.hold(i, self.pursuers.state[i], t)

    def observe(self) -> Observation:
        """What the base station knows now (never the truth)."""
        held = self.link.held
        return Observation(t=self.t, tracks=list(self.station.tracks), pursuers=self.pursuers.state.copy(),
                           energy_left=self.pursuers.energy_budget - self.pursuers.energy_used,
                           assignment=held.track_id.copy(), references=held)

    def truth(self) -> Truth:
        """The evaders' real states now."""
        return Truth(t=self.t, evaders=self.evaders.state.copy(), alive=self.evaders.alive(self.t),
                     captured_at=self.evaders.captured_at.copy())

    def result(self) -> GameResult:
        """The game's :class:`~pegsn.sim.result.GameResult` so far (its duration: the time played)."""
        t = self.t
        diagnostics = self.station.diagnostics()
        self.recorder.finish(round(t, 9), self.evaders.state, self.evaders.alive(t), self.pursuers.state)
        return GameResult(
            seed=self.config.sim.seed,
            evaders=int(np.count_nonzero(self.evaders.t_birth <= t)),
            captures=list(self.captures),
            energy_used=self.pursuers.energy_used.copy(),
            min_separation=self.recorder.min_separation,
            collisions=self.recorder.collisions,
            duration_s=round(t, 9),
            wall_time_s=time.perf_counter() - self._started,
            kernel_load_s=self.kernel_load_s,
            dropped_reports=diagnostics.get("dropped_reports", 0),
            reassignments=diagnostics.get("reassignments", 0),
            nodes=self.network.nodes if self.network is not None else np.zeros((0, 2)),
            supernodes=self.network.supernode_index if self.network is not None else np.zeros(0, dtype=int),
            history=self.recorder.history(len(self.evaders), len(self.pursuers.state)),
            methods={layer: self.methods[layer] for layer in (*LAYERS, "control", "evaders")},
        )


@dataclass
class _OnScan:
    """An observer that calls ``callback(game)`` at every scan."""

    callback: Callable[[Game], None]

    def scan(self, game: Game) -> None:
        self.callback(game)

    def step(self, game: Game) -> None:
        pass


def run(config: Config, on_scan: Callable[[Game], None] | None = None, **layers: Any) -> GameResult:
    """Play one game of ``config`` to its end and return its result; ``on_scan(game)`` is called at every
    scan (progress, inspection). ``layers`` as for :class:`Game`."""
    game = Game(config, observers=[_OnScan(on_scan)] if on_scan is not None else [], **layers)
    while not game.done:
        game.step()
    return game.result()
