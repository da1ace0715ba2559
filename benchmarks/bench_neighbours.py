"""The follower's neighbour lists: the compiled pair sweep (``neighbours``), the threat filter
(``threats``) and the obstacle lists (``seen``, through ``csr``), per call, at 5 to 500 pursuers;
prints one JSON object.

The scene is bench_follower's (constant density: each pursuer sees about 12 others within the 20 m
sensing radius), with 20 obstacles for ``seen`` and every second pursuer planned for ``threats``.
``--versus REVISION`` times the same in alternating processes of this tree and of ``REVISION``'s
(bench_scale's kept git worktree), ``--rounds`` each, and prints the medians, their ratios (this tree
over the baseline's) and whether the outputs are identical.

    .venv/bin/python benchmarks/bench_neighbours.py [--versus main --rounds 5]
"""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
from _args import at_least, parser, revision  # the script's folder is on sys.path

SIZES = (5, 20, 100, 500)
TIMED = """
import hashlib, json, sys, timeit
import numpy as np
from pegsn.following.mpc import neighbours, seen, threats

def digest(*arrays):
    return hashlib.sha256(b"".join(np.ascontiguousarray(a).tobytes() for a in arrays)).hexdigest()[:16]

out = {}
for n in json.loads(sys.argv[1]):
    rng = np.random.default_rng(n)
    side = 10.0 * np.sqrt(n)
    position = rng.uniform(0, side, (n, 2))
    obstacles = np.column_stack([rng.uniform(0, side, (20, 2)), rng.uniform(0.5, 3.0, 20)])
    planned = np.arange(n) % 2 == 0
    ptr, idx = neighbours(position, 20.0)
    calls = {"neighbours": lambda: neighbours(position, 20.0),
             "threats": lambda: threats(position, planned, ptr, idx, 6.0),
             "seen": lambda: seen(position, obstacles, 20.0)}
    row = {}
    for name, call in calls.items():
        call()  # numba's load of the kernel, not timed
        number = max(1, 20000 // n)
        row[name] = min(timeit.repeat(call, number=number, repeat=5)) / number
        row[name + "_digest"] = digest(*call())
    out[n] = row
print(json.dumps(out))
"""


def timed_in(tree: Path) -> dict:
    env = {**os.environ, "PYTHONPATH": str(tree / "src")}
    out = subprocess.run([sys.executable, "-c", TIMED, json.dumps(SIZES)], env=env, check=True,
                         capture_output=True, text=True).stdout
    return json.loads(out.splitlines()[-1])


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("--versus", type=revision, metavar="REVISION", help="also time this git revision's, alternating")
    command.add_argument("--rounds", type=at_least(1), default=5, help="--versus: processes per tree (default 5)")
    args = command.parse_args(argv)
    root = Path(__file__).resolve().parent.parent
    if not args.versus:
        print(json.dumps(timed_in(root), indent=1))
        return
    sys.path.insert(0, str(root / "benchmarks"))
    from bench_scale import worktree_at

    trees = {"this": root, "baseline": worktree_at(args.versus)}
    rows: dict[str, list[dict]] = {"this": [], "baseline": []}
    loads = []
    for r in range(args.rounds):
        for name in (("this", "baseline") if r % 2 == 0 else ("baseline", "this")):
            loads.append(os.getloadavg()[0])
            rows[name].append(timed_in(trees[name]))
    calls = ("neighbours", "threats", "seen")
    median = {name: {n: {call: float(np.median([row[str(n)][call] for row in runs])) for call in calls}
                     for n in SIZES} for name, runs in rows.items()}
    print(json.dumps({"versus": args.versus, "rounds": args.rounds,
                      "load_1min": [round(min(loads), 1), round(max(loads), 1)],
                      "median_s": median,
                      "ratio": {n: {call: round(median["this"][n][call] / median["baseline"][n][call], 3)
                                    for call in calls} for n in SIZES},
                      "identical": all(row[str(n)][call + "_digest"] == rows["baseline"][0][str(n)][call + "_digest"]
                                       for runs in rows.values() for row in runs for n in SIZES for call in calls)},
                     indent=1))


if __name__ == "__main__":
    main()
