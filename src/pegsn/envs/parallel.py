"""The game as a PettingZoo ``ParallelEnv`` whose agents are the pursuers.

One environment step is one control step ``sim.dt_s`` of :meth:`pegsn.sim.Game.step`; the base
station still scans every ``sim.scan_period_s``, so what an agent sees is the network's partial,
delayed, noisy view, refreshed once per scan.

Observation of pursuer i, a float32 vector of ``5 + 7 K``, with K = ``max_tracks`` (default
``evaders.count + 2``) and positions in units of the region's width:

* its own state ``[x, y, vx, vy]`` and the fraction of its energy budget left;
* K track slots ``[x, y, vx, vy, sigma, age, mask]``: the base station's tracks, propagated at
  constant velocity to now, nearest first; ``sigma`` the root of the position covariance's mean
  eigenvalue, ``age`` in scans over 100, ``mask`` 1 for a track and 0 for an empty slot.

Action (``action="acceleration"``): a Box ``[-u_max, u_max]^2``, the abstract input of eq. (7), held
over the step; the agents' accelerations replace their followers' (a pursuer without an action this
step flies its follower).

Reward of pursuer i per step, with the weights ``reward_weights`` (defaults :data:`REWARD_WEIGHTS`):
``capture`` per evader it collects, minus ``time`` per second, minus ``energy`` per unit of eq. (9)
energy it spends, minus ``separation`` per step in which another pursuer is closer than
``pursuers.safe_distance``. All agents terminate together when no evader is left, and are truncated
at ``sim.duration_s``.
"""

from __future__ import annotations

import functools
from typing import Any

import numpy as np
from gymnasium import spaces
from pettingzoo import ParallelEnv
from scipy.spatial.distance import cdist

from pegsn import config as configuration
from pegsn.config import Config
from pegsn.errors import PegsnError
from pegsn.sim.game import Game, Observation

REWARD_WEIGHTS = {"capture": 10.0, "time": 0.1, "energy": 0.01, "separation": 1.0}
TRACK_FIELDS = 7


def make_config(config: Config | str | None, overrides: dict[str, Any]) -> Config:
    """``config`` (a Config, a TOML path or None for the defaults) with ``section__key=value`` overrides."""
    base = config if isinstance(config, Config) else configuration.load(config)
    if not overrides:
        return base
    data = base.model_dump(mode="python")
    for name, value in overrides.items():
        section, _, key = name.partition("__")
        if not key or section not in data:
            raise PegsnError(f"{name}: an override is section__key=value, e.g. evaders__count=3")
        data[section][key] = value
    return configuration.build(data)


def observe(view: Observation, width: float, max_tracks: int, energy_budget: float) -> np.ndarray:
    """(P, 5 + 7 K) float32 observations of every pursuer from the base station's view (see the module)."""
    n = len(view.pursuers)
    own = np.hstack([view.pursuers / [width, width, 1.0, 1.0], (view.energy_left / energy_budget)[:, None]])
    slots = np.zeros((n, max_tracks, TRACK_FIELDS))
    if view.tracks:
        states = np.array([tr.state for tr in view.tracks])
        ages = np.array([tr.t for tr in view.tracks])
        now = states[:, :2] + (view.t - ages)[:, None] * states[:, 2:]
        sigma = np.sqrt([np.trace(tr.covariance[:2, :2]) / 2 for tr in view.tracks])
        rows = np.column_stack([now / width, states[:, 2:], sigma / width,
                                [tr.age / 100.0 for tr in view.tracks], np.ones(len(states))])
        order = np.argsort(cdist(view.pursuers[:, :2], now), axis=1, kind="stable")[:, :max_tracks]
        slots[:, :order.shape[1]] = rows[order]
    return np.hstack([own, slots.reshape(n, -1)]).astype(np.float32)


