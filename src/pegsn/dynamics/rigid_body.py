r"""The pursuer as a rigid body with body-frame thrusters (paper section II.B, eqs. 2-6, errata 2).

.. math::

    m \ddot p = R(\theta) u^b + m d, \quad I_z \ddot\theta = u_\theta^b, \quad
    |u^b_x| \le U_x,\ |u^b_y| \le U_y,\ |u^b_\theta| \le U_\theta, \quad
    \int (|u^b_x|^2 + |u^b_y|^2 + |u^b_\theta|^2)\,dt \le E ,                 (2)-(6)

with ``R(theta)`` the rotation by ``theta`` and ``d`` an additive disturbance [m/s^2]. The planners
and controllers keep the abstract model (7)-(9); the corrected mapping (10)-(11) (errata 2),
``u^b = m R(theta)^T u^o``, realises an abstract acceleration ``u^o`` exactly at the current attitude,
and the bound (8) ``|u^o_x|, |u^o_y| <= U / (sqrt(2) m)`` keeps every thruster within (5) for every
``theta``. Since ``|u^b|^2 = m^2 |u^o|^2``, the abstract budget ``E^o`` of (9) corresponds to
``E = m^2 E^o`` (the printed ``E^o = m E`` is not dimensionally consistent).

The attitude is held at a reference (or turned to a new one) by the discrete-time minimum-time law
(:mod:`pegsn.control.discrete`) on the wrapped angle error, with ``|u_theta| <= U_theta``.

Within a step the body thrust and torque are held. The translation is integrated exactly for a
fixed attitude, and with three-point Gauss-Legendre quadrature of the rotating thrust direction
while turning (error ``O((omega dt)^6)``); the truth can be the paper's plane or the
Clohessy-Wiltshire frame (:mod:`pegsn.dynamics.orbital`). Shapes: positions and velocities as
everywhere, ``state`` (n, 4) [x, y, vx, vy]; ``attitude`` (n, 2) [theta, omega] [rad, rad/s].
"""

from __future__ import annotations

import functools

import numba
import numpy as np

from pegsn.config import Config
from pegsn.control.discrete import fhan_scalar
from pegsn.dynamics import orbital
from pegsn.dynamics.base import Vehicles
from pegsn.dynamics.double_integrator import DoubleIntegratorSwarm, cap_speed
from pegsn.errors import PegsnError

_NODES, _WEIGHTS = np.polynomial.legendre.leggauss(3)
NODES, WEIGHTS = 0.5 * (_NODES + 1.0), 0.5 * _WEIGHTS
"""Gauss-Legendre nodes and weights on [0, 1] for the thrust held in a rotating body frame."""


def rotate(vector: np.ndarray, theta: np.ndarray) -> np.ndarray:
    """``R(theta) vector``: vectors (..., 2) rotated by angles (...) [rad]."""
    c, s = np.cos(theta), np.sin(theta)
    x, y = vector[..., 0], vector[..., 1]
    return np.stack([c * x - s * y, s * x + c * y], axis=-1)


def body_thrust(u_o: np.ndarray, theta: np.ndarray, mass: float) -> np.ndarray:
    """Corrected (10)-(11): body thrusts ``u^b = m R(theta)^T u^o`` [N], (..., 2), for the abstract
    acceleration ``u_o`` (..., 2) [m/s^2] at attitude ``theta`` (...) [rad]."""
    return mass * rotate(np.asarray(u_o, dtype=float), -np.asarray(theta, dtype=float))


def world_acceleration(u_b: np.ndarray, theta: np.ndarray, mass: float) -> np.ndarray:
    """(2)-(3): the acceleration ``R(theta) u^b / m`` [m/s^2], (..., 2), of body thrusts ``u_b`` [N]."""
    return rotate(np.asarray(u_b, dtype=float), np.asarray(theta, dtype=float)) / mass


def abstract_bound(thrust_max: float, mass: float) -> float:
    """(8): the per-axis abstract bound ``U / (sqrt(2) m)`` [m/s^2] that every attitude can realise."""
    return thrust_max / (np.sqrt(2.0) * mass)


