"""Simulation scenario specs: the validated contents of a scenario file, as plain frozen dataclasses.

A scenario says *under which conditions* a task is flown in ``smqtool simulate``:
controller gains, rates, initial pose error, external wrench events, sensor noise
and delay, unmodelled disturbances, parameter mismatch, the low-level quadrotor
loop of the ``quadrotors`` plant, and the random seed. Every field has a
default: an ideal, noise-free run. :mod:`smqtool.simulation.scenario.reader`
builds a spec from a scenario file (schema there).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from smqtool.trajectory.tasks.spec import GainsSpec

FloatArray = NDArray[np.float64]

__all__ = ["EventSpec", "GainsSpec", "ScenarioSpec"]


@dataclass(frozen=True)
class EventSpec:
    """An external wrench applied over ``[start, end)``.

    Attributes
    ----------
    start, end : float
        Time window [s].
    force, torque : ndarray, shape (3,)
        [N], [N m], components in F_W (``frame='world'``) or F_O (``'body'``).
    frame : str
    point : str or ndarray
        ``'com'``, ``'tool-tip'``, or a point in design coordinates [m] (F_O axes).
    """

    start: float
    end: float
    force: FloatArray
    torque: FloatArray
    frame: str
    point: str | FloatArray


@dataclass(frozen=True)
class ScenarioSpec:
    """A validated scenario file (see the module docstring for meanings and units)."""

    name: str = "ideal"
    description: str = ""
    seed: int = 0
    duration: float | None = None
    control_rate_hz: float = 500.0
    sim_rate_hz: float = 1000.0
    gains: GainsSpec = field(default_factory=GainsSpec)
    initial_position_error: FloatArray = field(default_factory=lambda: np.zeros(3))
    initial_attitude_error: FloatArray = field(default_factory=lambda: np.zeros(3))  # [yaw, pitch, roll] rad
    position_noise: float = 0.0
    attitude_noise: float = 0.0  # rad
    velocity_noise: float = 0.0
    rate_noise: float = 0.0  # rad/s
    delay: float = 0.0
    force_std: float = 0.0
    torque_std: float = 0.0
    correlation_time: float = 1.0
    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    low_level_bandwidth: float = 40.0  # rad/s
    low_level_damping: float = 0.8
    thrust_lag: float = 0.02
    roll_damping: float = 0.0
    events: tuple[EventSpec, ...] = ()
    infeasible_policy: str = "nearest"
    source: str = ""
