"""``benchmarks/bench_tracking_online_loss.py`` runs, and its attribution adds up: its ``Recording``
tracker overrides the online tracker's private ``_solve`` and reads its ``_tracks`` and ``_ids``, which
no other test reaches."""

import json

import pytest

SPLIT = ("localisation", "missed", "false")  # GOSPA's terms, each split into parts ``TERM_PART``
PARTS = {"seeds", "delay", "newest_other_by_own", "newest_own_split", "newest_other_split", "no_track_eq9", "pairs",
         "no_track_scans", "online_minus_bound"}  # the JSON's other keys


def test_one_seed_runs_and_its_parts_add_up(script, capsys, monkeypatch):
    """One seed at mean delay 4 (about 2 s), where the bound misses targets too: one JSON object with its
    parts, and, unrounded, each GOSPA term's parts add up to its excess over the bound (within 1e-9), the
    verdicts of eq. (9) to the parts of the tracks they judge, the split by the target's own report to
    the ``newest_other`` part, and the split by track to each ``newest_*`` part. (Without its
    ``localisation_bound_on_missed`` the localisation parts come to 33.4 against an excess of 18.6, and
    without ``missed_bound_also`` the missed parts to 70 against 35: fails so.)"""
    main = script("bench_tracking_online_loss.py")["main"]
    one_seed, sums = main.__globals__["one_seed"], []

    def kept(seed, delay, out, when, odds):
        sums.append(out)
        return one_seed(seed, delay, out, when, odds)

    monkeypatch.setitem(main.__globals__, "one_seed", kept)
    main(["1", "4"])
    report = json.loads(capsys.readouterr().out)
    out, = sums
    assert PARTS <= set(report) and (report["seeds"], report["delay"]) == (1, 4.0)
    assert {f"{who}_{term}" for who in ("online", "bound") for term in ("distance", *SPLIT)} <= set(report)
    assert all(key in PARTS or key.startswith(("online_", "bound_", *SPLIT)) for key in report), sorted(report)
    for group in ("own", "other"):
        assert set(report[f"newest_{group}_split"]) == {"by_track", "mixture", "eq9", "tracks"}

    def total(prefix: str) -> float:
        return sum(value for key, value in out.items() if key.startswith(prefix))

    for term in SPLIT:
        assert total(f"{term}_") == pytest.approx(out[f"online_{term}"] - out[f"bound_{term}"], abs=1e-9), term
    assert out["online_distance"] == pytest.approx(sum(out[f"online_{term}"] for term in SPLIT), abs=1e-9)
    assert total("localisation_") != 0 and total("missed_") > 0  # the seed has both to split
    assert out["bound_missed"] > 0 and out["missed_bound_also"] == -out["bound_missed"]  # and the bound misses
    assert total("by_own_") == pytest.approx(total("localisation_newest_other_"), abs=1e-9)
    for group in ("own", "other"):
        assert total(f"{group}_track_") == pytest.approx(total(f"localisation_newest_{group}_"), abs=1e-9)
        assert total(f"{group}_verdict_") == pytest.approx(total(f"{group}_track_") - out[f"{group}_track_same"],
                                                            abs=1e-9)
        assert total(f"{group}_count_") == total(f"pairs_newest_{group}_")
