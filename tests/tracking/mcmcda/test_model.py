"""Eq. (9) (:func:`~pegsn.tracking.mcmcda.model.log_posterior`) against an independent evaluation,
scan by scan (``mcmcda_enumeration._oracle_log_posterior``), on every hypothesis of a tiny window:
as printed, with reports in transit (the late terms), with a continuing track scored from its
prior, and with targets present at the data's first scan. Their power against planted bugs:
``test_mutants.py``."""

import dataclasses

import numpy as np
import pytest
from mcmcda_enumeration import _hypotheses, _oracle_log_posterior, _rows

from pegsn.tracking.mcmcda import MCMCDAModel, log_posterior, make_prior

# a tiny window: 4 scans, 6 reports, close enough that many partitions are plausible (four
# scans, so that a track can be split and two merged)
POS = np.array([[0.0, 0.0], [3.0, 0.5], [1.0, 1.5], [2.0, 3.0], [2.5, 4.0], [5.0, 3.0]])
SCANS = np.array([0, 0, 1, 2, 3, 3])
T = 4
MODEL = MCMCDAModel(scan_period_s=1.0, q_std=0.5, r_std=1.5, v0_std=1.0, p_d=0.7, p_z=0.2,
                    birth_density=0.02, false_alarm_density=0.02, v_bar=4.0, d_bar=2, gamma=0.3)


def test_log_posterior_matches_eq_9_scan_by_scan():
    hyps = _hypotheses(MODEL, POS, SCANS)
    assert len(hyps) == 58
    for tracks in hyps:
        ours = log_posterior(MODEL, POS, SCANS, T, _rows(tracks, SCANS, T))
        assert ours == pytest.approx(_oracle_log_posterior(MODEL, POS, SCANS, T, tracks), abs=1e-9)


def test_late_terms_match_the_enumerated_futures():
    """log_posterior with reports in transit against the scan-by-scan oracle; all arrived is eq. (9)."""
    hyps = _hypotheses(MODEL, POS, SCANS)
    arrived = np.array([1.0, 0.9, 0.5, 0.25])
    for tracks in hyps:
        rows = _rows(tracks, SCANS, T)
        ours = log_posterior(MODEL, POS, SCANS, T, rows, arrived=arrived)
        assert ours == pytest.approx(_oracle_log_posterior(MODEL, POS, SCANS, T, tracks, arrived), abs=1e-9)
        assert log_posterior(MODEL, POS, SCANS, T, rows, arrived=np.ones(T)) == pytest.approx(
            log_posterior(MODEL, POS, SCANS, T, rows), abs=1e-9)


# a continuing track: its anchor (report 6, at scan 0, the scan before the window's reports)
# with a filtered state moving along the first target, and two targets' reports after it
ANCHOR_X = np.array([[-1.0, 0.2, 1.1, 0.9]])
ANCHOR_P = np.array([[[0.8, 0, 0.3, 0], [0, 0.8, 0, 0.3], [0.3, 0, 0.4, 0], [0, 0.3, 0, 0.4]]])
PRIOR_POS = np.vstack([POS + [0, 0.0], ANCHOR_X[:, :2]])
PRIOR_SCANS = np.r_[SCANS + 1, 0]
PRIOR = (len(POS), ANCHOR_X, ANCHOR_P)


def test_a_continuing_track_is_scored_from_its_prior():
    """log_posterior with a continuing track (anchor, filtered prior, no birth) against the
    scan-by-scan oracle, on every hypothesis, with and without reports in transit. A mutant
    that charges the continuing track a birth (``birth = m.log_birth`` always) fails it
    (``PEGSN_MUTANTS=1``, ``continuing track pays a birth``)."""
    prior = make_prior(*PRIOR)
    hyps = _hypotheses(MODEL, PRIOR_POS, PRIOR_SCANS, n_obs=len(POS))
    assert len(hyps) > 58 and all(any(tr[0] == len(POS) for tr in h) for h in hyps)
    assert any(len(tr) == 1 for h in hyps for tr in h) and any(len(tr) >= 3 and tr[0] == len(POS) for h in hyps for tr in h)
    for arrived in (None, np.array([1.0, 1.0, 0.9, 0.5, 0.25])):
        for tracks in hyps:
            ours = log_posterior(MODEL, PRIOR_POS, PRIOR_SCANS, T + 1, _rows(tracks, PRIOR_SCANS, T + 1),
                                 arrived=arrived, prior=prior)
            oracle = _oracle_log_posterior(MODEL, PRIOR_POS, PRIOR_SCANS, T + 1, tracks, arrived, PRIOR)
            assert ours == pytest.approx(oracle, abs=1e-9), tracks


def test_targets_present_at_the_start_are_births_until_first_seen():
    """log_posterior with initial targets (density lambda_0 at the data's first scan ``start``)
    against the scan-by-scan oracle on every hypothesis, for a start before, at and inside the
    window, with reports in transit and a continuing track (whose anchor pays no birth); and the
    birth term against simulated first detections: of targets present at ``start``, the share
    first detected ``k`` scans later is ``p_d (1 - p_d)^k`` (eq. 9 counts the ``p_d``), within
    4 binomial standard errors at 200,000 targets (an exponent off by one, ``(1 - p_d)^(k + 1)``,
    is 30% off at every k)."""
    model = dataclasses.replace(MODEL, initial_density=0.05)
    hyps = _hypotheses(model, POS, SCANS)
    prior = make_prior(*PRIOR)
    prior_hyps = _hypotheses(model, PRIOR_POS, PRIOR_SCANS, n_obs=len(POS))
    for start in (-1, 0, 2):
        for tracks in hyps:
            ours = log_posterior(model, POS, SCANS, T, _rows(tracks, SCANS, T), start=start)
            assert ours == pytest.approx(_oracle_log_posterior(model, POS, SCANS, T, tracks, start=start), abs=1e-9)
        arrived = np.array([1.0, 1.0, 0.9, 0.5, 0.25])
        for tracks in prior_hyps:
            ours = log_posterior(model, PRIOR_POS, PRIOR_SCANS, T + 1, _rows(tracks, PRIOR_SCANS, T + 1),
                                 arrived=arrived, prior=prior, start=start)
            oracle = _oracle_log_posterior(model, PRIOR_POS, PRIOR_SCANS, T + 1, tracks, arrived, PRIOR, start)
            assert ours == pytest.approx(oracle, abs=1e-9), tracks
    n, start, scans = 200_000, 2, 8
    first = start + np.random.default_rng(3).geometric(model.p_d, n) - 1  # the scan of each one's first detection
    seen = np.bincount(first[first < scans], minlength=scans) / n
    expected = model.p_d * (np.exp(model.birth_terms(scans, start)) - model.birth_density) / model.initial_density
    assert np.all(np.abs(seen - expected) <= 4 * np.sqrt(expected * (1 - expected) / n) + 1e-12)
