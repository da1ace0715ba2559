"""Environment steps per second at 5 v 5: pegsn's PettingZoo env beside MPE2's ``simple_tag_v4``.

In one run, each stepping uniformly random actions (seeded) for ``STEPS`` steps in ten interleaved
rounds (so that the machine's load falls on all alike), resetting when an episode ends:

* ``mpe2_simple_tag_v4``: 5 adversaries, 5 good agents, 2 obstacles, every agent acting;
* ``pegsn_light``: ``pegsn.envs.parallel_env`` with the light layers (GNN tracking, no planning,
  no follower), the 5 pursuers acting;
* ``pegsn_full_5_agents``: the default stack (MCMCDA, sequential planning), the 5 pursuers acting
  (their accelerations replace the MPC followers');
* ``pegsn_full_1_agent``: ``pegsn.envs.gym_env``, the default stack with one pursuer acting and four
  flying the MPC follower (MCMCDA, planning and MPC all run).

One pegsn step is one control step (0.1 s; a scan of the network and the base station every 10),
like one MPE step. Prints one JSON object with steps/s and each rate's ratio to MPE2's.

    .venv/bin/python benchmarks/bench_envs.py [STEPS]
"""

from __future__ import annotations

import json
import platform
import time

from _args import at_least, parser, require  # the script's folder is on sys.path

ROUNDS = 10
FIVE = dict(evaders__count=5, pursuers__count=5)
LIGHT = dict(FIVE, tracking__method="gnn", planning__method="none", following__method="none")


class Stepper:
    """Steps an environment under seeded uniform random actions, resetting when an episode ends."""

    def __init__(self, env) -> None:
        self.env, self.parallel = env, hasattr(env, "possible_agents")
        spaces = [env.action_space(a) for a in env.possible_agents] if self.parallel else [env.action_space]
        for space in spaces:
            space.seed(0)
        env.reset(seed=0)
        self.seconds, self.steps = 0.0, 0

    def run(self, steps: int, timed: bool = True) -> None:
        env, start = self.env, time.perf_counter()
        for _ in range(steps):
            if self.parallel:
                if not env.agents:
                    env.reset()
                env.step({agent: env.action_space(agent).sample() for agent in env.agents})
            else:
                *_, terminated, truncated, _ = env.step(env.action_space.sample())
                if terminated or truncated:
                    env.reset()
        if timed:
            self.seconds += time.perf_counter() - start
            self.steps += steps


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("steps", type=at_least(ROUNDS), nargs="?", default=2000, metavar="STEPS",
                         help=f"steps per environment, in {ROUNDS} rounds (default 2000)")
    steps = command.parse_args(argv).steps
    require(command, "mpe2", "MPE2, the speed anchor")
    from mpe2 import simple_tag_v4

    from pegsn.envs import gym_env, parallel_env

    steppers = {
        "mpe2_simple_tag_v4": Stepper(simple_tag_v4.parallel_env(
            num_good=5, num_adversaries=5, num_obstacles=2, max_cycles=2000, continuous_actions=True)),
        "pegsn_light": Stepper(parallel_env(**LIGHT)),
        "pegsn_full_5_agents": Stepper(parallel_env(**FIVE)),
        "pegsn_full_1_agent": Stepper(gym_env(**FIVE)),
    }
    for stepper in steppers.values():
        stepper.run(20, timed=False)  # warm-up: first calls, caches
    for _ in range(ROUNDS):  # interleaved, so that the machine's load falls on all alike
        for stepper in steppers.values():
            stepper.run(steps // ROUNDS)
    rates = {name: stepper.steps / stepper.seconds for name, stepper in steppers.items()}
    base = rates["mpe2_simple_tag_v4"]
    print(json.dumps({"benchmark": "envs", "steps": steps, "machine": platform.machine(),
                      "steps_per_s": rates, "ratio_to_mpe2": {k: v / base for k, v in rates.items()}}, indent=2))


if __name__ == "__main__":
    main()
