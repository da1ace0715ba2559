"""Online MCMCDA: tracking through misses, clutter and delays; stale reports counted; stable ids."""

import math

import numpy as np
import pytest

from pegsn.config import build
from pegsn.errors import PegsnError
from pegsn.network.base import Reports
from pegsn import registry
from pegsn.tracking import MCMCDATracker, make_tracker
from pegsn.tracking.mcmcda import filter_track, log_posterior, make_prior, run_chain
from pegsn.tracking.metrics import gospa
from pegsn.tracking.online import (ReportWindow, SettledTrack, TrackIdentities, anchor_uid, fold, greedy_seed, mixed,
                                   model_from_config, newest_log_odds, solve_window)

STARTS = [[20, 20, 0.4, 0.2], [80, 30, -0.3, 0.4], [50, 80, 0.1, -0.4]]
CONFIG = build({"tracking": {"method": "mcmcda"}})


def _run(tracker, batches):
    return [tracker.update(float(k), batch) for k, batch in enumerate(batches)]


def test_registered_and_built_from_the_configuration():
    assert {"mcmcda", "mcmcda-hierarchical", "gnn"} <= set(registry.entries("tracking"))
    tracker = make_tracker(CONFIG)
    assert isinstance(tracker, MCMCDATracker)
    model = model_from_config(CONFIG)
    assert model.false_alarm_density == pytest.approx(1.0 / 100**2)
    assert model.p_d == CONFIG.network.p_d and model.r_std == 1.25
    # lambda_0 unset: the stationary mean of the model's births (0.05 a scan) and ends (p_z = 0.01 a scan)
    assert model.initial_density == pytest.approx(0.05 / 0.01 / 100**2)
    assert model_from_config(build({"tracking": {"method": "mcmcda", "initial_targets": 0}})).initial_density == 0
    assert model_from_config(build({"tracking": {"method": "mcmcda", "p_z": 0.1}})).initial_density == pytest.approx(
        0.5 / 100**2)


@pytest.mark.parametrize(("seed", "max_delay"), [(0, 0), (1, 3)])
def test_tracks_three_targets_with_stable_identities(scene, seed, max_delay):
    rng = np.random.default_rng(seed)
    truth, batches, _ = scene(rng, STARTS, 40, p_d=0.9, clutter=1.5, max_delay=max_delay)
    tracker = make_tracker(CONFIG)
    history = _run(tracker, batches)
    distances, held = [], set()
    for k in range(15, 40):
        est = np.array([tr.state[:2] + (k - tr.t) * tr.state[2:] for tr in history[k]]).reshape(-1, 2)
        distances.append(gospa(truth[k][:, :2], est, c=10.0, p=2.0)["distance"])
        for tr in history[k]:
            d = np.linalg.norm(truth[k][:, :2] - tr.state[:2], axis=1)
            if d.min() < 4:
                held.add((tr.track_id, int(d.argmin())))
    assert np.mean(distances) < 4.0
    assert len({j for _, j in held}) == 3 and len(held) == 3  # one id per target, kept to the end
    assert tracker.dropped_stale == 0
    for tr in history[-1]:
        assert tr.covariance.shape == (4, 4) and np.all(np.linalg.eigvalsh(tr.covariance) > 0)
        assert tr.age >= 20


def test_late_report_is_placed_at_its_sensing_scan_and_stale_ones_are_counted():
    window = ReportWindow(window=5, scan_period_s=1.0)
    window.add(10.0, Reports(position=np.array([[1.0, 2.0], [3.0, 4.0], [5.0, 6.0]]),
                             t_sensed=np.array([10.0, 7.0, 5.0]), t_arrival=np.full(3, 10.0)))
    uid, scans, pos = window.arrays()
    assert window.dropped_stale == 1  # sensed at scan 5, the window holds 6..10
    np.testing.assert_array_equal(scans, [4, 1])  # relative to the window's first scan 6
    window.add(12.0, Reports.empty())
    assert window.arrays()[1].tolist() == [2]  # scan 7 left the window silently only as it aged


