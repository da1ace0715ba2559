"""Why F1 stops near 0.90 on TAC's online example: the final MAP's wrong links by cause, and eq. (9).

On the scene of :mod:`pegsn.experiments.tac_online` (seeds given, its chain's default steps), the
tracker's final associations are compared with the scene's truth (the targets' reports and
states, :func:`~pegsn.experiments.tac_online.scene_with_truth`). The question is whether F1 is
held there by the search (the chain does not find an association eq. (9) scores higher) or by eq.
(9)'s own decisions (it scores the MAP's errors higher than the truth).

1. ``false`` (links estimated, not true) and ``missed`` (true, not estimated), each by cause:
   ``[links, F1 with that class alone corrected from the truth, the gain]``. False links: a swap
   between two targets (``swap_distance``: how far apart the two targets were at the second
   report's scan), a false alarm in place of a missed detection inside a track, a false alarm
   linked into a target's first report (head), a target's last report into a false alarm (tail,
   by how the target ended: ``p_z``, ``region`` (it left) or ``data_end``), a track leaving or
   joining a target through a false alarm, false alarm to false alarm, one target's reports a
   report apart. Missed links: a whole target held as clutter (by its number of reports), a
   report held as a false alarm (the target's first, last or one inside), the link beyond the
   chain's reach (a gap over d_bar, a step over the gap times v_bar), or the two reports in two
   tracks (a swap, a false alarm taken instead) or in one track with a report between. A report
   in a track of its own (``one_report_tracks``) counts as tracked.
2. The whole scene as one window under eq. (9) (each track's additive term,
   :func:`~pegsn.tracking.mcmcda.model.track_scores`, summed): the MAP's association against the
   truth's, and the truth cut where the chain cannot hold it (``score_truth_reachable``); the true
   tracks scoring below 0 (eq. (9) prefers their reports as false alarms) and their links; the
   whole targets held as clutter that score below 0; and the false alarms in place of a miss that
   eq. (9) scores higher than the same track without them. The MAP scoring above the truth, with
   these, says eq. (9) decides those errors, not the search.

Run: ``nice python benchmarks/bench_tracking_tac_errors.py [SEED ...] [--samples N]`` (seed 0 if none);
one JSON line a seed (about 20 s each).
"""

from __future__ import annotations

import json
import sys
from collections import Counter
from dataclasses import dataclass
from typing import Callable

import numpy as np
from _args import at_least, parser  # the script's folder is on sys.path

from pegsn.experiments import tac_online as tac
from pegsn.experiments.tracking_f1 import f1
from pegsn.tracking.mcmcda.model import track_scores
from pegsn.tracking.online import _valid_pieces

Link = tuple[int, int]
SWAP_BINS = (0.0, 1.0, 2.0, 4.0, 8.0, np.inf)


@dataclass
class Scene:
    """One scene, tracked: reports ``pos`` (N, 2), ``scans`` (N,), ``label`` (N,) (-1 a false
    alarm), the targets' :class:`~pegsn.experiments.tac_online.TargetTruth`, the estimate's
    ``groups`` (each track's report indices by scan), the tracker's wall time and the scene's
    :class:`~pegsn.experiments.tac_online.TacScene` (the tracker's model too)."""

    pos: np.ndarray
    scans: np.ndarray
    label: np.ndarray
    born: int
    truth: tac.TargetTruth
    groups: list[list[int]]
    seconds: float
    dynamics: tac.TacScene

    def true_groups(self) -> list[list[int]]:
        return [np.flatnonzero(self.label == k).tolist() for k in range(self.born)]


def tracked_scene(seed: int, samples: int, dynamics: tac.TacScene = tac.TacScene()) -> Scene:
    """Scene ``seed`` with its truth (the reports checked equal to ``tac_online.scene``'s), tracked."""
    pos, scans, label, born, truth = tac.scene_with_truth(tac.scene_rng(seed), dynamics)
    same = tac.scene(tac.scene_rng(seed), dynamics)
    assert born == same[3]
    assert all(np.array_equal(a, b) for a, b in zip((pos, scans, label), same[:3], strict=True))
    tracker, seconds = tac.track(pos, scans, seed, samples, dynamics)
    groups = [sorted(uids) for uids in tracker.final_associations().values()]
    return Scene(pos, scans, label, born, truth, groups, seconds, dynamics)


