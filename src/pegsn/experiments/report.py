"""`pegsn report RESULTS.parquet`: per-point means with 95% intervals, paired differences, plots.

Reads the rows of a sweep (:mod:`pegsn.experiments.sweep`). A *metric* is every numeric
scalar column other than the bookkeeping (the sweep's own columns ``point``, ``seed``, ...,
and ``BOOKKEEPING``: what a game was, not how well it went) and the override columns (whose
names are ``section.key``). Rows with an ``error`` are left out of the statistics and counted
as failed; a metric that is null in a game (e.g. ``time_to_capture_all`` when not every evader
was caught) is left out for that game, and ``n`` says how many games remain.

A point's interval respects its metric's range: for a yes/no metric (``all_captured``) the
Wilson score interval of the proportion, inside [0, 1]; for a metric whose values are all
non-negative (times, energy, separations, counts) the percentile bootstrap of the mean
(``BOOTSTRAP`` resamples at a fixed seed), inside the sample's range; otherwise Student-t,
``mean +- t_{0.975, n-1} s / sqrt(n)``. A paired difference ``B - A`` pairs the games of points
A and B with the same seed (common random numbers, so the difference removes the variance the
two share) and takes the t interval of the per-seed differences, which may have either sign.
"""

from __future__ import annotations

import csv
import json
import math
import re
from collections.abc import Sequence
from dataclasses import asdict, dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
import pyarrow as pa
import pyarrow.parquet as pq
from scipy import stats

from pegsn.errors import PegsnError
from pegsn.experiments.sweep import HEAD, SPEC_METADATA_KEY

LEVEL = 0.95
BOOTSTRAP = 4000
BOOKKEEPING = ("evaders", "duration_s", "wall_time_s", "kernel_load_s")


@dataclass(frozen=True)
class Interval:
    """A sample's size, mean and two-sided t interval at ``LEVEL`` (NaN bounds when n < 2)."""

    n: int
    mean: float
    lo: float
    hi: float


def mean_interval(x: np.ndarray, level: float = LEVEL, support: tuple[float, float] | None = None) -> Interval:
    """Mean and Student-t interval of a sample ``x`` of shape (n,); ``support`` (low, high), the
    values ``x`` can take, clips the interval (a fraction's mean is never above 1: the clipped
    interval covers at least as often)."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n == 0:
        return Interval(0, math.nan, math.nan, math.nan)
    mean = float(np.mean(x))
    if n < 2:
        return Interval(1, mean, math.nan, math.nan)
    half = float(stats.t.ppf(0.5 + level / 2, n - 1) * np.std(x, ddof=1) / math.sqrt(n))
    low, high = support if support is not None else (-math.inf, math.inf)
    return Interval(n, mean, max(low, mean - half), min(high, mean + half))


def wilson_interval(x: np.ndarray, level: float = LEVEL) -> Interval:
    """The proportion of true values in ``x`` (n,) and its Wilson score interval, inside [0, 1]."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n == 0:
        return Interval(0, math.nan, math.nan, math.nan)
    p, z = float(np.mean(x)), float(stats.norm.ppf(0.5 + level / 2))
    centre = (p + z * z / (2 * n)) / (1 + z * z / n)
    half = z / (1 + z * z / n) * math.sqrt(p * (1 - p) / n + z * z / (4 * n * n))
    return Interval(n, p, max(0.0, centre - half), min(1.0, centre + half))


def bootstrap_interval(x: np.ndarray, level: float = LEVEL, resamples: int = BOOTSTRAP) -> Interval:
    """The mean of ``x`` (n,) and its percentile bootstrap interval: the middle ``level`` of the means
    of ``resamples`` resamples with replacement, drawn at a fixed seed (the same data, the same
    interval). It lies within the sample's range, so it never leaves a non-negative metric's."""
    x = np.asarray(x, dtype=float)
    n = len(x)
    if n < 2:
        return mean_interval(x, level)
    means = x[np.random.default_rng(0).integers(0, n, (resamples, n))].mean(axis=1)
    lo, hi = np.quantile(means, [0.5 - level / 2, 0.5 + level / 2])
    return Interval(n, float(np.mean(x)), float(lo), float(hi))


def range_interval(x: np.ndarray, boolean: bool, level: float = LEVEL) -> tuple[str, Interval]:
    """The interval that respects the metric's range, and its name: ``wilson`` for a yes/no metric,
    ``bootstrap`` when no value is negative, else ``t``."""
    x = np.asarray(x, dtype=float)
    if boolean:
        return "wilson", wilson_interval(x, level)
    if len(x) and np.all(x >= 0):
        return "bootstrap", bootstrap_interval(x, level)
    return "t", mean_interval(x, level)


