"""Pursuer-to-evader assignment on a time-to-capture matrix (paper section V.B, eq. 20).

Every assigner maps a (P, E) cost matrix to ``(rows, cols)`` exactly like
``scipy.optimize.linear_sum_assignment`` (:mod:`pegsn.assignment.base`). ``ASSIGNERS`` maps the
configuration's ``assignment.method`` names to them; ``CRITERIA`` names the matrix each one
reads (the time-to-capture matrix, or for ``energy`` the energy matrix).

* ``greedy``: the paper's heuristic; repeatedly take the smallest remaining entry.
* ``bottleneck``: the exact linear bottleneck assignment (20), the fast threshold solver's own.
* ``bottleneck-min-sum``: among the bottleneck-optimal assignments, the least total time.
* ``lexicographic``: least last capture, then least second-to-last, ...
* ``energy``: least total energy subject to capturing all (section V.B's alternative).
* ``apollonius``: ``bottleneck-min-sum``, then the pursuers left over join the evaders whose
  dominance boundary they own (:mod:`pegsn.assignment.apollonius`; the base station applies
  :data:`HELPERS` after the assigner).
"""

from collections.abc import Callable
from functools import partial

import numpy as np

from pegsn.assignment.apollonius import allocate_helpers
from pegsn.assignment.base import Assigner, Assignment, bottleneck_value
from pegsn.assignment.bottleneck import TIE_BREAKS, bottleneck, solve_bottleneck
from pegsn.assignment.energy import capture_energy_matrix, min_energy
from pegsn.assignment.greedy import greedy
from pegsn.control import time_to_capture_matrix

ASSIGNERS: dict[str, Assigner] = {
    "greedy": greedy,
    "bottleneck": bottleneck,
    "bottleneck-min-sum": partial(bottleneck, tie_break="min-sum"),
    "lexicographic": partial(bottleneck, tie_break="lexicographic"),
    "energy": min_energy,
    "apollonius": partial(bottleneck, tie_break="min-sum"),
}

HELPERS = {"apollonius": allocate_helpers}
"""Methods that give several pursuers one evader, after the one-to-one assigner: name -> helper rule."""

CostMatrix = Callable[[np.ndarray, np.ndarray, np.ndarray, float, float], np.ndarray]
COST_MATRICES: dict[str, CostMatrix] = {"time": time_to_capture_matrix, "energy": capture_energy_matrix}
"""``(pursuers (P, 4), evaders (E, 4), t_evaders (E,), t_now, u_max) -> (P, E)``."""

CRITERIA: dict[str, str] = {name: "energy" if name == "energy" else "time" for name in ASSIGNERS}
"""The cost matrix (a ``COST_MATRICES`` key) each assigner is fed."""

__all__ = [
    "ASSIGNERS",
    "COST_MATRICES",
    "CRITERIA",
    "HELPERS",
    "TIE_BREAKS",
    "Assigner",
    "Assignment",
    "bottleneck",
    "bottleneck_value",
    "capture_energy_matrix",
    "greedy",
    "min_energy",
    "solve_bottleneck",
]
