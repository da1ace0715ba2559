"""On-board sensing against its formula: detection counts, noise, false alarms, the link's loss.

Mutants this module was shown to catch (each run once by hand, each failed here): the disc's
test written ``<`` instead of ``<=`` (the on-the-rim target), ``p_d`` applied twice, false alarms
drawn with ``radius = R_o * u`` instead of ``R_o * sqrt(u)`` (not uniform over the disc), and the
link's loss drawn per report instead of per pursuer's scan.
"""

import numpy as np
import pytest

from pegsn import config as configuration
from pegsn.network.onboard import OnboardSensors, detection_probability, sense_onboard

RANGE, P_D, NOISE = 10.0, 0.8, 0.5
SENSORS = np.array([[0.0, 0.0], [50.0, 0.0]])
# distances from sensor 0: inside, on the rim, outside; all far (> 30 m) from sensor 1
TARGETS = np.array([[3.0, 4.0], [10.0, 0.0], [-10.5, 0.0]])
N = 4000


def z_score(count: float, n: int, p: float) -> float:
    return abs(count - n * p) / np.sqrt(max(n * p * (1 - p), 1e-12))


def scans(false_alarm_rate: float = 0.0, seed: int = 0):
    rng = np.random.default_rng(seed)
    return [sense_onboard(SENSORS, TARGETS, rng, onboard_range=RANGE, p_d=P_D, noise_std=NOISE,
                          false_alarm_rate=false_alarm_rate) for _ in range(N)]


def test_detection_counts_match_the_formula():
    counts = np.zeros((2, 3))
    errors = []
    for position, sensor, false in scans():
        for p, s in zip(position[~false], sensor[~false]):
            j = int(np.argmin(np.linalg.norm(TARGETS - p, axis=1)))
            counts[s, j] += 1
            errors.append(p - TARGETS[j])
    distance = np.linalg.norm(SENSORS[:, None] - TARGETS[None], axis=-1)
    expected = detection_probability(distance, onboard_range=RANGE, p_d=P_D)
    assert expected[0].tolist() == [P_D, P_D, 0.0]
    for s in range(2):
        for j in range(3):
            assert z_score(counts[s, j], N, expected[s, j]) < 4.5, (s, j, counts[s, j])
    errors = np.array(errors)  # nearest-target attribution: targets are >= 8 m apart, noise 0.5 m
    assert abs(errors.mean()) < 4.5 * NOISE / np.sqrt(len(errors))
    # per-axis variance within 4.5 standard errors (var of s^2 is 2 sigma^4 / n)
    assert abs(errors.var(axis=0) - NOISE**2).max() < 4.5 * NOISE**2 * np.sqrt(2 / len(errors))


def test_false_alarms_are_poisson_and_uniform_over_the_disc():
    rate = 0.7
    per_sensor = np.zeros(2)
    radial = []
    for position, sensor, false in scans(rate, seed=1):
        per_sensor += np.bincount(sensor[false], minlength=2)
        radial += list(np.linalg.norm(position[false] - SENSORS[sensor[false]], axis=1))
    assert np.all(np.abs(per_sensor - N * rate) < 4.5 * np.sqrt(N * rate))
    r2 = np.square(radial) / RANGE**2  # uniform over the disc: r^2 / R^2 ~ U(0, 1)
    assert max(radial) <= RANGE
    assert abs(r2.mean() - 0.5) < 4.5 * np.sqrt(1 / 12 / len(r2))


@pytest.mark.parametrize("p_loss", [0.0, 0.3])
def test_the_link_loses_whole_scans(p_loss):
    config = configuration.build({"sensing": {"mode": "onboard", "onboard_range": RANGE, "onboard_p_d": 1.0,
                                              "onboard_noise_std": 0.0, "onboard_false_alarm_rate": 0.0},
                                  "link": {"p_loss": p_loss, "delay_s": 2.0}})
    sensors = OnboardSensors.from_config(config)
    rng = np.random.default_rng(2)
    reports = coverage = 0
    for k in range(N):
        got, seen = sensors.scan(float(k), TARGETS[:1], SENSORS, rng)
        assert np.all(got.t_arrival == k + 2.0) and np.all(seen.t_arrival == k + 2.0)
        assert len(got) == int(np.any(np.all(seen.position == SENSORS[0], axis=1)))  # reported iff 0 arrived
        reports += len(got)
        coverage += len(seen)
    assert z_score(coverage, 2 * N, 1 - p_loss) < 4.5
    assert z_score(reports, N, 1 - p_loss) < 4.5


def test_two_pursuers_seeing_one_evader_give_one_report():
    sensors = OnboardSensors(onboard_range=RANGE, p_d=1.0, noise_std=0.5, false_alarm_rate=0.0, p_loss=0.0,
                             delay_s=0.0, fuse_radius=1.5)
    got, seen = sensors.scan(0.0, np.array([[5.0, 0.0]]), np.array([[0.0, 0.0], [9.0, 0.0]]),
                             np.random.default_rng(3))
    assert len(got) == 1 and len(seen) == 2
    assert np.linalg.norm(got.position[0] - [5.0, 0.0]) < 1.5
