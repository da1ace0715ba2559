from math import comb

import numpy as np
import pytest
from scipy import stats

from pegsn.network.transport import (
    delay_mean,
    delay_variance,
    delivery_probability,
    sample_delays,
    sample_delivered,
    transport,
)

SAMPLES = 40_000


def test_delivery_probability_closed_form_and_edge_cases():
    np.testing.assert_allclose(delivery_probability([0, -1, 1, 2], 0.05), [1.0, 0.0, 0.95, 1 - 0.0975**2])
    k = np.arange(1, 20)
    assert np.all(delivery_probability(k, 0.0) == 1.0)
    assert np.all(delivery_probability(k, 1.0) == 0.0)
    # k disjoint paths beat a single k-hop path
    assert np.all(delivery_probability(k[1:], 0.3) > 0.7 ** k[1:])


@pytest.mark.parametrize("p_te", [0.05, 0.3])
@pytest.mark.parametrize("k", [1, 2, 3, 5, 8])
def test_delivery_rate_matches_formula(k, p_te):
    rate = sample_delivered(np.full(SAMPLES, k), p_te, np.random.default_rng(k)).mean()
    p = 1 - (1 - (1 - p_te) ** k) ** k
    assert abs(rate - p) <= 5 * np.sqrt(p * (1 - p) / SAMPLES) + 1e-12


def test_supernode_and_unreachable_reports():
    k = np.array([0, 0, -1, -1])
    delivered = sample_delivered(k, 0.5, np.random.default_rng(0))
    np.testing.assert_array_equal(delivered, [True, True, False, False])
    np.testing.assert_array_equal(sample_delays(k, 0.5, np.random.default_rng(0)), 0)


@pytest.mark.parametrize("p_de", [0.05, 0.3])
@pytest.mark.parametrize("k", [1, 3, 8])
def test_delay_moments_match_negative_binomial(k, p_de):
    d = sample_delays(np.full(SAMPLES, k), p_de, np.random.default_rng(100 + k))
    mean, var = delay_mean(k, p_de), delay_variance(k, p_de)
    scipy_mean, scipy_var, excess_kurtosis = stats.nbinom(k, 1 - p_de).stats("mvk")
    np.testing.assert_allclose([mean, var], [scipy_mean, scipy_var])
    assert abs(d.mean() - mean) <= 5 * np.sqrt(var / SAMPLES)
    fourth = (excess_kurtosis + 3) * var**2  # central fourth moment, for the standard error of the variance
    assert abs(d.var(ddof=1) - var) <= 5 * np.sqrt((fourth - var**2) / SAMPLES)


def test_delay_pmf_is_eq_1():
    k, p_de = 3, 0.3
    d = sample_delays(np.full(SAMPLES, k), p_de, np.random.default_rng(9))
    support = np.arange(6)
    pmf = np.array([comb(k + x - 1, x) * (1 - p_de) ** k * p_de**x for x in support])
    freq = np.array([(d == x).mean() for x in support])
    assert np.all(np.abs(freq - pmf) <= 5 * np.sqrt(pmf * (1 - pmf) / SAMPLES))


def test_transport_arrival_times_are_whole_delays_after_sensing():
    k = np.full(1000, 4)
    t_sensed = np.full(1000, 7.0)
    rng = np.random.default_rng(1)
    delivered, t_arrival = transport(t_sensed, k, rng, p_te=0.2, p_de=0.4, delay_step_s=0.5)
    assert t_arrival.shape == (delivered.sum(),)
    steps = (t_arrival - 7.0) / 0.5
    assert np.all(steps >= 0) and np.allclose(steps, np.round(steps)) and steps.max() > 0


def test_a_delay_lasts_delay_step_s_and_delays_are_counted_in_integers():
    """Arrival = sensing + d * delay_step_s, with d's mean that of eq. (1) (within 5 standard errors);
    killed mutants (mutmut): ``d / delay_step_s`` (the mean then 16 times too large at 0.25 s) and the
    delay count built as floats."""
    k = np.full(SAMPLES, 3)
    rng = np.random.default_rng(4)
    delivered, t_arrival = transport(np.zeros(SAMPLES), k, rng, p_te=0.0, p_de=0.3, delay_step_s=0.25)
    assert delivered.all()
    mean, sd = float(delay_mean(3, 0.3)), float(np.sqrt(delay_variance(3, 0.3)))
    assert abs(t_arrival.mean() / 0.25 - mean) < 5 * sd / np.sqrt(SAMPLES)
    assert sample_delays(k[:10], 0.3, rng).dtype == np.int64
