"""The animation writes one frame per scan and one at the game's end; an unknown format is a one-line user error."""

import pytest
from PIL import Image

from pegsn import config
from pegsn.errors import PegsnError
from pegsn.sim import run
from pegsn.viz.animate import animate_game, movie_writer


def test_gif_has_a_frame_per_scan_and_one_at_the_games_end(tmp_path):
    result = run(config.load(overrides=["evaders.count=1", "pursuers.count=1", "sim.duration_s=8.5"]))
    path = animate_game(result, tmp_path / "game.gif", width=100, height=100)
    assert result.duration_s == 8.5 and result.history.t[-1] == 8.0  # the game ends between scans
    with Image.open(path) as movie:
        assert movie.n_frames == len(result.history.t) + 1


def test_unknown_format_names_the_allowed_ones():
    with pytest.raises(PegsnError, match=r"--animate: .*\.gif or \.mp4"):
        movie_writer("game.avi")
