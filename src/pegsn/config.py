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
"""

from __future__ import annotations

import hashlib
import json
import tomllib
from pathlib import Path
from typing import Any, Literal

from pydantic import BaseModel, ConfigDict, Field, ValidationError, model_validator

from pegsn.errors import PegsnError

Probability = Field(ge=0.0, le=1.0)


class _Section(BaseModel):
    model_config = ConfigDict(extra="forbid", frozen=True, validate_default=True, allow_inf_nan=False)


class SimConfig(_Section):
    seed: int = Field(0, ge=0)
    duration_s: float = Field(200.0, gt=0)
    dt_s: float = Field(0.1, gt=0, description="control and physics step T_d")
    scan_period_s: float = Field(1.0, gt=0, description="sensing / tracking period delta")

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
    width: float = Field(100.0, gt=0)
    height: float = Field(100.0, gt=0)
    edges: Literal["open", "bounded"] = Field(
        "open", description="open: an evader that leaves the region escapes; bounded: it bounces off the edge")

    @property
    def area(self) -> float:
        return self.width * self.height


class NetworkConfig(_Section):
    n_nodes: int = Field(400, ge=1)
    deployment: Literal["grid", "uniform"] = "grid"
    n_supernodes: int = Field(4, ge=1)
    r_t: float = Field(20.0, gt=0, description="transmission range R_t")
    r_s: float = Field(5.0, gt=0, description="sensing range R_s")
    p_d: float = Field(0.95, ge=0.0, le=1.0)
    alpha: float = Field(2.0, gt=0)
    gamma: float = Field(1.0, gt=0)
    beta: float | None = Field(None, gt=0, description="default 2 (1 + gamma r_s^alpha)")
    eta: float = Field(2.0, gt=0, description="detection threshold on z_i (> 0: fusion weights by z)")
    p_te: float = Field(0.05, ge=0.0, le=1.0, description="per-hop transmission failure")
    p_de: float = Field(0.05, ge=0.0, lt=1.0, description="per-hop delay probability")
    false_alarm_rate: float = Field(1.0, ge=0, description="mean false alarms per scan")
    delay_step_s: float | None = Field(None, gt=0, description="duration of one delay; default a scan")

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

    count: int = Field(5, ge=0)
    model: Literal["linear", "straight", "smart", "escape"] = "linear"
    speed_min: float = Field(0.2, ge=0)
    speed_max: float = Field(0.6, ge=0)
    accel_noise_std: float = Field(0.05, ge=0, description="the truth's sqrt(Q) in eq. (22)")
    appear_within_s: float = Field(0.0, ge=0, description="births uniform over [0, this]")
    mean_lifetime_s: float | None = Field(None, gt=0, description="exponential lifetime; None: forever")
    margin: float = Field(15.0, ge=0, description="evaders start this far inside the region")
    sight_range: float = Field(20.0, gt=0, description="smart evaders see pursuers this close [m]")
    reaction_delay_s: float = Field(1.0, ge=0, description="smart evaders react to what they saw this long ago")
    flee_accel: float = Field(0.6, ge=0, description="smart evaders' acceleration bound [m/s^2]")
    max_speed: float = Field(2.0, gt=0, description="smart evaders' speed bound [m/s]")
    speed_ratio: float | None = Field(
        None, gt=0, description="smart/escape evaders' speed and acceleration over the pursuers' "
        "(pursuers.max_speed, pursuers.u_max); None: max_speed and flee_accel as given")

    @model_validator(mode="after")
    def _speeds(self) -> EvaderConfig:
        if self.speed_max < self.speed_min:
            raise ValueError("evaders.speed_max: must be >= evaders.speed_min")
        return self


class PursuerConfig(_Section):
    count: int = Field(5, ge=0)
    model: Literal["rigid-body", "double-integrator"] = "rigid-body"
    u_max: float = Field(0.5, gt=0, description="per-axis acceleration bound U^o, eq. (8)")
    energy_budget: float = Field(500.0, gt=0, description="E^o of eq. (9); the rigid body gets E = m^2 E^o")
    start: Literal["uniform", "edge"] = "edge"
    capture_radius: float = Field(2.0, gt=0)
    capture_speed: float = Field(0.5, gt=0)
    safe_distance: float = Field(1.0, gt=0, description="epsilon of section VI")
    mass: float = Field(1.0, gt=0, description="m [kg] of eqs. (2)-(3)")
    inertia: float = Field(0.1, gt=0, description="I_z [kg m^2] of eq. (4)")
    thrust_max: float | None = Field(None, gt=0, description="U_x = U_y [N] of (5); default sqrt(2) m u_max")
    torque_max: float = Field(0.05, gt=0, description="U_theta [N m] of (5)")
    thrust_levels: int | None = Field(None, ge=2, description="quantized levels per thruster over [-U, U]")
    disturbance_max: float = Field(0.0, ge=0, description="additive acceleration, uniform per axis [m/s^2]")
    max_speed: float | None = Field(None, gt=0, description="the pursuers' reachable speed [m/s]; None: unbounded")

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

    mode: Literal["network", "onboard", "both"] = "network"
    onboard_range: float = Field(10.0, gt=0, description="R_o [m]: each pursuer senses evaders this close")
    onboard_p_d: float = Field(0.95, ge=0.0, le=1.0, description="on-board detection probability within R_o")
    onboard_noise_std: float = Field(1.25, ge=0, description="on-board position noise per axis [m]")
    onboard_false_alarm_rate: float = Field(
        0.05, ge=0, description="mean false alarms per pursuer and scan, uniform over its disc")


class SearchConfig(_Section):
    """Where pursuers without an evader look when fewer evaders are known than expected
    (:mod:`pegsn.search`): ``none`` (the surplus policy), or the greedy policies of Vidal et al. (2002)
    on the map of undetected evaders."""

    method: Literal["none", "local-max", "global-max"] = "none"
    cell_m: float = Field(5.0, gt=0, description="the search map's cell [m]")
    reach_s: float = Field(20.0, gt=0, description="local-max: cells a pursuer reaches from rest within this [s]")


class TrackingConfig(_Section):
    method: Literal["gnn", "mcmcda", "mcmcda-hierarchical"] = "mcmcda"
    accel_noise_std: float = Field(0.15, gt=0, description="the tracker's sqrt(Q), eq. (22)")
    measurement_noise_std: float | None = Field(None, gt=0, description="sqrt(R); default r_s / 4")
    gate: float = Field(13.8, gt=0, description="chi-square gate on the innovation (2 dof)")
    confirm_hits: int = Field(3, ge=1, description="reports before a track is confirmed")
    max_misses: int = Field(4, ge=1, description="scans without report before deletion")
    gospa_c: float = Field(10.0, gt=0)
    gospa_p: float = Field(2.0, ge=1)
    mcmcda_window: int = Field(10, ge=2, le=60, description="scans in the sliding window")
    mcmcda_samples: int = Field(1000, ge=1, description="chain steps per window")
    mcmcda_d_bar: int = Field(3, ge=1, description="longest gap between two reports of a track [scans]")
    mcmcda_v_bar: float | None = Field(None, gt=0, description="neighbourhood speed; default speed_max + 4 r / delta")
    mcmcda_gamma: float = Field(0.1, gt=0, lt=1, description="stop probability of a growing track")
    mcmcda_p_z: float = Field(0.01, gt=0, lt=1, description="per-scan probability that a track ends")
    mcmcda_birth_rate: float = Field(0.05, gt=0, description="new targets per scan over the region")
    mcmcda_overlap: float = Field(10.0, ge=0, description="hierarchical: margin each area also sees [m]")


class AssignmentConfig(_Section):
    method: Literal["bottleneck", "bottleneck-min-sum", "lexicographic", "greedy", "energy", "apollonius"] = (
        "bottleneck-min-sum")
    hysteresis_s: float | None = Field(
        None, ge=0, description="keep the assignment unless a new one ends this much sooner; None: re-solve each scan")
    shortage: Literal["subset", "nearest"] = Field(
        "subset", description="fewer pursuers: the subset of least bottleneck, or the paper's nearest evaders")
    surplus: Literal["hold", "standby", "double"] = Field(
        "hold", description="more pursuers: hold still, stand by where new evaders are soonest reached, "
        "or double up on the hardest evaders")


class PlanningConfig(_Section):
    method: Literal["none", "sequential", "simultaneous", "encircle"] = "sequential"
    step_s: float = Field(0.5, gt=0, description="h [s]: the planned trajectories' sample and decision step")
    horizon_s: float = Field(30.0, gt=0, description="length of the planned trajectories [s] (replanned every scan)")
    lookahead_steps: int = Field(8, ge=1, description="L: how long [steps] lower-ranked pursuers' braking paths bind")
    margin: float = Field(0.5, ge=0, description="the planner keeps pursuers.safe_distance + margin [m]")
    budget: int = Field(10000, ge=1, description="lattice nodes each search expands before it flies its deepest safe prefix")
    weight: float = Field(1.5, ge=1, description="the lattice search's heuristic inflation (a plan costs <= weight x optimum)")
    cell_m: float = Field(2.0, gt=0, description="the lattice search keeps one node per step, velocity and position cell [m]")
    ring_m: float = Field(10.0, gt=0, description="encircle: the blockers' ring radius around the evader, at most [m]")


class FollowingConfig(_Section):
    method: Literal["none", "mpc"] = "mpc"
    step_s: float = Field(0.2, gt=0, description="h [s]: the MPC's step, inputs held over it, eq. (21)")
    horizon_steps: int = Field(20, ge=1, description="T of eq. (21), in steps of step_s")
    q_track: float = Field(10.0, gt=0, description="Q = q I: tracking weight of eq. (21)")
    r_input: float = Field(0.1, gt=0, description="R = r I: input weight of eq. (21)")
    p_terminal: float = Field(10.0, ge=0, description="P_0 = p0 I: terminal weight of eq. (21)")
    potential_gain: float = Field(20.0, ge=0, description="K_j of the potential term q^c of eq. (21) [m^2]")
    sensing_radius: float = Field(20.0, gt=0, description="other pursuers within this [m] are seen on board")
    iterations: int = Field(40, ge=1, description="gradient iterations per control step")
    handover_s: float = Field(3.0, ge=0, description="below this time to capture [s] the capture feedback flies")
    handover_clearance: float = Field(3.0, ge=0, description="...unless another pursuer is this close [m]")
    obstacles: list[tuple[float, float, float]] = Field(
        default_factory=list, description="static circular obstacles (x, y, radius) [m], seen within sensing_radius")

    @model_validator(mode="after")
    def _obstacle_radii_positive(self) -> FollowingConfig:
        if any(radius <= 0 for _, _, radius in self.obstacles):
            raise ValueError("following.obstacles: every radius must be > 0")
        return self


class ControlConfig(_Section):
    method: Literal["bang-bang", "discrete", "robust"] = "robust"
    w_bound: float = Field(0.05, ge=0, description="W [m/s^2]: disturbance bound of the robust law (19)")
    z_bound: float = Field(0.5, ge=0, description="Z [m]: position-noise bound of (19)")
    n_bound: float = Field(0.1, ge=0, description="N [m/s]: velocity-noise bound of (19)")
    levels: int = Field(11, ge=2, description="p: size of the quantized input set U_q of (19)")
    max_over: Literal["corners", "vertices"] = Field("corners", description="(19)'s max: errata 3")


class LinkConfig(_Section):
    """The base station -> pursuer command link (off by default: no loss, no delay)."""

    p_loss: float = Field(0.0, ge=0.0, le=1.0, description="probability a reference message is lost")
    delay_s: float = Field(0.0, ge=0.0, description="latency of a reference message [s]")


class OrbitConfig(_Section):
    altitude_km: float | None = Field(None, gt=0, description="circular orbit (Clohessy-Wiltshire); None: plane")


class Config(_Section):
    sim: SimConfig = SimConfig()
    region: RegionConfig = RegionConfig()
    network: NetworkConfig = NetworkConfig()
    sensing: SensingConfig = SensingConfig()
    search: SearchConfig = SearchConfig()
    evaders: EvaderConfig = EvaderConfig()
    pursuers: PursuerConfig = PursuerConfig()
    tracking: TrackingConfig = TrackingConfig()
    assignment: AssignmentConfig = AssignmentConfig()
    planning: PlanningConfig = PlanningConfig()
    following: FollowingConfig = FollowingConfig()
    control: ControlConfig = ControlConfig()
    orbit: OrbitConfig = OrbitConfig()
    link: LinkConfig = LinkConfig()

    @model_validator(mode="after")
    def _speed_ratio_needs_pursuer_speed(self) -> Config:
        if self.evaders.speed_ratio is not None and self.pursuers.max_speed is None:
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
        """The configuration as TOML text that :func:`load` reads back to an equal value."""
        lines: list[str] = []
        for section, values in self.model_dump(mode="json").items():
            lines.append(f"[{section}]")
            lines += [f"{key} = {_toml_value(value)}" for key, value in values.items() if value is not None]
            lines.append("")
        return "\n".join(lines)


def _toml_value(value: Any) -> str:
    if isinstance(value, bool):
        return "true" if value else "false"
    if isinstance(value, str):
        return json.dumps(value)
    if isinstance(value, float):
        return repr(value) if value == value and abs(value) != float("inf") else ("inf" if value > 0 else "-inf")
    return str(value)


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


def build(data: dict[str, Any] | None = None, overrides: list[str] = (), seed: int | None = None) -> Config:
    """Validate plain data plus overrides (and an optional seed) into a :class:`Config`."""
    merged: dict[str, Any] = {k: dict(v) if isinstance(v, dict) else v for k, v in (data or {}).items()}
    for text in overrides:
        (section, key), value = parse_override(text)
        if not isinstance(merged.setdefault(section, {}), dict):
            raise PegsnError(f"{section}: must be a table of keys")
        merged[section][key] = value
    if seed is not None:
        merged.setdefault("sim", {})["seed"] = seed
    try:
        return Config.model_validate(merged)
    except ValidationError as error:
        raise PegsnError(_one_line(error)) from None


def load(path: str | Path | None = None, overrides: list[str] = (), seed: int | None = None) -> Config:
    """Read a TOML scenario file (or the defaults when ``path`` is None) and apply overrides."""
    data: dict[str, Any] = {}
    if path is not None:
        try:
            data = tomllib.loads(Path(path).read_text())
        except OSError as error:
            raise PegsnError(f"{path}: cannot read the configuration file ({error.strerror})") from None
        except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
            raise PegsnError(f"{path}: not valid TOML ({error})") from None
    return build(data, overrides, seed)


def _one_line(error: ValidationError) -> str:
    """The first validation problem as ``field: what is allowed, got value``."""
    problem = error.errors()[0]
    field = ".".join(str(part) for part in problem["loc"])
    message = problem["msg"].removeprefix("Value error, ")
    if problem["type"] == "extra_forbidden":
        return f"{field}: unknown key (check the spelling against `pegsn run --help`)"
    if message.split(":")[0].count(".") == 1 and ":" in message:
        return message  # a cross-field check already names its field
    got = problem.get("input")
    suffix = f", got {got!r}" if got is not None and not isinstance(got, dict) else ""
    return f"{field}: {message}{suffix}" if field else f"{message}{suffix}"
