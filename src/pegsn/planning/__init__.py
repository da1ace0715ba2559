"""Planning layer (section VI): references for the pursuers, chosen by ``planning.method``."""

from __future__ import annotations

from pegsn.errors import PegsnError
from pegsn.planning.base import Planner, References
from pegsn.planning.encircle import EncirclePlanner
from pegsn.planning.none import NoPlanner
from pegsn.planning.sequential import SequentialPlanner
from pegsn.planning.simultaneous import SimultaneousPlanner

#: name (``planning.method``) -> class with ``from_config(config)``
PLANNERS: dict[str, type] = {"none": NoPlanner, "sequential": SequentialPlanner, "simultaneous": SimultaneousPlanner,
                             "encircle": EncirclePlanner}


def make_planner(config) -> Planner:
    """The planner that ``config.planning.method`` names, built from the scenario."""
    method = config.planning.method
    if method not in PLANNERS:
        raise PegsnError(f"planning.method: must be one of {', '.join(sorted(PLANNERS))}, got {method!r}")
    return PLANNERS[method].from_config(config)


__all__ = ["PLANNERS", "Planner", "References", "EncirclePlanner", "NoPlanner", "SequentialPlanner", "SimultaneousPlanner",
           "make_planner"]