def test_a_delayed_report_is_reassociated_while_its_scan_is_in_the_window(scene):
    rng = np.random.default_rng(4)
    truth, batches, labels = scene(rng, [[30, 40, 0.5, -0.2]], 12, p_d=1.0, clutter=0.0)
    late = list(batches)
    late[10] = Reports.concatenate([batches[10], batches[7]])
    late[7] = Reports.empty()
    on_time = _run(make_tracker(CONFIG), batches)
    delayed = _run(make_tracker(CONFIG), late)
    np.testing.assert_allclose(delayed[11][0].state, on_time[11][0].state, atol=1e-9)
    assert not np.allclose(delayed[8][0].state, on_time[8][0].state)


def test_greedy_seed_is_a_valid_hypothesis_and_the_chain_only_improves_it(scene):
    rng = np.random.default_rng(2)
    truth, batches, _ = scene(rng, STARTS, 10, clutter=2.0)
    reports = Reports.concatenate(batches)
    scans = np.rint(reports.t_sensed).astype(int)
    model = model_from_config(CONFIG)
    seed = greedy_seed(model, reports.position, scans, 10)
    used = seed[seed >= 0]
    assert len(used) == len(set(used.tolist()))
    result = run_chain(model, reports.position, scans, 10, 2000, np.random.default_rng(0), init=seed)
    assert result.log_posterior >= log_posterior(model, reports.position, scans, 10, seed) - 1e-9


def test_identities_follow_shared_reports():
    ids = TrackIdentities()
    assert ids.assign([np.array([1, 2, 3]), np.array([4, 5])], now=0) == [0, 1]
    assert ids.assign([np.array([5, 7]), np.array([2, 3, 8]), np.array([9, 10])], now=1) == [1, 0, 2]
    assert ids.born == {0: 0, 1: 0, 2: 1}
    assert ids.assign([np.array([9, 10, 11])], now=2) == [2]
    assert ids.born == {2: 1}  # ids 0 and 1 left the hypothesis and can never be given again


def test_a_track_led_by_an_anchor_keeps_its_identity():
    """A continuing track keeps its anchor's identity; a track that shares reports with that
    identity's previous track but holds no anchor gets a new one."""
    ids = TrackIdentities()
    assert ids.assign([np.array([1, 2, 3]), np.array([4, 5])], now=0) == [0, 1]
    assert ids.assign([np.array([anchor_uid(0)]), np.array([2, 3, 6]), np.array([anchor_uid(1), 5, 7])], now=1) == [0, 2, 1]
    assert ids.previous[0] == (0, set())


def _line(n, gap=None, v=(1.0, 0.5), y0=(10.0, 10.0)):
    """Reports of one target on a straight line at scans 0..n-1, and the one at scan ``gap`` apart."""
    scans = np.array([t for t in range(n) if t != gap] + ([gap] if gap is not None else []))
    pos = np.array(y0) + scans[:, None] * np.array(v)
    return pos, scans


def test_greedy_seed_places_a_late_report_into_its_tracks_gap():
    """A report arriving after its track was drawn past its scan (the window's warm start holds
    the track with a gap there) fills the gap; one off the track's path (within v_bar of its
    neighbours, outside the gate: squared Mahalanobis distance 15.7 against 13.8) starts a
    candidate of its own instead."""
    model = model_from_config(CONFIG)
    pos, scans = _line(6, gap=2)
    fixed = -np.ones((1, 6), dtype=np.int64)
    fixed[0, scans[:-1]] = np.arange(5)
    seed = greedy_seed(model, pos, scans, 6, fixed)
    np.testing.assert_array_equal(seed, [[0, 1, 5, 2, 3, 4]])
    off = pos.copy()
    off[5] += [4.5, -4.5]
    assert greedy_seed(model, off, scans, 6, fixed).tolist() == fixed.tolist()


