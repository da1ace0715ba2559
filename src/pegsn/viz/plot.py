"""Pictures of a game: they read a :class:`~pegsn.sim.result.GameResult`, never the simulation."""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from pegsn.sim.result import GameResult  # noqa: E402


def pursuer_colour(i: int):
    """Pursuer ``i``'s colour, the same in every panel and every policy of a figure (tab10, then tab20)."""
    return plt.get_cmap("tab10")(i % 10) if i < 10 else plt.get_cmap("tab20")(i % 20)


def draw_obstacles(ax, obstacles: Sequence[tuple[float, float, float]]) -> None:
    """Static circular obstacles (x, y, radius) [m] as grey discs, labelled once in the legend."""
    for n, (x, y, radius) in enumerate(obstacles):
        ax.add_patch(plt.Circle((x, y), radius, facecolor="0.8", edgecolor="0.45", zorder=1,
                                label="obstacles" if n == 0 else None))


def plot_game(result: GameResult, path: str | Path, *, width: float, height: float,
              obstacles: Sequence[tuple[float, float, float]] = ()) -> Path:
    """Save the x-y picture of a game: network, obstacles, true evader paths, tracks, pursuers, captures."""
    history = result.history.with_end()
    fig, ax = plt.subplots(figsize=(7.5, 7.5))
    draw_obstacles(ax, obstacles)
    ax.scatter(*result.nodes.T, s=4, facecolors="none", edgecolors="0.75", linewidths=0.5, label="sensor nodes")
    ax.scatter(*result.nodes[result.supernodes].T, s=40, marker="^", color="0.45", label="supernodes")
    false = history.report_false
    ax.scatter(*history.report_position[~false].T, s=3, color="tab:green", alpha=0.25, label="reports")
    ax.scatter(*history.report_position[false].T, s=6, marker="x", color="tab:olive", alpha=0.5,
               label="false alarms")
    for track_id in np.unique(history.track_id):
        states = history.track_state[history.track_id == track_id]
        ax.plot(states[:, 0], states[:, 1], color="tab:orange", lw=1.0, alpha=0.8,
                label="tracks" if track_id == history.track_id.min() else None)
    for j in range(history.evader_position.shape[1]):
        path_j = history.evader_position[:, j]
        ax.plot(path_j[:, 0], path_j[:, 1], color="tab:red", lw=2.0, label="evaders (truth)" if j == 0 else None)
    for i in range(history.pursuer_position.shape[1]):
        path_i = history.pursuer_position[:, i]
        ax.plot(path_i[:, 0], path_i[:, 1], color="tab:blue", lw=1.2, ls="--",
                label="pursuers" if i == 0 else None)
        ax.plot(*path_i[0], marker="s", color="tab:blue", ms=5)
    for t, pursuer, evader in result.captures:
        ax.plot(*history.pursuer_position_at(t, pursuer), marker="*", color="black", ms=12,
                label="captures" if (t, pursuer, evader) == result.captures[0] else None)
    ax.set(xlim=(0, width), ylim=(0, height), aspect="equal", xlabel="x [m]", ylabel="y [m]")
    done = result.time_to_capture_all
    ax.set_title(f"seed {result.seed}: {result.captured}/{result.evaders} captured"
                 + (f", all by t = {done:.1f} s" if done is not None else ""))
    ax.legend(loc="upper right", fontsize=7, framealpha=0.85)
    fig.tight_layout()
    path = Path(path)
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path
