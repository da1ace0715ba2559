"""MCMCDA against Stone Soup's GNN and JPDA on the same detections: mean GOSPA and ms per scan.

Scenarios (targets of model (22) in the seed's 100 m x 100 m region, one scan per second):

* ``seed``: the seed's section VIII conditions: 5 targets, p_d = 0.95, 1 false alarm per scan,
  r = 1.25 m, reports delayed by a geometric number of scans (p = 0.05 per scan, at most 3);
* ``dense``: 10 targets in two crossing groups, p_d = 0.9, 10 false alarms per scan, delays
  (p = 0.25 per scan, at most 3).

pegsn's MCMCDA (``tracking.method = "mcmcda"``, window 10, 1000 samples) gets the reports as
they arrive, delays included. Stone Soup has no out-of-sequence handling, so it is handed every
detection at its sensing scan, on time: an advantage to it. Its trackers are tuned for the
clutter: a ``MultiMeasurementInitiator`` (min 3 points, its own GNN on a Mahalanobis gate
of 3), an ``UpdateTimeStepsDeleter`` of 4 steps, the ``ConstantVelocity`` continuous model with
q = 0.15 (Stone Soup has no discrete white-noise model; at delta = 1 s the two Q differ only in
the position variance, 1/3 against 1/4). JPDA uses ``PDAHypothesiser`` with the scenario's
p_d and clutter density. GOSPA (c = 10, alpha = 2) at p = 1 and p = 2, on confirmed tracks at
each scan (propagated to the scan time), from scan 5 on, averaged over the runs; runs are
paired (same targets and reports for every tracker).

Stone Soup's multi-frame assignment (:func:`run_stonesoup_mfa`, with a track initiation and
deletion of our own, which Stone Soup lacks for it) is the multi-scan opponent of
``bench_tracking_delay.py``.

Speed: milliseconds per scan of each tracker in the same process; ``ratio`` = MCMCDA / JPDA.
Scaling: MCMCDA ms per scan with 10, 50, 100 targets (1 false alarm per target per scan in a
region scaled to keep the density of the dense scenario).

Prints one JSON object. Run: ``.venv/bin/python benchmarks/bench_tracking.py [RUNS] [DENSE_RUNS]``
(paired runs of the seed scenario, default 20, and of the dense one, default ``RUNS``: Stone
Soup's JPDA takes about a second per scan there).
"""

from __future__ import annotations

import datetime
import json
import time

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.config import build
from pegsn.network.base import Reports
from pegsn.tracking import kalman, make_tracker
from pegsn.tracking.metrics import gospa

SCANS = 40


def scenario(name: str, rng: np.random.Generator, n_targets: int | None = None, size: float = 100.0):
    """truth (SCANS, m, 4) and reports by arrival scan (list of Reports)."""
    if name == "seed":
        m, p_d, clutter, p_delay = 5, 0.95, 1.0, 0.05
        start = np.column_stack([rng.uniform(20, 80, (m, 2)), rng.uniform(-0.4, 0.4, (m, 2))])
    else:
        m = n_targets or 10
        p_d, clutter, p_delay = 0.9, float(m), 0.25  # 10 false alarms per scan at 10 targets
        half = m // 2
        lane = np.linspace(0.3 * size, 0.7 * size, max(half, 1))[:half]
        rest = np.linspace(0.3 * size, 0.7 * size, m - half)
        start = np.vstack([np.column_stack([np.full(half, 0.2 * size), lane, np.full(half, 0.5), np.zeros(half)]),
                           np.column_stack([rest, np.full(m - half, 0.2 * size), np.zeros(m - half),
                                            np.full(m - half, 0.5)])])
    x, truth, by_arrival = start, [], [[] for _ in range(SCANS)]
    for k in range(SCANS):
        truth.append(x)
        seen = x[rng.random(len(x)) < p_d, :2]
        ys = np.vstack([seen + rng.normal(0, 1.25, seen.shape), rng.uniform(0, size, (rng.poisson(clutter), 2))])
        for y in ys:
            arrival = k + min(int(rng.geometric(1 - p_delay)) - 1, 3)
            if arrival < SCANS:
                by_arrival[arrival].append((y, k))
        x = kalman.sample_step(x, 1.0, 0.05, rng)
    batches = []
    for k, items in enumerate(by_arrival):
        ys = np.array([y for y, _ in items]).reshape(-1, 2)
        batches.append(Reports(position=ys, t_sensed=np.array([s for _, s in items], dtype=float),
                               t_arrival=np.full(len(items), float(k))))
    return np.array(truth), batches, p_d, clutter / size**2