def test_greedy_seed_keeps_every_fixed_row_first_and_whole():
    """solve_window tells the warm start's rows from the new candidates by their index, so the
    seed returns ``fixed`` first, in order, even a row the candidates' rule would drop (a single
    report that is not an anchor); the new candidates follow."""
    model = model_from_config(CONFIG)
    pos, scans = _line(6)
    fixed = -np.ones((2, 6), dtype=np.int64)
    fixed[0, 0] = 0
    fixed[1, 2:4] = [2, 3]
    seed = greedy_seed(model, pos, scans, 6, fixed, gate=0.0)  # gate 0: nothing is joined to a track
    np.testing.assert_array_equal(seed[:2], fixed)
    assert len(seed) == 2  # the other reports are left over, each a candidate of one report, dropped


def test_the_tracker_forgets_what_no_final_track_needs(scene):
    """Only the window's reports and those final in a track keep a position (what
    final_tracks reads), and only the identities of the last hypothesis a birth scan: under 10
    false alarms a scan the history grows with the targets' reports, not with the clutter."""
    rng = np.random.default_rng(5)
    _, batches, _ = scene(rng, STARTS, 30, p_d=0.9, clutter=10.0)
    tracker = make_tracker(CONFIG)
    seen = 0
    for k, batch in enumerate(batches):
        tracker.update(float(k), batch)
        seen += len(batch.t_sensed)
        window = set(tracker._in_window.tolist())
        assert set(tracker.positions) == window | set(tracker.assoc)
        assert set(tracker.identities.born) == set(tracker._ids)
    assert len(tracker.positions) < 0.5 * seen
    assert len(tracker.final_associations()) >= 3


def test_a_continuing_track_enters_the_window_from_its_prior():
    """solve_window with a continuing track: the window's reports of its target are joined to
    its anchor (no new track is born for them), also for a single report, which alone could
    not be a track; a track too far from the prior's prediction is not joined."""
    model = model_from_config(CONFIG)
    settled = None
    for t, y in enumerate(np.array([10.0, 10.0]) + np.arange(8)[:, None] * [1.0, 0.5]):
        settled = fold(model, settled, t, y)
    assert isinstance(settled, SettledTrack) and settled.scan == 7
    for n in (1, 4):
        pos, scans = _line(n, y0=(18.0, 14.0))
        tracks, _ = solve_window(model, np.arange(n) + 100, scans, pos, 10, [], 300, np.random.default_rng(0),
                                 gate=13.8, continuing={5: settled}, first=8)
        assert [t.tolist() for t in tracks] == [[anchor_uid(5), *range(100, 100 + n)]]
    pos, scans = _line(4, y0=(18.0, 24.0), v=(-1.0, 0.5))
    tracks, _ = solve_window(model, np.arange(4) + 100, scans, pos, 10, [], 300, np.random.default_rng(0),
                             gate=13.8, continuing={5: settled}, first=8)
    assert sorted(t.tolist() for t in tracks) == [[anchor_uid(5)], [100, 101, 102, 103]]


def test_same_seed_same_tracks(scene):
    truth, batches, _ = scene(np.random.default_rng(9), STARTS, 15, clutter=2.0)
    a = _run(make_tracker(CONFIG), batches)[-1]
    b = _run(make_tracker(CONFIG), batches)[-1]
    assert [t.track_id for t in a] == [t.track_id for t in b]
    for x, y in zip(a, b, strict=True):
        np.testing.assert_array_equal(x.state, y.state)


def test_the_published_state_is_filtered_over_the_whole_track_not_only_the_window(scene):
    """A report that leaves the window is folded into its identity's filter: with a window of 10
    the state after 30 scans is the one a window holding every scan gives (the Kalman filter from
    the first report), not a filter restarted at the window's first scan."""
    truth, batches, _ = scene(np.random.default_rng(3), [[30, 40, 0.3, -0.2]], 30, p_d=1.0, clutter=0.0)
    short = _run(make_tracker(CONFIG), batches)[-1]
    whole = _run(make_tracker(build({"tracking": {"method": "mcmcda", "window": 30}})), batches)[-1]
    assert len(short) == len(whole) == 1
    np.testing.assert_allclose(short[0].state, whole[0].state, atol=1e-8)
    np.testing.assert_allclose(short[0].covariance, whole[0].covariance, atol=1e-8)
    tracker = make_tracker(CONFIG)
    _run(tracker, batches)
    assert tracker.settled[short[0].track_id].hits == 20  # scans 0..19 left the window


