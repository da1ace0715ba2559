"""MCMCDA under late reports against Stone Soup's GNN, JPDA and MFA handed the same reports on time.

Scene (issue 12): 8 targets of model (22) (q = 0.05) in two crossing groups in [0, 100]^2, 40
scans of 1 s, p_d = 0.85, 6 false alarms per scan, r = 1.25 m; each report is delayed by a
negative-binomial number of scans (2 successes, mean ``delay`` = 0, 1, 2, 4). pegsn's MCMCDA
(``pegsn track``'s :func:`~pegsn.tracking.cli_track.track_reports`, default keys but the
scene's p_d and clutter) runs ``offline`` (the final estimate of the whole file) and
``online`` (the tracks the base station published at each scan, from the reports that had
arrived by then, with the scene's delay law as its known delay model). Stone Soup cannot take reports out of order: it is handed every report at
its sensing scan, on time (the tuned trackers of ``bench_tracking.py``): GNN, JPDA, and the
multi-frame assignment (``stonesoup_mfa``, :func:`bench_tracking.run_stonesoup_mfa`, an N-scan
MHT) with its window set to MCMCDA's on reports that arrive on time (10 scans; MCMCDA's window
grows with the delay only to hold the reports in transit, and MFA has none). Handed the reports
on time, these three see the same input at every delay (the scene draws the delays last), so
each runs once per seed. GOSPA (c = 10, p =
1, alpha = 2) per scan from scan 5 on, with its decomposition (localisation, missed, false),
averaged over the scans and then over paired seeds (same targets and reports for every
tracker); ``paired`` gives mean and 95% interval of pegsn minus each opponent.

``known_association`` (only with ``--only``) is the online bound: the tracker's filter on each
target's own arrived reports, no association to make; paired against the opponents too (what
no online tracker with this filter can beat at that delay).

The motion model is the scene's own, for every tracker: ``tracking.accel_noise_std`` is set to
the scene's acceleration noise ``Q_SCENE`` = 0.05 for pegsn (offline, online and the bound), and
Stone Soup's GNN, JPDA and MFA take the same q. That is the textbook fair comparison (no tracker
pays for a model error the others are spared) and what a user of ``pegsn track`` is told to do:
set the model keys to their data. ``--set accel_noise_std=0.15`` gives every tracker the game's
default q instead (the shared setting of the README's earlier delay rows).

Run: ``nice python benchmarks/bench_tracking_delay.py [SEEDS] [DELAYS...] [--only NAME,...]
[--set tracking.KEY=NUMBER ...]`` (MCMCDA's keys beyond the defaults and the scene's q)
(default 20 seeds, delays 0 1 2 4, the five trackers; MFA needs Stone Soup's optional ``ortools``,
in the ``bench`` extra); prints one JSON object, with each tracker's
per-seed GOSPA (``per_seed``) so that two runs (code before and after a change) can be paired.
"""

from __future__ import annotations

import argparse
import json
import sys
import time
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).parent))
from _args import at_least, names, parser  # noqa: E402
from bench_tracking import run_stonesoup, run_stonesoup_mfa  # noqa: E402

from pegsn.config import build  # noqa: E402
from pegsn.errors import PegsnError  # noqa: E402
from pegsn.network.base import Reports  # noqa: E402
from pegsn.tracking import MCMCDATracker, kalman  # noqa: E402
from pegsn.tracking.cli_track import track_reports  # noqa: E402
from pegsn.tracking.metrics import gospa  # noqa: E402

SCANS, SIZE, P_D, CLUTTER, TARGETS, Q_SCENE = 40, 100.0, 0.85, 6.0, 8, 0.05
TERMS = ("distance", "localisation", "missed", "false")
MEAN_DELAY = at_least(0, float, at_most=(SCANS, "the scene's length in scans: past it most reports arrive after "
                                                 "the scene ends"))  # the argparse type of a mean delay
ON_TIME = ("stonesoup_gnn", "stonesoup_jpda", "stonesoup_mfa")  # handed the reports on time: the same at every delay


