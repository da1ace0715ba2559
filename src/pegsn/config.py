"""Scenario configuration: a typed schema whose defaults are the paper's section VIII.

Loaded from TOML, overridden by ``section.key=value`` strings, validated by
pydantic. Every mistake becomes one :class:`~pegsn.errors.PegsnError` line that
names the field and what is allowed.

Choices the paper leaves open (documented here, and in the README):

* the scan period ``sim.scan_period_s`` = 1 s: sensing, transport slots and
  tracking all tick once per scan (the ``delta`` of eq. 22);
* the control step ``sim.dt_s`` = 0.1 s (the ``T_d`` of eqs. 15-16);
* a 20 x 20 grid of nodes and 4 supernodes at the quadrant centres;
* the threshold ``network.eta`` = 2, the noise-free signal at range R_s
  (beta is chosen so that beta / (1 + gamma R_s^alpha) = 2);
* one transport delay, eq. (1), lasts ``network.delay_step_s`` = one scan;
* per-axis thrust bound ``pursuers.u_max`` = 0.5 m/s^2 (U^o of eq. 8) and
  energy ``pursuers.energy_budget`` = 500 (E^o of eq. 9, in m^2/s^3);
* Definition 1 asks for equal position and velocity; a capture is counted
  when ``|p_p - p_e| <= pursuers.capture_radius`` (2 m) and
  ``|v_p - v_e| <= pursuers.capture_speed`` (0.5 m/s) hold together.

Values are strict: a number must be a TOML number (``5``, ``0.5``; an integer field takes
no ``5.0``), never a string or a boolean, in a file and in ``--set`` alike. Every size and
duration has a documented finite bound (the ``*_MAX`` constants below, visible in the
schema as each field's ``le``), the scenario must fit its region (:meth:`Config._fits`),
and :func:`estimate` bounds a game's memory and work: above :data:`MEMORY_CAP_BYTES` or
:data:`WORK_CAP` a game is refused unless asked for with ``force`` (``--force``).
"""

from __future__ import annotations

import difflib
import hashlib
import json
import logging
import math
import tomllib
from dataclasses import dataclass
from pathlib import Path
from typing import Any, Literal

import tomli_w
from pydantic import (BaseModel, ConfigDict, Field, SerializeAsAny, ValidationError, ValidationInfo, field_validator,
                      model_validator)

from pegsn.errors import PegsnError

#: Bounds of every size and duration (inclusive). Far beyond any game the paper or a mission
#: study plays, they keep arithmetic finite and turn a typo (``1e308``) into a one-line refusal.
SEED_MAX = 2**63 - 1  # a seed fits a signed 64-bit Parquet column
DURATION_MAX_S = 1e6  # simulated time, lifetimes, delays [s] (about 11.6 days)
HORIZON_MAX_S = 1e4  # planning horizons and hand-over times [s]
STEP_MIN_S, STEP_MAX_S = 1e-4, 3600.0  # control, scan, planning and delay steps [s]
LENGTH_MAX_M = 1e7  # region sides, ranges, radii, margins [m]
SPEED_MAX = 1e4  # [m/s]
ACCEL_MAX = 1e3  # thrust, noise and disturbance accelerations [m/s^2]
GAIN_MAX = 1e12  # weights, gains, masses, energies, signal constants
RATE_MAX = 1e4  # false alarms and births per scan
AGENTS_MAX = 1000  # evaders, pursuers, obstacles
NODES_MAX = 1_000_000  # sensor nodes
SUPERNODES_MAX = 10_000
SCANS_MAX = 10_000  # counts of scans, steps and iterations
ITERATIONS_MAX = 10_000_000  # chain steps, search budgets
LEVELS_MAX = 10_001  # quantisation levels


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False,
                              strict=True)


class SimConfig(_Section):
    seed: int = Field(0, ge=0, le=SEED_MAX, description="the game's seed: every random draw follows from it")
    duration_s: float = Field(200.0, gt=0, le=DURATION_MAX_S, description="longest game [s]; it ends sooner once no evader is left")
    dt_s: float = Field(0.1, ge=STEP_MIN_S, le=STEP_MAX_S, description="control and physics step T_d")
    scan_period_s: float = Field(1.0, ge=STEP_MIN_S, le=STEP_MAX_S, description="sensing / tracking period delta")
    plugins: list[str] = Field(default_factory=list, max_length=100, description=(
        "modules imported before the game is built, which register algorithms (pegsn.register); "
        "a sweep's workers import them too"))

    @model_validator(mode="after")
    def _scan_is_multiple_of_step(self) -> SimConfig:
        ratio = self.scan_period_s / self.dt_s
        if abs(ratio - round(ratio)) > 1e-9 or round(ratio) < 1:
            raise ValueError("sim.scan_period_s: must be a whole multiple of sim.dt_s")
        return self

    @property
    def steps_per_scan(self) -> int:
        return round(self.scan_period_s / self.dt_s)


class RegionConfig(_Section):
    width: float = Field(100.0, gt=0, le=LENGTH_MAX_M, description="the region's extent in x [m]")
    height: float = Field(100.0, gt=0, le=LENGTH_MAX_M, description="the region's extent in y [m]")
    edges: Literal["open", "bounded"] = Field(
        "open", description="open: an evader that leaves the region escapes; bounded: it bounces off the edge")

    @property
    def area(self) -> float:
        return self.width * self.height


