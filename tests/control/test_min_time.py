"""Minimum-time capture (section V, corrected (12)-(14), errata 1 and 4) against independent oracles."""

from __future__ import annotations

import numpy as np
import pytest
from scipy.optimize import linprog

from pegsn.control import (
    axis_time,
    bang_bang,
    make_controller,
    capture_error,
    switching_function,
    time_to_capture,
    time_to_capture_matrix,
)
from pegsn.config import ControlConfig
from pegsn.control.min_time import axis_time_scalar
from pegsn.errors import PegsnError

ERRATA_STATE = (1.37, -2.30)  # (e, v) with U = 1, errata section 1
DT_FINE = 1e-4


def printed_axis_time(e: float, v: float, u: float) -> float:
    """The paper's printed (13), switching test ``2 U v >= -e |e|``: dimensionally wrong."""
    if 2 * u * v >= -e * abs(e):
        return (-v + np.sqrt(2 * v * v - 4 * u * e)) / u
    return (v + np.sqrt(2 * v * v + 4 * u * e)) / u


def random_states(rng: np.random.Generator, n: int, t_max: float) -> tuple[np.ndarray, ...]:
    """n states (e, v, U) with 1 <= T <= t_max, away from rest."""
    e, v, u = rng.uniform(-3, 3, 8 * n), rng.uniform(-3, 3, 8 * n), rng.uniform(0.5, 2.0, 8 * n)
    keep = np.flatnonzero((axis_time(e, v, u) <= t_max) & (axis_time(e, v, u) >= 1.0))[:n]
    assert keep.size == n
    return e[keep], v[keep], u[keep]


def simulate(e: np.ndarray, v: np.ndarray, u_max: np.ndarray, dt: float, n_steps: int):
    """Run ``bang_bang`` on ``e'' = u`` with the input held over each step (exact integration).

    Returns (|e|, |v|) before each step, each (n_steps, n).
    """
    e, v = np.array(e, dtype=float), np.array(v, dtype=float)
    abs_e, abs_v = np.empty((n_steps, *e.shape)), np.empty((n_steps, *e.shape))
    for k in range(n_steps):
        abs_e[k], abs_v[k] = np.abs(e), np.abs(v)
        u = bang_bang(e, v, u_max)
        e += v * dt + 0.5 * dt * dt * u
        v += u * dt
    return abs_e, abs_v


REST_BOX = 1e-3  # |e| [m] and |v| [m/s] that count as captured in the simulations (states are O(1))


def first_at_rest(abs_e: np.ndarray, abs_v: np.ndarray, dt: float) -> np.ndarray:
    """First time [s] with ``|e|, |v| <= REST_BOX``, (n,) (nan where never)."""
    near = (abs_e <= REST_BOX) & (abs_v <= REST_BOX)
    return np.where(near.any(axis=0), near.argmax(axis=0) * dt, np.nan)


@pytest.fixture(scope="module")
def fine_simulation():
    """The errata state (index 0) and 20 random ones, simulated together at dt = 1e-4 to t = 4.7 s.

    Returns (e, v, U, time at rest, |e| and |v| at every step).
    """
    e, v, u = random_states(np.random.default_rng(7), 20, t_max=4.5)
    e, v, u = np.r_[ERRATA_STATE[0], e], np.r_[ERRATA_STATE[1], v], np.r_[1.0, u]
    abs_e, abs_v = simulate(e, v, u, DT_FINE, int(4.7 / DT_FINE))
    return e, v, u, first_at_rest(abs_e, abs_v, DT_FINE), abs_e, abs_v


def test_errata_example_simulation_matches_corrected_formula_not_printed(fine_simulation):
    e, v = ERRATA_STATE
    t_sim = fine_simulation[3][0]
    assert t_sim == pytest.approx(4.56, abs=0.01)
    # The errata note quotes 4.565; the exact value of the corrected (13) is -v + sqrt(2 v^2 - 4 e).
    assert axis_time(e, v, 1.0) == pytest.approx(2.30 + np.sqrt(2 * 2.30**2 - 4 * 1.37), rel=1e-14)
    assert axis_time(e, v, 1.0) == pytest.approx(t_sim, abs=0.01)
    printed = printed_axis_time(e, v, 1.0)
    assert printed == pytest.approx(1.71, abs=0.005)
    assert abs(printed - t_sim) > 2.5  # the printed form fails this check
    k = int(printed / DT_FINE)
    abs_e, abs_v = fine_simulation[4][k, 0], fine_simulation[5][k, 0]
    assert abs_e > 1.0 and abs_v > 0.5  # at the printed time the pursuer is far from capture


