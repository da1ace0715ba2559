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
when the sweep ends or is interrupted. ``resume`` skips every game whose configuration hash
is already recorded. A game that raises is recorded with its error; a game whose worker
dies is rescheduled by the scheduler on another worker, and the client keeps the first
result of each game only, so the file holds every game exactly once.
"""

from __future__ import annotations

import itertools
import logging
import os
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
from pydantic import BaseModel, ConfigDict, Field, ValidationError, field_validator

import pegsn
from pegsn import config as configuration
from pegsn import output
from pegsn.config import Config
from pegsn.errors import PegsnError

RESULTS = "results.parquet"
PARTS = "parts"
SWEEP_FILE = "sweep.toml"
SPEC_METADATA_KEY = b"pegsn.sweep"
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
    seeds: int = Field(ge=1, description="number of seeds per point")
    seed_start: int = Field(0, ge=0)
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
    """One (point, seed) of a sweep: its configuration and the row head it is recorded under."""

    point: int
    label: str
    overrides: dict[str, Any]
    config: Config
    config_hash: str

    @property
    def seed(self) -> int:
        return self.config.sim.seed

    @property
    def key(self) -> str:
        """The Dask task key: one task per distinct configuration."""
        return f"pegsn-game-{self.config_hash}"

    def head(self) -> dict[str, Any]:
        return {"point": self.point, "label": self.label, "seed": self.seed, "config_hash": self.config_hash,
                "version": pegsn.__version__, "error": None, **self.overrides}


@dataclass(frozen=True, kw_only=True)
class Sweep:
    """A validated sweep: its spec, its games in (point, seed) order, the source file's text."""

    spec: SweepSpec
    games: list[Game]
    text: str = ""

    @property
    def override_keys(self) -> list[str]:
        return list(dict.fromkeys(key for game in self.games for key in game.overrides))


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
    base = configuration.load(base_dir / spec.base, force=True).model_dump(mode="json") if spec.base else {}
    base = _merged(base, spec.common)
    games: list[Game] = []
    seen: dict[str, int] = {}
    for point, overrides in enumerate(spec.point_overrides()):
        label = label_of(overrides)
        data = _merged(base, overrides)
        try:
            configs = [configuration.build(data, seed=seed, force=force) for seed in spec.seed_values]
        except PegsnError as error:
            raise PegsnError(f"point {point} ({label}): {error}") from None
        first = configs[0].digest()
        if first in seen:
            raise PegsnError(f"point {point} ({label}): the same configuration as point {seen[first]}")
        seen[first] = point
        games += [Game(point=point, label=label, overrides=overrides, config=config,
                       config_hash=config.digest()) for config in configs]
    keys = {key for game in games for key in game.overrides}
    if spec.compare is not None and spec.compare not in keys:
        raise PegsnError(f"compare: {spec.compare!r} is not an override key; choose one of {sorted(keys)}")
    return Sweep(spec=spec, games=games, text=text)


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