class NetworkConfig(_Section):
    n_nodes: int = Field(400, ge=1, le=NODES_MAX, description="sensor nodes (a square number for the grid)")
    deployment: Literal["grid", "uniform"] = Field("grid", description="nodes on a regular grid or uniform at random")
    n_supernodes: int = Field(4, ge=1, le=SUPERNODES_MAX, description="supernodes that relay to the base station")
    r_t: float = Field(20.0, gt=0, le=LENGTH_MAX_M, description="transmission range R_t")
    r_s: float = Field(5.0, gt=0, le=LENGTH_MAX_M, description="sensing range R_s")
    p_d: float = Field(0.95, ge=0.0, le=1.0, description="a node's detection probability of an object within r_s")
    alpha: float = Field(2.0, gt=0, le=10, description="signal decay exponent: z = beta / (1 + gamma d^alpha)")
    gamma: float = Field(1.0, gt=0, le=GAIN_MAX, description="signal decay scale gamma [m^-alpha]")
    beta: float | None = Field(None, gt=0, le=GAIN_MAX, description="default 2 (1 + gamma r_s^alpha)")
    eta: float = Field(2.0, gt=0, le=GAIN_MAX, description="detection threshold on z_i (> 0: fusion weights by z)")
    p_te: float = Field(0.05, ge=0.0, le=1.0, description="per-hop transmission failure")
    p_de: float = Field(0.05, ge=0.0, lt=1.0, description="per-hop delay probability")
    false_alarm_rate: float = Field(1.0, ge=0, le=RATE_MAX, description="mean false alarms per scan")
    delay_step_s: float | None = Field(None, ge=STEP_MIN_S, le=STEP_MAX_S, description="duration of one delay; default a scan")

    @model_validator(mode="after")
    def _ranges(self) -> NetworkConfig:
        if self.r_t < 2 * self.r_s:
            raise ValueError(f"network.r_t: must be >= 2 * network.r_s = {2 * self.r_s:g}, got {self.r_t:g}")
        if self.n_supernodes > self.n_nodes:
            raise ValueError("network.n_supernodes: must be <= network.n_nodes")
        return self

    @property
    def beta_value(self) -> float:
        return self.beta if self.beta is not None else 2.0 * (1.0 + self.gamma * self.r_s**self.alpha)


class EvaderConfig(_Section):
    """``linear``: eq. (22); ``straight``: constant velocity (Fig. 5); ``smart``: eq. (22) plus
    fleeing from the nearest pursuer seen within ``sight_range``, ``reaction_delay_s`` late;
    ``escape``: eq. (22) plus heading for the point of its dominance region that is safest from
    all the pursuers it sees (:func:`pegsn.dynamics.evaders.escape_acceleration`).
    ``speed_ratio`` (needs ``pursuers.max_speed``) sets the smart and escaping evaders' speed bound
    to ``speed_ratio * pursuers.max_speed`` and their acceleration to ``speed_ratio * pursuers.u_max``."""

    count: int = Field(5, ge=0, le=AGENTS_MAX, description="evaders in the game")
    model: str = Field("linear", description="a registered evader motion: linear, straight, smart, escape or a plug-in's")
    speed_min: float = Field(0.2, ge=0, le=SPEED_MAX, description="slowest initial evader speed [m/s]")
    speed_max: float = Field(0.6, ge=0, le=SPEED_MAX, description="fastest initial evader speed [m/s]")
    accel_noise_std: float = Field(0.05, ge=0, le=ACCEL_MAX, description="the truth's sqrt(Q) in eq. (22)")
    appear_within_s: float = Field(0.0, ge=0, le=DURATION_MAX_S, description="births uniform over [0, this]")
    mean_lifetime_s: float | None = Field(None, gt=0, le=DURATION_MAX_S, description="exponential lifetime; None: forever")
    margin: float = Field(15.0, ge=0, le=LENGTH_MAX_M, description="evaders start this far inside the region")
    sight_range: float = Field(20.0, gt=0, le=LENGTH_MAX_M, description="smart evaders see pursuers this close [m]")
    reaction_delay_s: float = Field(1.0, ge=0, le=STEP_MAX_S, description="smart evaders react to what they saw this long ago")
    flee_accel: float = Field(0.6, ge=0, le=ACCEL_MAX, description="smart evaders' acceleration bound [m/s^2]")
    max_speed: float = Field(2.0, gt=0, le=SPEED_MAX, description="smart evaders' speed bound [m/s]")
    speed_ratio: float | None = Field(
        None, gt=0, le=100, description="smart/escape evaders' speed and acceleration over the pursuers' "
        "(pursuers.max_speed, pursuers.u_max); None: max_speed and flee_accel as given")

    @model_validator(mode="after")
    def _speeds(self) -> EvaderConfig:
        if self.speed_max < self.speed_min:
            raise ValueError("evaders.speed_max: must be >= evaders.speed_min")
        return self


