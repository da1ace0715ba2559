"""Monte Carlo sweeps: a grid of configuration overrides times a set of seeds, played on Dask.

A sweep file (TOML) names::

    base = "scenario.toml"        # optional, relative to the sweep file; default: section VIII
    seeds = 100                   # seeds seed_start, ..., seed_start + seeds - 1
    seed_start = 0
    compare = "assignment.method" # optional: the key `pegsn report` pairs by default

    [set]                         # overrides applied to every game
    sim.duration_s = 120

    [grid]                        # Cartesian product of these values ...
    assignment.method = ["greedy", "bottleneck"]

    [[points]]                    # ... times this list of override sets (default: one empty set)
    evaders.count = 3
    pursuers.count = 3

Every (point, seed) is one game, ``pegsn.sim.run(config).summary()``. Seed ``s`` is the same
at every point, so every layer sees the same random streams (``sim.game.component_rngs``):
the comparison of two points is paired, game by game (common random numbers).

Games run on ``dask.distributed``: a ``LocalCluster`` of worker processes, or an existing
cluster by address. Rows stream to ``OUT/parts/*.parquet`` as games finish (each part
written atomically) and are merged into ``OUT/results.parquet``, sorted by (point, seed),
when the sweep ends or is interrupted. Rows are keyed by (point, seed): the merged file holds
each game once, a successful row winning over a failed one.

The file's metadata records the sweep's specification and its hash (:meth:`Sweep.fingerprint`:
the sweep file's keys and the base configuration's values). ``resume`` replays the games not
yet recorded and those that failed (listed in :attr:`SweepOutcome.retried`), and refuses, in one
line naming what changed, a specification that is not the recorded one. The single change it
takes, and only when asked (``extend``, ``--extend``), is more ``seeds``, whose games then
extend every point (:attr:`SweepOutcome.extended`). A recorded game whose
configuration hash differs (a pegsn with other defaults) is refused the same way.

Each game has a time limit (``game_timeout_s``, ``--game-timeout``, default
:data:`GAME_TIMEOUT_S`): past it the game is stopped in its worker and recorded as failed. A
game whose worker dies is rescheduled by the scheduler on another worker, and the client keeps
the first result of each game only. A future that can never complete is recorded as failed, so a
sweep always ends: a lost task, and, once no game has finished for a time limit plus
:data:`STALL_GRACE_S`, the games being executed (stuck where the limit cannot reach), or every
pending game when no worker is executing any. A worker thread stuck in compiled code stays
stuck until its worker is restarted. ``pegsn sweep`` exits with :data:`EXIT_FAILED_GAMES` when any game failed.
"""

from __future__ import annotations

import ctypes
import functools
import hashlib
import itertools
import json
import logging
import os
import secrets
import threading
import time
import tomllib
import traceback
from collections.abc import Callable, Iterator
from contextlib import contextmanager, nullcontext
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import pyarrow as pa
import pyarrow.parquet as pq
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator, model_validator

import pegsn
from pegsn import config as configuration
from pegsn import output
from pegsn.config import Config
from pegsn.errors import PegsnError

RESULTS = "results.parquet"
PARTS = "parts"
SWEEP_FILE = "sweep.toml"
SPEC_METADATA_KEY = b"pegsn.sweep"
#: The hash of :meth:`Sweep.fingerprint`, and the fingerprint itself (JSON), in the file's metadata.
SPEC_HASH_KEY, FINGERPRINT_KEY = b"pegsn.sweep.hash", b"pegsn.sweep.fingerprint"
#: Default per-game time limit [s] of ``--game-timeout``.
GAME_TIMEOUT_S = 600.0
#: How much longer than a time limit the client waits for any game to finish before it gives up [s].
STALL_GRACE_S = 120.0
#: How often the client polls for finished games, and after how long without one it checks for lost tasks [s].
POLL_S, LOST_CHECK_S = 0.05, 5.0
#: Most games one sweep may hold (every game is a row and a task).
GAMES_MAX = 1_000_000
#: ``pegsn sweep``'s exit status when any game failed (its row holds the error; --resume retries it).
EXIT_FAILED_GAMES = 3
#: Bookkeeping columns of every row, before the overrides and the metrics.
HEAD = ("point", "label", "seed", "config_hash", "version", "error")


