"""The paper's Fig. 6: 5 evaders and 5 pursuers in the 400-node network, greedy beside bottleneck.

Evaders appear during the first 30 s and some leave (exponential lifetimes), so the
assignment changes as they come and go. Both policies play the same evader paths and
the same sensor noise (common random numbers) until their pursuers first act differently.
One row of snapshots per policy, each pursuer in the same colour in every panel, with a
line to the reference it flies to; the last panel of a row is its game's end, with every
capture. The headline numbers (captures, when the last came, energy) head each row and
make ``fig6.md``.
"""

from __future__ import annotations

from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.lines import Line2D  # noqa: E402

from pegsn import config as configuration  # noqa: E402
from pegsn.sim import GameResult, run  # noqa: E402
from pegsn.viz.plot import pursuer_colour  # noqa: E402

SCENARIO = ["evaders.appear_within_s=30", "evaders.mean_lifetime_s=150", "sim.duration_s=150"]
POLICIES = ("greedy", "bottleneck")
PANELS = 5


def fig6_config(seed: int, policy: str, extra: list[str] = ()) -> configuration.Config:
    """The Fig. 6 scenario under assignment ``policy``, on top of the defaults."""
    return configuration.load(overrides=[*SCENARIO, f"assignment.method={policy}", *extra], seed=seed)


def headline(result: GameResult) -> dict:
    """What a row of the figure says: captures of evaders seen, the last capture, those that left."""
    history = result.history.with_end()
    seen = ~np.all(np.isnan(history.evader_position[..., 0]), axis=0)
    caught = {e for _, _, e in result.captures}
    left = [j for j in np.flatnonzero(seen) if j not in caught and np.isnan(history.evader_position[-1, j, 0])]
    return {"captured": result.captured, "evaders": result.evaders, "left_uncaught": len(left),
            "last_capture_s": max(result.capture_times, default=None), "end_s": result.duration_s,
            "capture_times_s": sorted(result.capture_times), "energy_used": float(np.sum(result.energy_used)),
            "min_separation_m": result.min_separation, "collisions": result.collisions}


def _row_title(policy: str, h: dict) -> str:
    last = f", the last at {h['last_capture_s']:.1f} s" if h["last_capture_s"] is not None else ""
    left = f"; {h['left_uncaught']} left the game uncaught" if h["left_uncaught"] else ""
    return (f"{policy}: captured {h['captured']} of {h['evaders']} evaders{last}{left}; "
            f"energy {h['energy_used']:.0f}, game over at {h['end_s']:.1f} s")


def _snapshot(ax, result: GameResult, k: int, width: float, height: float) -> None:
    """Scene ``k`` of a game (a scan or its end): network, evaders, pursuers with references, captures."""
    history = result.history.with_end()
    t = history.t[k]
    ax.scatter(*result.nodes.T, s=3, facecolors="none", edgecolors="0.82", linewidths=0.4)
    for j in np.flatnonzero(~np.isnan(history.evader_position[k, :, 0])):
        ax.plot(*history.evader_position[: k + 1, j].T, color="tab:red", lw=0.6, alpha=0.5)
        ax.plot(*history.evader_position[k, j], "o", ms=10, mfc="none", mec="tab:red", mew=1.5)
        ax.annotate(f"E{j + 1}", history.evader_position[k, j], xytext=(6, 4), textcoords="offset points",
                    fontsize=6, color="tab:red")
    for i, (position, track) in enumerate(zip(history.pursuer_position[k], history.assignment[k])):
        if track >= 0:
            ax.plot(*np.stack([position, history.reference_position[k, i]]).T, ":", color=pursuer_colour(i), lw=1)
        ax.plot(*history.pursuer_position[: k + 1, i].T, color=pursuer_colour(i), lw=0.7, alpha=0.6)
        ax.plot(*position, "s", ms=6, color=pursuer_colour(i), mec="black", mew=0.4)
    done = [(tc, p, e) for tc, p, e in result.captures if tc <= t + 1e-9]
    for tc, p, e in done:
        ax.plot(*history.pursuer_position_at(tc, p), "X", ms=9, color="black")
    ending = "game's end, " if k == len(history.t) - 1 else ""
    ax.set_title(f"t = {t:.1f} s ({ending}{len(done)} captured)", fontsize=8)
    ax.set(xlim=(0, width), ylim=(0, height), aspect="equal")
    ax.tick_params(labelsize=6)


