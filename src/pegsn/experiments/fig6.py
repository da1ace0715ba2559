"""The paper's Fig. 6: 5 evaders and 5 pursuers in the 400-node network, greedy beside bottleneck.

Evaders appear during the first 30 s and some leave (exponential lifetimes), so the
assignment changes as they come and go. Both policies play the same evader paths and
the same sensor noise (common random numbers); each snapshot overlays them: greedy
pursuers as diamonds, bottleneck pursuers as squares, evaders as large hollow circles,
each pursuer coloured as the evader track it is sent after.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pegsn import config as configuration  # noqa: E402
from pegsn.sim import GameResult, run  # noqa: E402

SCENARIO = ["evaders.appear_within_s=30", "evaders.mean_lifetime_s=150", "sim.duration_s=150"]
POLICIES = {"greedy": "D", "bottleneck": "s"}


def fig6_config(seed: int, policy: str, extra: list[str] = ()) -> configuration.Config:
    """The Fig. 6 scenario under assignment ``policy``, on top of the defaults."""
    return configuration.load(overrides=[*SCENARIO, f"assignment.method={policy}", *extra], seed=seed)


def _snapshot(ax, results: dict[str, GameResult], k: int, width: float, height: float) -> None:
    first = next(iter(results.values()))
    ax.scatter(*first.nodes.T, s=3, facecolors="none", edgecolors="0.8", linewidths=0.4)
    colours = plt.get_cmap("tab10")
    history = first.history.with_end()
    k = min(k, len(history.t) - 1)
    alive = ~np.isnan(history.evader_position[k, :, 0])
    ax.scatter(*history.evader_position[k, alive].T, s=160, facecolors="none", edgecolors="tab:red", linewidths=1.5)
    for policy, result in results.items():
        h = result.history.with_end()
        kk = min(k, len(h.t) - 1)
        for i, (position, track) in enumerate(zip(h.pursuer_position[kk], h.assignment[kk])):
            colour = colours(track % 10) if track >= 0 else "0.5"
            ax.scatter(*position, marker=POLICIES[policy], s=36, color=colour, edgecolors="black", linewidths=0.4)
            if track >= 0:
                ax.plot(*np.stack([position, h.reference_position[kk, i]]).T, color=colour, lw=0.6,
                        ls="-" if policy == "bottleneck" else ":")
        done = sum(t <= history.t[k] + 1e-9 for t in result.capture_times)
        ax.text(0.02, 0.97 - 0.06 * list(results).index(policy), f"{policy}: {done} captured",
                transform=ax.transAxes, fontsize=7, va="top")
    ax.set(xlim=(0, width), ylim=(0, height), aspect="equal", title=f"t = {history.t[k]:.0f} s")
    ax.tick_params(labelsize=6)


def make(out: Path, seed: int) -> list[Path]:
    """Play the scenario under both policies and save the snapshots and the two summaries."""
    results = {policy: run(fig6_config(seed, policy)) for policy in POLICIES}
    region = fig6_config(seed, "bottleneck").region
    longest = max(len(r.history.with_end().t) for r in results.values())
    scans = np.linspace(0, longest - 1, 6).round().astype(int)
    fig, axes = plt.subplots(2, 3, figsize=(11, 7.5))
    for ax, k in zip(axes.flat, scans):
        _snapshot(ax, results, int(k), region.width, region.height)
    fig.suptitle("Fig. 6: greedy (diamonds) and bottleneck (squares) pursuers, evaders (circles), "
                 f"seed {seed}", fontsize=10)
    fig.tight_layout()
    picture = out / "fig6.png"
    fig.savefig(picture, dpi=130)
    plt.close(fig)
    table = out / "fig6.txt"
    table.write_text("".join(f"{policy}: {r.summary()}\n" for policy, r in results.items()))
    return [picture, table]