class PursuerConfig(_Section):
    count: int = Field(5, ge=0, le=AGENTS_MAX, description="pursuers in the game")
    model: Literal["rigid-body", "double-integrator"] = Field("rigid-body", description="thrust-and-torque vehicle or the abstract double integrator (7)-(9)")
    u_max: float = Field(0.5, gt=0, le=ACCEL_MAX, description="per-axis acceleration bound U^o, eq. (8)")
    energy_budget: float = Field(500.0, gt=0, le=GAIN_MAX, description="E^o of eq. (9); the rigid body gets E = m^2 E^o")
    start: Literal["uniform", "edge"] = Field("edge", description="pursuers start spread along the lower edge or uniform at random")
    capture_radius: float = Field(2.0, gt=0, le=LENGTH_MAX_M, description="capture: within this distance [m] ...")
    capture_speed: float = Field(0.5, gt=0, le=SPEED_MAX, description="... and this relative speed [m/s] (Definition 1)")
    safe_distance: float = Field(1.0, gt=0, le=LENGTH_MAX_M, description="epsilon of section VI")
    mass: float = Field(1.0, ge=1e-6, le=GAIN_MAX, description="m [kg] of eqs. (2)-(3)")
    inertia: float = Field(0.1, ge=1e-9, le=GAIN_MAX, description="I_z [kg m^2] of eq. (4)")
    thrust_max: float | None = Field(None, gt=0, le=GAIN_MAX, description="U_x = U_y [N] of (5); default sqrt(2) m u_max")
    torque_max: float = Field(0.05, gt=0, le=GAIN_MAX, description="U_theta [N m] of (5)")
    thrust_levels: int | None = Field(None, ge=2, le=LEVELS_MAX, description="quantized levels per thruster over [-U, U]")
    disturbance_max: float = Field(0.0, ge=0, le=ACCEL_MAX, description="additive acceleration, uniform per axis [m/s^2]")
    max_speed: float | None = Field(None, gt=0, le=SPEED_MAX,
                                    description="the pursuers' reachable speed [m/s]; None: unbounded")

    @model_validator(mode="after")
    def _thrust_realises_u_max(self) -> PursuerConfig:
        if self.thrust_max is not None and self.u_max > self.thrust_max / (2**0.5 * self.mass) * (1 + 1e-12):
            bound = self.thrust_max / (2**0.5 * self.mass)
            raise ValueError(f"pursuers.u_max: must be <= thrust_max / (sqrt(2) mass) = {bound:g} (eq. 8)")
        return self

    @property
    def thrust_bound(self) -> float:
        """U_x = U_y [N]: ``thrust_max``, or the least that realises ``u_max`` at every attitude (8)."""
        return self.thrust_max if self.thrust_max is not None else 2**0.5 * self.mass * self.u_max


class SensingConfig(_Section):
    """Who senses the evaders: the sensor network (section II.A), the pursuers' on-board sensors
    (the probabilistic PEGs of Hespanha et al. 1999 and Vidal et al. 2002), or both. On-board
    reports travel over the command link (``link.p_loss``, ``link.delay_s``); see
    :mod:`pegsn.network.onboard`."""

    mode: Literal["network", "onboard", "both"] = Field(
        "network", description="who senses the evaders: the sensor network, the pursuers on board, or both")
    onboard_range: float = Field(10.0, gt=0, le=LENGTH_MAX_M, description="R_o [m]: each pursuer senses evaders this close")
    onboard_p_d: float = Field(0.95, ge=0.0, le=1.0, description="on-board detection probability within R_o")
    onboard_noise_std: float = Field(1.25, ge=0, le=LENGTH_MAX_M, description="on-board position noise per axis [m]")
    onboard_false_alarm_rate: float = Field(
        0.05, ge=0, le=RATE_MAX, description="mean false alarms per pursuer and scan, uniform over its disc")


class SearchConfig(_Section):
    """Where pursuers without an evader look when fewer evaders are known than expected
    (:mod:`pegsn.search`): ``none`` (the surplus policy), or the greedy policies of Vidal et al. (2002)
    on the map of undetected evaders."""

    method: Literal["none", "local-max", "global-max"] = Field(
        "none", description="where idle pursuers look while evaders are missing: none (the surplus policy) "
        "or a greedy policy on the search map")
    cell_m: float = Field(5.0, ge=0.1, le=LENGTH_MAX_M, description="the search map's cell [m]")
    reach_s: float = Field(20.0, gt=0, le=DURATION_MAX_S, description="local-max: cells a pursuer reaches from rest within this [s]")


HIERARCHICAL_FROM_NODES = 1600
"""Sensor nodes from which an unset ``tracking.method`` is ``mcmcda-hierarchical``. In the N v N games
of ``benchmarks/bench_hierarchical.py`` (30 s, 400 N / 5 nodes) its tracking time over the flat
chain's was 1.87 at 400 nodes, 1.36 at 800, 0.89 at 1,600, 0.45 at 4,000, 0.08 at 8,000 and 0.16 at
16,000, at a mean GOSPA between 1% better (1,600) and 2.2% worse (16,000) and as many captures or
more (issue 14)."""


class TrackingConfig(_Section):
    """The keys every tracker takes; a method's own keys are in its model (:class:`MCMCDATracking`)."""

    method: str = Field("mcmcda", description=(
        "a registered tracker: gnn, mcmcda, mcmcda-hierarchical or a plug-in's; left unset, mcmcda, and "
        f"mcmcda-hierarchical from {HIERARCHICAL_FROM_NODES:,} network.n_nodes on"))
    accel_noise_std: float = Field(0.15, gt=0, le=ACCEL_MAX, description="the tracker's sqrt(Q), eq. (22)")
    measurement_noise_std: float | None = Field(None, gt=0, le=LENGTH_MAX_M, description="sqrt(R); default r_s / 4")
    gate: float = Field(13.8, gt=0, le=GAIN_MAX, description="chi-square gate on the innovation (2 dof)")
    confirm_hits: int = Field(3, ge=1, le=SCANS_MAX, description="reports before a track is confirmed")
    max_misses: int = Field(4, ge=1, le=SCANS_MAX, description=(
        "scans without report before deletion (mcmcda: each counts log(1 - p_d a) / log(1 - p_d), a the share "
        "of its reports arrived by now)"))
    gospa_c: float = Field(10.0, gt=0, le=LENGTH_MAX_M, description="GOSPA cut-off distance c [m] (tracking quality)")
    gospa_p: float = Field(2.0, ge=1, le=10, description="GOSPA order p")


