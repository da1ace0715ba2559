"""The progress bar over simulated time, and that no layer imports the command line to get it."""

import ast
from pathlib import Path

import pegsn
from pegsn.progress import scan_progress


def test_quiet_yields_no_callback_and_the_bar_takes_scan_times():
    with scan_progress(10.0, quiet=True) as on_scan:
        assert on_scan is None
    with scan_progress(10.0, quiet=False) as on_scan:
        for t in range(11):
            on_scan(float(t))


def test_only_the_command_line_imports_the_command_line():
    root = Path(pegsn.__file__).parent
    importers = []
    for source in root.rglob("*.py"):
        for node in ast.walk(ast.parse(source.read_text())):
            names = [node.module] if isinstance(node, ast.ImportFrom) else (
                [a.name for a in node.names] if isinstance(node, ast.Import) else [])
            if "pegsn.cli" in names and source.name != "cli.py":
                importers.append(str(source.relative_to(root)))
    assert importers == []
