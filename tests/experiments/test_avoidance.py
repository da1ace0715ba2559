"""The avoidance scenarios: a head-on swap collides without the safety layers and not with both."""

import numpy as np

from pegsn.experiments.avoidance import MODES, play, ring, summarise


def test_ring_puts_every_goal_at_the_antipode():
    scene = ring(6, 20.0, np.random.default_rng(0), jitter=0.0)
    np.testing.assert_allclose(scene.goal, 100.0 - scene.start[:, :2], atol=1e-9)
    np.testing.assert_allclose(np.linalg.norm(scene.start[:, :2] - 50, axis=1), 20.0)


def test_head_on_swap_collides_without_layers_and_not_with_both():
    seeds = range(3)
    rows = {mode: [{"seed": s, **play("swap", mode, s)} for s in seeds] for mode in ("none", "both")}
    assert all(row["collisions"] > 0 for row in rows["none"])
    assert all(row["collisions"] == 0 and row["min_separation"] >= 1.0 for row in rows["both"])
    table = summarise(rows)
    assert table["none"]["penalty_median"] == 0.0
    assert -0.10 <= table["both"]["penalty_median"] <= 0.10  # the planned capture may even come earlier
    assert set(MODES) == {"none", "follower", "planner", "both"}