class MCMCDATracking(TrackingConfig):
    """``tracking.method = "mcmcda"``: the online multi-scan MCMCDA of :mod:`pegsn.tracking.online`."""

    method: str = "mcmcda"
    window: int | None = Field(None, ge=2, le=60, description=(
        "scans in the sliding window; default max(10, max_delay + 2 d_bar + 1), or lag + 1"))
    lag: int | None = Field(None, ge=1, le=59, description=(
        "scans after which a report's association is final (it leaves the window): window - 1; "
        "setting it sets window = lag + 1"))
    max_delay: int | None = Field(
        None, ge=0, le=60, description="scans by which 99% of reports arrive; default from the network's delay model "
        "(eq. 1 over the farthest node's hops), in pegsn track the file's own 99th percentile")
    v0_std: float | None = Field(None, gt=0, le=SPEED_MAX, description="velocity prior of a new track, per axis [m/s]; default evaders.speed_max")
    false_alarm_rate: float | None = Field(None, gt=0, le=RATE_MAX, description="false alarms per scan over the region; default network.false_alarm_rate")
    samples: int | None = Field(None, ge=1, le=ITERATIONS_MAX, description=(
        "chain steps per window; default 1000 (window / 10)^2 for a window of more than 10 scans (the derived "
        "window grows with the delay law), else 1000"))
    d_bar: int | None = Field(None, ge=1, le=60, description=(
        "longest gap between two reports of a track [scans]; default TAC's bound with reports in transit "
        "counted as misses (3 without delay at p_d 0.85, at least 3)"))
    v_bar: float | None = Field(None, gt=0, le=SPEED_MAX, description="neighbourhood speed; default speed_max + sqrt(2) r sqrt(-2 ln 0.001) / delta (a target's reports a scan apart are neighbours with probability 0.999)")
    gamma: float = Field(0.1, gt=0, lt=1, description="stop probability of a growing track")
    p_z: float = Field(0.01, gt=0, lt=1, description="per-scan probability that a track ends")
    birth_rate: float = Field(0.05, gt=0, le=RATE_MAX, description="new targets per scan over the region")
    initial_targets: float | None = Field(None, ge=0, le=RATE_MAX, description=(
        "targets expected already present at the first scan, born until first seen; default birth_rate / p_z "
        "(the stationary mean of the model's births and ends); 0: births only"))
    arrival: list[float] | None = Field(
        None, min_length=1, max_length=61, description="the delay law it assumes: P(a report has arrived within k "
        "scans) for k = 0, 1, ... (1 past the list); default the network's (eq. 1), in pegsn track the file's own")

    @field_validator("arrival")
    @classmethod
    def _a_distribution(cls, value: list[float] | None) -> list[float] | None:
        if value is not None and (min(value) < 0 or max(value) > 1 or any(b < a for a, b in zip(value, value[1:]))):
            raise ValueError("tracking.arrival: must be non-decreasing probabilities in [0, 1]")
        return value


class HierarchicalMCMCDATracking(MCMCDATracking):
    """``tracking.method = "mcmcda-hierarchical"``: one MCMCDA per supernode area (:mod:`pegsn.tracking.hierarchical`)."""

    method: str = "mcmcda-hierarchical"
    overlap: float = Field(10.0, ge=0, le=LENGTH_MAX_M, description="margin each area also sees [m]")


class AssignmentConfig(_Section):
    method: str = Field("bottleneck-min-sum", description=(
        "a registered assigner: bottleneck, bottleneck-min-sum, lexicographic, greedy, energy, apollonius or a plug-in's"))
    hysteresis_s: float | None = Field(
        None, ge=0, le=DURATION_MAX_S, description="keep the assignment unless a new one ends this much sooner; None: re-solve each scan")
    shortage: Literal["subset", "nearest"] = Field(
        "subset", description="fewer pursuers: the subset of least bottleneck, or the paper's nearest evaders")
    surplus: Literal["hold", "standby", "double"] = Field(
        "hold", description="more pursuers: hold still, stand by where new evaders are soonest reached, "
        "or double up on the hardest evaders")


class PlanningConfig(_Section):
    """The keys every planner takes; a method's own keys are in its model (:class:`LatticePlanning`,
    :class:`EncirclePlanning`; ``min-area`` has none of its own). ``margin`` is the planning layer's
    clearance, which the MPC follower's threat field keeps too, whichever planner (if any) runs."""

    method: str = Field("sequential", description="a registered planner: none, sequential, simultaneous, encircle, min-area or a plug-in's")
    margin: float = Field(0.5, ge=0, le=LENGTH_MAX_M, description="the planner keeps pursuers.safe_distance + margin [m]")


class LatticePlanning(PlanningConfig):
    """``planning.method = "sequential"`` or ``"simultaneous"``: the searches on the lattice of held inputs
    of :mod:`pegsn.planning.sequential` and :mod:`pegsn.planning.simultaneous`."""

    method: str = "sequential"
    step_s: float = Field(0.5, ge=STEP_MIN_S, le=STEP_MAX_S, description="h [s]: the planned trajectories' sample and decision step")
    horizon_s: float = Field(30.0, gt=0, le=HORIZON_MAX_S, description="length of the planned trajectories [s] (replanned every scan)")
    lookahead_steps: int = Field(8, ge=1, le=SCANS_MAX, description="L: how long [steps] lower-ranked pursuers' braking paths bind")
    budget: int = Field(10000, ge=1, le=ITERATIONS_MAX, description="lattice nodes each search expands; then it flies the best plan found (its previous plan is one), else its deepest safe prefix")
    scan_budget: int = Field(40000, ge=1, le=ITERATIONS_MAX, description="lattice nodes all the searches of one scan share (each gets at least budget / 16)")
    weight: float = Field(1.5, ge=1, le=100, description="the lattice search's heuristic inflation (a plan costs <= weight x optimum; simultaneous: 1)")
    cell_m: float = Field(2.0, ge=1e-3, le=LENGTH_MAX_M, description="the lattice search keeps one node per step, velocity and position cell [m]")