@pytest.mark.parametrize("method", ["mcmcda", "mcmcda-hierarchical"])
def test_the_configured_gate_reaches_the_greedy_seed(scene, monkeypatch, method):
    from pegsn.tracking import online

    gates = []

    def recording(*args, **kwargs):
        gates.append(args[5] if len(args) > 5 else kwargs["gate"])
        return greedy_seed(*args, **kwargs)

    monkeypatch.setattr(online, "greedy_seed", recording)
    _, batches, _ = scene(np.random.default_rng(2), STARTS, 4)
    _run(make_tracker(build({"tracking": {"method": method, "gate": 5.5}})), batches)
    assert gates and set(gates) == {5.5}


#: (supernodes, region side [m], r_t [m], the hops from a cell's farthest node: ceil(side / sqrt(n) / sqrt(2) / r_t))
DELAY_NETWORKS = [(49, 100.0, 20.0, 1), (4, 100.0, 20.0, 2), (1, 100.0, 30.0, 3), (1, 100.0, 20.0, 4),
                  (1, 447.0, 20.0, 16)]


@pytest.mark.parametrize("p_de", [0.01, 0.05, 0.3, 0.5, 0.9])
@pytest.mark.parametrize(("n_supernodes", "side", "r_t", "hops"), DELAY_NETWORKS)
def test_the_network_delay_law_is_scipy_negative_binomial_bit_for_bit(p_de, n_supernodes, side, r_t, hops):
    """network_arrival's incomplete beta is exactly ``scipy.stats.nbinom.cdf`` (the oracle, which the
    tracker no longer imports) at 1, 2, 3, 4 and 16 hops (counted by hand for each network) and every
    age; the hop count rounded instead of ceiled fails at 3 hops."""
    from scipy.stats import nbinom

    from pegsn.tracking.online import AGES, network_arrival

    config = build({"tracking": {"method": "mcmcda"}, "network": {"p_de": p_de, "n_supernodes": n_supernodes, "r_t": r_t},
                    "region": {"width": side, "height": side}})
    delays = np.floor(np.arange(AGES) * config.sim.scan_period_s / config.delay_step_s + 1e-9)
    np.testing.assert_array_equal(network_arrival(config, AGES), nbinom.cdf(delays, hops, 1.0 - p_de))


def test_window_and_lag_derived_from_the_network_delay_law_unless_set():
    from pegsn.tracking.online import network_arrival, window_and_lag

    # default network: 50 m cells, r_t 20 m: 2 hops; P(no delay in 2 hops) = 0.95^2, P(<= 1) = 0.9927
    np.testing.assert_allclose(network_arrival(CONFIG, 3), [0.95**2, 0.95**2 + 2 * 0.95**2 * 0.05, 1.0], atol=1e-3)
    assert window_and_lag(CONFIG) == (10, 9)  # max(10, 1 + 2 * 3 + 1)
    harsh = build({"tracking": {"method": "mcmcda"}, "network": {"p_de": 0.5}})
    window, lag = window_and_lag(harsh)
    assert window > 4 + 2 * 3 + 1 and lag == window - 1
    assert window_and_lag(build({"tracking": {"method": "mcmcda", "mcmcda_lag": 2, "mcmcda_window": 12}})) == (3, 2)
    assert window_and_lag(build({"tracking": {"method": "mcmcda", "lag": 14}})) == (15, 14)
    assert window_and_lag(build({"tracking": {"method": "mcmcda", "window": 12}})) == (12, 11)
    assumed = build({"tracking": {"method": "mcmcda", "arrival": [0.2, 0.5, 0.995]}, "network": {"p_de": 0.5}})
    assert window_and_lag(assumed) == (2 + 2 * 4 + 1, 10)  # tracking.arrival, not the network's law: max_delay 2, d_bar 4


