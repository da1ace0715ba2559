"""An animation of a game, one frame per scan and one at its end, through matplotlib's movie writers.

``.gif`` uses Pillow (always present with matplotlib); ``.mp4`` needs ffmpeg on the PATH.
"""

from __future__ import annotations

from collections.abc import Sequence
from pathlib import Path

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.animation import FFMpegWriter, FuncAnimation, PillowWriter  # noqa: E402

from pegsn.errors import PegsnError  # noqa: E402
from pegsn.sim.result import GameResult  # noqa: E402
from pegsn.viz.plot import draw_obstacles  # noqa: E402

WRITERS = {".gif": PillowWriter, ".mp4": FFMpegWriter}


def movie_writer(name: str) -> type:
    """The writer class for a movie file name, or a PegsnError naming what is allowed."""
    writer_class = WRITERS.get(Path(name).suffix)
    if writer_class is None:
        raise PegsnError(f"--animate: the file name must end in {' or '.join(WRITERS)}, got {name!r}")
    if not writer_class.isAvailable():
        raise PegsnError(f"--animate: no {Path(name).suffix} writer on this machine (mp4 needs ffmpeg); use .gif")
    return writer_class


def animate_game(result: GameResult, path: str | Path, *, width: float, height: float,
                 obstacles: Sequence[tuple[float, float, float]] = (), fps: int = 10) -> Path:
    """Write the game as a movie, a frame per scan and one at the game's end; the format follows
    the suffix of ``path`` (.gif or .mp4)."""
    path = Path(path)
    writer_class = movie_writer(path.name)
    history = result.history.with_end()
    fig, ax = plt.subplots(figsize=(6, 6))
    ax.set(xlim=(0, width), ylim=(0, height), aspect="equal", xlabel="x [m]", ylabel="y [m]")
    draw_obstacles(ax, obstacles)
    ax.scatter(*result.nodes.T, s=3, facecolors="none", edgecolors="0.8", linewidths=0.5)
    evaders = ax.scatter([], [], s=80, facecolors="none", edgecolors="tab:red", linewidths=1.5, label="evaders")
    tracks = ax.scatter([], [], s=12, color="tab:orange", label="tracks")
    pursuers = ax.scatter([], [], s=30, marker="s", color="tab:blue", label="pursuers")
    (links,) = ax.plot([], [], color="lightsteelblue", lw=0.8, ls="--")
    title = ax.set_title("")
    ax.legend(loc="upper right", fontsize=7)

    def draw(k: int):
        alive = ~np.isnan(history.evader_position[k, :, 0])
        evaders.set_offsets(history.evader_position[k, alive].reshape(-1, 2))
        tracks.set_offsets(history.track_state[history.track_scan == k, :2].reshape(-1, 2))
        pursuers.set_offsets(history.pursuer_position[k])
        assigned = history.assignment[k] >= 0
        segments = np.stack([history.pursuer_position[k, assigned], history.reference_position[k, assigned]], 1)
        gaps = np.full((len(segments), 1, 2), np.nan)
        links.set_data(*np.concatenate([segments, gaps], axis=1).reshape(-1, 2).T)
        done = sum(t <= history.t[k] + 1e-9 for t in result.capture_times)
        title.set_text(f"t = {history.t[k]:.1f} s, {done}/{result.evaders} captured")
        return evaders, tracks, pursuers, links, title

    movie = FuncAnimation(fig, draw, frames=len(history.t), blit=False)
    movie.save(path, writer=writer_class(fps=fps))
    plt.close(fig)
    return path
