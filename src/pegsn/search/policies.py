"""The greedy search policies of Vidal et al. (IEEE TRA 18(5), 2002) on the search map.

A pursuer standing at cell ``c`` would detect ``value_c = sum_c' P_d(c' | c) lambda_c'`` evaders in
one scan (:func:`detection_value`): the map seen through its sensor's footprint (radius 0, the cell
itself, for a pursuer that senses nothing, so that it waits where evaders are likeliest to appear to the
network). Pursuers are served one at a time; each takes

* ``global-max``: the cell of greatest value in the whole map;
* ``local-max``: the cell of greatest value among those it reaches from rest within
  ``search.reach_s`` (the per-axis minimum time ``2 sqrt(|d| / U)`` of eq. 13, the max over axes);

and the map is discounted by that pursuer's footprint before the next one chooses, so that two
pursuers do not go after the same mass (the multi-pursuer form of the published one-pursuer rule).
"""

from __future__ import annotations

import numpy as np
from scipy import ndimage

from pegsn.search.map import sensor_detection


def footprint(centres: np.ndarray, radius: float, p_d: float) -> np.ndarray:
    """(2k+1, 2l+1): the chance that one sensor at a cell centre detects an evader uniform over the
    cell at each offset, :func:`~pegsn.search.map.sensor_detection` on the grid's own spacing; radius 0
    is the sensor's own cell, ``p_d``."""
    if radius <= 0:
        return np.full((1, 1), p_d)
    spacing = centres[1, 1] - centres[0, 0] if min(centres.shape[:2]) > 1 else np.array([np.inf, np.inf])
    kx, ky = (int(np.ceil(radius / s + 0.5)) if np.isfinite(s) else 0 for s in spacing)
    grid = np.stack(np.meshgrid(np.arange(-kx, kx + 1) * spacing[0], np.arange(-ky, ky + 1) * spacing[1]), axis=-1)
    return sensor_detection(np.nan_to_num(grid, posinf=0.0), np.zeros((1, 2)), radius, p_d)


def detection_value(intensity: np.ndarray, centres: np.ndarray, radius: float, p_d: float) -> np.ndarray:
    """(ny, nx): the expected number of undetected evaders that one scan from each cell centre would
    detect, ``sum_c' lambda_c' p_d [|c - c'| <= radius]`` (a correlation with :func:`footprint`)."""
    return ndimage.correlate(intensity, footprint(centres, radius, p_d), mode="constant", cval=0.0)


def reach_time(pursuers: np.ndarray, points: np.ndarray, u_max: float) -> np.ndarray:
    """(P, N) minimum time [s] from rest at ``pursuers`` (P, >= 2) to rest at ``points`` (N, 2): eq. (13)-(14)."""
    d = np.abs(np.asarray(pursuers)[:, None, :2] - np.asarray(points)[None, :, :])
    return (2.0 * np.sqrt(d / u_max)).max(axis=-1)


def search_points(method: str, intensity: np.ndarray, centres: np.ndarray, pursuers: np.ndarray, *,
                  radius: float, p_d: float, u_max: float, reach_s: float) -> np.ndarray:
    """(P, 2) where each searching pursuer (P, >= 2) goes [m], by ``method`` (``local-max`` or ``global-max``).

    Pursuers choose in order; each discounts the map by its footprint, ``lambda (1 - P_d)``.
    """
    flat = centres.reshape(-1, 2)
    reachable = reach_time(pursuers, flat, u_max) <= reach_s
    left = intensity.copy()
    out = np.empty((len(pursuers), 2))
    for i in range(len(pursuers)):
        value = detection_value(left, centres, radius, p_d).ravel()
        if method == "local-max":
            allowed = reachable[i] if reachable[i].any() else np.eye(len(flat), dtype=bool)[
                np.argmin(reach_time(pursuers[i:i + 1], flat, u_max)[0])]
            value = np.where(allowed, value, -np.inf)
        # ties (an empty map) go to the nearest cell, so a pursuer with nothing to look for stays put
        distance = np.linalg.norm(flat - pursuers[i, :2], axis=1)
        best = np.lexsort((distance, -value))[0]
        out[i] = flat[best]
        seen = np.zeros(len(flat))
        seen[best] = 1.0  # the footprint laid at the chosen cell
        left = left * (1.0 - ndimage.convolve(seen.reshape(intensity.shape), footprint(centres, radius, p_d),
                                              mode="constant", cval=0.0))
    return out
