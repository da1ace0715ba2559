"""`pegsn ...`: the command line. User mistakes print one line and exit 2, writing nothing."""

from __future__ import annotations

import argparse
import json
import signal
import sys
from collections.abc import Callable
from pathlib import Path

from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

import pegsn
from pegsn import config as configuration
from pegsn import output
from pegsn.errors import PegsnError
from pegsn.progress import announce_compilation, scan_progress, stderr

DESCRIPTION = """\
Pursuit-evasion games with sensor networks: a sensor network reports noisy, delayed
detections of moving evaders to a base station that tracks them (MCMCDA), assigns
pursuers (bottleneck assignment) and plans their paths; each pursuer follows its plan
with a decentralized MPC and captures with a robust minimum-time law. After Schenato,
Oh, Sastry and Bose, "Swarm Coordination for Pursuit Evasion Games using Sensor
Networks", ICRA 2005."""

EPILOG = """\
examples:
  pegsn run                                  play the paper's default game, results in runs/
  pegsn run --seed 3 --set pursuers.count=8  change a setting (pegsn config lists them all)
  pegsn run SCENARIO.toml --animate game.gif a scenario file (pegsn examples lists the shipped ones)
  pegsn figure fig6                          reproduce one of the paper's figures
  pegsn sweep SWEEP.toml && pegsn report runs/sweeps/NAME/results.parquet
                                             Monte Carlo over seeds and settings, then its statistics

Each command writes its results into a folder it names when done (--out to choose it);
`pegsn COMMAND --help` for a command's options."""


def _within(flag: str, value: int, low: int, high: int) -> None:
    """Refuse a count or seed outside [low, high] in one line."""
    if not low <= value <= high:
        raise PegsnError(f"{flag}: must be within [{low}, {high}], got {value}")


def _out(given: str | None, default: Path) -> Path:
    """The ``--out`` folder as given (checked now, so even an empty name is refused), or the default."""
    return output.check_folder(given) if given is not None else default


def cmd_run(args: argparse.Namespace) -> int:
    from pegsn.sim import run
    from pegsn.viz.replay import write_replay
    from pegsn.viz.report import write_report

    config = configuration.load(args.config, args.set, args.seed, force=args.force)
    if args.animate:  # matplotlib is imported only where something is drawn
        from pegsn.viz.animate import animate_game, movie_writer
        movie_writer(args.animate)
    out = _out(args.out, Path("runs") / f"seed{config.sim.seed}-{config.digest()[:8]}")
    movie = Path(args.animate) if args.animate else None
    inside = _place_in(movie, out) if movie is not None else None
    beside = movie is not None and inside is None
    if beside:
        output.check_file(movie, flag="--animate")
    extent = {"width": config.region.width, "height": config.region.height,
              "obstacles": config.following.obstacles}
    with output.staged(out) as folder:
        with scan_progress(config.sim.duration_s, quiet=args.quiet) as on_scan:
            result = run(config, on_scan=None if on_scan is None else lambda game: on_scan(game.t))
        summary = result.summary()
        (folder / "summary.json").write_text(json.dumps(summary, indent=2) + "\n")
        (folder / "config.toml").write_text(config.to_toml())
        files = [write_replay(result, folder / "replay.html", **extent).name]
        if not args.no_plot:
            from pegsn.viz.plot import plot_game
            files.insert(0, plot_game(result, folder / "game.png", **extent).name)
        if inside is not None:
            (folder / inside).parent.mkdir(parents=True, exist_ok=True)
            animate_game(result, folder / inside, **extent)
            files.append(inside.as_posix())
        write_report(summary, config, folder, files)
    closing = f"results in {out}/ ({', '.join(['summary.json', 'config.toml', 'report.md', *files])})"
    if beside:
        closing += f"; animation {_write_beside(movie, lambda path: animate_game(result, path, **extent))}"
    if args.json:
        print(json.dumps(summary))
    else:
        done = summary["time_to_capture_all"]
        stderr.print(f"{summary['captured']}/{summary['evaders']} evaders captured"
                     + (f", all by t = {done:.1f} s" if done is not None else "")
                     + f"; {closing}", markup=False, soft_wrap=True)
    return 0


