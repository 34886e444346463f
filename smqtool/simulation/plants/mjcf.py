"""MJCF (MuJoCo XML) model of an SmQ platform: frame, quadrotors, cone-limited spherical joints, rotor actuators.

The generated model is the multibody counterpart of the reduced dynamics (4);
``docs/mujoco.md`` describes it in full. In short (NED kept: world e3 down,
gravity ``0 0 g``):

* body ``frame`` with a free joint ``frame_free`` (omitted with
  ``fixed_frame=True``), origin at the frame's CoM, mass m_o, inertia J_o;
* per quadrotor a child body ``<q>`` whose origin is the joint centre x_i^o
  and whose neutral orientation R_n,i is the smallest rotation taking e3 to the
  joint axis p_i (so the thrust axis, body +z, lies along p_i at zero joint
  angles). Its CoM sits ``joint_offset`` along body +z: positive = joint
  ABOVE the CoM (the quadrotor hangs below its joint in NED); the offset and
  the hinges' friction come from the design file (per quadrotor, default 0)
  unless given as options;
* masses and inertias are the design's, or carry a scenario's mismatch
  (:mod:`smqtool.simulation.plants.mjcf_masses`);
* the spherical joint is three hinges in one body, ``<q>_tilt_x`` (body x),
  ``<q>_tilt_y`` (y after the first), ``<q>_yaw`` (free yaw about the thrust
  axis). The thrust axis in the neutral frame is
  ``(sin q2, -sin q1 cos q2, cos q1 cos q2)``, so the tilt from p_i is
  ``acos(cos q1 cos q2)`` and does not depend on the yaw hinge;
* the cone |tilt| <= phi_i is a polygon of ``cone_sides`` half-planes
  ``n_k . (q1, q2) <= c_k`` in hinge space, made of ``cone_sides / 2``
  two-sided fixed tendons ``<q>_cone<k>`` (opposite edges share one tendon);
  see :func:`cone_polygon` for the fit and its tilt error;
* actuators per quadrotor, at site ``<q>_rotor`` (the quadrotor CoM):
  ``<q>_thrust`` (force along body -z, control = thrust magnitude
  lambda_i in [0, lambda_bar_i] [N], optional first-order lag via
  ``dyntype="filterexact"``), and ``<q>_tau_x``, ``_tau_y``, ``_tau_z``
  (body-frame torques [N m], for the quadrotor's attitude loop);
* keyframe ``hover``: level frame, quadrotors along the min-norm hover
  allocation, thrust controls (and lag states) at the hover thrust.

Only XML text is produced here; the ``mujoco`` package is not needed.
"""

from __future__ import annotations

import math
import re
import xml.etree.ElementTree as ET
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool._atomic import write_text_atomic
from smqtool.allocation import allocate
from smqtool.errors import ArgumentError, InfeasibleError
from smqtool.geometry.so3 import exp_so3
from smqtool.model.platform import Platform
from smqtool.simulation.plants.joint_cone import CONE_FITS, ConePolygon, cone_polygon
from smqtool.simulation.plants.mjcf_masses import BodyMasses, scaled_bodies

FloatArray = NDArray[np.float64]

__all__ = [
    "CONE_FITS",
    "ConePolygon",
    "cone_polygon",
    "export_mjcf",
    "hinge_angles",
    "hover_thrusts",
    "mjcf_names",
    "neutral_rotation",
    "platform_to_mjcf",
]

E3 = np.array([0.0, 0.0, 1.0])


def neutral_rotation(p: ArrayLike) -> FloatArray:
    """R_n, shape (3, 3): the smallest rotation with ``R_n e3 = p`` (F_O), the joint's neutral attitude."""
    pv = np.asarray(p, dtype=float)
    pv = pv / np.linalg.norm(pv)
    axis = np.cross(E3, pv)
    s = float(np.linalg.norm(axis))
    c = float(pv @ E3)
    if s < 1e-15:
        if c > 0:
            return np.eye(3)
        return np.diag([1.0, -1.0, -1.0])
    return exp_so3(axis / s * math.atan2(s, c))


