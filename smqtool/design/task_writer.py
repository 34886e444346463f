"""Write task specs back to YAML (e.g. the retimed task of ``certify-trajectory --time-scale``).

The output round-trips through :func:`smqtool.design.task_loader.parse_task`;
angles are written in degrees, CSV paths as absolute paths.
"""

from __future__ import annotations

import math
from typing import Any

import yaml

from smqtool.design.task_loader import (
    CircleSpec,
    HoverSpec,
    LineSpec,
    ProfileSpec,
    RectangleSpec,
    TaskSpec,
    TimingSpec,
    TrajectorySpec,
    WaypointsSpec,
)

__all__ = ["dump_task"]


def _deg(x: float) -> float:
    return float(math.degrees(x))


def _timing_doc(t: TimingSpec) -> dict[str, Any]:
    return {"timing": t.law, "ramp_s": t.ramp} if t.law == "ramp" else {"timing": t.law}


def _trajectory_doc(tr: TrajectorySpec) -> dict[str, Any]:
    if isinstance(tr, HoverSpec):
        return {"primitive": "hover", "position": tr.position.tolist(), "duration_s": tr.duration}
    if isinstance(tr, LineSpec):
        return {"primitive": "line", "start": tr.start.tolist(), "end": tr.end.tolist(), "duration_s": tr.duration} | (
            _timing_doc(tr.timing)
        )
    if isinstance(tr, CircleSpec):
        return {
            "primitive": "circle",
            "center": tr.center.tolist(),
            "radius": tr.radius,
            "laps": tr.laps,
            "start_angle_deg": _deg(tr.start_angle),
            "direction": "cw" if tr.direction > 0 else "ccw",
            "duration_s": tr.duration,
        } | _timing_doc(tr.timing)
    if isinstance(tr, RectangleSpec):
        return {
            "primitive": "rectangle",
            "center": tr.center.tolist(),
            "size": tr.size.tolist(),
            "corner_radius": tr.corner_radius,
            "laps": tr.laps,
            "direction": "cw" if tr.direction > 0 else "ccw",
            "duration_s": tr.duration,
        } | _timing_doc(tr.timing)
    if isinstance(tr, WaypointsSpec):
        pts: list[dict[str, Any]] = []
        for k, w in enumerate(tr.points):
            d: dict[str, Any] = {"position": w.position.tolist()}
            if k:
                d["duration_s"] = w.duration
            d |= {"yaw_deg": _deg(w.ypr[0]), "pitch_deg": _deg(w.ypr[1]), "roll_deg": _deg(w.ypr[2])}
            pts.append(d)
        return {"primitive": "waypoints", "points": pts}
    if isinstance(tr, ProfileSpec):
        return {
            "primitive": "profile",
            "base_task": str(tr.base_file.resolve()),
            "profile_csv": str(tr.profile_csv.resolve()),
            "time_scale": tr.time_scale,
        }
    return {
        "primitive": "sampled",
        "csv": str(tr.csv.resolve()),
        "position_noise_m": tr.position_noise,
        "attitude_noise_deg": _deg(tr.attitude_noise),
        "time_scale": tr.time_scale,
    }


def dump_task(spec: TaskSpec, header: str = "") -> str:
    """The YAML text of a task spec (round-trips through :func:`parse_task`).

    Parameters
    ----------
    spec : TaskSpec
    header : str
        Comment lines put first (each prefixed with ``# ``).
    """
    doc: dict[str, Any] = {"name": spec.name}
    if spec.description:
        doc["description"] = spec.description
    doc["point"] = spec.point
    a = spec.attitude
    if a.pointing:
        doc["attitude"] = {"pointing": {"yaw_deg": _deg(a.ypr[0]), "pitch_deg": _deg(a.ypr[1])}}
    elif a.given:  # an attitude the file did not give stays absent (a CSV's angle columns may set it)
        doc["attitude"] = {"yaw_deg": _deg(a.ypr[0]), "pitch_deg": _deg(a.ypr[1]), "roll_deg": _deg(a.ypr[2])}
    if isinstance(spec.trajectory, WaypointsSpec) and a.pointing:
        tr = _trajectory_doc(spec.trajectory)
        for pt in tr["points"]:
            pt.pop("roll_deg")
    else:
        tr = _trajectory_doc(spec.trajectory)
    doc["trajectory"] = tr
    if spec.external_wrench is not None:
        e = spec.external_wrench
        doc["external_wrench"] = {
            "force_N": e.force.tolist(),
            "torque_Nm": e.torque.tolist(),
            "frame": e.frame,
            "point": e.point,
        }
    if spec.gains is not None:
        g = spec.gains
        ctrl: dict[str, Any] = {k: getattr(g, k) for k in ("k_x", "k_r", "k_v") if getattr(g, k) is not None}
        if g.eta is not None:
            ctrl["eta"] = [float(x) for x in g.eta]
        doc["controller"] = ctrl
    lines = "".join(f"# {ln}\n" for ln in header.splitlines()) if header else ""
    return lines + yaml.safe_dump(doc, sort_keys=False, default_flow_style=None)