def flatten(data: dict[str, Any], prefix: str = "") -> dict[str, Any]:
    """``{"a": {"b": 1}}`` -> ``{"a.b": 1}``: TOML's dotted keys back to ``section.key`` strings."""
    flat: dict[str, Any] = {}
    for key, value in data.items():
        name = f"{prefix}{key}"
        if isinstance(value, dict):
            flat.update(flatten(value, f"{name}."))
        else:
            flat[name] = value
    return flat


class SweepSpec(BaseModel):
    """The sweep file's schema. Override keys are ``section.key`` of :class:`pegsn.config.Config`."""

    model_config = ConfigDict(extra="forbid", frozen=True, populate_by_name=True)

    base: str | None = Field(None, description="configuration TOML, relative to the sweep file")
    seeds: int = Field(ge=1, le=GAMES_MAX, strict=True, description="number of seeds per point")
    seed_start: int = Field(0, ge=0, le=configuration.SEED_MAX, strict=True)
    compare: str | None = Field(None, description="override key that `pegsn report` pairs by")
    common: dict[str, Any] = Field(default_factory=dict, alias="set")
    grid: dict[str, list[Any]] = Field(default_factory=dict)
    points: list[dict[str, Any]] = Field(default_factory=list)

    @field_validator("common", "grid", mode="before")
    @classmethod
    def _flat_table(cls, value: Any) -> Any:
        return flatten(value) if isinstance(value, dict) else value

    @field_validator("points", mode="before")
    @classmethod
    def _flat_tables(cls, value: Any) -> Any:
        return [flatten(item) if isinstance(item, dict) else item for item in value] if isinstance(
            value, list) else value

    @field_validator("grid")
    @classmethod
    def _non_empty_lists(cls, grid: dict[str, list[Any]]) -> dict[str, list[Any]]:
        for key, values in grid.items():
            if not values:
                raise ValueError(f"grid.{key}: needs at least one value")
        return grid

    @model_validator(mode="after")
    def _sizes(self) -> SweepSpec:
        if self.seed_start + self.seeds - 1 > configuration.SEED_MAX:
            raise ValueError(f"seed_start: the last seed, seed_start + seeds - 1, must be <= {configuration.SEED_MAX}")
        points = max(len(self.points), 1) * functools.reduce(lambda a, b: a * len(b), self.grid.values(), 1)
        if points * self.seeds > GAMES_MAX:
            raise ValueError(f"seeds: {points} points x {self.seeds} seeds is more than {GAMES_MAX} games")
        return self

    def point_overrides(self) -> list[dict[str, Any]]:
        """The overrides of every grid point: each entry of ``points`` times the grid's product."""
        keys = list(self.grid)
        combos = [dict(zip(keys, values)) for values in itertools.product(*self.grid.values())]
        return [{**listed, **combo} for listed in (self.points or [{}]) for combo in combos]

    @property
    def seed_values(self) -> range:
        return range(self.seed_start, self.seed_start + self.seeds)


@dataclass(frozen=True, kw_only=True)
class Game:
    """One (point, seed) of a sweep: its configuration and the row head it is recorded under.

    The configuration is the point's, validated once, with this seed: made when asked for, so a
    sweep of many seeds holds one configuration per point, not per game.
    """

    point: int
    label: str
    overrides: dict[str, Any]
    point_config: Config
    seed: int

    @property
    def config(self) -> Config:
        return self.point_config.model_copy(update={"sim": self.point_config.sim.model_copy(update={"seed": self.seed})})

    @functools.cached_property
    def config_hash(self) -> str:
        return self.config.digest()

    def head(self) -> dict[str, Any]:
        return {"point": self.point, "label": self.label, "seed": self.seed, "config_hash": self.config_hash,
                "version": pegsn.__version__, "error": None, **self.overrides}


