"""The command link: loss and delay of reference messages, and what each pursuer keeps flying."""

import numpy as np
import pytest

from pegsn import config
from pegsn.planning.base import References, sample_trajectory
from pegsn.sim import run
from pegsn.sim.link import CommandLink
from pegsn.sim.result import CLOCKS


def _refs(value: float, t: float, n: int = 3) -> References:
    return References(target=np.full((n, 4), value), t0=np.full(n, t), track_id=np.full(n, int(value)))


def test_ideal_link_passes_references_through():
    link = CommandLink(held=_refs(0, 0), p_loss=0.0, delay_s=0.0, rng=np.random.default_rng(0))
    sent = _refs(1, 1)
    link.send(1.0, sent)
    assert link.receive(1.0) is sent


def test_delayed_messages_arrive_late_and_the_newest_wins():
    link = CommandLink(held=_refs(0, 0), p_loss=0.0, delay_s=2.5, rng=np.random.default_rng(0))
    link.send(1.0, _refs(1, 1))
    link.send(2.0, _refs(2, 2))
    assert link.receive(3.0).track_id.tolist() == [0, 0, 0]
    assert link.receive(3.5).track_id.tolist() == [1, 1, 1]
    assert link.receive(10.0).track_id.tolist() == [2, 2, 2]


def test_loss_rate_matches_p_loss():
    n, p = 20000, 0.3
    link = CommandLink(held=_refs(0, 0, n), p_loss=p, delay_s=0.0 + 1e-3, rng=np.random.default_rng(1))
    link.send(0.0, _refs(1, 0, n))
    received = np.mean(link.receive(1.0).track_id == 1)
    assert abs(received - (1 - p)) < 5 * np.sqrt(p * (1 - p) / n)


def test_hold_brings_one_pursuer_to_rest_where_it_is():
    link = CommandLink(held=_refs(1, 0), p_loss=0.0, delay_s=0.0, rng=np.random.default_rng(0))
    link.hold(1, np.array([5.0, 6.0, 0.3, 0.1]), 2.0)
    np.testing.assert_array_equal(link.held.target[1], [5.0, 6.0, 0.0, 0.0])
    assert link.held.track_id.tolist() == [1, -1, 1] and link.held.t0[1] == 2.0


def test_a_plan_is_read_linearly_between_samples_and_at_constant_velocity_past_its_end():
    path = np.array([[[0.0, 0, 1, 0], [1.0, 0, 1, 0], [2.0, 0, 1, 0]]])
    got = sample_trajectory(path, np.array([0.0, 1.0, 2.0]), np.array([-1.0, 0.5, 3.0]))[0]
    np.testing.assert_allclose(got[:, 0], [0.0, 0.5, 3.0])


LINK_GAME = ["evaders.count=2", "pursuers.count=2", "sim.duration_s=120"]


def _game(*extra: str, seed: int = 1) -> dict:
    result = run(config.load(overrides=LINK_GAME + list(extra), seed=seed))
    summary = result.summary()
    for clock in CLOCKS:
        summary.pop(clock)
    return {"result": result, "summary": summary}


def test_a_delayed_link_slows_the_game():
    """With references 3 s late the pursuers start moving 3 s later, and the last capture comes
    later (seed 0: 44.2 s against 26.7 s; measured at aefc1af over seeds 0-7, later at 7 of 8, or
    never within the 120 s at seed 2; seed 1, this test's seed before, is the exception, 53.3 s
    against 54.3 s). Fails against a link that ignores ``delay_s`` (checked): the pursuers then
    move in the first scans."""
    ideal, late = _game(seed=0), _game("link.delay_s=3", seed=0)
    first_move = {}
    for name, game in (("ideal", ideal), ("late", late)):
        history = game["result"].history
        moved = np.abs(history.pursuer_position - history.pursuer_position[0]).max(axis=(1, 2)) > 0
        first_move[name] = history.t[np.argmax(moved)]
    assert first_move["late"] - first_move["ideal"] == pytest.approx(3.0)
    assert late["summary"]["time_to_capture_all"] > ideal["summary"]["time_to_capture_all"]


def test_a_lossy_link_changes_the_flight_not_the_world_and_the_game_still_runs():
    """Half the references lost: the evaders' paths are those of the ideal link (common random
    numbers), the pursuers' are not. It does not reliably slow the game: over seeds 0-5 the paired
    difference in the last capture ranges from -20.1 s to +10.7 s (mean +0.1 s), because a pursuer
    that keeps its old reference sometimes avoids a reassignment. Fails against a link that ignores
    ``p_loss`` (checked: the summaries are then equal)."""
    ideal, lossy = _game(), _game("link.p_loss=0.5")
    np.testing.assert_array_equal(ideal["result"].history.evader_position[:5],
                                  lossy["result"].history.evader_position[:5])
    scans = min(len(ideal["result"].history.t), len(lossy["result"].history.t))
    assert not np.array_equal(ideal["result"].history.pursuer_position[:scans],
                              lossy["result"].history.pursuer_position[:scans])
    assert lossy["summary"] != ideal["summary"] and lossy["summary"]["captured"] == 2


def test_a_reference_sent_before_a_capture_does_not_undo_the_hold():
    link = CommandLink(held=_refs(1, 0), p_loss=0.0, delay_s=0.5, rng=np.random.default_rng(0))
    link.send(0.0, _refs(7, 0))
    link.hold(1, np.array([5.0, 6.0, 0.0, 0.0]), 0.3)
    assert link.receive(0.6).track_id.tolist() == [7, -1, 7]


def test_a_held_pursuer_has_no_plan_and_the_others_keep_theirs():
    """After a capture the pursuer's row of the plans is NaN (its follower makes its own reference, to
    rest where it is), the others' rows are untouched; fails against the old row that sat still at the
    target (a follower flying it would take it for a plan)."""
    times = np.arange(5.0)
    plans = np.stack([np.column_stack([times + i, np.zeros(5), np.ones(5), np.zeros(5)]) for i in range(3)])
    sent = References(target=plans[:, 0], t0=np.zeros(3), track_id=np.array([1, 2, 3]), trajectory=plans,
                      trajectory_t=times)
    link = CommandLink(held=sent, p_loss=0.0, delay_s=0.0, rng=np.random.default_rng(0))
    link.hold(1, np.array([5.0, 6.0, 0.3, 0.1]), 2.0)
    assert np.isnan(link.held.trajectory[1]).all()
    np.testing.assert_array_equal(link.held.trajectory[[0, 2]], plans[[0, 2]])
