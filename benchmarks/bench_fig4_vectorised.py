"""What Fig. 4's vectorisation over seeds buys: ``fig4.simulate`` over S seeds at once against S calls of
one seed each (the least a loop of one game per seed would cost), on the same draws.

Prints JSON: per controller the wall time of both [s], their ratio, and per result (capture time,
energy, flip rate) how many seeds are not bit-identical between the two and by how much at most (the
batched arithmetic of the rigid body may round in another order than one seed's). This is the measurement behind keeping
Fig. 4 out of :class:`pegsn.sim.Game` (issue 13):

    PYTHONPATH=src nice -n 10 .venv/bin/python benchmarks/bench_fig4_vectorised.py [--seeds 40]
"""

from __future__ import annotations

import json
import time

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.experiments.fig4 import Draws, Scenario, simulate


def one_seed(draws: Draws, i: int) -> Draws:
    return Draws(draws.heading[i:i + 1], draws.accel[i:i + 1], draws.noise[i:i + 1])


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--seeds", type=at_least(1), default=40, help="seeds S (default 40)")
    args = command.parse_args(argv)
    scenario = Scenario()
    draws = Draws.sample(0, args.seeds, scenario)
    out = {"seeds": args.seeds}
    for controller in ("robust", "discrete"):
        simulate(controller, 1.0, one_seed(draws, 0), scenario)  # warm: compiled kernels, caches
        started = time.perf_counter()
        together = simulate(controller, 1.0, draws, scenario)
        vectorised_s = time.perf_counter() - started
        started = time.perf_counter()
        alone = [simulate(controller, 1.0, one_seed(draws, i), scenario) for i in range(args.seeds)]
        looped_s = time.perf_counter() - started
        differ = {}
        for key in ("capture_time", "energy", "flips_per_s"):
            a, b = together[key], np.concatenate([run[key] for run in alone])
            unequal = ~((a == b) | (np.isnan(a) & np.isnan(b)))
            differ[key] = {"seeds_not_bit_identical": int(unequal.sum()),
                           "max_relative_difference": float(np.max(np.abs(a - b)[unequal] / np.abs(a[unequal])))
                           if unequal.any() else 0.0}
        out[controller] = {"vectorised_s": vectorised_s, "one_seed_at_a_time_s": looped_s,
                           "ratio": looped_s / vectorised_s, "one_seed_against_all": differ}
    print(json.dumps(out, indent=2))


if __name__ == "__main__":
    main()
