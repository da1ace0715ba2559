"""A game's result: the history's positions between scans and its final instant."""

from dataclasses import replace

import numpy as np
import pytest

from pegsn.sim.result import History


def _history(t, pursuer_position):
    s, p = pursuer_position.shape[:2]
    empty = np.zeros((0,))
    return History(t=np.asarray(t, dtype=float), evader_position=np.full((s, 0, 2), np.nan),
                   pursuer_position=pursuer_position, assignment=np.full((s, p), -1),
                   reference_position=pursuer_position, track_scan=empty.astype(int), track_id=empty.astype(int),
                   track_state=np.zeros((0, 4)), track_covariance=np.zeros((0, 2, 2)), report_t=empty,
                   report_position=np.zeros((0, 2)), report_false=empty.astype(bool), gospa=np.zeros(s))


def test_a_position_between_scans_is_interpolated_and_held_at_the_ends():
    positions = np.array([[[0.0, 0.0], [5.0, 5.0]], [[10.0, -2.0], [5.0, 5.0]]])  # (S=2, P=2, 2)
    history = _history([0.0, 2.0], positions)
    assert history.pursuer_position_at(0.5, 0) == pytest.approx([2.5, -0.5])
    assert history.pursuer_position_at(2.0, 0) == pytest.approx([10.0, -2.0])
    assert history.pursuer_position_at(9.0, 0) == pytest.approx([10.0, -2.0])
    assert history.pursuer_position_at(1.3, 1) == pytest.approx([5.0, 5.0])


def test_with_end_appends_the_games_last_instant_with_the_last_scans_tracks():
    positions = np.array([[[0.0, 0.0]], [[10.0, -2.0]]])  # (S=2, P=1, 2)
    history = replace(_history([0.0, 1.0], positions), track_scan=np.array([0, 1]), track_id=np.array([7, 7]),
                      track_state=np.array([[0.0, 0.0, 1.0, 2.0], [1.0, 2.0, 1.0, 2.0]]),
                      track_covariance=np.zeros((2, 2, 2)), end_t=1.5,
                      end_evader_position=np.zeros((0, 2)), end_pursuer_position=np.array([[12.0, -3.0]]))
    ended = history.with_end()
    assert ended.t.tolist() == [0.0, 1.0, 1.5] and ended.end_t is None
    assert ended.pursuer_position[-1].tolist() == [[12.0, -3.0]]
    assert ended.track_scan.tolist() == [0, 1, 2] and ended.track_state[-1].tolist() == [1.5, 3.0, 1.0, 2.0]
    assert ended.with_end() is ended
    assert replace(history, end_t=1.0).with_end().t.tolist() == [0.0, 1.0]  # ended on a scan: nothing added
