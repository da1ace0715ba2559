"""The GNN tracker on simulated model-(22) targets with missed detections, clutter and delays."""

import numpy as np
import pytest

from pegsn.config import build
from pegsn.errors import PegsnError
from pegsn.network.base import Reports
from pegsn import registry
from pegsn.tracking import GNNTracker, make_tracker
from pegsn.tracking import kalman
from pegsn.tracking.gnn import GNNParameters
from pegsn.tracking.metrics import gospa

R_STD = 1.25
PARAMS = GNNParameters(scan_period_s=1.0, q_std=0.15, r_std=R_STD, max_speed=1.2)


def _truth(scans, rng, starts, q_std=0.05):
    """(scans, m, 4) states of model (22) with delta = 1 s; a gentler q than the tracker's 0.15
    keeps the targets well separated and inside the region for the whole run."""
    x, out = np.array(starts, dtype=float), []
    for _ in range(scans):
        out.append(x)
        x = kalman.sample_step(x, 1.0, q_std, rng)
    return np.array(out)


def _reports(truth, rng, p_d=0.9, clutter=2.0, max_delay=0):
    """One report batch per scan, by arrival scan: detections w.p. p_d, Poisson clutter, delays."""
    by_arrival = [[] for _ in truth]
    for k, states in enumerate(truth):
        seen = states[rng.random(len(states)) < p_d, :2]
        seen = seen + rng.normal(0, R_STD, seen.shape)
        fake = rng.uniform(0, 100, (rng.poisson(clutter), 2))
        for y in np.vstack([seen, fake]):
            arrival = k + min(int(rng.geometric(0.75)) - 1, max_delay)  # delayed w.p. 1/4 per step
            if arrival < len(truth):
                by_arrival[arrival].append((y, k))
    return [_batch(items, k) for k, items in enumerate(by_arrival)]


def _batch(items, arrival):
    """Reports from (position, sensed scan) pairs that reach the base station at scan ``arrival``."""
    if not items:
        return Reports.empty()
    y, sensed = zip(*items, strict=True)
    t_sensed = np.array(sensed, dtype=float)
    return Reports(position=np.array(y), t_sensed=t_sensed, t_arrival=np.full(len(y), float(arrival)))


def _run(tracker, batches):
    return [tracker.update(float(k), batch) for k, batch in enumerate(batches)]


STARTS = [[20, 20, 0.4, 0.2], [80, 30, -0.3, 0.4], [50, 80, 0.1, -0.4]]


def _score(history, truth, scans):
    """Per-scan counts, distances from each target to its nearest track, GOSPA, and identities."""
    counts, nearest, distances, identities = [], [], [], set()
    for k in scans:
        est = np.array([tr.state[:2] for tr in history[k]]).reshape(-1, 2)
        dist = np.linalg.norm(est[:, None] - truth[k][None, :, :2], axis=-1)  # (tracks, targets)
        counts.append(len(est))
        nearest.append(dist.min(axis=0) if len(est) else np.full(len(truth[k]), np.inf))
        distances.append(gospa(truth[k][:, :2], est, c=10.0, p=2.0)["distance"])
        for tr, j, d in zip(history[k], dist.argmin(axis=1), dist.min(axis=1), strict=True):
            if d < 3:
                identities.add((tr.track_id, int(j)))
    return np.array(counts), np.array(nearest), np.array(distances), identities


@pytest.mark.parametrize(("seed", "max_delay"), [(0, 0), (1, 0), (0, 3), (1, 3)])
def test_tracks_three_targets_through_misses_clutter_and_delays(seed, max_delay):
    rng = np.random.default_rng(seed)
    truth = _truth(40, rng, STARTS)
    tracker = GNNTracker(PARAMS)
    history = _run(tracker, _reports(truth, rng, p_d=0.9, clutter=1.5, max_delay=max_delay))
    counts, nearest, distances, identities = _score(history, truth, range(15, 40))
    assert tracker.dropped_stale == 0
    assert np.median(counts) == 3 and np.mean(counts == 3) >= 0.75
    assert np.mean(nearest < 4.0) >= 0.95  # every target is held ...
    held = nearest[nearest < 4.0]
    assert np.sqrt(np.mean(held**2)) < 1.5  # ... closer than a raw report (RMSE sqrt(2) R_STD = 1.77 m)
    assert distances.mean() < 4.0
    assert len({target for _, target in identities}) == 3 and len(identities) <= 4  # identities mostly kept
    assert all(tr.t == 39.0 for tr in history[-1])


def _single_target(rng, scans):
    truth = _truth(scans, rng, [[30, 40, 0.5, -0.2]])
    return [(truth[k, 0, :2] + rng.normal(0, R_STD, 2), k) for k in range(scans)]


def _feed(reports, arrival_of):
    """Deliver report ``k`` at scan ``arrival_of.get(k, k)`` (None: never)."""
    by_arrival = {}
    for y, k in reports:
        at = arrival_of.get(k, k)
        if at is not None:
            by_arrival.setdefault(at, []).append((y, k))
    return [_batch(by_arrival.get(k, []), k) for k in range(len(reports))]