class Classifier:
    """The causes of a scene's false and missed links (the module docstring's classes)."""

    def __init__(self, s: Scene):
        self.s = s
        self.reports = {k: g for k, g in enumerate(s.true_groups())}
        self.track_of = {j: g for g, js in enumerate(s.groups) for j in js}
        est = tac.links(s.groups)
        self.succ = {p: j for p, j in est}
        self.pred = {j: p for p, j in est}
        self.true_succ = {p: j for p, j in tac.links(self.reports.values())}
        m = tac.model(s.dynamics)
        self.v_bar, self.d_bar = m.v_bar, m.d_bar

    def false(self, p: int, j: int) -> str:
        """The cause of the estimated link p -> j that is not true."""
        label = self.s.label
        lp, lj = int(label[p]), int(label[j])
        if lp < 0 and lj < 0:
            track = self.s.groups[self.track_of[p]]
            return "FA-FA inside a track with target reports" if np.any(label[track] >= 0) else \
                "FA-FA: track wholly of false alarms"
        if lj < 0:
            if self.reports[lp][-1] == p:
                return f"tail: target's last report -> FA (target ended: {self.s.truth.end[lp]})"
            if self.succ.get(j) == self.true_succ[p]:
                return "FA in place of a miss (k -> FA -> k)"
            return "mid-track: target report -> FA (track leaves target)"
        if lp < 0:
            if self.reports[lj][0] == j:
                return "head: FA -> target's first report"
            if p in self.pred and int(label[self.pred[p]]) == lj:
                return "FA in place of a miss (k -> FA -> k)"
            return "mid-track: FA -> target report (track joins target)"
        if lp != lj:
            return "swap: target k -> other target"
        return "same target, skipping a report of it"

    def missed(self, p: int, j: int) -> str:
        """The cause of the true link p -> j that is not estimated."""
        s, label = self.s, self.s.label
        k, gap = int(label[p]), int(s.scans[j] - s.scans[p])
        if gap > self.d_bar:
            return "beyond reach: gap > d_bar"
        if np.linalg.norm(s.pos[j] - s.pos[p]) > gap * self.v_bar:
            return "beyond reach: distance > gap * v_bar"
        gp, gj = self.track_of.get(p), self.track_of.get(j)
        if gp is None and gj is None:
            n = len(self.reports[k])
            if any(u in self.track_of for u in self.reports[k]):
                return "clutter: both reports FAs, rest of target tracked"
            size = f"n={n}" if n <= 4 else "n>=5"
            return f"clutter: whole target as FAs ({size})"
        if gp is None or gj is None:
            if gp is None and self.reports[k][0] == p:
                return "head report held as FA"
            if gj is None and self.reports[k][-1] == j:
                return "tail report held as FA"
            return "a mid report held as FA"
        after, before = self.succ.get(p), self.pred.get(j)
        if gp == gj:
            return "FA inserted between p and j" if label[after] < 0 else \
                "other target report inserted between"
        if after is None and before is None:
            return "fragmented: track ends at p, new track starts at j"
        if after is not None and label[after] >= 0 and label[after] != k:
            return "swap: p linked to another target"
        if after is not None and label[after] < 0:
            return "p linked to FA instead"
        if before is not None and label[before] >= 0 and label[before] != k:
            return "swap: j linked from another target"
        return "j's predecessor FA / other"

    def swap_distance(self, p: int, j: int) -> float:
        """How far apart p's and j's targets were at j's scan (NaN: p's target had ended)."""
        a, b, t = int(self.s.label[p]), int(self.s.label[j]), int(self.s.scans[j])
        return float(np.linalg.norm(self.s.truth.states[a, t, :2] - self.s.truth.states[b, t, :2]))


def by_class(links: set[Link], cause: Callable[[int, int], str]) -> dict[str, set[Link]]:
    """The links grouped by cause, the largest class first."""
    classes: dict[str, set[Link]] = {}
    for p, j in sorted(links):
        classes.setdefault(cause(p, j), set()).add((p, j))
    return dict(sorted(classes.items(), key=lambda kv: -len(kv[1])))


def effects(classes: dict[str, set[Link]], est: set[Link], truth: set[Link], false: bool) -> dict[str, list]:
    """Per class: its links, the F1 with that class alone corrected (false links dropped, missed
    ones added) and the gain over the estimate's F1."""
    base = f1(est, truth)
    out = {}
    for name, links in classes.items():
        fixed = f1(est - links if false else est | links, truth)
        out[name] = [len(links), round(fixed, 4), round(fixed - base, 4)]
    return out