@dataclass(frozen=True, kw_only=True)
class Sweep:
    """A validated sweep: its spec, its games in (point, seed) order, the source file's text."""

    spec: SweepSpec
    games: list[Game]
    text: str = ""
    base: dict[str, Any] = field(default_factory=dict)

    @property
    def override_keys(self) -> list[str]:
        return list(dict.fromkeys(key for game in self.games for key in game.overrides))

    def fingerprint(self) -> dict[str, Any]:
        """What the results depend on: the sweep file's keys, with the base configuration's values
        in place of its file name (an edited base file is a changed sweep)."""
        spec = self.spec.model_dump(mode="json", by_alias=True, exclude={"base"})
        return {**spec, "base": self.base}

    def digest(self) -> str:
        """Short stable hash of :meth:`fingerprint`."""
        return hashlib.sha256(json.dumps(self.fingerprint(), sort_keys=True).encode()).hexdigest()[:16]


def _merged(base: dict[str, Any], overrides: dict[str, Any]) -> dict[str, Any]:
    data = {section: dict(values) if isinstance(values, dict) else values for section, values in base.items()}
    for key, value in overrides.items():
        section, _, name = key.partition(".")
        if not name or "." in name:
            raise PegsnError(f"{key}: an override key must be section.key, e.g. network.p_d")
        if not isinstance(data.setdefault(section, {}), dict):
            raise PegsnError(f"{section}: must be a table of keys")
        data[section][name] = value
    return data


def label_of(overrides: dict[str, Any]) -> str:
    """``key=value`` pairs of a point, space separated (``"(base)"`` for none)."""
    return " ".join(f"{key}={value}" for key, value in overrides.items()) or "(base)"


def build_sweep(spec: SweepSpec, base_dir: Path = Path("."), text: str = "", *, force: bool = False) -> Sweep:
    """Validate every point's configuration and expand the (point, seed) games, point-major.

    ``force``: accept games above the caps of :func:`pegsn.config.check_cost`."""
    base_values = configuration.load(base_dir / spec.base, force=True).model_dump(mode="json") if spec.base else {}
    base = _merged(base_values, spec.common)
    games: list[Game] = []
    seen: dict[str, int] = {}
    for point, overrides in enumerate(spec.point_overrides()):
        label = label_of(overrides)
        data = _merged(base, overrides)
        try:
            config = configuration.build(data, seed=spec.seed_start, force=force)
        except PegsnError as error:
            raise PegsnError(f"point {point} ({label}): {error}") from None
        first = config.digest()
        if first in seen:
            raise PegsnError(f"point {point} ({label}): the same configuration as point {seen[first]}")
        seen[first] = point
        games += [Game(point=point, label=label, overrides=overrides, point_config=config, seed=seed)
                  for seed in spec.seed_values]
    keys = {key for game in games for key in game.overrides}
    if spec.compare is not None and spec.compare not in keys:
        raise PegsnError(f"compare: {spec.compare!r} is not an override key; choose one of {sorted(keys)}")
    return Sweep(spec=spec, games=games, text=text, base=base_values)


def load_sweep(path: str | Path, *, force: bool = False) -> Sweep:
    """Read and validate a sweep file; every mistake is one :class:`PegsnError` line."""
    path = Path(path)
    try:
        text = path.read_text()
        data = tomllib.loads(text)
    except OSError as error:
        raise PegsnError(f"{path}: cannot read the sweep file ({error.strerror})") from None
    except (tomllib.TOMLDecodeError, UnicodeDecodeError) as error:
        raise PegsnError(f"{path}: not valid TOML ({error})") from None
    try:
        spec = SweepSpec.model_validate(data)
    except ValidationError as error:
        raise PegsnError(f"{path}: {configuration._one_line(error)}") from None
    return build_sweep(spec, path.parent, text, force=force)


# ----------------------------------------------------------------------------- playing a game