def scene(rng: np.random.Generator, mean_delay: float):
    """truth (SCANS, m, 4), every report (sensing and arrival times, in arrival order) and its
    target (-1: a false alarm)."""
    half = TARGETS // 2
    lane = np.linspace(30, 70, half)
    start = np.vstack([np.column_stack([np.full(half, 20.0), lane, np.full(half, 0.5), np.zeros(half)]),
                       np.column_stack([lane, np.full(half, 20.0), np.zeros(half), np.full(half, 0.5)])])
    x, truth, pos, sensed, label = start, [], [], [], []
    for k in range(SCANS):
        truth.append(x)
        detected = np.flatnonzero(rng.random(len(x)) < P_D)
        seen = x[detected, :2]
        ys = np.vstack([seen + rng.normal(0, 1.25, seen.shape), rng.uniform(0, SIZE, (rng.poisson(CLUTTER), 2))])
        pos.append(ys)
        sensed.append(np.full(len(ys), float(k)))
        label.append(np.r_[detected, np.full(len(ys) - len(detected), -1)])
        x = kalman.sample_step(x, 1.0, Q_SCENE, rng)
    pos, sensed, label = np.vstack(pos), np.concatenate(sensed), np.concatenate(label)
    delay = rng.negative_binomial(2, 2 / (2 + mean_delay), len(sensed)) if mean_delay > 0 else np.zeros(len(sensed))
    arrival = sensed + delay
    order = np.argsort(arrival, kind="stable")
    return (np.array(truth), Reports(position=pos[order], t_sensed=sensed[order], t_arrival=arrival[order]),
            label[order])


TRACKING: dict = {"accel_noise_std": Q_SCENE}  # tracking keys: the scene's q, and those set with --set


def config(tracking: dict | None = None):
    """The scene's configuration, with the tracking keys ``tracking`` (default :data:`TRACKING`)."""
    tracking = TRACKING if tracking is None else tracking
    return build({"network": {"p_d": P_D, "false_alarm_rate": CLUTTER}, "tracking": {"method": "mcmcda", **tracking},
                  "region": {"width": SIZE, "height": SIZE}})


def pegsn_offline(reports: Reports) -> list[np.ndarray]:
    rows = np.array(track_reports(config(), reports, mode="offline")).reshape(-1, 13)
    return [rows[np.isclose(rows[:, 0], k), 2:4] for k in range(SCANS)]


def arrival(mean_delay: float) -> np.ndarray:
    """The scene's delay law, known to the online tracker: P(arrived within ``age`` scans)."""
    from scipy.stats import nbinom

    return np.ones(61) if mean_delay == 0 else nbinom.cdf(np.arange(61), 2, 2 / (2 + mean_delay))


def pegsn_online(reports: Reports, mean_delay: float) -> list[np.ndarray]:
    tracker, out = MCMCDATracker.from_config(config(), arrival(mean_delay)), []
    for k in range(SCANS):
        batch = reports.select((reports.t_arrival > k - 1 + 1e-9) & (reports.t_arrival <= k + 1e-9))
        out.append(np.array([tr.state[:2] + (k - tr.t) * tr.state[2:] for tr in tracker.update(float(k), batch)])
                   .reshape(-1, 2))
    return out


def known_association(reports: Reports, label: np.ndarray) -> list[np.ndarray]:
    """The online bound: at each scan, per target with two arrived reports, the tracker's Kalman
    filter (its model and start) run along that target's own reports that have arrived,
    predicted to the scan. No association error, no false or late track: what is left is the
    cost of the delays alone."""
    model, out = MCMCDATracker.from_config(config()).model, []
    for k in range(SCANS):
        est = []
        for target in range(TARGETS):
            js = np.flatnonzero((label == target) & (reports.t_arrival <= k + 1e-9))
            if len(js) >= 2:
                est.append(filtered(model, reports, js, k))
        out.append(np.array(est).reshape(-1, 2))
    return out


def filtered(model, reports: Reports, js: np.ndarray, k: int) -> np.ndarray:
    """(2,) the tracker's Kalman filter (its model and start) along the reports ``js``, in the order
    they were sensed, predicted to scan ``k``: the position the tracker would publish from them."""
    js = js[np.argsort(reports.t_sensed[js], kind="stable")]
    x, t = np.r_[reports.position[js[0]], 0.0, 0.0], reports.t_sensed[js[0]]
    P = np.diag([model.r_std**2] * 2 + [model.v0_std**2] * 2)
    for j in js[1:]:
        for _ in range(round(reports.t_sensed[j] - t)):
            x, P = kalman.predict(x, P, 1.0, model.q_std)
        x, P, *_ = kalman.update(x, P, reports.position[j], model.r_std)
        t = reports.t_sensed[j]
    return x[:2] + (k - t) * x[2:]


def stonesoup(kind: str, reports: Reports) -> list[np.ndarray]:
    """Stone Soup's ``kind`` handed the reports on time, with pegsn's motion model (its q is
    ``tracking.accel_noise_std``, so ``--set accel_noise_std=...`` sets every tracker's)."""
    batches = [reports.select(reports.t_sensed == k) for k in range(SCANS)]
    q_std = config().tracking.accel_noise_std
    if kind == "mfa":
        window = MCMCDATracker.from_config(config(), arrival(0.0)).window
        return run_stonesoup_mfa(batches, P_D, CLUTTER / SIZE**2, window, q_std=q_std)[0]
    return run_stonesoup(kind, batches, P_D, CLUTTER / SIZE**2, q_std)[0]


