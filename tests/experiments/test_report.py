"""`pegsn report`: t, Wilson and bootstrap intervals (coverage and scipy), paired differences, pairing by
key, metrics apart from bookkeeping, files and errors."""

from __future__ import annotations

import csv
import math

import numpy as np
import pyarrow.parquet as pq
import pytest
from scipy import stats

from pegsn.cli import main
from pegsn.errors import PegsnError
from pegsn.experiments.report import (bootstrap_interval, load_results, make_report, mean_interval,
                                     paired_differences, pairs_by, range_interval, wilson_interval)
from pegsn.experiments.sweep import table_of


def test_interval_matches_scipy_one_sample_t():
    x = np.random.default_rng(0).normal(3.0, 2.0, 17)
    got = mean_interval(x)
    want = stats.ttest_1samp(x, 0.0).confidence_interval(0.95)
    assert got.n == 17 and got.mean == pytest.approx(np.mean(x))
    assert (got.lo, got.hi) == pytest.approx((want.low, want.high), rel=1e-12)


def test_interval_covers_the_true_mean_95_percent_of_the_time():
    rng = np.random.default_rng(1)
    trials, n = 4000, 8
    covered = sum(interval.lo <= 5.0 <= interval.hi
                  for interval in (mean_interval(rng.normal(5.0, 3.0, n)) for _ in range(trials)))
    tolerance = 4 * math.sqrt(0.95 * 0.05 / trials)  # 4 binomial standard errors
    assert abs(covered / trials - 0.95) < tolerance


def test_interval_of_tiny_samples():
    assert mean_interval(np.array([])).n == 0 and math.isnan(mean_interval(np.array([])).mean)
    one = mean_interval(np.array([2.5]))
    assert (one.n, one.mean) == (1, 2.5) and math.isnan(one.lo) and math.isnan(one.hi)


def test_wilson_interval_matches_scipy_and_stays_in_0_1():
    for k, n in ((0, 4), (3, 4), (4, 4), (17, 40)):
        x = np.r_[np.ones(k), np.zeros(n - k)]
        got = wilson_interval(x)
        want = stats.binomtest(k, n).proportion_ci(0.95, method="wilson")
        assert got.mean == k / n and (got.lo, got.hi) == pytest.approx((want.low, want.high), rel=1e-9)
        assert 0.0 <= got.lo <= got.hi <= 1.0


def test_bootstrap_interval_of_a_positive_metric_stays_positive_and_covers():
    """Exponential samples (skewed, positive), n = 30: the percentile bootstrap covers the true mean
    about 93% of the time (its known small-sample shortfall from 95%); 2000 trials give a binomial
    standard error of 0.006, so [0.90, 0.96] holds it with margin and rejects a 90% interval (the
    mutant level = 0.90 measured 0.859 once) and the t interval's miss below zero at n = 4."""
    rng = np.random.default_rng(3)
    trials = 2000
    intervals = [bootstrap_interval(rng.exponential(2.0, 30), resamples=1000) for _ in range(trials)]
    covered = sum(i.lo <= 2.0 <= i.hi for i in intervals) / trials
    assert 0.90 <= covered <= 0.96
    x = np.array([0.3, 0.4, 12.0, 0.2])  # the case: a t interval below zero at n = 4
    assert mean_interval(x).lo < 0 <= bootstrap_interval(x).lo and bootstrap_interval(x).hi <= x.max()
    assert bootstrap_interval(x) == bootstrap_interval(x)  # a fixed seed: the same data, the same interval
    assert range_interval(x, boolean=False)[0] == "bootstrap" and range_interval(-x, boolean=False)[0] == "t"
    assert range_interval(np.array([1.0, 0.0]), boolean=True)[0] == "wilson"


def synthetic_results(tmp_path, seeds: int = 30):
    """Points 0..3: method a/b times count 3/5. Metric m = common seed effect + method shift + noise."""
    rng = np.random.default_rng(2)
    common = rng.normal(0.0, 10.0, seeds)  # shared by all points of one seed: what pairing removes
    rows, point = [], 0
    for count in (3, 5):
        for method, shift in (("a", 0.0), ("b", 1.0)):
            for seed in range(seeds):
                rows.append({"point": point, "label": f"count={count} method={method}", "seed": seed,
                             "config_hash": f"{point}-{seed}", "version": "0", "error": None,
                             "x.count": count, "x.method": method,
                             "m": float(common[seed] + shift + count + rng.normal(0.0, 0.5)),
                             "maybe": None if seed % 3 == 0 else float(seed), "trace": [1.0, 2.0],
                             "wall_time_s": 0.5, "evaders": 5})
            point += 1
    rows[1]["error"], rows[1]["m"] = "ValueError: boom", None  # point 0, seed 1 failed
    path = tmp_path / "results.parquet"
    pq.write_table(table_of(rows), path)
    return path, rows


