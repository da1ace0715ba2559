"""Experiments: the paper's figures and Monte Carlo studies, each a function of an output folder.

``figures()`` maps a name (``pegsn figure NAME``) to ``make(out: Path, seed: int) -> list[Path]``,
which writes its pictures and data under ``out`` and returns the files it wrote. The Monte Carlo
figures (``sn-value``, ``fast-evaders``) also take ``seeds`` and ``workers`` keywords.
"""

import functools
from collections.abc import Callable
from pathlib import Path

FigureMaker = Callable[[Path, int], list[Path]]


def figures() -> dict[str, FigureMaker]:
    """The figure registry. Built on call: the figure modules load the whole simulation and
    matplotlib, which ``pegsn sweep`` and its Dask workers (this package's ``sweep``) do not need."""
    from pegsn.experiments import assignment_ratio, avoidance, fig4, fig5, fig6, open_questions

    registry = {"fig4": fig4.make, "fig5": fig5.make, "fig6": fig6.make, "assignment-ratio": assignment_ratio.make}
    registry.update({name: avoidance.make_scene_figure(name) for name in ("swap", "cross3", "ring")})
    registry.update({name: functools.partial(open_questions.make, name) for name in open_questions.SWEEPS})
    return registry
