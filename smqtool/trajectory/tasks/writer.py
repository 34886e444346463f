"""Write task specs back as task-file documents (e.g. the retimed task of ``certify-trajectory --time-scale``).

The output round-trips through :func:`smqtool.trajectory.tasks.reader.parse_task`;
angles are written in degrees. File paths (a sampled task's CSV, a profile
task's base task and profile) are absolute in :func:`dump_task`;
:func:`write_task` writes a self-contained folder instead: the task file plus
copies of the files it needs beside it, referred to by paths relative to the
task file, so the folder can be moved or archived and still loads. The YAML
text itself is made by :func:`smqtool.io.files.dump_yaml`.
"""

from __future__ import annotations

import math
import os
from dataclasses import replace
from pathlib import Path
from typing import Any

from smqtool._atomic import write_text_atomic
from smqtool.io.files import copy_file_atomic, dump_yaml
from smqtool.trajectory.tasks.spec import (
    BSplineSpec,
    CircleSpec,
    HoverSpec,
    LineSpec,
    ProfileSpec,
    RectangleSpec,
    SampledSpec,
    TaskSpec,
    TimingSpec,
    TrajectorySpec,
    WaypointsSpec,
)

__all__ = ["dump_task", "task_document", "write_task"]


def _deg(x: float) -> float:
    return float(math.degrees(x))


def _timing_doc(t: TimingSpec) -> dict[str, Any]:
    return {"timing": t.law, "ramp_s": t.ramp} if t.law == "ramp" else {"timing": t.law}


def _file(path: Path, folder: Path | None) -> str:
    """``path`` absolute, or relative to ``folder`` when given."""
    full = path.resolve()
    return str(full) if folder is None else os.path.relpath(full, folder.resolve())


def _trajectory_doc(tr: TrajectorySpec, folder: Path | None = None) -> dict[str, Any]:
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
    if isinstance(tr, BSplineSpec):
        doc: dict[str, Any] = {
            "primitive": "bspline",
            "control_csv": _file(tr.control_csv, folder),
            "duration_s": tr.duration,
        } | _timing_doc(tr.timing)
        if tr.attitude_keys:
            doc["attitude_keys"] = [
                {"u": k.u, "yaw_deg": _deg(k.ypr[0]), "pitch_deg": _deg(k.ypr[1]), "roll_deg": _deg(k.ypr[2])}
                for k in tr.attitude_keys
            ]
        return doc
    if isinstance(tr, ProfileSpec):
        return {
            "primitive": "profile",
            "base_task": _file(tr.base_file, folder),
            "profile_csv": _file(tr.profile_csv, folder),
            "time_scale": tr.time_scale,
        }
    return {
        "primitive": "sampled",
        "csv": _file(tr.csv, folder),
        "position_noise_m": tr.position_noise,
        "attitude_noise_deg": _deg(tr.attitude_noise),
        "time_scale": tr.time_scale,
    }


def dump_task(spec: TaskSpec, header: str = "") -> str:
    """The YAML text of a task spec (round-trips through :func:`~smqtool.trajectory.tasks.reader.parse_task`).

    Parameters
    ----------
    spec : TaskSpec
    header : str
        Comment lines put first (each prefixed with ``# ``).
    """
    return dump_yaml(task_document(spec), header)


def write_task(spec: TaskSpec, target: Path, header: str = "") -> list[Path]:
    """Write ``spec`` to ``target`` with what it needs beside it; paths in it relative to ``target``'s folder.

    A sampled task's CSV is copied to ``<stem>.csv`` (a B-spline task's control points too,
    unless they already are in the folder); a profile task's base task is
    written (the same way) to ``<stem>-base.yaml`` and its profile CSV copied to
    ``<stem>.csv`` unless it already is in the folder. Each file is written atomically.

    Parameters
    ----------
    spec : TaskSpec
    target : Path
        The task file to write (``.yaml``).
    header : str
        Comment lines put first in the task file.

    Returns
    -------
    list of Path
        The files written, the task file last.
    """
    folder, stem = target.parent, target.stem
    written: list[Path] = []
    tr = spec.trajectory
    if isinstance(tr, SampledSpec):
        written.append(copy_file_atomic(tr.csv, folder / f"{stem}.csv"))
        spec = replace(spec, trajectory=replace(tr, csv=written[-1]))
    elif isinstance(tr, BSplineSpec):
        csv = tr.control_csv
        if csv.resolve().parent != folder.resolve():
            csv = copy_file_atomic(csv, folder / f"{stem}.csv")
            written.append(csv)
        spec = replace(spec, trajectory=replace(tr, control_csv=csv))
    elif isinstance(tr, ProfileSpec):
        base = folder / f"{stem}-base.yaml"
        written += write_task(tr.base, base, f"Base task of {target.name} (copy of {tr.base_file})")
        csv = tr.profile_csv
        if csv.resolve().parent != folder.resolve():
            csv = copy_file_atomic(csv, folder / f"{stem}.csv")
            written.append(csv)
        spec = replace(spec, trajectory=replace(tr, base_file=base, profile_csv=csv))
    written.append(write_text_atomic(target, dump_yaml(task_document(spec, folder), header)))
    return written


def task_document(spec: TaskSpec, folder: Path | None = None) -> dict[str, Any]:
    """The plain task-file mapping of a spec (what :func:`dump_task` writes).

    Parameters
    ----------
    spec : TaskSpec
    folder : Path, optional
        Write file paths relative to this folder (default: absolute).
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
        tr = _trajectory_doc(spec.trajectory, folder)
        for pt in tr["points"]:
            pt.pop("roll_deg")
    else:
        tr = _trajectory_doc(spec.trajectory, folder)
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
    return doc