def make(out: Path, seed: int) -> list[Path]:
    """Play the scenario under both policies; save the snapshots and the table of headline numbers."""
    results = {policy: run(fig6_config(seed, policy)) for policy in POLICIES}
    region = fig6_config(seed, POLICIES[0]).region
    heads = {policy: headline(result) for policy, result in results.items()}
    fig = plt.figure(figsize=(17, 8.9))
    header, *rows = fig.subfigures(len(POLICIES) + 1, 1, height_ratios=[0.06] + [1] * len(POLICIES))
    header.suptitle(f"Fig. 6: greedy against bottleneck assignment, 5 pursuers, evaders appearing in the first "
                    f"30 s and leaving after exponential lifetimes (seed {seed}, the same evaders and noise)",
                    fontsize=11)
    shortest = min(len(r.history.with_end().t) for r in results.values())
    shared = np.linspace(0, shortest - 1, PANELS).round().astype(int)[:-1]  # the same scans in both rows
    for subfigure, (policy, result) in zip(rows, results.items()):
        subfigure.suptitle(_row_title(policy, heads[policy]), fontsize=10, fontweight="bold")
        row = subfigure.subplots(1, PANELS)
        last = len(result.history.with_end().t) - 1
        for ax, k in zip(row, [*shared, last]):
            _snapshot(ax, result, int(k), region.width, region.height)
            ax.set_xlabel("x [m]", fontsize=7)
        row[0].set_ylabel(f"{policy}\ny [m]", fontsize=9)
        subfigure.subplots_adjust(left=0.04, right=0.99, top=0.86, bottom=0.14, wspace=0.12)
    handles = [Line2D([], [], marker="s", color=pursuer_colour(i), mec="black", mew=0.4, label=f"pursuer P{i + 1}")
               for i in range(results[POLICIES[0]].history.pursuer_position.shape[1])] + [
        Line2D([], [], ls=":", color="0.3", label="pursuer -> its reference"),
        Line2D([], [], marker="o", mfc="none", mec="tab:red", color="tab:red", lw=0.6, label="evader (truth) and path"),
        Line2D([], [], marker="X", ls="none", color="black", label="capture"),
        Line2D([], [], marker="o", ls="none", mfc="none", mec="0.7", ms=4, label="sensor node")]
    fig.legend(handles=handles, loc="lower center", ncol=len(handles), fontsize=8, frameon=False)
    picture = out / "fig6.png"
    fig.savefig(picture, dpi=120)
    plt.close(fig)
    table = out / "fig6.md"
    table.write_text(markdown(heads))
    return [picture, table]


def markdown(heads: dict[str, dict]) -> str:
    """The headline numbers, one row per policy."""
    lines = ["| policy | captured | evaders | left uncaught | last capture [s] | game over [s] | energy | "
             "min separation [m] | collisions | capture times [s] |", "|---" * 10 + "|"]
    for policy, h in heads.items():
        last = f"{h['last_capture_s']:.1f}" if h["last_capture_s"] is not None else "-"
        lines.append(f"| {policy} | {h['captured']} | {h['evaders']} | {h['left_uncaught']} | {last} | "
                     f"{h['end_s']:.1f} | {h['energy_used']:.1f} | {h['min_separation_m']:.2f} | {h['collisions']} | "
                     + ", ".join(f"{t:.1f}" for t in h["capture_times_s"]) + " |")
    return "\n".join(lines) + "\n"
