"""Evader motion: the paper's linear model (22), straight lines (Fig. 5), births and deaths.

``evaders.model`` names a registered motion (:mod:`pegsn.registry`, layer ``evaders``): a factory
``Config -> Motion``, the white noise of eq. (22) and, for smart evaders, an evasion policy
(:class:`EvasionPolicy`; the built-in one flees the nearest pursuer seen, :class:`Evasion`).

An evader's white-noise acceleration w_t ~ N(0, q^2 I) is drawn once per scan and held
over the scan's physics steps, so that sampled at the scan instants the motion is
exactly eq. (22) with sampling interval delta = the scan period; between scans it is
the same piecewise-constant acceleration integrated exactly.
"""

from __future__ import annotations

from collections import deque
from dataclasses import dataclass
from typing import Protocol

import numpy as np

from pegsn.config import Config
from pegsn.dynamics import orbital
from pegsn.dynamics.double_integrator import step
from pegsn.registry import entry, register


class EvasionPolicy(Protocol):
    """What smart evaders do about the pursuers: they act on what they saw ``reaction_delay_s`` ago,
    and their speed is capped at ``max_speed`` [m/s]."""

    reaction_delay_s: float
    max_speed: float

    def acceleration(self, evaders: np.ndarray, pursuers: np.ndarray) -> np.ndarray:
        """(n, 2) acceleration [m/s^2] added to eq. (22)'s noise, for evaders (n, 2) [m] that see the
        pursuers (P, 2) [m] where they were ``reaction_delay_s`` ago."""
        ...


@dataclass(frozen=True, kw_only=True)
class Evasion:
    """How smart evaders flee: what they see, how late, how hard, how fast at most."""

    sight_range: float
    reaction_delay_s: float
    flee_accel: float
    max_speed: float

    def acceleration(self, evaders: np.ndarray, pursuers: np.ndarray) -> np.ndarray:
        return flee_acceleration(evaders, pursuers, self.sight_range, self.flee_accel)


@dataclass(frozen=True, kw_only=True)
class Motion:
    """How a game's evaders move: the std of eq. (22)'s white acceleration [m/s^2], and the
    evasion policy of smart evaders (None: they ignore the pursuers)."""

    accel_noise_std: float
    evasion: EvasionPolicy | None = None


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


def cap_speed(velocity: np.ndarray, max_speed: float) -> np.ndarray:
    """Velocities (n, 2) scaled down to at most ``max_speed``."""
    speed = np.linalg.norm(velocity, axis=-1, keepdims=True)
    return velocity * np.minimum(1.0, max_speed / np.maximum(speed, 1e-12))


class EvaderPopulation:
    """All evaders of a game, alive or not yet born, escaped or captured.

    state : (n, 4) [x, y, vx, vy];  t_birth, t_death : (n,) [s] (t_death = inf: lives on)
    captured_at : (n,) capture time, NaN while free.
    An evader disappears when its lifetime ends or when it leaves the region.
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
        evasion: EvasionPolicy | None = None,
        orbit_n: float = 0.0,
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
        motion: Motion = entry("evaders", ev.model).obj(config)
        return cls(
            np.hstack([position, velocity]),
            t_birth,
            t_birth + lifetime,
            accel_noise_std=motion.accel_noise_std,
            width=region.width,
            height=region.height,
            evasion=motion.evasion,
            orbit_n=orbital.mean_motion(config.orbit.altitude_km),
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
        if self.evasion is not None and pursuers is not None:
            self._seen.append(np.array(pursuers, dtype=float))
            while len(self._seen) > 1 + round(self.evasion.reaction_delay_s / dt):
                self._seen.popleft()
            acceleration = acceleration + self.evasion.acceleration(self.state[alive, :2], self._seen[0])
        self.state[alive] = (orbital.step(self.state[alive], acceleration, dt, self.orbit_n) if self.orbit_n
                             else step(self.state[alive], acceleration, dt))
        if self.evasion is not None:
            self.state[alive, 2:] = cap_speed(self.state[alive, 2:], self.evasion.max_speed)
        position = self.state[:, :2]
        outside = alive & np.any((position < 0.0) | (position > self.extent), axis=1)
        self.t_death[outside] = t + dt

    def capture(self, index: int, t: float) -> None:
        self.captured_at[index] = t


def _smart(config: Config) -> Motion:
    ev = config.evaders
    return Motion(accel_noise_std=ev.accel_noise_std, evasion=Evasion(
        sight_range=ev.sight_range, reaction_delay_s=ev.reaction_delay_s, flee_accel=ev.flee_accel,
        max_speed=ev.max_speed))


register("evaders", "linear", lambda config: Motion(accel_noise_std=config.evaders.accel_noise_std))
register("evaders", "straight", lambda config: Motion(accel_noise_std=0.0))
register("evaders", "smart", _smart)