def test_a_report_three_scans_late_is_used_as_if_on_time():
    reports = _single_target(np.random.default_rng(5), 12)
    on_time = _run(GNNTracker(PARAMS), _feed(reports, {}))
    late = _run(GNNTracker(PARAMS), _feed(reports, {7: 10}))
    lost = _run(GNNTracker(PARAMS), _feed(reports, {7: None}))
    np.testing.assert_allclose(late[10][0].state, on_time[10][0].state, rtol=1e-12, atol=1e-12)
    np.testing.assert_allclose(late[10][0].covariance, on_time[10][0].covariance, rtol=1e-12, atol=1e-12)
    assert not np.allclose(late[10][0].state, lost[10][0].state)
    assert not np.allclose(late[9][0].state, on_time[9][0].state)  # not yet arrived at scan 9


def test_a_track_deleted_while_its_reports_were_in_transit_is_revived():
    reports = _single_target(np.random.default_rng(7), 14)
    on_time = _run(GNNTracker(PARAMS), _feed(reports, {}))
    # reports of scans 8..11 all reach the base station at scan 12: the track is deleted at 11
    late = _run(GNNTracker(PARAMS), _feed(reports, {k: 12 for k in range(8, 12)}))
    assert [len(tracks) for tracks in late[10:]] == [1, 0, 1, 1]
    assert late[12][0].track_id == on_time[12][0].track_id == 0
    np.testing.assert_allclose(late[12][0].state, on_time[12][0].state, rtol=1e-12, atol=1e-12)


def test_a_report_older_than_the_window_is_counted_and_not_used():
    reports = _single_target(np.random.default_rng(6), 20)
    stale, lost = GNNTracker(PARAMS), GNNTracker(PARAMS)
    stale_out = _run(stale, _feed(reports, {5: 5 + PARAMS.history_scans + 1}))
    lost_out = _run(lost, _feed(reports, {5: None}))
    assert stale.dropped_stale == 1 and lost.dropped_stale == 0
    np.testing.assert_array_equal(stale_out[-1][0].state, lost_out[-1][0].state)


def test_identical_inputs_give_identical_outputs():
    def run():
        rng = np.random.default_rng(9)
        return _run(GNNTracker(PARAMS), _reports(_truth(25, rng, STARTS), rng, clutter=3.0, max_delay=2))

    for a, b in zip(run(), run(), strict=True):
        assert [t.track_id for t in a] == [t.track_id for t in b]
        for ta, tb in zip(a, b, strict=True):
            np.testing.assert_array_equal(ta.state, tb.state)
            np.testing.assert_array_equal(ta.covariance, tb.covariance)
            assert (ta.t, ta.age) == (tb.t, tb.age)


def test_the_ground_truth_false_alarm_flag_is_never_read():
    rng = np.random.default_rng(12)
    batches = _reports(_truth(15, rng, STARTS), rng, clutter=2.0)
    flagged = [Reports(**{**vars(b), "false_alarm": np.ones(len(b), dtype=bool)}) for b in batches]
    plain, marked = _run(GNNTracker(PARAMS), batches), _run(GNNTracker(PARAMS), flagged)
    for a, b in zip(plain, marked, strict=True):
        assert [(t.track_id, t.state.tobytes()) for t in a] == [(t.track_id, t.state.tobytes()) for t in b]


def test_tracks_are_confirmed_after_confirm_hits_and_deleted_after_max_misses():
    reports = _single_target(np.random.default_rng(4), 12)
    out = _run(GNNTracker(PARAMS), _feed(reports, {k: None for k in range(6, 12)}))
    counts = [len(tracks) for tracks in out]
    # reports 0, 1 start a tentative track, report 2 confirms it; scans 6..9 miss, 9 deletes
    assert counts == [0, 0, 1, 1, 1, 1, 1, 1, 1, 0, 0, 0]
    assert out[2][0].track_id == 0 and out[5][0].age == 5


def test_no_reports_no_tracks_and_clutter_alone_confirms_little():
    rng = np.random.default_rng(11)
    tracker = GNNTracker(PARAMS)
    assert tracker.update(0.0, Reports.empty()) == []
    out = _run(tracker, [_batch([(y, k) for y in rng.uniform(0, 100, (2, 2))], k) for k in range(30)])
    assert sum(len(tracks) for tracks in out) <= 3


def test_registry_and_from_config():
    config = build(overrides=["tracking.method=gnn", "network.r_s=8", "tracking.max_misses=6", "evaders.speed_max=1.5"])
    tracker = make_tracker(config)
    assert isinstance(tracker, GNNTracker) and registry.entry("tracking", "gnn").obj == GNNTracker.from_config
    assert tracker.params.r_std == 2.0 and tracker.params.max_misses == 6 and tracker.params.max_speed == 3.0
    assert tracker.params.scan_period_s == config.sim.scan_period_s


def test_unknown_method_is_one_clear_error(monkeypatch):
    with pytest.raises(PegsnError, match="tracking.method: must be one of gnn, mcmcda, mcmcda-hierarchical, got 'kalman'"):
        build(overrides=["tracking.method=kalman"])


def test_a_target_whose_reports_all_arrive_late_is_tracked():
    """Every report arrives two scans after it was sensed: no pair of them is ever current, so
    tracks must be started from two late reports (and re-filtered forward)."""
    rng = np.random.default_rng(3)
    truth = _truth(20, rng, [[20, 20, 0.4, 0.2]])
    items = [[] for _ in truth]
    for k, states in enumerate(truth):
        if k + 2 < len(truth):
            items[k + 2].append((states[0, :2] + rng.normal(0, R_STD, 2), k))
    history = _run(GNNTracker(PARAMS), [_batch(b, k) for k, b in enumerate(items)])
    assert len(history[-1]) == 1
    assert np.linalg.norm(history[-1][0].state[:2] - truth[-1, 0, :2]) < 4 * R_STD
