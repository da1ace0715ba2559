"""The abstract pursuer model (7)-(9): per-axis bounded acceleration and an energy budget."""

from __future__ import annotations

import numpy as np


def step(state: np.ndarray, u: np.ndarray, dt: float) -> np.ndarray:
    """Exact zero-order-hold step of x'' = u (eq. 7).

    state : (..., 4) [x, y, vx, vy];  u : (..., 2) held for ``dt`` [m/s^2].
    Returns the state ``dt`` later: p + v dt + u dt^2 / 2, v + u dt.
    """
    position, velocity = state[..., :2], state[..., 2:]
    return np.concatenate([position + velocity * dt + 0.5 * u * dt**2, velocity + u * dt], axis=-1)


def cap_speed(velocity: np.ndarray, max_speed: float | None) -> np.ndarray:
    """Velocities (n, 2) scaled down to at most ``max_speed`` (None: unchanged)."""
    if max_speed is None:
        return velocity
    speed = np.linalg.norm(velocity, axis=-1, keepdims=True)
    return velocity * np.minimum(1.0, max_speed / np.maximum(speed, 1e-12))


def energy_rate(u: np.ndarray) -> np.ndarray:
    """Integrand of the energy budget (9): |u_x|^2 + |u_y|^2, shape (...,) for u (..., 2)."""
    return np.sum(u * u, axis=-1)


def budget_scale(demand: np.ndarray, used: np.ndarray, budget: float) -> np.ndarray:
    """Factor (n,) on a step's held input so that its energy ``demand`` (n,) (quadratic in the input)
    spends at most what is left of ``budget`` after ``used`` (n,): 1, or ``sqrt(left / demand)``."""
    remaining = np.maximum(budget - used, 0.0)
    over = demand > remaining
    scale = np.ones_like(demand)
    scale[over] = np.sqrt(remaining[over] / demand[over])
    return scale


class DoubleIntegratorSwarm:
    """Pursuers on the abstract model: bounds (8) clip the input, the budget (9) cuts thrust when spent.

    Within a step the input is constant, so the energy used is ``|u|^2 dt`` exactly; the
    step that would overdraw the budget is scaled down to spend exactly what is left. With a
    ``max_speed`` [m/s] (``pursuers.max_speed``, the reachable speed fast evaders are measured
    against) the velocity is scaled down to it after each step.
    """

    def __init__(self, state: np.ndarray, *, u_max: float, energy_budget: float,
                 max_speed: float | None = None) -> None:
        self.state = np.array(state, dtype=float).reshape(-1, 4)
        self.max_speed = max_speed
        self.u_max = float(u_max)
        self.energy_budget = float(energy_budget)
        self.energy_used = np.zeros(len(self.state))

    def apply(self, u: np.ndarray, dt: float) -> np.ndarray:
        u = np.clip(np.asarray(u, dtype=float), -self.u_max, self.u_max)
        u = u * budget_scale(energy_rate(u) * dt, self.energy_used, self.energy_budget)[:, None]
        self.energy_used = self.energy_used + energy_rate(u) * dt
        self.state = step(self.state, u, dt)
        self.state[:, 2:] = cap_speed(self.state[:, 2:], self.max_speed)
        return u
