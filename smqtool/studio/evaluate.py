"""Evaluate one candidate design: load it, its ``check-design`` figures, set volumes and per-task metrics.

A candidate that cannot be built or fails a requirement is a result with a
status and a reason, never an exception: :func:`evaluate` catches every
library error of the candidate (and numerical failures) and reports it.
Evaluation is deterministic (no random numbers), so a candidate gives the
same row on any worker.
"""

from __future__ import annotations

import enum
import functools
from collections.abc import Callable
from dataclasses import dataclass
from typing import Any

import numpy as np

from smqtool.errors import DesignError, SmqError
from smqtool.io.loader import Design, parse_design
from smqtool.planning.route_metrics import route_family
from smqtool.studio.assess import design_figures
from smqtool.studio.campaign_metrics import CampaignSettings, campaign_values
from smqtool.studio.design_metrics import metric_sets, set_volumes, task_value
from smqtool.studio.metrics import ROBUST_TASK_METRICS, SET_METRICS, task_metric
from smqtool.studio.robust_metrics import fault_values, robust_task_value, robust_values
from smqtool.studio.spec import TaskOptions
from smqtool.trajectory import Task, load_task

__all__ = [
    "METRIC_FAMILIES",
    "Candidate",
    "CandidateResult",
    "CandidateStatus",
    "EvalSettings",
    "evaluate",
    "evaluate_many",
]

Value = float | bool | None


class CandidateStatus(enum.StrEnum):
    """Outcome of one candidate (``reason`` beside it says more)."""

    OK = "ok"
    BAD_GEOMETRY = "bad-geometry"  # the candidate is not a valid design (loader error)
    CANNOT_HOVER = "cannot-hover"  # 'hover' required: no level-hover allocation
    UNDERACTUATED = "underactuated"  # 'full-actuation' required: rank B(d) < 6
    FAILED = "failed"  # a solver or numerical failure while computing a metric


@dataclass(frozen=True)
class Candidate:
    """One candidate: its index in the sweep, parameter values and design document."""

    index: int
    params: dict[str, float]
    doc: dict[str, Any]


@dataclass(frozen=True)
class EvalSettings:
    """What to compute for every candidate."""

    metrics: tuple[str, ...]
    require: tuple[str, ...]
    tasks: dict[str, str]
    task_options: TaskOptions
    uncertainty: str | None = None
    campaign: CampaignSettings | None = None


@dataclass(frozen=True)
class CandidateResult:
    """The metrics of one candidate (None: not computed or not defined, e.g. payload of a design that cannot hover)."""

    index: int
    status: CandidateStatus
    reason: str
    metrics: dict[str, Value]


#: What a candidate's evaluation may fail with (a bug elsewhere still propagates).
_FAILURES = (SmqError, ArithmeticError, ValueError, np.linalg.LinAlgError)


@functools.lru_cache(maxsize=32)
def _task(path: str) -> Task:
    return load_task(path)


def _requirements(figs: dict[str, Value], require: tuple[str, ...]) -> tuple[CandidateStatus, str]:
    if "full-actuation" in require and not figs.get("fully_actuated"):
        return CandidateStatus.UNDERACTUATED, f"rank {figs.get('rank')} when 6 was required (full-actuation)"
    if "hover" in require and not figs.get("hover.feasible"):
        return CandidateStatus.CANNOT_HOVER, "cannot hover: no level-hover allocation within the thrust, joint limits"
    return CandidateStatus.OK, ""


def _set_metrics(design: Design, settings: EvalSettings) -> dict[str, Value]:
    """``sets.<block>.volume[_outer]``: compare's volumes too (:mod:`smqtool.studio.design_metrics`)."""
    if not any(m in SET_METRICS for m in settings.metrics):
        return {}
    return dict(set_volumes(metric_sets(design.platform)))


def _robust_metrics(design: Design, settings: EvalSettings) -> dict[str, Value]:
    """``robust.<figure>`` (:mod:`smqtool.studio.robust_metrics`)."""
    return robust_values(design, settings.metrics, settings.uncertainty)


def _fault_metrics(design: Design, settings: EvalSettings) -> dict[str, Value]:
    """``fault_tolerant``, ``faults.<figure>.min`` (:mod:`smqtool.studio.robust_metrics`)."""
    return fault_values(design, settings.metrics, settings.uncertainty)


def _task_metrics(design: Design, settings: EvalSettings) -> dict[str, Value]:
    """``tasks.<task>.<quantity>``, robust ones with the uncertainty file."""
    out: dict[str, Value] = {}
    for m in settings.metrics:
        tm = task_metric(m)
        if tm is not None and tm[1] in ROBUST_TASK_METRICS and settings.uncertainty is not None:
            task = _task(settings.tasks[tm[0]])
            out[m] = robust_task_value(design, task, tm[1], settings.uncertainty, settings.task_options.rate_hz)
        elif tm is not None:
            out[m] = task_value(design.platform, _task(settings.tasks[tm[0]]), tm[1], settings.task_options)
    return out


#: The metric families beyond check-design's figures, computed in this order for a candidate that meets
#: its requirements: each a function (design, settings) -> {metric name: value} for the names it owns
#: among ``settings.metrics`` (none asked for: nothing computed). A new family is one function here.
METRIC_FAMILIES: tuple[Callable[[Design, EvalSettings], dict[str, Value]], ...] = (
    _set_metrics,
    _robust_metrics,
    _fault_metrics,
    _task_metrics,
    campaign_values,
    route_family,
)


def _extra_metrics(design: Design, settings: EvalSettings) -> dict[str, Value]:
    out: dict[str, Value] = {}
    for family in METRIC_FAMILIES:
        out |= family(design, settings)
    return out


def evaluate(candidate: Candidate, settings: EvalSettings) -> CandidateResult:
    """Evaluate one candidate (never raises for a bad candidate: see :class:`CandidateStatus`)."""
    none: dict[str, Value] = {m: None for m in settings.metrics}
    try:
        design = parse_design(candidate.doc, f"candidate {candidate.index}")
    except DesignError as exc:
        where = f"{exc.field}: " if exc.field else ""
        return CandidateResult(candidate.index, CandidateStatus.BAD_GEOMETRY, where + exc.problem, none)
    values = dict(none)
    try:
        figs = design_figures(design)
        status, reason = _requirements(figs, settings.require)
        values |= {m: figs[m] for m in settings.metrics if m in figs}
        if status is CandidateStatus.OK:
            values |= _extra_metrics(design, settings)
    except _FAILURES as exc:  # the figures computed so far stay in the row
        return CandidateResult(candidate.index, CandidateStatus.FAILED, f"{type(exc).__name__}: {exc}", values)
    return CandidateResult(candidate.index, status, reason, values)


def evaluate_many(candidates: list[Candidate], settings: EvalSettings) -> list[CandidateResult]:
    """:func:`evaluate` each of a chunk of candidates (the unit of work sent to a worker)."""
    return [evaluate(c, settings) for c in candidates]