def run_pegsn(method: str, batches, p_d, clutter, size):
    config = build({"tracking": {"method": method}, "network": {"p_d": p_d, "false_alarm_rate": clutter * size**2},
                    "region": {"width": size, "height": size}})
    tracker = make_tracker(config)
    out, started = [], time.perf_counter()
    for k, batch in enumerate(batches):
        out.append(np.array([tr.state[:2] + (k - tr.t) * tr.state[2:] for tr in tracker.update(float(k), batch)])
                   .reshape(-1, 2))
    return out, (time.perf_counter() - started) / len(batches)


T0 = datetime.datetime(2025, 1, 1)  # Stone Soup's clock at scan 0


def _stonesoup_models(q_std: float = 0.15):
    """Stone Soup's models of the scenes: (measurement, predictor, updater), the continuous
    white-noise ``ConstantVelocity`` with q = ``q_std`` (0.15, the module docstring) and r = 1.25 m."""
    from stonesoup.models.measurement.linear import LinearGaussian
    from stonesoup.models.transition.linear import CombinedLinearGaussianTransitionModel, ConstantVelocity
    from stonesoup.predictor.kalman import KalmanPredictor
    from stonesoup.updater.kalman import KalmanUpdater

    transition = CombinedLinearGaussianTransitionModel([ConstantVelocity(q_std**2), ConstantVelocity(q_std**2)])
    measurement = LinearGaussian(ndim_state=4, mapping=(0, 2), noise_covar=np.eye(2) * 1.25**2)
    return measurement, KalmanPredictor(transition), KalmanUpdater(measurement)


def _stonesoup_scans(batches, measurement) -> list[tuple[datetime.datetime, list]]:
    """Every report as a Stone Soup ``Detection`` at its sensing scan, on time: (time, detections) per
    scan, each scan's in the order of their positions (so the same reports arriving in another order
    give the same input)."""
    from stonesoup.types.detection import Detection

    by_scan: dict[int, list] = {k: [] for k in range(len(batches))}
    for batch in batches:
        for y, s in zip(batch.position, batch.t_sensed, strict=True):
            by_scan[int(s)].append(tuple(y))
    return [(T0 + datetime.timedelta(seconds=k),
             [Detection(np.array([[x], [y]]), timestamp=T0 + datetime.timedelta(seconds=k),
                        measurement_model=measurement) for x, y in sorted(by_scan[k])])
            for k in range(len(batches))]


def run_stonesoup(kind: str, batches, p_d, clutter_density, q_std: float = 0.15):
    from stonesoup.dataassociator.neighbour import GNNWith2DAssignment
    from stonesoup.dataassociator.probability import JPDA
    from stonesoup.deleter.time import UpdateTimeStepsDeleter
    from stonesoup.hypothesiser.distance import DistanceHypothesiser
    from stonesoup.hypothesiser.probability import PDAHypothesiser
    from stonesoup.initiator.simple import MultiMeasurementInitiator
    from stonesoup.measures import Mahalanobis
    from stonesoup.tracker.simple import MultiTargetMixtureTracker, MultiTargetTracker
    from stonesoup.types.state import GaussianState

    measurement, predictor, updater = _stonesoup_models(q_std)
    detector = [(when, set(detections)) for when, detections in _stonesoup_scans(batches, measurement)]
    gate_hyp = DistanceHypothesiser(predictor, updater, Mahalanobis(), missed_distance=3)
    initiator = MultiMeasurementInitiator(
        prior_state=GaussianState(np.zeros((4, 1)), np.diag([1.25**2, 0.6**2, 1.25**2, 0.6**2])),
        measurement_model=measurement, deleter=UpdateTimeStepsDeleter(2), data_associator=GNNWith2DAssignment(gate_hyp),
        updater=updater, min_points=3)
    deleter = UpdateTimeStepsDeleter(4)
    if kind == "gnn":
        tracker = MultiTargetTracker(initiator=initiator, deleter=deleter, detector=detector,
                                     data_associator=GNNWith2DAssignment(gate_hyp), updater=updater)
    else:
        hyp = PDAHypothesiser(predictor, updater, clutter_spatial_density=clutter_density, prob_detect=p_d)
        tracker = MultiTargetMixtureTracker(initiator=initiator, deleter=deleter, detector=detector,
                                            data_associator=JPDA(hyp), updater=updater)
    out, started = [], time.perf_counter()
    for when, tracks in tracker:
        est = [predictor.predict(tr.state, timestamp=when).state_vector.ravel()[[0, 2]] for tr in tracks]
        out.append(np.array(est).reshape(-1, 2))
    return out, (time.perf_counter() - started) / len(batches)


