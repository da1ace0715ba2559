"""Time one network scan (sensing + fusion + false alarms + transport, 5 targets) at 400 and 10,000 nodes.

Beside each, in the same run, a plain numpy baseline of the same size: the
brute-force node-to-target distances, one ``np.hypot`` over the (n,) nodes
per target. The ratio ``scan / baseline`` says how the scan compares with
touching every node once per target (below 1: the k-d tree wins).

Prints one JSON object. Run: ``.venv/bin/python benchmarks/bench_network.py``.
"""

from __future__ import annotations

import json
import platform
import timeit

import numpy as np
from _args import parser  # the script's folder is on sys.path

from pegsn.config import build
from pegsn.network import SensorNetwork

TARGETS = 5
REPEAT = 7


def _median_seconds(call, number: int) -> float:
    return float(np.median(timeit.repeat(call, number=number, repeat=REPEAT)) / number)


def bench(n_nodes: int, side: float) -> dict[str, float]:
    config = build(overrides=[f"network.n_nodes={n_nodes}", f"region.width={side}", f"region.height={side}"])
    net = SensorNetwork.from_config(config)
    rng = np.random.default_rng(0)
    targets = rng.uniform(0.1 * side, 0.9 * side, (TARGETS, 2))
    x, y = net.nodes[:, 0], net.nodes[:, 1]

    def baseline() -> None:
        for tx, ty in targets:
            np.hypot(x - tx, y - ty)

    scan = _median_seconds(lambda: net.scan(0.0, targets, rng), number=200)
    base = _median_seconds(baseline, number=200)
    return {"nodes": n_nodes, "region_side_m": side, "scan_s": scan, "baseline_hypot_s": base,
            "scan_over_baseline": scan / base}


def main(argv: list[str] | None = None) -> None:
    parser(__doc__, __file__).parse_args(argv)
    result = {
        "benchmark": "network_scan",
        "targets": TARGETS,
        "false_alarm_rate": build().network.false_alarm_rate,
        "timeit": {"repeat": REPEAT, "number": 200, "statistic": "median"},
        "python": platform.python_version(),
        "numpy": np.__version__,
        "runs": [bench(400, 100.0), bench(10_000, 500.0)],
    }
    print(json.dumps(result, indent=2))


if __name__ == "__main__":
    main()
