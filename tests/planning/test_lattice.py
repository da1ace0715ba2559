"""The planner's lattice search (section VI's dynamic program): against an exhaustive search of the
same lattice, its weight bound, its recovery from inside the clearance, joint plans, the rollout."""

import numpy as np
import pytest

from pegsn.planning.lattice import closest, discrete_rollout, search
from pegsn.planning.sequential import moving_target, segment_distances

H, U, CLEARANCE = 0.5, 2.0, 1.0
EXACT = dict(clearance=CLEARANCE, u_max=U, h=H, budget=10**6, weight=1.0, cell=1e-6)


def crossing(length):
    """A pursuer at rest sent 4 m along x to a resting target, and a frozen path that crosses its
    straight path at its middle at the moment it would pass there."""
    start, target = np.array([[0.0, 0.0, 0.0, 0.0]]), np.array([[4.0, 0.0, 0.0, 0.0]])
    t = H * np.arange(length)
    frozen = np.column_stack([np.full(length, 2.0), 1.4 * (t - 1.4)])[None]  # up the line x = 2 at 1.4 m/s
    return start, target, frozen


def time_to_rest(path, target):
    """Time [s] from which ``path`` (S, 4) rests on ``target`` (4,) (at rest), as the search counts it."""
    there = np.all(np.abs(path - np.r_[target[:2], 0.0, 0.0]) <= 1e-9, axis=1)
    return H * (len(there) - np.argmin(there[::-1])) if there[-1] else np.inf


def exhaustive(start, target, frozen, length):
    """The least ``k h + time to rest of the feedback from there`` over every lattice state reachable
    by held inputs ``{-U, 0, U}^2`` that keeps the clearance, whose feedback keeps it too: layer by
    layer, every state, deduplicated exactly."""
    grid = np.array([(a, b) for a in (-U, 0.0, U) for b in (-U, 0.0, U)])
    layer, best = start.copy(), np.inf
    for k in range(length):
        tails = discrete_rollout(layer, moving_target(target[0], k, H), U, H, length - 1 - k)[0]
        clear = segment_distances(tails[:, :, :2], frozen[0, k:][None]).min(axis=1, initial=np.inf) >= CLEARANCE
        there = np.all(np.abs(tails - np.r_[target[0, :2], 0.0, 0.0]) <= 1e-9, axis=2)  # (M, S - k)
        rest = H * (k + there.shape[1] - np.argmin(there[:, ::-1], axis=1) % there.shape[1])
        rest = np.where(there.all(axis=1), H * k, np.where(there[:, -1], rest, np.inf))
        best = min(best, np.min(rest[clear], initial=np.inf))
        if k == length - 1:
            break
        p, v = layer[:, None, :2], layer[:, None, 2:]
        child = np.concatenate([p + v * H + 0.5 * grid * H * H, v + grid * H], axis=-1).reshape(-1, 4)
        parent = np.repeat(layer, len(grid), axis=0)
        keep = segment_distances(np.stack([parent[:, :2], child[:, :2]], axis=1), frozen[0, k : k + 2][None])[:, 0]
        child = child[keep >= CLEARANCE]
        index = np.round(child / [U * H * H / 2, U * H * H / 2, U * H, U * H]).astype(np.int64) + 1000  # the start rests
        layer = child[np.unique(((index[:, 0] * 2000 + index[:, 1]) * 2000 + index[:, 2]) * 2000 + index[:, 3],
                                return_index=True)[1]]
    return best


def path_cost(paths, target):
    return max(time_to_rest(p, g) for p, g in zip(paths, target))


def test_closest_approach_matches_a_fine_brute_force():
    rng = np.random.default_rng(0)
    d, e = rng.uniform(-3, 3, (2, 200, 2))
    s = np.linspace(0, 1, 20001)[:, None]
    brute = np.linalg.norm(d[None] + s[..., None] * e[None], axis=-1).min(axis=0)
    exact = closest(d[:, 0], d[:, 1], e[:, 0], e[:, 1])
    assert np.all(exact <= brute + 1e-12)
    np.testing.assert_allclose(exact, brute, atol=1e-6)