def default_game(config: Config) -> dict[str, Any]:
    """One game's metrics: the JSON object of ``pegsn run --json``."""
    from pegsn.sim import run

    return run(config).summary()


class GameTimeout(BaseException):
    """A game ran past its time limit (raised inside the game's thread by :func:`time_limit`).

    A ``BaseException``, like ``KeyboardInterrupt``: the limit is raised once, and a game or a
    plug-in layer that catches ``Exception`` must not swallow it and play on."""


@contextmanager
def time_limit(seconds: float | None):
    """Raise :class:`GameTimeout` in the calling thread once ``seconds`` of wall time have passed.

    A timer thread raises it asynchronously (``PyThreadState_SetAsyncExc``), so it works in a Dask
    worker's thread, where signals cannot: the game stops at its next Python instruction (a
    compiled kernel finishes its call first). A pending raise is withdrawn if the block ends first.
    """
    if seconds is None:
        yield
        return
    thread, lock, state = threading.get_ident(), threading.Lock(), {"open": True, "fired": False}

    def fire() -> None:
        with lock:
            if state["open"]:
                state["fired"] = True
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread), ctypes.py_object(GameTimeout))

    timer = threading.Timer(seconds, fire)
    timer.daemon = True
    timer.start()
    try:
        yield
    finally:
        with lock:
            state["open"] = False
            if state["fired"]:  # raised, or still pending: withdraw a pending one
                ctypes.pythonapi.PyThreadState_SetAsyncExc(ctypes.c_ulong(thread), None)
        timer.cancel()


def play(game: Game, game_fn: Callable[[Config], dict[str, Any]] = default_game,
         timeout_s: float | None = None) -> dict[str, Any]:
    """Play one game (on a worker) and return its row; an exception or a timeout becomes the row's ``error``."""
    head = game.head()
    try:
        with time_limit(timeout_s):
            metrics = game_fn(game.config)
    except GameTimeout:
        head["error"] = f"GameTimeout: stopped after the time limit of {timeout_s:g} s"
        return head
    except Exception as exc:  # noqa: BLE001 - the sweep records any game failure and goes on
        last = traceback.extract_tb(exc.__traceback__)[-1]
        head["error"] = f"{type(exc).__name__}: {exc} ({Path(last.filename).name}:{last.lineno})"
        return head
    return {**head, **{key: value for key, value in metrics.items() if key not in head}}


def failed_row(game: Game, error: BaseException) -> dict[str, Any]:
    """The row of a game whose task itself failed (e.g. its worker died too often)."""
    return {**game.head(), "error": f"{type(error).__name__}: {error}"}


# ----------------------------------------------------------------------------- the results store


def table_of(rows: list[dict[str, Any]]) -> pa.Table:
    """Rows to a table over the union of their keys; the head columns first, missing values null."""
    columns = list(dict.fromkeys([*HEAD, *(key for row in rows for key in row)]))
    return pa.table({name: pa.array([row.get(name) for row in rows]) for name in columns})