class EncirclePlanning(PlanningConfig):
    """``planning.method = "encircle"``: the coordinated pursuit of :mod:`pegsn.planning.encircle`."""

    method: str = "encircle"
    ring_m: float = Field(30.0, gt=0, le=LENGTH_MAX_M, description="the blockers' ring radius around the evader, at most [m]")


class FollowingConfig(_Section):
    """The keys every follower takes; a method's own keys are in its model (:class:`MPCFollowing`).
    ``obstacles`` are the scene's: the MPC follower avoids them, the ``none`` follower flies through."""

    method: str = Field("mpc", description="a registered follower: none, mpc or a plug-in's")
    obstacles: list[tuple[float, float, float]] = Field(
        default_factory=list, max_length=AGENTS_MAX, description="static circular obstacles (x, y, radius) [m], seen within sensing_radius")

    @field_validator("obstacles", mode="before")
    @classmethod
    def _triples(cls, value: Any) -> Any:
        """TOML arrays ``[x, y, r]`` are lists: strict validation takes them as the tuples they are."""
        return [tuple(item) if isinstance(item, list) else item for item in value] if isinstance(
            value, list) else value

    @model_validator(mode="after")
    def _obstacle_radii_positive(self) -> FollowingConfig:
        if any(radius <= 0 for _, _, radius in self.obstacles):
            raise ValueError("following.obstacles: every radius must be > 0")
        if any(abs(value) > LENGTH_MAX_M for obstacle in self.obstacles for value in obstacle):
            raise ValueError(f"following.obstacles: every coordinate and radius must be within {LENGTH_MAX_M:g} m")
        return self


class MPCFollowing(FollowingConfig):
    """``following.method = "mpc"``: the model-predictive follower (21) of :mod:`pegsn.following.mpc`."""

    method: str = "mpc"
    step_s: float = Field(0.2, ge=STEP_MIN_S, le=STEP_MAX_S, description="h [s]: the MPC's step, inputs held over it, eq. (21)")
    horizon_steps: int = Field(20, ge=1, le=SCANS_MAX, description="T of eq. (21), in steps of step_s")
    q_track: float = Field(10.0, gt=0, le=GAIN_MAX, description="Q = q I: tracking weight of eq. (21)")
    r_input: float = Field(0.1, gt=0, le=GAIN_MAX, description="R = r I: input weight of eq. (21)")
    p_terminal: float = Field(10.0, ge=0, le=GAIN_MAX, description="P_0 = p0 I: terminal weight of eq. (21)")
    potential_gain: float = Field(20.0, ge=0, le=GAIN_MAX, description="K_j of the potential term q^c of eq. (21) [m^2]")
    sensing_radius: float = Field(20.0, gt=0, le=LENGTH_MAX_M, description="other pursuers within this [m] are seen on board")
    iterations: int = Field(40, ge=1, le=SCANS_MAX, description="gradient iterations per control step")
    handover_s: float = Field(3.0, ge=0, le=HORIZON_MAX_S, description="below this time to capture [s] the capture feedback flies")
    handover_clearance: float = Field(3.0, ge=0, le=LENGTH_MAX_M, description="...unless another pursuer is this close [m]")


class ControlConfig(_Section):
    """The capture controller; a method's own keys are in its model (:class:`RobustControl`)."""

    method: str = Field("robust", description="a registered controller: bang-bang, discrete, robust or a plug-in's")


class RobustControl(ControlConfig):
    """``control.method = "robust"``: the min-max feedback (19) of :mod:`pegsn.control.robust`."""

    method: str = "robust"
    w_bound: float = Field(0.05, ge=0, le=ACCEL_MAX, description="W [m/s^2]: disturbance bound of the robust law (19)")
    z_bound: float = Field(0.5, ge=0, le=LENGTH_MAX_M, description="Z [m]: position-noise bound of (19)")
    n_bound: float = Field(0.1, ge=0, le=SPEED_MAX, description="N [m/s]: velocity-noise bound of (19)")
    levels: int = Field(11, ge=2, le=LEVELS_MAX, description="p: size of the quantized input set U_q of (19)")
    max_over: Literal["corners", "vertices"] = Field("corners", description="(19)'s max: errata 3")


class LinkConfig(_Section):
    """The base station -> pursuer command link (off by default: no loss, no delay)."""

    p_loss: float = Field(0.0, ge=0.0, le=1.0, description="probability a reference message is lost")
    delay_s: float = Field(0.0, ge=0.0, le=DURATION_MAX_S, description="latency of a reference message [s]")


class OrbitConfig(_Section):
    altitude_km: float | None = Field(None, gt=0, le=1e6, description="circular orbit (Clohessy-Wiltshire); None: plane")


#: The sections that name a layer's algorithm (``pegsn.registry.LAYERS``), by section name.
SECTIONS: dict[str, type[_Section]] = {"tracking": TrackingConfig, "assignment": AssignmentConfig,
                                       "planning": PlanningConfig, "following": FollowingConfig,
                                       "control": ControlConfig, "evaders": EvaderConfig}