def test_exact_search_finds_the_exhaustive_optimum_where_the_straight_path_collides():
    length = 10
    start, target, frozen = crossing(length)
    straight = discrete_rollout(start, target, U, H, length - 1)[0]
    assert segment_distances(straight[0][None, :, :2], frozen).min() < CLEARANCE  # it must give way
    paths, found, _ = search(start, target, frozen, None, length=length, **EXACT)
    assert found
    assert segment_distances(paths[:, :, :2], frozen).min() >= CLEARANCE - 1e-12
    optimum = exhaustive(start, target, frozen, length)
    assert np.isfinite(optimum) and optimum >= time_to_rest(straight[0], target[0])
    assert path_cost(paths, target) == pytest.approx(optimum)


@pytest.mark.parametrize("weight", [1.5, 3.0])
def test_inflated_search_costs_at_most_weight_times_the_optimum(weight):
    length = 10
    start, target, frozen = crossing(length)
    optimum = exhaustive(start, target, frozen, length)
    paths, found, _ = search(start, target, frozen, None, length=length, **{**EXACT, "weight": weight})
    assert found and segment_distances(paths[:, :, :2], frozen).min() >= CLEARANCE - 1e-12
    assert optimum <= path_cost(paths, target) <= weight * optimum + 1e-9


def test_a_pursuer_inside_the_clearance_plans_its_way_out_without_coming_closer():
    """Tracking errors can leave a pursuer closer than the clearance to a plan it must avoid: the
    search still plans, and the separation only grows until the clearance is back."""
    length = 16
    start, target = np.array([[0.0, 0.0, 0.0, 0.0]]), np.array([[6.0, 0.0, 0.0, 0.0]])
    frozen = np.tile([[0.5, 0.3]], (length, 1))[None]  # resting 0.58 m away, beside the way to the goal
    paths, found, _ = search(start, target, frozen, None, length=length, **{**EXACT, "weight": 1.5, "cell": 0.5})
    assert found
    gap = np.linalg.norm(paths[0, :, :2] - frozen[0], axis=1)
    regained = np.argmax(gap >= CLEARANCE)
    assert regained > 0 and np.all(gap[regained:] >= CLEARANCE - 1e-12)
    assert np.all(np.diff(gap[: regained + 1]) >= -1e-12)
    assert np.isfinite(path_cost(paths, target))


def test_joint_search_keeps_the_clearance_within_the_group_and_spends_no_more_than_it_must():
    """A head-on swap planned jointly: both get through, clear of each other, and the last capture
    comes no later than the straight (colliding) plans' by more than a few steps."""
    length = 20
    start = np.array([[0.0, 0.1, 0.0, 0.0], [6.0, -0.1, 0.0, 0.0]])
    target = np.array([[6.0, 0.1, 0.0, 0.0], [0.0, -0.1, 0.0, 0.0]])
    straight = discrete_rollout(start, target, U, H, length - 1)[0]
    assert segment_distances(straight[0][:, :2], straight[1][:, :2]).min() < CLEARANCE
    paths, found, _ = search(start, target, np.zeros((0, length, 2)), None, length=length,
                          **{**EXACT, "weight": 1.5, "cell": 0.5})
    assert found and segment_distances(paths[0][:, :2], paths[1][:, :2]).min() >= CLEARANCE - 1e-12
    assert path_cost(paths, target) <= path_cost(straight, target) + 4 * H


def test_spent_budget_flies_the_deepest_safe_prefix_and_says_so():
    length = 10
    start, target, frozen = crossing(length)
    paths, found, _ = search(start, target, frozen, None, length=length, **{**EXACT, "budget": 1})
    assert not found
    np.testing.assert_array_equal(paths[0, 0], start[0])
    np.testing.assert_allclose(paths[0], discrete_rollout(start, target, U, H, length - 1)[0][0])  # the root's feedback


