"""The scene of TAC's online example (:mod:`pegsn.experiments.tac_online`) against its parameters.

Each statistic is checked within 5 standard deviations of its sample mean, the sd from the
formula and the sample's size, over 5 scenes at fixed seeds, on our scene and on ``OTHER`` (every
dynamics value changed, so that a value read from the wrong field or a default left in the code
fails). Mutants of the scene, each failing here: its motion drawn with ``r_std`` for ``q_std``
(both scenes' noise test); each of births, p_z, r and speed_std at our value whatever the field
(the "other" scene's tests); the fixed speed's direction on a half circle; the speed range
ignored."""

import numpy as np
import pytest

from pegsn.experiments import tac_online as tac

DEFAULT = tac.TacScene()
OTHER = tac.TacScene(births=6.0, p_z=0.1, speed_std=2.0, q_std=0.3, r_std=1.0)
SCENES = pytest.mark.parametrize("dynamics", [DEFAULT, OTHER], ids=["ours", "other"])


def within(value: float, expected: float, sd: float) -> bool:
    return abs(value - expected) < 5 * sd


@SCENES
def test_the_scene_has_its_rates(dynamics):
    """Over 5 scenes (500 scans): the births per scan (Poisson: sd of the mean sqrt(births / 500);
    0.04 for ours), 30 false alarms per scan (sd 0.24), and a living target detected with
    probability 0.7 (each target's reports against its scans alive, binomial)."""
    births, alarms, seen, alive = [], [], 0, 0
    for seed in range(5):
        pos, scans, label, born = tac.scene(np.random.default_rng(seed), dynamics)
        births.append(born / tac.SCANS)
        alarms.append(np.sum(label < 0) / tac.SCANS)
        for target in range(born):
            t = scans[label == target]
            if len(t) >= 2:  # its life spans its first to its last detection, both counted out
                seen += len(t) - 2
                alive += t.max() - t.min() - 1
        assert np.all((pos >= -5 * dynamics.r_std) & (pos <= tac.SIZE + 5 * dynamics.r_std))
        assert np.all(np.diff(scans) >= 0)
    n = 5 * tac.SCANS
    assert within(np.mean(births), dynamics.births, np.sqrt(dynamics.births / n))
    assert within(np.mean(alarms), tac.FALSE_ALARMS, np.sqrt(tac.FALSE_ALARMS / n))
    assert within(seen / alive, tac.P_D, np.sqrt(tac.P_D * (1 - tac.P_D) / alive))


def test_links_are_consecutive_reports_of_a_group():
    assert tac.links([[1, 4, 7], [2, 3]]) == {(1, 4), (4, 7), (2, 3)}


@SCENES
def test_the_scenes_truth_holds_its_reports_and_how_each_target_ended(dynamics):
    """``scene_with_truth`` gives ``scene``'s reports; each target report lies within 5 r of its
    target's state at its scan (a state is finite exactly from the target's birth to its last
    scan); ``data_end`` is the targets alive at the last scan; and of the steps that stayed in the
    region, a share p_z ended by chance (binomial; for ours about 30,000 steps: sd 0.0013;
    labelling the two causes the other way round misses by 0.03)."""
    ended_by_chance, steps_inside = 0, 0
    for seed in range(5):
        pos, scans, label, born = tac.scene(np.random.default_rng(seed), dynamics)
        pos2, scans2, label2, born2, truth = tac.scene_with_truth(np.random.default_rng(seed), dynamics)
        assert np.array_equal(pos, pos2) and np.array_equal(scans, scans2) and np.array_equal(label, label2)
        assert born == born2 and truth.states.shape == (born, tac.SCANS, 4)
        seen = label >= 0
        err = pos[seen] - truth.states[label[seen], scans[seen], :2]
        assert np.all(np.abs(err) < 5 * dynamics.r_std)
        alive = np.isfinite(truth.states[..., 0])
        first = alive.argmax(axis=1)
        assert np.array_equal(alive.sum(axis=1), truth.last - first + 1)
        assert np.array_equal(truth.end == "data_end", truth.last == tac.SCANS - 1)
        assert not np.any(truth.end == "speed")  # no speed range
        steps = truth.last - first + (truth.end != "data_end")  # the moves judged within the data
        ended_by_chance += np.sum(truth.end == "p_z")
        steps_inside += steps.sum() - np.sum(truth.end == "region")
    p = dynamics.p_z
    assert within(ended_by_chance / steps_inside, p, np.sqrt(p * (1 - p) / steps_inside))