TRACKERS = {"mcmcda_offline": lambda r, d, lab: pegsn_offline(r), "mcmcda_online": lambda r, d, lab: pegsn_online(r, d),
            "stonesoup_gnn": lambda r, d, lab: stonesoup("gnn", r), "stonesoup_jpda": lambda r, d, lab: stonesoup("jpda", r),
            "stonesoup_mfa": lambda r, d, lab: stonesoup("mfa", r),
            "known_association": lambda r, d, lab: known_association(r, lab)}


def score(truth, estimates) -> dict[str, float]:
    per_scan = [gospa(truth[k][:, :2], estimates[k], c=10.0, p=1.0) for k in range(5, SCANS)]
    return {term: float(np.mean([g[term] for g in per_scan])) for term in TERMS}


def interval(values) -> dict[str, float]:
    """The mean of ``values`` (two or more: SEEDS) and its normal 95% interval."""
    values = np.asarray(values)
    half = 1.96 * values.std(ddof=1) / np.sqrt(len(values))
    return {"mean": float(values.mean()), "lo": float(values.mean() - half), "hi": float(values.mean() + half)}


def tracking_setting(text: str) -> tuple[str, int | float]:
    """An argparse type: ``[tracking.]KEY=NUMBER`` (integer keys stay integers)."""
    key, equals, value = text.removeprefix("tracking.").partition("=")
    try:
        number = int(value) if value.lstrip("-").isdigit() else float(value)
    except ValueError:
        number = None
    if not key or not equals or number is None:
        raise argparse.ArgumentTypeError(f"expected tracking.KEY=NUMBER, not {text!r}")
    return key, number


def set_tracking(command: argparse.ArgumentParser, settings: list[tuple[str, int | float]]) -> None:
    """``--set``'s tracking keys (:func:`tracking_setting`'s pairs) into :data:`TRACKING`, refused as a usage
    mistake where the configuration does not take them (this script's and ``bench_tracking_online_loss.py``'s)."""
    chosen = {**TRACKING, **dict(settings)}
    try:
        config(chosen)
    except PegsnError as error:
        command.error(f"argument --set: {error}")
    TRACKING.update(chosen)


def main(argv: list[str] | None = None) -> None:
    command = parser(__doc__, __file__)
    command.add_argument("seeds", type=at_least(2, why="a paired interval needs two seeds"), nargs="?", default=20,
                         metavar="SEEDS", help="default 20")
    command.add_argument("delays", type=MEAN_DELAY, nargs="*", default=[0.0, 1.0, 2.0, 4.0], metavar="DELAY",
                         help="mean delays [scans] (default 0 1 2 4)")
    command.add_argument("--only", type=names(TRACKERS), default=[name for name in TRACKERS if name != "known_association"],
                         metavar="NAME,...", help=f"of {', '.join(TRACKERS)} (default all but known_association)")
    command.add_argument("--set", type=tracking_setting, action="append", default=[], metavar="tracking.KEY=NUMBER",
                         help="one of MCMCDA's keys, for pegsn's trackers (repeatable)")
    args = command.parse_intermixed_args(argv)
    set_tracking(command, args.set)
    seeds, delays, only = args.seeds, args.delays, args.only
    report: dict = {"seeds": seeds, "scans": SCANS, "gospa": "c=10, p=1, alpha=2, scans 5..39", "tracking": TRACKING}
    runs: dict[tuple, tuple[dict, float]] = {}  # (tracker, seed, delay or None if on time) -> (score, seconds)
    for delay in delays:
        rows = {name: [] for name in only}
        seconds = {name: 0.0 for name in only}
        for seed in range(seeds):
            truth, reports, label = scene(np.random.default_rng([seed, 12]), delay)
            for name in only:
                key = (name, seed, None if name in ON_TIME else delay)
                if key not in runs:
                    started = time.perf_counter()
                    runs[key] = score(truth, TRACKERS[name](reports, delay, label)), time.perf_counter() - started
                rows[name].append(runs[key][0])
                seconds[name] += runs[key][1]
        point = {name: {**{t: interval([r[t] for r in values]) for t in TERMS}, "s_per_run": seconds[name] / seeds,
                        "per_seed": [round(r["distance"], 4) for r in values]}
                 for name, values in rows.items()}
        for ours in ("mcmcda_offline", "mcmcda_online", "known_association"):
            for other in ON_TIME:
                if ours not in rows or other not in rows:
                    continue
                point[f"paired_{ours}_minus_{other}"] = interval(
                    [a["distance"] - b["distance"] for a, b in zip(rows[ours], rows[other], strict=True)])
        report[f"delay_{delay:g}"] = point
        print(json.dumps({f"delay_{delay:g}": {n: round(point[n]["distance"]["mean"], 2) for n in only}}),
              file=sys.stderr, flush=True)
    print(json.dumps(report))


if __name__ == "__main__":
    main()
