"""The scene of TAC's online example (:mod:`pegsn.experiments.tac_online`) against its parameters."""

import numpy as np

from pegsn.experiments import tac_online as tac

DEFAULT = tac.TacScene()


def test_the_scene_has_the_examples_rates():
    """Over 5 scenes (500 scans): births 3.8 per scan (Poisson: sd of the mean 0.04, so within 0.2
    is 5 sd), 30 false alarms per scan (sd 0.11: within 0.6), and a living target detected with
    probability 0.7 (each target's reports against its scans alive, binomial: within 0.02)."""
    births, alarms, seen, alive = [], [], 0, 0
    for seed in range(5):
        pos, scans, label, born = tac.scene(np.random.default_rng(seed))
        births.append(born / tac.SCANS)
        alarms.append(np.sum(label < 0) / tac.SCANS)
        for target in range(born):
            t = scans[label == target]
            if len(t) >= 2:  # its life spans its first to its last detection, both counted out
                seen += len(t) - 2
                alive += t.max() - t.min() - 1
        assert np.all((pos >= -5 * DEFAULT.r_std) & (pos <= tac.SIZE + 5 * DEFAULT.r_std))
        assert np.all(np.diff(scans) >= 0)
    assert abs(np.mean(births) - DEFAULT.births) < 0.2
    assert abs(np.mean(alarms) - tac.FALSE_ALARMS) < 0.6
    assert abs(seen / alive - tac.P_D) < 0.02


def test_links_are_consecutive_reports_of_a_group():
    assert tac.links([[1, 4, 7], [2, 3]]) == {(1, 4), (4, 7), (2, 3)}


def test_the_scenes_truth_holds_its_reports_and_how_each_target_ended():
    """``scene_with_truth`` gives ``scene``'s reports; each target report lies within 5 r of its
    target's state at its scan (a state is finite exactly from the target's birth to its last
    scan); ``data_end`` is the targets alive at the last scan; and of the steps that stayed in the
    region, a share p_z = 0.05 ended by chance (over 5 scenes about 30,000 steps: sd 0.0013, so
    within 0.0065 is 5 sd; labelling the two causes the other way round misses by 0.03)."""
    ended_by_chance, steps_inside = 0, 0
    for seed in range(5):
        pos, scans, label, born = tac.scene(np.random.default_rng(seed))
        pos2, scans2, label2, born2, truth = tac.scene_with_truth(np.random.default_rng(seed))
        assert np.array_equal(pos, pos2) and np.array_equal(scans, scans2) and np.array_equal(label, label2)
        assert born == born2 and truth.states.shape == (born, tac.SCANS, 4)
        seen = label >= 0
        err = pos[seen] - truth.states[label[seen], scans[seen], :2]
        assert np.all(np.abs(err) < 5 * DEFAULT.r_std)
        alive = np.isfinite(truth.states[..., 0])
        first = alive.argmax(axis=1)
        assert np.array_equal(alive.sum(axis=1), truth.last - first + 1)
        assert np.array_equal(truth.end == "data_end", truth.last == tac.SCANS - 1)
        steps = truth.last - first + (truth.end != "data_end")  # the moves judged within the data
        ended_by_chance += np.sum(truth.end == "p_z")
        steps_inside += steps.sum() - np.sum(truth.end == "region")
    assert abs(ended_by_chance / steps_inside - DEFAULT.p_z) < 0.0065