def quantize(u: np.ndarray, bound: float, levels: int | None) -> np.ndarray:
    """Round each entry of ``u`` (clipped to ``[-bound, bound]``) to the nearest of ``levels`` evenly
    spaced values over ``[-bound, bound]`` (both ends included); unchanged when ``levels`` is None."""
    u = np.clip(u, -bound, bound)
    if levels is None:
        return u
    spacing = 2.0 * bound / (levels - 1)
    return np.round((u + bound) / spacing) * spacing - bound


@functools.lru_cache(maxsize=64)
def _weighted_kernel(orbit_n: float, dt: float) -> np.ndarray:
    """(K, 4, 2) ``w_k Phi(dt - s_k) B``: the quadrature's weights times the input kernel at its nodes
    (read only)."""
    weighted = WEIGHTS[:, None, None] * orbital.input_kernel(orbit_n, dt - NODES * dt)
    weighted.flags.writeable = False
    return weighted


@numba.njit(cache=True)
def _thrust_response(attitude, u_b, torque, disturbance, dt, mass, inertia, nodes, weighted):
    """``dt`` times the quadrature of the held body thrust's response over the step, (n, 4), and the new
    attitude (n, 2): the loop of :func:`step`, compiled. Per node ``s_k = nodes_k dt`` the attitude
    ``theta + omega s + alpha s^2 / 2``, the thrust rotated into the plane over ``mass`` plus the
    disturbance, weighted by ``weighted`` (K, 4, 2) and summed over nodes, then axes."""
    n, nodes_k = len(u_b), len(nodes)
    response = np.empty((n, 4))
    new_attitude = np.empty((n, 2))
    accel = np.empty((nodes_k, 2))
    for p in range(n):
        theta, omega = attitude[p, 0], attitude[p, 1]
        alpha = torque[p] / inertia
        for k in range(nodes_k):
            s = nodes[k] * dt
            angle = theta + omega * s + 0.5 * alpha * s * s
            c, sn = np.cos(angle), np.sin(angle)
            accel[k, 0] = (c * u_b[p, 0] - sn * u_b[p, 1]) / mass + disturbance[p, 0]
            accel[k, 1] = (sn * u_b[p, 0] + c * u_b[p, 1]) / mass + disturbance[p, 1]
        for i in range(4):
            total = 0.0
            for k in range(nodes_k):  # numpy.einsum's order: each node's two axes summed, then added on
                total = (0.0 + weighted[k, i, 0] * accel[k, 0] + weighted[k, i, 1] * accel[k, 1]) + total
            response[p, i] = dt * total
        new_attitude[p, 0] = theta + omega * dt + 0.5 * alpha * dt * dt
        new_attitude[p, 1] = omega + alpha * dt
    return response, new_attitude


def step(state: np.ndarray, attitude: np.ndarray, u_b: np.ndarray, torque: np.ndarray, dt: float, *,
         mass: float, inertia: float, disturbance: np.ndarray | float = 0.0, orbit_n: float = 0.0
         ) -> tuple[np.ndarray, np.ndarray]:
    """Advance (2)-(4) by ``dt`` [s] with body thrusts ``u_b`` (n, 2) [N] and torque (n,) [N m] held.

    state (n, 4), attitude (n, 2); disturbance (n, 2) or scalar [m/s^2], held; orbit_n [rad/s], 0 for
    the paper's plane. Returns the new ``(state, attitude)``: ``Phi x + dt sum_k w_k Phi(dt - s_k) B a(s_k)``,
    ``a(s)`` the thrust at the attitude of time ``s`` into the step (:func:`world_acceleration`) plus
    the disturbance.
    """
    disturbance = np.broadcast_to(np.asarray(disturbance, dtype=float), u_b.shape)
    response, new_attitude = _thrust_response(attitude, np.asarray(u_b, dtype=float), np.asarray(torque, dtype=float),
                                              disturbance, float(dt), float(mass), float(inertia), NODES,
                                              _weighted_kernel(float(orbit_n), float(dt)))
    phi, _ = orbital.transition(float(orbit_n), float(dt))
    return state @ phi.T + response, new_attitude


