"""What long work shows while it runs: the stderr console and the progress bar over simulated time.

Shared by the command line (:mod:`pegsn.cli`) and the layers' own commands
(:mod:`pegsn.tracking.cli_track`), so that no layer imports the command line.
"""

from __future__ import annotations

from contextlib import contextmanager

from rich.console import Console
from rich.progress import BarColumn, Progress, TextColumn, TimeElapsedColumn

#: Messages for the user (progress, closing lines, warnings); stdout stays for results (``--json``).
stderr = Console(stderr=True)


@contextmanager
def scan_progress(total_s: float, quiet: bool):
    """A rich progress bar over simulated time on stderr; yields the ``on_scan(t)`` callback."""
    if quiet:
        yield None
        return
    columns = (TextColumn("game"), BarColumn(), TextColumn("t = {task.completed:.0f} s"), TimeElapsedColumn())
    with Progress(*columns, console=stderr, transient=True) as progress:
        task = progress.add_task("game", total=total_s)
        yield lambda t: progress.update(task, completed=t)
