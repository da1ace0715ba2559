"""Dynamic reassignment: hysteresis keeps an assignment unless beaten by the margin; every change
is logged with its reason."""

from functools import partial

import numpy as np
import pytest
from assignment_oracles import brute_force

from pegsn.assignment import bottleneck, bottleneck_value
from pegsn.assignment.dynamic import AssignmentKeeper, Reassignment, total
from pegsn.control import time_to_capture_matrix


def test_hysteresis_keeps_until_the_margin_is_beaten_and_logs_reasons():
    ids = np.array([10, 11])
    keeper = AssignmentKeeper(bottleneck, margin=1.0)
    first = np.array([[1.0, 5.0], [5.0, 1.0]])
    assert keeper.step(0.0, first, ids).tolist() == [0, 1]
    assert [e.reason for e in keeper.log] == ["new", "new"]
    slightly_better_swap = np.array([[4.5, 3.9], [3.9, 4.5]])  # fresh 3.9 vs kept 4.5: < margin
    assert keeper.step(1.0, slightly_better_swap, ids).tolist() == [0, 1]
    much_better_swap = np.array([[9.0, 3.0], [3.0, 9.0]])  # fresh 3 vs kept 9
    assert keeper.step(2.0, much_better_swap, ids).tolist() == [1, 0]
    assert [e.reason for e in keeper.log[2:]] == ["improved", "improved"] and keeper.reassignments == 2


def test_without_hysteresis_every_better_solution_is_taken():
    ids = np.array([10, 11])
    keeper = AssignmentKeeper(bottleneck, margin=None)
    keeper.step(0.0, np.array([[1.0, 5.0], [5.0, 1.0]]), ids)
    assert keeper.step(1.0, np.array([[4.5, 3.9], [3.9, 4.5]]), ids).tolist() == [1, 0]
    assert keeper.reassignments == 2 and keeper.log[-1].reason == "re-solved"


def test_lost_tracks_are_repaired_and_new_tracks_filled():
    keeper = AssignmentKeeper(bottleneck, margin=100.0)
    keeper.step(0.0, np.array([[1.0, 5.0], [5.0, 1.0]]), np.array([10, 11]))
    # track 11 is gone, track 12 appears: pursuer 0 keeps 10, pursuer 1 takes 12
    assert keeper.step(1.0, np.array([[1.0, 2.0], [5.0, 3.0]]), np.array([10, 12])).tolist() == [0, 1]
    assert [(e.pursuer, e.old_track, e.new_track, e.reason) for e in keeper.log[2:]] == [(1, 11, 12, "lost")]
    keeper.release(1.5, 10)
    assert keeper.log[-1].reason == "captured" and 0 not in keeper.current
    assert keeper.reassignments == 0


def test_energy_objective_is_the_total():
    cost = np.array([[1.0, 2.0], [3.0, 4.0]])
    assert total(cost, np.array([0, 1]), np.array([1, 0])) == 5.0


