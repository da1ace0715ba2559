"""The benchmarks' command lines: ``pegsn``'s parser (a usage mistake is one line naming the argument
and what it allows, exit status 2, before anything runs) and the argument types they share.

A script builds its parser with :func:`parser` and parses in ``main(argv)``, so that
``tests/benchmarks`` can call it with any arguments; ``benchmarks/quick.py`` (``make bench``) runs
every script once at a quick size.
"""

from __future__ import annotations

import argparse
import importlib.util
import math
import os
import subprocess
from collections.abc import Callable, Iterable
from pathlib import Path

from pegsn.cli import OneLineParser
from pegsn.config import DURATION_MAX_S

ROOT = Path(__file__).resolve().parent.parent


def parser(doc: str, script: str) -> OneLineParser:
    """The parser of the benchmark ``script`` (its ``__file__``), its docstring as the help's text."""
    return OneLineParser(prog=Path(script).name, description=doc,
                         formatter_class=argparse.RawDescriptionHelpFormatter)


def at_least(minimum: float, kind: type = int, at_most: tuple[float, str] | None = None,
             why: str | None = None) -> Callable[[str], float]:
    """An argparse type: a number of ``kind`` (a whole number by default; a float must be finite) of at
    least ``minimum`` (``why``, given, saying why in the refusal) and, given ``at_most`` (the bound, why),
    at most its bound."""
    noun = "whole number" if kind is int else "finite number"
    allowed = f"{minimum:g}" + ("" if why is None else f" ({why})")
    allowed += "" if at_most is None else f" and at most {at_most[0]:g} ({at_most[1]})"
    maximum = math.inf if at_most is None else at_most[0]

    def parse(text: str) -> float:
        try:
            value = kind(text)
        except ValueError:
            value = None
        if value is None or not minimum <= value <= maximum or value == math.inf:  # NaN too
            raise argparse.ArgumentTypeError(f"must be a {noun} of at least {allowed}, not {text!r}")
        return value
    return parse


#: the argparse type of the simulated seconds of a benchmark's games (``sim.duration_s``)
GAME_SECONDS = at_least(0.1, float, at_most=(DURATION_MAX_S, "sim.duration_s's bound"))


def names(allowed: Iterable[str]) -> Callable[[str], list[str]]:
    """An argparse type: comma-separated names, each one of ``allowed``."""
    allowed = list(allowed)

    def parse(text: str) -> list[str]:
        chosen = text.split(",")
        wrong = [name for name in chosen if name not in allowed]
        if wrong:
            raise argparse.ArgumentTypeError(f"{', '.join(map(repr, wrong))}: allowed are {', '.join(allowed)}")
        return chosen
    return parse


def new_file(text: str) -> Path:
    """An argparse type: a file to write (``--out``) in a folder that exists and may be written, checked
    before the run rather than at its end (``x/`` names a folder, not the file ``x``)."""
    path = Path(text)
    if not text.strip() or path.is_dir() or text.endswith(("/", os.sep)):
        raise argparse.ArgumentTypeError(f"{text!r} is a folder; name a file")
    if not path.parent.is_dir():
        raise argparse.ArgumentTypeError(f"{text!r}: the folder {str(path.parent)!r} does not exist")
    if not os.access(path.parent, os.W_OK):
        raise argparse.ArgumentTypeError(f"{text!r}: the folder {str(path.parent)!r} is not writable")
    return path


def commit(name: str) -> str | None:
    """The commit hash git revision ``name`` of this repository names now, or None if it names none."""
    found = subprocess.run(["git", "rev-parse", "--verify", "--quiet", f"{name}^{{commit}}"], cwd=ROOT,
                           capture_output=True, text=True)
    return found.stdout.strip() if found.returncode == 0 else None


def revision(text: str) -> str:
    """An argparse type: a git revision of this repository (the benchmarks that time another tree's code),
    as the commit it names now (its hash: what the JSON records, where a branch name moves)."""
    found = commit(text)
    if found is None:
        raise argparse.ArgumentTypeError(f"{text!r} is not a commit of the git repository at {ROOT}")
    return found


def holding(command: argparse.ArgumentParser, option: str, commit: str, path: str) -> None:
    """Refuse in one line, exit status 2, before anything runs, the revision ``commit`` (``option``'s) where
    it has no file ``path`` (relative to the repository): the module a benchmark loads from it."""
    found = subprocess.run(["git", "cat-file", "-e", f"{commit}:{path}"], cwd=ROOT, capture_output=True)
    if found.returncode != 0:
        command.error(f"argument {option}: the commit {commit[:12]} has no {path}: name a revision that holds it")


def require(command: argparse.ArgumentParser, module: str, what: str) -> None:
    """Refuse in one line, exit status 2, a run that needs the optional package ``module`` (``what`` it
    is) where it is not installed."""
    if importlib.util.find_spec(module) is None:
        command.exit(2, f"{command.prog}: needs {what} ({module}, in the bench extra: pip install -e '.[bench]')\n")


def check_settings(command: argparse.ArgumentParser, settings: list[str]) -> None:
    """Refuse, as a usage mistake, game settings ``section.key=value`` (``--set``, as ``pegsn run`` takes
    them) that the game's configuration does not take together."""
    from pegsn import config
    from pegsn.errors import PegsnError

    try:
        config.build(overrides=settings, force=True)
    except PegsnError as error:
        command.error(f"argument --set: {error}")
