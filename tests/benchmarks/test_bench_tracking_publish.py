"""``benchmarks/bench_tracking_publish.py`` runs: its baseline hooks the online tracker's private
``_fold_window``, ``_folds`` and ``_publish``, which no other test reaches (it died with a KeyError at
its defaults until ``c1acfaf`` and nothing noticed)."""

import json

from pegsn.tracking import online


def test_the_benchmark_runs_and_its_baseline_refolds(script, capsys, monkeypatch):
    """At 3 targets and 16 scans (about 1 s; past the window of 10 scans, where reports settle and the folds begin): one JSON object, identical tracks published, and the
    baseline folding more reports than the cached tracker (each window report at every scan). A
    renamed private the baseline hooks leaves the two folding the same reports: fails so."""
    folds, calls = [], []
    counted = online.fold
    monkeypatch.setattr(online, "fold", lambda *args: folds.append(1) or counted(*args))
    main = script("bench_tracking_publish.py")["main"]
    run = main.__globals__["run"]

    def counting(cls, config, batches):
        before = len(folds)
        out = run(cls, config, batches)
        calls.append((cls.__name__, len(folds) - before))
        return out

    monkeypatch.setitem(main.__globals__, "run", counting)
    main(["3", "16"])
    report = json.loads(capsys.readouterr().out)
    assert set(report) == {"targets", "scans", "confirmed_at_end", "publish_s", "update_s",
                           "publish_ratio_refolding_over_cached", "identical"}
    assert (report["targets"], report["scans"], report["identical"]) == (3, 16, True)
    assert report["confirmed_at_end"] > 0 and set(report["publish_s"]) == {"cached", "refolding"}
    (_, warm), (cached, folded), (refolding, refolded) = calls
    assert (cached, refolding) == ("MCMCDATracker", "RefoldingTracker")
    assert 0 < folded < refolded, calls