@dataclass(frozen=True, kw_only=True)
class Results:
    """A sweep's rows with its points (index -> label), override keys and metric names."""

    rows: list[dict[str, Any]]
    points: dict[int, str]
    override_keys: list[str]
    metrics: list[str]
    compare: str | None = None
    booleans: frozenset[str] = frozenset()  # the yes/no metrics (a proportion's interval)
    bookkeeping: list[str] = field(default_factory=list)  # BOOKKEEPING columns present
    spec: dict[str, Any] = field(default_factory=dict)  # the sweep's specification, as recorded

    def values(self, point: int, metric: str) -> dict[int, float]:
        """seed -> metric over the successful games of a point that have a value."""
        return {row["seed"]: float(row[metric]) for row in self.rows
                if row["point"] == point and row["error"] is None and row.get(metric) is not None}

    def failed(self, point: int) -> int:
        return sum(1 for row in self.rows if row["point"] == point and row["error"] is not None)


def _is_numeric(name: str, kind: pa.DataType) -> bool:
    numeric = pa.types.is_integer(kind) or pa.types.is_floating(kind) or pa.types.is_boolean(kind)
    return numeric and name not in HEAD and "." not in name


def load_results(path: str | Path) -> Results:
    """Read a sweep's Parquet file; a missing or foreign file is one :class:`PegsnError` line."""
    path = Path(path)
    try:
        table = pq.read_table(path)
    except (OSError, pa.ArrowInvalid) as error:
        raise PegsnError(f"{path}: cannot read the results ({error})") from None
    missing = [name for name in HEAD if name not in table.column_names]
    if missing:
        raise PegsnError(f"{path}: not a sweep's results (no column {', '.join(missing)})")
    spec = json.loads((table.schema.metadata or {}).get(SPEC_METADATA_KEY, b"{}"))
    rows = table.to_pylist()
    numeric = [f.name for f in table.schema if _is_numeric(f.name, f.type)]
    return Results(rows=rows, points={row["point"]: row["label"] for row in rows},
                   override_keys=[name for name in table.column_names if "." in name],
                   metrics=[name for name in numeric if name not in BOOKKEEPING],
                   compare=spec.get("compare"),
                   booleans=frozenset(f.name for f in table.schema if pa.types.is_boolean(f.type)),
                   bookkeeping=[name for name in numeric if name in BOOKKEEPING], spec=spec)


def point_summary(results: Results) -> list[dict[str, Any]]:
    """One row per (metric, point): n, failed, mean, the 95% interval and which interval it is."""
    rows = []
    for metric in results.metrics:
        for point, label in sorted(results.points.items()):
            values = np.array(list(results.values(point, metric).values()))
            method, interval = range_interval(values, metric in results.booleans)
            rows.append({"metric": metric, "point": point, "label": label, "failed": results.failed(point),
                         **asdict(interval), "interval": method})
    return rows


def bookkeeping_summary(results: Results) -> list[dict[str, Any]]:
    """One row per point: games played and failed, and the mean of each bookkeeping column
    (``wall_time_s`` summed as well: what the point cost)."""
    rows = []
    for point, label in sorted(results.points.items()):
        games = [row for row in results.rows if row["point"] == point]
        row = {"point": point, "label": label, "games": len(games), "failed": results.failed(point)}
        for name in results.bookkeeping:
            values = [float(g[name]) for g in games if g.get(name) is not None]
            row[f"{name}_mean"] = float(np.mean(values)) if values else math.nan
        if "wall_time_s" in results.bookkeeping:
            row["wall_time_s_total"] = float(sum(g["wall_time_s"] or 0.0 for g in games))
        rows.append(row)
    return rows


def pairs_by(results: Results, key: str) -> list[tuple[int, int]]:
    """(baseline, other) point pairs that differ only in ``key``; the baseline is the group's first point."""
    if key not in results.override_keys:
        raise PegsnError(f"--by {key}: not an override of this sweep; choose one of {results.override_keys}")
    rest = [name for name in results.override_keys if name != key]
    groups: dict[tuple, list[int]] = {}
    for point in sorted(results.points):
        row = next(row for row in results.rows if row["point"] == point)
        groups.setdefault(tuple(json.dumps(row.get(name)) for name in rest), []).append(point)
    return [(members[0], other) for members in groups.values() for other in members[1:]]


def paired_differences(results: Results, pairs: Sequence[tuple[int, int]]) -> list[dict[str, Any]]:
    """One row per (metric, pair A, B): the mean of ``B - A`` over shared seeds and its interval."""
    for a, b in pairs:
        for point in (a, b):
            if point not in results.points:
                raise PegsnError(f"--pair {a},{b}: no point {point}; points are {sorted(results.points)}")
    out = []
    for metric in results.metrics:
        for a, b in pairs:
            va, vb = results.values(a, metric), results.values(b, metric)
            seeds = sorted(va.keys() & vb.keys())
            diff = np.array([vb[s] - va[s] for s in seeds])
            out.append({"metric": metric, "a": a, "b": b, "label_a": results.points[a],
                        "label_b": results.points[b], **asdict(mean_interval(diff))})
    return out


