"""The paper's two open questions (section IX), each a figure over a Monte Carlo sweep.

* ``sn-value``: what a sensor network is worth against on-board sensing (the probabilistic PEGs of
  Hespanha et al. 1999 and Vidal et al. 2002): time to capture all and the fraction captured
  against the number of network nodes (0 = on-board sensing only, range 10 m) and against the
  on-board range (0 = the 400-node network only), at 5 v 5 and 20 v 20, the idle pursuers searching
  the map of undetected evaders by the global-max policy in every mode.
* ``fast-evaders``: capturing fast smart evaders by coordination: capture rate and time to capture
  against the evaders' speed ratio and the pursuers per evader, the paper's one-to-one bottleneck
  beside the Apollonius allocation with the min-area planner, in a bounded region and with open
  edges (an evader that leaves escapes). Capture is interception (``capture_speed`` large): an
  evader faster than the pursuers' reachable speed cannot be matched in velocity.

Each figure is the sweep of the same name in ``examples/sweeps/`` (:data:`SWEEPS`, the same
specification; ``pegsn sweep`` runs it on Dask like any other study), played here through
:func:`pegsn.experiments.sweep.run_sweep` and summarised per point: the mean fraction captured and
the mean time to capture all with Student-t 95% intervals (:func:`~pegsn.experiments.report.mean_interval`;
a game that does not capture all counts at the horizon, so the time is a lower bound where
``all_captured < 1``), and the share of games that captured all; and per point against its
baseline (on-board sensing alone at 10 m; the one-to-one bottleneck) the same over paired seeds
(:func:`paired`). The figure writes ``NAME.png``, ``NAME.json`` (every point, difference and
interval), ``NAME.md`` (the tables) and the sweep's rows; ``--results`` draws a sweep that
``pegsn sweep`` played (resumed with more seeds, or on Dask) instead.
"""

from __future__ import annotations

import json
from pathlib import Path
from typing import Any, Sequence

import numpy as np

from pegsn.errors import PegsnError
from pegsn.experiments.report import mean_interval, wilson_interval
from pegsn.experiments.sweep import SweepSpec, build_sweep, run_sweep

FAST_GAME = {"planning.method": "none", "following.method": "none", "tracking.method": "gnn"}
"""What every game of both studies shares: the safety layers off and the light tracker (the question is
sensing and coordination, and two cores must play thousands of games)."""

NODES = (25, 50, 100, 200, 400, 1600)
"""The network sizes of ``sn-value``: the issue's 25, 100, 400 and 1600, and 50 and 200 between, where
the network's worth falls to that of on-board sensing alone."""

SWEEPS: dict[str, dict[str, Any]] = {
    "sn-value": {
        "seeds": 100,
        "set": {**FAST_GAME, "sim.duration_s": 120.0, "search.method": "global-max"},
        "points": [{"pursuers.count": size, "evaders.count": size, **sensing} for size in (5, 20) for sensing in
                   [{"sensing.mode": "onboard", "sensing.onboard_range": r} for r in (5.0, 10.0, 20.0)]
                   + [{"sensing.mode": "network", "network.n_nodes": n} for n in NODES]],
    },
    "fast-evaders": {
        "seeds": 100,
        "set": {**FAST_GAME, "sim.duration_s": 120.0, "evaders.count": 2, "evaders.model": "escape",
                "evaders.speed_max": 1.0, "pursuers.model": "double-integrator", "pursuers.max_speed": 1.0,
                "pursuers.capture_speed": 100.0},
        "grid": {"evaders.speed_ratio": [0.8, 1.0, 1.2, 1.5], "region.edges": ["bounded", "open"]},
        "points": [{"pursuers.count": 2 * k, "assignment.method": "bottleneck-min-sum", "planning.method": "none"}
                   for k in (1, 2, 3, 4)]
        + [{"pursuers.count": 2 * k, "assignment.method": "apollonius", "planning.method": "min-area"}
           for k in (2, 3, 4)],
    },
    "coordination": {
        "seeds": 100,
        "compare": "planning.method",
        "set": {**FAST_GAME, "sim.duration_s": 120.0, "evaders.count": 2, "evaders.model": "escape",
                "evaders.speed_max": 1.0, "pursuers.count": 8, "pursuers.model": "double-integrator",
                "pursuers.max_speed": 1.0, "pursuers.capture_speed": 100.0, "region.edges": "bounded"},
        "grid": {"evaders.speed_ratio": [1.2, 1.5]},
        "points": [{"assignment.method": "bottleneck-min-sum", "planning.method": "none"}]
        + [{"assignment.method": "apollonius", "planning.method": planner} for planner in ("none", "min-area", "encircle")],
    },
}
"""The studies' sweep specifications (``examples/sweeps/sn_value.toml``, ``fast_evaders.toml`` and
``coordination.toml``: the fast-evaders figure's decisive points, 8 v 2 in the bounded region, with
the Apollonius allocation also without a planner, numbers without coordination, and with encircle)."""