#: Keys of earlier versions, still accepted and mapped (with a one-line note): section -> old -> new.
RENAMED: dict[str, dict[str, str]] = {
    "tracking": {f"mcmcda_{key}": key for key in
                 ("window", "lag", "max_delay", "v0_std", "false_alarm_rate", "samples", "d_bar", "v_bar",
                  "gamma", "p_z", "birth_rate", "overlap")},
}

log = logging.getLogger("pegsn.config")
_noted: set[str] = set()


def note(text: str) -> None:
    """A one-line note on stderr, once per text and process (an old key mapped, a key ignored)."""
    if text not in _noted:
        _noted.add(text)
        log.warning(text)


def section(name: str, value: Any) -> _Section:
    """Validate the section ``name`` of a layer into the model of the method it names.

    The method (``method``, for ``evaders`` ``model``) must be registered (:mod:`pegsn.registry`);
    its own configuration model, if it has one, takes the section, else the section's common keys
    do. Old keys (:data:`RENAMED`) are mapped with a one-line note; the keys of the layer's other
    registered methods are ignored, with a note unless they hold their defaults (a configuration
    dumped and given another method); anything else unknown is refused.
    """
    from pegsn import registry

    base = SECTIONS[name]
    if isinstance(value, base):
        data = value.model_dump()
    elif isinstance(value, dict):
        data = dict(value)
    else:
        raise ValueError(f"{name}: must be a table of keys")
    key = registry.LAYERS[name][1]
    method = data.setdefault(key, base.model_fields[key].default)
    if not isinstance(method, str):
        raise ValueError(f"{name}.{key}: must be a string, the name of a registered method, got {method!r}")
    try:
        known = registry.entries(name)
        model = registry.entry(name, method).config or base
    except PegsnError as error:
        raise ValueError(str(error)) from None
    if type(value) is model:
        return value
    for old, new in RENAMED.get(name, {}).items():
        if old in data:
            if new in data:
                raise ValueError(f"{name}.{old}: the old name of {name}.{new}; give one of them")
            data[new] = data.pop(old)
            note(f"note: {name}.{old} is now {name}.{new} (the old key is mapped)")
    others = {field: info.default for entry in known.values() if entry.config
              for field, info in entry.config.model_fields.items()}
    for extra in sorted(set(data) - set(model.model_fields)):
        if extra in others:  # a key of another method: dropped, with a note unless it is that method's default
            if data.pop(extra) != others[extra]:
                note(f"note: {name}.{extra} is not a key of {key} {method!r}; ignored")
    try:
        return model.model_validate(data)
    except ValidationError as error:
        problem = error.errors()[0]
        if problem["type"] == "extra_forbidden":
            where = ".".join(str(part) for part in problem["loc"])
            raise ValueError(f"{name}.{where}: unknown key; {_nearest(problem['loc'], model, name)}") from None
        message = _one_line(error)
        raise ValueError(message if message.startswith(f"{name}.") else f"{name}.{message}") from None


def section_models(name: str) -> list[type[_Section]]:
    """The models section ``name`` may take, for introspection (``pegsn config``): its own, and for a
    layer's section each registered method's configuration model besides (in registration order)."""
    if name not in SECTIONS:
        return [Config.model_fields[name].annotation]
    from pegsn import registry

    models = [SECTIONS[name]] + [entry.config for entry in registry.entries(name).values() if entry.config]
    return list(dict.fromkeys(models))


