"""Pursuer-to-evader assignment on a time-to-capture matrix (paper section V.B, eq. 20).

Every assigner maps a (P, E) cost matrix to ``(rows, cols)`` exactly like
``scipy.optimize.linear_sum_assignment`` (:mod:`pegsn.assignment.base`). They are registered by
the configuration's ``assignment.method`` names in :mod:`pegsn.registry`; :func:`criterion` names
the matrix each one reads (the time-to-capture matrix, or for ``energy`` the energy matrix).

* ``greedy``: the paper's heuristic; repeatedly take the smallest remaining entry.
* ``bottleneck``: the exact linear bottleneck assignment (20), the fast threshold solver's own.
* ``bottleneck-min-sum``: among the bottleneck-optimal assignments, the least total time.
* ``lexicographic``: least last capture, then least second-to-last, ...
* ``energy``: least total energy subject to capturing all (section V.B's alternative).
* ``apollonius``: ``bottleneck-min-sum``, then the pursuers left over join the evaders whose
  dominance boundary they own (:mod:`pegsn.assignment.apollonius`; the base station applies
  :func:`helpers` after the assigner).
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
from pegsn.registry import register

register("assignment", "greedy", greedy)
register("assignment", "bottleneck", bottleneck)
register("assignment", "bottleneck-min-sum", partial(bottleneck, tie_break="min-sum"))
register("assignment", "lexicographic", partial(bottleneck, tie_break="lexicographic"))
register("assignment", "energy", min_energy)
apollonius = partial(bottleneck, tie_break="min-sum")
apollonius.helpers = allocate_helpers  # the rule the base station applies after it (pegsn.assignment.helpers)
register("assignment", "apollonius", apollonius)

CostMatrix = Callable[[np.ndarray, np.ndarray, np.ndarray, float, float], np.ndarray]
COST_MATRICES: dict[str, CostMatrix] = {"time": time_to_capture_matrix, "energy": capture_energy_matrix}
"""``(pursuers (P, 4), evaders (E, 4), t_evaders (E,), t_now, u_max) -> (P, E)``."""


def criterion(assigner: Assigner) -> str:
    """The cost matrix (a ``COST_MATRICES`` key) ``assigner`` is fed: its ``cost_matrix`` attribute
    (``min_energy``'s is ``"energy"``), else the time-to-capture matrix."""
    return getattr(assigner, "cost_matrix", "time")


def helpers(assigner: Assigner) -> Callable | None:
    """The rule that gives several pursuers one evader after ``assigner``'s one-to-one assignment: its
    ``helpers`` attribute (``apollonius``'s is :func:`~pegsn.assignment.apollonius.allocate_helpers`),
    else None."""
    return getattr(assigner, "helpers", None)


__all__ = [
    "COST_MATRICES",
    "TIE_BREAKS",
    "Assigner",
    "Assignment",
    "bottleneck",
    "bottleneck_value",
    "capture_energy_matrix",
    "criterion",
    "greedy",
    "helpers",
    "min_energy",
    "solve_bottleneck",
]