class ResultStore:
    """``OUT/results.parquet`` plus the ``OUT/parts/`` written while a sweep runs.

    Parts are written to a temporary name and renamed, so a part on disk is always whole,
    and a sweep killed outright leaves every flushed game readable by ``resume``. A part's name
    is its writing time and a random token, never a count of the parts present: a part moved
    away, or another store on the same folder, cannot make a new part replace an old one, and
    the names sort oldest first.
    """

    def __init__(self, out: Path, metadata: dict[bytes, bytes] | None = None) -> None:
        self.out = out
        self.metadata = metadata or {}

    @property
    def results(self) -> Path:
        return self.out / RESULTS

    def part_paths(self) -> Iterator[Path]:
        folder = self.out / PARTS
        return iter(sorted(folder.glob("part-*.parquet"))) if folder.is_dir() else iter(())

    def exists(self) -> bool:
        return self.results.exists() or any(True for _ in self.part_paths())

    def rows(self) -> list[dict[str, Any]]:
        """Every recorded row: the merged file, then any parts left by an interrupted sweep."""
        return [row for path in self._paths() for row in self._read(path).to_pylist()]

    def recorded_fingerprint(self) -> tuple[str | None, dict[str, Any] | None]:
        """The (hash, fingerprint) the first recorded file holds; (None, None) for an older pegsn's."""
        for path in self._paths():
            metadata = pq.read_schema(path).metadata or {}
            digest, text = metadata.get(SPEC_HASH_KEY), metadata.get(FINGERPRINT_KEY)
            return (digest.decode(), json.loads(text)) if digest and text else (None, None)
        return None, None

    def _paths(self) -> list[Path]:
        return ([self.results] if self.results.exists() else []) + list(self.part_paths())

    @staticmethod
    def _read(path: Path) -> pa.Table:
        try:
            return pq.read_table(path)
        except (OSError, pa.ArrowInvalid) as error:
            raise PegsnError(f"{path}: not a readable Parquet file ({error}); move it away to replay its "
                             "games") from None

    def append(self, rows: list[dict[str, Any]]) -> None:
        if not rows:
            return
        folder = self.out / PARTS
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"part-{time.time_ns():020d}-{secrets.token_hex(4)}.parquet"
        self._write(table_of(rows), path)

    def merge(self) -> Path:
        """Fold the parts into ``results.parquet``: one row per (point, seed), in that order; a game's
        successful row wins over its failed ones, and among equals the latest."""
        unique: dict[tuple[int, int], dict[str, Any]] = {}
        for row in self.rows():
            key = (row["point"], row["seed"])
            if key not in unique or row["error"] is None or unique[key]["error"] is not None:
                unique[key] = row
        rows = sorted(unique.values(), key=lambda row: (row["point"], row["seed"]))
        self._write(table_of(rows), self.results)
        for path in self.part_paths():
            path.unlink()
        if (self.out / PARTS).is_dir():
            (self.out / PARTS).rmdir()
        return self.results

    def _write(self, table: pa.Table, path: Path) -> None:
        table = table.replace_schema_metadata({**(table.schema.metadata or {}), **self.metadata})
        scratch = path.with_name(f".{path.name}.tmp")
        pq.write_table(table, scratch)
        os.replace(scratch, path)


# ----------------------------------------------------------------------------- the Dask runner


@dataclass
class SweepOutcome:
    """What a sweep did: where the rows are, how many games it played, skipped, retried and saw fail."""

    results: Path
    played: int = 0
    skipped: int = 0
    failed: int = 0
    wall_time_s: float = 0.0
    workers: int = 0
    errors: list[str] = field(default_factory=list)
    retried: list[tuple[int, int]] = field(default_factory=list)
    dashboard: str | None = None
    extended: tuple[int, int] | None = None  # (seeds recorded, seeds now) when --extend added seeds


def max_workers() -> int:
    """The CPUs this process may run on: the bound of ``--workers`` for a local cluster."""
    try:
        return len(os.sched_getaffinity(0))
    except AttributeError:  # not on Linux
        return os.cpu_count() or 1


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None, dashboard: bool = False):
    """A ``distributed.Client`` on an existing scheduler, or on a fresh ``LocalCluster``.

    The local cluster has ``workers`` single-threaded worker processes (default and bound: one per
    CPU, :func:`max_workers`); its scheduler listens on the loopback interface only, and its
    dashboard runs only if asked for, on loopback too.
    """
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as error:
            raise PegsnError(f"--scheduler {scheduler}: cannot connect ({error})") from None
        with client:
            check_versions(client, scheduler)
            yield client
        return
    workers = check_workers(workers)
    # The scheduler's HTTP server (health and metrics routes) runs even without the dashboard's pages.
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, host="127.0.0.1",
                      dashboard_address="127.0.0.1:0", scheduler_kwargs={"dashboard": dashboard},
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


def pegsn_version() -> str:
    """This process's pegsn version (run on every worker by :func:`check_versions`)."""
    return pegsn.__version__


