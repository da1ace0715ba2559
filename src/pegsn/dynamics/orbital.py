r"""Relative motion in a circular orbit: the Clohessy-Wiltshire (Hill) equations.

The paper's plane is a frame that orbits with the swarm. Over minutes the true in-plane motion
relative to a chief on a circular orbit of mean motion ``n`` [rad/s] is, with ``x`` radial
(away from the Earth) and ``y`` along-track [m],

.. math::

    \ddot x - 2 n \dot y - 3 n^2 x = u_x, \qquad \ddot y + 2 n \dot x = u_y .

States are ``(..., 4)`` ``[x, y, vx, vy]`` [m, m, m/s, m/s] as everywhere else, inputs ``(..., 2)``
[m/s^2]. ``n = 0`` is the paper's inertial plane (the double integrator (7)). The discrete-time
transition with the input held over a step (zero-order hold) is exact: ``expm`` of the augmented
matrix ``[[A, B], [0, 0]] dt`` gives ``Phi = e^{A dt}`` and ``Gamma = int_0^dt e^{A s} B ds``.
That exponential is of a 6 x 6 matrix, so it runs in one BLAS thread: on a loaded machine each call
that wakes scipy's OpenBLAS pool waits for its threads (13-20 ms at load 5, against 0.05 ms in one
thread, with the same bits), and a process's first game computes four of them.
"""

from __future__ import annotations

import functools

import numpy as np
from scipy.linalg import expm
from threadpoolctl import ThreadpoolController

from pegsn.errors import PegsnError

MU_EARTH = 3.986004418e14
"""Earth's gravitational parameter GM [m^3/s^2] (WGS 84)."""
R_EARTH = 6378137.0
"""Earth's equatorial radius [m] (WGS 84)."""

_BLAS = ThreadpoolController()  # the BLAS libraries loaded with scipy.linalg, whose threads transition limits


def mean_motion(altitude_km: float | None) -> float:
    """Mean motion ``n = sqrt(mu / (R + h)^3)`` [rad/s] of a circular orbit ``altitude_km`` up; 0 for None."""
    if altitude_km is None:
        return 0.0
    if not altitude_km > 0:
        raise PegsnError(f"orbit.altitude_km: must be > 0, got {altitude_km!r}")
    return float(np.sqrt(MU_EARTH / (R_EARTH + 1e3 * altitude_km) ** 3))


def cw_matrices(n: float) -> tuple[np.ndarray, np.ndarray]:
    """Continuous-time ``A`` (4, 4) and ``B`` (4, 2) of the CW equations for mean motion ``n`` [rad/s]."""
    a = np.zeros((4, 4))
    a[0, 2] = a[1, 3] = 1.0
    a[2, 0], a[2, 3], a[3, 2] = 3.0 * n * n, 2.0 * n, -2.0 * n
    return a, np.vstack([np.zeros((2, 2)), np.eye(2)])


@functools.lru_cache(maxsize=64)
def transition(n: float, dt: float) -> tuple[np.ndarray, np.ndarray]:
    """Exact zero-order-hold transition ``(Phi (4, 4), Gamma (4, 2))`` over ``dt`` [s] (read-only arrays)."""
    a, b = cw_matrices(n)
    augmented = np.zeros((6, 6))
    augmented[:4, :4], augmented[:4, 4:] = a, b
    with _BLAS.limit(limits=1, user_api="blas"):
        full = expm(augmented * dt)
    phi, gamma = full[:4, :4].copy(), full[:4, 4:].copy()
    phi.flags.writeable = gamma.flags.writeable = False
    return phi, gamma


def input_kernel(n: float, lags: np.ndarray) -> np.ndarray:
    """``Phi(tau) B`` (K, 4, 2) for lags ``tau`` (K,) [s]: the response at a step's end to an impulse
    of acceleration ``tau`` before it (used to integrate inputs that vary within a step)."""
    return np.stack([transition(float(n), float(tau))[0][:, 2:] for tau in np.asarray(lags, dtype=float)])


def step(state: np.ndarray, u: np.ndarray, dt: float, n: float) -> np.ndarray:
    """Exact CW step: ``Phi x + Gamma u`` with ``u`` (..., 2) [m/s^2] held for ``dt`` [s]; state (..., 4)."""
    phi, gamma = transition(float(n), float(dt))
    return np.asarray(state, dtype=float) @ phi.T + np.asarray(u, dtype=float) @ gamma.T


def tidal_acceleration(state: np.ndarray, n: float) -> np.ndarray:
    """The CW terms that the double-integrator planner does not model, ``(2 n vy + 3 n^2 x, -2 n vx)``
    [m/s^2], shape (..., 2), for relative states (..., 4): the disturbance a controller must absorb."""
    state = np.asarray(state, dtype=float)
    return np.stack([2.0 * n * state[..., 3] + 3.0 * n * n * state[..., 0], -2.0 * n * state[..., 2]], axis=-1)
