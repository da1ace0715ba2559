"""Evader motion: the paper's linear model (22), straight lines (Fig. 5), smart and escaping
evaders, births and deaths, in an open or a bounded region.

An evader's white-noise acceleration w_t ~ N(0, q^2 I) is drawn once per scan and held
over the scan's physics steps, so that sampled at the scan instants the motion is
exactly eq. (22) with sampling interval delta = the scan period; between scans it is
the same piecewise-constant acceleration integrated exactly.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass

import numpy as np

from pegsn.config import Config
from pegsn.dynamics import orbital
from pegsn.dynamics.double_integrator import cap_speed, step


@dataclass(frozen=True, kw_only=True)
class Evasion:
    """How smart evaders flee: what they see, how late, how hard, how fast at most.

    ``policy``: ``smart`` flees the nearest pursuer seen (:func:`flee_acceleration`); ``escape`` heads
    for the safest point of its dominance region (:func:`escape_acceleration`), reckoning the
    pursuers' speed as ``pursuer_speed`` [m/s] (None: its own ``max_speed``).
    """

    sight_range: float
    reaction_delay_s: float
    flee_accel: float
    max_speed: float
    policy: str = "smart"
    pursuer_speed: float | None = None


def flee_acceleration(evaders: np.ndarray, pursuers: np.ndarray, sight_range: float, accel: float) -> np.ndarray:
    """(n, 2) acceleration of norm ``accel`` straight away from the nearest pursuer within
    ``sight_range``, zero for an evader that sees none. evaders (n, 2), pursuers (P, 2) [m]."""
    if len(pursuers) == 0 or len(evaders) == 0:
        return np.zeros((len(evaders), 2))
    away = evaders[:, None, :] - pursuers[None, :, :]
    distance = np.linalg.norm(away, axis=-1)
    nearest = np.argmin(distance, axis=1)
    rows = np.arange(len(evaders))
    gap = np.maximum(distance[rows, nearest], 1e-9)
    direction = away[rows, nearest] / gap[:, None]
    return np.where((distance[rows, nearest] <= sight_range)[:, None], accel * direction, 0.0)


HEADINGS = 32
"""Headings an escaping evader weighs (every 11.25 degrees)."""


def escape_acceleration(evaders: np.ndarray, pursuers: np.ndarray, *, sight_range: float, accel: float,
                        max_speed: float, pursuer_speed: float, extent: np.ndarray | None = None) -> np.ndarray:
    """(n, 2) acceleration of norm ``accel`` that turns each evader's velocity towards its safest heading.

    evaders (n, 4) [x, y, vx, vy]; pursuers (P, 2) [m]. For each of :data:`HEADINGS` headings ``u`` the
    evader looks at ``q = x + L u`` (``L = sight_range / 2``, ``q`` held inside ``[0, extent]`` in a
    bounded region) and its lead there, ``min_i |q - p_i| / v_p - |q - x| / v_e`` [s], over the
    pursuers it sees: with ``v_e = max_speed`` and ``v_p = pursuer_speed`` this is how much sooner it
    reaches ``q`` than the first pursuer (simple motion: positive inside its dominance region, bounded
    by the Apollonius circles of :mod:`pegsn.assignment.apollonius`). It steers for ``v_e u`` of the
    heading of greatest lead; an evader that sees no pursuer gets 0.
    """
    out = np.zeros((len(evaders), 2))
    if len(pursuers) == 0 or len(evaders) == 0:
        return out
    angle = 2 * np.pi * np.arange(HEADINGS) / HEADINGS
    u = np.column_stack([np.cos(angle), np.sin(angle)])
    for k, (x, v) in enumerate(zip(evaders[:, :2], evaders[:, 2:4])):
        seen = pursuers[np.linalg.norm(pursuers - x, axis=1) <= sight_range]
        if len(seen) == 0:
            continue
        q = x + 0.5 * sight_range * u
        if extent is not None:
            q = np.clip(q, 0.0, extent)
        lead = (np.linalg.norm(q[:, None] - seen[None], axis=-1).min(axis=1) / pursuer_speed
                - np.linalg.norm(q - x, axis=1) / max_speed)
        steer = max_speed * u[int(np.argmax(lead))] - v
        out[k] = accel * steer / max(np.linalg.norm(steer), 1e-9)
    return out


def bounce(state: np.ndarray, extent: np.ndarray) -> np.ndarray:
    """States (n, 4) mirrored back into ``[0, extent]`` (2,), the crossing velocity component reversed."""
    state = state.copy()
    for axis in range(2):
        low, high = state[:, axis] < 0.0, state[:, axis] > extent[axis]
        state[low, axis] = -state[low, axis]
        state[high, axis] = 2 * extent[axis] - state[high, axis]
        state[low | high, 2 + axis] *= -1.0
    return state


class EvaderPopulation:
    """All evaders of a game, alive or not yet born, escaped or captured.

    state : (n, 4) [x, y, vx, vy];  t_birth, t_death : (n,) [s] (t_death = inf: lives on)
    captured_at : (n,) capture time, NaN while free.
    An evader disappears when its lifetime ends or, in an open region, when it leaves it (it escaped);
    in a bounded region it bounces off the edges (:func:`bounce`).
    """

    def __init__(
        self,
        state: np.ndarray,
        t_birth: np.ndarray,
        t_death: np.ndarray,
        *,
        accel_noise_std: float,
        width: float,
        height: float,
        evasion: Evasion | None = None,
        orbit_n: float = 0.0,
        bounded: bool = False,
    ) -> None:
        self.state = np.array(state, dtype=float).reshape(-1, 4)
        self.t_birth = np.asarray(t_birth, dtype=float)
        self.t_death = np.asarray(t_death, dtype=float).copy()
        self.captured_at = np.full(len(self.state), np.nan)
        self.accel_noise_std = accel_noise_std
        self.extent = np.array([width, height])
        self._acceleration = np.zeros((len(self.state), 2))
        self.evasion = evasion
        self._seen: deque[np.ndarray] = deque()
        self.orbit_n = orbit_n  # mean motion [rad/s]: Clohessy-Wiltshire truth; 0: the paper's plane
        self.bounded = bounded  # True: evaders bounce off the region's edges; False: leaving is escaping

    @classmethod
    def sample(cls, config: Config, rng: np.random.Generator) -> EvaderPopulation:
        """Draw starts uniform inside the region's margin, headings uniform, speeds uniform."""
        ev, region = config.evaders, config.region
        n = ev.count
        low = np.array([ev.margin, ev.margin])
        high = np.array([region.width - ev.margin, region.height - ev.margin])
        position = rng.uniform(low, np.maximum(high, low), size=(n, 2))
        heading = rng.uniform(0.0, 2 * np.pi, size=n)
        speed = rng.uniform(ev.speed_min, ev.speed_max, size=n)
        velocity = speed[:, None] * np.column_stack([np.cos(heading), np.sin(heading)])
        t_birth = rng.uniform(0.0, ev.appear_within_s, size=n)
        lifetime = rng.exponential(ev.mean_lifetime_s, size=n) if ev.mean_lifetime_s else np.full(n, np.inf)
        noise = 0.0 if ev.model == "straight" else ev.accel_noise_std
        evasion = None
        if ev.model in ("smart", "escape"):
            v_p, ratio = config.pursuers.max_speed, ev.speed_ratio
            evasion = Evasion(sight_range=ev.sight_range, reaction_delay_s=ev.reaction_delay_s,
                              flee_accel=ev.flee_accel if ratio is None else ratio * config.pursuers.u_max,
                              max_speed=ev.max_speed if ratio is None else ratio * v_p,
                              policy=ev.model, pursuer_speed=v_p)
        return cls(
            np.hstack([position, velocity]),
            t_birth,
            t_birth + lifetime,
            accel_noise_std=noise,
            width=region.width,
            height=region.height,
            evasion=evasion,
            orbit_n=orbital.mean_motion(config.orbit.altitude_km),
            bounded=region.edges == "bounded",
        )

    def __len__(self) -> int:
        return len(self.state)

    def alive(self, t: float) -> np.ndarray:
        """(n,) bool: born, not dead, not captured at time ``t``."""
        return (self.t_birth <= t) & (t < self.t_death) & np.isnan(self.captured_at)

    def finished(self, t: float) -> bool:
        """True once no evader is alive or still to be born."""
        return not np.any((t < self.t_death) & np.isnan(self.captured_at))

    def new_scan(self, rng: np.random.Generator) -> None:
        """Draw the accelerations w_t held over the coming scan (eq. 22)."""
        self._acceleration = rng.normal(0.0, self.accel_noise_std, size=(len(self.state), 2))

    def advance(self, t: float, dt: float, pursuers: np.ndarray | None = None) -> None:
        """Move the evaders alive at ``t`` forward by ``dt``; those leaving the region disappear.

        ``pursuers`` (P, 2) are the pursuers' positions now; smart evaders act on those they
        saw ``reaction_delay_s`` ago (the first positions until then).
        """
        alive = self.alive(t)
        acceleration = self._acceleration[alive]
        e = self.evasion
        if e is not None and pursuers is not None:
            self._seen.append(np.array(pursuers, dtype=float))
            while len(self._seen) > 1 + round(e.reaction_delay_s / dt):
                self._seen.popleft()
            if e.policy == "escape":
                acceleration = acceleration + escape_acceleration(
                    self.state[alive], self._seen[0], sight_range=e.sight_range, accel=e.flee_accel,
                    max_speed=e.max_speed, pursuer_speed=e.pursuer_speed or e.max_speed,
                    extent=self.extent if self.bounded else None)
            else:
                acceleration = acceleration + flee_acceleration(
                    self.state[alive, :2], self._seen[0], e.sight_range, e.flee_accel)
        self.state[alive] = (orbital.step(self.state[alive], acceleration, dt, self.orbit_n) if self.orbit_n
                             else step(self.state[alive], acceleration, dt))
        if e is not None:
            self.state[alive, 2:] = cap_speed(self.state[alive, 2:], e.max_speed)
        if self.bounded:
            self.state[alive] = bounce(self.state[alive], self.extent)
        position = self.state[:, :2]
        outside = alive & np.any((position < 0.0) | (position > self.extent), axis=1)
        self.t_death[outside] = t + dt

    def capture(self, index: int, t: float) -> None:
        self.captured_at[index] = t