def check_versions(client, scheduler: str) -> None:
    """Refuse a cluster whose workers cannot import pegsn or run another version of it: their rows
    would be another pegsn's games (each row records its worker's version, but only afterwards)."""
    try:
        versions = client.run(pegsn_version)  # {worker address: version}, {} before any worker joins
    except Exception as error:  # noqa: BLE001 - whatever a worker raised, the cure is the same
        raise PegsnError(f"--scheduler {scheduler}: a worker cannot run pegsn ({type(error).__name__}: "
                         f"{error}); install pegsn {pegsn.__version__} on every worker") from None
    other = {worker: version for worker, version in versions.items() if version != pegsn.__version__}
    if other:
        worker, version = min(other.items())
        raise PegsnError(f"--scheduler {scheduler}: {len(other)} of {len(versions)} workers run another pegsn "
                         f"({worker}: {version}); install pegsn {pegsn.__version__} on every worker")


def check_workers(workers: int | None) -> int:
    """``--workers`` (default: every CPU), refused outside [1, :func:`max_workers`]."""
    bound = max_workers()
    if workers is None:
        return bound
    if not 1 <= workers <= bound:
        raise PegsnError(f"--workers: must be within [1, {bound}] (the CPUs of this machine), got {workers}")
    return workers


def check_resume(sweep: Sweep, store: ResultStore, extend: bool = False) -> tuple[set[tuple[int, int]], int | None]:
    """The (point, seed) of the games ``store`` holds done, and the seeds it recorded when ``extend``
    accepts more (else None); refuses results of another specification, and more seeds unless ``extend``."""
    digest, recorded = store.recorded_fingerprint()
    extended_from = None
    if digest is not None and digest != sweep.digest():
        changes = _changes(recorded, sweep.fingerprint())
        more_seeds = changes == [("seeds",)] and recorded["seeds"] < sweep.spec.seeds
        if not more_seeds:
            raise PegsnError(f"--resume: the sweep changed since {store.out} was written ("
                             + "; ".join(_describe(key, recorded, sweep.fingerprint()) for key in changes)
                             + "); restore the sweep file or choose a new --out")
        if not extend:
            added = len(sweep.games) // sweep.spec.seeds * (sweep.spec.seeds - recorded["seeds"])
            raise PegsnError(f"--resume: the sweep now has {sweep.spec.seeds} seeds per point, {store.out} "
                             f"{recorded['seeds']}; pass --extend to play the {added} new games, or restore "
                             f"seeds = {recorded['seeds']}")
        extended_from = recorded["seeds"]
    games = {(game.point, game.seed): game for game in sweep.games}
    done = set()
    for row in store.rows():
        key = (row["point"], row["seed"])
        game = games.get(key)
        if game is None:
            raise PegsnError(f"--resume: {store.out} holds point {key[0]} seed {key[1]}, which this sweep "
                             "does not; choose a new --out")
        if row["config_hash"] != game.config_hash:
            raise PegsnError(f"--resume: point {key[0]} seed {key[1]} was played with another configuration "
                             f"(hash {row['config_hash']}, now {game.config_hash}: pegsn {row['version']} "
                             f"then, {pegsn.__version__} now); choose a new --out")
        if row["error"] is None:
            done.add(key)
    return done, extended_from


def _changes(old: dict[str, Any], new: dict[str, Any], path: tuple[str, ...] = ()) -> list[tuple[str, ...]]:
    """The key paths whose values differ between two nested dicts."""
    changed = []
    for key in dict.fromkeys([*old, *new]):
        a, b = old.get(key), new.get(key)
        if isinstance(a, dict) and isinstance(b, dict):
            changed += _changes(a, b, (*path, key))
        elif a != b:
            changed.append((*path, key))
    return changed


def _describe(path: tuple[str, ...], old: dict[str, Any], new: dict[str, Any]) -> str:
    def value(data: Any) -> Any:
        for key in path:
            data = data.get(key) if isinstance(data, dict) else None
        return data

    return f"{'.'.join(path)}: {json.dumps(value(old))} -> {json.dumps(value(new))}"


