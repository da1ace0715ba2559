"""Collision-avoidance scenarios for sections VI-VII: head-on swaps, a crowded ring, the 5 v 5 game.

Each scenario is played with and without each safety layer (``MODES``): no layer, the MPC follower
only, the sequential planner only (its trajectories tracked by the MPC follower with the potential
field off), and both. Reported per game: ``collisions`` (pairs coming closer than epsilon),
``min_separation`` [m], ``time_to_capture_all`` [s], ``energy`` (eq. 9, summed).

The swap and ring scenes isolate the safety layers from sensing: pursuers ``i`` start on a circle
and are sent to the antipode of their start, where a resting evader waits that the base station
knows exactly (a perfect track); the pursuers are the abstract double integrator (7)-(9). Seeds
jitter the starts and goals by ``JITTER`` m. The 5 v 5 game is the full hierarchy of
:func:`pegsn.sim.run`.
"""

from __future__ import annotations

import json
from collections.abc import Callable, Iterable
from dataclasses import dataclass
from pathlib import Path

import numpy as np
from scipy.spatial.distance import pdist, squareform

from pegsn import config as configuration
from pegsn.config import Config
from pegsn.dynamics.double_integrator import DoubleIntegratorSwarm
from pegsn.following import make_follower
from pegsn.planning import References, make_planner
from pegsn.sim.game import SafetyCounter, captures_at
from pegsn.tracking.base import Track

JITTER = 0.5
"""Uniform jitter [m] of each start and goal coordinate, per seed."""

MODES: dict[str, list[str]] = {
    "none": ["planning.method=none", "following.method=none"],
    "follower": ["planning.method=none", "following.method=mpc"],
    "planner": ["planning.method=sequential", "following.method=mpc", "following.potential_gain=0"],
    "both": ["planning.method=sequential", "following.method=mpc"],
}


MODE_LABELS = {"none": "no safety layer", "follower": "MPC follower only", "planner": "planner only",
               "both": "planner and MPC follower"}


@dataclass(frozen=True, kw_only=True)
class Scene:
    """Pursuers (P, 4) at rest and their goals (P, 2): pursuer i is sent after a resting evader at goal i."""

    start: np.ndarray
    goal: np.ndarray


def ring(n: int, radius: float, rng: np.random.Generator, jitter: float = JITTER, turn: bool = True) -> Scene:
    """``n`` pursuers evenly on a circle of ``radius`` [m] about (50, 50), each sent to its antipode;
    ``n = 2`` is the head-on swap. Starts and goals are jittered uniformly by ``jitter`` [m]; the ring
    is turned by a uniform angle if ``turn`` (else the first pursuer starts on the +x axis)."""
    angle = 2 * np.pi * np.arange(n) / n + (rng.uniform(0, 2 * np.pi) if turn else 0.0)
    unit = np.column_stack([np.cos(angle), np.sin(angle)])
    start = 50.0 + radius * unit + rng.uniform(-jitter, jitter, (n, 2))
    goal = 50.0 - radius * unit + rng.uniform(-jitter, jitter, (n, 2))
    return Scene(start=np.hstack([start, np.zeros((n, 2))]), goal=goal)


def play_scene(scene: Scene, config: Config, *, keep_path: bool = False) -> dict:
    """Play one scene under ``config``'s planner and follower; returns its metrics (and the path).

    Not a :class:`pegsn.sim.Game`: the scene fixes what a game draws or decides (the starts, resting
    evaders known exactly, pursuer i sent after evader i) and counts a capture only by a pursuer's own
    evader; it shares the game's parts that it plays (planner, follower, :class:`SafetyCounter`,
    :func:`captures_at`)."""
    n = len(scene.start)
    pursuers = DoubleIntegratorSwarm(scene.start, u_max=config.pursuers.u_max,
                                     energy_budget=config.pursuers.energy_budget)
    planner, follower = make_planner(config), make_follower(config)
    safety = SafetyCounter(config.pursuers.safe_distance)
    evaders = np.hstack([scene.goal, np.zeros((n, 2))])
    free = np.ones(n, dtype=bool)
    done_at = np.full(n, np.nan)
    dt, per_scan = config.sim.dt_s, config.sim.steps_per_scan
    references: References | None = None
    path = [pursuers.state[:, :2].copy()]
    for k in range(int(np.ceil(config.sim.duration_s / dt))):
        t = k * dt
        if not free.any():
            break
        if k % per_scan == 0:
            live = np.flatnonzero(free)
            tracks = [Track(track_id=int(j), state=evaders[j], covariance=np.eye(4), t=t, age=1) for j in live]
            assignment = np.full(n, -1)
            assignment[live] = np.arange(len(live))  # pursuer i is sent after evader i
            references = planner.plan(t, pursuers.state, tracks, assignment)
        pursuers.apply(follower.control(t, pursuers.state, references), dt)
        safety.step(pursuers.state)
        if keep_path:
            path.append(pursuers.state[:, :2].copy())
        live = np.flatnonzero(free)
        for i, j in captures_at(pursuers.state[live], evaders[live], config.pursuers.capture_radius,
                                config.pursuers.capture_speed):
            if live[i] == live[j]:
                free[live[i]] = False
                done_at[live[i]] = t + dt
                references = references.held_at(live[i], pursuers.state[live[i]], t + dt)
    result = {"collisions": safety.collisions, "min_separation": safety.min_separation,
              "time_to_capture_all": float(np.max(done_at)) if not free.any() else None,
              "energy": float(np.sum(pursuers.energy_used))}
    if keep_path:
        result["path"] = np.array(path)
    return result


