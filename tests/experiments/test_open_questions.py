"""The two open-question figures: their sweeps match the example files, the summary and the drawing."""

from pathlib import Path

import json

import pytest

from pegsn.experiments import open_questions as oq
from pegsn.experiments.sweep import load_sweep

EXAMPLES = Path(__file__).parents[2] / "examples" / "sweeps"


@pytest.mark.parametrize("name", ["sn-value", "fast-evaders"])
def test_the_example_sweep_is_the_figures_sweep(name):
    sweep = load_sweep(EXAMPLES / f"{name.replace('-', '_')}.toml")
    assert sweep.spec == oq.spec(name)
    assert sweep.spec.seeds == 100


def rows_for(name: str, captured) -> list[dict]:
    """Two seeds per point of the sweep, with made-up outcomes ``captured(point, seed) -> (caught, t)``."""
    sweep = oq.build_sweep(oq.spec(name, 2))
    rows = []
    for game in sweep.games:
        caught, t = captured(game.point, game.seed)
        evaders = game.config.evaders.count
        rows.append({**game.head(), "captured": caught, "evaders": evaders, "all_captured": caught == evaders,
                     "time_to_capture_all": t if caught == evaders else None, "duration_s": 60.0})
    return rows


def test_summary_intervals_count_unfinished_games_at_the_horizon():
    rows = rows_for("sn-value", lambda point, seed: (5, 40.0 + seed) if seed == 0 else (4, None))
    first = oq.summarise(rows, 120.0)[0]
    assert first["n"] == 2 and first["seeds"] == [0, 1]
    assert first["time_to_capture_all"]["mean"] == pytest.approx((40.0 + 120.0) / 2)
    assert first["fraction_captured"]["mean"] == pytest.approx(0.9)
    assert first["all_captured"]["mean"] == pytest.approx(0.5)


def test_the_sn_value_sentence_reads_the_nodes_worth_a_metre(tmp_path):
    # network: 25 -> 100 s, 100 -> 60 s, 400 -> 40 s, 1600 -> 38 s; on-board 5 m -> 100 s, 20 m -> 40 s
    times = {"network.n_nodes": {25: 100.0, 100: 60.0, 400: 40.0, 1600: 38.0},
             "sensing.onboard_range": {5.0: 100.0, 10.0: 60.0, 20.0: 40.0}}
    summary = []
    for size in (5, 20):
        for key, table in times.items():
            for value, t in table.items():
                interval = {"n": 2, "mean": t, "lo": t - 1, "hi": t + 1}
                summary.append({"pursuers.count": size, "sensing.mode": "network" if "nodes" in key else "onboard",
                                key: value, "n": 2, "time_to_capture_all": interval,
                                "fraction_captured": {"n": 2, "mean": 1.0, "lo": 1.0, "hi": 1.0},
                                "all_captured": {"n": 2, "mean": 1.0, "lo": 1.0, "hi": 1.0}})
    sentence = oq.sn_value_sentence(summary)
    # 5 m matches 25 nodes, 20 m matches 400 nodes: (400 - 25) / 15 = 25 nodes per metre
    assert "worth about 25 network nodes" in sentence and "stops paying at 400 nodes" in sentence
    written = oq.draw_sn_value(summary, tmp_path)
    assert [p.name for p in written] == ["sn-value.png", "sn-value.json", "sn-value.md"]
    assert json.loads(written[1].read_text())["sentence"] == sentence
    assert sentence in written[2].read_text()


def test_the_fast_evaders_figure_draws_every_point(tmp_path):
    rows = rows_for("fast-evaders", lambda point, seed: (2, 50.0) if point % 2 else (1, None))
    summary = oq.summarise(rows, 120.0)
    assert len(summary) == 56
    written = oq.draw_fast_evaders(summary, tmp_path)
    assert "four pursuers per evader" in json.loads(written[1].read_text())["sentence"]
    assert written[2].read_text().count("\n|") == 56 + 2  # the header, its rule, one row per point
