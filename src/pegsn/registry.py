"""The plug-in registry: every algorithm of a layer, built-in or not, selected by its name.

``register(layer, name, obj, config=None)`` puts ``obj`` under ``name`` in ``layer``'s registry:

* ``assignment``: the function ``cost (P, E) -> (rows, cols)`` (:mod:`pegsn.assignment.base`);
* ``tracking``, ``planning``, ``following``: a factory ``Config -> instance`` of the layer's
  Protocol (:class:`~pegsn.tracking.base.Tracker`, :class:`~pegsn.planning.base.Planner`,
  :class:`~pegsn.following.base.Follower`);
* ``control``: a factory ``(control section, dt_s) -> controller (e, v, u_max) -> u``
  (:mod:`pegsn.control`; the followers build it, and Fig. 4 builds it without a whole Config);
* ``evaders``: a factory ``Config -> Motion`` of the evaders' motion (``evaders.model``): eq. (22)'s
  acceleration noise and an optional :class:`~pegsn.dynamics.evaders.EvasionPolicy`.

``config``, optional, is the method's own configuration model: a subclass of the layer's section
(:class:`pegsn.config.TrackingConfig`, ...) adding its parameters, selected when the section names
the method; without one the method takes the section's common keys only. The configuration
validates every method name against these registries when it is loaded.

Built-in algorithms register themselves through :func:`register` when their layer is imported.
A plug-in is a module that calls :func:`register`; a game finds it by one of
* ``sim.plugins = ["my_package.my_module"]`` in the configuration: imported wherever the
  configuration is validated or a game is built (so every worker of a sweep imports it too);
* the entry-point group ``pegsn.plugins`` of an installed package, loaded on first use.
"""

from __future__ import annotations

import importlib
from collections.abc import Iterable
from dataclasses import dataclass
from importlib.metadata import entry_points
from typing import Any

from pegsn.errors import PegsnError

#: layer -> (the configuration section that names its method, the key that names it)
LAYERS: dict[str, tuple[str, str]] = {
    "tracking": ("tracking", "method"),
    "assignment": ("assignment", "method"),
    "planning": ("planning", "method"),
    "following": ("following", "method"),
    "control": ("control", "method"),
    "evaders": ("evaders", "model"),
}

#: The modules whose import registers the built-in algorithms of each layer.
BUILTINS: dict[str, str] = {
    "tracking": "pegsn.tracking",
    "assignment": "pegsn.assignment",
    "planning": "pegsn.planning",
    "following": "pegsn.following",
    "control": "pegsn.control",
    "evaders": "pegsn.dynamics.evaders",
}

ENTRY_POINT_GROUP = "pegsn.plugins"


@dataclass(frozen=True)
class Entry:
    """One registered algorithm: what the layer calls, and its configuration model (or None)."""

    name: str
    obj: Any
    config: type | None = None


_REGISTRY: dict[str, dict[str, Entry]] = {layer: {} for layer in LAYERS}
_entry_points_loaded = False


def register(layer: str, name: str, obj: Any, config: type | None = None) -> Any:
    """Register ``obj`` as method ``name`` of ``layer`` (see the module docstring); returns ``obj``.

    Registering a name again replaces it (a plug-in may override a built-in on purpose).
    """
    if layer not in LAYERS:
        raise PegsnError(f"register: unknown layer {layer!r}; the layers are {', '.join(LAYERS)}")
    if not isinstance(name, str) or not name:
        raise PegsnError(f"register: a {layer} method's name must be a non-empty string, got {name!r}")
    if config is not None:
        from pegsn import config as configuration

        base = configuration.SECTIONS[LAYERS[layer][0]]
        if not (isinstance(config, type) and issubclass(config, base)):
            raise PegsnError(f"register: the configuration model of {layer} {name!r} must subclass "
                             f"pegsn.config.{base.__name__}")
    _REGISTRY[layer][name] = Entry(name, obj, config)
    return obj


def entries(layer: str) -> dict[str, Entry]:
    """Every registered method of ``layer``, by name (the built-ins and entry points loaded first)."""
    importlib.import_module(BUILTINS[layer])
    _load_entry_points()
    return dict(_REGISTRY[layer])


def entry(layer: str, name: str) -> Entry:
    """The entry of ``name`` in ``layer``; an unknown name is the one-line error listing the names."""
    known = entries(layer)
    if name not in known:
        section, key = LAYERS[layer]
        raise PegsnError(f"{section}.{key}: must be one of {', '.join(sorted(known))}, got {name!r}")
    return known[name]


def load_plugins(modules: Iterable[str]) -> None:
    """Import the plug-in modules ``sim.plugins`` names (each registers its algorithms)."""
    for module in modules:
        try:
            importlib.import_module(module)
        except Exception as error:  # noqa: BLE001 - any failure of a user's module is one line
            raise PegsnError(f"sim.plugins: cannot import {module!r} ({type(error).__name__}: {error})") from None


def _load_entry_points() -> None:
    global _entry_points_loaded
    if _entry_points_loaded:
        return
    _entry_points_loaded = True
    for point in entry_points(group=ENTRY_POINT_GROUP):
        point.load()