def test_bang_bang_reaches_rest_in_minimum_time(fine_simulation):
    e, v, u, t_sim, abs_e, abs_v = fine_simulation
    t_min = axis_time(e, v, u)
    # Arrival within the box a little before T; the held input overshoots the switching curve
    # by O(dt), which costs O(sqrt(dt)) near the end, inside the box.
    assert np.all(t_sim <= t_min) and np.all(t_sim >= t_min - 5e-3)
    for k, t in enumerate(t_min):  # and it stays captured
        after = slice(int((t + 0.05) / DT_FINE), None)
        assert max(abs_e[after, k].max(), abs_v[after, k].max()) <= REST_BOX


def test_axis_time_at_rest_is_exactly_zero():
    assert axis_time(0.0, 0.0, 1.0) == 0.0
    assert np.all(axis_time(np.zeros((3, 2)), np.zeros((3, 2)), [1.0, 2.0]) == 0.0)


@pytest.mark.parametrize("u_max", [0.3, 1.0, 7.0])
def test_axis_time_on_switching_curve_is_speed_over_bound(u_max):
    v = np.linspace(-5, 5, 41)
    e = -v * np.abs(v) / (2 * u_max)  # on the curve, up to rounding
    np.testing.assert_array_equal(axis_time(e, v, u_max), np.abs(v) / u_max)
    np.testing.assert_allclose(axis_time(e, v, u_max), np.abs(v) / u_max, rtol=0, atol=0)


def test_axis_time_continuous_across_switching_curve():
    u_max = 1.5
    for v in (-2.0, -0.3, 0.4, 3.0):
        e_curve = -v * abs(v) / (2 * u_max)
        for scale in (1e-4, 1e-8, 1e-12, 1e-15):
            de = scale * max(abs(e_curve), 1.0)
            below, above = axis_time(e_curve - de, v, u_max), axis_time(e_curve + de, v, u_max)
            # sqrt-type growth on one side: |dT| <= sqrt(4 U de) / U + O(de)
            bound = 2 * np.sqrt(de / u_max) + 1e-12
            assert abs(below - abs(v) / u_max) <= bound
            assert abs(above - abs(v) / u_max) <= bound


def test_axis_time_closed_forms_and_no_warnings():
    # From rest at distance d: accelerate half way, brake half way: T = 2 sqrt(d / U).
    d = np.array([0.5, 2.0, 8.0])
    np.testing.assert_allclose(axis_time(d, 0.0, 2.0), 2 * np.sqrt(d / 2.0), rtol=1e-14)
    np.testing.assert_allclose(axis_time(-d, 0.0, 2.0), 2 * np.sqrt(d / 2.0), rtol=1e-14)
    with np.errstate(all="raise"):  # a clipped root, no invalid sqrt anywhere
        grid = np.linspace(-4, 4, 101)
        t = axis_time(grid[:, None], grid[None, :], 0.7)
    assert np.isfinite(t).all() and (t >= 0).all()


def ruckig_time(e: float, v: float, u_max: float) -> float:
    ruckig = pytest.importorskip("ruckig")
    inp = ruckig.InputParameter(1)
    inp.current_position, inp.current_velocity, inp.current_acceleration = [e], [v], [0.0]
    inp.target_position, inp.target_velocity, inp.target_acceleration = [0.0], [0.0], [0.0]
    inp.max_velocity, inp.max_acceleration, inp.max_jerk = [1e9], [u_max], [float("inf")]
    trajectory = ruckig.Trajectory(1)
    result = ruckig.Ruckig(1).calculate(inp, trajectory)
    assert result == ruckig.Result.Working
    return trajectory.duration


def test_axis_time_matches_ruckig_time_optimal_trajectories():
    rng = np.random.default_rng(3)
    e, v, u = rng.uniform(-20, 20, 300), rng.uniform(-10, 10, 300), rng.uniform(0.05, 5.0, 300)
    oracle = np.array([ruckig_time(*state) for state in zip(e, v, u)])
    # Infinite jerk makes ruckig's profiles exact bang-bang; agreement to rounding.
    np.testing.assert_allclose(axis_time(e, v, u), oracle, rtol=1e-9, atol=1e-12)


