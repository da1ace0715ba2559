"""Unequal numbers: nearest subset, doubling on the hardest evaders, stand-by points."""

import itertools

import numpy as np
import pytest

from pegsn.assignment import bottleneck, bottleneck_value
from pegsn.assignment.policies import (
    _static_time,
    double_up,
    mean_time_to_uniform_evader,
    nearest_evaders,
    send_to_standby,
    standby_points,
)


def test_subset_is_the_bottleneck_optimal_subset_by_brute_force():
    rng = np.random.default_rng(1)
    cost = rng.uniform(0, 10, (3, 6))
    best = min(bottleneck_value(cost[:, list(s)], *bottleneck(cost[:, list(s)]))
               for s in itertools.combinations(range(6), 3))
    assert bottleneck_value(cost, *bottleneck(cost)) == best


def test_nearest_evaders_are_those_with_least_time_to_any_pursuer():
    cost = np.array([[5.0, 1.0, 9.0, 3.0], [6.0, 8.0, 2.0, 7.0]])
    assert nearest_evaders(cost, 2).tolist() == [1, 2]


def test_double_up_sends_spares_to_the_latest_captures_first():
    cost = np.array([[1.0, 9.0, 9.0], [9.0, 8.0, 9.0], [9.0, 9.0, 5.0], [7.0, 3.0, 2.0], [6.0, 9.0, 9.0]])
    assignment = double_up(cost, np.array([0, 1, 2, -1, -1]))
    # earliest captures: 1, 8, 5; the two spares cover evaders 1 and 2 (latest), matched by
    # bottleneck: pursuer 3 on evader 1 (3) and pursuer 4 on evader 2 (9) or the reverse (9, 2):
    # both have bottleneck 9, and every evader keeps its primary
    assert assignment[:3].tolist() == [0, 1, 2] and sorted(assignment[3:].tolist()) == [1, 2]
    assert double_up(cost[:2, :1], np.array([0, -1])).tolist() == [0, 0]  # one evader: all on it


def test_standby_points_beat_a_corner_start_and_are_locally_optimal():
    points = standby_points(3, 100.0, 100.0, 0.5)
    mean = mean_time_to_uniform_evader(points, 100.0, 100.0, 0.5)
    assert mean < mean_time_to_uniform_evader(np.array([[0.0, 0.0], [0.0, 5.0], [5.0, 0.0]]), 100.0, 100.0, 0.5)
    for k, step in itertools.product(range(3), ([4.0, 0.0], [-4.0, 0.0], [0.0, 4.0], [0.0, -4.0])):
        moved = points.copy()
        moved[k] += step
        assert mean <= mean_time_to_uniform_evader(moved, 100.0, 100.0, 0.5) + 1e-6
    assert np.allclose(standby_points(1, 100.0, 100.0, 0.5)[0], 50.0, atol=2.5)  # one: the centre


def test_send_to_standby_is_a_valid_assignment():
    pursuers = np.array([[0.0, 0, 0, 0], [100.0, 100, 0, 0]])
    points = np.array([[90.0, 90.0], [10.0, 10.0]])
    assert send_to_standby(pursuers, points, 0.5).tolist() == [1, 0]
    assert _static_time(points[:1], points[:1], 0.5)[0, 0] == 0.0


def test_static_time_is_eq_13_per_axis_and_the_max_over_axes():
    points, targets = np.array([[0.0, 0.0], [1.0, 2.0]]), np.array([[8.0, 2.0]])
    u = 0.5
    want = [max(2 * np.sqrt(8 / u), 2 * np.sqrt(2 / u)), max(2 * np.sqrt(7 / u), 0.0)]
    np.testing.assert_allclose(_static_time(points, targets, u)[:, 0], want)


def test_no_standby_points_for_zero_pursuers():
    assert standby_points(0, 50.0, 50.0, 1.0).shape == (0, 2)


def test_mean_time_from_the_centre_of_a_square_is_the_closed_form():
    """One point at the centre of a W x W square: |dx|, |dy| uniform on [0, W/2], the time
    2 sqrt(max / U), and E sqrt(max of two uniforms on [0, a]) = (4/5) sqrt(a)."""
    width, u = 40.0, 0.5
    want = 2 / np.sqrt(u) * 0.8 * np.sqrt(width / 2)
    assert mean_time_to_uniform_evader(np.array([[20.0, 20.0]]), width, width, u) == pytest.approx(want, rel=2e-3)
    two = mean_time_to_uniform_evader(np.array([[10.0, 20.0], [30.0, 20.0]]), width, width, u)
    assert two < want  # the nearer of two points, not the least over all samples


