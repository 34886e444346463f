"""Task (trajectory) files: YAML schema, strict loading into typed specs, and writing back.

A task file describes *what the platform should do*: a parametric primitive
(hover, line, circle, rectangle, waypoints) or a sampled CSV trajectory, the
tracked point (system CoM or tool tip), the attitude, and an optional expected
external wrench. This module only validates and converts units (degrees ->
radians); the maths (derivatives, inverse dynamics) lives in
:mod:`smqtool.trajectory`, which builds evaluable trajectories from these specs.
Like the design loader it is the only place that knows YAML; the CSV samples of
a ``sampled`` trajectory are read by :mod:`smqtool.trajectory.sampled`.

Schema (every key checked; unknown keys are errors)::

    name: s3q-rectangle            # required
    description: ...               # optional
    point: com                     # com | tool-tip   (default com)
    attitude:                      # default level: all angles 0
      yaw_deg: 0                   # R_d = Rz(yaw) Ry(pitch) Rx(roll), F_O -> F_W (NED)
      pitch_deg: 0
      roll_deg: 0
    # or, for rank-5 (S2Q-like) designs, the pointing direction of the bar (Section V):
    # attitude: {pointing: {yaw_deg: 45, pitch_deg: 0}}
    external_wrench:               # optional expected F_e, constant
      force_N: [0, 0, 0]
      torque_Nm: [0, 0, 0]
      frame: world                 # world | body   (components in F_W or F_O)
      point: com                   # com | tool-tip (where the force acts)
    trajectory:
      primitive: rectangle         # hover | line | circle | rectangle | waypoints | sampled
      ...                          # primitive fields, see the README ("Task files")

Positions are in F_W (NED) [m], durations [s], angles [deg] in the file and
[rad] in the specs. :mod:`smqtool.design.task_writer` writes specs back (the
retimed tasks of ``certify-trajectory --time-scale``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.design.loader import designs_dir, load_yaml
from smqtool.design.scenario import GainsSpec, parse_gains
from smqtool.design.schema import Reader, join
from smqtool.errors import TaskError

FloatArray = NDArray[np.float64]

__all__ = [
    "PRIMITIVES",
    "ProfileSpec",
    "TIMINGS",
    "AttitudeSpec",
    "CircleSpec",
    "ExternalWrenchSpec",
    "HoverSpec",
    "LineSpec",
    "RectangleSpec",
    "SampledSpec",
    "TaskSpec",
    "TimingSpec",
    "WaypointSpec",
    "WaypointsSpec",
    "bundled_tasks",
    "load_task_spec",
    "parse_task",
    "resolve_task_path",
    "tasks_dir",
]

PRIMITIVES = ("hover", "line", "circle", "rectangle", "waypoints", "sampled", "profile")
TIMINGS = ("constant", "ramp", "minimum-jerk")
_ANGLES = ("yaw_deg", "pitch_deg", "roll_deg")


# ---- specs ------------------------------------------------------------------------------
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
        :mod:`smqtool.trajectory.sampled`).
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


TrajectorySpec = HoverSpec | LineSpec | CircleSpec | RectangleSpec | WaypointsSpec | SampledSpec | ProfileSpec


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
        """The same task flown as x_d(t / alpha): every duration times alpha (NOTES.md §7).

        Parameters
        ----------
        alpha : float
            Time-scale factor > 0 (> 1 slower, < 1 faster).
        """
        if not (alpha > 0 and math.isfinite(alpha)):
            raise TaskError(self.source, "", f"time scale must be a finite number > 0, got {alpha}")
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


# ---- locating files -------------------------------------------------------------------------
def tasks_dir() -> Path:
    """Folder of the bundled tasks (``designs/tasks``)."""
    return designs_dir() / "tasks"


def bundled_tasks() -> list[str]:
    """Names of the bundled task files (stems in ``designs/tasks``)."""
    return sorted(p.stem for p in tasks_dir().glob("*.yaml"))


def resolve_task_path(spec: str | Path) -> Path:
    """A task given by path, or by the name of a bundled task."""
    p = Path(spec)
    if p.is_file():
        return p
    cand = tasks_dir() / f"{spec}.yaml"
    if cand.is_file():
        return cand
    names = ", ".join(bundled_tasks())
    raise TaskError(str(spec), "", f"no such task file or bundled task (bundled: {names})")


def load_task_spec(spec: str | Path) -> TaskSpec:
    """Load and validate a task file (path or bundled name).

    Raises
    ------
    TaskError
        ``FILE: field.path: problem`` for any malformed or impossible input.
    """
    path = resolve_task_path(spec)
    return parse_task(load_yaml(path, TaskError), str(path), path.parent)


# ---- parsing ----------------------------------------------------------------------------------
def _choice(r: Reader, node: Any, path: str, options: tuple[str, ...]) -> str:
    s = r.string(node, path)
    if s not in options:
        raise r.fail(path, f"must be one of {', '.join(options)}, got {s!r}")
    return s


def _angles(r: Reader, node: Any, path: str, base: FloatArray, allow_roll: bool = True) -> FloatArray:
    out = base.copy()
    for k, key in enumerate(_ANGLES):
        if key in node:
            if key == "roll_deg" and not allow_roll:
                raise r.fail(join(path, key), "roll is not allowed with attitude.pointing (rotation about the bar)")
            out[k] = math.radians(r.number(node[key], join(path, key), ge=-360.0, le=360.0))
    if abs(out[1]) >= math.radians(89.0):
        raise r.fail(join(path, "pitch_deg"), "must be within (-89, 89) deg (ZYX angles are singular at +-90)")
    return out


def _attitude(r: Reader, node: Any) -> AttitudeSpec:
    if node is None:
        return AttitudeSpec(np.zeros(3), given=False)
    a = r.mapping(node, "attitude", required=(), optional=(*_ANGLES, "pointing"))
    if "pointing" in a:
        if any(k in a for k in _ANGLES):
            raise r.fail("attitude", "give either pointing or yaw/pitch/roll angles, not both")
        pn = r.mapping(a["pointing"], "attitude.pointing", required=("yaw_deg", "pitch_deg"))
        ypr = _angles(r, pn, "attitude.pointing", np.zeros(3), allow_roll=False)
        return AttitudeSpec(ypr, pointing=True, field="attitude.pointing")
    ypr = _angles(r, a, "attitude", np.zeros(3))
    return AttitudeSpec(ypr, pointing=False, field="attitude.roll_deg" if "roll_deg" in a else "")


def _timing(r: Reader, node: Any, path: str, default: str, duration: float) -> TimingSpec:
    law = _choice(r, node.get("timing", default), join(path, "timing"), TIMINGS)
    if law == "ramp":
        if "ramp_s" not in node:
            raise r.fail(join(path, "ramp_s"), "required with timing: ramp")
        ramp = r.number(node["ramp_s"], join(path, "ramp_s"), gt=0.0)
        if 2 * ramp > duration:
            raise r.fail(join(path, "ramp_s"), f"two ramps ({2 * ramp:g} s) do not fit in duration_s {duration:g}")
        return TimingSpec("ramp", ramp)
    if "ramp_s" in node:
        raise r.fail(join(path, "ramp_s"), f"only used with timing: ramp (timing is {law})")
    return TimingSpec(law, 0.0)


def _direction(r: Reader, node: Any, path: str) -> int:
    return 1 if _choice(r, node.get("direction", "cw"), join(path, "direction"), ("cw", "ccw")) == "cw" else -1


def _trajectory(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    p = "trajectory"
    if not isinstance(node, dict):
        raise r.fail(p, "must be a mapping with a primitive key")
    if "primitive" not in node:
        raise r.fail(join(p, "primitive"), f"required key is missing (one of: {', '.join(PRIMITIVES)})")
    prim = r.string(node["primitive"], join(p, "primitive"))
    if prim not in PRIMITIVES:
        raise r.fail(join(p, "primitive"), f"unknown primitive {prim!r} (one of: {', '.join(PRIMITIVES)})")
    common_path = ("duration_s", "timing", "ramp_s")
    if prim == "hover":
        t = r.mapping(node, p, required=("primitive", "position", "duration_s"))
        return HoverSpec(
            r.vector(t["position"], join(p, "position")), r.number(t["duration_s"], join(p, "duration_s"), gt=0)
        )
    if prim == "line":
        t = r.mapping(node, p, required=("primitive", "start", "end", "duration_s"), optional=common_path[1:])
        dur = r.number(t["duration_s"], join(p, "duration_s"), gt=0)
        start, end = r.vector(t["start"], join(p, "start")), r.vector(t["end"], join(p, "end"))
        if np.linalg.norm(end - start) < 1e-9:
            raise r.fail(join(p, "end"), "equals start (use primitive: hover)")
        return LineSpec(start, end, dur, _timing(r, t, p, "minimum-jerk", dur))
    if prim == "circle":
        opt: tuple[str, ...] = ("laps", "start_angle_deg", "direction", *common_path[1:])
        t = r.mapping(node, p, required=("primitive", "center", "radius", "duration_s"), optional=opt)
        dur = r.number(t["duration_s"], join(p, "duration_s"), gt=0)
        return CircleSpec(
            center=r.vector(t["center"], join(p, "center")),
            radius=r.number(t["radius"], join(p, "radius"), gt=0),
            laps=r.number(t.get("laps", 1), join(p, "laps"), gt=0),
            start_angle=math.radians(r.number(t.get("start_angle_deg", 0), join(p, "start_angle_deg"))),
            direction=_direction(r, t, p),
            duration=dur,
            timing=_timing(r, t, p, "constant", dur),
        )
    if prim == "rectangle":
        opt = ("laps", "direction", *common_path[1:])
        t = r.mapping(node, p, required=("primitive", "center", "size", "corner_radius", "duration_s"), optional=opt)
        dur = r.number(t["duration_s"], join(p, "duration_s"), gt=0)
        size = r.vector(t["size"], join(p, "size"), size=2)
        if np.any(size <= 0):
            raise r.fail(join(p, "size"), f"side lengths must be > 0, got {size.tolist()}")
        rc = r.number(t["corner_radius"], join(p, "corner_radius"), gt=0)
        if rc > 0.5 * float(size.min()) + 1e-12:
            raise r.fail(join(p, "corner_radius"), f"must be <= half the shorter side ({0.5 * size.min():g} m)")
        return RectangleSpec(
            center=r.vector(t["center"], join(p, "center")),
            size=size,
            corner_radius=rc,
            laps=r.number(t.get("laps", 1), join(p, "laps"), gt=0),
            direction=_direction(r, t, p),
            duration=dur,
            timing=_timing(r, t, p, "constant", dur),
        )
    if prim == "waypoints":
        t = r.mapping(node, p, required=("primitive", "points"))
        pts = r.sequence(t["points"], join(p, "points"), min_len=2)
        out: list[WaypointSpec] = []
        for k, wn in enumerate(pts):
            wp = join(join(p, "points"), k)
            keys = ("position", *(("yaw_deg", "pitch_deg") if att.pointing else _ANGLES))
            if k == 0:
                w = r.mapping(wn, wp, required=("position",), optional=keys[1:])
                dur = 0.0
            else:
                w = r.mapping(wn, wp, required=("position", "duration_s"), optional=keys[1:])
                dur = r.number(w["duration_s"], join(wp, "duration_s"), gt=0)
            ypr = _angles(r, w, wp, att.ypr)
            rf = join(wp, "roll_deg") if "roll_deg" in w else att.field
            out.append(WaypointSpec(r.vector(w["position"], join(wp, "position")), ypr, dur, rf))
        return WaypointsSpec(tuple(out))
    if prim == "profile":
        t = r.mapping(node, p, required=("primitive", "base_task", "profile_csv"), optional=("time_scale",))
        files = []
        for key in ("base_task", "profile_csv"):
            f = Path(r.string(t[key], join(p, key)))
            files.append(f if f.is_absolute() or base_dir is None else base_dir / f)
        if not files[0].is_file():
            raise r.fail(join(p, "base_task"), f"no such task file: {files[0]}")
        base = load_task_spec(files[0])
        if isinstance(base.trajectory, ProfileSpec):
            raise r.fail(join(p, "base_task"), "must not itself be a profile task")
        return ProfileSpec(
            base=base,
            base_file=files[0],
            profile_csv=files[1],
            time_scale=r.number(t.get("time_scale", 1.0), join(p, "time_scale"), gt=0),
        )
    # sampled
    t = r.mapping(
        node, p, required=("primitive", "csv"), optional=("position_noise_m", "attitude_noise_deg", "time_scale")
    )
    csv = Path(r.string(t["csv"], join(p, "csv")))
    if not csv.is_absolute() and base_dir is not None:
        csv = base_dir / csv
    return SampledSpec(
        csv=csv,
        position_noise=r.number(t.get("position_noise_m", 0.0), join(p, "position_noise_m"), ge=0),
        attitude_noise=math.radians(r.number(t.get("attitude_noise_deg", 0.0), join(p, "attitude_noise_deg"), ge=0)),
        time_scale=r.number(t.get("time_scale", 1.0), join(p, "time_scale"), gt=0),
    )


def _external(r: Reader, node: Any) -> ExternalWrenchSpec | None:
    if node is None:
        return None
    p = "external_wrench"
    e = r.mapping(node, p, required=(), optional=("force_N", "torque_Nm", "frame", "point"))
    return ExternalWrenchSpec(
        force=r.vector(e["force_N"], join(p, "force_N")) if "force_N" in e else np.zeros(3),
        torque=r.vector(e["torque_Nm"], join(p, "torque_Nm")) if "torque_Nm" in e else np.zeros(3),
        frame=_choice(r, e.get("frame", "world"), join(p, "frame"), ("world", "body")),
        point=_choice(r, e.get("point", "com"), join(p, "point"), ("com", "tool-tip")),
    )


def parse_task(doc: Any, source: str, base_dir: Path | None = None) -> TaskSpec:
    """Validate a parsed YAML task document (see :func:`load_task_spec`).

    Parameters
    ----------
    doc : Any
        The parsed YAML.
    source : str
        File name for messages.
    base_dir : Path, optional
        Folder that relative CSV paths are resolved against.
    """
    r = Reader(source, error=TaskError)
    top = r.mapping(
        doc,
        "",
        required=("name", "trajectory"),
        optional=("description", "point", "attitude", "external_wrench", "controller"),
    )
    att = _attitude(r, top.get("attitude"))
    spec = TaskSpec(
        name=r.string(top["name"], "name"),
        description=r.string(top.get("description", ""), "description"),
        point=_choice(r, top.get("point", "com"), "point", ("com", "tool-tip")),
        attitude=att,
        trajectory=_trajectory(r, top["trajectory"], att, base_dir),
        external_wrench=_external(r, top.get("external_wrench")),
        source=source,
        gains=parse_gains(r, top["controller"], "controller") if "controller" in top else None,
    )
    return spec