def reachable_at(e: float, v: float, u_max: float, horizon: float, n: int = 100) -> bool:
    """Brute force: is (0, 0) reachable at exactly ``horizon`` with n held inputs |u_k| <= U (an LP)?"""
    h = horizon / n
    gain = h * h * (n - np.arange(n) - 0.5)  # effect of u_k on the final position
    constraints = np.vstack([gain, np.full(n, h)])
    result = linprog(
        np.zeros(n), A_eq=constraints, b_eq=[-(e + v * horizon), -v], bounds=[(-u_max, u_max)] * n
    )
    return result.status == 0


def lp_minimum_time(e: float, v: float, u_max: float) -> float:
    lo, hi = 0.0, 1.0
    while not reachable_at(e, v, u_max, hi):
        lo, hi = hi, 2 * hi
    for _ in range(14):
        mid = 0.5 * (lo + hi)
        lo, hi = (lo, mid) if reachable_at(e, v, u_max, mid) else (mid, hi)
    return hi


@pytest.mark.parametrize("e", [-2.0, -0.5, 0.7, 1.8])
@pytest.mark.parametrize("v", [-1.5, 0.0, 1.2])
def test_axis_time_matches_brute_force_lp_on_grid(e, v):
    u_max = 0.8
    # Held inputs are a subset of all controls: the LP time is >= T and converges as O(T / n).
    t = float(axis_time(e, v, u_max))
    assert t * (1 - 1e-9) <= lp_minimum_time(e, v, u_max) <= t * (1 + 3e-2)


def test_every_later_time_is_reachable_so_max_over_axes_is_exact():
    """(14): the faster axis can be slowed to arrive with the slowest, and no axis can go faster."""
    rng = np.random.default_rng(5)
    e, v = rng.uniform(-3, 3, (4, 2)), rng.uniform(-2, 2, (4, 2))
    u_max = np.array([0.6, 1.4])
    t_c = time_to_capture(e, v, u_max)
    for k in range(4):
        for axis in range(2):
            for stretch in (1.03, 1.5, 3.0):
                assert reachable_at(e[k, axis], v[k, axis], u_max[axis], t_c[k] * stretch)
        slowest = int(np.argmax(axis_time(e[k], v[k], u_max)))
        assert not reachable_at(e[k, slowest], v[k, slowest], u_max[slowest], t_c[k] * 0.97)


def test_time_to_capture_shapes_and_per_axis_bounds():
    rng = np.random.default_rng(0)
    e, v = rng.normal(size=(5, 3, 2)), rng.normal(size=(5, 3, 2))
    assert time_to_capture(e, v, 1.0).shape == (5, 3)
    assert time_to_capture(e[0, 0], v[0, 0], 1.0).shape == ()
    assert time_to_capture(rng.normal(size=(4, 3)), 0.0, [1.0, 2.0, 3.0]).shape == (4,)
    u_max = np.array([0.5, 2.0])
    expected = np.maximum(axis_time(e[..., 0], v[..., 0], 0.5), axis_time(e[..., 1], v[..., 1], 2.0))
    np.testing.assert_array_equal(time_to_capture(e, v, u_max), expected)
    np.testing.assert_array_equal(time_to_capture(e, v, 1.0), axis_time(e, v, 1.0).max(axis=-1))


@pytest.mark.parametrize("u_max", [0.0, -1.0, np.inf, np.nan, [1.0, 0.0], [1.0, np.inf], [np.nan, 1.0]])
def test_bad_bound_is_a_user_error(u_max):
    with pytest.raises(PegsnError, match="u_max"):
        time_to_capture(np.ones((1, 2)), np.ones((1, 2)), u_max)


def test_bang_bang_signs_and_shape():
    u_max = 2.0
    assert bang_bang(1.0, 0.0, u_max) == -2.0  # ahead of the evader at rest: thrust back
    assert bang_bang(-1.0, 0.0, u_max) == 2.0
    assert bang_bang(0.0, 1.0, u_max) == -2.0  # s = v|v| > 0
    assert bang_bang(0.0, -1.0, u_max) == 2.0
    v = np.array([-3.0, -0.5, 0.5, 3.0])
    on_curve = -v * np.abs(v) / (2 * u_max)
    np.testing.assert_array_equal(bang_bang(on_curve, v, u_max), -u_max * np.sign(v))
    at_rest = bang_bang(np.zeros((2, 3, 2)), np.zeros((2, 3, 2)), [1.0, 3.0])
    assert at_rest.shape == (2, 3, 2)
    assert np.all(at_rest == 0.0) and not np.signbit(at_rest).any()
    u = bang_bang(np.ones((4, 2)), np.zeros((4, 2)), [1.0, 3.0])
    np.testing.assert_array_equal(u, np.tile([-1.0, -3.0], (4, 1)))
    s = switching_function(np.ones(3), np.array([-2.0, 0.0, 1.0]), 1.5)
    np.testing.assert_array_equal(s, [3.0 - 4.0, 3.0, 4.0])
    assert make_controller(ControlConfig(method="bang-bang"), 0.1) is bang_bang


