r"""Minimum-time capture of a constant-velocity evader by a bounded-thrust pursuer (paper section V).

Along one axis the pursuer-evader error obeys the double integrator ``e'' = u``, ``|u| <= U``, with
``e = p_p - p_e`` [m] and ``v = e' = v_p - v_e`` [m/s] (the evader keeps its velocity, Definition 1).
Capture means driving ``(e, v)`` to ``(0, 0)``. The paper's printed (12)-(13) are wrong
(``notes/paper-errata.md`` section 1); this module implements the corrected forms:

.. math::

    s = 2 U e + v |v|                                   \text{(switching function)}

    u = -U \;(s > 0), \quad +U \;(s < 0), \quad -U \operatorname{sign}(v) \;(s = 0)   \text{(12)}

    T = \begin{cases} (v + \sqrt{2 v^2 + 4 U e}) / U & s > 0 \\
                       (-v + \sqrt{2 v^2 - 4 U e}) / U & s < 0 \\
                       |v| / U & s = 0 \end{cases}    \text{(13)}

    T_c = \max_{\text{axes}} T                        \text{(14)}

(14) is exact: from any state the origin is reachable at rest at every ``T >= T_min``, so the faster
axes can be slowed to arrive together with the slowest.

"On the curve" means ``|s| <= rtol (2 U |e| + v^2)`` with ``rtol = CURVE_RTOL`` by default: both
terms of ``s`` have the units m^2/s^2, so the test is scale-free and absorbs the rounding of states
that were constructed on the curve (on one side ``T`` grows like ``sqrt(s)``, so without it a
rounding error of 1e-16 in ``s`` would show as 1e-8 in ``T``); ``axis_time`` ramps across the
band's edge, so it stays continuous. The problem has no absolute scale, so "at rest" is the
on-curve state with ``v = 0``, which the relative test makes exactly ``e = v = 0``; a dead band
around the origin belongs to the discrete-time controllers.

All functions are elementwise over numpy arrays and broadcast; ``u_max`` [m/s^2] is a scalar or
one bound per spatial axis, shape ``(d,)``, against the last axis of ``e`` and ``v``.
"""

from __future__ import annotations

import functools

import numba
import numpy as np
from numpy.typing import ArrayLike

from pegsn.errors import PegsnError

CURVE_RTOL = 1e-12
"""Relative tolerance of the "on the switching curve" test, see the module docstring."""


def _bound(u_max: ArrayLike) -> np.ndarray:
    u = np.asarray(u_max, dtype=float)
    if not (0.0 < float(u) < np.inf if u.ndim == 0 else ((u > 0.0) & (u < np.inf)).all()):
        raise PegsnError(f"u_max: must be finite and > 0, got {u_max!r}")
    return u


def switching_function(e: ArrayLike, v: ArrayLike, u_max: ArrayLike) -> np.ndarray:
    """The corrected switching function ``s = 2 U e + v |v|`` [m^2/s^2] (errata 1).

    e : (...) position error p_p - p_e [m];  v : (...) velocity error [m/s];  u_max : U [m/s^2].
    Returns s, the broadcast shape. ``s > 0``: above the curve (brake with -U); ``s < 0``: below.
    """
    e, v = np.asarray(e, dtype=float), np.asarray(v, dtype=float)
    return 2.0 * _bound(u_max) * e + v * np.abs(v)


def _broadcast(e: ArrayLike, v: ArrayLike, u: np.ndarray) -> tuple[tuple[int, ...], np.ndarray, np.ndarray]:
    """The common shape of ``e``, ``v`` and ``u``, and ``e``, ``v`` as float arrays of it (at least 1-d)."""
    e, v = np.asarray(e, dtype=float), np.asarray(v, dtype=float)
    if e.shape == v.shape and e.ndim >= max(u.ndim, 1) and e.shape[e.ndim - u.ndim :] == u.shape:
        return e.shape, e, v  # the common case, without the cost of broadcasting
    shape = np.broadcast_shapes(e.shape, v.shape, u.shape)
    return shape, *(np.broadcast_to(x, shape).reshape(shape or (1,)) for x in (e, v))


