"""The two open-question figures: their sweeps match the example files, the summary and the drawing."""

from pathlib import Path

import json

import pytest

from pegsn.experiments import open_questions as oq
from pegsn.experiments.sweep import load_sweep

EXAMPLES = Path(__file__).parents[2] / "examples" / "sweeps"


@pytest.mark.parametrize("name", ["sn-value", "fast-evaders", "coordination"])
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
    # two games, t(1): the unclipped interval reaches 2.17 captured and 755 s, past what a game can give
    assert first["fraction_captured"]["hi"] == 1.0 and first["fraction_captured"]["lo"] == 0.0
    assert first["time_to_capture_all"]["hi"] == 120.0 and first["time_to_capture_all"]["lo"] == 0.0
    assert first["all_captured"]["mean"] == pytest.approx(0.5)


def test_the_sn_value_sentence_reads_the_nodes_worth_a_metre(tmp_path):
    # network: 25 -> 0.2 captured, 100 -> 0.5, 400 -> 0.8, 1600 -> 1.0, and all by 100, 100, 40, 38 s
    # on-board 5 m -> 0.2 captured, 10 m -> 0.5, 20 m -> 0.8
    network = {25: (0.2, 100.0), 100: (0.5, 100.0), 400: (0.8, 40.0), 1600: (1.0, 38.0)}
    onboard = {5.0: (0.2, 120.0), 10.0: (0.5, 120.0), 20.0: (0.8, 60.0)}
    summary = []
    for size in (5, 20):
        for key, table in (("network.n_nodes", network), ("sensing.onboard_range", onboard)):
            for value, (f, t) in table.items():
                summary.append({"pursuers.count": size, "sensing.mode": "network" if "nodes" in key else "onboard",
                                key: value, "n": 2, "time_to_capture_all": {"n": 2, "mean": t, "lo": t - 1, "hi": t + 1},
                                "fraction_captured": {"n": 2, "mean": f, "lo": f - 0.1, "hi": f + 0.1},
                                "all_captured": {"n": 2, "mean": 1.0, "lo": 1.0, "hi": 1.0}})
    sentence = oq.sn_value_sentence(summary, [])
    # 5 m matches 25 nodes, 20 m matches 400 nodes: (400 - 25) / 15 = 25 nodes per metre; 100 -> 400
    # saves 60% of the time, 400 -> 1600 5%
    assert "as much as about 25 more network nodes" in sentence and "stops paying at 400 nodes" in sentence
    # paired against on-board 10 m: 25 nodes worse, 100 level, 400 and 1600 better
    def d(n, f, t):
        return {"pursuers.count": 5, "network.n_nodes": n, "n": 2,
                "fraction_captured": {"n": 2, "mean": f, "lo": f - 0.1, "hi": f + 0.1},
                "time_to_capture_all": {"n": 2, "mean": t, "lo": t - 5, "hi": t + 5}}
    differences = [d(25, -0.3, 0.0), d(100, 0.0, -3.0), d(400, 0.3, -20.0), d(1600, 0.5, -22.0)]
    assert ("beats on-board sensing alone (10 m) from 400 nodes, matches it at 100, falls below it at 25 nodes"
            in oq.sn_value_sentence(summary, differences))
    written = oq.draw_sn_value(summary, tmp_path)
    assert [p.name for p in written] == ["sn-value.png", "sn-value.json", "sn-value.md"]
    assert sentence in json.loads(written[1].read_text())["sentence"]  # 5 v 5's, then 20 v 20's
    assert sentence in written[2].read_text()


def test_the_fast_evaders_figure_draws_every_point(tmp_path):
    rows = rows_for("fast-evaders", lambda point, seed: (2, 50.0) if point % 2 else (1, None))
    summary = oq.summarise(rows, 120.0)
    assert len(summary) == 56
    differences = oq.paired(rows, 120.0, oq.fast_evaders_baseline)
    assert len(differences) == 24  # each coordinated point (3 sizes x 4 ratios x 2 edges) has one
    written = oq.draw_fast_evaders(summary, tmp_path, differences)
    assert "four pursuers per evader" in json.loads(written[1].read_text())["sentence"]
    # two tables: the points' (header, rule, 56 rows), the differences' (header, rule, 24 rows)
    assert written[2].read_text().count("\n|") == 56 + 2 + 24 + 2


def test_paired_differences_pair_each_point_with_its_baseline_seed_by_seed():
    # point p, seed s captures p + s evaders of 5 (clipped) at time 10 p + s: differences are exact
    rows = rows_for("sn-value", lambda point, seed: (min(point + seed, 5), 10.0 * point + seed))
    rows = [r for r in rows if not (r["point"] == 3 and r["seed"] == 1)]  # 25 nodes lost seed 1
    differences = oq.paired(rows, 120.0, oq.sn_value_baseline)
    by_point = {d["point"]: d for d in differences}
    assert sorted(by_point) == [3, 4, 5, 6, 7, 8, 12, 13, 14, 15, 16, 17]  # the network points
    # 25 nodes (point 3) against on-board 10 m (point 1), seed 0 only: 4 of 5 against 1 of 5
    assert by_point[3]["n"] == 1 and by_point[3]["baseline"] == rows[2]["label"]
    assert by_point[3]["fraction_captured"]["mean"] == pytest.approx((3 - 1) / 5)
    # 50 nodes (point 4) against point 1, both seeds: 4 and 5 of 5 (all at 41 s) against 1 and 2 of 5
    assert by_point[4]["n"] == 2
    assert by_point[4]["fraction_captured"]["mean"] == pytest.approx(0.6)
    assert by_point[4]["time_to_capture_all"]["mean"] == pytest.approx(((120 - 120) + (41 - 120)) / 2)
    assert by_point[12]["baseline"] == rows[19]["label"]  # 20 v 20 against its own on-board 10 m


