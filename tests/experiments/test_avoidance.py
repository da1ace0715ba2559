"""The avoidance scenarios: a head-on swap collides without the safety layers and not with both."""

import numpy as np
import pytest

from pegsn.experiments.avoidance import MODES, play, ring, summarise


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