def _place_in(movie: Path, out: Path) -> Path | None:
    """Where ``--animate`` goes inside the output folder ``out`` (written and listed with the rest):
    a bare file name, or a path into ``out``; None for a path elsewhere (written beside, on its own)."""
    if movie.parent == Path("."):
        return Path(movie.name)
    target, folder = movie.resolve(), out.resolve()
    if target == folder:
        raise PegsnError(f"--animate {movie}: is the --out folder; name a file in it or elsewhere")
    return target.relative_to(folder) if folder in target.parents else None


def _write_beside(path: Path, write: Callable[[Path], Path]) -> Path:
    """Write a file outside the output folder through a temporary name, so nothing is half-written."""
    with output.staged_file(path, flag="--animate") as scratch:
        write(scratch)
    return path


#: The figures that play a Monte Carlo sweep, and take ``--seeds`` and ``--workers``.
MONTE_CARLO_FIGURES = ("sn-value", "fast-evaders", "coordination")


def cmd_figure(args: argparse.Namespace) -> int:
    from pegsn.experiments import figures
    from pegsn.experiments import sweep as sweeps

    registry = figures()
    if args.name not in registry:
        raise PegsnError(f"figure: unknown name {args.name!r}; choose one of {', '.join(sorted(registry))}")
    _within("--seed", args.seed, 0, configuration.SEED_MAX)
    out = _out(args.out, Path("runs") / args.name)
    extra = {key: getattr(args, key) for key in ("seeds", "workers", "results") if getattr(args, key) is not None}
    if extra and args.name not in MONTE_CARLO_FIGURES:
        raise PegsnError(f"--{next(iter(extra))}: only {' and '.join(MONTE_CARLO_FIGURES)} take it, not {args.name}")
    if "results" in extra and len(extra) > 1:
        raise PegsnError("--results: draws a played sweep; --seeds and --workers are the sweep's own")
    for key, value in extra.items():
        if key != "results":
            _within(f"--{key}", value, 1, sweeps.GAMES_MAX)
    with output.staged(out) as folder:
        written = registry[args.name](folder, args.seed, **extra)
    stderr.print(f"{args.name}: wrote " + ", ".join(str(out / path.relative_to(folder)) for path in written))
    return 0


def cmd_sweep(args: argparse.Namespace) -> int:
    from pegsn.experiments.sweep import EXIT_FAILED_GAMES, GAME_TIMEOUT_S, load_sweep, run_sweep

    sweep = load_sweep(args.sweep, force=args.force)
    out = _out(args.out, Path("runs") / "sweeps" / Path(args.sweep).stem)
    outcome = run_sweep(sweep, out, workers=args.workers, scheduler=args.scheduler, resume=args.resume,
                        progress=not args.quiet, game_timeout_s=GAME_TIMEOUT_S if args.game_timeout is None else args.game_timeout, dashboard=args.dashboard,
                        extend=args.extend)
    if outcome.dashboard:
        stderr.print(f"dashboard (while the sweep ran): {outcome.dashboard}", markup=False)
    if outcome.extended:
        old, new = outcome.extended
        stderr.print(f"extended every point from {old} to {new} seeds", markup=False)
    if outcome.retried:
        stderr.print(f"retried {len(outcome.retried)} failed games: "
                     + ", ".join(f"point {point} seed {seed}" for point, seed in outcome.retried[:10])
                     + (" ..." if len(outcome.retried) > 10 else ""), markup=False, soft_wrap=True)
    for line in outcome.errors[:5]:
        stderr.print(f"failed: {line}", markup=False)
    stderr.print(f"{outcome.played} games played ({outcome.failed} failed), {outcome.skipped} already done, "
                 f"in {outcome.wall_time_s:.1f} s on {outcome.workers} workers; rows in {outcome.results}",
                 markup=False, soft_wrap=True)
    return EXIT_FAILED_GAMES if outcome.failed else 0


