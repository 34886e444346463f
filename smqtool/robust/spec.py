"""The uncertainty set of a design: intervals and boxes of parameters (a plain frozen spec).

Built from an uncertainty file by :mod:`smqtool.robust.uncertainty_file`; every interval is
``(lo, hi)`` with ``lo <= hi``. Units: kg, m (frame F_O), N, N m, degrees in files and
radians here. The set is a box in the parameters below; how it enters the figures (and why its
vertices are exact) is in :mod:`smqtool.robust.vertices`.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]

__all__ = ["Interval", "Uncertainty"]

#: A closed interval (lo, hi), lo <= hi.
Interval = tuple[float, float]


@dataclass(frozen=True)
class Uncertainty:
    """Parameters known to a box (module docstring).

    Attributes
    ----------
    name, description : str
    source : str
        The file it was read from (for messages).
    payload_mass : Interval
        Mass of a point payload rigidly attached [kg] (``(0, 0)``: none).
    payload_com_min, payload_com_max : ndarray, shape (3,)
        Box of its position, frame F_O [m].
    mass_scale : Interval
        Factor on the platform's own masses (frame and quadrotors; the CoM does not move).
    inertia_scale : Interval
        Factor on the frame's inertia (enters only when the frame rotates).
    thrust_scale : dict of str to Interval
        Factor on each quadrotor's thrust bound lambda_bar_i; the key ``*`` applies to every one.
    joint_range_delta : Interval
        Added to every joint range phi_i [rad].
    force_half_width, torque_half_width : ndarray, shape (3,)
        Half-widths of the disturbance box [N, N m] (axes of ``disturbance_frame``).
    disturbance_frame : str
        ``world`` or ``body`` (the same at level attitude).
    fault_count : int
        Quadrotors that may fail at once (0: no faults).
    """

    name: str = "uncertainty"
    description: str = ""
    source: str = ""
    payload_mass: Interval = (0.0, 0.0)
    payload_com_min: FloatArray = field(default_factory=lambda: np.zeros(3))
    payload_com_max: FloatArray = field(default_factory=lambda: np.zeros(3))
    mass_scale: Interval = (1.0, 1.0)
    inertia_scale: Interval = (1.0, 1.0)
    thrust_scale: dict[str, Interval] = field(default_factory=dict)
    joint_range_delta: Interval = (0.0, 0.0)
    force_half_width: FloatArray = field(default_factory=lambda: np.zeros(3))
    torque_half_width: FloatArray = field(default_factory=lambda: np.zeros(3))
    disturbance_frame: str = "world"
    fault_count: int = 0