def play_game(config: Config) -> dict:
    """The full 5 v 5 game of :func:`pegsn.sim.run`, in the same metrics."""
    from pegsn.sim import run

    summary = run(config).summary()
    return {"collisions": summary["collisions"], "min_separation": summary["min_separation"],
            "time_to_capture_all": summary["time_to_capture_all"], "energy": summary["energy_used"]}


SCENARIOS: dict[str, tuple[Callable[[np.random.Generator], Scene] | None, list[str]]] = {
    "swap": (lambda rng: ring(2, 20.0, rng, turn=False), ["sim.duration_s=60"]),
    "cross3": (lambda rng: ring(3, 20.0, rng, turn=False), ["sim.duration_s=60"]),
    "ring": (lambda rng: ring(20, 25.0, rng), ["sim.duration_s=80"]),
    "game": (None, ["sim.duration_s=150", "pursuers.model=double-integrator"]),
}


def scenario_config(name: str, mode: str, seed: int, extra: Iterable[str] = ()) -> Config:
    return configuration.load(overrides=[*SCENARIOS[name][1], *MODES[mode], *extra], seed=seed)


def play(name: str, mode: str, seed: int, extra: Iterable[str] = ()) -> dict:
    """One game of scenario ``name`` in ``mode`` at ``seed``: the scene's seed draws its jitter."""
    config = scenario_config(name, mode, seed, extra)
    make = SCENARIOS[name][0]
    if make is None:
        return play_game(config)
    return play_scene(make(np.random.default_rng(seed)), config)


def monte_carlo(name: str, seeds: Iterable[int], modes: Iterable[str] = tuple(MODES),
                progress: Callable[[], None] | None = None, extra: Iterable[str] = ()) -> dict[str, list[dict]]:
    """Every mode of scenario ``name`` at every seed (paired: the same seeds for every mode), each under
    the overrides ``extra`` too (``section.key=value``, after the scenario's and the mode's)."""
    extra = list(extra)
    rows: dict[str, list[dict]] = {mode: [] for mode in modes}
    for seed in seeds:
        for mode in rows:
            rows[mode].append({"seed": seed, **play(name, mode, seed, extra)})
            if progress is not None:
                progress()
    return rows


def summarise(rows: dict[str, list[dict]]) -> dict[str, dict]:
    """Per mode: games, games with a collision, collisions, min separation (min and median), median time
    to capture all and its median paired penalty against mode ``none``, median energy."""
    base = {row["seed"]: row["time_to_capture_all"] for row in rows.get("none", [])}
    table = {}
    for mode, games in rows.items():
        times = [g["time_to_capture_all"] for g in games if g["time_to_capture_all"] is not None]
        penalty = [g["time_to_capture_all"] / base[g["seed"]] - 1 for g in games
                   if g["time_to_capture_all"] is not None and base.get(g["seed"])]
        separation = [g["min_separation"] for g in games if g["min_separation"] is not None]
        table[mode] = {
            "games": len(games),
            "games_with_collision": sum(g["collisions"] > 0 for g in games),
            "collisions": sum(g["collisions"] for g in games),
            "min_separation_min": float(np.min(separation)) if separation else None,
            "min_separation_median": float(np.median(separation)) if separation else None,
            "all_captured": len(times),
            "time_to_capture_all_median": float(np.median(times)) if times else None,
            "penalty_median": float(np.median(penalty)) if penalty else None,
            "energy_median": float(np.median([g["energy"] for g in games])),
        }
    return table


