"""The TAC section V-C experiment: its scene statistics and the association F1."""

import numpy as np
import pytest
import scipy.stats

from pegsn.experiments.tracking_f1 import SCANS, f1, links_of_tracks, one_case, scene, true_links


def test_f1_of_link_sets():
    truth = {(0, 1), (1, 2), (3, 4)}
    assert f1(truth, truth) == 1.0
    assert f1(set(), truth) == 0.0
    # two of three true links found, one false: r = 2/3, p = 2/3
    assert f1({(0, 1), (1, 2), (2, 4)}, truth) == pytest.approx(2 / 3)


def test_links_of_tracks_and_truth_agree_on_a_perfect_hypothesis():
    scans = np.array([0, 0, 1, 1, 2, 2])
    label = np.array([0, 1, 0, -1, 0, 1])
    rows = np.array([[0, 2, 4], [1, -1, 5]])
    assert links_of_tracks(rows) == true_links(scans, label) == {(0, 2), (2, 4), (1, 5)}


def test_scene_counts_match_p_d_and_the_false_alarm_rate():
    """Detections ~ Binomial(K T, p_d), false alarms ~ Poisson(lambda T): within 4 sd."""
    K, p_d, lam = 20, 0.7, 10.0
    pos, scans, label = scene(K, np.random.default_rng(0), false_alarms=lam, p_d=p_d)
    n = K * SCANS
    assert abs((label >= 0).sum() - n * p_d) < 4 * np.sqrt(n * p_d * (1 - p_d))
    assert abs((label < 0).sum() - lam * SCANS) < 4 * np.sqrt(lam * SCANS)
    assert set(np.unique(scans)) == set(range(SCANS))


def test_one_case_is_reproducible_and_the_chain_helps_at_k_10():
    """MCMCDA improves on its nearest-neighbour seed: over cases 0-9 at K = 10 (5,000 samples) the
    paired 95% t interval of F1(MCMCDA) - F1(NN) lies above 0 (measured: it helps in every case,
    by 0.001 to 0.17). Fails against a chain whose result is its seed (checked)."""
    a = one_case(10, seed=0, samples=5000)
    assert a == one_case(10, seed=0, samples=5000)
    gain = [one_case(10, seed=seed, samples=5000) for seed in range(10)]
    gain = np.array([case["f1_mcmcda"] - case["f1_nn"] for case in gain])
    half = scipy.stats.t.ppf(0.975, len(gain) - 1) * gain.std(ddof=1) / np.sqrt(len(gain))
    assert gain.mean() - half > 0, gain