def cmd_avoidance(args: argparse.Namespace) -> int:
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from pegsn.experiments import avoidance
    from pegsn.experiments import sweep as sweeps

    if args.scenario not in avoidance.SCENARIOS:
        raise PegsnError(f"avoidance: unknown scenario {args.scenario!r}; choose one of "
                         f"{', '.join(avoidance.SCENARIOS)}")
    _within("--seeds", args.seeds, 1, sweeps.GAMES_MAX)
    out = _out(args.out, Path("runs") / f"avoidance-{args.scenario}")
    columns = (TextColumn(args.scenario), BarColumn(), TextColumn("{task.completed}/{task.total} games"),
               TimeElapsedColumn())
    with output.staged(out) as folder, Progress(*columns, console=stderr, transient=True) as bar:
        def progress(total: int):
            task = bar.add_task(args.scenario, total=total)
            return lambda: bar.advance(task)

        written, table = avoidance.write_study(args.scenario, args.seeds, folder, progress=progress)
    header, rows = avoidance.table_cells(table)
    shown = Table(*map(escape, header), title=f"avoidance {args.scenario}: {args.seeds} paired seeds per mode")
    for row in rows:
        shown.add_row(*map(escape, row))
    Console().print(shown)
    stderr.print(f"avoidance {args.scenario}: wrote " + ", ".join(str(out / p.relative_to(folder)) for p in written))
    return 0


def cmd_report(args: argparse.Namespace) -> int:
    from rich.console import Console

    from pegsn.experiments.report import load_results, make_report, rich_tables

    results = load_results(args.results)
    pairs = []
    for text in args.pair:
        try:
            a, b = (int(part) for part in text.split(","))
        except ValueError:
            raise PegsnError(f"--pair {text}: expected two point numbers A,B") from None
        pairs.append((a, b))
    out = _out(args.out, Path(args.results).parent / "report")
    with output.staged(out, inputs=[Path(args.results)]) as folder:
        report = make_report(results, folder, by=args.by, pairs=pairs)
    for table in rich_tables(report):
        Console().print(table)
    stderr.print(f"report: {len(report.files)} files in {out}/ (summary.csv, paired.csv, bookkeeping.csv, one PNG per metric)")
    return 0


def cmd_config(args: argparse.Namespace) -> int:
    """List every configuration key with its type, default, bound and description."""
    from rich.console import Console
    from rich.markup import escape
    from rich.table import Table

    from pegsn import schema

    listed = schema.keys()
    if args.markdown:
        print(schema.markdown(listed), end="")
        return 0
    table = Table(*schema.HEADER, title="configuration keys (--set section.key=value, or a TOML file)")
    for key in listed:
        table.add_row(*(escape(cell) for cell in (key.name, key.type, key.default, key.bound, key.description)))
    Console().print(table)
    return 0


def cmd_examples(args: argparse.Namespace) -> int:
    """Print the paths of the scenario and sweep files shipped with the package, one a line."""
    root = Path(pegsn.__file__).parent / "examples"
    for path in sorted(root.glob("*/*.toml")):
        print(path)
    return 0


TRACK_KEYS = """\
the model is the configuration's; set it for your data with --set or CONFIG.toml:
  sim.scan_period_s                   scan period, the reports' time grid [s] (1)
  region.width, region.height         the surveyed region [m] (100)
  network.p_d                         detection probability per scan (0.95)
  tracking.false_alarm_rate           false alarms per scan over the region (network.false_alarm_rate)
  tracking.measurement_noise_std      sqrt(R) [m] (network.r_s / 4)
  tracking.accel_noise_std            sqrt(Q) of model (22) [m/s^2] (0.15)
  tracking.v0_std                     velocity prior of a new track per axis [m/s] (evaders.speed_max)
  tracking.v_bar                      largest speed of a track's neighbourhood [m/s]
  tracking.birth_rate                 new targets per scan over the region (0.05)
  tracking.p_z                        per-scan probability that a track ends (0.01)
  tracking.d_bar                      longest gap between two reports of a track [scans] (from p_d and the delays)
  tracking.arrival                    the delay law: P(arrived) at ages 0, 1, .. scans (the file's own)
  tracking.max_delay                  scans by which 99% of reports arrive (from the delay law)
  tracking.window                     scans in the sliding window (max(10, max_delay + 2 d_bar + 1))
  tracking.lag                        scans after which an association is final (window - 1)
example:
  pegsn track reports.csv --set network.p_d=0.85 --set tracking.false_alarm_rate=6 --out tracks.csv
"""


