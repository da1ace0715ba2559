"""Tutorial: a new assignment algorithm, checked against the layer's interface and measured.

The algorithm: least total time to capture (the classic linear assignment), which the paper's
section V.B sets against the bottleneck assignment's least *last* capture.
"""

import numpy as np
from scipy.optimize import linear_sum_assignment

from pegsn.assignment import bottleneck, bottleneck_value, greedy
from pegsn.control import time_to_capture_matrix
from pegsn.experiments.assignment_ratio import ChaseSetup, assign_batch, chase, instances


def min_sum(cost):
    """(P, E) cost -> (rows, cols): the assignment of least total cost (an Assigner)."""
    cost = np.asarray(cost, dtype=float)
    finite = np.where(np.isfinite(cost), cost, 1e12)  # scipy refuses inf; an unreachable pair is never chosen
    return linear_sum_assignment(finite)


# 1. The layer's interface: min(P, E) pairs, rows sorted, like scipy's linear_sum_assignment.
rows, cols = min_sum(np.array([[4.0, 1.0, 3.0], [2.0, 0.0, 5.0]]))
assert list(rows) == [0, 1] and len(set(cols)) == 2

# 2. Measure it on the same random 5 x 5 instances as the built-in assigners (paired).
setup = ChaseSetup()
pursuers, evaders = instances(setup, 5, 200, np.random.default_rng(0))
cost = np.array([time_to_capture_matrix(p, e, np.zeros(5), 0.0, setup.u_max) for p, e in zip(pursuers, evaders)])
last = {name: np.array([bottleneck_value(c, *assigner(c)) for c in cost])
        for name, assigner in (("bottleneck", bottleneck), ("min-sum", min_sum), ("greedy", greedy))}
for name, values in last.items():
    ratio = values / last["bottleneck"]
    print(f"{name:>10}: predicted last capture / bottleneck's, mean {ratio.mean():.3f}, worst {ratio.max():.3f}")
assert np.all(last["min-sum"] >= last["bottleneck"] - 1e-9)  # the bottleneck is least by construction

# 3. Fly the assignments: every pursuer after its evader with the minimum-time feedback (12).
for name, assigner in (("bottleneck", bottleneck), ("min-sum", min_sum)):
    caught, _, _ = chase(setup, pursuers[:20], evaders[:20], assign_batch(cost[:20], assigner))
    print(f"{name:>10}: flown last capture, median over 20 instances {np.median(caught.max(axis=1)):.1f} s")
