"""TAC 2009's online example: online MCMCDA on a long scene with targets coming and going.

Setting (``../shared/notes/mcmcda.md``): region [0, 100]^2, T = 100 scans of 1 s, 380 targets
in all, p_d = 0.7, lambda_f V = 30 false alarms per scan, window 14; the published online
MCMCDA reached association F1 0.91 in 343 s. The paper's target dynamics could not be found, so
this scene's are ours, held by :class:`TacScene` (its defaults: the scene every figure of this
example so far was measured on): targets are born at 3.8 per scan (Poisson; 380 expected over the
100 scans) uniformly in the region, with a velocity of std 1 m/s per axis, move by model (22) with
q = 0.1, are seen with noise r = 0.5 m, and end with probability p_z = 0.05 per scan or when they
leave the region. ``benchmarks/bench_tracking_tac_scene.py`` measures how F1 depends on them.

The tracker is :class:`~pegsn.tracking.online.MCMCDATracker` with window 14, every report on
time, handed over scan by scan; F1 is that of :mod:`pegsn.experiments.tracking_f1` (report-to-
report links of consecutive reports of one track) over its final associations
(:meth:`~pegsn.tracking.online.MCMCDATracker.final_associations`).
"""

from __future__ import annotations

import time
from dataclasses import dataclass

import numpy as np

from pegsn.experiments.tracking_f1 import f1
from pegsn.network.base import Reports
from pegsn.tracking import kalman
from pegsn.tracking.mcmcda import MCMCDAModel
from pegsn.tracking.online import MCMCDATracker

SIZE, SCANS, P_D, FALSE_ALARMS, WINDOW = 100.0, 100, 0.7, 30.0, 14
BETA = 2.0
#: the chain's steps per window: on seeds 0-2, F1 0.893 / 0.876 / 0.892 at 10,000, 0.903 / 0.890 /
#: 0.898 at 40,000 (16-17 s a scene at load 3), 0.893 / 0.889 / 0.905 at 60,000 (no better)
SAMPLES = 40_000


@dataclass(frozen=True)
class TacScene:
    """The targets' dynamics (the paper's region, scans, p_d, clutter and window are fixed).

    births : targets born per scan (Poisson), uniformly in the region
    p_z : per-scan probability that a target ends (it also ends when it leaves the region)
    speed_std : per-axis std of a new target's velocity (zero mean) [m/s]
    q_std, r_std : sqrt(Q) [m/s^2] and sqrt(R) [m] of eq. (22)
    speed : if set, every new target moves at this speed [m/s] in a uniform random direction
      instead (``speed_std`` unused)
    speed_range : if set, (low, high) [m/s]: a target also ends when its speed leaves it
    """

    births: float = 3.8
    p_z: float = 0.05
    speed_std: float = 1.0
    q_std: float = 0.1
    r_std: float = 0.5
    speed: float | None = None
    speed_range: tuple[float, float] | None = None

    def __post_init__(self):
        if not 0 < self.p_z < 1:
            raise ValueError(f"p_z must lie in (0, 1), not {self.p_z}")
        for name in ("births", "speed_std", "q_std", "r_std"):
            if not getattr(self, name) > 0:
                raise ValueError(f"{name} must be > 0, not {getattr(self, name)}")
        if self.speed is not None and not self.speed > 0:
            raise ValueError(f"speed must be > 0 or None, not {self.speed}")
        if self.speed_range is not None and not 0 <= self.speed_range[0] < self.speed_range[1]:
            raise ValueError(f"speed_range must be (low, high) with 0 <= low < high, not {self.speed_range}")

    @property
    def v0_std(self) -> float:
        """Per-axis std of a new target's velocity (``speed / sqrt(2)`` for a fixed speed)."""
        return self.speed_std if self.speed is None else self.speed / np.sqrt(2.0)

    def initial_velocity(self, n: int, rng: np.random.Generator) -> np.ndarray:
        """(n, 2) new targets' velocities."""
        if self.speed is None:
            return rng.normal(0, self.speed_std, (n, 2))
        theta = rng.uniform(0, 2 * np.pi, n)
        return self.speed * np.column_stack([np.cos(theta), np.sin(theta)])

    def in_speed_range(self, v: np.ndarray) -> np.ndarray:
        """(n,) whether each velocity of ``v`` (n, 2) lies in ``speed_range`` (all, if unset)."""
        if self.speed_range is None:
            return np.ones(len(v), dtype=bool)
        speed = np.linalg.norm(v, axis=1)
        return (speed >= self.speed_range[0]) & (speed <= self.speed_range[1])


def scene(rng: np.random.Generator,
          dynamics: TacScene = TacScene()) -> tuple[np.ndarray, np.ndarray, np.ndarray, int]:
    """Reports ``pos`` (N, 2), ``scans`` (N,), ``label`` (N,) (target, -1 a false alarm), by scan,
    and the number of targets born."""
    return scene_with_truth(rng, dynamics)[:4]


@dataclass(frozen=True)
class TargetTruth:
    """What the scene's ``born`` targets did: ``states`` (born, SCANS, 4) each one's state (x, y, vx,
    vy) at each scan (the one its report there is of), NaN outside its life; ``last`` (born,) its
    last scan alive; ``end`` (born,) why it ended after it: ``"p_z"`` (by chance), ``"region"``
    (it left the region), ``"speed"`` (its speed left :attr:`TacScene.speed_range`) or
    ``"data_end"`` (alive at the last scan)."""

    states: np.ndarray
    last: np.ndarray
    end: np.ndarray


