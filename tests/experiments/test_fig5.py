"""Fig. 5: the chosen instance shows the paper's two effects, and the files are written."""

import itertools
import json

import numpy as np

from pegsn.control import axis_time
from pegsn.experiments import figures
from pegsn.experiments.fig5 import SETUP, pick_instance


def _brute_assignments(cost):
    """Greedy written out (the smallest free entry, repeatedly) and the bottleneck by all 3! orders."""
    free, greedy = cost.astype(float).copy(), np.full(3, -1)
    for _ in range(3):
        i, j = np.unravel_index(np.argmin(free), free.shape)
        greedy[i] = j
        free[i, :] = free[:, j] = np.inf
    orders = np.array(list(itertools.permutations(range(3))))
    return greedy, orders, cost[np.arange(3), orders].max(axis=1)


def test_instance_shows_greedy_first_and_bottleneck_all_first():
    """Against oracles, not pick_instance's own filter: the two assignments are greedy's and a
    bottleneck-optimal one (brute force over the 3! orders), every capture time is its pair's
    time-to-capture (13)-(14), less at most the time to rest from the capture set's edge, and from these times alone greedy
    captures first and bottleneck captures all first, by at least 10%.
    Fails against fig5 assigning with greedy for both methods (no instance then), against the two
    assignments swapped in the result, and against capture times taken from the other method."""
    inst = pick_instance(0)
    cost, targets, caught = inst["cost"], inst["targets"], inst["caught"]
    greedy, orders, worst = _brute_assignments(cost)
    np.testing.assert_array_equal(targets["greedy"], greedy)
    assert cost[np.arange(3), targets["bottleneck"]].max() == worst.min()
    assert worst.min() < cost[np.arange(3), greedy].max()
    # the capture set (2 m, 0.5 m/s) is reached before rest: at most the time to rest from its edge
    early = float(axis_time(SETUP.capture_radius, SETUP.capture_speed, SETUP.u_max))
    for name in ("greedy", "bottleneck"):
        t_c = np.empty(3)
        t_c[targets[name]] = cost[np.arange(3), targets[name]]  # per evader
        assert np.all((t_c - early <= caught[name]) & (caught[name] <= t_c + 2 * SETUP.dt_s)), name
    g, o = caught["greedy"], caught["bottleneck"]
    assert g.min() < o.min() and o.max() <= 0.9 * g.max()


def test_fig5_writes_png_and_json(tmp_path):
    written = figures()["fig5"](tmp_path, 0)
    assert {p.name for p in written} == {"fig5.png", "fig5.json"}
    data = json.loads((tmp_path / "fig5.json").read_text())
    assert len(data["snapshot_times"]) == 4 and data["snapshot_times"] == sorted(data["snapshot_times"])