def test_results_of_another_sweep_are_refused(tmp_path):
    rows = rows_for("sn-value", lambda point, seed: (5, 40.0))
    oq.check_rows("sn-value", rows, tmp_path / "results.parquet")
    with pytest.raises(oq.PegsnError, match=r"^--results: .* is not the fast-evaders sweep's \(point 0"):
        oq.check_rows("fast-evaders", rows, tmp_path / "results.parquet")


def test_pegsn_figure_draws_a_played_sweeps_results(tmp_path, capsys):
    from pegsn.cli import main
    from pegsn.experiments.sweep import ResultStore

    store = ResultStore(tmp_path / "sweep")
    store.append(rows_for("fast-evaders", lambda point, seed: (2, 30.0 + point)))
    results = store.merge()
    assert main(["figure", "fast-evaders", "--results", str(results), "--out", str(tmp_path / "fig")]) == 0
    assert sorted(p.name for p in (tmp_path / "fig").glob("fast-*")) == ["fast-evaders.json", "fast-evaders.md",
                                                                    "fast-evaders.png"]
    assert main(["figure", "sn-value", "--results", str(results), "--out", str(tmp_path / "other")]) == 2
    assert "is not the sn-value sweep's" in capsys.readouterr().err
    assert main(["figure", "fast-evaders", "--results", str(results), "--seeds", "3"]) == 2
    assert main(["figure", "fig4", "--results", str(results)]) == 2
    assert not (tmp_path / "other").exists()


def test_a_sweep_played_in_pieces_of_disjoint_seeds_is_drawn_as_one(tmp_path, capsys):
    import json

    from pegsn.cli import main
    from pegsn.experiments.sweep import SPEC_METADATA_KEY, ResultStore

    def played(folder, rows, recorded=oq.spec("fast-evaders", 2)):
        store = ResultStore(tmp_path / folder, {SPEC_METADATA_KEY: recorded.model_dump_json(by_alias=True).encode()})
        store.append(rows)
        return str(store.merge())

    rows = rows_for("fast-evaders", lambda point, seed: (2, 30.0 + point + seed))
    whole = played("whole", rows)
    first, second = played("first", [r for r in rows if r["seed"] == 0]), played("second", [r for r in rows if r["seed"] == 1])
    assert main(["figure", "fast-evaders", "--results", whole, "--out", str(tmp_path / "one")]) == 0
    assert main(["figure", "fast-evaders", "--results", first, second, "--out", str(tmp_path / "two")]) == 0
    one, two = (json.loads((tmp_path / name / "fast-evaders.json").read_text()) for name in ("one", "two"))
    assert one == two and one["points"][0]["seeds"] == [0, 1]
    # a game in two of the files is refused, not counted twice
    assert main(["figure", "fast-evaders", "--results", first, whole, "--out", str(tmp_path / "dup")]) == 2
    assert "point 0 seed 0 is in both" in capsys.readouterr().err and not (tmp_path / "dup").exists()
    # a sweep with the same points but other shared settings (a longer horizon) is another sweep
    longer = oq.SweepSpec.model_validate({**oq.SWEEPS["fast-evaders"], "seeds": 2,
                                          "set": {**oq.SWEEPS["fast-evaders"]["set"], "sim.duration_s": 240.0}})
    other = played("other", [r for r in rows if r["seed"] == 1], longer)
    assert main(["figure", "fast-evaders", "--results", first, other, "--out", str(tmp_path / "mixed")]) == 2
    assert "its shared settings differ" in capsys.readouterr().err


def test_the_coordination_figure_pairs_min_area_with_one_to_one_and_with_the_plain_groups(tmp_path):
    # one-to-one catches 0 of 2, the groups without a planner and encircle 1, min-area both, every seed
    caught = {"bottleneck-min-sum/none": 0, "apollonius/none": 1, "apollonius/min-area": 2, "apollonius/encircle": 1}
    sweep = oq.build_sweep(oq.spec("coordination", 2))
    rows = []
    for game in sweep.games:
        c = caught[f"{game.overrides['assignment.method']}/{game.overrides['planning.method']}"]
        rows.append({**game.head(), "captured": c, "evaders": 2, "all_captured": c == 2,
                     "time_to_capture_all": 60.0 if c == 2 else None, "duration_s": 120.0})
    differences = [d for baseline in oq.BASELINES["coordination"] for d in oq.paired(rows, 120.0, baseline)]
    assert len(differences) == 2 * (3 + 2)  # per ratio: 3 group points minus one-to-one, 2 planners minus none
    written = oq.draw_coordination(oq.summarise(rows, 120.0), tmp_path, differences)
    sentence = json.loads(written[1].read_text())["sentence"]
    assert ("at speed ratio 1.5 min-area captures 100%, +1.00 [+1.00, +1.00] against one-to-one and "
            "+0.50 [+0.50, +0.50] against the same groups without a planner (2 paired seeds)") in sentence