def plot_metric(summary: list[dict[str, Any]], metric: str, path: Path) -> Path:
    """Means with 95% interval bars of one metric at every point, saved as a PNG."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    rows = [row for row in summary if row["metric"] == metric]
    x = np.arange(len(rows))
    mean = np.array([row["mean"] for row in rows])
    low = np.nan_to_num(mean - np.array([row["lo"] for row in rows]))
    high = np.nan_to_num(np.array([row["hi"] for row in rows]) - mean)
    fig, ax = plt.subplots(figsize=(max(4.0, 1.7 * len(rows) + 1), 4.5))
    ax.errorbar(x, mean, yerr=[low, high], fmt="o", capsize=4)
    ax.set_xticks(x, [f"point {row['point']}\n" + row["label"].replace("$", r"\$").replace(" ", "\n") + f"\nn = {row['n']}"
                      for row in rows], fontsize=7)
    ax.set_ylabel(metric)
    ax.set_title(f"{metric}: mean and {LEVEL:.0%} {rows[0]['interval']} interval per point" if rows else metric)
    ax.grid(alpha=0.3)
    fig.tight_layout()
    fig.savefig(path, dpi=120)
    plt.close(fig)
    return path


@dataclass
class Report:
    summary: list[dict[str, Any]]
    paired: list[dict[str, Any]]
    bookkeeping: list[dict[str, Any]] = field(default_factory=list)
    files: list[Path] = field(default_factory=list)


def _write_csv(rows: list[dict[str, Any]], path: Path) -> Path:
    with path.open("w", newline="") as handle:
        writer = csv.DictWriter(handle, fieldnames=list(rows[0]) if rows else ["metric"])
        writer.writeheader()
        writer.writerows(rows)
    return path


def make_report(results: Results, folder: Path, by: str | None = None,
                pairs: Sequence[tuple[int, int]] = ()) -> Report:
    """Write ``summary.csv``, ``paired.csv``, ``bookkeeping.csv`` and ``<metric>.png`` under ``folder``.

    Pairs are ``pairs`` plus, for ``by`` (default: the sweep's ``compare`` key), every pair of
    points that differ only in that key.
    """
    key = by if by is not None else results.compare
    chosen = list(pairs) + (pairs_by(results, key) if key is not None else [])
    report = Report(summary=point_summary(results), paired=paired_differences(results, chosen),
                    bookkeeping=bookkeeping_summary(results))
    report.files += [_write_csv(report.summary, folder / "summary.csv"),
                     _write_csv(report.paired, folder / "paired.csv"),
                     _write_csv(report.bookkeeping, folder / "bookkeeping.csv")]
    names = png_names(results.metrics)
    report.files += [plot_metric(report.summary, metric, folder / names[metric]) for metric in results.metrics]
    return report


def png_names(metrics: Sequence[str]) -> dict[str, str]:
    """Each metric's PNG file name: the column name with anything but letters, digits, ``_``, ``-``
    and inner dots made ``_`` (a column of a foreign file may be named ``../x`` or ``.hidden``),
    numbered where two names meet."""
    names: dict[str, str] = {}
    for metric in metrics:
        stem = re.sub(r"[^A-Za-z0-9_.-]", "_", metric).lstrip(".") or "_"
        name, k = f"{stem}.png", 2
        while name in names.values():
            name, k = f"{stem}-{k}.png", k + 1
        names[metric] = name
    return names


def rich_tables(report: Report) -> list:
    """The report as rich tables: one per metric (points), the paired differences, then the bookkeeping."""
    from rich.markup import escape
    from rich.table import Table

    def cell(value: float) -> str:
        return "-" if not math.isfinite(value) else f"{value:.4g}"

    tables = []
    for metric in dict.fromkeys(row["metric"] for row in report.summary):
        rows = [r for r in report.summary if r["metric"] == metric]
        table = Table("point", "label", "n", "failed", "mean", f"{LEVEL:.0%} interval",
                      title=f"{escape(metric)} ({rows[0]['interval']} interval)")
        for row in rows:
            table.add_row(str(row["point"]), escape(row["label"]), str(row["n"]), str(row["failed"]),
                          cell(row["mean"]), f"[{cell(row['lo'])}, {cell(row['hi'])}]")
        tables.append(table)
    if report.paired:
        table = Table("metric", "B - A", "pairs", "mean", f"{LEVEL:.0%} t interval", title="paired differences")
        for row in report.paired:
            table.add_row(escape(row["metric"]), f"{row['b']} - {row['a']}", str(row["n"]), cell(row["mean"]),
                          f"[{cell(row['lo'])}, {cell(row['hi'])}]")
        tables.append(table)
    if report.bookkeeping:
        names = [key for key in report.bookkeeping[0] if key not in ("point", "label")]
        table = Table("point", "label", *map(escape, names), title="bookkeeping (not metrics)")
        for row in report.bookkeeping:
            table.add_row(str(row["point"]), escape(row["label"]),
                          *(str(row[k]) if isinstance(row[k], int) else cell(row[k]) for k in names))
        tables.append(table)
    return tables
