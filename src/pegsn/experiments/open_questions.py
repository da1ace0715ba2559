"""The paper's two open questions (section IX), each a figure over a Monte Carlo sweep.

* ``sn-value``: what a sensor network is worth against on-board sensing (the probabilistic PEGs of
  Hespanha et al. 1999 and Vidal et al. 2002): time to capture all and the fraction captured
  against the number of network nodes (0 = on-board sensing only, range 10 m) and against the
  on-board range (0 = the 400-node network only), at 5 v 5 and 20 v 20, the idle pursuers searching
  the map of undetected evaders by the global-max policy in every mode.
* ``fast-evaders``: capturing fast smart evaders by coordination: capture rate and time to capture
  against the evaders' speed ratio and the pursuers per evader, the paper's one-to-one bottleneck
  beside the Apollonius allocation with the encircle planner, in a bounded region and with open
  edges (an evader that leaves escapes). Capture is interception (``capture_speed`` large): an
  evader faster than the pursuers' reachable speed cannot be matched in velocity.

Each figure is the sweep of the same name in ``examples/sweeps/`` (:data:`SWEEPS`, the same
specification; ``pegsn sweep`` runs it on Dask like any other study), played here through
:func:`pegsn.experiments.sweep.run_sweep` and summarised per point: the mean fraction captured and
the mean time to capture all with Student-t 95% intervals (:func:`~pegsn.experiments.report.mean_interval`;
a game that does not capture all counts at the horizon, so the time is a lower bound where
``all_captured < 1``), and the share of games that captured all. The figure writes ``NAME.png``,
``NAME.json`` (every point and interval), ``NAME.md`` (a table) and the sweep's rows.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any

import numpy as np

from pegsn.experiments.report import mean_interval
from pegsn.experiments.sweep import SweepSpec, build_sweep, run_sweep

FAST_GAME = {"planning.method": "none", "following.method": "none", "tracking.method": "gnn"}
"""What every game of both studies shares: the safety layers off and the light tracker (the question is
sensing and coordination, and two cores must play thousands of games)."""

SWEEPS: dict[str, dict[str, Any]] = {
    "sn-value": {
        "seeds": 100,
        "set": {**FAST_GAME, "sim.duration_s": 120.0, "search.method": "global-max"},
        "points": [{"pursuers.count": size, "evaders.count": size, **sensing} for size in (5, 20) for sensing in
                   [{"sensing.mode": "onboard", "sensing.onboard_range": r} for r in (5.0, 10.0, 20.0)]
                   + [{"sensing.mode": "network", "network.n_nodes": n} for n in (25, 100, 400, 1600)]],
    },
    "fast-evaders": {
        "seeds": 100,
        "set": {**FAST_GAME, "sim.duration_s": 120.0, "evaders.count": 2, "evaders.model": "escape",
                "evaders.speed_max": 1.0, "pursuers.model": "double-integrator", "pursuers.max_speed": 1.0,
                "pursuers.capture_speed": 100.0},
        "grid": {"evaders.speed_ratio": [0.8, 1.0, 1.2, 1.5], "region.edges": ["bounded", "open"]},
        "points": [{"pursuers.count": 2 * k, "assignment.method": "bottleneck-min-sum", "planning.method": "none"}
                   for k in (1, 2, 3, 4)]
        + [{"pursuers.count": 2 * k, "assignment.method": "apollonius", "planning.method": "encircle"}
           for k in (2, 3, 4)],
    },
}
"""The two studies' sweep specifications (``examples/sweeps/sn_value.toml`` and ``fast_evaders.toml``)."""


def spec(name: str, seeds: int | None = None, seed_start: int = 0) -> SweepSpec:
    """The sweep of figure ``name``, with ``seeds`` paired seeds from ``seed_start`` if given."""
    data = dict(SWEEPS[name])
    if seeds is not None:
        data["seeds"] = seeds
    data["seed_start"] = seed_start
    return SweepSpec.model_validate(data)


def summarise(rows: list[dict[str, Any]], horizon_s: float) -> list[dict[str, Any]]:
    """One entry per point: its overrides, n, and the intervals of the fraction captured, of the time
    to capture all (a game that did not counts at the horizon ``horizon_s``, also when it ended sooner
    because its evaders escaped), and the share that captured all."""
    points: dict[int, list[dict[str, Any]]] = {}
    for row in rows:
        if row["error"] is None:
            points.setdefault(row["point"], []).append(row)
    out = []
    for point, games in sorted(points.items()):
        fraction = np.array([g["captured"] / max(g["evaders"], 1) for g in games])
        time_all = np.array([g["time_to_capture_all"] if g["time_to_capture_all"] is not None else horizon_s
                             for g in games])
        everyone = np.array([float(g["all_captured"]) for g in games])
        overrides = {k: v for k, v in games[0].items() if "." in k}
        out.append({"point": point, "label": games[0]["label"], **overrides, "n": len(games),
                    "seeds": sorted(g["seed"] for g in games),
                    "fraction_captured": vars(mean_interval(fraction)),
                    "time_to_capture_all": vars(mean_interval(time_all)),
                    "all_captured": vars(mean_interval(everyone))})
    return out


