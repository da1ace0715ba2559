"""Tracking: reports in, tracks out. Trackers are registered by name (``tracking.method``) in
:mod:`pegsn.registry`, each as a factory ``Config -> Tracker``."""

from __future__ import annotations

from pegsn.config import Config, HierarchicalMCMCDATracking, MCMCDATracking
from pegsn.registry import entry, register
from pegsn.tracking.base import Track, Tracker
from pegsn.tracking.gnn import GNNTracker
from pegsn.tracking.hierarchical import HierarchicalMCMCDATracker
from pegsn.tracking.online import MCMCDATracker

register("tracking", "gnn", GNNTracker.from_config)
register("tracking", "mcmcda", MCMCDATracker.from_config, MCMCDATracking)
register("tracking", "mcmcda-hierarchical", HierarchicalMCMCDATracker.from_config, HierarchicalMCMCDATracking)


def make_tracker(config: Config) -> Tracker:
    """The tracker that ``config.tracking.method`` names, built from the scenario."""
    return entry("tracking", config.tracking.method).obj(config)


__all__ = ["GNNTracker", "HierarchicalMCMCDATracker", "MCMCDATracker", "Track", "Tracker", "make_tracker"]