def test_nearest_evaders_break_ties_by_the_lower_index_among_many():
    rng = np.random.default_rng(2)
    cost = rng.integers(0, 4, (3, 40)).astype(float)
    least = cost.min(axis=0)
    want = sorted(sorted(range(40), key=lambda j: (least[j], j))[:11])
    assert nearest_evaders(cost, 11).tolist() == want


def test_double_up_keeps_a_pursuer_assigned_to_evader_0():
    """Only -1 marks a free pursuer (killed mutants: ``assignment <= 0`` and ``< 1``, which free pursuer
    0 too; the bottleneck on the two "free" pursuers then sends it to evader 1 and the spare to 0)."""
    cost = np.array([[1.0, 2.0], [9.0, 5.0], [3.0, 10.0]])
    assert double_up(cost, np.array([0, 1, -1])).tolist() == [0, 1, 1]


def test_double_up_covers_evaders_again_by_their_earliest_capture_after_each_round():
    """Four free pursuers and three evaders: the first round's bottleneck is forced (pursuer 3 on
    evader 2 at 7 s, pursuers 0 and 1 on evaders 0 and 1), and the spare then goes to the evader whose
    earliest capture is now latest, evader 2 (killed mutant: the running minimum set to NaN, which
    sorts last and sends the spare to evader 0)."""
    cost = np.array([[1.0, 9.0, 9.0], [9.0, 2.0, 9.0], [9.0, 9.0, 8.0], [7.0, 7.0, 7.0]])
    assert double_up(cost, np.full(4, -1)).tolist() == [0, 1, 2, 2]


def test_double_up_breaks_ties_of_the_earliest_capture_by_the_lower_index_among_many():
    """28 evaders with earliest captures of 1, 2 or 3 s, 20 spares: the spares cover the 20 latest,
    ties going to the lower index, whatever the sort (killed mutants: the stable sort made numpy's
    default, whose order of equal keys past 16 entries differs)."""
    earliest = 1.0 + np.array([1, 1, 0, 0, 0, 0, 0, 0, 2, 1, 2, 1, 1, 2, 2, 1, 1, 1, 2, 0, 2, 2, 0, 1, 2, 1, 0, 2])
    n_e, spares = len(earliest), 20
    cost = np.full((n_e + spares, n_e), 100.0)
    cost[np.arange(n_e), np.arange(n_e)] = earliest
    cost[n_e:] = 5.0
    assignment = double_up(cost, np.r_[np.arange(n_e), np.full(spares, -1)])
    want = sorted(range(n_e), key=lambda j: (-earliest[j], j))[:spares]
    assert assignment[:n_e].tolist() == list(range(n_e)) and sorted(assignment[n_e:].tolist()) == sorted(want)


def test_send_to_standby_breaks_bottleneck_ties_by_the_least_sum():
    """Pursuer 0 is as far from both points (20 m in y), so both assignments have its 12.6 s as the
    bottleneck; the one with the least total time (pursuer 1 to the point 2 m away) is taken, as a
    brute force over both permutations says (killed mutant: the "min-sum" tie-break dropped)."""
    pursuers = np.array([[5.0, 20.0, 0, 0], [2.0, 0.0, 0, 0]])
    points = np.array([[0.0, 0.0], [10.0, 0.0]])
    cost = _static_time(pursuers[:, :2], points, 0.5)
    best = min(itertools.permutations(range(2)), key=lambda p: (max(cost[0, p[0]], cost[1, p[1]]),
                                                                cost[0, p[0]] + cost[1, p[1]]))
    assert send_to_standby(pursuers, points, 0.5).tolist() == list(best) == [1, 0]


def test_mean_time_from_a_corner_is_the_closed_form():
    """One point at a corner of a W x W square: max(|dx|, |dy|) is the max of two uniforms on [0, W],
    so the mean time is 2 / sqrt(U) (4/5) sqrt(W). The 60 x 60 midpoint sample is within 4.2e-5 of it
    (1e-3 allowed); a sample shifted by one cell, partly outside the region, is 1.4% off (killed
    mutant: ``+ 1.5`` for ``+ 0.5``, which the centre's symmetric case does not see)."""
    width, u = 40.0, 0.5
    want = 2 / np.sqrt(u) * 0.8 * np.sqrt(width)
    for corner in ([0.0, 0.0], [width, width]):
        assert mean_time_to_uniform_evader(np.array([corner]), width, width, u) == pytest.approx(want, rel=1e-3)


def test_pursuers_beyond_the_standby_points_get_none():
    pursuers = np.array([[0.0, 0.0, 0, 0], [10.0, 0.0, 0, 0], [20.0, 0.0, 0, 0]])
    out = send_to_standby(pursuers, np.array([[19.0, 0.0], [1.0, 0.0]]), 1.0)
    assert out.tolist() == [1, -1, 0]