def steps_of(truth: tac.TargetTruth) -> tuple[np.ndarray, np.ndarray]:
    """(n, 4) states and (n, 4) the states one scan later, over every step a target lived through."""
    now, later = truth.states[:, :-1].reshape(-1, 4), truth.states[:, 1:].reshape(-1, 4)
    both = np.isfinite(now[:, 0]) & np.isfinite(later[:, 0])
    return now[both], later[both]


@SCENES
def test_the_scenes_noises_and_initial_velocity_have_their_stds(dynamics):
    """Per axis, over 5 scenes: the report errors have variance r^2, a step's velocity change
    (model (22): the noise w ~ N(0, q^2) itself) q^2, its position change less the velocity w / 2,
    and a new target's velocity speed_std^2, each as a sample variance of n draws (sd of the ratio
    to the variance sqrt(2 / n)); position and velocity noise are the same draw: x' - x - v = dv / 2."""
    errors, dv, births = [], [], []
    for seed in range(5):
        pos, scans, label, born, truth = tac.scene_with_truth(np.random.default_rng(seed), dynamics)
        seen = label >= 0
        errors.append((pos[seen] - truth.states[label[seen], scans[seen], :2]).ravel())
        now, later = steps_of(truth)
        dv.append((later[:, 2:] - now[:, 2:]).ravel())
        np.testing.assert_allclose(later[:, :2] - now[:, :2] - now[:, 2:], (later[:, 2:] - now[:, 2:]) / 2,
                                   atol=1e-9)
        alive = np.isfinite(truth.states[..., 0])
        births.append(truth.states[np.arange(born), alive.argmax(axis=1), 2:].ravel())
    for draws, std in ((errors, dynamics.r_std), (dv, dynamics.q_std), (births, dynamics.speed_std)):
        x = np.concatenate(draws)
        assert within(np.mean(x**2) / std**2, 1.0, np.sqrt(2 / len(x)))


def test_a_fixed_speed_in_a_random_direction_and_a_speed_range():
    """With ``speed``, every new target moves at that speed, in a direction uniform on the circle
    (the mean of cos and of sin of n angles: sd sqrt(1 / (2 n))); with ``speed_range``, no living
    target's speed lies outside it, and targets end by it (1,270 of 1,863 at these seeds: a speed
    walking by q = 0.3 a scan from 2 m/s leaves (1.5, 2.5) long before p_z = 0.05 ends it)."""
    dynamics = tac.TacScene(speed=2.0, speed_range=(1.5, 2.5), q_std=0.3)
    assert dynamics.v0_std == pytest.approx(2.0 / np.sqrt(2.0))
    angles, speeds, by_speed = [], [], 0
    for seed in range(5):
        _, _, _, born, truth = tac.scene_with_truth(np.random.default_rng(seed), dynamics)
        alive = np.isfinite(truth.states[..., 0])
        v0 = truth.states[np.arange(born), alive.argmax(axis=1), 2:]
        np.testing.assert_allclose(np.linalg.norm(v0, axis=1), 2.0)
        angles.append(np.arctan2(v0[:, 1], v0[:, 0]))
        speeds.append(np.linalg.norm(truth.states[alive][:, 2:], axis=1))
        by_speed += np.sum(truth.end == "speed")
    theta = np.concatenate(angles)
    for c in (np.cos(theta), np.sin(theta)):
        assert within(np.mean(c), 0.0, np.sqrt(1 / (2 * len(theta))))
    assert np.all((np.concatenate(speeds) >= 1.5) & (np.concatenate(speeds) <= 2.5))
    assert by_speed > 100


def test_the_trackers_model_is_the_scenes():
    """The tracker assumes the scene's own values; v_bar is 3 velocity stds and 4 r (5 m/s for
    ours), or the top of the speed range if lower."""
    m = tac.model(OTHER)
    assert (m.q_std, m.r_std, m.v0_std, m.p_z) == (0.3, 1.0, 2.0, 0.1)
    assert m.birth_density == pytest.approx(6.0 / tac.SIZE**2)
    assert tac.model(DEFAULT).v_bar == 5.0 and m.v_bar == 10.0
    assert tac.model(tac.TacScene(speed=3.0, speed_range=(1.0, 5.0), r_std=0.3)).v_bar == pytest.approx(6.2)


@pytest.mark.parametrize("field, value", [("p_z", 0.0), ("p_z", 1.0), ("r_std", 0.0), ("births", -1.0),
                                          ("speed", 0.0), ("speed_range", (2.0, 1.0))])
def test_dynamics_out_of_range_are_refused_naming_the_field(field, value):
    with pytest.raises(ValueError, match=field):
        tac.TacScene(**{field: value})
