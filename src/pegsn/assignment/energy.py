r"""The energy-aware criterion of section V.B: least total energy subject to capturing all.

Flying the minimum-time feedback (12), each axis is driven at full thrust ``|u| = U`` for its own
minimum time ``T_axis`` (13) and then holds the evader's velocity with ``u = 0``, so the energy
(9) of capturing evader j by pursuer i is

.. math::

    E_{ij} = \sum_{\text{axes}} U^2 \, T_{\text{axis}, ij} \qquad [\mathrm{m^2/s^3}]

and the criterion is the least-sum assignment on ``E`` (every pursuer of the smaller side
assigned, so every evader captured when P >= E).
"""

from __future__ import annotations

import numpy as np
from numpy.typing import ArrayLike

from pegsn.assignment.base import Assignment, cost_matrix, min_sum
from pegsn.control import axis_time, capture_error


def capture_energy_matrix(
    pursuers: ArrayLike, evaders: ArrayLike, t_evaders: ArrayLike, t_now: float, u_max: ArrayLike
) -> np.ndarray:
    """Energy (9) [m^2/s^3] of each minimum-time capture, ``E[i, j]``; shapes and units as
    :func:`pegsn.control.time_to_capture_matrix` (pursuers (P, 4), evaders (E, 4)); returns (P, E)."""
    pursuers, evaders = np.asarray(pursuers, dtype=float), np.asarray(evaders, dtype=float)
    e, v = capture_error(pursuers[:, None, :], evaders[None, :, :], np.asarray(t_evaders)[None, :], t_now)
    u = np.broadcast_to(np.asarray(u_max, dtype=float), (2,))
    return (u**2 * axis_time(e, v, u)).sum(axis=-1)


def min_energy(cost: ArrayLike) -> Assignment:
    """Least total cost: ``cost`` (P, E) an energy matrix (:func:`capture_energy_matrix`).
    Returns ``(rows, cols)``; where no complete assignment avoids ``inf``, the fewest-inf one."""
    return min_sum(cost_matrix(cost))


min_energy.cost_matrix = "energy"  # the matrix the base station feeds it (pegsn.assignment.criterion)
