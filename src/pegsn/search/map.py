r"""The search map: where the evaders nobody has detected yet may be.

A grid of cells of side ``cell`` [m] over the region holds ``lambda_c``, the expected number of
undetected evaders in cell ``c``: the intensity of the undetected targets' Poisson process in the
Poisson multi-Bernoulli mixture filter (Williams, IEEE TAES 51(3), 2015), the multi-evader form
of the probability map of Hespanha et al. (1999) and Vidal et al. (2002). Its Bayes recursion is
exact on the grid:

* a scan that did not detect an evader in cell ``c`` with probability ``P_d(c)`` (the pursuers'
  on-board sensors, and in network mode the network's nodes too) leaves
  ``lambda_c <- (1 - P_d(c)) lambda_c`` (:meth:`SearchMap.observe`); an evader that was detected
  becomes a track and leaves the map with the same factor;
* one scan of motion moves each evader by the displacement distribution of the evader model
  (:func:`motion_kernel`): ``lambda <- K * lambda`` (:meth:`SearchMap.predict`), the mass that
  crosses an open edge leaving the game (the evader escaped) and the mass at a bounded edge
  reflected back; survival over the scan multiplies by ``exp(-delta / mean lifetime)``;
* births add the expected number of evaders born over the scan where the evader model puts them
  (:func:`birth_intensity`).

The motion kernel moves position only, so on the grid an evader's straight run becomes a random
walk of the same per-scan displacement (the map spreads as sqrt(t), the truth as t): the known
price of a position-only map.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from scipy import ndimage


def grid_centres(width: float, height: float, cell: float) -> np.ndarray:
    """(ny, nx, 2) cell centres [m] of the grid of ``ceil(extent / cell)`` cells per axis."""
    nx, ny = max(1, int(np.ceil(width / cell - 1e-9))), max(1, int(np.ceil(height / cell - 1e-9)))
    x, y = (np.arange(nx) + 0.5) * width / nx, (np.arange(ny) + 0.5) * height / ny
    return np.stack(np.meshgrid(x, y), axis=-1)


def motion_kernel(speed_min: float, speed_max: float, delta: float, cell: float, quadrature: int = 24) -> np.ndarray:
    """(2k+1, 2k+1) probability that an evader moves ``(dy, dx)`` cells over one scan of ``delta`` [s].

    The evader is uniform over its cell, heading uniform, speed uniform on ``[speed_min, speed_max]``
    [m/s] (the evader model's start, eq. 22 without its small noise): a deterministic product
    quadrature of ``quadrature`` points per variable. Symmetric, sums to 1.
    """
    u = (np.arange(quadrature) + 0.5) / quadrature
    x0, y0, speed, heading = np.meshgrid(u, u, speed_min + (speed_max - speed_min) * u, 2 * np.pi * u,
                                         indexing="ij")
    dx = np.floor(x0 + speed * delta * np.cos(heading) / cell).astype(int).ravel()
    dy = np.floor(y0 + speed * delta * np.sin(heading) / cell).astype(int).ravel()
    k = int(max(np.abs(dx).max(), np.abs(dy).max()))
    kernel = np.zeros((2 * k + 1, 2 * k + 1))
    np.add.at(kernel, (dy + k, dx + k), 1.0)
    kernel = 0.5 * (kernel + kernel[::-1, ::-1])  # exact symmetry of the quadrature
    return kernel / kernel.sum()


def birth_intensity(centres: np.ndarray, width: float, height: float, margin: float) -> np.ndarray:
    """(ny, nx) share of one birth in each cell: uniform over ``[margin, extent - margin]``, the evader
    model's start box (:meth:`pegsn.dynamics.evaders.EvaderPopulation.sample`), cell centres inside."""
    x, y = centres[..., 0], centres[..., 1]
    inside = (x >= margin) & (x <= width - margin) & (y >= margin) & (y <= height - margin)
    if not inside.any():  # a margin wider than half the region: the box shrinks to its centre
        inside = np.zeros(x.shape, dtype=bool)
        inside[np.unravel_index(np.argmin(np.hypot(x - width / 2, y - height / 2)), x.shape)] = True
    return inside / inside.sum()


def cell_points(centres: np.ndarray, sub: int = 4) -> np.ndarray:
    """(ny, nx, sub^2, 2) the midpoints of a ``sub x sub`` split of each cell [m]."""
    spacing = (centres[1, 1] - centres[0, 0] if min(centres.shape[:2]) > 1
               else np.zeros(2))
    offset = ((np.arange(sub) + 0.5) / sub - 0.5)
    ox, oy = np.meshgrid(offset * spacing[0], offset * spacing[1])
    return centres[:, :, None, :] + np.column_stack([ox.ravel(), oy.ravel()])[None, None]


def sensor_detection(centres: np.ndarray, sensors: np.ndarray, radius: float, p_d: float) -> np.ndarray:
    """(ny, nx) chance that one scan of sensors at ``sensors`` (S, 2) detects an evader uniform over
    each cell: the cell's mean of ``1 - prod_s (1 - p_d [|x - s| <= radius])``
    (:func:`pegsn.network.onboard.detection_probability`) over :func:`cell_points`."""
    if len(sensors) == 0:
        return np.zeros(centres.shape[:2])
    points = cell_points(centres)
    distance = np.linalg.norm(points[:, :, :, None, :] - np.asarray(sensors)[None, None, None, :, :2], axis=-1)
    return (1.0 - np.prod(1.0 - p_d * (distance <= radius), axis=-1)).mean(axis=-1)


@dataclass
class SearchMap:
    """The intensity ``lambda`` (ny, nx) of undetected evaders, and the model that moves it.

    centres : (ny, nx, 2) [m];  kernel : (2k+1, 2k+1) one scan's motion;  edges : "open" or "bounded";
    survival : the chance that an evader lives through one scan.
    """

    intensity: np.ndarray
    centres: np.ndarray
    kernel: np.ndarray
    edges: str = "open"
    survival: float = 1.0

    @property
    def expected(self) -> float:
        """The expected number of undetected evaders in the region."""
        return float(self.intensity.sum())

    def observe(self, detection: np.ndarray) -> None:
        """A scan that detected each cell's evaders with probability ``detection`` (ny, nx) and missed."""
        self.intensity = self.intensity * (1.0 - detection)

    def predict(self, births: np.ndarray | float = 0.0) -> None:
        """One scan of motion and survival, then ``births`` (ny, nx) expected new evaders."""
        mode = "reflect" if self.edges == "bounded" else "constant"
        # correlation with the flipped kernel is the push of each cell's mass by the kernel
        moved = ndimage.convolve(self.intensity, self.kernel, mode=mode, cval=0.0)
        self.intensity = self.survival * moved + births