def spec(name: str, seeds: int | None = None, seed_start: int = 0) -> SweepSpec:
    """The sweep of figure ``name``, with ``seeds`` paired seeds from ``seed_start`` if given."""
    data = dict(SWEEPS[name])
    if seeds is not None:
        data["seeds"] = seeds
    data["seed_start"] = seed_start
    return SweepSpec.model_validate(data)


METRICS = ("fraction_captured", "time_to_capture_all", "all_captured")
"""Each game's outcomes the figures summarise (:func:`outcomes`)."""


def outcomes(row: dict[str, Any], horizon_s: float) -> dict[str, float]:
    """A game's fraction captured, time to capture all (a game that did not counts at the horizon
    ``horizon_s``, also when it ended sooner because its evaders escaped) and 1 if it captured all."""
    time_all = row["time_to_capture_all"]
    return {"fraction_captured": row["captured"] / max(row["evaders"], 1),
            "time_to_capture_all": time_all if time_all is not None else horizon_s,
            "all_captured": float(row["all_captured"])}


def _points(rows: list[dict[str, Any]]) -> dict[int, list[dict[str, Any]]]:
    points: dict[int, list[dict[str, Any]]] = {}
    for row in rows:
        if row["error"] is None:
            points.setdefault(row["point"], []).append(row)
    return dict(sorted(points.items()))


def _overrides(row: dict[str, Any]) -> dict[str, Any]:
    """A row's point overrides (a sweep's results hold every point's keys, None where it sets none)."""
    return {k: v for k, v in row.items() if "." in k and v is not None}


def summarise(rows: list[dict[str, Any]], horizon_s: float) -> list[dict[str, Any]]:
    """One entry per point: its overrides, n, its seeds, and the mean and 95% interval of each of
    :data:`METRICS` (:func:`outcomes`; Student-t within the values a game can give, [0, 1] and
    [0, the horizon], Wilson for the share that captured all)."""
    support = {"fraction_captured": (0.0, 1.0), "time_to_capture_all": (0.0, horizon_s)}
    out = []
    for point, games in _points(rows).items():
        values = {m: np.array([outcomes(g, horizon_s)[m] for g in games]) for m in METRICS}
        intervals = {m: wilson_interval(x) if m == "all_captured" else mean_interval(x, support=support[m])
                     for m, x in values.items()}
        out.append({"point": point, "label": games[0]["label"], **_overrides(games[0]), "n": len(games),
                    "seeds": sorted(g["seed"] for g in games), **{m: vars(i) for m, i in intervals.items()}})
    return out


