"""The encircle planner: the chaser is sent the track, the blockers the ring's slots at rest."""

import numpy as np
import pytest

from pegsn.planning.encircle import EncirclePlanner, ring_slots
from pegsn.tracking.base import Track


def test_ring_slots_are_evenly_spaced_around_the_evader_from_the_chaser():
    slots = ring_slots(np.array([0.0, 0.0]), np.array([-20.0, 0.0]), 4, 10.0)
    assert slots == pytest.approx(np.array([[0.0, -10.0], [10.0, 0.0], [0.0, 10.0]]), abs=1e-12)


def test_a_group_gets_a_chaser_and_blockers():
    track = Track(track_id=7, state=np.array([50.0, 50.0, 1.0, 0.0]), covariance=np.eye(4), t=0.0, age=5)
    pursuers = np.array([[30.0, 50.0, 0, 0], [50.0, 20.0, 0, 0], [50.0, 80.0, 0, 0], [0.0, 0.0, 0, 0]])
    planner = EncirclePlanner(u_max=0.5, ring_m=30.0)
    refs = planner.plan(0.0, pursuers, [track], np.array([0, 0, 0, -1]))
    assert refs.track_id.tolist() == [7, 7, 7, -1]
    assert refs.target[0] == pytest.approx(track.state)  # the nearest is the chaser
    # radius 20 (the chaser's distance), slots at 120 and 240 degrees from the chaser's bearing
    expected = 50.0 + 20.0 * np.array([[np.cos(a), np.sin(a)] for a in (np.pi + 2 * np.pi / 3, np.pi + 4 * np.pi / 3)])
    blockers = refs.target[1:3, :2]
    assert sorted(map(tuple, blockers.round(9))) == sorted(map(tuple, expected.round(9)))
    assert np.all(refs.target[1:3, 2:] == 0.0)
    assert refs.target[3] == pytest.approx([0.0, 0.0, 0.0, 0.0])