def test_the_log_holds_every_change_with_its_time_pursuer_tracks_and_reason():
    """Three pursuers, two tracks (ids 0 and 1, so track 0 counts as a track): the whole log, field
    by field, through new, a margin tie (kept: only a gain of more than the margin switches), an
    improvement, a drop when the tracks shrink to one, a capture, and a lost track."""
    keeper = AssignmentKeeper(bottleneck, margin=1.0)
    ids = np.array([0, 1])
    assert keeper.step(0.0, np.array([[1.0, 6.0], [6.0, 1.0], [7.0, 7.0]]), ids).tolist() == [0, 1, -1]
    tie = np.array([[5.0, 4.0], [4.0, 5.0], [9.0, 9.0]])  # fresh 4 = kept 5 - margin: kept
    assert keeper.step(1.0, tie, ids).tolist() == [0, 1, -1]
    assert keeper.step(2.0, np.array([[9.0, 2.0], [2.0, 9.0], [9.0, 9.0]]), ids).tolist() == [1, 0, -1]
    assert keeper.step(3.0, np.array([[9.0], [9.0], [1.0]]), np.array([1])).tolist() == [-1, -1, 0]
    keeper.release(4.0, 1)
    assert keeper.current == {}
    keeper.step(5.0, np.array([[1.0], [2.0], [3.0]]), np.array([0]))
    keeper.step(6.0, np.array([[1.0], [2.0], [3.0]]), np.array([7]))
    assert [(e.t, e.pursuer, e.old_track, e.new_track, e.reason) for e in keeper.log] == [
        (0.0, 0, -1, 0, "new"), (0.0, 1, -1, 1, "new"),
        (2.0, 0, 0, 1, "improved"), (2.0, 1, 1, 0, "improved"),
        (3.0, 0, 1, -1, "dropped"), (3.0, 1, 0, -1, "lost"), (3.0, 2, -1, 1, "new"),
        (4.0, 2, 1, -1, "captured"),
        (5.0, 0, -1, 0, "new"), (6.0, 0, 0, 7, "lost")]
    assert keeper.reassignments == 3


def test_release_frees_only_the_pursuers_of_that_track():
    keeper = AssignmentKeeper(bottleneck, margin=None)
    keeper.step(0.0, np.array([[1.0, 5.0], [5.0, 1.0]]), np.array([0, 3]))
    keeper.release(1.0, 0)
    assert keeper.current == {1: 3} and keeper.log[-1] == Reassignment(1.0, 0, 0, -1, "captured")
    keeper.release(1.5, 4)  # no pursuer on it
    assert keeper.current == {1: 3} and len(keeper.log) == 3


def test_more_tracks_than_pursuers_keep_their_repair():
    """(2, 3) matrices: the repaired assignment keeps the live pair and fills from the open columns."""
    keeper = AssignmentKeeper(bottleneck, margin=5.0)
    keeper.step(0.0, np.array([[1.0, 4.0, 8.0], [4.0, 8.0, 1.0]]), np.array([0, 1, 2]))
    assert keeper.current == {0: 0, 1: 2}
    assert keeper.step(1.0, np.array([[3.0, 2.0, 8.0], [8.0, 8.0, 6.0]]), np.array([0, 1, 2])).tolist() == [0, 2]
    assert keeper.step(2.0, np.array([[3.0, 2.0], [8.0, 1.0]]), np.array([0, 1])).tolist() == [0, 1]
    assert keeper.log[-1] == Reassignment(2.0, 1, 2, 1, "lost")


def test_a_pursuer_numbered_past_the_track_count_keeps_its_live_track():
    """Three pursuers, two tracks: pursuer 2 holds track 11 and keeps it while the fresh solution
    (pursuer 1 on it, 2 s against 3 s) does not beat the margin (killed mutant: the live pairs
    filtered by ``i < number of tracks``, which drops pursuer 2's and re-solves its track)."""
    ids = np.array([10, 11])
    keeper = AssignmentKeeper(bottleneck, margin=5.0)
    assert keeper.step(0.0, np.array([[1.0, 9.0], [9.0, 9.0], [9.0, 1.0]]), ids).tolist() == [0, -1, 1]
    assert keeper.step(1.0, np.array([[1.0, 9.0], [9.0, 2.0], [9.0, 3.0]]), ids).tolist() == [0, -1, 1]
    assert keeper.current == {0: 10, 2: 11} and len(keeper.log) == 2