def test_chain_steps_derived_from_the_window_unless_set():
    """``tracking.samples`` unset: 1000 steps up to a window of 10 scans (the default game's), then
    as the square of the window's length; set: as set; the game's cost estimate counts them."""
    from pegsn.config import estimate
    from pegsn.tracking.online import chain_samples, window_and_lag

    assert [chain_samples(CONFIG, w) for w in (3, 10, 14, 20, 32)] == [1000, 1000, 1960, 4000, 10240]
    assert chain_samples(build({"tracking": {"method": "mcmcda", "samples": 300}}), 32) == 300
    harsh = build({"tracking": {"method": "mcmcda"}, "network": {"p_de": 0.5}})
    window = window_and_lag(harsh)[0]
    assert MCMCDATracker.from_config(harsh).samples == round(1000 * (window / 10) ** 2) > 1000
    assert MCMCDATracker.from_config(CONFIG).samples == 1000
    assert estimate(harsh).work["tracking.samples"] == pytest.approx(
        window / 10 * window / 10 * estimate(build({"tracking": {"method": "mcmcda", "samples": 1000},
                                                   "network": {"p_de": 0.5}})).work["tracking.samples"], rel=1e-3)


def test_v_bar_holds_a_targets_consecutive_reports_at_its_confidence():
    """The default v_bar: two reports of a still target a scan apart (their noises alone) lie
    farther apart than v_bar delta in a share 1 - NEIGHBOUR_CONFIDENCE = 0.001 of 400,000 draws
    (the Rayleigh tail it is derived from), within 4 binomial sigmas (2.0e-4); moving at
    speed_max, the motion adds speed_max delta. The old default (speed_max + 4 r / delta, one
    report's four sigmas on one axis) leaves exp(-4) = 1.8% outside, over 300 sigmas off: it fails
    (shown once, as a planted bug)."""
    from pegsn.tracking.online import NEIGHBOUR_CONFIDENCE, neighbour_speed

    still = build({"tracking": {"method": "mcmcda"}, "evaders": {"speed_min": 0.0, "speed_max": 0.0},
                   "sim": {"scan_period_s": 2.0}})
    v_bar, r, n = neighbour_speed(still), still.r_std, 400_000
    gaps = np.linalg.norm(np.random.default_rng(7).normal(0.0, r, (n, 2, 2)) @ [1.0, -1.0], axis=1)
    outside, p = np.mean(gaps > v_bar * 2.0), 1.0 - NEIGHBOUR_CONFIDENCE
    assert abs(outside - p) < 4 * math.sqrt(p * (1 - p) / n)
    assert neighbour_speed(CONFIG) == pytest.approx(CONFIG.evaders.speed_max + v_bar * 2.0 / CONFIG.sim.scan_period_s)
    assert model_from_config(CONFIG).v_bar == neighbour_speed(CONFIG)
    assert model_from_config(build({"tracking": {"method": "mcmcda", "v_bar": 3.0}})).v_bar == 3.0


def test_d_bar_is_tacs_bound_with_reports_in_transit_counted_as_misses():
    """Without delays d_bar is TAC's ceil(log(1 - 0.99) / log(1 - p_d)) (at least 3); with them,
    the fewest newest scans all unseen (missed or in transit) with probability <= 0.01."""
    from pegsn.tracking.online import gap_limit

    for p_d, bound in ((0.95, 3), (0.85, 3), (0.7, 4), (0.5, 7)):
        assert max(3, math.ceil(math.log(0.01) / math.log(1 - p_d))) == bound
        assert gap_limit(build({"tracking": {"method": "mcmcda"}, "network": {"p_d": p_d, "p_de": 0.0}})) == bound
    arrival = np.array([0.25, 0.5, 0.6875, 0.8125, 0.890625, 0.9375, 0.9648])  # negative binomial(2, 1/2)
    unseen = np.cumprod(1 - 0.85 * arrival)
    assert unseen[4] > 0.01 >= unseen[5]
    assert gap_limit(build({"tracking": {"method": "mcmcda"}, "network": {"p_d": 0.85}}), arrival) == 6
    assert gap_limit(build({"tracking": {"method": "mcmcda", "d_bar": 2}}), arrival) == 2