def paired(rows: list[dict[str, Any]], horizon_s: float, baseline) -> list[dict[str, Any]]:
    """Paired differences, point minus its baseline, over the seeds both played.

    ``baseline(overrides) -> overrides | None`` names each point's baseline point by its overrides
    (None: the point has none). One entry per point with a baseline: both labels, n, and the mean
    and 95% interval of the per-seed difference of each of :data:`METRICS`."""
    points = _points(rows)
    by_overrides = {json.dumps(_overrides(games[0]), sort_keys=True): point for point, games in points.items()}
    out = []
    for point, games in points.items():
        wanted = baseline(_overrides(games[0]))
        base = None if wanted is None else by_overrides.get(json.dumps(wanted, sort_keys=True))
        if base is None:
            continue
        theirs = {g["seed"]: outcomes(g, horizon_s) for g in points[base]}
        common = [(outcomes(g, horizon_s), theirs[g["seed"]]) for g in games if g["seed"] in theirs]
        out.append({"point": point, "label": games[0]["label"], "baseline": points[base][0]["label"],
                    **_overrides(games[0]), "n": len(common),
                    **{m: vars(mean_interval(np.array([a[m] - b[m] for a, b in common]))) for m in METRICS}})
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


def _band(ax, interval: dict[str, float], label: str, color: str) -> None:
    """A reference point of another kind as a dashed line at its mean and a band over its interval."""
    ax.axhline(interval["mean"], color=color, linestyle="--", linewidth=1, label=label)
    if np.isfinite(interval["lo"]):
        ax.axhspan(interval["lo"], interval["hi"], color=color, alpha=0.12)


def _errorbar(ax, x, rows, metric, **style) -> None:
    mean = np.array([r[metric]["mean"] for r in rows])
    low = np.nan_to_num(mean - np.array([r[metric]["lo"] for r in rows]))
    high = np.nan_to_num(np.array([r[metric]["hi"] for r in rows]) - mean)
    ax.errorbar(x, mean, yerr=[low, high], capsize=3, marker="o", **style)


# ----------------------------------------------------------------------------- sn-value


def sn_value_baseline(overrides: dict[str, Any]) -> dict[str, Any] | None:
    """A network point's paired baseline: on-board sensing alone at 10 m, the same game size."""
    if overrides.get("sensing.mode") != "network":
        return None
    return {"pursuers.count": overrides["pursuers.count"], "evaders.count": overrides["evaders.count"],
            "sensing.mode": "onboard", "sensing.onboard_range": 10.0}