def histogram(values: list[float], bins=SWAP_BINS) -> dict[str, int]:
    """Counts of ``values`` in [bins[i], bins[i + 1]) and of NaN (``"ended"``)."""
    v = np.asarray(values, dtype=float)
    counts = np.histogram(v[np.isfinite(v)], bins=bins)[0]
    out = {f"[{lo:g}, {hi:g})": int(c) for lo, hi, c in zip(bins[:-1], bins[1:], counts, strict=True)}
    out["ended"] = int(np.isnan(v).sum())
    return out


def link_errors(s: Scene) -> dict:
    """Part 1 of the module docstring."""
    truth, est = tac.links(s.true_groups()), tac.links(s.groups)
    c = Classifier(s)
    false, missed = by_class(est - truth, c.false), by_class(truth - est, c.missed)
    swaps = false.get("swap: target k -> other target", set())
    return {"f1": round(f1(est, truth), 4), "true_links": len(truth), "estimated_links": len(est),
            "false": len(est - truth), "missed": len(truth - est),
            "false_classes": effects(false, est, truth, True),
            "missed_classes": effects(missed, est, truth, False),
            "swap_distance": histogram([c.swap_distance(p, j) for p, j in swaps]),
            "targets_end": dict(Counter(s.truth.end.tolist()).most_common())}


def scores(s: Scene, groups: list[list[int]]) -> np.ndarray:
    """(K,) eq. (9)'s additive term of each group of two reports or more, the scene one window."""
    rows = -np.ones((len(groups), tac.SCANS), dtype=np.int64)
    for i, g in enumerate(groups):
        rows[i, s.scans[g]] = g
    return track_scores(tac.model(s.dynamics), s.pos, s.scans, tac.SCANS, rows)


def scene_scores(s: Scene) -> dict:
    """Part 2 of the module docstring."""
    m = tac.model(s.dynamics)
    true = [g for g in s.true_groups() if len(g) >= 2]
    reachable = [piece for g in true for piece in _valid_pieces(m, s.pos, s.scans, g, len(s.scans))]
    est = [g for g in s.groups if len(g) >= 2]
    true_scores = scores(s, true)
    tracked = {j for g in s.groups for j in g}
    clutter = np.array([not any(j in tracked for j in g) for g in true])
    prefers_fa = in_gap = 0
    label, succ = s.label, {p: j for p, j in tac.links(s.groups)}
    for g in s.groups:  # a false alarm j between two reports of one target, against g without it
        for p, j in zip(g[:-1], g[1:]):
            if label[p] >= 0 > label[j] and j in succ and label[succ[j]] == label[p]:
                with_fa, without = scores(s, [g, [u for u in g if u != j]])
                in_gap += 1
                prefers_fa += bool(with_fa > without)
    score_map, score_truth = float(scores(s, est).sum()), float(true_scores.sum())
    return {"score_map": round(score_map, 1), "score_truth": round(score_truth, 1),
            "map_minus_truth": round(score_map - score_truth, 1),
            "score_truth_reachable": round(float(scores(s, reachable).sum()), 1),
            "true_tracks": len(true), "true_tracks_below_0": int((true_scores < 0).sum()),
            "their_links": int(sum(len(g) - 1 for g, x in zip(true, true_scores, strict=True) if x < 0)),
            "whole_targets_as_clutter": int(clutter.sum()),
            "whole_targets_as_clutter_below_0": int((true_scores[clutter] < 0).sum()),
            "fa_in_place_of_a_miss": in_gap, "fa_in_place_of_a_miss_eq9_prefers": prefers_fa}


def measure(seed: int, samples: int) -> dict:
    s = tracked_scene(seed, samples)
    return {"seed": seed, "samples": samples, "seconds": round(s.seconds, 1), "targets": s.born,
            "reports": len(s.scans), "one_report_tracks": sum(len(g) == 1 for g in s.groups),
            **link_errors(s), **scene_scores(s)}


def main(argv: list[str]) -> int:
    command = parser(__doc__, __file__)
    command.add_argument("seeds", type=at_least(0), nargs="*", default=[0], metavar="SEED",
                         help="scene seeds (tac_online's; default 0)")
    command.add_argument("--samples", type=at_least(1), default=tac.SAMPLES,
                         help=f"the chain's steps a window (default {tac.SAMPLES})")
    args = command.parse_args(argv)
    for s in args.seeds:
        print(json.dumps(measure(s, args.samples)), flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main(sys.argv[1:]))