def test_a_candidate_that_lowers_the_posterior_leaves_the_seed():
    """With no chain steps the window's MAP is its seed: a target's six reports are a track, two
    false alarms the greedy pass paired are not (as a track they score below eq. 9's false alarms)."""
    model = model_from_config(CONFIG)
    pos, scans = _line(6)
    pos = np.vstack([pos, [[60.0, 60.0], [62.5, 61.0]]])
    scans = np.r_[scans, 3, 4]
    seed = greedy_seed(model, pos, scans, 6)
    assert sorted(np.sort(row[row >= 0]).tolist() for row in seed) == [[0, 1, 2, 3, 4, 5], [6, 7]]
    tracks, _ = solve_window(model, np.arange(8), scans, pos, 6, [], 0, np.random.default_rng(0), gate=13.8)
    assert [t.tolist() for t in tracks] == [[0, 1, 2, 3, 4, 5]]


def test_the_delay_law_key_sets_the_scoring_d_bar_and_window():
    """``tracking.arrival`` is the whole delay law: it replaces the network's, sets d_bar,
    max_delay and the window, and reaches the chain by age."""
    law = [0.25, 0.5, 0.6875, 0.8125, 0.890625, 0.9375, 0.9648, 0.98, 0.99]
    config = build({"tracking": {"method": "mcmcda", "arrival": law}, "network": {"p_d": 0.85}})
    tracker = MCMCDATracker.from_config(config)
    assert tracker.model.d_bar == 6 and tracker.window == 8 + 2 * 6 + 1 and tracker.lag == tracker.window - 1
    np.testing.assert_allclose(tracker.arrived()[::-1], np.r_[law, np.ones(tracker.window - len(law))])


def test_tracking_arrival_is_a_delay_law():
    for bad in ([0.5, 0.2], [1.5], [-0.1, 1.0]):
        with pytest.raises(PegsnError, match=r"tracking.arrival: must be non-decreasing probabilities in \[0, 1\]"):
            build({"tracking": {"method": "mcmcda", "arrival": bad}})


def test_an_association_is_final_once_its_scan_leaves_the_window(scene):
    """A report whose scan has left the window keeps the track id it had then (the chain, conditioned
    on that past, never moves it; its identity's filter has taken it), while the window's own
    reports are re-associated every scan."""
    rng = np.random.default_rng(4)
    _, batches, _ = scene(rng, STARTS, 30, p_d=0.9, clutter=3.0)
    tracker = make_tracker(build({"tracking": {"method": "mcmcda", "lag": 2}}))
    assert (tracker.window, tracker.lag) == (3, 2)
    decided, moved = {}, 0
    for k, batch in enumerate(batches):
        before = dict(tracker.assoc)
        tracker.update(float(k), batch)
        window = set(tracker._in_window.tolist())
        moved += sum(1 for u in window if u in before and before[u] != tracker.assoc.get(u))
        for u, (scan, _) in tracker.positions.items():
            if u not in window:
                decided.setdefault(u, tracker.assoc.get(u))
                assert tracker.assoc.get(u) == decided[u] and scan < k - tracker.lag
    assert sum(i is not None for i in decided.values()) > 50 and moved > 0  # final ones with a track; moved ones


def test_a_window_with_more_lone_continuing_tracks_than_half_its_reports_is_solved():
    """A continuing track may be its anchor alone, so a window can hold more tracks than half its
    reports: six identities far apart, each last seen a scan before the window, and one new report
    (a hierarchical area's window in a 100 v 100 game crashed here: the chain had room for
    N // 2 + 2 = 5 tracks)."""
    model = MCMCDATracker.from_config(build({"tracking": {"method": "mcmcda"}})).model
    continuing = {i: SettledTrack(scan=9, x=np.array([100.0 * i, 0.0, 0.0, 0.0]), P=np.eye(4), hits=3)
                  for i in range(6)}
    tracks, _ = solve_window(model, np.array([0]), np.array([0]), np.array([[0.5, 0.0]]), 10, [],
                             50, np.random.default_rng(0), gate=13.8, continuing=continuing, first=10)
    led = sorted(int(-1 - t[0]) for t in tracks if t[0] < 0)
    assert led == list(range(6))  # every identity keeps its track; the report joins identity 0 or is clutter


