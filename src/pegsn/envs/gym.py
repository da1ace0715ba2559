"""The game as a Gymnasium ``Env``: pursuer 0 learns, the others fly the paper's stack.

Observation, action and reward are pursuer 0's of :mod:`pegsn.envs.parallel`; the other pursuers
fly their followers as in :func:`pegsn.sim.run`. An episode ends when no evader is left
(terminated) or at ``sim.duration_s`` (truncated).
"""

from __future__ import annotations

from typing import Any

import gymnasium

from pegsn.config import Config
from pegsn.envs.parallel import PursuitEnv


class SinglePursuerEnv(gymnasium.Env):
    metadata = {"render_modes": []}

    def __init__(self, config: Config | str | None = None, **overrides: Any) -> None:
        self.env = PursuitEnv(config, **overrides)
        self.agent = self.env.possible_agents[0]
        self.observation_space = self.env.observation_space(self.agent)
        self.action_space = self.env.action_space(self.agent)

    def reset(self, *, seed: int | None = None, options: dict | None = None):
        super().reset(seed=seed)
        observations, infos = self.env.reset(seed=seed, options=options)
        return observations[self.agent], infos[self.agent]

    def step(self, action):
        observations, rewards, terminations, truncations, infos = self.env.step({self.agent: action})
        return (observations[self.agent], rewards[self.agent], terminations[self.agent],
                truncations[self.agent], infos[self.agent])