def flip_flop_scene(margin: float | None, scans: int = 20) -> tuple[AssignmentKeeper, list[float]]:
    """Two pursuers flying abreast at 5 m/s (0.8 m apart sideways, one 1 m behind; the near misses of
    stop 13 were between pursuers at 4-5 m/s) towards two resting evaders 4 m apart across their
    path, tracked to 1 m each scan: the two pairings end the last capture nearly alike, so the
    tracking noise decides between them scan by scan. Each scan is assigned by ``bottleneck-min-sum`` through an
    :class:`AssignmentKeeper` of ``margin``; returns the keeper and, per scan, how far the chosen
    assignment's last capture is behind the brute-force bottleneck optimum [s]."""
    rng = np.random.default_rng(0)
    keeper = AssignmentKeeper(partial(bottleneck, tie_break="min-sum"), margin=margin)
    ids, behind = np.array([10, 11]), []
    for scan in range(scans):
        t = 0.5 * scan
        pursuers = np.array([[5 * t, 0.4, 5.0, 0.0], [5 * t - 1.0, -0.4, 5.0, 0.0]])
        evaders = np.array([[40.0, 2.0, 0.0, 0.0], [40.0, -2.0, 0.0, 0.0]])
        evaders[:, :2] += rng.normal(0.0, 1.0, (2, 2))
        cost = time_to_capture_matrix(pursuers, evaders, np.zeros(2), t, 2.0)
        assignment = keeper.step(t, cost, ids)
        behind.append(cost[np.arange(2), assignment].max() - brute_force(cost)["max"])
    return keeper, behind


def test_hysteresis_stops_the_flip_flop_of_two_fast_pursuers_within_the_margin_of_the_optimum():
    """Re-solved every scan, the scene's two pursuers swap evaders at 6 of 20 scans, 12 reassignments (the flip-flop behind
    every near miss found at stop 13: neither keeps its plan, and both are searched for again at speed),
    and so they do under a margin of 0 (the last capture itself changes hands); with a margin of 1 s they
    never swap, and each scan's assignment ends its last capture at most the margin after the
    brute-force bottleneck optimum (at the optimum without the margin). Fails if the margin is ignored
    (12 swaps) or compared the wrong way round."""
    fresh, behind = flip_flop_scene(None)
    assert fresh.reassignments >= 10 and max(behind) <= 1e-9
    assert flip_flop_scene(0.0)[0].reassignments >= 10
    kept, behind = flip_flop_scene(1.0)
    assert kept.reassignments == 0 and max(behind) <= 1.0 + 1e-9


@pytest.mark.parametrize("margin", [0.0, 0.5, 2.0])
def test_a_kept_assignment_is_never_more_than_the_margin_behind_the_bottleneck_optimum(margin):
    """Random (P, E) time matrices, 2-4 pursuers and 1-4 tracks whose ids come and go, 30 scans each:
    whatever the keeper keeps, its last capture is at most ``margin`` after the brute-force bottleneck
    optimum of that scan, a live pair stays unless the keeper switched (``improved``, ``dropped``), and it switches
    only when the fresh assignment gains more than the margin over the kept one."""
    rng = np.random.default_rng(3)
    for _ in range(20):
        keeper = AssignmentKeeper(partial(bottleneck, tie_break="min-sum"), margin=margin)
        n_p = int(rng.integers(2, 5))
        for scan in range(30):
            ids = np.sort(rng.choice(6, int(rng.integers(1, 5)), replace=False))
            cost = rng.uniform(1.0, 10.0, (n_p, len(ids)))
            before = dict(keeper.current)
            repaired = keeper._repaired(cost, ids)
            assignment = keeper.step(float(scan), cost, ids)
            chosen = np.flatnonzero(assignment >= 0)
            optimum = brute_force(cost)["max"]
            assert len(chosen) == min(n_p, len(ids))
            assert cost[chosen, assignment[chosen]].max() <= optimum + margin + 1e-9
            switched = [e for e in keeper.log if e.t == scan and e.reason in ("improved", "dropped")]
            live = {i: track for i, track in before.items() if track in ids}
            if switched:
                assert cost[chosen, assignment[chosen]].max() < bottleneck_value(cost, *repaired) - margin
            else:
                assert all(keeper.current.get(i) == track for i, track in live.items())