def test_capture_error_broadcasts_pursuers_against_evaders():
    pursuers = np.array([[0.0, 0.0, 1.0, 0.0], [10.0, 5.0, 0.0, -1.0]])
    evaders = np.array([[1.0, 2.0, 0.5, 0.5], [3.0, -1.0, 0.0, 0.0], [0.0, 0.0, 0.0, 2.0]])
    e, v = capture_error(pursuers[:, None, :], evaders[None, :, :], 2.0, 2.0)
    assert e.shape == v.shape == (2, 3, 2)
    np.testing.assert_array_equal(e[1, 0], [9.0, 3.0])  # p_p - p_e
    np.testing.assert_array_equal(v[1, 0], [-0.5, -1.5])  # v_p - v_e


def test_capture_error_propagates_delayed_estimate():
    """Errata 4: an estimate t_d old, propagated, gives the same T_c as a fresh one."""
    rng = np.random.default_rng(11)
    pursuers = rng.uniform(0, 100, (6, 4))
    evaders_now = rng.uniform(0, 100, (5, 4))
    t_now, delay = 30.0, rng.uniform(0.0, 4.0, 5)
    evaders_then = evaders_now.copy()
    evaders_then[:, :2] -= delay[:, None] * evaders_now[:, 2:]
    fresh = time_to_capture_matrix(pursuers, evaders_now, np.full(5, t_now), t_now, 0.5)
    delayed = time_to_capture_matrix(pursuers, evaders_then, t_now - delay, t_now, 0.5)
    assert fresh.shape == (6, 5)
    np.testing.assert_allclose(delayed, fresh, rtol=1e-12)
    stale = time_to_capture_matrix(pursuers, evaders_then, np.full(5, t_now), t_now, 0.5)
    assert not np.allclose(stale, fresh)  # ignoring the delay is wrong
    e, v = capture_error(pursuers[0], evaders_now[0], t_now, t_now)
    assert fresh[0, 0] == time_to_capture(e, v, 0.5)


def test_compiled_axis_time_equals_the_vectorised_corrected_13_off_the_curve():
    rng = np.random.default_rng(7)
    e, v, u = rng.uniform(-20, 20, 500), rng.uniform(-6, 6, 500), rng.uniform(0.1, 2.0, 500)
    compiled = np.array([axis_time_scalar(*x) for x in zip(e, v, u)])
    np.testing.assert_allclose(compiled, axis_time(e, v, u), rtol=1e-12, atol=1e-12)
    assert axis_time_scalar(0.0, 0.0, 0.5) == 0.0


def test_scalar_errors_are_refused_with_the_shape_they_need():
    """Killed mutants (mutmut): the message dropped or altered."""
    with pytest.raises(PegsnError, match=r"^time_to_capture: e and v need a spatial last axis, shape \(\.\.\., d\)$"):
        time_to_capture(1.0, 0.5, 1.0)


def test_the_curve_tolerance_reaches_the_per_axis_time():
    """``rtol`` is passed through to (13) (killed mutant: dropped). At e = -0.9, v = 1, U = 0.5 the state
    is 0.1 off the curve: inside a band of rtol = 0.5 it takes the curve's time |v| / U = 2 s."""
    e, v = np.array([[-0.9, 0.0]]), np.array([[1.0, 0.0]])
    assert time_to_capture(e, v, 0.5, rtol=0.5)[0] == pytest.approx(2.0)
    assert time_to_capture(e, v, 0.5)[0] == pytest.approx(float(axis_time(-0.9, 1.0, 0.5))) != pytest.approx(2.0)


