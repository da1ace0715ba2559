"""Exact bottleneck assignment (eq. 20) against scipy's linear_sum_assignment; prints one JSON object.

For each size n the same matrix is solved by ``pegsn.assignment.bottleneck`` (the threshold
solver, no tie-break), by ``bottleneck(..., "min-sum")`` and by ``linear_sum_assignment`` in the
same run; ``ratio`` is bottleneck / linear_sum_assignment (the target: <= 1 at n = 1000). Two
kinds of matrix (errata 7: the first is the hard one for matchers):

* ``time_to_capture``: pursuers at rest and evaders with velocities uniform in [-1, 1]^2 m/s,
  all uniform over [0, 100]^2 m, u_max = 1 m/s^2, the matrix of section V.B;
* ``iid``: entries iid uniform on [0, 1].

Times are medians over repeats after one warm-up call (one repeat at n = 5000), in seconds; ``growth`` is the exponent of the
fitted power law t ~ n^k between successive sizes.

    .venv/bin/python benchmarks/bench_assignment.py [--sizes 1000 2000 5000]
"""

from __future__ import annotations

import json
import math
import platform

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path
from bench_time_to_capture import median_time, scenario  # this folder: run as a script
from scipy.optimize import linear_sum_assignment

from pegsn.assignment import bottleneck, bottleneck_value
from pegsn.control import time_to_capture_matrix


def matrix(kind: str, n: int, rng: np.random.Generator) -> np.ndarray:
    if kind == "iid":
        return rng.uniform(0, 1, (n, n))
    pursuers, evaders = scenario(rng, n)
    return time_to_capture_matrix(pursuers, evaders, np.zeros(n), 0.0, 1.0)


def bench(kind: str, n: int, rng: np.random.Generator) -> dict[str, float]:
    cost = matrix(kind, n, rng)
    repeats = 5 if n <= 1000 else 3 if n <= 2000 else 1
    t_bottleneck = median_time(lambda: bottleneck(cost), repeats)
    t_min_sum = median_time(lambda: bottleneck(cost, "min-sum"), repeats)
    t_lsa = median_time(lambda: linear_sum_assignment(cost), repeats)
    value = bottleneck_value(cost, *bottleneck(cost))
    return {
        "kind": kind,
        "n": n,
        "bottleneck_s": t_bottleneck,
        "bottleneck_min_sum_s": t_min_sum,
        "linear_sum_assignment_s": t_lsa,
        "ratio": t_bottleneck / t_lsa,
        "bottleneck_value": value,
        "min_sum_assignment_max": bottleneck_value(cost, *linear_sum_assignment(cost)),
    }


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--sizes", type=at_least(1), nargs="+", default=[1000, 2000, 5000], metavar="N",
                         help="matrix sizes n (n x n; default 1000 2000 5000)")
    args = command.parse_args(argv)
    rng = np.random.default_rng(2005)
    rows = [bench(kind, n, rng) for kind in ("time_to_capture", "iid") for n in args.sizes]
    for kind in ("time_to_capture", "iid"):
        mine = [row for row in rows if row["kind"] == kind]
        for a, b in zip(mine, mine[1:]):
            b["growth"] = {key: math.log(b[key] / a[key]) / math.log(b["n"] / a["n"])
                           for key in ("bottleneck_s", "linear_sum_assignment_s")}
    print(json.dumps({"benchmark": "assignment", "machine": platform.machine(), "numpy": np.__version__,
                      "results": rows}, indent=2))


if __name__ == "__main__":
    main()