def test_metrics_are_numeric_scalars_and_failed_rows_are_left_out(tmp_path):
    path, _ = synthetic_results(tmp_path)
    results = load_results(path)
    assert results.metrics == ["m", "maybe"] and results.override_keys == ["x.count", "x.method"]
    assert results.bookkeeping == ["wall_time_s", "evaders"]  # what a game was, not how well it went
    assert len(results.values(0, "m")) == 29 and results.failed(0) == 1 and results.failed(1) == 0
    assert len(results.values(1, "maybe")) == 20  # nulls are left out per game


def test_paired_difference_is_scipy_paired_t_over_shared_seeds(tmp_path):
    path, rows = synthetic_results(tmp_path)
    results = load_results(path)
    (row,) = [r for r in paired_differences(results, [(0, 1)]) if r["metric"] == "m"]
    a = {r["seed"]: r["m"] for r in rows if r["point"] == 0 and r["error"] is None}
    b = {r["seed"]: r["m"] for r in rows if r["point"] == 1}
    seeds = sorted(a.keys() & b.keys())
    want = stats.ttest_rel([b[s] for s in seeds], [a[s] for s in seeds]).confidence_interval(0.95)
    assert row["n"] == 29 and (row["lo"], row["hi"]) == pytest.approx((want.low, want.high), rel=1e-12)
    assert row["lo"] < 1.0 < row["hi"]  # the true shift
    unpaired = stats.ttest_ind([b[s] for s in seeds], [a[s] for s in seeds]).confidence_interval(0.95)
    assert row["hi"] - row["lo"] < (unpaired.high - unpaired.low) / 5  # common random numbers pay off


def test_pairs_by_a_key_holds_the_other_overrides_fixed(tmp_path):
    results = load_results(synthetic_results(tmp_path)[0])
    assert pairs_by(results, "x.method") == [(0, 1), (2, 3)]
    assert pairs_by(results, "x.count") == [(0, 2), (1, 3)]
    with pytest.raises(PegsnError, match="--by x.speed"):
        pairs_by(results, "x.speed")
    with pytest.raises(PegsnError, match="no point 9"):
        paired_differences(results, [(0, 9)])


def test_report_writes_tables_and_one_png_per_metric(tmp_path):
    path, _ = synthetic_results(tmp_path)
    folder = tmp_path / "report"
    folder.mkdir()
    report = make_report(load_results(path), folder, by="x.method")
    assert sorted(p.name for p in folder.iterdir()) == ["bookkeeping.csv", "m.png", "maybe.png", "paired.csv",
                                                        "summary.csv"]
    assert {r["metric"]: r["interval"] for r in report.summary} == {"m": "t", "maybe": "bootstrap"}
    assert report.bookkeeping[0]["games"] == 30 and report.bookkeeping[0]["wall_time_s_total"] == 15.0
    assert (folder / "m.png").read_bytes()[:4] == b"\x89PNG"
    with (folder / "summary.csv").open() as handle:
        summary = list(csv.DictReader(handle))
    assert len(summary) == 2 * 4 == len(report.summary)
    assert float(summary[0]["mean"]) == pytest.approx(report.summary[0]["mean"])
    assert [(r["a"], r["b"]) for r in report.paired if r["metric"] == "m"] == [(0, 1), (2, 3)]


def test_cli_report_and_its_errors(tmp_path, capsys):
    path, _ = synthetic_results(tmp_path)
    assert main(["report", str(path), "--by", "x.method", "--pair", "0,3"]) == 0
    printed = capsys.readouterr().out
    assert "paired differences" in printed and "3 - 0" in printed and "1 - 0" in printed
    assert "bookkeeping (not metrics)" in printed and "maybe (bootstrap interval)" in printed
    assert (tmp_path / "report" / "m.png").exists()
    for argv, field in ((["report", str(tmp_path / "none.parquet")], "none.parquet"),
                        (["report", str(path), "--by", "x.nope", "--out", str(tmp_path / "r2")],
                         "--by x.nope"),
                        (["report", str(path), "--pair", "0", "--out", str(tmp_path / "r2")], "--pair 0")):
        assert main(argv) == 2
        err = capsys.readouterr().err.strip()
        assert field in err and "\n" not in err
    assert not (tmp_path / "r2").exists()
    (tmp_path / "foreign.parquet").write_bytes(b"not parquet")
    assert main(["report", str(tmp_path / "foreign.parquet")]) == 2
    assert "cannot read" in capsys.readouterr().err