def test_shapes_broadcast_like_numpy_and_integers_count_as_floats():
    """Each entry is the time of its own (e, v, U), checked against ruckig, whatever the shapes (a bound
    per axis against (n, 1) errors, a scalar v against a vector e, and the reverse); integer inputs give
    the float results. Killed mutants: ``_broadcast``'s shortcut taken for shapes that need broadcasting,
    and integer arrays kept as integers (the in-place float arithmetic then fails)."""
    e, v, u = np.array([[-3.0], [0.5], [2.0]]), np.array([[1.0], [-2.0], [0.0]]), np.array([0.5, 2.0])
    expected = np.array([[ruckig_time(e[i, 0], v[i, 0], u[j]) for j in range(2)] for i in range(3)])
    np.testing.assert_allclose(axis_time(e, v, u), expected, rtol=1e-9)
    np.testing.assert_allclose(axis_time(e[:, 0], 1.5, 2.0), [ruckig_time(x, 1.5, 2.0) for x in e[:, 0]], rtol=1e-9)
    np.testing.assert_allclose(axis_time(-1.5, v[:, 0], 0.5), [ruckig_time(-1.5, x, 0.5) for x in v[:, 0]],
                               rtol=1e-9)
    np.testing.assert_array_equal(axis_time([3, -2, 0], [1, 0, -4], 2), axis_time([3.0, -2.0, 0.0], [1.0, 0.0, -4.0], 2.0))
    np.testing.assert_array_equal(bang_bang([[3, -2]], [[1, 0]], [2, 1]), bang_bang([[3.0, -2.0]], [[1.0, 0.0]], [2.0, 1.0]))


def corrected_13(e: float, v: float, u: float) -> float:
    """(13) as printed in the module docstring (corrected form, errata 1), with no band around the curve."""
    s = 2 * u * e + v * abs(v)
    return (v + np.sqrt(2 * v * v + 4 * u * e)) / u if s > 0 else (-v + np.sqrt(2 * v * v - 4 * u * e)) / u


def at_band_ratio(k: float, side: float, v: float, u: float, rtol: float) -> float:
    """The e < 0 with ``s = side * k * tol``, tol = rtol (2 U |e| + v^2): both are linear in e."""
    e = (side * k * rtol * v * v - v * abs(v)) / (2 * u * (1 + side * k * rtol))
    assert e < 0
    return e


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_the_band_around_the_curve_is_rtol_of_2_u_abs_e_plus_v_squared_with_a_ramp_to_twice_that(side):
    """With rtol = 0.1 (so the band is wide) at v = 4, U = 2 (|e| near 4, so 2 U |e|, 2 U and |e| / 2U all
    differ): within the band (|s| = 0.95 tol) the time is the curve's |v| / U and the law brakes with
    -U sign(v); just past it (1.05 tol) and just inside twice it (1.95 tol) the time lies strictly between
    the curve's and (13)'s, and the law is -U sign(s); past twice the band (2.05 tol) it is (13) exactly.
    Killed mutants: each term of the band changed (2 U -> 3 U or 2 / U, |e| dropped, + v^2 -> - v^2, rtol
    alone) and the ramp's slope or floor changed."""
    v, u, rtol = 4.0, 2.0, 0.1
    curve = v / u
    for k, where in ((0.95, "band"), (1.05, "ramp"), (1.95, "ramp"), (2.05, "exact")):
        e = at_band_ratio(k, side, v, u, rtol)
        t, exact = float(axis_time(e, v, u, rtol=rtol)), corrected_13(e, v, u)
        law = float(bang_bang(e, v, u, rtol=rtol))
        if where == "band":
            assert t == pytest.approx(curve, rel=1e-12) and law == -u
        else:
            assert law == -u * side
        if where == "ramp":
            assert min(curve, exact) + 1e-3 < t < max(curve, exact) - 1e-3
        if where == "exact":
            assert t == pytest.approx(exact, rel=1e-12) and abs(exact - curve) > 0.05


@pytest.mark.parametrize("v", [1e-300, -1e-300, 5e-324, -5e-324])
def test_a_speed_whose_square_underflows_takes_its_time_on_the_curve(v):
    """At e = 0 the state is on the switching curve, T = |v| / U, also where v^2 underflows to 0
    (the other branch, sqrt(2|s| + 4 v^2) - |v|, then gave -|v| / U, a negative time)."""
    from pegsn.control.min_time import axis_time_scalar

    assert axis_time(0.0, v, 2.0) == abs(v) / 2.0
    assert axis_time_scalar(0.0, v, 2.0) == abs(v) / 2.0