def _curve_tolerance(e: np.ndarray, v2: np.ndarray, u: np.ndarray, rtol: float) -> np.ndarray:
    """``rtol (2 U |e| + v^2)``: the band around the switching curve that counts as on it."""
    tol = np.abs(e)
    tol *= 2.0 * u
    tol += v2
    tol *= rtol
    return tol


def axis_time(e: ArrayLike, v: ArrayLike, u_max: ArrayLike, *, rtol: float = CURVE_RTOL) -> np.ndarray:
    """Minimum time [s] to drive one axis of ``(e, v)`` to rest at the origin, corrected (13).

    e, v : (...) position [m] and velocity [m/s] errors;  u_max : U [m/s^2], broadcast against them.
    Returns T, the broadcast shape: 0 exactly at rest, ``|v| / U`` on the switching curve,
    continuous across it; no warnings.

    Evaluated in an equivalent form without cancellation: with ``sigma = sign(s)`` the square root
    of (13) is ``sqrt(2 v^2 + 4 sigma U e) = sqrt(2 |s| + 4 v^2 [sigma v < 0])``, so
    ``U T = sqrt(2|s| + 4 v^2) - |v|`` where ``sigma v < 0`` and ``sqrt(2|s|) + |v|`` elsewhere. Both
    give ``|v|`` at ``s = 0``, where the second is taken: the first gives ``-|v|`` once ``v^2``
    underflows (|v| < 1.5e-154 m/s). Within the curve band ``|s| <= tol`` the curve value is taken, and
    ``|s|`` ramps back linearly over ``tol < |s| < 2 tol``: ``T`` is exact on the curve, exact
    outside the doubled band, and continuous.
    """
    u = _bound(u_max)
    shape, e, v = _broadcast(e, v, u)
    # In-place arithmetic: these arrays are (P, E, d) time-to-capture batches, memory bound.
    speed = np.abs(v)
    v2 = speed * speed
    s = np.multiply(e, 2.0 * u)
    s += v * speed  # s = 2 U e + v |v|
    toward = (s > 0) != (v > 0)  # sigma v < 0 (where v = 0 the v^2 term vanishes either way)
    toward &= s != 0  # on the curve both forms give |v|; this one also where v^2 underflows to 0
    np.abs(s, out=s)
    snapped = _curve_tolerance(e, v2, u, rtol)  # |s| -> min(max(2 (|s| - tol), 0), |s|)
    np.subtract(s, snapped, out=snapped)
    snapped *= 2.0
    np.maximum(snapped, 0.0, out=snapped)
    np.minimum(s, snapped, out=s)
    s *= 2.0
    v2 *= toward
    v2 *= 4.0
    s += v2
    np.sqrt(s, out=s)
    np.negative(speed, out=speed, where=toward)
    s += speed
    s /= u
    return s.reshape(shape)


def time_to_capture(e: ArrayLike, v: ArrayLike, u_max: ArrayLike, *, rtol: float = CURVE_RTOL) -> np.ndarray:
    """Time-to-capture T_c [s] of Definition 1, the max over axes (14) of the per-axis times (13).

    e, v : (..., d) position [m] and velocity [m/s] errors, last axis spatial;
    u_max : scalar or (d,) thrust-per-mass bounds [m/s^2].
    Returns T_c of shape (...).
    """
    t = axis_time(e, v, u_max, rtol=rtol)
    if t.ndim == 0:
        raise PegsnError("time_to_capture: e and v need a spatial last axis, shape (..., d)")
    # (14); a chain of np.maximum over the few axes is far faster than a reduction along a short last axis
    return functools.reduce(np.maximum, (t[..., k] for k in range(t.shape[-1])))