def plot_scene(scene: Scene, paths: dict[str, np.ndarray], out: Path, safe_distance: float) -> Path:
    """The pursuers' paths of one scene under each mode, side by side, each pursuer in its own colour."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    from matplotlib.lines import Line2D

    from pegsn.viz.plot import pursuer_colour

    fig, axes = plt.subplots(1, len(paths), figsize=(4 * len(paths), 4.6), squeeze=False)
    for ax, (mode, path) in zip(axes[0], paths.items()):
        for i in range(path.shape[1]):
            ax.plot(path[:, i, 0], path[:, i, 1], lw=0.9, color=pursuer_colour(i))
        ax.plot(scene.start[:, 0], scene.start[:, 1], "ko", ms=3)
        ax.plot(scene.goal[:, 0], scene.goal[:, 1], "rx", ms=5)
        gaps = np.array([pdist(p).min() for p in path]) if path.shape[1] > 1 else np.array([np.inf])
        if np.isfinite(gaps.min()):  # the two pursuers at their closest approach, joined
            at = path[int(np.argmin(gaps))]
            distance = squareform(pdist(at)) + np.diag(np.full(len(at), np.inf))
            ax.plot(*at[list(np.unravel_index(np.argmin(distance), distance.shape))].T, color="black", lw=2.5)
        ax.set_title(f"{MODE_LABELS[mode]}\nmin separation {gaps.min():.2f} m (epsilon {safe_distance:g} m)",
                     fontsize=9, color="tab:red" if gaps.min() < safe_distance else "black")
        ax.set(xlabel="x [m]", ylabel="y [m]")
        ax.set_aspect("equal", adjustable="datalim")
        ax.tick_params(labelsize=7)
    handles = [Line2D([], [], color=pursuer_colour(0), label="pursuer paths (one colour each)"),
               Line2D([], [], marker="o", ls="none", color="black", ms=3, label="start"),
               Line2D([], [], marker="x", ls="none", color="tab:red", label="goal (a resting evader)"),
               Line2D([], [], color="black", lw=2.5, label="closest approach")]
    fig.legend(handles=handles, loc="lower center", ncol=4, fontsize=8, frameon=False)
    fig.tight_layout(rect=(0, 0.07, 1, 1))
    fig.savefig(out, dpi=120)
    plt.close(fig)
    return out


def make_scene_figure(name: str) -> Callable[[Path, int], list[Path]]:
    """A ``pegsn figure`` maker: one scene of ``name`` at the seed, every mode, paths and metrics."""

    def make(out: Path, seed: int) -> list[Path]:
        scene = SCENARIOS[name][0](np.random.default_rng(seed))
        runs = {mode: play_scene(scene, scenario_config(name, mode, seed), keep_path=True) for mode in MODES}
        figure = plot_scene(scene, {mode: r.pop("path") for mode, r in runs.items()}, out / f"{name}.png",
                            scenario_config(name, "none", seed).pursuers.safe_distance)
        data = out / f"{name}.json"
        data.write_text(json.dumps(runs, indent=2) + "\n")
        return [figure, data]

    return make


COLUMNS = {"games": "games", "games_with_collision": "with a collision", "collisions": "collisions",
           "min_separation_min": "min separation [m]", "min_separation_median": "median min separation [m]",
           "all_captured": "all captured", "time_to_capture_all_median": "median time to capture all [s]",
           "penalty_median": "median time penalty vs none", "energy_median": "median energy"}


def table_cells(table: dict[str, dict]) -> tuple[list[str], list[list[str]]]:
    """:func:`summarise`'s table as strings: a header of the modes, then one row per quantity."""
    def cell(key: str, value) -> str:
        if value is None:
            return "-"
        if key == "penalty_median":
            return f"{value:+.1%}"
        return f"{value:.3g}" if isinstance(value, float) else str(value)

    return (["", *(MODE_LABELS[mode] for mode in table)],
            [[label, *(cell(key, row[key]) for row in table.values())] for key, label in COLUMNS.items()])


def markdown(table: dict[str, dict]) -> str:
    header, rows = table_cells(table)
    return "\n".join("| " + " | ".join(row) + " |" for row in [header, ["---"] * len(header), *rows]) + "\n"


def write_study(name: str, seeds: int, out: Path, modes: Iterable[str] = tuple(MODES),
                progress: Callable[[int], Callable[[], None]] | None = None,
                extra: Iterable[str] = ()) -> tuple[list[Path], dict[str, dict]]:
    """Play ``seeds`` seeds of scenario ``name`` in every mode, under the overrides ``extra`` too; write
    ``NAME-games.json`` (one row per game), ``NAME-table.json`` (:func:`summarise`) and ``NAME-table.md``;
    return the paths and the table. ``progress(total)`` returns a tick callback."""
    modes = list(modes)
    tick = progress(seeds * len(modes)) if progress is not None else None
    rows = monte_carlo(name, range(seeds), modes, tick, extra)
    table = summarise(rows)
    games, data, text = out / f"{name}-games.json", out / f"{name}-table.json", out / f"{name}-table.md"
    games.write_text(json.dumps(rows) + "\n")
    data.write_text(json.dumps(table, indent=2) + "\n")
    text.write_text(markdown(table))
    return [games, data, text], table