def _associate_with_best(associator, tracks: list, detections: list, when) -> tuple[dict, dict[int, list]]:
    """``associator.associate`` (an ``MFADataAssociator``) and the best global hypothesis it found:
    track index -> the tag (report indices + 1 by scan) of the hypothesis chosen for it.

    Stone Soup keeps the best hypothesis to itself (it only prunes with it), so it is read at the
    pruning call."""
    from unittest import mock

    import stonesoup.dataassociator.mfa as mfa

    prune, chosen = mfa.prune_hypotheses, {}

    def record(best, hyps):
        chosen.update((h.trackID, list(h.measHistory)) for h in best if not h.isDummy)
        return prune(best, hyps)

    with mock.patch.object(mfa, "prune_hypotheses", record):
        return associator.associate(tracks, detections, when), chosen


def run_stonesoup_mfa(batches, p_d, clutter_density, window: int, *, v_bar: float = 5.6, confirm: int = 5,
                      delete_after: int = 4, components: int = 64, q_std: float = 0.15):
    """Stone Soup's multi-frame assignment (``MFADataAssociator``, an N-scan MHT with ``slide_window =
    window``) over ``MFAHypothesiser(PDAHypothesiser)``, handed the reports on time at their sensing scans.

    Each track is a Gaussian mixture of ``TaggedWeightedGaussianState`` components, one per
    association history (its tag: the index + 1 of its report at each scan, 0 for none); the
    association keeps the components that agree with the best global hypothesis ``window`` scans
    back, and each scan every component is updated with its report (or predicted on a miss). The
    hypothesiser's weights are left unnormalised, so a component's weight is its likelihood ratio
    against clutter, which the assignment compares across tracks. Stone Soup has no initiator or
    deleter for such tracks; ours, set like GNN's and JPDA's:

    * initiation: two reports of consecutive scans that the best global hypothesis leaves out, at
      most ``v_bar`` apart (one-to-one, nearest first by ``linear_sum_assignment``), start a track
      of one component: the newer position, the two-point velocity and its covariance;
    * deletion: a track whose chosen hypothesis has no report in its last ``delete_after`` scans;
    * a mixture keeps its ``components`` heaviest components and always the chosen one (so the
      next window's assignment stays feasible: the chosen hypotheses, each continued by a miss,
      are a solution);
    * output: the chosen component of each track with at least ``confirm`` reports.

    ``v_bar`` is MCMCDA's neighbourhood speed on the delay benchmark's scene; ``confirm`` and
    ``delete_after`` were tuned on its seeds 100-102 at window 10 (mean GOSPA, c = 10, p = 1):
    (3, 4) 14.7, (4, 4) 11.9, (4, 3) 11.8, (5, 3) 10.7, (5, 4) 10.4; fewer confirmations let the
    assignment's clutter tracks through.
    """
    from scipy.optimize import linear_sum_assignment
    from stonesoup.dataassociator.mfa import MFADataAssociator
    from stonesoup.hypothesiser.mfa import MFAHypothesiser
    from stonesoup.hypothesiser.probability import PDAHypothesiser
    from stonesoup.types.mixture import GaussianMixture
    from stonesoup.types.numeric import Probability
    from stonesoup.types.state import TaggedWeightedGaussianState
    from stonesoup.types.track import Track
    from stonesoup.types.update import GaussianMixtureUpdate

    measurement, predictor, updater = _stonesoup_models(q_std)
    hypothesiser = MFAHypothesiser(PDAHypothesiser(predictor, updater, clutter_spatial_density=clutter_density,
                                                   prob_detect=p_d, prob_gate=0.99, normalise=False))
    associator = MFADataAssociator(hypothesiser, slide_window=window)
    r2 = 1.25**2
    start_P = np.zeros((4, 4))
    start_P[:2, :2] = start_P[2:, 2:] = [[r2, r2], [r2, 2 * r2]]  # a position and the two-point velocity over 1 s

    tracks: list = []  # (track, the component its chosen hypothesis ends in)
    free_before: list[tuple[int, np.ndarray]] = []  # (index, position) of the last scan's reports left out
    out, started = [], time.perf_counter()
    for when, detections in _stonesoup_scans(batches, measurement):
        associations, chosen = _associate_with_best(associator, [t for t, _ in tracks], detections, when)
        updated = []
        for k, (track, hypotheses) in enumerate(associations.items()):
            kept = sorted(hypotheses, key=lambda h: -float(h.prediction.weight))
            mine = next(h for h in kept if list(h.prediction.tag) == chosen[k])
            kept = [mine] + [h for h in kept[:components] if h is not mine]
            parts = [updater.update(h) if h else h.prediction for h in kept]
            track.append(GaussianMixtureUpdate(components=parts, hypothesis=hypotheses))
            if any(chosen[k][-delete_after:]):
                updated.append((track, parts[0]))
        tracks = updated
        held = {c.tag[-1] - 1 for _, c in tracks}
        free = [(i, d.state_vector.ravel()) for i, d in enumerate(detections) if i not in held]
        if free_before and free:
            gap = np.linalg.norm(np.array([y for _, y in free])[None] - np.array([y for _, y in free_before])[:, None],
                                 axis=-1)
            pairs = [(a, b) for a, b in zip(*linear_sum_assignment(np.where(gap <= v_bar, gap, 1e9)), strict=True)
                     if gap[a, b] <= v_bar]
            for a, b in pairs:
                (i0, y0), (i1, y1) = free_before[a], free[b]
                x = np.array([[y1[0]], [y1[0] - y0[0]], [y1[1]], [y1[1] - y0[1]]])
                start = TaggedWeightedGaussianState(x, start_P, timestamp=when, weight=Probability(1),
                                                    tag=[i0 + 1, i1 + 1])
                tracks.append((Track([GaussianMixture([start])]), start))
            free = [f for b, f in enumerate(free) if b not in {b for _, b in pairs}]
        free_before = free
        est = [c.state_vector.ravel()[[0, 2]] for _, c in tracks if np.count_nonzero(c.tag) >= confirm]
        out.append(np.array(est).reshape(-1, 2))
    return out, (time.perf_counter() - started) / len(batches)


