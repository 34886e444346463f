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
from enum import StrEnum

import numpy as np
from numpy.typing import NDArray

from smqtool.trajectory.tasks.spec import GainsSpec

FloatArray = NDArray[np.float64]

__all__ = ["EventSpec", "FaultMode", "FaultSpec", "GainsSpec", "PayloadSpec", "ScenarioSpec"]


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


class FaultMode(StrEnum):
    """How a quadrotor fails in flight.

    ``dead``: it gives no thrust. ``stuck``: its thrust vector stays frozen at
    the last command before the failure. ``weak``: its thrust bound and its
    delivered thrust are scaled by the fault's ``thrust_scale``.
    """

    DEAD = "dead"
    STUCK = "stuck"
    WEAK = "weak"


@dataclass(frozen=True)
class FaultSpec:
    """One quadrotor failing in flight.

    Attributes
    ----------
    quadrotor : int
        0-based index of the failing quadrotor (files name it ``q1`` .. ``qn``).
    at_s : float
        Failure instant [s] (the first control period at or after it applies it).
    mode : FaultMode
    thrust_scale : float
        Fraction of its command and of its bound λ̄ the quadrotor still gives, in
        (0, 1]; used by ``weak`` only.
    detected_after_s : float or None
        Detection delay [s] after ``at_s``; ``None``: never detected (the
        allocator goes on as if nothing happened).
    """

    quadrotor: int
    at_s: float
    mode: FaultMode
    thrust_scale: float = 1.0
    detected_after_s: float | None = None


@dataclass(frozen=True)
class PayloadSpec:
    """A point mass rigidly attached to the true frame, unknown to the controller.

    Attributes
    ----------
    mass_kg : float
        [kg], >= 0.
    com_m : ndarray, shape (3,)
        Its position in design coordinates (F_O axes) [m].
    """

    mass_kg: float
    com_m: FloatArray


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
    faults: tuple[FaultSpec, ...] = ()
    payload: PayloadSpec | None = None
    thrust_scale: float = 1.0  # every TRUE rotor gives this fraction of its command, capped at that of lambda_max