def _cell(interval: dict[str, float], digits: int = 2) -> str:
    if not np.isfinite(interval["lo"]):
        return f"{interval['mean']:.{digits}f}"
    return f"{interval['mean']:.{digits}f} [{interval['lo']:.{digits}f}, {interval['hi']:.{digits}f}]"


def markdown(summary: list[dict[str, Any]], keys: list[str], sentence: str) -> str:
    """The summary as a Markdown table over ``keys`` columns, the answering sentence first."""
    head = keys + ["n", "fraction captured", "time to capture all [s]", "all captured"]
    lines = [sentence, "", "| " + " | ".join(head) + " |", "|" + "---|" * len(head)]
    for row in summary:
        cells = [str(row.get(k, "")) for k in keys] + [
            str(row["n"]), _cell(row["fraction_captured"]), _cell(row["time_to_capture_all"], 1),
            _cell(row["all_captured"])]
        lines.append("| " + " | ".join(cells) + " |")
    return "\n".join(lines) + "\n"


def _errorbar(ax, x, rows, metric, **style) -> None:
    mean = np.array([r[metric]["mean"] for r in rows])
    low = np.nan_to_num(mean - np.array([r[metric]["lo"] for r in rows]))
    high = np.nan_to_num(np.array([r[metric]["hi"] for r in rows]) - mean)
    ax.errorbar(x, mean, yerr=[low, high], capsize=3, marker="o", **style)


# ----------------------------------------------------------------------------- sn-value


def sn_value_sentence(summary: list[dict[str, Any]], size: int = 5) -> str:
    """How many nodes one metre of on-board range is worth, and where the network stops paying.

    Each on-board range's mean time to capture all is matched to the node count with the same time
    (interpolated in log nodes between the network points); the nodes per metre are the slope of
    that count from the shortest to the longest range. The network stops paying at the first
    quadrupling of its nodes that saves less than 10% of the time.
    """
    def time_of(key: str, value) -> float | None:
        return next((row["time_to_capture_all"]["mean"] for row in summary
                     if row.get("pursuers.count") == size and row.get(key) == value), None)

    nodes = [(n, time_of("network.n_nodes", n)) for n in (25, 100, 400, 1600)]
    ranges = [(r, time_of("sensing.onboard_range", r)) for r in (5.0, 10.0, 20.0)]
    nodes, ranges = [x for x in nodes if x[1] is not None], [x for x in ranges if x[1] is not None]
    if len(nodes) < 2 or len(ranges) < 2:
        return "Too few points to answer."
    order = np.argsort([t for _, t in nodes])
    t_sorted = np.array([nodes[i][1] for i in order])
    log_n = np.log([nodes[i][0] for i in order])
    equivalent = [(r, float(np.exp(np.interp(t, t_sorted, log_n)))) for r, t in ranges]
    (r0, n0), (r1, n1) = equivalent[0], equivalent[-1]
    per_metre = (n1 - n0) / (r1 - r0)
    clipped = any(t < t_sorted[0] or t > t_sorted[-1] for _, t in ranges)
    stop = next((b for (a, ta), (b, tb) in zip(nodes, nodes[1:]) if ta - tb < 0.1 * ta), None)
    where = (f"the network stops paying at {stop // 4} nodes (quadrupling them saves < 10% of the time)"
             if stop else "every quadrupling of the nodes up to 1600 still saves >= 10% of the time")
    return (f"At {size} v {size}, one metre of on-board range is worth about {per_metre:.0f} network nodes"
            + (" (beyond the network points' span: a bound)" if clipped else "") + f", and {where}.")


def draw_sn_value(summary: list[dict[str, Any]], out: Path) -> list[Path]:
    """Time and fraction captured against nodes and on-board range: ``sn-value.png|json|md`` in ``out``."""
    sentence = sn_value_sentence(summary)
    fig, axes = _axes()
    for size, style in ((5, {"color": "tab:blue"}), (20, {"color": "tab:red"})):
        net = [r for r in summary if r["pursuers.count"] == size and r["sensing.mode"] == "network"]
        onb = [r for r in summary if r["pursuers.count"] == size and r["sensing.mode"] == "onboard"]
        net400 = [r for r in net if r["network.n_nodes"] == 400]
        onb10 = [r for r in onb if r["sensing.onboard_range"] == 10.0]
        for row, metric in enumerate(("time_to_capture_all", "fraction_captured")):
            _errorbar(axes[row, 0], [0] + [r["network.n_nodes"] for r in net], onb10 + net, metric,
                      label=f"{size} v {size}", **style)
            _errorbar(axes[row, 1], [0] + [r["sensing.onboard_range"] for r in onb], net400 + onb, metric,
                      label=f"{size} v {size}", **style)
    for ax in axes[:, 0]:
        ax.set_xscale("symlog", linthresh=25)
        ax.set_xlabel("network nodes (0: on-board sensing only, range 10 m)")
    for ax in axes[:, 1]:
        ax.set_xlabel("on-board range [m] (0: the 400-node network only)")
    axes[0, 0].set_ylabel("time to capture all [s] (not all: the horizon)")
    axes[1, 0].set_ylabel("fraction captured")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _write("sn-value", "What a sensor network is worth", out, fig, summary, sentence,
                  ["pursuers.count", "sensing.mode", "network.n_nodes", "sensing.onboard_range"])


