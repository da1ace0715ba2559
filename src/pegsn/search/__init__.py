"""The search layer: the map of undetected evaders and where idle pursuers look (``search.method``).

:class:`Searcher` runs at the base station once per scan, on what it has received: it moves the
map one scan on (:meth:`~pegsn.search.map.SearchMap.predict`, with the evader model's births),
applies the negative information of the scans that arrived (the pursuers' on-board sensors, and
the network's nodes when it senses), and, while the station knows of fewer evaders (tracks plus
captures) than the evader model has born by then, sends the pursuers without an evader to the
points of the greedy policy (:mod:`pegsn.search.policies`).
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np
from pegsn.network.onboard import Coverage
from pegsn.network.sensing import report_probability
from pegsn.network.transport import delivery_probability
from pegsn.search.map import SearchMap, birth_intensity, cell_points, grid_centres, motion_kernel, sensor_detection
from pegsn.search.policies import search_points

SEARCH_METHODS = ("local-max", "global-max")


def network_detection(centres: np.ndarray, network) -> np.ndarray:
    """(ny, nx) chance that the network's scan reports an evader uniform over each cell and the report
    reaches the station: the cell's mean (:func:`~pegsn.search.map.cell_points`) of
    ``1 - prod_i (1 - P_report(|x - s_i|))`` (:func:`report_probability`) times the delivery probability
    of the nearest node's path (eq. 1's loss; the station does not wait for delayed reports)."""
    p = network.params
    points = cell_points(centres).reshape(-1, 2)
    miss = np.ones(len(points))
    for k, nodes in enumerate(network.tree.query_ball_point(points, p.r_s)):
        distance = np.linalg.norm(network.nodes[nodes] - points[k], axis=1)
        miss[k] = np.prod(1.0 - report_probability(distance, r_s=p.r_s, p_d=p.p_d, alpha=p.alpha,
                                                   beta=p.beta_value, gamma=p.gamma, eta=p.eta))
    _, nearest = network.tree.query(points)
    seen = (1.0 - miss) * delivery_probability(network.hops[nearest], p.p_te)
    return seen.reshape(*centres.shape[:2], -1).mean(axis=-1)


@dataclass
class Searcher:
    """The base station's search: its map, the evader model's births, and the policy by name."""

    method: str
    map: SearchMap
    births: np.ndarray  # (ny, nx) expected births per scan while evaders appear
    appear_until_s: float
    expected_total: int
    onboard_range: float  # 0: the pursuers sense nothing themselves
    onboard_p_d: float
    network: np.ndarray | None  # (ny, nx) the network's per-scan detection, None without one
    u_max: float
    reach_s: float

    @classmethod
    def from_config(cls, config, network=None) -> Searcher:
        """The searcher of ``config.search``; ``network`` the deployed one where it senses."""
        ev, region, scan = config.evaders, config.region, config.sim.scan_period_s
        centres = grid_centres(region.width, region.height, config.search.cell_m)
        share = birth_intensity(centres, region.width, region.height, ev.margin)
        appear = ev.appear_within_s
        prior = share * ev.count if appear == 0 else np.zeros(share.shape)
        survival = float(np.exp(-scan / ev.mean_lifetime_s)) if ev.mean_lifetime_s else 1.0
        kernel = motion_kernel(ev.speed_min, ev.speed_max, scan, config.search.cell_m)
        sensing = config.sensing.mode
        return cls(
            method=config.search.method,
            map=SearchMap(intensity=prior, centres=centres, kernel=kernel, edges=region.edges, survival=survival),
            births=share * ev.count * scan / appear if appear > 0 else np.zeros(share.shape),
            appear_until_s=appear, expected_total=ev.count,
            onboard_range=config.sensing.onboard_range if sensing != "network" else 0.0,
            onboard_p_d=config.sensing.onboard_p_d,
            network=network_detection(centres, network) if network is not None and sensing != "onboard" else None,
            u_max=config.pursuers.u_max, reach_s=config.search.reach_s,
        )

    def expected_by(self, t: float) -> float:
        """How many evaders the model has born by ``t`` [s]."""
        return self.expected_total * (1.0 if self.appear_until_s == 0 else min(1.0, t / self.appear_until_s))

    def update(self, t: float, coverage: Coverage, first: bool = False) -> None:
        """One scan at ``t``: motion and births (not before the first scan), then the misses."""
        if not first:
            self.map.predict(self.births if t <= self.appear_until_s + 1e-9 else 0.0)
        if self.network is not None:
            self.map.observe(self.network)
        if len(coverage) and self.onboard_range > 0:
            self.map.observe(sensor_detection(self.map.centres, coverage.position, self.onboard_range,
                                              self.onboard_p_d))

    def points(self, t: float, pursuers: np.ndarray, idle: np.ndarray, known: int) -> np.ndarray | None:
        """(P, 2) search points for the ``idle`` (P,) bool pursuers (NaN for the others) while fewer
        than expected evaders are ``known``; None when there is nothing to search for."""
        if not idle.any() or known >= self.expected_by(t) - 1e-9:
            return None
        out = np.full((len(pursuers), 2), np.nan)
        out[idle] = search_points(self.method, self.map.intensity, self.map.centres, pursuers[idle],
                                  radius=self.onboard_range, p_d=self.onboard_p_d if self.onboard_range else 1.0,
                                  u_max=self.u_max, reach_s=self.reach_s)
        return out


__all__ = ["SEARCH_METHODS", "Searcher", "SearchMap", "network_detection", "search_points"]