def sn_value_sentence(summary: list[dict[str, Any]], differences: list[dict[str, Any]], size: int = 5) -> str:
    """How many nodes one metre of on-board range is worth, where the network stops paying, and
    from how many nodes it is worth more than on-board sensing alone at 10 m.

    Each on-board range's mean fraction captured (not the time, which the horizon censors wherever
    not all are caught) is matched to the node count that captures as much (interpolated in log
    nodes between the network points, made non-decreasing); the nodes per metre are the slope of
    that count from the shortest to the longest range. The network stops paying after its last step
    to more nodes that saves at least 10% of the mean time to capture all. Against on-board sensing
    (``differences``, :func:`paired`) a node count is better where the paired difference's 95%
    interval is above 0 in the fraction captured or below 0 in the time, worse where the reverse.
    """
    def mean_of(key: str, value, metric: str) -> float | None:
        return next((row[metric]["mean"] for row in summary
                     if row.get("pursuers.count") == size and row.get(key) == value), None)

    nodes = [(n, mean_of("network.n_nodes", n, "fraction_captured"), mean_of("network.n_nodes", n, "time_to_capture_all"))
             for n in NODES]
    ranges = [(r, mean_of("sensing.onboard_range", r, "fraction_captured")) for r in (5.0, 10.0, 20.0)]
    nodes, ranges = [x for x in nodes if x[1] is not None], [x for x in ranges if x[1] is not None]
    if len(nodes) < 2 or len(ranges) < 2:
        return "Too few points to answer."
    captured = np.maximum.accumulate([f for _, f, _ in nodes])
    log_n = np.log([n for n, _, _ in nodes])
    keep = np.r_[True, np.diff(captured) > 0]  # interp needs increasing abscissae
    equivalent = [(r, float(np.exp(np.interp(f, captured[keep], log_n[keep])))) for r, f in ranges]
    (r0, n0), (r1, n1) = equivalent[0], equivalent[-1]
    per_metre = (n1 - n0) / (r1 - r0)
    clipped = any(f < captured[0] or f > captured[-1] for _, f in ranges)
    paying = [i for i, ((_, _, ta), (_, _, tb)) in enumerate(zip(nodes, nodes[1:])) if ta - tb >= 0.1 * ta]
    if not paying:
        where = f"no step from {nodes[0][0]} to {nodes[-1][0]} nodes saves 10% of the time"
    elif paying[-1] == len(nodes) - 2:
        where = f"every step up to {nodes[-1][0]} nodes still saves >= 10% of the time"
    else:
        stop = nodes[paying[-1] + 1][0]
        where = f"the network stops paying at {stop} nodes (more save < 10% of the time)"
    verdict = {}
    for d in differences:
        if d.get("pursuers.count") == size and "network.n_nodes" in d:
            f, t = d["fraction_captured"], d["time_to_capture_all"]
            verdict[d["network.n_nodes"]] = ("better" if f["lo"] > 0 or t["hi"] < 0 else
                                             "worse" if f["hi"] < 0 or t["lo"] > 0 else "level")
    against = ""
    if verdict:
        better = [n for n, v in sorted(verdict.items()) if v == "better"]
        level = [n for n, v in sorted(verdict.items()) if v == "level"]
        worse = [n for n, v in sorted(verdict.items()) if v == "worse"]
        parts = ([f"beats on-board sensing alone (10 m) from {better[0]} nodes"] if better else
                 ["beats on-board sensing alone (10 m) at no size"])
        parts += [f"matches it at {', '.join(map(str, level))}"] if level else []
        parts += [f"falls below it at {worse[-1]} nodes and fewer"] if worse else []
        against = "; it " + ", ".join(parts) + " (paired 95% intervals)"
    return (f"At {size} v {size}, one metre of on-board range captures as much as about {per_metre:.0f} more network nodes"
            + (" (beyond the network points' span: a bound)" if clipped else "") + f", {where}{against}.")


def draw_sn_value(summary: list[dict[str, Any]], out: Path, differences: list[dict[str, Any]] = ()) -> list[Path]:
    """Time and fraction captured against nodes and on-board range: ``sn-value.png|json|md`` in ``out``;
    ``differences`` (:func:`paired` on :func:`sn_value_baseline`) go into the sentence, JSON and table."""
    sentence = " ".join(sn_value_sentence(summary, differences, size) for size in (5, 20)
                        if any(r["pursuers.count"] == size for r in summary))
    fig, axes = _axes()
    for size, style in ((5, {"color": "tab:blue"}), (20, {"color": "tab:red"})):
        net = [r for r in summary if r["pursuers.count"] == size and r["sensing.mode"] == "network"]
        onb = [r for r in summary if r["pursuers.count"] == size and r["sensing.mode"] == "onboard"]
        net400 = [r for r in net if r["network.n_nodes"] == 400]
        onb10 = [r for r in onb if r["sensing.onboard_range"] == 10.0]
        for row, metric in enumerate(("time_to_capture_all", "fraction_captured")):
            _errorbar(axes[row, 0], [r["network.n_nodes"] for r in net], net, metric, label=f"{size} v {size}", **style)
            _errorbar(axes[row, 1], [r["sensing.onboard_range"] for r in onb], onb, metric,
                      label=f"{size} v {size}", **style)
            for ax, ref, name in ((axes[row, 0], onb10, "on-board only, 10 m"),
                                  (axes[row, 1], net400, "the 400-node network only")):
                if ref:
                    _band(ax, ref[0][metric], label=f"{size} v {size}, {name}", **style)
    for ax in axes[:, 0]:
        ax.set_xscale("log")
        ax.set_xlabel("network nodes (band: on-board sensing only, range 10 m)")
    for ax in axes[:, 1]:
        ax.set_xlabel("on-board range [m] (band: the 400-node network only)")
    axes[0, 0].set_ylabel("time to capture all [s] (not all: the horizon)")
    axes[1, 0].set_ylabel("fraction captured")
    for ax in axes.ravel():
        ax.grid(alpha=0.3)
        ax.legend(fontsize=8)
    return _write("sn-value", "What a sensor network is worth", out, fig, summary, sentence,
                  ["pursuers.count", "sensing.mode", "network.n_nodes", "sensing.onboard_range"], differences)


