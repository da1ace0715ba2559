"""Fig. 5: three pursuers, three evaders on straight lines, greedy against bottleneck assignment.

The paper's picture: greedy sends the pursuer nearest to an evader after it and makes the
first capture early, while the bottleneck assignment sends that pursuer to the farthest evader
and captures all three first. Instances are drawn from the figure's seed (pursuers at rest,
evaders on straight lines, u_max = 0.05 m/s^2 so that times are of the paper's order, 50-100 s),
and the first instance that shows both effects is kept: greedy's first capture before
bottleneck's, bottleneck's last capture at least 10% before greedy's, and the pursuer of
greedy's first capture sent elsewhere by the bottleneck assignment. The assignment is made once
at t = 0 and flown with the feedback (12) (:func:`pegsn.experiments.assignment_ratio.chase`).
Four snapshots as in the paper: the start, greedy's first capture, bottleneck's last capture,
and greedy's last capture; one row per policy, each pursuer in its own colour in both rows.
"""

from __future__ import annotations

import json
from pathlib import Path

import numpy as np

from pegsn.assignment import bottleneck, greedy
from pegsn.control import time_to_capture_matrix
from pegsn.errors import PegsnError
from pegsn.experiments.assignment_ratio import ChaseSetup, assign_batch, chase, instances

SETUP = ChaseSetup(u_max=0.05, t_max_s=400.0)
CANDIDATES = 200


def pick_instance(seed: int, setup: ChaseSetup = SETUP) -> dict:
    """The first of ``CANDIDATES`` seeded 3 x 3 instances that shows Fig. 5's two effects."""
    pursuers, evaders = instances(setup, 3, CANDIDATES, np.random.default_rng([seed, 5]))
    cost = np.array([time_to_capture_matrix(p, e, np.zeros(3), 0.0, setup.u_max) for p, e in zip(pursuers, evaders)])
    targets = {name: assign_batch(cost, f) for name, f in (("greedy", greedy), ("bottleneck", bottleneck))}
    caught = {name: chase(setup, pursuers, evaders, t)[0] for name, t in targets.items()}
    for b in range(CANDIDATES):
        g, o = caught["greedy"][b], caught["bottleneck"][b]
        if not (np.isfinite(g).all() and np.isfinite(o).all()):
            continue
        first = int(np.argmin(g))
        greedy_pursuer = int(np.flatnonzero(targets["greedy"][b] == first)[0])
        if g.min() < o.min() and o.max() <= 0.9 * g.max() and targets["bottleneck"][b][greedy_pursuer] != first:
            return {"index": b, "pursuers": pursuers[b], "evaders": evaders[b], "cost": cost[b],
                    "targets": {k: v[b] for k, v in targets.items()}, "caught": {"greedy": g, "bottleneck": o}}
    raise PegsnError(f"figure fig5: no instance among {CANDIDATES} for seed {seed} shows the effect; try another --seed")


def make(out: Path, seed: int) -> list[Path]:
    """Write ``fig5.png`` (a row of snapshots per policy) and ``fig5.json`` (the instance and its times)."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from pegsn.viz.plot import pursuer_colour

    inst = pick_instance(seed)
    g, o = inst["caught"]["greedy"], inst["caught"]["bottleneck"]
    times = [0.0, float(g.min()), float(o.max()), float(g.max())]
    fig = plt.figure(figsize=(13, 7.6))
    rows = fig.subfigures(2, 1)
    for row, name in zip(rows, ("greedy", "bottleneck")):
        _, path_p, path_e = chase(SETUP, inst["pursuers"][None], inst["evaders"][None], inst["targets"][name][None],
                                  record=True)
        caught, target = inst["caught"][name], inst["targets"][name]
        row.suptitle(f"{name}: pursuer -> evader {', '.join(f'P{i + 1}->E{j + 1}' for i, j in enumerate(target))}; "
                     f"captures at {', '.join(f'{c:.1f}' for c in np.sort(caught))} s, all by {caught.max():.1f} s",
                     fontsize=10, fontweight="bold")
        for ax, t in zip(row.subplots(1, 4), times):
            _snapshot(ax, path_p[:, 0], path_e[:, 0], caught, target, t, pursuer_colour)
        row.axes[0].set_ylabel("y [m]")
    handles = [Line2D([], [], marker="s", ls="-", color=pursuer_colour(i), label=f"pursuer P{i + 1} and its path")
               for i in range(3)] + [
        Line2D([], [], marker="o", mfc="none", ls="-", color="0.35", label="evader (straight line, 0.2-0.6 m/s)"),
        Line2D([], [], marker="X", ls="none", color="black", label="evader captured"),
        Line2D([], [], ls=":", color="0.3", label="pursuer -> the evader it is assigned")]
    fig.legend(handles=handles, loc="lower center", ncol=6, fontsize=8, frameon=False)
    fig.subplots_adjust(bottom=0.08)
    png, js = out / "fig5.png", out / "fig5.json"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    js.write_text(json.dumps({
        "seed": seed, "instance": inst["index"], "u_max": SETUP.u_max,
        "cost": inst["cost"].tolist(),
        "assignment": {k: v.tolist() for k, v in inst["targets"].items()},
        "capture_times": {k: v.tolist() for k, v in inst["caught"].items()},
        "snapshot_times": times,
    }, indent=2))
    return [png, js]


def _snapshot(ax, path_p: np.ndarray, path_e: np.ndarray, caught: np.ndarray, target: np.ndarray, t: float,
              colour) -> None:
    """One panel at time ``t`` [s]: paths so far (S, 3, 2), pursuers, evaders, assignments, captures."""
    k = int(round(t / SETUP.dt_s))
    for j in range(3):
        ax.plot(*path_e[: k + 1, j].T, color="0.55", lw=0.9)
        if caught[j] <= t + 1e-9:
            ax.plot(*path_e[int(round(caught[j] / SETUP.dt_s)), j], "X", color="black", ms=9)
        else:
            ax.plot(*path_e[k, j], "o", mfc="none", color="0.35", ms=9)
        ax.annotate(f"E{j + 1}", path_e[k, j], xytext=(6, -10), textcoords="offset points", fontsize=8)
    for i in range(3):
        ax.plot(*path_p[: k + 1, i].T, color=colour(i), lw=1.2)
        ax.plot(*path_p[k, i], "s", color=colour(i), ms=7, mec="black", mew=0.5)
        j = target[i]
        if caught[j] > t + 1e-9:
            ax.plot(*np.stack([path_p[k, i], path_e[k, j]]).T, ":", color=colour(i), lw=1.0)
    ax.set_title(f"t = {t:.1f} s: {int((caught <= t + 1e-9).sum())}/3 captured", fontsize=9)
    ax.set(xlim=(-10, SETUP.width + 10), ylim=(-10, SETUP.height + 10), aspect="equal", xlabel="x [m]")
    ax.tick_params(labelsize=7)