def run_sweep(sweep: Sweep, out: Path, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, game_fn: Callable[[Config], dict[str, Any]] = default_game,
              on_row: Callable[[dict[str, Any]], None] | None = None, progress: bool = True,
              flush_rows: int = 64, flush_s: float = 2.0, client=None,
              game_timeout_s: float | None = GAME_TIMEOUT_S, dashboard: bool = False,
              extend: bool = False) -> SweepOutcome:
    """Play every game of ``sweep`` not yet done in ``out`` and stream the rows to Parquet.

    ``client``: an open ``distributed.Client`` to use (else one is made from ``workers`` local
    processes or the ``scheduler`` address; ``dashboard``: the local cluster's dashboard, on
    loopback). ``resume``: keep ``out``'s rows, check that they are this sweep's
    (:func:`check_resume`) and play the rest and the failed; ``extend``: with ``resume``, accept
    a sweep whose only change is more seeds and play their games. ``game_fn(config) -> metrics``
    plays one game (default :func:`default_game`), ``game_timeout_s`` its time limit (None:
    none). ``on_row(row)`` is called on the client for each finished game; rows are flushed to a
    part every ``flush_rows`` rows or ``flush_s`` seconds; ``progress`` shows a rich bar.
    """
    if extend and not resume:
        raise PegsnError("--extend: only with --resume (it adds seeds to a recorded sweep)")
    out = output.check_folder(out)
    if game_timeout_s is not None and not 0 < game_timeout_s <= configuration.DURATION_MAX_S:
        raise PegsnError(f"--game-timeout: must be within (0, {configuration.DURATION_MAX_S:g}] s, got {game_timeout_s}")
    if client is None and scheduler is None:
        check_workers(workers)
    metadata = {SPEC_METADATA_KEY: sweep.spec.model_dump_json(by_alias=True).encode(),
                SPEC_HASH_KEY: sweep.digest().encode(),
                FINGERPRINT_KEY: json.dumps(sweep.fingerprint(), sort_keys=True).encode()}
    store = ResultStore(out, metadata)
    if store.exists() and not resume:
        raise PegsnError(f"--out {out}: already holds sweep results; pass --resume or choose another folder")
    done, extended_from = check_resume(sweep, store, extend) if resume else (set(), None)
    recorded = {(row["point"], row["seed"]) for row in store.rows()} if resume else set()
    todo = [game for game in sweep.games if (game.point, game.seed) not in done]
    outcome = SweepOutcome(results=store.results, skipped=len(sweep.games) - len(todo),
                           retried=sorted((g.point, g.seed) for g in todo if (g.point, g.seed) in recorded),
                           extended=None if extended_from is None else (extended_from, sweep.spec.seeds))
    start = time.perf_counter()
    with nullcontext(client) if client is not None or not todo else dask_client(workers, scheduler,
                                                                                 dashboard) as active:
        output.claim(out, files=(RESULTS, PARTS, SWEEP_FILE))
        if sweep.text:
            (out / SWEEP_FILE).write_text(sweep.text)
        try:
            if todo:
                outcome.workers = len(active.scheduler_info()["workers"])
                outcome.dashboard = active.dashboard_link if dashboard else None
                _play_all(active, todo, store, outcome, game_fn, on_row, progress, flush_rows, flush_s,
                          game_timeout_s)
        finally:
            store.merge()
            outcome.wall_time_s = time.perf_counter() - start
    return outcome