# ----------------------------------------------------------------------------- fast-evaders


def fast_evaders_baseline(overrides: dict[str, Any]) -> dict[str, Any] | None:
    """A coordinated point's paired baseline: the one-to-one bottleneck with as many pursuers."""
    if overrides.get("assignment.method") != "apollonius":
        return None
    return {**overrides, "assignment.method": "bottleneck-min-sum", "planning.method": "none"}


def fast_evaders_sentence(summary: list[dict[str, Any]], differences: list[dict[str, Any]]) -> str:
    """Where coordination captures fast evaders that one-to-one does not: at each speed ratio above
    1, four pursuers per evader in the bounded region, the coordinated fraction captured beside the
    one-to-one one and their paired difference (``differences``, :func:`paired`)."""
    def row(rows, ratio):
        return next((r for r in rows if r["evaders.speed_ratio"] == ratio and r["pursuers.count"] == 8
                     and r["region.edges"] == "bounded"), None)

    coordinated = [r for r in summary if r["assignment.method"] == "apollonius"]
    best = []
    for ratio in (1.2, 1.5):
        d, coord = row(differences, ratio), row(coordinated, ratio)
        if d is not None and coord is not None:
            dc = d["fraction_captured"]
            best.append(f"at speed ratio {ratio:g} four pursuers per evader capture "
                        f"{coord['fraction_captured']['mean']:.0%} coordinated against "
                        f"{coord['fraction_captured']['mean'] - dc['mean']:.0%} one-to-one "
                        f"(paired difference {dc['mean']:+.2f} [{dc['lo']:+.2f}, {dc['hi']:+.2f}], {d['n']} seeds)")
    return ("In a bounded region " + "; ".join(best) + ".") if best else "Too few points to answer."


def draw_fast_evaders(summary: list[dict[str, Any]], out: Path, differences: list[dict[str, Any]] = ()) -> list[Path]:
    """Capture rate and time against speed ratio and pursuers per evader: ``fast-evaders.png|json|md``;
    ``differences`` (:func:`paired` on :func:`fast_evaders_baseline`) go into the sentence, JSON and table."""
    sentence = fast_evaders_sentence(summary, differences)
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
                name = "one-to-one" if method != "apollonius" else f"coordinated ({rows[0]['planning.method']})"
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
                  ["region.edges", "evaders.speed_ratio", "pursuers.count", "assignment.method", "planning.method"],
                  differences)


# ----------------------------------------------------------------------------- coordination


def group_baseline(overrides: dict[str, Any]) -> dict[str, Any] | None:
    """A coordinated planner's second baseline: the same Apollonius groups with no planner (each
    pursuer flies the capture law at the evader), so the difference is the coordination's alone."""
    if overrides.get("planning.method") in (None, "none"):
        return None
    return {**overrides, "planning.method": "none"}


def coordination_sentence(summary: list[dict[str, Any]], differences: list[dict[str, Any]]) -> str:
    """Per speed ratio, min-area's fraction captured against one-to-one and against the same groups
    without a planner, with their paired differences."""
    def find(rows, ratio, planner, baseline):
        return next((r for r in rows if r["evaders.speed_ratio"] == ratio and r.get("planning.method") == planner
                     and baseline in r.get("baseline", baseline)), None)

    parts = []
    for ratio in sorted({r["evaders.speed_ratio"] for r in summary}):
        point = find(summary, ratio, "min-area", "")
        one = find(differences, ratio, "min-area", "bottleneck-min-sum")
        group = find(differences, ratio, "min-area", "apollonius planning.method=none")
        if point is None or one is None or group is None:
            continue
        cell = lambda d: (f"{d['fraction_captured']['mean']:+.2f} [{d['fraction_captured']['lo']:+.2f}, "
                          f"{d['fraction_captured']['hi']:+.2f}]")
        parts.append(f"at speed ratio {ratio:g} min-area captures {point['fraction_captured']['mean']:.0%}, "
                     f"{cell(one)} against one-to-one and {cell(group)} against the same groups without a planner "
                     f"({one['n']} paired seeds)")
    return ("With 4 pursuers per evader in a bounded region, " + "; ".join(parts) + ".") if parts else \
        "Too few points to answer."


