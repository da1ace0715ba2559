"""The avoidance scenarios: a head-on swap collides without the safety layers and not with both."""

import numpy as np
import pytest

from pegsn.cli import main
from pegsn.experiments.avoidance import COLUMNS, MODES, monte_carlo, play, ring, summarise


def test_ring_puts_every_goal_at_the_antipode():
    scene = ring(6, 20.0, np.random.default_rng(0), jitter=0.0)
    np.testing.assert_allclose(scene.goal, 100.0 - scene.start[:, :2], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(scene.start[:, :2] - 50, axis=1), 20.0)


def test_head_on_swap_collides_without_layers_and_not_with_both():
    """The summary's paired penalty is recomputed from the rows (each seed against mode none at the
    same seed): fails against a summary that pairs a mode with itself (penalty 0 by construction)."""
    seeds = range(3)
    rows = {mode: [{"seed": s, **play("swap", mode, s)} for s in seeds] for mode in ("none", "both")}
    assert all(row["collisions"] > 0 for row in rows["none"])
    assert all(row["collisions"] == 0 and row["min_separation"] >= 1.0 for row in rows["both"])
    table = summarise(rows)
    none = {row["seed"]: row["time_to_capture_all"] for row in rows["none"]}
    penalty = [row["time_to_capture_all"] / none[row["seed"]] - 1 for row in rows["both"]]
    assert penalty != [0.0] * len(penalty)  # the layers change the flight, so the pairing is tested
    assert table["both"]["penalty_median"] == pytest.approx(np.median(penalty), abs=1e-12)
    assert -0.10 <= table["both"]["penalty_median"] <= 0.10  # the planned capture may even come earlier
    assert table["none"]["games_with_collision"] == 3 and table["both"]["games_with_collision"] == 0
    assert table["both"]["min_separation_min"] == min(row["min_separation"] for row in rows["both"])
    assert set(MODES) == {"none", "follower", "planner", "both"}


def test_cli_prints_and_writes_the_table_with_a_column_per_mode(tmp_path, capsys, monkeypatch):
    monkeypatch.setenv("COLUMNS", "200")  # a wide terminal: no label wrapped
    assert main(["avoidance", "swap", "--seeds", "1", "--out", str(tmp_path / "a")]) == 0
    printed = capsys.readouterr().out
    assert "no safety layer" in printed and "planner and MPC follower" in printed and "[m]" in printed
    lines = (tmp_path / "a" / "swap-table.md").read_text().splitlines()
    assert len(lines) == 2 + len(COLUMNS) and all(line.count("|") == 2 + len(MODES) for line in lines)


def test_a_study_plays_every_game_under_the_extra_overrides():
    """``extra`` reaches every game after the scenario's own keys: a swap cut to 5 s captures nothing
    in either mode (it takes about 17 s), where the scenario's 60 s captures all."""
    rows = monte_carlo("swap", range(1), ("none", "both"), extra=["sim.duration_s=5"])
    assert [row["time_to_capture_all"] for mode in rows.values() for row in mode] == [None, None]
    assert play("swap", "none", 0)["time_to_capture_all"] is not None