def test_a_warm_search_returns_its_incumbent_when_the_budget_runs_out():
    """Seeded with the exact plan of the crossing, a search with one expansion returns that plan (the
    cold one flies its feedback into the frozen path); seeded with a wide detour (planned at twice the
    clearance), the exact search still finds the optimum, expanding no more nodes than without it, and
    one with ``weight`` 1.12 keeps its bound although the detour costs 8/7 of the optimum, between the
    weight and its square (an incumbent pushed at ``cost / weight`` returns the detour, 4.0 s against
    the bound 3.92 s)."""
    length, weight_bound = 10, 1.12
    start, target, frozen = crossing(length)
    best, found, cold = search(start, target, frozen, None, length=length, **EXACT)
    assert found and not search(start, target, frozen, None, length=length, **{**EXACT, "budget": 1})[1]
    kept, found, _ = search(start, target, frozen, None, length=length, **{**EXACT, "budget": 1}, seed=best)
    assert found
    np.testing.assert_allclose(kept, best)
    detour, found, _ = search(start, target, frozen, None, length=length, **{**EXACT, "clearance": 2 * CLEARANCE})
    assert found and path_cost(detour, target) > path_cost(best, target)
    optimum = exhaustive(start, target, frozen, length)
    warm, found, expanded = search(start, target, frozen, None, length=length, **EXACT, seed=detour)
    assert found and path_cost(warm, target) == pytest.approx(optimum)
    assert expanded <= cold
    assert weight_bound < path_cost(detour, target) / optimum < weight_bound**2  # 8/7: the seed breaks the bound
    bounded, found, _ = search(start, target, frozen, None, length=length, **{**EXACT, "weight": weight_bound},
                               seed=detour)
    assert found and path_cost(bounded, target) <= weight_bound * optimum + 1e-9


def flyable(paths, start):
    """Whether ``paths`` (N, S, 4) leave ``start`` (N, 4) and are flown by inputs held over each step
    within the bound: ``|dv| <= U h`` per axis and each position ``p + v h + u h^2 / 2`` of the one before."""
    u = np.diff(paths[:, :, 2:], axis=1) / H
    held = paths[:, :-1, :2] + paths[:, :-1, 2:] * H + 0.5 * u * H**2
    return (np.allclose(paths[:, 0], start, atol=1e-12) and np.all(np.abs(u) <= U + 1e-9)
            and np.allclose(held, paths[:, 1:, :2], atol=1e-9))


def test_a_warm_search_flies_its_seed_from_the_real_start_and_never_beats_the_optimum():
    """A seed is the previous plan read on in time and moved by the position error only: its velocities
    are the old plan's, not the pursuer's. Seeded with the crossing's optimal plan from starts whose
    velocity is off it (by up to 0.6 m/s, against U h = 1 m/s), and in free space with garbage (positions
    within a metre of the target, velocities a random walk on the lattice), every plan returned is flown
    from the real start by held inputs and costs at least the exhaustive optimum from there. With the
    seed's own states as the incumbent's chain (before its inputs were replayed) none of the five is
    flown: starts moving 0.3 and 0.6 m/s away got 3.5 s against the optimum 4.0 s (the second's first
    step 1.2 U h), and two garbage seeds 2.0 and 2.5 s against 3.0 s, jumping there (0 nodes expanded)."""
    length = 10
    start, target, frozen = crossing(length)
    best = search(start, target, frozen, None, length=length, **EXACT)[0]
    for error in [(-0.3, 0.0), (0.3, 0.0), (0.5, 0.5), (-0.6, 0.2), (0.0, -0.4)]:
        off = start + np.r_[0.0, 0.0, error]
        plan, found, _ = search(off, target, frozen, None, length=length, **EXACT, seed=best)
        assert found and flyable(plan, off)
        assert path_cost(plan, target) >= exhaustive(off, target, frozen, length) - 1e-9
    free = frozen + [0.0, 100.0]
    optimum = exhaustive(start, target, free, length)
    rng = np.random.default_rng(2)
    for _ in range(3):
        garbage = np.concatenate([target[:, None, :2] + rng.uniform(-1, 1, (1, length, 2)),
                                  U * H * np.cumsum(rng.integers(-1, 2, (1, length, 2)), axis=1)], axis=2)
        plan, found, _ = search(start, target, free, None, length=length, **EXACT, seed=garbage)
        assert found and flyable(plan, start) and path_cost(plan, target) >= optimum - 1e-9


