"""Time-to-capture timings; prints one JSON object.

* ``time_to_capture`` on the errors of 1000 pursuers against 1000 evaders, e and v of shape
  (1000, 1000, 2), beside one ``np.sqrt`` over an array of that shape in the same run.
* the assignment timings on these matrices are in ``bench_assignment.py``.

Pursuers at rest and evaders with velocities uniform in [-1, 1]^2 m/s, all spread uniformly
over [0, 100]^2 m; u_max = 1 m/s^2. Times are medians over repeats, in seconds.

    .venv/bin/python benchmarks/bench_time_to_capture.py
"""

from __future__ import annotations

import json
import platform
import statistics
import time
from collections.abc import Callable

import numpy as np
from _args import parser  # the script's folder is on sys.path

from pegsn.control import capture_error, time_to_capture

U_MAX = 1.0


def median_time(fn: Callable[[], object], repeats: int) -> float:
    fn()  # warm-up: first-touch page faults, caches
    times = []
    for _ in range(repeats):
        start = time.perf_counter()
        fn()
        times.append(time.perf_counter() - start)
    return statistics.median(times)


def scenario(rng: np.random.Generator, n: int) -> tuple[np.ndarray, np.ndarray]:
    pursuers = np.c_[rng.uniform(0, 100, (n, 2)), np.zeros((n, 2))]
    evaders = np.c_[rng.uniform(0, 100, (n, 2)), rng.uniform(-1, 1, (n, 2))]
    return pursuers, evaders


def bench_time_to_capture(rng: np.random.Generator, n: int = 1000) -> dict[str, float]:
    pursuers, evaders = scenario(rng, n)
    e, v = capture_error(pursuers[:, None, :], evaders[None, :, :], 0.0, 0.0)
    positive = np.abs(e)
    t_ttc = median_time(lambda: time_to_capture(e, v, U_MAX), repeats=9)
    t_sqrt = median_time(lambda: np.sqrt(positive), repeats=9)
    return {
        "shape": list(e.shape),
        "time_to_capture_s": t_ttc,
        "sqrt_s": t_sqrt,
        "ratio": t_ttc / t_sqrt,
    }


def main(argv: list[str] | None = None) -> None:
    parser(__doc__, __file__).parse_args(argv)
    rng = np.random.default_rng(2005)
    result = {
        "benchmark": "time_to_capture",
        "numpy": np.__version__,
        "machine": platform.machine(),
        "time_to_capture_1000x1000": bench_time_to_capture(rng),
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
