"""The simultaneous planner: joint search over 2-3 pursuers, refused beyond MAX_JOINT."""

import itertools

import numpy as np
import pytest

from pegsn import config as configuration
from pegsn.errors import PegsnError
from pegsn.planning import SimultaneousPlanner, make_planner
from pegsn.planning.sequential import segment_separation
from pegsn.planning.lattice import MAX_JOINT
from pegsn.tracking.base import Track

CONFIG = configuration.load(overrides=["planning.method=simultaneous"])


def at_rest(goals):
    return [Track(track_id=j, state=np.r_[g, 0.0, 0.0], covariance=np.eye(4), t=0.0, age=1) for j, g in enumerate(goals)]


def test_three_way_crossing_keeps_the_clearance_pairwise():
    angle = 2 * np.pi * np.arange(3) / 3
    unit = np.column_stack([np.cos(angle), np.sin(angle)])
    pursuers = np.hstack([50 + 20 * unit, np.zeros((3, 2))])
    planner = make_planner(CONFIG)
    assert isinstance(planner, SimultaneousPlanner)
    refs = planner.plan(0.0, pursuers, at_rest(50 - 20 * unit), np.arange(3))
    for a, b in itertools.combinations(range(3), 2):
        assert segment_separation(refs.trajectory[a, :, :2], refs.trajectory[b, :, :2]) >= 1.5 - 1e-9


def test_more_pursuers_than_the_joint_search_can_take_is_refused():
    n = MAX_JOINT + 1
    pursuers = np.column_stack([np.arange(n) * 10.0, np.zeros((n, 3))])
    with pytest.raises(PegsnError, match="planning.method"):
        make_planner(CONFIG).plan(0.0, pursuers, at_rest(pursuers[:, :2] + 5), np.arange(n))


def test_two_resting_pursuers_close_together_do_not_count_as_a_conflict():
    """Unassigned pursuers cannot be moved by the search: their closeness must not stop the
    assigned pursuer from taking its plain minimum-time feedback."""
    from pegsn.planning.simultaneous import joint_conflict

    still = np.zeros((3, 5, 4))
    still[1, :, 0] = 0.2  # pursuers 0 and 1 rest 0.2 m apart
    still[2, :, 0] = 50.0 + np.arange(5.0)  # pursuer 2 flies far away
    assert joint_conflict(still, 1.0, np.array([2])) is None
    assert joint_conflict(still, 1.0, np.array([0, 1, 2])) == 0