class RigidBodySwarm:
    """Pursuers on the rigid-body model: the :class:`~pegsn.dynamics.base.Vehicles` interface.

    ``apply(u, dt)`` takes abstract accelerations (n, 2), clips them to (8), maps them through the
    corrected (10)-(11) at the current attitude, quantizes each thruster to ``thrust_levels`` (if
    given), adds the attitude torque, scales the step down to what is left of the budget (6) (the
    integral is exact: inputs are held over the step), draws the disturbance ``U(-d, d)`` per axis
    and step, and integrates; a ``max_speed`` [m/s] scales the velocity down to it after the step.
    ``energy_used`` (n,) is the integral (6) [N^2 s].
    """

    def __init__(self, state: np.ndarray, *, mass: float, inertia: float, thrust_max: float,
                 torque_max: float, energy_budget: float, thrust_levels: int | None = None,
                 disturbance_max: float = 0.0, rng: np.random.Generator | None = None,
                 orbit_n: float = 0.0, heading: np.ndarray | float = 0.0, max_speed: float | None = None) -> None:
        self.state = np.array(state, dtype=float).reshape(-1, 4)
        n = len(self.state)
        self.attitude = np.column_stack([np.broadcast_to(np.asarray(heading, dtype=float), (n,)), np.zeros(n)])
        self.heading_ref = self.attitude[:, 0].copy()
        self.mass, self.inertia = float(mass), float(inertia)
        self.thrust_max, self.torque_max = float(thrust_max), float(torque_max)
        self.energy_budget = float(energy_budget)
        self.thrust_levels = thrust_levels
        self.disturbance_max = float(disturbance_max)
        if self.disturbance_max > 0 and rng is None:
            raise ValueError("RigidBodySwarm: a disturbance needs a random generator")
        self.rng = rng
        self.orbit_n = float(orbit_n)
        self.max_speed = max_speed
        self.energy_used = np.zeros(n)

    @property
    def u_max(self) -> float:
        """The abstract bound (8) [m/s^2]."""
        return abstract_bound(self.thrust_max, self.mass)

    def turn_to(self, heading: np.ndarray | float) -> None:
        """Ask the attitude controller to turn to ``heading`` (n,) or scalar [rad] and hold it there."""
        self.heading_ref = np.broadcast_to(np.asarray(heading, dtype=float), self.heading_ref.shape).copy()

    def apply(self, u: np.ndarray, dt: float) -> np.ndarray:
        """Hold abstract acceleration ``u`` (n, 2) [m/s^2] for ``dt`` [s]; return the thrust's
        acceleration actually applied (n, 2), in the plane, at the step's start attitude."""
        u_b, torque, self.energy_used, applied = _held_inputs(
            np.ascontiguousarray(u, dtype=float).reshape(-1, 2), self.attitude, self.heading_ref, self.energy_used,
            float(dt), self.u_max, self.mass, self.inertia, self.thrust_max, self.thrust_levels or 0,
            self.torque_max, self.energy_budget)
        disturbance = (self.rng.uniform(-self.disturbance_max, self.disturbance_max, size=(len(u), 2))
                       if self.disturbance_max > 0 else 0.0)
        self.state, self.attitude = step(self.state, self.attitude, u_b, torque, dt, mass=self.mass,
                                         inertia=self.inertia, disturbance=disturbance, orbit_n=self.orbit_n)
        self.state[:, 2:] = cap_speed(self.state[:, 2:], self.max_speed)
        return applied


@numba.njit(cache=True)
def _clip(x, bound):
    return min(max(x, -bound), bound)


