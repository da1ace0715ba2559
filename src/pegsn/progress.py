"""What long work shows while it runs: the stderr console, the progress bar over simulated time, and
the one-time notice that the compiled kernels are being built.

Shared by the command line (:mod:`pegsn.cli`) and the layers' own commands
(:mod:`pegsn.tracking.cli_track`), so that no layer imports the command line.
"""

from __future__ import annotations

import os
from contextlib import contextmanager
from pathlib import Path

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


def kernels_compiled() -> bool:
    """Whether numba has cached compiled kernels for this installation (its ``*.nbi`` index files,
    beside the package's modules or under ``NUMBA_CACHE_DIR``)."""
    roots = [Path(__file__).parent] + ([Path(os.environ["NUMBA_CACHE_DIR"])] if os.environ.get("NUMBA_CACHE_DIR")
                                       else [])
    return any(next(root.rglob("*.nbi"), None) is not None for root in roots if root.is_dir())


def announce_compilation() -> None:
    """Say, before the first game of an installation, that the kernels are being compiled and for how
    long, so a minute without output is not taken for a hang; silent once they are cached."""
    if not kernels_compiled():
        stderr.print("pegsn: first run: compiling the numerical kernels (numba), about 1-2 minutes on two "
                     "cores; later runs reuse them and start at once", markup=False, soft_wrap=True)
