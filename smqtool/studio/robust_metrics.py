"""The robust and fault metrics of a candidate: worst cases over the sweep's uncertainty file, failure cases.

``robust.<figure>`` is the figure of ``check-design --uncertainty`` (:func:`smqtool.robust.figures.robust_capability`),
``fault_tolerant`` and ``faults.<figure>.min`` those of ``check-design --faults``
(:func:`smqtool.robust.faults.analyse_faults`, for the uncertainty file's ``faults.count``, else 1), and
``tasks.<t>.robust_certified`` / ``tasks.<t>.robust_alpha`` those of ``certify-trajectory --uncertainty
[--time-scale]`` (inf: no time scaling helps). The same library calls as the commands: one path.
"""

from __future__ import annotations

import functools
import math

from smqtool.io.loader import Design
from smqtool.robust.certify import robust_certify
from smqtool.robust.faults import analyse_faults
from smqtool.robust.figures import robust_capability
from smqtool.robust.spec import Uncertainty
from smqtool.robust.time_scale import robust_time_scale
from smqtool.robust.uncertainty_file import load_uncertainty
from smqtool.studio.metrics import FAULT_METRICS, ROBUST_METRICS
from smqtool.trajectory import Task
from smqtool.wrenchset.assessment import flatten

__all__ = ["fault_values", "robust_task_value", "robust_values"]

Value = float | bool | int | None


@functools.lru_cache(maxsize=8)
def uncertainty(path: str) -> Uncertainty:
    """The uncertainty file at ``path``, read once per process."""
    return load_uncertainty(path)


def robust_values(design: Design, metrics: tuple[str, ...], path: str | None) -> dict[str, Value]:
    """The ``robust.<figure>`` metrics asked for (none without an uncertainty file)."""
    wanted = [m for m in metrics if m in ROBUST_METRICS]
    if not wanted or path is None:
        return {}
    doc = flatten(robust_capability(design.platform, uncertainty(path)).to_dict())
    return {m: doc[m.removeprefix("robust.")] for m in wanted}


def fault_values(design: Design, metrics: tuple[str, ...], path: str | None) -> dict[str, Value]:
    """``fault_tolerant`` and ``faults.<figure>.min`` when asked for."""
    wanted = [m for m in metrics if m in FAULT_METRICS]
    if not wanted:
        return {}
    count = (uncertainty(path).fault_count if path is not None else 0) or 1
    if count >= design.platform.n:
        return {m: (False if m == "fault_tolerant" else None) for m in wanted}
    fa = analyse_faults(design.platform, count)
    worst = fa.worst()
    out: dict[str, Value] = {}
    for m in wanted:
        out[m] = fa.fault_tolerant if m == "fault_tolerant" else worst[m.split(".")[1]]["min"]
    return out


def robust_task_value(design: Design, task: Task, quantity: str, path: str, rate_hz: float) -> Value:
    """``robust_certified`` (bool) or ``robust_alpha`` (inf: impossible; 0: the task does not move)."""
    u = uncertainty(path)
    if quantity == "robust_certified":
        return bool(robust_certify(design.platform, task, u, rate=rate_hz).certified)
    ts = robust_time_scale(design.platform, task, u, rate=rate_hz)
    if ts.alpha is not None:
        return float(ts.alpha)
    return 0.0 if ts.vertex is None else math.inf