@pytest.mark.parametrize("detour", [False, True])
def test_a_warm_search_expands_no_more_and_costs_no_more_than_a_cold_one(detour):
    """Replans one second on through 16 straight paths whose velocities have changed since the plan,
    seeded with the plan read on in time (55 of 60 random scenes have one), or with a detour planned
    at twice the clearance (30 scenes): each warm search finds a plan where the cold one does, expands
    at most what the cold one expands, keeps the clearance and costs at most what the cold plan costs
    (less in one detour scene). With the incumbent pushed at its exact cost instead of ``weight``
    times it, 7 of the 30 detours cost more than the cold plan (the incumbent popped as soon as
    nothing open looked cheaper by the inflated ``f``, as in a quarter of the 5 v 5 game's replans);
    with the seed ignored none costs less."""
    rng = np.random.default_rng(1)
    h, u_max, clearance, weight, length = 0.5, 0.5, 1.5, 1.5, 69
    settings = dict(clearance=clearance, u_max=u_max, h=h, length=length, budget=2000, weight=weight, cell=2.0)
    t = h * np.arange(length)
    goal = np.array([[20.0, 0.0, 0.0, 0.0]])
    cheaper = planned = 0
    for _ in range(60):
        p0, v = rng.uniform(-15, 15, (16, 2)), rng.uniform(-2, 2, (16, 2))
        start = np.array([[-20.0, rng.uniform(-3, 3), 3.0, 0.0]])
        plan, found, _ = search(start, goal, p0[:, None] + t[None, :, None] * v[:, None], None,
                                **{**settings, "clearance": (1 + detour) * clearance})
        if not found:  # no plan to replan from
            continue
        planned += 1
        now = v + rng.normal(0.0, 0.3, v.shape)
        frozen = p0[:, None] + 2 * h * v[:, None] + t[None, :, None] * now[:, None]
        seed = np.concatenate([plan[:, 2:], plan[:, -1:].repeat(2, axis=1)], axis=1)  # at rest past its end
        cold, found_cold, spent_cold = search(plan[:, 2], goal, frozen, None, **settings)
        warm, found_warm, spent_warm = search(plan[:, 2], goal, frozen, None, **settings, seed=seed)
        assert found_warm >= found_cold and spent_warm <= spent_cold
        if found_warm:
            assert segment_distances(warm[:, :, :2], frozen).min() >= clearance - 1e-9
        if found_cold:
            assert path_cost(warm, goal) <= path_cost(cold, goal)
            cheaper += path_cost(warm, goal) < path_cost(cold, goal)
    assert planned >= (30 if detour else 50) and (cheaper > 0 or not detour)


def test_more_than_max_joint_pursuers_are_refused():
    with pytest.raises(ValueError, match="at most 4"):
        search(np.zeros((5, 4)), np.zeros((5, 4)), np.zeros((0, 8, 2)), None, length=8, **EXACT)


@pytest.mark.parametrize("shape", [(2, 8, 4), (8, 4), (1, 8, 2)])
def test_a_seed_of_the_wrong_shape_is_refused(shape):
    """A seed is (N, M, 4): one for two pursuers, or without its pursuer axis, or positions only, is
    refused rather than read as one long chain (a (2, M, 4) seed for one pursuer was)."""
    with pytest.raises(ValueError, match=r"seed must be \(N, M, 4\) with N = 1, the pursuers of start"):
        search(np.zeros((1, 4)), np.ones((1, 4)), np.zeros((0, 8, 2)), None, length=8, **EXACT, seed=np.zeros(shape))


def test_compiled_rollout_rests_on_a_moving_target_in_finite_steps():
    target = np.array([3.0, -2.0, 0.4, 0.1])
    states, inputs = discrete_rollout(np.zeros(4), target, U, H, 40)
    goal = np.column_stack([target[:2] + H * np.arange(41)[:, None] * target[2:], np.tile(target[2:], (41, 1))])
    assert np.all(np.abs(inputs) <= U + 1e-12)
    np.testing.assert_allclose(states[-5:], goal[-5:], atol=1e-9)
    np.testing.assert_allclose(np.diff(states[:, 2:], axis=0) / H, inputs, atol=1e-12)