def play(game: Game, game_fn: Callable[[Config], dict[str, Any]] = default_game) -> dict[str, Any]:
    """Play one game (on a worker) and return its row; an exception becomes the row's ``error``."""
    head = game.head()
    try:
        metrics = game_fn(game.config)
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
    and a sweep killed outright leaves every flushed game readable by ``resume``.
    """

    def __init__(self, out: Path, metadata: dict[bytes, bytes] | None = None) -> None:
        self.out = out
        self.metadata = metadata or {}
        self._parts = len(list(self.part_paths()))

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
        paths = ([self.results] if self.results.exists() else []) + list(self.part_paths())
        return [row for path in paths for row in pq.read_table(path).to_pylist()]

    def append(self, rows: list[dict[str, Any]]) -> None:
        if not rows:
            return
        folder = self.out / PARTS
        folder.mkdir(parents=True, exist_ok=True)
        path = folder / f"part-{self._parts:06d}.parquet"
        self._parts += 1
        self._write(table_of(rows), path)

    def merge(self) -> Path:
        """Fold the parts into ``results.parquet``: one row per configuration hash, (point, seed) order."""
        unique = {row["config_hash"]: row for row in reversed(self.rows())}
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
    """What a sweep did: where the rows are, how many games it played, skipped and saw fail."""

    results: Path
    played: int = 0
    skipped: int = 0
    failed: int = 0
    wall_time_s: float = 0.0
    workers: int = 0
    errors: list[str] = field(default_factory=list)


@contextmanager
def dask_client(workers: int | None = None, scheduler: str | None = None):
    """A ``distributed.Client`` on an existing scheduler, or on a fresh ``LocalCluster``.

    The local cluster has ``workers`` single-threaded worker processes (default: one per CPU).
    """
    from distributed import Client, LocalCluster

    if scheduler is not None:
        try:
            client = Client(scheduler, timeout="10s")
        except (OSError, TimeoutError, ValueError) as error:
            raise PegsnError(f"--scheduler {scheduler}: cannot connect ({error})") from None
        with client:
            yield client
        return
    workers = (os.cpu_count() or 1) if workers is None else workers
    if workers < 1:
        raise PegsnError(f"--workers: must be >= 1, got {workers}")
    with LocalCluster(n_workers=workers, threads_per_worker=1, processes=True, dashboard_address=":0",
                      silence_logs=logging.ERROR) as cluster, Client(cluster) as client:
        yield client


def run_sweep(sweep: Sweep, out: Path, *, workers: int | None = None, scheduler: str | None = None,
              resume: bool = False, game_fn: Callable[[Config], dict[str, Any]] = default_game,
              on_row: Callable[[dict[str, Any]], None] | None = None, progress: bool = True,
              flush_rows: int = 64, flush_s: float = 2.0, client=None) -> SweepOutcome:
    """Play every game of ``sweep`` not yet in ``out`` and stream the rows to Parquet.

    ``client``: an open ``distributed.Client`` to use (else one is made from ``workers`` /
    ``scheduler``). ``on_row(row)`` is called on the client for each finished game.
    """
    out = output.check_folder(out)
    store = ResultStore(out, {SPEC_METADATA_KEY: sweep.spec.model_dump_json(by_alias=True).encode()})
    if store.exists() and not resume:
        raise PegsnError(f"--out {out}: already holds sweep results; pass --resume or choose another folder")
    done = {row["config_hash"] for row in store.rows()} if resume else set()
    todo = [game for game in sweep.games if game.config_hash not in done]
    outcome = SweepOutcome(results=store.results, skipped=len(sweep.games) - len(todo))
    start = time.perf_counter()
    with nullcontext(client) if client is not None or not todo else dask_client(workers, scheduler) as active:
        output.claim(out, files=(RESULTS, PARTS, SWEEP_FILE))
        if sweep.text:
            (out / SWEEP_FILE).write_text(sweep.text)
        try:
            if todo:
                outcome.workers = len(active.scheduler_info()["workers"])
                _play_all(active, todo, store, outcome, game_fn, on_row, progress, flush_rows, flush_s)
        finally:
            store.merge()
            outcome.wall_time_s = time.perf_counter() - start
    return outcome


def _play_all(client, todo: list[Game], store: ResultStore, outcome: SweepOutcome, game_fn, on_row,
              progress: bool, flush_rows: int, flush_s: float) -> None:
    from distributed import as_completed

    by_key = {game.key: game for game in todo}
    futures = [client.submit(play, game, game_fn, key=game.key, pure=False) for game in todo]
    buffer: list[dict[str, Any]] = []
    recorded: set[str] = set()
    last_flush = time.monotonic()
    with sweep_progress(len(todo), quiet=not progress) as advance:
        try:
            for future, value in as_completed(futures, with_results=True, raise_errors=False):
                game = by_key[future.key]
                if game.key in recorded:
                    continue
                recorded.add(game.key)
                row = value if isinstance(value, dict) else failed_row(game, value)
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
        finally:
            store.append(buffer)
            client.cancel([future for future in futures if not future.done()])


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
