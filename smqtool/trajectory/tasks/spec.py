"""Task specs: the validated, unit-converted contents of a task file, as plain frozen dataclasses.

A task says *what the platform should do*: a parametric primitive (hover,
line, circle, rectangle, waypoints), a sampled CSV trajectory, or a base
task's path flown with a stored speed profile; the tracked point (system CoM
or tool tip), the attitude, an optional expected external wrench and
optional controller gains. Positions are in F_W (NED) [m], durations [s],
angles [rad] (the files give degrees). :mod:`smqtool.trajectory.tasks.reader`
builds these specs from the mapping :mod:`smqtool.io` reads; the maths
(derivatives, inverse dynamics) is in the rest of :mod:`smqtool.trajectory`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import ArgumentError

FloatArray = NDArray[np.float64]

__all__ = [
    "PRIMITIVES",
    "TIMINGS",
    "AttitudeKey",
    "AttitudeSpec",
    "BSplineSpec",
    "CircleSpec",
    "ExternalWrenchSpec",
    "GainsSpec",
    "HoverSpec",
    "LineSpec",
    "ProfileSpec",
    "RectangleSpec",
    "SampledSpec",
    "TaskSpec",
    "TimingSpec",
    "TrajectorySpec",
    "WaypointSpec",
    "WaypointsSpec",
]

PRIMITIVES = ("hover", "line", "circle", "rectangle", "waypoints", "sampled", "profile", "bspline")
TIMINGS = ("constant", "ramp", "minimum-jerk")


@dataclass(frozen=True)
class GainsSpec:
    """Controller gains of (20)/(37) given in a file; ``None`` entries fall back to the controller's defaults.

    Attributes
    ----------
    k_x, k_r, k_v : float or None
        Position, attitude and velocity gains (> 0).
    eta : ndarray, shape (3,), or None
        Three distinct positive attitude weights (Section IV-A).
    """

    k_x: float | None = None
    k_r: float | None = None
    k_v: float | None = None
    eta: FloatArray | None = None


@dataclass(frozen=True)
class AttitudeSpec:
    """Desired attitude given in the file.

    Attributes
    ----------
    ypr : ndarray, shape (3,)
        ``[yaw, pitch, roll]`` [rad], ZYX angles of R_d (F_O -> F_W). For a
        pointing attitude roll is 0 and yaw/pitch are those of the bar direction
        r_d^w = R_d r_e^o (Eqs. (27)-(29)).
    pointing : bool
        True when given as ``attitude.pointing`` (rank-5 designs).
    field : str
        Dotted path of the roll entry (for error messages), "" when defaulted.
    given : bool
        False when the file has no ``attitude`` (level by default).
    """

    ypr: FloatArray
    pointing: bool = False
    field: str = ""
    given: bool = True


@dataclass(frozen=True)
class TimingSpec:
    """Timing law along a path: ``constant`` speed, ``ramp`` (smooth start/stop), ``minimum-jerk``.

    Attributes
    ----------
    law : str
        One of :data:`TIMINGS`.
    ramp : float
        Duration of each speed ramp for ``ramp`` [s] (0 otherwise).
    """

    law: str = "constant"
    ramp: float = 0.0


@dataclass(frozen=True)
class HoverSpec:
    """Hold a position: ``position`` (3,) F_W [m] for ``duration`` [s]."""

    position: FloatArray
    duration: float
    primitive: str = "hover"


@dataclass(frozen=True)
class LineSpec:
    """Straight line ``start`` -> ``end`` (3,) F_W [m] in ``duration`` [s] (default minimum-jerk)."""

    start: FloatArray
    end: FloatArray
    duration: float
    timing: TimingSpec
    primitive: str = "line"


@dataclass(frozen=True)
class CircleSpec:
    """Horizontal circle (constant D) in F_W.

    Attributes
    ----------
    center : ndarray, shape (3,)
        F_W [m].
    radius : float
        [m].
    laps : float
        Number of turns.
    start_angle : float
        Start at ``center + radius [cos a, sin a, 0]`` [rad] (0 = north of the centre).
    direction : int
        +1 clockwise seen from above (N -> E), -1 counter-clockwise.
    duration : float
        [s].
    timing : TimingSpec
    """

    center: FloatArray
    radius: float
    laps: float
    start_angle: float
    direction: int
    duration: float
    timing: TimingSpec
    primitive: str = "circle"


@dataclass(frozen=True)
class RectangleSpec:
    """Horizontal rectangle with circular-arc corners, starting mid north side.

    Attributes
    ----------
    center : ndarray, shape (3,)
        F_W [m].
    size : ndarray, shape (2,)
        Side lengths along N and E [m].
    corner_radius : float
        Radius of the corner arcs [m], in (0, min(size)/2].
    laps, direction, duration, timing
        As for :class:`CircleSpec`.
    """

    center: FloatArray
    size: FloatArray
    corner_radius: float
    laps: float
    direction: int
    duration: float
    timing: TimingSpec
    primitive: str = "rectangle"


@dataclass(frozen=True)
class WaypointSpec:
    """One waypoint: position (3,) F_W [m], attitude ypr (3,) [rad], time to reach it [s] (0 for the first)."""

    position: FloatArray
    ypr: FloatArray
    duration: float
    roll_field: str = ""


@dataclass(frozen=True)
class WaypointsSpec:
    """Rest-to-rest minimum-jerk segments through the waypoints (position and angles)."""

    points: tuple[WaypointSpec, ...]
    primitive: str = "waypoints"

    @property
    def duration(self) -> float:
        """Total duration [s]."""
        return float(sum(p.duration for p in self.points))


@dataclass(frozen=True)
class SampledSpec:
    """A CSV trajectory (columns ``t, north, east, down`` [s, m] and optional ``yaw_deg, pitch_deg, roll_deg``).

    Attributes
    ----------
    csv : Path
        The CSV file (resolved against the task file's folder).
    position_noise : float
        Standard deviation of the position noise [m]; 0 interpolates (see
        :mod:`smqtool.trajectory.tasks.sampled`).
    attitude_noise : float
        Standard deviation of the angle noise [rad].
    time_scale : float
        alpha: the trajectory is flown as x(t / alpha) (1 = as sampled).
    """

    csv: Path
    position_noise: float = 0.0
    attitude_noise: float = 0.0
    time_scale: float = 1.0
    primitive: str = "sampled"


@dataclass(frozen=True)
class ProfileSpec:
    """A base task's geometric path flown with a stored speed profile s_dot(s) (time-optimal retiming).

    Attributes
    ----------
    base : TaskSpec
        The task whose path is retimed (its own timing is ignored).
    base_file : Path
        Where it was read from.
    profile_csv : Path
        CSV with columns ``s, sdot``: grid of the path parameter in [0, 1] (strictly increasing,
        0 and 1 included) and the speed s_dot >= 0 at each grid point [1/s]; between grid
        points s_ddot is constant (the TOPP-RA discretisation), so the motion is exact.
    time_scale : float
        alpha: flown as x(t / alpha).
    """

    base: TaskSpec
    base_file: Path
    profile_csv: Path
    time_scale: float = 1.0
    primitive: str = "profile"


@dataclass(frozen=True)
class AttitudeKey:
    """An attitude key of a B-spline path: curve parameter ``u`` in [0, 1] and ZYX angles ``ypr`` (3,) [rad]."""

    u: float
    ypr: FloatArray


@dataclass(frozen=True)
class BSplineSpec:
    """A uniform cubic B-spline path (:mod:`smqtool.trajectory.tasks.bspline`) flown with a timing law.

    Attributes
    ----------
    control_csv : Path
        CSV of the control points (columns ``north, east, down`` [m], F_W), at least 4.
    duration : float
        [s].
    timing : TimingSpec
        Timing law of the curve parameter u (default minimum-jerk: rest to rest).
    attitude_keys : tuple of AttitudeKey
        Attitudes along the curve (u from 0 to 1, strictly increasing), joined by SO(3)
        geodesics; empty: the task's constant attitude.
    """

    control_csv: Path
    duration: float
    timing: TimingSpec
    attitude_keys: tuple[AttitudeKey, ...] = ()
    primitive: str = "bspline"


TrajectorySpec = (
    HoverSpec | LineSpec | CircleSpec | RectangleSpec | WaypointsSpec | SampledSpec | ProfileSpec | BSplineSpec
)


@dataclass(frozen=True)
class ExternalWrenchSpec:
    """Expected external wrench F_e (Eq. (4)), constant in ``frame``.

    Attributes
    ----------
    force : ndarray, shape (3,)
        [N], components in F_W (``frame == "world"``) or F_O (``"body"``).
    torque : ndarray, shape (3,)
        [N m], same frame, about the system CoM.
    frame : str
        ``world`` or ``body``.
    point : str
        ``com`` or ``tool-tip``: where the force acts.
    """

    force: FloatArray
    torque: FloatArray
    frame: str = "world"
    point: str = "com"


@dataclass(frozen=True)
class TaskSpec:
    """A validated task file.

    Attributes
    ----------
    name, description : str
    point : str
        Tracked point: ``com`` (system CoM x_c) or ``tool-tip`` (x_e, Eq. (18)).
    attitude : AttitudeSpec
        Default / constant attitude (waypoints may override it per point).
    trajectory : TrajectorySpec
    external_wrench : ExternalWrenchSpec or None
    source : str
        File name for messages.
    gains : GainsSpec or None
        Optional ``controller`` block (k_x, k_r, k_v, eta) used by ``simulate``
        unless a scenario or gains file gives its own.
    """

    name: str
    description: str
    point: str
    attitude: AttitudeSpec
    trajectory: TrajectorySpec
    external_wrench: ExternalWrenchSpec | None
    source: str
    gains: GainsSpec | None = None

    def retimed(self, alpha: float) -> TaskSpec:
        """The same task flown as x_d(t / alpha): every duration times alpha (docs/conventions.md §7).

        Parameters
        ----------
        alpha : float
            Time-scale factor > 0 (> 1 slower, < 1 faster).

        Raises
        ------
        ArgumentError
            ``alpha`` not a finite number > 0.
        """
        if not (alpha > 0 and math.isfinite(alpha)):
            raise ArgumentError("alpha", f"time scale must be a finite number > 0, got {alpha}")
        tr = self.trajectory
        new: TrajectorySpec
        if isinstance(tr, WaypointsSpec):
            new = replace(tr, points=tuple(replace(p, duration=p.duration * alpha) for p in tr.points))
        elif isinstance(tr, SampledSpec | ProfileSpec):
            new = replace(tr, time_scale=tr.time_scale * alpha)
        elif isinstance(tr, HoverSpec):
            new = replace(tr, duration=tr.duration * alpha)
        else:
            new = replace(tr, duration=tr.duration * alpha, timing=replace(tr.timing, ramp=tr.timing.ramp * alpha))
        return replace(self, trajectory=new)
