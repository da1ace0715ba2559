"""Clohessy-Wiltshire truth: mean motion, exact discrete transition, two-body oracle."""

import numpy as np
import pytest
from scipy.integrate import solve_ivp
from scipy.linalg import expm

from pegsn import config
from pegsn.dynamics import orbital
from pegsn.dynamics.double_integrator import step as di_step
from pegsn.dynamics.evaders import EvaderPopulation
from pegsn.errors import PegsnError


def closed_form(n: float, t: float) -> np.ndarray:
    """The textbook CW state-transition matrix (x radial, y along-track), state [x, y, vx, vy]."""
    c, s = np.cos(n * t), np.sin(n * t)
    return np.array([
        [4 - 3 * c, 0, s / n, 2 * (1 - c) / n],
        [6 * (s - n * t), 1, -2 * (1 - c) / n, (4 * s - 3 * n * t) / n],
        [3 * n * s, 0, c, 2 * s],
        [-6 * n * (1 - c), 0, -2 * s, 4 * c - 3],
    ])


def test_mean_motion_matches_the_orbital_period():
    period = 2 * np.pi * np.sqrt((orbital.R_EARTH + 500e3) ** 3 / orbital.MU_EARTH)
    assert 2 * np.pi / orbital.mean_motion(500) == pytest.approx(period, rel=1e-12)
    assert period / 60 == pytest.approx(94.6, abs=0.1)  # a 500 km orbit lasts about 94.6 minutes
    assert orbital.mean_motion(None) == 0.0
    with pytest.raises(PegsnError, match="orbit.altitude_km"):
        orbital.mean_motion(-1)


@pytest.mark.parametrize("t", [0.1, 10.0, 600.0])
def test_transition_is_the_closed_form_and_gamma_its_integral(t):
    n = orbital.mean_motion(800)
    phi, gamma = orbital.transition(n, t)
    np.testing.assert_allclose(phi, closed_form(n, t), rtol=1e-9, atol=1e-12)
    quad_s = np.linspace(0, t, 2001)
    integrand = np.stack([closed_form(n, t - s)[:, 2:] for s in quad_s])
    np.testing.assert_allclose(gamma, np.trapezoid(integrand, quad_s, axis=0), rtol=1e-5, atol=1e-12)


def test_transition_runs_blas_in_one_thread_with_scipys_bits_and_restores_the_pool(monkeypatch):
    """The exponential runs with one BLAS thread (13-20 ms a call at load 5 in the pool, 0.05 ms in one),
    gives the bits of the unlimited ``expm``, and leaves the libraries' thread counts as they were."""
    seen = []
    monkeypatch.setattr(orbital, "expm", lambda m: seen.append(orbital._BLAS.info()) or expm(m))
    before = [lib["num_threads"] for lib in orbital._BLAS.info()]
    n, t = orbital.mean_motion(500), 0.0123456
    phi, gamma = orbital.transition.__wrapped__(n, t)
    assert seen and all(lib["num_threads"] == 1 for lib in seen[0])
    assert [lib["num_threads"] for lib in orbital._BLAS.info()] == before
    augmented = np.zeros((6, 6))
    augmented[:4, :4], augmented[:4, 4:] = orbital.cw_matrices(n)
    full = expm(augmented * t)
    assert np.array_equal(phi, full[:4, :4]) and np.array_equal(gamma, full[:4, 4:])


def test_no_orbit_is_the_double_integrator():
    state, u = np.array([[1.0, 2.0, 0.3, -0.4]]), np.array([[0.1, -0.2]])
    np.testing.assert_allclose(orbital.step(state, u, 2.0, 0.0), di_step(state, u, 2.0), atol=1e-14)


def two_body_relative(rel0: np.ndarray, altitude_km: float, t: float) -> np.ndarray:
    """Relative state in the Hill frame after ``t`` s, chief and deputy each propagated by two-body."""
    r0 = orbital.R_EARTH + 1e3 * altitude_km
    n = np.sqrt(orbital.MU_EARTH / r0**3)

    def rhs(_, x):
        r = x[:2]
        return np.r_[x[2:], -orbital.MU_EARTH * r / np.linalg.norm(r) ** 3]

    def hill(tau):
        radial = np.array([np.cos(n * tau), np.sin(n * tau)])
        return radial, np.array([-radial[1], radial[0]])

    x_hat, y_hat = hill(0.0)
    x, y, vx, vy = rel0
    chief0 = np.r_[r0 * x_hat, n * r0 * y_hat]
    deputy0 = chief0 + np.r_[x * x_hat + y * y_hat, vx * x_hat + vy * y_hat + n * (x * y_hat - y * x_hat)]
    ends = [solve_ivp(rhs, (0, t), s0, rtol=1e-13, atol=1e-9, method="DOP853").y[:, -1] for s0 in (chief0, deputy0)]
    d = ends[1] - ends[0]
    x_hat, y_hat = hill(t)
    px, py = d[:2] @ x_hat, d[:2] @ y_hat
    return np.array([px, py, d[2:] @ x_hat + n * py, d[2:] @ y_hat - n * px])


@pytest.mark.parametrize("altitude_km", [500.0, 800.0])
def test_cw_matches_a_nonlinear_two_body_propagation(altitude_km):
    rel0, t = np.array([60.0, -40.0, 0.2, -0.3]), 300.0
    truth = two_body_relative(rel0, altitude_km, t)
    n = orbital.mean_motion(altitude_km)
    cw = orbital.step(rel0, np.zeros(2), t, n)
    plane = di_step(rel0, np.zeros(2), t)
    assert np.linalg.norm(cw[:2] - truth[:2]) < 0.05  # metres, after 5 minutes
    assert np.linalg.norm(plane[:2] - truth[:2]) > 50 * np.linalg.norm(cw[:2] - truth[:2])


def test_tidal_acceleration_is_what_cw_adds_to_the_plane():
    n = orbital.mean_motion(500)
    state = np.array([50.0, -20.0, 0.4, 0.3])
    a, _ = orbital.cw_matrices(n)
    np.testing.assert_allclose((a @ state)[2:], orbital.tidal_acceleration(state, n), rtol=1e-12)


def test_evaders_follow_cw_when_an_orbit_is_set():
    cfg = config.load(overrides=["orbit.altitude_km=500", "evaders.count=3", "evaders.model=straight"])
    evaders = EvaderPopulation.sample(cfg, np.random.default_rng(1))
    start = evaders.state.copy()
    evaders.new_scan(np.random.default_rng(2))
    evaders.advance(0.0, 1.0)
    np.testing.assert_allclose(evaders.state, orbital.step(start, np.zeros((3, 2)), 1.0, orbital.mean_motion(500)))
    assert not np.allclose(evaders.state, di_step(start, np.zeros((3, 2)), 1.0), atol=1e-6, rtol=0)