def hinge_angles(R_n: FloatArray, b: ArrayLike) -> tuple[float, float]:
    """Hinge angles (q1, q2) [rad] that point the thrust axis along b (F_O, any length > 0).

    Inverts ``R_n^T b / |b| = (sin q2, -sin q1 cos q2, cos q1 cos q2)``.
    """
    bl = R_n.T @ np.asarray(b, dtype=float)
    bl = bl / np.linalg.norm(bl)
    return float(math.atan2(-bl[1], bl[2])), float(math.asin(max(-1.0, min(1.0, bl[0]))))


def mjcf_names(platform: Platform) -> tuple[str, ...]:
    """MJCF name prefixes of the quadrotors: the design names made XML-safe, else ``quad<i>``."""
    names = tuple(re.sub(r"[^A-Za-z0-9_-]", "_", q.name) for q in platform.quadrotors)
    if (
        len(set(names)) != len(names)
        or {"frame", "frame_ballast", "frame_payload"} & set(names)
        or any(not s for s in names)
    ):
        return tuple(f"quad{i}" for i in range(platform.n))
    return names


def _f(x: float) -> str:
    return repr(float(x) + 0.0)


def _v(a: ArrayLike) -> str:
    return " ".join(_f(x) for x in np.asarray(a, dtype=float).ravel())


