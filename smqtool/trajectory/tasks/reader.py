"""Task files: build a validated :class:`~smqtool.trajectory.tasks.spec.TaskSpec` from the YAML mapping.

:mod:`smqtool.io` finds and parses the file (strict YAML: duplicate keys
rejected) and offers the field readers that name file and field; this module
checks the task schema and converts units (degrees -> radians). Schema (every
key checked; unknown keys are errors)::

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
    controller: {k_x: 20, ...}     # optional gains (see parse_gains)
    trajectory:
      primitive: rectangle         # hover | line | circle | rectangle | waypoints | sampled | profile | bspline
      ...                          # primitive fields, see the README ("Task files")

A ``profile`` task's base task is read (and checked) when the profile task is
read, so a :class:`~smqtool.trajectory.tasks.spec.ProfileSpec` always holds its base
spec. :mod:`smqtool.trajectory.tasks.writer` writes specs back.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import TaskError
from smqtool.io.files import bundled_names, resolve_named_file, tasks_dir
from smqtool.io.loader import load_yaml
from smqtool.io.schema import MIN_DURATION, MIN_LENGTH, Reader, join
from smqtool.trajectory.tasks.spec import (
    PRIMITIVES,
    TIMINGS,
    AttitudeKey,
    AttitudeSpec,
    BSplineSpec,
    CircleSpec,
    ExternalWrenchSpec,
    GainsSpec,
    HoverSpec,
    LineSpec,
    ProfileSpec,
    RectangleSpec,
    SampledSpec,
    TaskSpec,
    TimingSpec,
    TrajectorySpec,
    WaypointSpec,
    WaypointsSpec,
)

FloatArray = NDArray[np.float64]

__all__ = [
    "bundled_tasks",
    "load_task_spec",
    "parse_gains",
    "parse_task",
    "resolve_task_path",
    "tasks_dir",
]

_ANGLES = ("yaw_deg", "pitch_deg", "roll_deg")
#: Most turns of a circle or rectangle.
MAX_LAPS = 1000.0
_GAIN_KEYS = ("k_x", "k_r", "k_v", "eta")
_P = "trajectory"


# ---- locating files -------------------------------------------------------------------------
def bundled_tasks() -> list[str]:
    """Names of the bundled task files (stems in ``designs/tasks``)."""
    return bundled_names(tasks_dir())


def resolve_task_path(spec: str | Path) -> Path:
    """A task given by path, or by the name of a bundled task."""
    return resolve_named_file(spec, tasks_dir(), "task", TaskError)


def load_task_spec(spec: str | Path) -> TaskSpec:
    """Load and validate a task file (path or bundled name).

    Raises
    ------
    TaskError
        ``FILE: field.path: problem`` for any malformed or impossible input.
    """
    path = resolve_task_path(spec)
    return parse_task(load_yaml(path, TaskError), str(path), path.parent)


# ---- small fields -----------------------------------------------------------------------------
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
        ramp = r.number(node["ramp_s"], join(path, "ramp_s"), ge=MIN_DURATION)
        if 2 * ramp > duration:
            raise r.fail(join(path, "ramp_s"), f"two ramps ({2 * ramp:g} s) do not fit in duration_s {duration:g}")
        return TimingSpec("ramp", ramp)
    if "ramp_s" in node:
        raise r.fail(join(path, "ramp_s"), f"only used with timing: ramp (timing is {law})")
    return TimingSpec(law, 0.0)


def _direction(r: Reader, node: Any, path: str) -> int:
    return 1 if _choice(r, node.get("direction", "cw"), join(path, "direction"), ("cw", "ccw")) == "cw" else -1


def _duration(r: Reader, t: Mapping[str, Any]) -> float:
    return r.number(t["duration_s"], join(_P, "duration_s"), ge=MIN_DURATION)


def _file(r: Reader, t: Mapping[str, Any], key: str, base_dir: Path | None) -> Path:
    f = Path(r.string(t[key], join(_P, key)))
    return f if f.is_absolute() or base_dir is None else base_dir / f


# ---- primitives -----------------------------------------------------------------------------
def _hover(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    t = r.mapping(node, _P, required=("primitive", "position", "duration_s"))
    return HoverSpec(r.vector(t["position"], join(_P, "position")), _duration(r, t))


def _line(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    t = r.mapping(node, _P, required=("primitive", "start", "end", "duration_s"), optional=("timing", "ramp_s"))
    dur = _duration(r, t)
    start, end = r.vector(t["start"], join(_P, "start")), r.vector(t["end"], join(_P, "end"))
    if np.linalg.norm(end - start) < 1e-9:
        raise r.fail(join(_P, "end"), "equals start (use primitive: hover)")
    return LineSpec(start, end, dur, _timing(r, t, _P, "minimum-jerk", dur))


def _circle(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    opt = ("laps", "start_angle_deg", "direction", "timing", "ramp_s")
    t = r.mapping(node, _P, required=("primitive", "center", "radius", "duration_s"), optional=opt)
    dur = _duration(r, t)
    return CircleSpec(
        center=r.vector(t["center"], join(_P, "center")),
        radius=r.number(t["radius"], join(_P, "radius"), ge=MIN_LENGTH),
        laps=r.number(t.get("laps", 1), join(_P, "laps"), gt=0, le=MAX_LAPS),
        start_angle=math.radians(r.number(t.get("start_angle_deg", 0), join(_P, "start_angle_deg"))),
        direction=_direction(r, t, _P),
        duration=dur,
        timing=_timing(r, t, _P, "constant", dur),
    )


def _rectangle(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    opt = ("laps", "direction", "timing", "ramp_s")
    t = r.mapping(node, _P, required=("primitive", "center", "size", "corner_radius", "duration_s"), optional=opt)
    dur = _duration(r, t)
    size = r.vector(t["size"], join(_P, "size"), size=2)
    if np.any(size < MIN_LENGTH):
        raise r.fail(join(_P, "size"), f"side lengths must be >= {MIN_LENGTH:g}, got {size.tolist()}")
    rc = r.number(t["corner_radius"], join(_P, "corner_radius"), ge=MIN_LENGTH)
    if rc > 0.5 * float(size.min()) + 1e-12:
        raise r.fail(join(_P, "corner_radius"), f"must be <= half the shorter side ({0.5 * size.min():g} m)")
    return RectangleSpec(
        center=r.vector(t["center"], join(_P, "center")),
        size=size,
        corner_radius=rc,
        laps=r.number(t.get("laps", 1), join(_P, "laps"), gt=0, le=MAX_LAPS),
        direction=_direction(r, t, _P),
        duration=dur,
        timing=_timing(r, t, _P, "constant", dur),
    )


def _waypoints(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    t = r.mapping(node, _P, required=("primitive", "points"))
    pts = r.sequence(t["points"], join(_P, "points"), min_len=2)
    out: list[WaypointSpec] = []
    keys = ("position", *(("yaw_deg", "pitch_deg") if att.pointing else _ANGLES))
    for k, wn in enumerate(pts):
        wp = join(join(_P, "points"), k)
        if k == 0:
            w = r.mapping(wn, wp, required=("position",), optional=keys[1:])
            dur = 0.0
        else:
            w = r.mapping(wn, wp, required=("position", "duration_s"), optional=keys[1:])
            dur = r.number(w["duration_s"], join(wp, "duration_s"), ge=MIN_DURATION)
        ypr = _angles(r, w, wp, att.ypr)
        rf = join(wp, "roll_deg") if "roll_deg" in w else att.field
        out.append(WaypointSpec(r.vector(w["position"], join(wp, "position")), ypr, dur, rf))
    return WaypointsSpec(tuple(out))


def _profile(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    t = r.mapping(node, _P, required=("primitive", "base_task", "profile_csv"), optional=("time_scale",))
    base_file, profile_csv = _file(r, t, "base_task", base_dir), _file(r, t, "profile_csv", base_dir)
    if not base_file.is_file():
        raise r.fail(join(_P, "base_task"), f"no such task file: {base_file}")
    base = load_task_spec(base_file)
    if isinstance(base.trajectory, ProfileSpec):
        raise r.fail(join(_P, "base_task"), "must not itself be a profile task")
    return ProfileSpec(
        base=base,
        base_file=base_file,
        profile_csv=profile_csv,
        time_scale=r.number(t.get("time_scale", 1.0), join(_P, "time_scale"), gt=0),
    )


def _sampled(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    opt = ("position_noise_m", "attitude_noise_deg", "time_scale")
    t = r.mapping(node, _P, required=("primitive", "csv"), optional=opt)
    return SampledSpec(
        csv=_file(r, t, "csv", base_dir),
        position_noise=r.number(t.get("position_noise_m", 0.0), join(_P, "position_noise_m"), ge=0),
        attitude_noise=math.radians(r.number(t.get("attitude_noise_deg", 0.0), join(_P, "attitude_noise_deg"), ge=0)),
        time_scale=r.number(t.get("time_scale", 1.0), join(_P, "time_scale"), gt=0),
    )


def _bspline(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    opt = ("timing", "ramp_s", "attitude_keys")
    t = r.mapping(node, _P, required=("primitive", "control_csv", "duration_s"), optional=opt)
    dur = _duration(r, t)
    keys: list[AttitudeKey] = []
    if "attitude_keys" in t:
        if att.pointing:
            raise r.fail(join(_P, "attitude_keys"), "not allowed with attitude.pointing")
        kp = join(_P, "attitude_keys")
        for k, kn in enumerate(r.sequence(t["attitude_keys"], kp, min_len=2)):
            p = join(kp, k)
            m = r.mapping(kn, p, required=("u",), optional=_ANGLES)
            u = r.number(m["u"], join(p, "u"), ge=0.0, le=1.0)
            if (k == 0 and u != 0.0) or (keys and u <= keys[-1].u):
                raise r.fail(join(p, "u"), "must increase strictly from 0 (first key) to 1 (last key)")
            keys.append(AttitudeKey(u, _angles(r, m, p, att.ypr)))
        if keys[-1].u != 1.0:
            raise r.fail(join(join(kp, len(keys) - 1), "u"), "the last key must be at u = 1")
    return BSplineSpec(_file(r, t, "control_csv", base_dir), dur, _timing(r, t, _P, "minimum-jerk", dur), tuple(keys))


_PRIMITIVE_READERS: dict[str, Callable[[Reader, Any, AttitudeSpec, Path | None], TrajectorySpec]] = {
    "hover": _hover,
    "line": _line,
    "circle": _circle,
    "rectangle": _rectangle,
    "waypoints": _waypoints,
    "sampled": _sampled,
    "profile": _profile,
    "bspline": _bspline,
}
assert tuple(_PRIMITIVE_READERS) == PRIMITIVES


def _trajectory(r: Reader, node: Any, att: AttitudeSpec, base_dir: Path | None) -> TrajectorySpec:
    if not isinstance(node, dict):
        raise r.fail(_P, "must be a mapping with a primitive key")
    if "primitive" not in node:
        raise r.fail(join(_P, "primitive"), f"required key is missing (one of: {', '.join(PRIMITIVES)})")
    prim = r.string(node["primitive"], join(_P, "primitive"))
    if prim not in PRIMITIVES:
        raise r.fail(join(_P, "primitive"), f"unknown primitive {prim!r} (one of: {', '.join(PRIMITIVES)})")
    return _PRIMITIVE_READERS[prim](r, node, att, base_dir)


# ---- the rest ---------------------------------------------------------------------------------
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


def parse_gains(r: Reader, node: Any, path: str) -> GainsSpec:
    """Validate a gains mapping (keys k_x, k_r, k_v, eta) at ``path`` (a task's or scenario's ``controller``)."""
    g = r.mapping(node, path, required=(), optional=_GAIN_KEYS)
    eta = None
    if "eta" in g:
        eta = r.vector(g["eta"], join(path, "eta"))
        if np.any(eta <= 0) or len(set(np.round(eta, 12))) < 3:
            raise r.fail(join(path, "eta"), "must be three distinct positive numbers (Section IV-A)")
    return GainsSpec(
        k_x=r.number(g["k_x"], join(path, "k_x"), gt=0) if "k_x" in g else None,
        k_r=r.number(g["k_r"], join(path, "k_r"), gt=0) if "k_r" in g else None,
        k_v=r.number(g["k_v"], join(path, "k_v"), gt=0) if "k_v" in g else None,
        eta=eta,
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
        Folder that relative file paths (CSV, base task) are resolved against.
    """
    r = Reader(source, error=TaskError)
    top = r.mapping(
        doc,
        "",
        required=("name", "trajectory"),
        optional=("description", "point", "attitude", "external_wrench", "controller"),
    )
    att = _attitude(r, top.get("attitude"))
    return TaskSpec(
        name=r.name(top["name"], "name"),
        description=r.string(top.get("description", ""), "description"),
        point=_choice(r, top.get("point", "com"), "point", ("com", "tool-tip")),
        attitude=att,
        trajectory=_trajectory(r, top["trajectory"], att, base_dir),
        external_wrench=_external(r, top.get("external_wrench")),
        source=source,
        gains=parse_gains(r, top["controller"], "controller") if "controller" in top else None,
    )