class PursuitEnv(ParallelEnv):
    """The pursuers of a game as PettingZoo agents ``pursuer_0``, ...; see the module docstring."""

    metadata = {"name": "pegsn_pursuit_v0", "render_modes": []}

    def __init__(self, config: Config | str | None = None, *, agents: str = "pursuers",
                 action: str = "acceleration", max_tracks: int | None = None,
                 reward_weights: dict[str, float] | None = None, **overrides: Any) -> None:
        if agents != "pursuers":
            raise PegsnError(f"agents: only 'pursuers' is offered, got {agents!r}")
        if action != "acceleration":
            raise PegsnError(f"action: only 'acceleration' is offered, got {action!r}")
        unknown = set(reward_weights or {}) - set(REWARD_WEIGHTS)
        if unknown:
            raise PegsnError(f"reward_weights: unknown term {sorted(unknown)[0]!r}; the terms are "
                             f"{', '.join(REWARD_WEIGHTS)}")
        self.config = make_config(config, overrides)
        self.weights = {**REWARD_WEIGHTS, **(reward_weights or {})}
        self.max_tracks = max_tracks if max_tracks is not None else self.config.evaders.count + 2
        self.possible_agents = [f"pursuer_{i}" for i in range(self.config.pursuers.count)]
        self.agents: list[str] = []
        self.game = Game(self.config)
        u = self.config.pursuers.u_max
        self._action_space = spaces.Box(-u, u, (2,), dtype=np.float32)
        size = 5 + TRACK_FIELDS * self.max_tracks
        self._observation_space = spaces.Box(-np.inf, np.inf, (size,), dtype=np.float32)

    @functools.lru_cache(maxsize=None)  # noqa: B019 - PettingZoo asks for the same object every call
    def observation_space(self, agent: str) -> spaces.Box:
        return self._observation_space

    @functools.lru_cache(maxsize=None)  # noqa: B019
    def action_space(self, agent: str) -> spaces.Box:
        return self._action_space

    def reset(self, seed: int | None = None, options: dict | None = None):
        self.game.reset(seed=seed)
        self.agents = list(self.possible_agents)
        return self._observations(), {agent: {} for agent in self.agents}

    def _observations(self) -> dict[str, np.ndarray]:
        rows = observe(self.game.observe(), self.config.region.width, self.max_tracks,
                       float(self.game.pursuers.energy_budget))
        return {agent: rows[int(agent.rsplit("_", 1)[1])] for agent in self.agents}

    def step(self, actions: dict[str, np.ndarray]):
        game, n = self.game, len(self.possible_agents)
        u = np.full((n, 2), np.nan)
        for agent, a in actions.items():
            u[int(agent.rsplit("_", 1)[1])] = np.clip(a, -self.config.pursuers.u_max, self.config.pursuers.u_max)
        energy, captured = game.pursuers.energy_used.copy(), len(game.captures)
        game.step(u)
        reward = -self.weights["time"] * self.config.sim.dt_s - self.weights["energy"] * (
            game.pursuers.energy_used - energy)
        for _, pursuer, _ in game.captures[captured:]:
            reward[pursuer] += self.weights["capture"]
        if n > 1:
            gap = cdist(game.pursuers.state[:, :2], game.pursuers.state[:, :2]) + np.diag(np.full(n, np.inf))
            reward -= self.weights["separation"] * (gap.min(axis=1) < self.config.pursuers.safe_distance)
        ended = game.done
        terminated = ended and game.evaders.finished(game.t)
        observations = self._observations()
        agents = self.agents
        rewards = {agent: float(reward[int(agent.rsplit("_", 1)[1])]) for agent in agents}
        terminations = dict.fromkeys(agents, bool(terminated))
        truncations = dict.fromkeys(agents, bool(ended and not terminated))
        infos = {agent: {} for agent in agents}
        if ended:
            self.agents = []
        return observations, rewards, terminations, truncations, infos

    def state(self) -> np.ndarray:
        """The true state of the game (evaders' and pursuers' states), for centralised critics."""
        truth = self.game.truth()
        return np.hstack([np.where(truth.alive[:, None], truth.evaders, 0.0).ravel(),
                          self.game.pursuers.state.ravel()]).astype(np.float32)
