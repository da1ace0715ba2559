"""Every benchmark once at a quick size, each printing its JSON: what ``make bench`` runs.

Each ``bench_*.py`` of this folder runs in a process of its own, in name order, with the arguments
``QUICK`` gives it, or none where its defaults are quick already. The quick sizes check that every
benchmark runs and give a first look; they are not the README's measurements, whose tables give
each one's full command in their last column (those defaults are kept as they are). Standard error
names each benchmark before it runs and gives its wall time after; one that fails does not stop
the others, and the exit status is 1 if any failed. About 6 minutes on 2 cores at a load of 3-6,
niced, with numba's cache warm (a fresh clone compiles the kernels first, in a minute or two).

    .venv/bin/python benchmarks/quick.py [NAME ...]   (names without bench_ and .py: only those)
"""

from __future__ import annotations

import subprocess
import sys
import time
from pathlib import Path

from _args import names, parser  # the script's folder is on sys.path

HERE = Path(__file__).resolve().parent
QUICK: dict[str, list[str]] = {  # where the defaults are long (most: the README's rows) or an argument is needed
    "bench_assignment.py": ["--sizes", "200", "1000"],  # default 1000 2000 5000
    "bench_avoidance_paired.py": ["rows", "swap", "2"],  # `pair` compares two trees' rows
    "bench_envs.py": ["500"],  # default 2,000 steps of each environment, about 30 s
    "bench_follower_game.py": ["--baseline", "HEAD", "--n", "10", "--seconds", "5", "--repeats", "1"],
    "bench_hierarchical.py": ["--sizes", "10", "--seconds", "10"],  # default 50 100 200, 30 s each
    "bench_orca_safety.py": ["--seeds", "2"],  # default 20
    "bench_planner_gap.py": ["--seeds", "3"],  # default 50, about 4 minutes
    "bench_scale.py": ["--sizes", "5", "10", "--seeds", "1", "--safety-sizes"],  # default up to 200 v 200
    "bench_sweep.py": ["--seeds", "6", "--blocks", "3"],  # default 200 games on three arms
    "bench_tracking.py": ["2", "2"],  # default 20 runs each
    "bench_tracking_delay.py": ["2", "0", "2"],  # default 20 seeds at delays 0 1 2 4, about 10 minutes
    "bench_tracking_tac_errors.py": ["0", "--samples", "2000"],  # default 40,000 steps a window
    "bench_tracking_tac_scene.py": ["--only", "matlab_demo"],  # default all 11 settings, about a minute
    "bench_tracking_tac_search.py": ["0", "2000"],  # default 40,000 steps a window, two chains
    "bench_tracking_vc_search.py": ["2", "10", "--samples", "2000"],  # its cases and false alarms are required
}


def benchmarks() -> list[str]:
    """The benchmarks' file names, in name order."""
    return sorted(path.name for path in HERE.glob("bench_*.py"))


def main(argv: list[str] | None = None) -> int:
    every = benchmarks()
    command = parser(__doc__, __file__)
    command.add_argument("only", nargs="*", type=names([name[6:-3] for name in every]), metavar="NAME",
                         help="run only these (e.g. tracking scale)")
    chosen = {f"bench_{name}.py" for group in command.parse_args(argv).only for name in group}
    failed = []
    for name in every:
        if chosen and name not in chosen:
            continue
        arguments = QUICK.get(name, [])
        print(f"== {' '.join([name, *arguments])}", file=sys.stderr, flush=True)
        start = time.perf_counter()
        code = subprocess.run([sys.executable, str(HERE / name), *arguments]).returncode
        print(f"== {name}: {time.perf_counter() - start:.1f} s{f', exit status {code}' if code else ''}",
              file=sys.stderr, flush=True)
        if code:
            failed.append(name)
    if failed:
        print(f"quick.py: {len(failed)} benchmark(s) failed: {', '.join(failed)}", file=sys.stderr)
    return 1 if failed else 0


if __name__ == "__main__":
    raise SystemExit(main())
