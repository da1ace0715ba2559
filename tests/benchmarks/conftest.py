"""The benchmark scripts (``benchmarks/*.py``) loaded in this process as ``python benchmarks/NAME`` runs
them (their folder first on ``sys.path``), and their command lines parsed without running them."""

import argparse
import importlib
import re
import runpy
from pathlib import Path

import pytest

BENCHMARKS = Path(__file__).parents[2] / "benchmarks"


class Parsed(Exception):
    """Raised by a parse-only parser with the namespace it read (``args[0]``)."""


@pytest.fixture
def script(monkeypatch):
    """``script(NAME)``: the globals of ``benchmarks/NAME``, run as a module (its ``main`` not called)."""
    monkeypatch.syspath_prepend(str(BENCHMARKS))
    return lambda name: runpy.run_path(str(BENCHMARKS / name))


@pytest.fixture
def parse_only(monkeypatch, script):
    """``parse_only(NAME, ARGV)``: the namespace ``benchmarks/NAME``'s ``main`` parses from ``ARGV``; it stops
    there (``benchmarks/_args.py``'s parser raising :class:`Parsed`), before anything is measured."""
    args = importlib.import_module("_args")  # the script fixture put its folder on sys.path

    class ParseOnly(args.OneLineParser):
        def parse_args(self, argv=None, namespace=None):
            raise Parsed(super().parse_args(argv, namespace))

        def parse_intermixed_args(self, argv=None, namespace=None):
            raise Parsed(super().parse_intermixed_args(argv, namespace))

    monkeypatch.setattr(args, "OneLineParser", ParseOnly)

    def parse(name: str, argv: list[str]) -> argparse.Namespace:
        with pytest.raises(Parsed) as parsed:
            script(name)["main"](argv)
        return parsed.value.args[0]
    return parse


@pytest.fixture
def refusal(script, capsys):
    """``refusal(NAME, ARGV)``: the one line ``benchmarks/NAME`` prints refusing ``ARGV``, having checked that
    it exits with status 2, that the line is all it prints and that it begins with the script's name."""
    def refuse(name: str, argv: list[str]) -> str:
        main = script(name)["main"]
        capsys.readouterr()
        with pytest.raises(SystemExit) as exit_:
            main(argv)
        out, err = capsys.readouterr()
        assert exit_.value.code == 2 and out == "", (exit_.value.code, out)
        assert len(err.splitlines()) == 1 and re.match(rf"{re.escape(name)}( \w+)?: ", err), err  # or its subcommand
        return err.rstrip("\n")
    return refuse
