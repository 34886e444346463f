"""The document of ``certify-trajectory --json``: the certificate, the time scale, the time-optimal run.

The same certificate dict is ``run --json``'s ``certification`` part (:func:`certification_dict`);
:func:`task_certificate_document` is the whole document of a
:class:`~smqtool.robust.certification.TaskCertificate`, its ``robust`` object included.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from typing import TYPE_CHECKING, Any

from smqtool.report.serialize import num

if TYPE_CHECKING:
    from smqtool.robust.certification import TaskCertificate
    from smqtool.robust.time_optimal import RobustTimeOptimalRun
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.tasks.task import Task
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun

__all__ = ["certification_dict", "certify_document", "robust_document", "task_certificate_document",
           "time_optimal_dict", "time_scale_dict"]  # fmt: skip


def certification_dict(c: Certification) -> dict[str, Any]:
    """The certificate: verdict, samples, the dense check, the worst sample and the per-quadrotor peaks.

    Parameters
    ----------
    c : Certification
        The result of :func:`smqtool.trajectory.certify.certify`.

    Returns
    -------
    dict
        ``certified``, ``samples``, ``start_s``, ``duration_s``, ``solver``, ``infeasible_samples``,
        ``dense_check``, ``worst_sample`` and ``quadrotors`` (README, "certify-trajectory").
    """
    w = c.worst
    return {
        "certified": c.certified,
        "samples": int(c.t.size),
        "start_s": float(c.t[0]),
        "duration_s": float(c.t[-1] - c.t[0]),
        "solver": c.allocation.solver,
        "infeasible_samples": c.n_infeasible,
        "dense_check": {
            "samples": c.dense_samples,
            "infeasible": c.dense_infeasible,
            "first_infeasible_time_s": c.dense_first_infeasible_time,
        },
        "worst_sample": {
            "index": w.index,
            "time_s": w.time,
            "quadrotor": w.quadrotor,
            "limit": w.limit,
            "measure": w.measure,
            "value": num(w.value),
        },
        "quadrotors": [
            {
                "name": q.name,
                "peak_thrust_use": q.thrust_use,
                "peak_thrust_N": q.thrust,
                "peak_thrust_time_s": q.thrust_time,
                "peak_tilt_use": q.tilt_use,
                "peak_tilt_deg": math.degrees(q.tilt),
                "peak_tilt_time_s": q.tilt_time,
            }
            for q in c.peaks
        ],
    }


def time_scale_dict(ts: TimeScaling) -> dict[str, Any]:
    """The ``time_scale`` object: status, alpha, speed-up, reason, the limiting time and the two checks."""
    from smqtool.trajectory.status import ScaleStatus
    from smqtool.trajectory.time_scaling import BELOW_FACTOR

    return {
        "status": ts.status,
        "alpha": num(ts.alpha),
        "speedup": num(ts.speedup),
        "reason": ts.reason,
        "limiting_time_s": ts.limiting_time if ts.status is not ScaleStatus.STATIC else None,
        "retimed_certified": ts.check.certified if ts.check is not None else None,
        "below_factor": BELOW_FACTOR,
        "below_certified": ts.below_certified,
    }


def time_optimal_dict(r: TimeOptimalRun) -> dict[str, Any]:
    """The ``time_optimal`` object (README): the retimed duration, against the uniform scale, and its checks."""
    res = r.result
    return {
        "grid_intervals": int(res.s.size - 1),
        "safety": res.limits.safety,
        "max_speed_m_s": res.limits.max_speed,
        "max_accel_m_s2": res.limits.max_accel,
        "duration_s": res.duration,
        "uniform_status": r.uniform.status,
        "uniform_alpha": num(r.uniform.alpha),
        "uniform_duration_s": num(r.uniform_duration),
        "ratio_to_uniform": num(res.duration / r.uniform_duration) if r.uniform_duration > 0 else None,
        "runtime_s": r.runtime,
        "socp_solves": res.solves,
        "inaccurate_stages": r.inaccurate_stages,
        "check_samples": r.check_samples,
        "profile_infeasible_samples": r.profile.infeasible if r.profile else None,
        "profile_worst_utilisation": num(r.profile.worst_utilisation) if r.profile else None,
        "profile_error": r.profile_error or None,
        "retimed_certified": r.check.certified if r.check else None,
        "retimed_infeasible_samples": r.check.n_infeasible if r.check else None,
        "retimed_dense_samples": r.check.dense_samples if r.check else None,
        "retimed_dense_infeasible": r.check.dense_infeasible if r.check else None,
        "retimed_worst_time_s": r.check.worst.time if r.check else None,
        "retimed_error": r.check_error or None,
    }


def certify_document(
    design: str,
    task: Task,
    cert: Certification,
    ts: TimeScaling | None = None,
    run: TimeOptimalRun | None = None,
    outputs: Mapping[str, str] | None = None,
) -> dict[str, Any]:
    """The ``certify-trajectory --json`` document (README); also the figures ``--require`` refers to.

    Parameters
    ----------
    design : str
        The design's name.
    task : Task
        The task certified (its name and file).
    cert : Certification
    ts : TimeScaling, optional
        With ``--time-scale`` or ``--time-optimal``: the ``time_scale`` object.
    run : TimeOptimalRun, optional
        With ``--time-optimal``: the ``time_optimal`` object.
    outputs : Mapping of str to str, optional
        The files written, by role (``outputs``; ``{}`` when none).
    """
    doc: dict[str, Any] = {"design": design, "task": task.name, "task_file": task.spec.source}
    doc |= certification_dict(cert)
    if ts is not None:
        doc["time_scale"] = time_scale_dict(ts)
    if run is not None:
        doc["time_optimal"] = time_optimal_dict(run)
    doc["outputs"] = dict(outputs or {})
    return doc


def _robust_time_optimal_dict(r: RobustTimeOptimalRun, outputs: Mapping[str, str]) -> dict[str, Any]:
    """The ``robust.time_optimal`` object, with the files where they end up (``outputs``)."""
    doc = r.to_dict()
    for key in ("robust_retimed_task", "robust_retimed_csv"):
        doc[key] = outputs.get(key) if doc[key] is not None else None
    return doc


def robust_document(c: TaskCertificate, outputs: Mapping[str, str]) -> dict[str, Any] | None:
    """The ``robust`` object of ``certify-trajectory --uncertainty --json``; None without an uncertainty set.

    The robust certificate, ``uncertainty_file``, with ``--time-scale`` the robust alpha (``time_scale``) and
    with ``--time-optimal`` the robust retiming (``time_optimal``, its files as in ``outputs``).
    """
    if c.robust is None or c.uncertainty is None:
        return None
    doc = c.robust.to_dict()
    doc["uncertainty_file"] = c.uncertainty.source
    if c.robust_time_scale is not None:
        doc["time_scale"] = c.robust_time_scale.to_dict()
    if c.robust_time_optimal is not None:
        doc["time_optimal"] = _robust_time_optimal_dict(c.robust_time_optimal, outputs)
    return doc


def task_certificate_document(
    design: str, task: Task, c: TaskCertificate, outputs: Mapping[str, str]
) -> dict[str, Any]:
    """The ``certify-trajectory --json`` document of ``c`` (:func:`certify_document`, plus ``robust``).

    Parameters
    ----------
    design : str
        The design's name.
    task : Task
    c : TaskCertificate
        :func:`smqtool.robust.certification.certify_task`'s result.
    outputs : Mapping of str to str
        The files written, by role, where they end up.
    """
    doc = certify_document(design, task, c.certification, c.time_scaling, c.time_optimal, outputs)
    robust = robust_document(c, outputs)
    if robust is not None:
        doc["robust"] = robust
    return doc
