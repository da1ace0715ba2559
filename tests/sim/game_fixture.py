"""The recorded results of :func:`pegsn.sim.run`, against which the game loop is held bit-identical.

``python tests/sim/game_fixture.py`` (with ``PYTHONPATH=src``) re-records ``data/game_fixture.json``:
every case's summary (less the wall time), its capture list and a SHA-256 of every history array
(dtype, shape and bytes), so any change in any number of a game is caught. Re-record only on
purpose, when a change of results is intended, and say so in the commit.
"""

from __future__ import annotations

import dataclasses
import hashlib
import json
from pathlib import Path

import numpy as np

from pegsn.sim.result import CLOCKS

FIXTURE = Path(__file__).parent / "data" / "game_fixture.json"

#: name -> (overrides, seeds): the default game on 20 seeds and three other sets of parts.
CASES: dict[str, tuple[list[str], list[int]]] = {
    "default": ([], list(range(20))),
    "greedy": (["assignment.method=greedy"], [0, 1]),
    "smart": (["evaders.model=smart", "sim.duration_s=60"], [0, 1]),
    "lossy-link": (["link.p_loss=0.3", "link.delay_s=0.5", "sim.duration_s=60"], [0, 1]),
}


def digest(array: np.ndarray) -> str:
    array = np.ascontiguousarray(array)
    return hashlib.sha256(f"{array.dtype.str}{array.shape}".encode() + array.tobytes()).hexdigest()[:32]


def fingerprint(result) -> dict:
    """Everything of a ``GameResult`` but its clocks, in JSON (arrays as digests)."""
    summary = result.summary()
    for clock in CLOCKS:
        summary.pop(clock)
    values = {field.name: getattr(result.history, field.name) for field in dataclasses.fields(result.history)}
    history = {name: None if value is None else digest(np.asarray(value)) for name, value in values.items()}
    return {"summary": summary, "captures": [list(c) for c in result.captures],
            "energy_used": digest(result.energy_used), "nodes": digest(result.nodes),
            "supernodes": digest(result.supernodes), "history": history}


def record() -> dict:
    from pegsn import config
    from pegsn.sim import run

    return {name: {str(seed): fingerprint(run(config.load(overrides=overrides, seed=seed))) for seed in seeds}
            for name, (overrides, seeds) in CASES.items()}


if __name__ == "__main__":
    FIXTURE.write_text(json.dumps(record(), indent=1, sort_keys=True) + "\n")
    print(f"wrote {FIXTURE}")
