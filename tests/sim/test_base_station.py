"""The base station: tracks -> time-to-capture -> assignment -> references, and retirement."""

import numpy as np

from pegsn.assignment import bottleneck, greedy
from pegsn.network.base import Reports
from pegsn.planning import NoPlanner
from pegsn.sim.base_station import BaseStation
from pegsn.tracking.base import Track


class FixedTracker:
    """A fake tracker that always returns the same tracks."""

    def __init__(self, tracks):
        self.tracks = tracks

    def update(self, t, reports):
        return self.tracks

    def diagnostics(self):
        return {"dropped_reports": 0}


def _tracks(positions):
    return [Track(track_id=10 + j, state=np.array([x, y, 0.0, 0.0]), covariance=np.eye(4), t=0.0, age=5)
            for j, (x, y) in enumerate(positions)]


def test_bottleneck_and_greedy_differ_as_in_section_v_b():
    """Pursuer 0 is nearest to both evaders; greedy sends it to the nearer one and leaves the far
    evader to pursuer 1, bottleneck sends pursuer 0 to the far evader."""
    pursuers = np.array([[0.0, 0, 0, 0], [-30.0, 0, 0, 0]])
    tracks = _tracks([(10.0, 0.0), (40.0, 0.0)])
    picks = {}
    for name, assigner in (("greedy", greedy), ("bottleneck", bottleneck)):
        station = BaseStation(tracker=FixedTracker(tracks), assigner=assigner, planner=NoPlanner(), u_max=0.2, retire_s=5.0)
        picks[name] = station.update(1.0, Reports.empty(), pursuers).track_id.tolist()
    assert picks == {"greedy": [10, 11], "bottleneck": [11, 10]}


def test_a_collected_track_is_retired():
    pursuers = np.array([[0.0, 0, 0, 0]])
    station = BaseStation(tracker=FixedTracker(_tracks([(5.0, 0.0), (50.0, 0.0)])), assigner=bottleneck,
                          planner=NoPlanner(), u_max=0.2, retire_s=5.0)
    assert station.update(0.0, Reports.empty(), pursuers).track_id.tolist() == [10]
    station.retire(10, 1.0)
    assert station.update(2.0, Reports.empty(), pursuers).track_id.tolist() == [11]
    # the fake tracker keeps reporting track 10: once its retirement ends, it is chased again
    assert station.update(6.5, Reports.empty(), pursuers).track_id.tolist() == [10]


def test_surplus_policies_and_reassignment_log():
    """Three pursuers, one track: ``hold`` leaves two idle, ``double`` sends the nearest spare
    after it as back-ups, ``standby`` sends the spares to stand-by points at rest."""
    pursuers = np.array([[0.0, 0, 0, 0], [30.0, 0, 0, 0], [60.0, 0, 0, 0]])
    tracks = _tracks([(40.0, 0.0)])
    sent = {}
    for surplus in ("hold", "double", "standby"):
        station = BaseStation(tracker=FixedTracker(tracks), assigner=bottleneck, planner=NoPlanner(), u_max=0.2,
                              retire_s=5.0, surplus=surplus, region=(100.0, 100.0))
        sent[surplus] = station.update(0.0, Reports.empty(), pursuers)
        assert [entry.reason for entry in station.keeper.log] == ["new"]
    assert sent["hold"].track_id.tolist() == [-1, 10, -1]
    assert sent["double"].track_id.tolist() == [10, 10, 10]
    standby = sent["standby"]
    assert standby.track_id.tolist() == [-1, 10, -1]
    assert np.all(standby.target[[0, 2], 2:] == 0) and not np.allclose(standby.target[[0, 2], :2], pursuers[[0, 2], :2])


def test_shortage_nearest_chases_only_the_nearest_and_a_passed_over_track_is_not_lost():
    """One pursuer, two tracks, hysteresis on: when the other track becomes the nearer one the
    ``nearest`` policy moves the pursuer onto it, and the log calls that a reassignment off a
    live track (``improved``), not a lost track."""
    pursuers = np.array([[0.0, 0, 0, 0]])
    tracker = FixedTracker(_tracks([(10.0, 0.0), (40.0, 0.0)]))
    station = BaseStation(tracker=tracker, assigner=bottleneck, planner=NoPlanner(), u_max=0.2, retire_s=5.0,
                          shortage="nearest", hysteresis_s=5.0)
    assert station.update(0.0, Reports.empty(), pursuers).track_id.tolist() == [10]
    tracker.tracks = _tracks([(60.0, 0.0), (40.0, 0.0)])
    assert station.update(1.0, Reports.empty(), pursuers).track_id.tolist() == [11]
    assert [(entry.old_track, entry.new_track, entry.reason) for entry in station.keeper.log] == [
        (-1, 10, "new"), (10, 11, "improved")]
    assert station.keeper.reassignments == 1


def test_stand_by_pursuers_are_planned_to_their_stand_by_points():
    """With ``surplus = "standby"`` the sequential planner plans the spares' flights to their stand-by
    points (so the others avoid where they really go), not a hold where they are."""
    from pegsn import config as configuration
    from pegsn.planning import make_planner

    pursuers = np.array([[0.0, 0, 0, 0], [30.0, 0, 0, 0], [60.0, 0, 0, 0]])
    station = BaseStation(tracker=FixedTracker(_tracks([(40.0, 0.0)])), assigner=bottleneck,
                          planner=make_planner(configuration.build()), u_max=0.2, retire_s=5.0, surplus="standby",
                          region=(100.0, 100.0))
    refs = station.update(0.0, Reports.empty(), pursuers)
    spares = refs.track_id < 0
    assert spares.sum() == 2 and refs.trajectory is not None
    end = refs.trajectory[spares, -1]
    np.testing.assert_allclose(end[:, :2], refs.target[spares, :2], atol=0.5)
    np.testing.assert_allclose(end[:, 2:], 0.0, atol=0.1)
    assert np.all(np.linalg.norm(end[:, :2] - pursuers[spares, :2], axis=1) > 10)
