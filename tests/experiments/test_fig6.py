"""Fig. 6: both policies play the same evaders and the snapshots are written."""

import numpy as np

from pegsn.cli import main
from pegsn.experiments.fig6 import fig6_config, headline
from pegsn.sim import run


def test_policies_share_the_evaders_until_the_first_capture():
    greedy, bottleneck = (run(fig6_config(3, p, ["sim.duration_s=25"])) for p in ("greedy", "bottleneck"))
    first = min(greedy.capture_times + bottleneck.capture_times + [25.0])
    k = int(np.searchsorted(greedy.history.t, first))
    np.testing.assert_array_equal(greedy.history.evader_position[:k], bottleneck.history.evader_position[:k])
    assert fig6_config(3, "greedy").evaders.appear_within_s == 30


def test_cli_writes_the_figure(tmp_path):
    assert main(["figure", "fig6", "--out", str(tmp_path / "f"), "--seed", "1"]) == 0
    assert (tmp_path / "f" / "fig6.png").stat().st_size > 20_000
    rows = (tmp_path / "f" / "fig6.md").read_text().splitlines()
    assert [row.split("|")[1].strip() for row in rows[2:]] == ["greedy", "bottleneck"]


def test_headline_counts_captures_and_the_evaders_that_left():
    result = run(fig6_config(3, "greedy", ["sim.duration_s=40", "evaders.mean_lifetime_s=20"]))
    head = headline(result)
    assert head["captured"] == result.captured and head["end_s"] == result.duration_s
    history = result.history.with_end()
    born = int((~np.all(np.isnan(history.evader_position[..., 0]), axis=0)).sum())
    alive_at_end = int((~np.isnan(history.evader_position[-1, :, 0])).sum())
    assert head["left_uncaught"] == born - result.captured - alive_at_end
