"""The simulation: :class:`Game`, the loop that runs every layer on its clock, and :func:`run` over it."""

from pegsn.sim.game import Game, Observation, Truth, run
from pegsn.sim.result import GameResult, History

__all__ = ["Game", "GameResult", "History", "Observation", "Truth", "run"]