def bang_bang(e: ArrayLike, v: ArrayLike, u_max: ArrayLike, *, rtol: float = CURVE_RTOL) -> np.ndarray:
    """The corrected minimum-time feedback (12): the pursuer's acceleration [m/s^2].

    e, v : (..., d) errors [m], [m/s];  u_max : scalar or (d,) [m/s^2].
    Returns u of the broadcast shape (..., d): ``-U`` where ``s > 0``, ``+U`` where ``s < 0``,
    ``-U sign(v)`` on the switching curve (``|s| <= rtol (2U|e| + v^2)``), hence 0 at rest.
    """
    u = _bound(u_max)
    shape, e, v = _broadcast(e, v, u)
    s = 2.0 * u * e + v * np.abs(v)
    on_curve = np.abs(s) <= _curve_tolerance(e, v * v, u, rtol)
    return (-u * np.where(on_curve, np.sign(v), np.sign(s)) + 0.0).reshape(shape)  # + 0.0: no -0.0


def capture_error(
    pursuer_state: ArrayLike, evader_state: ArrayLike, t_evader: ArrayLike, t_now: ArrayLike
) -> tuple[np.ndarray, np.ndarray]:
    """Pursuer-evader error at ``t_now`` with the evader estimate propagated (errata 4).

    pursuer_state : (..., 4) [x, y, vx, vy] at ``t_now`` [m, m, m/s, m/s]
    evader_state : (..., 4) [x, y, vx, vy] estimated at ``t_evader`` [s], broadcast against the
        pursuers (pursuers (P, 1, 4) against evaders (1, E, 4) give P x E errors)
    t_evader : (...) time of each evader estimate, broadcast against ``evader_state[..., 0]``
    t_now : the pursuers' (current) time [s]
    Returns ``(e, v)``, each (..., 2): ``p_p - (p_e + (t_now - t_evader) v_e)`` and ``v_p - v_e``.
    """
    pursuer = np.asarray(pursuer_state, dtype=float)
    evader = np.asarray(evader_state, dtype=float)
    age = (np.asarray(t_now, dtype=float) - np.asarray(t_evader, dtype=float))[..., None]
    v_e = evader[..., 2:4]
    return pursuer[..., 0:2] - (evader[..., 0:2] + age * v_e), pursuer[..., 2:4] - v_e


def time_to_capture_matrix(
    pursuers: ArrayLike, evaders: ArrayLike, t_evaders: ArrayLike, t_now: float, u_max: ArrayLike
) -> np.ndarray:
    """The time-to-capture matrix C [s] of section V.B, ``C[i, j]`` for pursuer i and evader j.

    pursuers : (P, 4) states at ``t_now``;  evaders : (E, 4) estimates;  t_evaders : (E,) their times;
    t_now : [s];  u_max : scalar or (2,) [m/s^2].  Returns (P, E).
    """
    pursuers, evaders = np.asarray(pursuers, dtype=float), np.asarray(evaders, dtype=float)
    e, v = capture_error(pursuers[:, None, :], evaders[None, :, :], np.asarray(t_evaders)[None, :], t_now)
    return time_to_capture(e, v, u_max)


@numba.njit(cache=True)
def axis_time_scalar(e: float, v: float, u_max: float) -> float:
    """Corrected (13) on one axis, compiled for numba kernels (the planner's lattice search heuristic).

    The cancellation-free form of :func:`axis_time`, ``U T = sqrt(2|s| + 4 v^2) - |v|`` where
    ``sigma v < 0`` and ``sqrt(2|s|) + |v|`` elsewhere, without the band around the switching curve
    (it only absorbs rounding there)."""
    s = 2.0 * u_max * e + v * abs(v)
    if s != 0 and (s > 0) != (v > 0):  # on the curve, |v| (also where v^2 underflows to 0)
        return (np.sqrt(2.0 * abs(s) + 4.0 * v * v) - abs(v)) / u_max
    return (np.sqrt(2.0 * abs(s)) + abs(v)) / u_max