def cmd_track(args: argparse.Namespace) -> int:
    from pegsn.tracking.cli_track import cmd_track as track

    return track(args)


def _configuration_arguments(parser: argparse.ArgumentParser) -> None:
    """The scenario file and its ``--set`` overrides, as ``pegsn run`` takes them."""
    parser.add_argument("config", nargs="?", help="scenario TOML file (defaults: the paper's section VIII)")
    parser.add_argument("--set", action="append", default=[], metavar="SECTION.KEY=VALUE",
                        help="override one configuration value (repeatable)")


def _force_argument(parser: argparse.ArgumentParser) -> None:
    parser.add_argument("--force", action="store_true",
                        help="play a game above the memory and work caps of pegsn.config.estimate")


class OneLineParser(argparse.ArgumentParser):
    """argparse, but a usage mistake is one line and exit status 2, like every other user error."""

    def error(self, message: str):
        self.exit(2, f"{self.prog}: {message} (see --help)\n")


def parser() -> argparse.ArgumentParser:
    root = OneLineParser(prog="pegsn", description=DESCRIPTION, epilog=EPILOG,
                         formatter_class=argparse.RawDescriptionHelpFormatter)
    root.add_argument("--version", action="version", version=f"pegsn {pegsn.__version__}")
    commands = root.add_subparsers(dest="command", required=True, parser_class=OneLineParser, title="commands",
                                   metavar="COMMAND")
    run_parser = commands.add_parser("run", help="play one game")
    _configuration_arguments(run_parser)
    run_parser.add_argument("--seed", type=int, help="the game's seed (sim.seed)")
    run_parser.add_argument("--out", help="output folder (default runs/seed<N>-<config hash>)")
    run_parser.add_argument("--json", action="store_true", help="print the summary as one JSON object")
    run_parser.add_argument("--quiet", action="store_true", help="no progress bar")
    run_parser.add_argument("--no-plot", action="store_true",
                            help="no game.png (nor the matplotlib import): the command's time is the game's")
    _force_argument(run_parser)
    run_parser.add_argument("--animate", nargs="?", const="game.gif", metavar="FILE",
                            help="also write an animation (.gif, or .mp4 with ffmpeg): a bare name or a path into "
                            "--out goes into the output folder, any other path where it says (default game.gif)")
    run_parser.set_defaults(handler=cmd_run)
    figure_parser = commands.add_parser("figure", help="reproduce one of the paper's figures")
    figure_parser.add_argument("name", help="fig4, fig5, fig6, assignment-ratio, swap, cross3, ring, "
                               "sn-value, fast-evaders or coordination")
    figure_parser.add_argument("--out", help="output folder (default runs/NAME)")
    figure_parser.add_argument("--seed", type=int, default=0)
    figure_parser.add_argument("--seeds", type=int, help="sn-value, fast-evaders, coordination: paired seeds per point (default 100)")
    figure_parser.add_argument("--workers", type=int, help="sn-value, fast-evaders, coordination: local worker processes (default 1)")
    figure_parser.add_argument("--results", type=Path, nargs="+", metavar="PARQUET",
                               help="sn-value, fast-evaders, coordination: draw the results.parquet of the figure's sweep "
                               "played by pegsn sweep (any seeds, resumed, on Dask) instead of playing it; several "
                               "files of disjoint seeds are drawn as one")
    figure_parser.set_defaults(handler=cmd_figure)
    sweep_parser = commands.add_parser("sweep", help="play a Monte Carlo grid of games on Dask "
                                       "(exit status 3 when any game failed)")
    sweep_parser.add_argument("sweep", help="sweep TOML file (base config, grid or points, seeds)")
    sweep_parser.add_argument("--workers", type=int, help="local worker processes (default: one per CPU)")
    sweep_parser.add_argument("--scheduler", metavar="ADDRESS",
                              help="an existing Dask scheduler, e.g. tcp://host:8786")
    sweep_parser.add_argument("--out", help="output folder (default runs/sweeps/<sweep file name>)")
    sweep_parser.add_argument("--resume", action="store_true",
                              help="play the games not yet in the results and retry the failed ones "
                              "(refused if the sweep file changed)")
    sweep_parser.add_argument("--extend", action="store_true",
                              help="with --resume: accept a sweep file whose only change is more seeds, "
                              "and play the new seeds' games at every point")
    sweep_parser.add_argument("--game-timeout", type=float, metavar="SECONDS",
                              help="stop a game after this much wall time and record it as failed (default 600)")
    sweep_parser.add_argument("--dashboard", action="store_true",
                              help="run the local cluster's Dask dashboard, on 127.0.0.1 only (default: off)")
    sweep_parser.add_argument("--quiet", action="store_true", help="no progress bar")
    _force_argument(sweep_parser)
    sweep_parser.set_defaults(handler=cmd_sweep)
    report_parser = commands.add_parser("report", help="tables, paired differences and plots of a sweep")
    report_parser.add_argument("results", help="a sweep's results.parquet")
    report_parser.add_argument("--by", metavar="KEY", help="pair points that differ only in this override key "
                               "(default: the sweep's compare key)")
    report_parser.add_argument("--pair", action="append", default=[], metavar="A,B",
                               help="also report B - A between points A and B (repeatable)")
    report_parser.add_argument("--out", help="output folder (default: report/ beside the results)")
    report_parser.set_defaults(handler=cmd_report)
    avoidance_parser = commands.add_parser("avoidance", help="collision-avoidance study: swap, cross3, ring, game")
    avoidance_parser.add_argument("scenario", help="swap, cross3, ring or game")
    avoidance_parser.add_argument("--seeds", type=int, default=20, help="seeds per mode (default 20)")
    avoidance_parser.add_argument("--out", help="output folder (default runs/avoidance-SCENARIO)")
    avoidance_parser.set_defaults(handler=cmd_avoidance)
    config_parser = commands.add_parser("config", help="list every configuration key: type, default, bound, "
                                        "description")
    config_parser.add_argument("--markdown", action="store_true", help="as the Markdown table of the README")
    config_parser.set_defaults(handler=cmd_config)
    examples_parser = commands.add_parser("examples", help="list the shipped scenario and sweep files")
    examples_parser.set_defaults(handler=cmd_examples)
    track_parser = commands.add_parser(
        "track", help="run the tracker alone on a CSV of reports t,x,y[,t_sensed]",
        formatter_class=argparse.RawDescriptionHelpFormatter, epilog=TRACK_KEYS)
    track_parser.add_argument("reports", help="CSV with a header t,x,y and optionally t_sensed, in arrival order")
    _configuration_arguments(track_parser)
    track_parser.add_argument("--out", required=True, help="output CSV, one row per track and scan")
    track_parser.add_argument("--quiet", action="store_true", help="no progress bar")
    track_parser.add_argument(
        "--mode", choices=["offline", "online"], default="offline",
        help="offline (default): the whole file at once, each report at its sensing scan, the window never past "
        "the last sensing scan; online: what the game's base station publishes scan by scan, reports as they arrive")
    track_parser.set_defaults(handler=cmd_track)
    return root


#: The commands that play games, and so compile the kernels on an installation's first run.
PLAYING = ("run", "figure", "sweep", "avoidance", "track")


class Terminated(KeyboardInterrupt):
    """SIGTERM, raised like Ctrl-C so that every clean-up path (staging folders, a sweep's merge) runs."""


def _terminate(signum, frame) -> None:
    raise Terminated


def main(argv: list[str] | None = None) -> int:
    """Run one command; exit 2 for a user mistake, 130 on Ctrl-C (SIGINT) and 143 on SIGTERM, each one line.

    An interrupted command leaves the previous output as it was and removes its staging folder.
    """
    args = parser().parse_args(argv)
    handler: Callable[[argparse.Namespace], int] = args.handler
    previous = signal.signal(signal.SIGTERM, _terminate)
    try:
        if args.command in PLAYING:
            announce_compilation()
        return handler(args)
    except PegsnError as error:
        print(f"pegsn: {error}", file=sys.stderr)
        return 2
    except KeyboardInterrupt as interrupt:
        print("pegsn: interrupted", file=sys.stderr)
        return 143 if isinstance(interrupt, Terminated) else 130
    finally:
        signal.signal(signal.SIGTERM, previous)


if __name__ == "__main__":
    sys.exit(main())
