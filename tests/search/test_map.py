"""The search map against brute force on a small grid: the Bayes update of a miss, one motion step.

Mutants shown to fail here (each run once by hand): the miss update written ``lambda * p_d``
instead of ``lambda (1 - p_d)``; the motion step's ``reflect`` mode replaced by ``nearest`` (mass
piles up at a bounded edge) or by ``wrap``; the kernel's displacement drawn without the start's
uniform offset inside the cell.
"""

import itertools

import numpy as np
import pytest

from pegsn.search.map import SearchMap, birth_intensity, grid_centres, motion_kernel, sensor_detection


def brute_force_miss(intensity: np.ndarray, detection: np.ndarray, n_max: int = 6) -> np.ndarray:
    """E[evaders per cell | no detection] by enumerating every placement of N = 0..n_max evaders.

    The prior: N ~ Poisson(sum lambda), each evader iid in cell c with probability lambda_c / sum;
    a placement is missed with probability prod_i (1 - P_d(x_i)). Truncation error ~ P(N > n_max).
    """
    lam, pd = intensity.ravel(), detection.ravel()
    total = lam.sum()
    numerator, evidence = np.zeros(len(lam)), 0.0
    for n in range(n_max + 1):
        p_n = np.exp(-total) * total**n / np.prod(np.arange(1, n + 1))
        for cells in itertools.product(range(len(lam)), repeat=n):
            cells = np.array(cells, dtype=int)
            weight = p_n * np.prod(lam[cells] / total) * np.prod(1.0 - pd[cells])
            evidence += weight
            numerator += weight * np.bincount(cells, minlength=len(lam))
    return (numerator / evidence).reshape(intensity.shape)


def brute_force_motion(intensity: np.ndarray, kernel: np.ndarray, edges: str) -> np.ndarray:
    """Push every cell's mass along every kernel offset: off the grid it is lost (open) or mirrored
    back about the edge (bounded, a bounce)."""
    ny, nx = intensity.shape
    k = kernel.shape[0] // 2
    out = np.zeros_like(intensity)

    def bounce(i: int, n: int) -> int | None:
        if edges == "open":
            return i if 0 <= i < n else None
        while not 0 <= i < n:
            i = -1 - i if i < 0 else 2 * n - 1 - i
        return i

    for y, x in itertools.product(range(ny), range(nx)):
        for dy, dx in itertools.product(range(-k, k + 1), repeat=2):
            ty, tx = bounce(y + dy, ny), bounce(x + dx, nx)
            if ty is not None and tx is not None:
                out[ty, tx] += intensity[y, x] * kernel[dy + k, dx + k]
    return out


def test_a_miss_is_the_exact_bayes_update():
    rng = np.random.default_rng(0)
    intensity = rng.random((2, 3))
    intensity *= 0.6 / intensity.sum()
    detection = rng.uniform(0.2, 0.9, size=(2, 3))
    search = SearchMap(intensity=intensity.copy(), centres=grid_centres(3.0, 2.0, 1.0), kernel=np.ones((1, 1)))
    search.observe(detection)
    assert search.intensity == pytest.approx(brute_force_miss(intensity, detection), abs=2e-6)


@pytest.mark.parametrize("edges", ["open", "bounded"])
def test_one_motion_step_matches_the_pushed_mass(edges):
    kernel = motion_kernel(0.5, 2.5, 1.0, 1.0, quadrature=12)
    assert kernel.shape == (7, 7)
    rng = np.random.default_rng(1)
    intensity = rng.random((4, 5))
    search = SearchMap(intensity=intensity.copy(), centres=grid_centres(5.0, 4.0, 1.0), kernel=kernel, edges=edges)
    search.predict()
    assert search.intensity == pytest.approx(brute_force_motion(intensity, kernel, edges), abs=1e-12)
    if edges == "bounded":
        assert search.expected == pytest.approx(intensity.sum())
    else:
        assert search.expected < intensity.sum()


def test_the_motion_kernel_is_the_displacement_of_a_uniform_start():
    """Against sampling: start uniform in the cell, heading and speed uniform (cell 1, delta 1)."""
    kernel = motion_kernel(0.2, 1.4, 1.0, 1.0)
    rng = np.random.default_rng(2)
    n = 200_000
    start = rng.random((n, 2))
    speed, heading = rng.uniform(0.2, 1.4, n), rng.uniform(0, 2 * np.pi, n)
    cells = np.floor(start + speed[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])).astype(int)
    k = kernel.shape[0] // 2
    sampled = np.zeros_like(kernel)
    np.add.at(sampled, (cells[:, 1] + k, cells[:, 0] + k), 1.0 / n)
    assert np.abs(sampled - kernel).max() < 5 * np.sqrt(0.25 / n) + 2e-3  # quadrature error ~ 1/24^2


def test_births_and_sensor_misses():
    centres = grid_centres(100.0, 100.0, 10.0)
    share = birth_intensity(centres, 100.0, 100.0, 15.0)
    assert share.sum() == pytest.approx(1.0) and share[0, 0] == 0.0 and share[5, 5] > 0
    # one sensor at a cell's corner covers a quarter disc of radius 10 in each of the 4 cells around it;
    # the 4 x 4 midpoint rule gives 13 / 16 of the cell inside (the exact share is pi / 4)
    detection = sensor_detection(centres, np.array([[50.0, 50.0]]), 10.0, 0.8)
    assert detection[4, 4] == pytest.approx(0.8 * 13 / 16) and detection[5, 5] == pytest.approx(0.8 * 13 / 16)
    assert detection[0, 0] == 0.0
    two = sensor_detection(centres, np.array([[5.0, 5.0], [5.0, 5.0]]), 10.0, 0.8)
    assert two[0, 0] == pytest.approx(1 - 0.2**2)
