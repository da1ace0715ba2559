"""Capture control: time-to-capture and minimum-time feedback (paper section V, errata 1 and 4).

A controller is a function ``(e, v, u_max) -> u`` over a batch: errors ``e``, ``v`` of shape
``(..., d)`` [m], [m/s], bounds ``u_max`` scalar or ``(d,)`` [m/s^2], acceleration ``u`` of shape
``(..., d)``. The names of ``control.method`` are registered in :mod:`pegsn.registry` as factories
``(control: ControlConfig, dt_s) -> Controller`` (the discrete-time and robust laws need the control
step and the bounds; the robust law's keys are :class:`~pegsn.config.RobustControl`);
:func:`make_controller` builds the configured one.

* ``bang-bang``: the sampled continuous law (12) (errata 1), which chatters when sampled;
* ``discrete``: Gao's / Han's discrete-time minimum-time law ``fhan`` (errata 6);
* ``robust``: the min-max feedback (19) over ``control.levels`` quantized inputs with bounds
  ``control.w_bound``, ``z_bound``, ``n_bound`` (errata 3).
"""

from __future__ import annotations

import functools
from collections.abc import Callable

import numpy as np

from pegsn import config as configuration
from pegsn.config import ControlConfig, RobustControl
from pegsn.control.discrete import discrete_min_time, fhan
from pegsn.control.min_time import (
    CURVE_RTOL,
    axis_time,
    bang_bang,
    capture_error,
    switching_function,
    time_to_capture,
    time_to_capture_matrix,
)
from pegsn.control.robust import corner_claim, robust_min_time, uncertainty_offsets, worst_case_time
from pegsn.errors import PegsnError
from pegsn.registry import entry, register

Controller = Callable[[np.ndarray, np.ndarray, np.ndarray | float], np.ndarray]
ControllerFactory = Callable[[ControlConfig, float], Controller]


def _robust(control: RobustControl, dt_s: float) -> Controller:
    return functools.partial(robust_min_time, dt=dt_s, w=control.w_bound, z=control.z_bound,
                             n=control.n_bound, levels=control.levels, max_over=control.max_over)


register("control", "bang-bang", lambda control, dt_s: bang_bang)
register("control", "discrete", lambda control, dt_s: functools.partial(discrete_min_time, dt=dt_s))
register("control", "robust", _robust, RobustControl)


def make_controller(control: ControlConfig, dt_s: float) -> Controller:
    """The controller ``control.method`` names, for the control step ``dt_s`` [s]; a bare
    ``ControlConfig(method=...)`` takes the defaults of the method's own keys."""
    try:
        control = configuration.section("control", control)
    except ValueError as error:
        raise PegsnError(str(error)) from None
    return entry("control", control.method).obj(control, dt_s)


__all__ = [
    "CURVE_RTOL",
    "Controller",
    "ControllerFactory",
    "axis_time",
    "bang_bang",
    "capture_error",
    "corner_claim",
    "discrete_min_time",
    "fhan",
    "make_controller",
    "robust_min_time",
    "uncertainty_offsets",
    "worst_case_time",
    "switching_function",
    "time_to_capture",
    "time_to_capture_matrix",
]