def test_newest_log_odds_is_the_posterior_ratio_of_the_two_hypotheses():
    """:func:`newest_log_odds` is log eq. (9) of the hypothesis minus that of the same hypothesis
    with one track's newest report a false alarm (whole hypotheses, :func:`log_posterior`), with
    scans in transit and with a continuing track; ``inf`` where the shorter track would not be
    one (a single report)."""
    model = model_from_config(CONFIG)
    pos, scans = _line(6)
    pos = np.vstack([pos, [[14.0, 13.5], [70.0, 20.0], [71.0, 20.5]]])
    scans = np.r_[scans, 4, 1, 2]
    prior = make_prior(len(scans), np.array([[30.0, 60.0, 1.0, 0.0]]), np.diag([1.0, 1.0, 0.2, 0.2])[None])
    pos = np.vstack([pos, [[30.0, 60.0]]])
    scans = np.r_[scans, 0]
    tracks = -np.ones((3, 6), dtype=np.int64)
    tracks[0, :6] = np.arange(6)  # the target, its newest report at scan 5
    tracks[1, [1, 2]] = [7, 8]  # two reports: no shorter track
    tracks[2, [0, 3]] = [9, 3]  # the anchor and the target's report at scan 3 (which the target lacks)
    tracks[0, 3], tracks[0, 4] = -1, 6  # the target holds the false alarm at scan 4 instead of its own
    arrived = np.array([1.0, 1.0, 1.0, 0.9, 0.6, 0.3])
    odds = newest_log_odds(model, pos, scans, 6, tracks, arrived, prior, 0)
    whole = log_posterior(model, pos, scans, 6, tracks, arrived, prior, 0)
    for k in (0, 2):
        shorter = tracks.copy()
        shorter[k, np.flatnonzero(tracks[k] >= 0)[-1]] = -1
        assert odds[k] == pytest.approx(whole - log_posterior(model, pos, scans, 6, shorter, arrived, prior, 0), abs=1e-9)
    assert odds[1] == np.inf and np.isfinite(odds[0]) and np.isfinite(odds[2])


def test_mixed_gives_the_moments_of_the_mixture():
    """The mean and covariance of ``w N(x1, P1) + (1 - w) N(x0, P0)`` against 200,000 draws (seed 0):
    each moment within 5 standard errors (a mixture without the spread of the means,
    ``w (1 - w) d d^T``, fails it: run of 2026-12-16)."""
    rng = np.random.default_rng(0)
    w, x1, x0 = 0.3, np.array([1.0, 2.0, 0.5, 0.0]), np.array([3.0, 1.0, 0.0, 0.4])
    P1, P0 = np.diag([0.5, 0.4, 0.1, 0.1]), np.diag([1.0, 0.8, 0.2, 0.3])
    n = 200_000
    pick = rng.random(n) < w
    draws = np.where(pick[:, None], rng.multivariate_normal(x1, P1, n), rng.multivariate_normal(x0, P0, n))
    x, P = mixed(w, x1, P1, x0, P0)
    se_mean = np.sqrt(np.diag(P) / n)
    assert np.all(np.abs(draws.mean(axis=0) - x) < 5 * se_mean)
    centred = draws - draws.mean(axis=0)
    sample = centred.T @ centred / (n - 1)
    se_cov = np.sqrt((np.outer(np.diag(P), np.diag(P)) + P**2) / n)  # normal-theory SE, a fair bound here
    assert np.all(np.abs(sample - P) < 5 * se_cov), (sample - P) / se_cov