def scene_with_truth(rng: np.random.Generator, dynamics: TacScene = TacScene()
                     ) -> tuple[np.ndarray, np.ndarray, np.ndarray, int, TargetTruth]:
    """:func:`scene` (the same reports from the same ``rng`` and ``dynamics``) and its targets'
    :class:`TargetTruth`."""
    d = dynamics
    x, ids, born = np.zeros((0, 4)), np.zeros(0, dtype=int), 0
    pos, scans, label, alive_at = [], [], [], []
    last, end = {}, {}
    for t in range(SCANS):
        n = rng.poisson(d.births)
        x = np.vstack([x, np.column_stack([rng.uniform(0, SIZE, (n, 2)), d.initial_velocity(n, rng)])])
        ids = np.r_[ids, born + np.arange(n)]
        born += n
        alive_at.append((ids, x))
        seen = rng.random(len(x)) < P_D
        n_false = rng.poisson(FALSE_ALARMS)
        pos += [x[seen, :2] + rng.normal(0, d.r_std, (int(seen.sum()), 2)), rng.uniform(0, SIZE, (n_false, 2))]
        label += [ids[seen], np.full(n_false, -1)]
        scans.append(np.full(int(seen.sum()) + n_false, t))
        x = kalman.sample_step(x, 1.0, d.q_std, rng)
        inside = np.all((x[:, :2] >= 0) & (x[:, :2] <= SIZE), axis=1)
        kept = inside & d.in_speed_range(x[:, 2:])
        alive = (rng.random(len(x)) >= d.p_z) & kept
        cause = np.where(kept, "p_z", np.where(inside, "speed", "region"))
        for i in np.flatnonzero(~alive) if t < SCANS - 1 else ():  # the last move is past the data
            last[int(ids[i])], end[int(ids[i])] = t, str(cause[i])
        x, ids = x[alive], ids[alive]
    states = np.full((born, SCANS, 4), np.nan)
    for t, (k, xt) in enumerate(alive_at):
        states[k, t] = xt
    truth = TargetTruth(states, np.array([last.get(k, SCANS - 1) for k in range(born)]),
                        np.array([end.get(k, "data_end") for k in range(born)]))
    return np.vstack(pos), np.concatenate(scans), np.concatenate(label), born, truth


def model(dynamics: TacScene = TacScene()) -> MCMCDAModel:
    """The scene's own model (the tracker knows the scene's parameters, as in TAC), searched at
    ``BETA`` (the chain samples the posterior squared, whose MAP is the posterior's:
    :class:`~pegsn.tracking.mcmcda.MCMCDAModel`). A fixed initial speed enters as the Gaussian
    velocity prior of its per-axis std; v_bar is 3 such stds (or the top of ``speed_range``, if
    lower) and 4 r. The 3-sigma speed margin already holds the two reports' noises here: the game's
    reach of 0.999 of them (:func:`~pegsn.tracking.online.neighbour_speed`, 5.63 m/s against 5.0)
    gives F1 0.897 / 0.892 / 0.897 on seeds 0-2 against 0.903 / 0.890 / 0.898."""
    d = dynamics
    speed_max = 3 * d.v0_std if d.speed_range is None else min(3 * d.v0_std, d.speed_range[1])
    return MCMCDAModel(scan_period_s=1.0, q_std=d.q_std, r_std=d.r_std, v0_std=d.v0_std, p_d=P_D, p_z=d.p_z,
                       birth_density=d.births / SIZE**2, false_alarm_density=FALSE_ALARMS / SIZE**2,
                       v_bar=speed_max + 4 * d.r_std, d_bar=4, gamma=0.1, beta=BETA)


def links(groups) -> set[tuple[int, int]]:
    """Consecutive report pairs of each group of report indices (in scan order)."""
    out = set()
    for js in groups:
        out |= set(zip(js[:-1], js[1:], strict=True))
    return out


def scene_rng(seed: int) -> np.random.Generator:
    """The generator of scene ``seed``."""
    return np.random.default_rng(np.random.SeedSequence([seed, 0x7AC]))


def track(pos: np.ndarray, scans: np.ndarray, seed: int, samples: int = SAMPLES,
          dynamics: TacScene = TacScene()) -> tuple[MCMCDATracker, float]:
    """The tracker (on ``dynamics``' model) after the scene's reports, handed over scan by scan,
    every one on time, and its wall time; the reports reach it in the scene's order, so a report's
    uid is its index."""
    tracker = MCMCDATracker(model(dynamics), window=WINDOW, samples=samples, seed=seed)
    started = time.perf_counter()
    for t in range(SCANS):
        at = scans == t
        tracker.update(float(t), Reports(position=pos[at], t_sensed=scans[at].astype(float),
                                         t_arrival=scans[at].astype(float)))
    return tracker, time.perf_counter() - started


def run(seed: int, samples: int = SAMPLES, dynamics: TacScene = TacScene()) -> dict:
    """One scene: its F1, wall time, targets born and reports."""
    pos, scans, label, born = scene(scene_rng(seed), dynamics)
    tracker, seconds = track(pos, scans, seed, samples, dynamics)
    estimated = links(sorted(uids) for uids in tracker.final_associations().values())
    truth = links(np.flatnonzero(label == k).tolist() for k in range(born))
    return {"seed": seed, "f1": f1(estimated, truth), "seconds": seconds, "targets": born, "reports": len(scans)}


def main(argv: list[str] | None = None) -> int:
    """``python -m pegsn.experiments.tac_online [SEEDS] [SAMPLES]``: one JSON line per scene."""
    import json
    import sys

    args = sys.argv[1:] if argv is None else argv
    seeds = int(args[0]) if args else 3
    samples = int(args[1]) if len(args) > 1 else SAMPLES
    for seed in range(seeds):
        print(json.dumps(run(seed, samples)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