def draw_coordination(summary: list[dict[str, Any]], out: Path, differences: list[dict[str, Any]] = ()) -> list[Path]:
    """The fraction captured and time per policy and speed ratio, and each coordinated policy's
    paired difference: ``coordination.png|json|md``."""
    sentence = coordination_sentence(summary, differences)
    fig, axes = _axes(sharey=False)
    policies = [("bottleneck-min-sum", "none", "one-to-one"), ("apollonius", "none", "groups, no planner"),
                ("apollonius", "min-area", "groups, min-area"), ("apollonius", "encircle", "groups, encircle")]
    ratios = sorted({r["evaders.speed_ratio"] for r in summary})
    for shift, (method, planner, name) in enumerate(policies):
        rows = [next((r for r in summary if r["evaders.speed_ratio"] == ratio and r["assignment.method"] == method
                      and r["planning.method"] == planner), None) for ratio in ratios]
        kept = [(i, r) for i, r in enumerate(rows) if r is not None]
        for row, metric in enumerate(("fraction_captured", "time_to_capture_all")):
            _errorbar(axes[row, 0], [i + 0.1 * (shift - 1.5) for i, _ in kept], [r for _, r in kept], metric,
                      linestyle="none", label=name)
    for shift, (baseline, name) in enumerate((("bottleneck-min-sum", "one-to-one"), ("apollonius planning.method=none", "no planner"))):
        for k, planner in enumerate(("min-area", "encircle")):
            rows = [next((d for d in differences if d["evaders.speed_ratio"] == ratio and d["planning.method"] == planner
                          and baseline in d["baseline"]), None) for ratio in ratios]
            kept = [(i, r) for i, r in enumerate(rows) if r is not None]
            for row, metric in enumerate(("fraction_captured", "time_to_capture_all")):
                _errorbar(axes[row, 1], [i + 0.1 * (2 * shift + k - 1.5) for i, _ in kept], [r for _, r in kept],
                          metric, linestyle="none", label=f"{planner} minus {name}",
                          color=("tab:purple", "tab:brown", "tab:olive", "tab:cyan")[2 * shift + k])
    for ax in axes.ravel():
        ax.set_xticks(range(len(ratios)), [f"speed ratio {r:g}" for r in ratios])
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    for ax in axes[:, 1]:
        ax.axhline(0.0, color="black", linewidth=0.8)
    axes[0, 0].set_ylabel("fraction captured")
    axes[1, 0].set_ylabel("time to capture all [s] (not all: the horizon)")
    axes[0, 1].set_title("paired differences", fontsize=9)
    return _write("coordination", "Fast evaders, 8 v 2, bounded region", out, fig, summary, sentence,
                  ["evaders.speed_ratio", "assignment.method", "planning.method"], differences)


# ----------------------------------------------------------------------------- shared


BASELINES = {"sn-value": [sn_value_baseline], "fast-evaders": [fast_evaders_baseline],
             "coordination": [fast_evaders_baseline, group_baseline]}
"""Each figure's paired baselines per point (:func:`paired`)."""