def test_a_track_is_published_as_the_mixture_over_its_newest_report():
    """With the chain's steps at 0 (the MAP is the seed), a target's newest report 5 m off its
    line is published as the mixture of its filter with and without that report, weighted by the
    logistic of :func:`newest_log_odds`, here from the two whole hypotheses (:func:`log_posterior`)."""
    model = model_from_config(build({"network": {"false_alarm_rate": 30.0}, "tracking": {"method": "mcmcda"}}))
    tracker = MCMCDATracker(model, window=10, samples=0)
    pos, scans = _line(7)
    pos[6] += [0.0, 5.0]
    published = []
    for k in range(7):
        batch = Reports(position=pos[k:k + 1], t_sensed=np.array([float(k)]), t_arrival=np.array([float(k)]))
        published = tracker.update(float(k), batch)
    assert len(published) == 1
    row = np.arange(7)
    with_it = filter_track(model, pos, row)
    without = filter_track(model, pos, np.r_[row[:6], -1])
    # the odds from whole hypotheses: the window's scans run from -3 (window 10, now 6), so the
    # reports sit at window scans 3..9 and the data's first scan (its initial targets) is 3
    track = -np.ones((1, 10), dtype=np.int64)
    track[0, 3:] = row
    shorter = track.copy()
    shorter[0, 9] = -1
    prior, scans = make_prior(7), np.arange(7) + 3
    odds = (log_posterior(model, pos, scans, 10, track, None, prior, 3)
            - log_posterior(model, pos, scans, 10, shorter, None, prior, 3))
    w = 0.5 * (1 + math.tanh(odds / 2))
    assert 0.05 < w < 0.95
    x, P = mixed(w, with_it[0][6], with_it[1][6], without[0][6], without[1][6])
    np.testing.assert_allclose(published[0].state, x, atol=1e-9)
    np.testing.assert_allclose(published[0].covariance, P, atol=1e-9)


def test_a_track_whose_newest_reports_are_in_transit_is_not_ended_for_them():
    """After a target's last report, each scan without one counts ``log(1 - p_d a) / log(1 - p_d)``
    misses (``a`` the share of that scan's reports arrived by now, the delay law read by age), so
    the track is published while that sum is at most ``max_misses``: written out here for a
    negative-binomial law of mean 2 (p_d 0.85, max_misses 3: published up to 5 scans after its
    last report, 3 without delay). The rule it replaced, one miss per scan whose reports have
    arrived with probability 1/2 or more, ends the track a scan sooner and fails this."""
    law = np.array([0.25, 0.5, 0.6875, 0.8125, 0.890625, 0.9375, 0.96484375, 0.98046875, 0.98925781, 0.99414062])
    config = build({"tracking": {"method": "mcmcda", "max_misses": 3, "window": 16}, "network": {"p_d": 0.85}})
    misses = np.cumsum(np.log1p(-0.85 * law)) / math.log1p(-0.85)  # after 1, 2, .. scans without a report
    assert int(np.sum(misses <= 3)) == 5
    delayed = MCMCDATracker.from_config(config, law)
    on_time = MCMCDATracker(delayed.model, window=16, samples=delayed.samples, max_misses=3)  # no delay law
    assert _scans_published_after_last_report(delayed, 16) == 5
    assert _scans_published_after_last_report(on_time, 16) == 3


def test_scans_whose_reports_have_all_arrived_count_one_miss_each_exactly():
    """With every report one scan late (law 0, 1, 1, ..; p_d 0.9, max_misses 6) each scan after
    the last report but the newest counts one whole miss, so the track is published 7 scans after
    its last report. Summing ``log(1 - p_d)`` over those scans before dividing gave 6 + 1 ulp at
    the 7th and ended it a scan early (fails with that sum)."""
    config = build({"tracking": {"method": "mcmcda", "max_misses": 6, "window": 16}, "network": {"p_d": 0.9}})
    tracker = MCMCDATracker.from_config(config, np.r_[0.0, np.ones(20)])
    assert _scans_published_after_last_report(tracker, 20) == 7


def _scans_published_after_last_report(tracker, n_scans):
    """How many scans after its last report (scan 5 of :func:`_line`'s 6, each arriving at its
    sensing time) ``tracker`` last publishes the target, over ``n_scans`` scans."""
    pos, _ = _line(6)
    last_published = None
    for k in range(n_scans):
        at = slice(k, k + 1) if k < 6 else slice(0, 0)
        batch = Reports(position=pos[at], t_sensed=np.full(len(pos[at]), float(k)),
                        t_arrival=np.full(len(pos[at]), float(k)))
        if tracker.update(float(k), batch):
            last_published = k
    return last_published - 5
