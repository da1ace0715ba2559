"""Fig. 4 experiment: paired draws, determinism, the table's statistics, and the files it writes."""

import json

import numpy as np
import pytest

from pegsn.experiments import fig4, figures

SMALL = fig4.Scenario(horizon_s=40.0)


def test_controllers_see_the_same_evader_paths_and_noise():
    draws = fig4.Draws.sample(0, 3, SMALL)
    runs = [fig4.simulate(name, 1.0, draws, SMALL, record=True) for name in ("robust", "discrete")]
    np.testing.assert_array_equal(runs[0]["evader"], runs[1]["evader"])
    assert not np.array_equal(runs[0]["pursuer"], runs[1]["pursuer"])
    np.testing.assert_array_equal(fig4.Draws.sample(0, 3, SMALL).noise, draws.noise)


def test_noise_free_capture_time_is_close_to_the_time_to_capture_bound():
    """Without noise and with a straight evader, the discrete law captures near T_c of (14)."""
    from pegsn.control import time_to_capture

    draws = fig4.Draws.sample(1, 5, SMALL)
    run = fig4.simulate("discrete", 0.0, draws, SMALL)
    velocity = SMALL.evader_speed * np.column_stack([np.cos(draws.heading), np.sin(draws.heading)])
    t_c = time_to_capture(-np.broadcast_to(SMALL.evader_start, (5, 2)), -velocity, SMALL.u_max)
    assert np.all(run["capture_time"] <= t_c + 2.2 * SMALL.dt_s)
    assert np.all(run["capture_time"] >= t_c - 2.0)  # the capture box is entered a little early


def test_summary_interval_is_the_t_interval_of_the_mean_over_captured_seeds():
    run = {"capture_time": np.array([10.0, 12.0, np.nan, 14.0]), "energy": np.ones(4),
           "flips_per_s": np.zeros(4), "max_tidal": np.zeros(4)}
    row = fig4.summarise(run)
    half = 4.302653 * 2.0 / np.sqrt(3)  # t_{0.975, 2} s / sqrt(n), s = 2 over the three captures
    assert row["capture_rate"] == 0.75 and row["capture_time_mean"] == 12.0
    assert row["capture_time_ci95"] == pytest.approx([12 - half, 12 + half])


def test_crossing_interpolates_the_sign_change():
    diffs = [{"noise_scale": k, "altitude_km": None, "pairs": 5, "mean": m} for k, m in ((0, 1.0), (1, -1.0))]
    assert fig4.crossing(diffs) == pytest.approx(0.5)
    assert fig4.crossing(diffs[:1]) is None


def test_the_figure_writes_picture_table_and_markdown(tmp_path):
    assert figures()["fig4"] is fig4.make
    written = fig4.make(tmp_path, 0, n_seeds=4, scales=(0.0, 1.0), altitudes=(500.0,), grid_factors=(1.0,),
                        scenario=SMALL)
    assert [p.name for p in written] == ["fig4.png", "fig4.json", "fig4.md"]
    assert written[0].read_bytes()[:4] == b"\x89PNG"
    table = json.loads(written[1].read_text())
    assert len(table["rows"]) == 3 * 3 and len(table["robust_minus_discrete_grid"]) == 1
    again = fig4.monte_carlo(0, 4, (0.0, 1.0), (500.0,), SMALL, grid_factors=(1.0,))
    example = table.pop("example")
    assert json.loads(json.dumps(again)) == table  # same seed, same table
    assert example["seed_index"] == fig4.median_seed(fig4.Draws.sample(0, 4, SMALL), SMALL)[0]


def test_the_example_is_the_seed_of_the_median_paired_difference():
    draws = fig4.Draws.sample(2, 9, SMALL)
    index, difference = fig4.median_seed(draws, SMALL)
    runs = [fig4.simulate(name, 1.0, draws, SMALL)["capture_time"] for name in ("robust", "discrete")]
    d = runs[0] - runs[1]
    d = d[~np.isnan(d)]
    assert difference == runs[0][index] - runs[1][index]
    assert (d < difference).sum() <= (len(d) - 1) // 2 and (d > difference).sum() <= len(d) // 2