# ----------------------------------------------------------------------------- fast-evaders


def fast_evaders_sentence(summary: list[dict[str, Any]]) -> str:
    """Where coordination captures fast evaders that one-to-one does not (bounded region)."""
    def rate(ratio, method, k, edges="bounded"):
        for row in summary:
            if (row["evaders.speed_ratio"] == ratio and row["assignment.method"] == method
                    and row["pursuers.count"] == 2 * k and row["region.edges"] == edges):
                return row["fraction_captured"]["mean"]
        return None

    best = []
    for ratio in (1.2, 1.5):
        one = rate(ratio, "bottleneck-min-sum", 4)
        coord = rate(ratio, "apollonius", 4)
        if one is not None and coord is not None:
            best.append(f"at speed ratio {ratio:g} four pursuers per evader capture {coord:.0%} coordinated "
                        f"against {one:.0%} one-to-one")
    return ("In a bounded region " + "; ".join(best) + ".") if best else "Too few points to answer."


def draw_fast_evaders(summary: list[dict[str, Any]], out: Path) -> list[Path]:
    """Capture rate and time against speed ratio and pursuers per evader: ``fast-evaders.png|json|md``."""
    sentence = fast_evaders_sentence(summary)
    fig, axes = _axes()
    colours = {1: "tab:gray", 2: "tab:blue", 3: "tab:green", 4: "tab:red"}
    for col, edges in enumerate(("bounded", "open")):
        for method, line in (("bottleneck-min-sum", "--"), ("apollonius", "-")):
            for k, colour in colours.items():
                rows = sorted((r for r in summary if r["region.edges"] == edges and r["assignment.method"] == method
                               and r["pursuers.count"] == 2 * k), key=lambda r: r["evaders.speed_ratio"])
                if not rows:
                    continue
                x = [r["evaders.speed_ratio"] for r in rows]
                name = "one-to-one" if method != "apollonius" else "coordinated"
                for row, metric in enumerate(("fraction_captured", "time_to_capture_all")):
                    _errorbar(axes[row, col], x, rows, metric, color=colour, linestyle=line,
                              label=f"{k} per evader, {name}")
        axes[0, col].set_title(f"{edges} region", fontsize=9)
        axes[1, col].set_xlabel("evaders' speed and acceleration / the pursuers'")
    axes[0, 0].set_ylabel("fraction captured")
    axes[1, 0].set_ylabel("time to capture all [s] (not all: the horizon)")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
    axes[0, 1].legend(fontsize=7)
    return _write("fast-evaders", "Fast smart evaders, 2 of them", out, fig, summary, sentence,
                  ["region.edges", "evaders.speed_ratio", "pursuers.count", "assignment.method"])


# ----------------------------------------------------------------------------- shared


def make(name: str, out: Path, seed: int, seeds: int | None = None, workers: int | None = 1) -> list[Path]:
    """``pegsn figure NAME``: play the sweep of ``name`` (``seeds`` paired seeds from ``seed``) into
    ``out/sweep`` on ``workers`` local processes, then draw it into ``out``."""
    from pegsn.experiments.report import load_results

    outcome = run_sweep(build_sweep(spec(name, seeds, seed)), out / "sweep", workers=workers, progress=True)
    draw = draw_sn_value if name == "sn-value" else draw_fast_evaders
    rows = load_results(outcome.results).rows
    return [outcome.results] + draw(summarise(rows, SWEEPS[name]["set"]["sim.duration_s"]), out)


def _axes():
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(2, 2, figsize=(11, 8), sharey="row")


def _write(name: str, title: str, out: Path, fig, summary, sentence: str, keys: list[str]) -> list[Path]:
    """Title the figure with its seeds and sentence; write ``NAME.png``, ``.json`` and ``.md``."""
    import matplotlib.pyplot as plt

    n = min(r["n"] for r in summary)
    fig.suptitle(f"{title} (mean, 95% interval, {n}+ paired seeds per point)\n{sentence}", fontsize=9)
    fig.tight_layout()
    png, js, md = out / f"{name}.png", out / f"{name}.json", out / f"{name}.md"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    js.write_text(json.dumps({"figure": name, "sentence": sentence, "points": summary}, indent=2) + "\n")
    md.write_text(markdown(summary, keys, sentence))
    return [png, js, md]
