"""Capture controllers' time per control step for 1,000 pursuers at once; prints one JSON object.

Each registered controller (``bang-bang``, ``discrete``, ``robust`` with its defaults: p = 11
levels, the two-corner max) maps errors ``e``, ``v`` of shape (1000, 2) to inputs, beside a plain
numpy baseline on the same arrays in the same run: the saturated linear law
``np.clip(-e - v, -U, U)``. Also the robust law with the 8-vertex max. Medians over repeats [s].

    .venv/bin/python benchmarks/bench_controllers.py
"""

from __future__ import annotations

import json
import platform
import numpy as np
from _args import parser
from bench_time_to_capture import median_time  # the same timing helper (this script's folder is on sys.path)

from pegsn import registry
from pegsn.config import ControlConfig, RobustControl
from pegsn.control import make_controller

U_MAX, DT, N = 0.5, 0.1, 1000


def main(argv: list[str] | None = None) -> None:
    parser(__doc__, __file__).parse_args(argv)
    rng = np.random.default_rng(2005)
    e, v = rng.uniform(-50, 50, (N, 2)), rng.uniform(-1, 1, (N, 2))
    baseline = median_time(lambda: np.clip(-e - v, -U_MAX, U_MAX), repeats=51)
    controllers = {name: make_controller(ControlConfig(method=name), DT) for name in registry.entries("control")}
    controllers["robust (vertices)"] = make_controller(RobustControl(max_over="vertices"), DT)
    rows = {}
    for name, law in controllers.items():
        seconds = median_time(lambda law=law: law(e, v, U_MAX), repeats=51)
        rows[name] = {"seconds_per_step": seconds, "ratio_to_baseline": seconds / baseline}
    print(json.dumps({"benchmark": "controllers", "pursuers": N, "numpy": np.__version__,
                      "machine": platform.machine(), "baseline_clip_s": baseline, "controllers": rows}, indent=2))


if __name__ == "__main__":
    main()