def _quat(R: FloatArray) -> FloatArray:
    """Unit quaternion (w, x, y, z) of a rotation matrix (Shepperd's method)."""
    t = np.trace(R)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = np.array([0.25 * s, (R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s])
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = np.zeros(4)
        q[0] = (R[k, j] - R[j, k]) / s
        q[1 + i] = 0.25 * s
        q[1 + j] = (R[j, i] + R[i, j]) / s
        q[1 + k] = (R[k, i] + R[i, k]) / s
    return q / np.linalg.norm(q) * (1.0 if q[0] >= 0 else -1.0)


def _fullinertia(J: FloatArray) -> str:
    return _v([J[0, 0], J[1, 1], J[2, 2], J[0, 1], J[0, 2], J[1, 2]])


def _per_joint(platform: Platform, value: float | ArrayLike | None, name: str) -> FloatArray:
    """``value`` broadcast to (n,), or the design's per-quadrotor field ``name`` when None; checked."""
    if value is None:
        return np.array([getattr(q, name) for q in platform.quadrotors], dtype=float)
    try:
        out = np.broadcast_to(np.asarray(value, dtype=float), (platform.n,)).copy()
    except (ValueError, TypeError):
        raise ArgumentError(name, f"must be a number or {platform.n} numbers") from None
    if name == "joint_offset" and (not np.all(np.isfinite(out)) or np.any(np.abs(out) > 1.0)):
        raise ArgumentError(name, "must be finite, within +-1 m")
    if name == "joint_friction" and not (np.all(np.isfinite(out)) and np.all(out >= 0)):
        shown = ", ".join(f"{v:g}" for v in out[:3])
        raise ArgumentError(name, f"must be >= 0 N m, got {shown}")
    return out


def _check_options(thrust_lag: float, solref_stop: float, timestep: float) -> None:
    if not (math.isfinite(timestep) and timestep > 0):
        raise ArgumentError("timestep", f"must be > 0 s, got {timestep:g}")
    if not (math.isfinite(thrust_lag) and thrust_lag >= 0):
        raise ArgumentError("thrust_lag", f"must be >= 0 s, got {thrust_lag:g}")
    if not (math.isfinite(solref_stop) and solref_stop >= 2 * timestep):
        raise ArgumentError(
            "solref_stop", f"must be >= 2 timesteps ({2 * timestep:g} s; MuJoCo clamps it), got {solref_stop:g}"
        )


def hover_thrusts(platform: Platform) -> FloatArray:
    """Min-norm hover allocation at level attitude (Eqs. (9)-(12)), shape (n, 3), F_O [N].

    Raises
    ------
    InfeasibleError
        When the design cannot hover at level attitude.
    """
    res = allocate(platform, platform.G())
    if not res.feasible:
        raise InfeasibleError(f"design {platform.name}: hover at level attitude is infeasible ({res.status})")
    return np.asarray(res.Lambda, dtype=float)


def platform_to_mjcf(
    platform: Platform,
    *,
    joint_offset: float | ArrayLike | None = None,
    joint_friction: float | ArrayLike | None = None,
    thrust_lag: float = 0.0,
    solref_stop: float = 0.005,
    cone_sides: int = 16,
    cone_fit: str = "inscribed",
    timestep: float = 0.001,
    fixed_frame: bool = False,
    mass_scale: float = 1.0,
    inertia_scale: float = 1.0,
    payload: tuple[float, ArrayLike] | None = None,
) -> str:
    """MJCF text of the platform's multibody model (see the module docstring and ``docs/mujoco.md``).

    Parameters
    ----------
    platform : Platform
    joint_offset : float or array_like, shape (n,), optional
        Distance from the joint centre to the quadrotor's CoM along the
        quadrotor's thrust axis [m]; positive = joint above the CoM (NED: the
        CoM sits at ``x_i^o + joint_offset * R_i e3``). 0 = ideal joint at the
        CoM. Default: each quadrotor's ``joint_offset`` from the design file.
    joint_friction : float or array_like, shape (n,), optional
        Dry friction (MuJoCo ``frictionloss``) of each of the three hinges [N m].
        Default: each quadrotor's ``joint_friction`` from the design file.
    thrust_lag : float
        Time constant of a first-order lag from thrust command to thrust [s]; 0 = none.
    solref_stop : float
        Time constant of the joint stop (the tendon limits' ``solreflimit``,
        damping ratio 1) [s]; must be >= 2 timesteps.
    cone_sides, cone_fit
        Polygon of the cone, see :func:`cone_polygon`.
    timestep : float
        MuJoCo step [s] (Euler integrator, so ``mj_step1``/``mj_step2`` work).
    fixed_frame : bool
        Weld the frame to the world (no free joint): for studying the joints alone.
    mass_scale, inertia_scale : float
        Mass/inertia mismatch: the model's total mass is ``mass_scale * mbar``
        and its locked inertia about x_c ``inertia_scale * Jbar``, as the
        ``rigid`` plant's (distribution over the bodies:
        :mod:`smqtool.simulation.plants.mjcf_masses`). The ``hover`` keyframe keeps the
        design's hover allocation.
    payload : (float, array_like), optional
        A point mass [kg] welded to the frame at (3,) [m], design coordinates (body ``frame_payload``).

    Returns
    -------
    str
        The MJCF document.
    """
    _check_options(thrust_lag, solref_stop, timestep)
    off = _per_joint(platform, joint_offset, "joint_offset")
    fric = _per_joint(platform, joint_friction, "joint_friction")
    bodies = scaled_bodies(platform, mass_scale, inertia_scale)
    names = mjcf_names(platform)
    polys = [cone_polygon(float(q.joint_range), cone_sides, cone_fit) for q in platform.quadrotors]
    root = ET.Element("mujoco", model=f"smq-{re.sub(r'[^A-Za-z0-9_-]', '_', platform.name)}")
    root.append(ET.Comment(_header(platform, off, fric, thrust_lag, solref_stop, polys, cone_fit)))
    _mismatch_comment(root, mass_scale, inertia_scale)
    # No <compiler> element: nothing depends on `angle` (quaternions; radians in tendon ranges and keyframes), and
    # inertiafromgeom="auto" takes masses from <inertial> alone: a scene that includes the file keeps its settings.
    option = ET.SubElement(root, "option", timestep=_f(timestep), gravity=_v([0, 0, platform.gravity]))
    option.set("integrator", "Euler")
    default = ET.SubElement(ET.SubElement(root, "default"), "default", {"class": "smq"})
    ET.SubElement(default, "geom", contype="0", conaffinity="0", group="1", rgba="0.3 0.3 0.35 1")
    ET.SubElement(default, "site", size="0.01", group="2")
    frame = _frame_body(ET.SubElement(root, "worldbody"), bodies, platform.x_c, fixed_frame, payload)
    tendon = ET.SubElement(root, "tendon")
    actuator = ET.SubElement(root, "actuator")
    for i, q in enumerate(platform.quadrotors):
        _quad_body(frame, names[i], q.position, q.joint_axis, float(bodies.quad_masses[i]), q.inertia, float(off[i]),
                   float(fric[i]))  # fmt: skip
        _cone_tendons(tendon, names[i], polys[i], solref_stop)
        _quad_actuators(actuator, names[i], q.max_thrust, thrust_lag)
    _keyframe(root, platform, fixed_frame, thrust_lag > 0)
    ET.indent(root)
    return '<?xml version="1.0" encoding="utf-8"?>\n' + ET.tostring(root, encoding="unicode") + "\n"


def _mismatch_comment(root: ET.Element, mass_scale: float, inertia_scale: float) -> None:
    if mass_scale != 1.0 or inertia_scale != 1.0:
        root.append(ET.Comment(f" mismatch: mass x {_f(mass_scale)}, locked inertia x {_f(inertia_scale)} "))


def _frame_body(
    world: ET.Element, bodies: BodyMasses, x_c: FloatArray, fixed: bool, payload: tuple[float, ArrayLike] | None
) -> ET.Element:
    """Body ``frame`` (free joint unless ``fixed``), ``frame_ballast`` at x_c when the mismatch needs it, and
    ``frame_payload`` (a point mass, F_O design coordinates) for a scenario's payload."""
    frame = ET.SubElement(world, "body", name="frame", pos="0 0 0", childclass="smq")
    if not fixed:
        ET.SubElement(frame, "freejoint", name="frame_free")
    ET.SubElement(frame, "inertial", pos="0 0 0", mass=_f(bodies.frame_mass),
                  fullinertia=_fullinertia(bodies.frame_inertia))  # fmt: skip
    ET.SubElement(frame, "geom", name="frame_hub", type="sphere", size="0.03")
    if bodies.ballast_mass > 0:  # mismatch with mass_scale > inertia_scale: the extra mass at the system CoM
        ballast = ET.SubElement(frame, "body", name="frame_ballast", pos=_v(x_c))
        ET.SubElement(ballast, "inertial", pos="0 0 0", mass=_f(bodies.ballast_mass), diaginertia="0 0 0")
    if payload is not None and payload[0] > 0:
        body = ET.SubElement(frame, "body", name="frame_payload", pos=_v(np.asarray(payload[1], dtype=float)))
        ET.SubElement(body, "inertial", pos="0 0 0", mass=_f(float(payload[0])), diaginertia="0 0 0")
    return frame


def _quad_body(
    frame: ET.Element,
    name: str,
    x: FloatArray,
    p: FloatArray,
    mass: float,
    J: FloatArray,
    offset: float,
    friction: float,
) -> None:
    """One quadrotor body on its three hinges (joint centre at the body origin, CoM at (0, 0, offset))."""
    Rn = neutral_rotation(p)
    body = ET.SubElement(frame, "body", name=name, pos=_v(x), quat=_v(_quat(Rn)))
    ET.SubElement(body, "inertial", pos=_v([0, 0, offset]), mass=_f(mass), fullinertia=_fullinertia(J))
    for jname, axis in (("tilt_x", "1 0 0"), ("tilt_y", "0 1 0"), ("yaw", "0 0 1")):
        ET.SubElement(body, "joint", name=f"{name}_{jname}", type="hinge", pos="0 0 0", axis=axis,
                      frictionloss=_f(friction))  # fmt: skip
    ET.SubElement(body, "site", name=f"{name}_rotor", pos=_v([0, 0, offset]))
    ET.SubElement(body, "geom", name=f"{name}_disc", type="cylinder", size="0.12 0.008", pos=_v([0, 0, offset]),
                  rgba="0.2 0.45 0.8 1")  # fmt: skip
    if np.linalg.norm(x) > 1e-6:
        ET.SubElement(frame, "geom", name=f"{name}_arm", type="capsule", size="0.008", fromto=_v([0, 0, 0, *x]))


def _cone_tendons(tendon: ET.Element, name: str, poly: ConePolygon, solref_stop: float) -> None:
    """The joint cone of quadrotor ``name``: one two-sided fixed tendon on (tilt_x, tilt_y) per opposite edge pair."""
    for k in range(poly.limits.size):
        c = poly.limits[k]
        fixed = ET.SubElement(tendon, "fixed", name=f"{name}_cone{k}", limited="true", range=_v([-c, c]),
                              solreflimit=_v([solref_stop, 1.0]))  # fmt: skip
        ET.SubElement(fixed, "joint", joint=f"{name}_tilt_x", coef=_f(poly.normals[k, 0]))
        ET.SubElement(fixed, "joint", joint=f"{name}_tilt_y", coef=_f(poly.normals[k, 1]))


def _quad_actuators(actuator: ET.Element, name: str, max_thrust: float, lag: float) -> None:
    """Thrust along body -z (control = lambda_i [N]) and three body torques [N m] at the rotor site."""
    thrust = ET.SubElement(actuator, "general", name=f"{name}_thrust", site=f"{name}_rotor", gear="0 0 -1 0 0 0",
                           ctrlrange=_v([0.0, max_thrust]), gainprm="1")  # fmt: skip
    if lag > 0:
        thrust.set("dyntype", "filterexact")
        thrust.set("dynprm", _f(lag))
    for a, gear in (("x", "0 0 0 1 0 0"), ("y", "0 0 0 0 1 0"), ("z", "0 0 0 0 0 1")):
        ET.SubElement(actuator, "motor", name=f"{name}_tau_{a}", site=f"{name}_rotor", gear=gear)


def _keyframe(root: ET.Element, platform: Platform, fixed: bool, lag: bool) -> None:
    """Keyframe ``hover``: level frame at the origin, quadrotors along the hover allocation, controls at hover."""
    try:
        L = hover_thrusts(platform)
    except InfeasibleError as exc:
        root.append(ET.Comment(f" no 'hover' keyframe: {exc} "))
        return
    qpos: list[float] = [] if fixed else [0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0]
    ctrl: list[float] = []
    for i, q in enumerate(platform.quadrotors):
        q1, q2 = hinge_angles(neutral_rotation(q.joint_axis), L[i])
        qpos += [q1, q2, 0.0]
        ctrl += [float(np.linalg.norm(L[i])), 0.0, 0.0, 0.0]
    key = ET.SubElement(ET.SubElement(root, "keyframe"), "key", name="hover", qpos=_v(qpos), ctrl=_v(ctrl))
    if lag:
        key.set("act", _v(np.linalg.norm(L, axis=1)))


def _header(
    platform: Platform,
    off: FloatArray,
    friction: FloatArray,
    lag: float,
    solref: float,
    polys: list[ConePolygon],
    fit: str,
) -> str:
    err = max(
        max(p.tilt_max - q.joint_range, q.joint_range - p.tilt_min)
        for p, q in zip(polys, platform.quadrotors, strict=True)
    )
    return (
        f" SmQ platform {platform.name} ({platform.n} quadrotors), generated by smqtool.\n"
        "     NED: world e3 points down, gravity along +e3; thrust acts along each quadrotor's body -z.\n"
        f"     joint_offset [m] (+ = joint above CoM): {_v(off)}; hinge friction [N m]: {_v(friction)};\n"
        f"     thrust lag {_f(lag)} s; joint-stop solref {_f(solref)} s.\n"
        f"     Cone: {polys[0].limits.size * 2}-sided {fit} polygon in hinge space (fixed tendons, ranges in rad),\n"
        f"     tilt error up to {math.degrees(err):.3f} deg. Controls per quadrotor: thrust [N], tau_x, tau_y,\n"
        "     tau_z [N m] (body frame). See docs/mujoco.md of smqtool. "
    )


def export_mjcf(platform: Platform, path: str | Path, **options: Any) -> Path:
    """Write :func:`platform_to_mjcf` ``(platform, **options)`` to ``path`` atomically; returns the path."""
    return write_text_atomic(path, platform_to_mjcf(platform, **options))
