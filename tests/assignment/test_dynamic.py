"""Dynamic reassignment: hysteresis keeps an assignment unless beaten by the margin; every change
is logged with its reason."""

import numpy as np

from pegsn.assignment import bottleneck
from pegsn.assignment.dynamic import AssignmentKeeper, Reassignment, total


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