class Config(_Section):
    sim: SimConfig = SimConfig()
    region: RegionConfig = RegionConfig()
    network: NetworkConfig = NetworkConfig()
    sensing: SensingConfig = SensingConfig()
    search: SearchConfig = SearchConfig()
    evaders: SerializeAsAny[EvaderConfig] = EvaderConfig()
    pursuers: PursuerConfig = PursuerConfig()
    tracking: SerializeAsAny[TrackingConfig] = MCMCDATracking()
    assignment: SerializeAsAny[AssignmentConfig] = AssignmentConfig()
    planning: SerializeAsAny[PlanningConfig] = LatticePlanning()
    following: SerializeAsAny[FollowingConfig] = MPCFollowing()
    control: SerializeAsAny[ControlConfig] = RobustControl()
    orbit: OrbitConfig = OrbitConfig()
    link: LinkConfig = LinkConfig()

    @model_validator(mode="before")
    @classmethod
    def _tracker_for_the_network(cls, data: Any) -> Any:
        """``tracking.method`` left unset: ``mcmcda-hierarchical`` from :data:`HIERARCHICAL_FROM_NODES`
        sensor nodes on, else ``mcmcda``."""
        if not isinstance(data, dict):
            return data
        tracking, network = data.get("tracking", {}), data.get("network", {})
        if isinstance(tracking, dict) and "method" not in tracking and isinstance(network, dict):
            nodes = network.get("n_nodes", NetworkConfig.model_fields["n_nodes"].default)
            if isinstance(nodes, int) and nodes >= HIERARCHICAL_FROM_NODES:
                return {**data, "tracking": {**tracking, "method": "mcmcda-hierarchical"}}
        return data

    @field_validator(*SECTIONS, mode="wrap")
    @classmethod
    def _method_model(cls, value: Any, handler: Any, info: ValidationInfo) -> _Section:
        """Each layer's section becomes the model of its method, after ``sim.plugins`` registered theirs."""
        from pegsn import registry

        sim = info.data.get("sim")
        if sim is not None and sim.plugins:
            try:
                registry.load_plugins(sim.plugins)
            except PegsnError as error:
                raise ValueError(str(error)) from None
        return section(info.field_name, value)

    @model_validator(mode="after")
    def _fits(self) -> Config:
        """The region holds a capture disc, the evaders' start margin, and the pursuers' starts
        at least ``pursuers.safe_distance`` (epsilon) apart: along the bottom edge, spacing
        ``width / count``; uniform, a square lattice of spacing epsilon must have room for them."""
        region, pursuers, evaders = self.region, self.pursuers, self.evaders
        side = min(region.width, region.height)
        if side < 2 * pursuers.capture_radius:
            raise ValueError(f"region.{'width' if region.width == side else 'height'}: must be >= 2 * "
                             f"pursuers.capture_radius = {2 * pursuers.capture_radius:g} m, got {side:g}")
        if evaders.count and 2 * evaders.margin >= side:
            raise ValueError(f"evaders.margin: must be < half the region's smaller side ({side / 2:g} m), "
                             f"got {evaders.margin:g}")
        eps = pursuers.safe_distance
        if pursuers.start == "edge":
            room = math.floor(region.width / eps * (1 + 1e-12))
        else:
            room = math.floor(region.width / eps + 1) * math.floor(region.height / eps + 1)
        if pursuers.count > room:
            raise ValueError(f"pursuers.count: at most {room} start {eps:g} m (pursuers.safe_distance) apart "
                             f"in the region (pursuers.start = {pursuers.start!r}), got {pursuers.count}")
        if evaders.speed_ratio is not None and pursuers.max_speed is None:
            raise ValueError("evaders.speed_ratio: needs pursuers.max_speed (the speed it is a ratio to)")
        return self

    @property
    def r_std(self) -> float:
        """Measurement noise standard deviation the tracker assumes (section VIII: R_s / 4)."""
        std = self.tracking.measurement_noise_std
        return std if std is not None else self.network.r_s / 4.0

    @property
    def delay_step_s(self) -> float:
        step = self.network.delay_step_s
        return step if step is not None else self.sim.scan_period_s

    def digest(self) -> str:
        """Short stable hash of the whole configuration (seed included)."""
        text = json.dumps(self.model_dump(mode="json"), sort_keys=True)
        return hashlib.sha256(text.encode()).hexdigest()[:16]

    def to_toml(self) -> str:
        """The whole configuration as TOML (tomli-w) that :func:`load` reads back to an equal value:
        every key, those left unset (``None``, which TOML cannot hold) as commented lines."""
        return _toml_tables(self, [])


def _toml_tables(model: BaseModel, path: list[str]) -> str:
    """``model`` as TOML tables under ``path``: its values, then its unset keys commented, then its
    nested sections, each under its own header."""
    values = model.model_dump(mode="json")
    nested = [name for name in values if isinstance(getattr(model, name), BaseModel)]
    plain = {k: v for k, v in values.items() if k not in nested and v is not None}
    unset = [k for k, v in values.items() if k not in nested and v is None]
    parts = []
    if path:
        body = tomli_w.dumps(plain)
        description = {k: type(model).model_fields[k].description for k in unset}
        parts.append(f"[{'.'.join(path)}]\n" + body + "".join(
            f"# {k} = ...  (unset: {description[k] or 'no value'})\n" for k in unset))
    parts += [_toml_tables(getattr(model, name), [*path, name]) for name in nested]
    return "\n".join(parts)


#: Caps on :func:`estimate`: a game above either is refused unless ``force`` (``--force``).
MEMORY_CAP_BYTES = 4 * 2**30
#: A worst case (every planner search spends its budget): the default game estimates 1.3e8 units
#: and plays in about 10 s, the README's 50 v 50 game 1.2e9, 200 pursuers in a 320 m square 3.5e9;
#: 1000 pursuers for 1000 s (8.7e10) are refused.
WORK_CAP = 5e10


@dataclass(frozen=True)
class Cost:
    """A game's estimated peak memory [bytes] and work [units, ~1e7/s on one core], each split into
    terms keyed by the field that drives it, so a refusal can name that field."""

    memory: dict[str, float]
    work: dict[str, float]

    @property
    def memory_bytes(self) -> float:
        return sum(self.memory.values())

    @property
    def work_units(self) -> float:
        return sum(self.work.values())


def estimate(config: Config) -> Cost:
    """Upper estimates of a game's memory and work over its whole ``sim.duration_s``.

    Memory: the communication graph holds m = n (n - 1) / 2 min(1, pi R_t^2 / area) pairs at
    about 120 bytes each (k-d tree pairs, COO and CSR copies), the k supernodes' breadth-first
    trees 12 k n bytes, and the recorded history 8 bytes per number per scan (2 per evader,
    5 per pursuer, 10 per track); the network term is 1.1-1.3x the measured peak (tests). Work: per control step P followers of horizon x iterations
    x min(P, 10) neighbour terms; per scan the planner's searches, which share ``scan_budget``
    (each at least ``budget / 16``) at a cost per node set by the local density (the frozen paths
    are indexed), the chain's samples x window, and the reports (evaders + false alarms).
    """
    sim, net, e, p = config.sim, config.network, config.evaders.count, config.pursuers.count
    scans, steps = sim.duration_s / sim.scan_period_s, sim.duration_s / sim.dt_s
    n, area = net.n_nodes, config.region.area
    pairs = n * (n - 1) / 2 * min(1.0, math.pi * net.r_t**2 / area)
    memory = {"network.n_nodes": 120 * pairs + 12 * net.n_supernodes * n + 200 * n,
              "sim.duration_s": 8 * scans * (2 * e + 5 * p + 10 * e + net.false_alarm_rate)}
    follow = config.following
    per_pursuer = follow.horizon_steps * follow.iterations * min(p, 10) if isinstance(follow, MPCFollowing) else 10
    plan = 10 * (config.planning.scan_budget + p * config.planning.budget / 16) \
        if isinstance(config.planning, LatticePlanning) else p  # the frozen paths indexed: nodes cost the local density
    mcmcda = 0.0
    if isinstance(config.tracking, MCMCDATracking):
        from pegsn.tracking.online import chain_samples, window_and_lag  # derived (the tracking layer imports this module)

        window = window_and_lag(config)[0]
        mcmcda = chain_samples(config, window) * window
    work = {"pursuers.count": steps * p * per_pursuer + scans * plan,
            "tracking.samples": scans * mcmcda,
            "network.false_alarm_rate": scans * 10 * (e + net.false_alarm_rate) * (1 + config.tracking.confirm_hits)}
    return Cost(memory=memory, work=work)