def _play_all(client, todo: list[Game], store: ResultStore, outcome: SweepOutcome, game_fn, on_row,
              progress: bool, flush_rows: int, flush_s: float, timeout_s: float | None) -> None:
    """Submit every game, record each first result as it comes, and give up on futures that cannot end.

    Keys carry a token of this run, so a key of an earlier run on the same cluster (still being
    released) is never reused. A future that is lost or cancelled is recorded as failed; so are
    the games a worker is executing once no game has finished for ``timeout_s + STALL_GRACE_S``
    (stuck in compiled code, past the reach of :func:`time_limit`), and every pending game when
    none is executing then (no worker left). Without a time limit a game may run as long as it
    likes. Only pending futures are held, so a finished game's result is released at once.
    """
    from distributed import as_completed

    token = secrets.token_hex(4)
    by_key = {f"pegsn-game-{token}-{game.point}-{game.seed}": game for game in todo}
    pending = {client.submit(play, game, game_fn, timeout_s, key=key, pure=False) for key, game in by_key.items()}
    finished = as_completed(list(pending))
    buffer: list[dict[str, Any]] = []
    last_flush = last_done = last_lost_check = time.monotonic()
    stall_s = None if timeout_s is None else timeout_s + STALL_GRACE_S

    def record(future, error: BaseException | None = None) -> None:
        nonlocal buffer, last_flush
        pending.discard(future)
        game = by_key[future.key]
        if error is None and future.status != "finished":
            error = future.exception() if future.status == "error" else RuntimeError(f"its task was {future.status}")
        row = failed_row(game, error) if error is not None else future.result()
        buffer.append(row)
        outcome.played += 1
        if row["error"] is not None:
            outcome.failed += 1
            outcome.errors.append(f"point {game.point} seed {game.seed}: {row['error']}")
        advance(row["error"] is not None)
        if on_row is not None:
            on_row(row)
        if len(buffer) >= flush_rows or time.monotonic() - last_flush >= flush_s:
            store.append(buffer)
            buffer, last_flush = [], time.monotonic()

    with sweep_progress(len(todo), quiet=not progress) as advance:
        try:
            while pending:
                batch = [future for future in finished.next_batch(block=False) if future in pending]
                for future in batch:
                    record(future)
                now = time.monotonic()
                if batch:
                    last_done = now
                    continue
                time.sleep(POLL_S)
                if min(now - last_done, now - last_lost_check) > LOST_CHECK_S:
                    last_lost_check = now
                    for future in [f for f in pending if f.status in ("lost", "cancelled")]:
                        record(future, RuntimeError(f"its task was {future.status} and can never complete"))
                if stall_s is not None and now - last_done > stall_s:
                    stuck = _executing(client, pending) or list(pending)
                    workers = len(client.scheduler_info()["workers"])
                    for future in stuck:
                        record(future, TimeoutError(f"no game finished in {stall_s:g} s ({workers} workers left)"))
                    client.cancel(stuck)
                    last_done = now
                if buffer and now - last_flush >= flush_s:
                    store.append(buffer)
                    buffer, last_flush = [], now
        finally:
            store.append(buffer)
            client.cancel(list(pending))


def _executing(client, pending: set) -> list:
    """The pending futures whose games a worker is executing now (not those queued behind them)."""
    def executing(dask_worker) -> list[str]:
        return [task.key for task in dask_worker.state.executing]

    running = {key for keys in client.run(executing, on_error="ignore").values() for key in keys}
    return [future for future in pending if future.key in running]


@contextmanager
def sweep_progress(total: int, quiet: bool):
    """A rich progress bar over games (done, failed, rate); yields ``advance(failed: bool)``."""
    if quiet:
        yield lambda failed: None
        return
    from rich.console import Console
    from rich.progress import (BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn,
                               TimeRemainingColumn)

    columns = (TextColumn("sweep"), BarColumn(), MofNCompleteColumn(),
               TextColumn("failed {task.fields[failed]}"),
               TextColumn("{task.fields[rate]:.1f} games/s"), TimeElapsedColumn(), TimeRemainingColumn())
    start = time.perf_counter()
    with Progress(*columns, console=Console(stderr=True)) as bar:
        task = bar.add_task("sweep", total=total, failed=0, rate=0.0)
        counts = {"done": 0, "failed": 0}

        def advance(failed: bool) -> None:
            counts["done"] += 1
            counts["failed"] += int(failed)
            rate = counts["done"] / max(time.perf_counter() - start, 1e-9)
            bar.update(task, advance=1, failed=counts["failed"], rate=rate)

        yield advance
