"""The Gymnasium face: gymnasium's own environment checker, and the other pursuers flying the stack."""

import numpy as np
from gymnasium.utils.env_checker import check_env

from pegsn.envs import gym_env

LIGHT = dict(evaders__count=2, pursuers__count=2, sim__duration_s=8.0, tracking__method="gnn",
             planning__method="none", following__method="none")


def test_passes_gymnasium_check_env():
    check_env(gym_env(**LIGHT), skip_render_check=True)


def test_one_pursuer_learns_while_the_others_fly_their_follower():
    env = gym_env(**LIGHT)
    env.reset(seed=1)
    steps, done = 0, False
    while not done:
        _, reward, terminated, truncated, _ = env.step(np.zeros(2, dtype=np.float32))
        done, steps = terminated or truncated, steps + 1
    assert steps == 80 and truncated and env.env.game.pursuers.energy_used[0] == 0.0
    assert env.env.game.pursuers.energy_used[1] > 0.0  # pursuer 1 flew its follower