def check_cost(config: Config) -> None:
    """Refuse, in one line naming the field that drives it, a game whose :func:`estimate` is above a cap."""
    cost = estimate(config)
    for total, cap, terms, what in ((cost.memory_bytes, MEMORY_CAP_BYTES, cost.memory, "memory"),
                                    (cost.work_units, WORK_CAP, cost.work, "work")):
        if total > cap:
            key = max(terms, key=terms.get)
            amount = f"{total / 2**30:.3g} GiB" if what == "memory" else f"{total:.3g} units"
            limit = f"{cap / 2**30:g} GiB" if what == "memory" else f"{cap:.3g} units"
            raise PegsnError(f"{key}: the game needs about {amount} of {what}, above the cap of {limit} "
                             "(see pegsn.config.estimate); pass --force to play it anyway")


def parse_override(text: str) -> tuple[list[str], Any]:
    """Split ``section.key=value`` into its key path and a TOML-typed value (bare words are strings)."""
    if "=" not in text:
        raise PegsnError(f"--set {text}: expected section.key=value")
    key, raw = (part.strip() for part in text.split("=", 1))
    path = key.split(".")
    if len(path) != 2 or not all(path):
        raise PegsnError(f"--set {text}: the key must be section.key, e.g. network.p_d")
    try:
        value = tomllib.loads(f"v = {raw}")["v"]
    except tomllib.TOMLDecodeError:
        value = raw
    return path, value


def build(data: dict[str, Any] | None = None, overrides: list[str] = (), seed: int | None = None, *,
          force: bool = False) -> Config:
    """Validate plain data plus overrides (and an optional seed) into a :class:`Config`.

    Unless ``force``, a configuration above the caps of :func:`check_cost` is refused too.
    """
    merged: dict[str, Any] = {k: dict(v) if isinstance(v, dict) else v for k, v in (data or {}).items()}
    for text in overrides:
        (section, key), value = parse_override(text)
        if not isinstance(merged.setdefault(section, {}), dict):
            raise PegsnError(f"{section}: must be a table of keys")
        merged[section][key] = value
    if seed is not None:
        merged.setdefault("sim", {})["seed"] = seed
    try:
        config = Config.model_validate(merged)
    except ValidationError as error:
        raise PegsnError(_one_line(error)) from None
    if not force:
        check_cost(config)
    return config


def load(path: str | Path | None = None, overrides: list[str] = (), seed: int | None = None, *,
         force: bool = False) -> Config:
    """Read a TOML scenario file (or the defaults when ``path`` is None) and apply overrides (see :func:`build`)."""
    data: dict[str, Any] = {}
    if path is not None:
        try:
            data = tomllib.loads(Path(path).read_text())
        except OSError as error:
            raise PegsnError(f"{path}: cannot read the configuration file ({error.strerror})") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
            raise PegsnError(f"{path}: not valid TOML ({error})") from None
    return build(data, overrides, seed, force=force)


def _nearest(loc: tuple, model: type[BaseModel] = Config, section: str = "") -> str:
    """The valid keys closest in spelling to an unknown one at ``loc`` of ``model`` (a layer's method
    model under ``section``), as advice for its error line."""
    for part in loc[:-1]:
        field = model.model_fields.get(str(part))
        default = field.default if field is not None else None
        if not isinstance(default, BaseModel):
            break
        model = type(default)
    names = list(model.model_fields)
    prefix = ".".join([section] * bool(section) + [str(part) for part in loc[:-1]])
    close = difflib.get_close_matches(str(loc[-1]), names, n=3, cutoff=0.6)
    if close:
        return "did you mean " + " or ".join(f"{prefix + '.' if prefix else ''}{name}" for name in close) + \
            "? (`pegsn config` lists every key)"
    return f"the keys{' of ' + prefix if prefix else ''} are {', '.join(names)} (`pegsn config` lists every key)"


def _one_line(error: ValidationError) -> str:
    """The first validation problem as ``field: what is allowed, got value``."""
    problem = error.errors()[0]
    field = ".".join(str(part) for part in problem["loc"])
    message = problem["msg"].removeprefix("Value error, ")
    if problem["type"] == "extra_forbidden":
        return f"{field}: unknown key; {_nearest(problem['loc'])}"
    if message.split(":")[0].count(".") == 1 and ":" in message:
        return message  # a cross-field check already names its field
    got = problem.get("input")
    suffix = f", got {got!r}" if got is not None and not isinstance(got, dict) else ""
    return f"{field}: {message}{suffix}" if field else f"{message}{suffix}"