def score(truth, estimates):
    res = {}
    for p in (1, 2):
        res[f"gospa_p{p}"] = float(np.mean([gospa(truth[k][:, :2], estimates[k], c=10.0, p=p)["distance"]
                                            for k in range(5, len(truth))]))
    return res


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("runs", type=at_least(2), nargs="?", default=20, metavar="RUNS",
                         help="paired runs of the seed scenario (default 20; at least 2, for the standard errors)")
    command.add_argument("dense_runs", type=at_least(2), nargs="?", metavar="DENSE_RUNS",
                         help="paired runs of the dense scenario (default RUNS)")
    args = command.parse_args(argv)
    runs = args.runs
    dense_runs = args.dense_runs if args.dense_runs is not None else runs
    report: dict = {"runs": {"seed": runs, "dense": dense_runs}, "scans": SCANS}
    for name, n_runs in (("seed", runs), ("dense", dense_runs)):
        rows: dict[str, list] = {"mcmcda": [], "stonesoup_gnn": [], "stonesoup_jpda": []}
        for seed in range(n_runs):
            truth, batches, p_d, density = scenario(name, np.random.default_rng([seed, 17]))
            for key, call in (("mcmcda", lambda: run_pegsn("mcmcda", batches, p_d, density, 100.0)),
                              ("stonesoup_gnn", lambda: run_stonesoup("gnn", batches, p_d, density)),
                              ("stonesoup_jpda", lambda: run_stonesoup("jpda", batches, p_d, density))):
                est, seconds = call()
                rows[key].append({**score(truth, est), "ms_per_scan": 1e3 * seconds})
        summary = {}
        for key, values in rows.items():
            summary[key] = {m: float(np.mean([v[m] for v in values])) for m in values[0]}
            summary[key].update({f"{m}_sem": float(np.std([v[m] for v in values], ddof=1) / np.sqrt(n_runs))
                                 for m in ("gospa_p1", "gospa_p2")})
        for p in ("gospa_p1", "gospa_p2"):
            for other in ("stonesoup_gnn", "stonesoup_jpda"):
                diff = [a[p] - b[p] for a, b in zip(rows["mcmcda"], rows[other], strict=True)]
                summary[f"paired_{p}_mcmcda_minus_{other}"] = {"mean": float(np.mean(diff)),
                                                               "sem": float(np.std(diff, ddof=1) / np.sqrt(n_runs))}
        summary["ratio_ms_mcmcda_over_jpda"] = summary["mcmcda"]["ms_per_scan"] / summary["stonesoup_jpda"]["ms_per_scan"]
        report[name] = summary
    scaling = {}
    for m in (10, 50, 100):
        size = 100.0 * np.sqrt(m / 10)
        truth, batches, p_d, density = scenario("dense", np.random.default_rng([m, 5]), n_targets=m, size=size)
        _, seconds = run_pegsn("mcmcda", batches, p_d, density, size)
        scaling[str(m)] = {"ms_per_scan": 1e3 * seconds, "region_side_m": size}
    report["mcmcda_scaling"] = scaling
    print(json.dumps(report))


if __name__ == "__main__":
    main()