def make(name: str, out: Path, seed: int, seeds: int | None = None, workers: int | None = 1,
         results: Sequence[Path] = ()) -> list[Path]:
    """``pegsn figure NAME``: play the sweep of ``name`` (``seeds`` paired seeds from ``seed``) into
    ``out/sweep`` on ``workers`` local processes, or read played ones' ``results`` (``pegsn sweep``'s
    Parquet files, each checked to be this figure's sweep, joined over disjoint seeds), then draw
    it into ``out``."""
    written = []
    if not results:
        outcome = run_sweep(build_sweep(spec(name, seeds, seed)), out / "sweep", workers=workers, progress=True)
        results = [outcome.results]
        written.append(outcome.results)
    rows = joined_rows(name, results)
    horizon = SWEEPS[name]["set"]["sim.duration_s"]
    draw = {"sn-value": draw_sn_value, "fast-evaders": draw_fast_evaders, "coordination": draw_coordination}[name]
    differences = [d for baseline in BASELINES[name] for d in paired(rows, horizon, baseline)]
    return written + draw(summarise(rows, horizon), out, differences)


def joined_rows(name: str, paths: Sequence[Path]) -> list[dict[str, Any]]:
    """The rows of several played sweeps of figure ``name`` (each checked by :func:`check_rows`):
    a sweep grown in pieces (``seed_start``) is drawn as one. A game recorded in two of them is
    refused rather than counted twice."""
    from pegsn.experiments.report import load_results

    rows, where = [], {}
    for path in paths:
        results = load_results(path)
        check_rows(name, results.rows, path, results.spec)
        for row in results.rows:
            game = (row["point"], row["seed"])
            if game in where:
                raise PegsnError(f"--results: point {game[0]} seed {game[1]} is in both {where[game]} and {path}; "
                                 "join sweeps of disjoint seeds (seed_start)")
            where[game] = path
            rows.append(row)
    return rows


def check_rows(name: str, rows: list[dict[str, Any]], path: Path, recorded: dict[str, Any] | None = None) -> None:
    """Refuse results that are not of figure ``name``'s sweep: each row's point must have that
    sweep's overrides (any seeds), and the ``recorded`` specification (the file's, where it has
    one) the same settings every point shares."""
    wanted = spec(name, 1)
    points = wanted.point_overrides()
    for row in rows:
        if row["point"] >= len(points) or _overrides(row) != points[row["point"]]:
            raise PegsnError(f"--results: {path} is not the {name} sweep's (point {row['point']}: "
                             f"{row['label']}); play examples/sweeps/{name.replace('-', '_')}.toml")
    shared = {key: value for key, value in wanted.model_dump(by_alias=True).items() if key in ("base", "set")}
    if recorded and {key: recorded.get(key) for key in shared} != shared:
        raise PegsnError(f"--results: {path} is not the {name} sweep's (its shared settings differ: "
                         f"{recorded.get('set')}); play examples/sweeps/{name.replace('-', '_')}.toml")


def _axes(sharey: str | bool = "row"):
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    return plt.subplots(2, 2, figsize=(11, 8), sharey=sharey)


def _write(name: str, title: str, out: Path, fig, summary, sentence: str, keys: list[str],
           differences: list[dict[str, Any]] = ()) -> list[Path]:
    """Title the figure with its seeds and sentence; write ``NAME.png``, ``.json`` and ``.md`` (the
    points, then the paired ``differences``)."""
    import textwrap

    import matplotlib.pyplot as plt

    n = min(r["n"] for r in summary)
    fig.suptitle(f"{title} (mean, 95% interval, {n}+ paired seeds per point)\n"
                 + textwrap.fill(sentence, 150), fontsize=9)
    fig.tight_layout()
    png, js, md = out / f"{name}.png", out / f"{name}.json", out / f"{name}.md"
    fig.savefig(png, dpi=120)
    plt.close(fig)
    js.write_text(json.dumps({"figure": name, "sentence": sentence, "points": summary,
                              "paired": list(differences)}, indent=2) + "\n")
    text = markdown(summary, keys, sentence)
    if differences:
        text += "\n" + markdown(differences, keys + ["baseline"], "Paired differences, point minus baseline, "
                                 "over the seeds both played (mean, 95% interval):")
    md.write_text(text)
    return [png, js, md]