@numba.njit(cache=True)
def _held_inputs(u, attitude, heading_ref, used, dt, u_max, mass, inertia, thrust_max, levels, torque_max, budget):
    """The inputs a step holds, pursuer by pursuer (compiled), as :class:`RigidBodySwarm` describes: ``u``
    (n, 2) clipped to (8) and mapped by :func:`body_thrust`, then :func:`quantize` (``levels`` 0: not); the
    torque that holds or turns the attitude to ``heading_ref``, the discrete minimum-time law
    (:func:`~pegsn.control.discrete.discrete_min_time`) on the error wrapped to ``[-pi, pi)``, clipped to
    (5); both scaled as :func:`~pegsn.dynamics.double_integrator.budget_scale` does to what is left of the
    budget (6), whose integrand is ``|u^b|^2 + u_theta^2``. Returns the body thrusts (n, 2), torques (n,),
    the energy used after the step (n,) and the thrust's acceleration in the plane (n, 2)
    (:func:`world_acceleration`)."""
    n = len(u)
    u_b, torque, used_after, applied = np.empty((n, 2)), np.empty(n), np.empty(n), np.empty((n, 2))
    spacing = 2.0 * thrust_max / (levels - 1) if levels > 0 else 1.0
    rate = torque_max / inertia
    for p in range(n):
        theta, omega = attitude[p, 0], attitude[p, 1]
        ux, uy = _clip(u[p, 0], u_max), _clip(u[p, 1], u_max)
        c, s = np.cos(-theta), np.sin(-theta)
        bx, by = _clip(mass * (c * ux - s * uy), thrust_max), _clip(mass * (s * ux + c * uy), thrust_max)
        if levels > 0:
            bx = np.rint((bx + thrust_max) / spacing) * spacing - thrust_max
            by = np.rint((by + thrust_max) / spacing) * spacing - thrust_max
        error = (theta - heading_ref[p] + np.pi) % (2.0 * np.pi) - np.pi
        tq = _clip(inertia * fhan_scalar(error - 0.5 * dt * omega, omega, rate, dt), torque_max)
        demand = (bx * bx + by * by + tq * tq) * dt
        left = max(budget - used[p], 0.0)
        if demand > left:
            scale = np.sqrt(left / demand)
            bx, by, tq = bx * scale, by * scale, tq * scale
        u_b[p, 0], u_b[p, 1], torque[p] = bx, by, tq
        used_after[p] = used[p] + (bx * bx + by * by + tq * tq) * dt
        c, s = np.cos(theta), np.sin(theta)
        applied[p, 0], applied[p, 1] = (c * bx - s * by) / mass, (s * bx + c * by) / mass
    return u_b, torque, used_after, applied


def make_pursuers(config: Config, state: np.ndarray, rng: np.random.Generator) -> Vehicles:
    """The pursuers of ``config.pursuers.model`` starting at ``state`` (n, 4), at heading 0.

    ``rigid-body`` (default) gets ``U = pursuers.thrust_bound``, ``E = m^2 E^o`` and, when
    ``orbit.altitude_km`` is set, the Clohessy-Wiltshire truth; ``double-integrator`` is the
    abstract model (7)-(9) in the paper's plane.
    """
    spec = config.pursuers
    n_orbit = orbital.mean_motion(config.orbit.altitude_km)
    if spec.model == "double-integrator":
        if n_orbit > 0:
            raise PegsnError("pursuers.model: the orbit (orbit.altitude_km) needs 'rigid-body'")
        return DoubleIntegratorSwarm(state, u_max=spec.u_max, energy_budget=spec.energy_budget,
                                     max_speed=spec.max_speed)
    return RigidBodySwarm(state, mass=spec.mass, inertia=spec.inertia, thrust_max=spec.thrust_bound,
                          torque_max=spec.torque_max, energy_budget=spec.mass**2 * spec.energy_budget,
                          thrust_levels=spec.thrust_levels, disturbance_max=spec.disturbance_max,
                          rng=rng, orbit_n=n_orbit, max_speed=spec.max_speed)


#: the compiled kernels the swarm calls, loaded before a game (:meth:`pegsn.sim.game.Game.reset`)
KERNELS = (_thrust_response, _held_inputs)
