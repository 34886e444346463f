"""The result of ``smqtool plan``: a frozen dataclass with its JSON mapping (``to_dict``)."""

from __future__ import annotations

from dataclasses import dataclass
from enum import StrEnum
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.planning.bounds import LowerBound
from smqtool.robust.certify import RobustCertification
from smqtool.trajectory.certify import Certification
from smqtool.trajectory.tasks.task import Task

FloatArray = NDArray[np.float64]

__all__ = ["PlanStatus", "PassCheck", "PlanResult"]


class PlanStatus(StrEnum):
    """Outcome of planning: ``certified`` (exit 0) or ``not_certified`` (exit 1)."""

    CERTIFIED = "certified"
    NOT_CERTIFIED = "not_certified"


@dataclass(frozen=True)
class PassCheck:
    """The dense geometric check of the written task (10x the certification rate).

    Attributes
    ----------
    distance : ndarray, shape (k,)
        Closest distance of the tracked point to each waypoint [m].
    time : ndarray, shape (k,)
        When it is closest [s].
    speed : ndarray, shape (k,)
        Speed there [m/s] (> 0: flown through without stopping).
    corridor_violation : float
        Largest distance-like violation of the corridor over the samples [m] (<= 0 inside; -inf without one).
    samples : int
    """

    distance: FloatArray
    time: FloatArray
    speed: FloatArray
    corridor_violation: float
    samples: int


@dataclass(frozen=True)
class PlanResult:
    """Everything ``smqtool plan`` computed.

    Attributes
    ----------
    status : PlanStatus
    reason : str
    route, design : str
    task : Task
        The written task (read back from disk).
    task_file : str
    certification : Certification
        Of the written task at the certification rate, with its between-sample check.
    duration, solve_time, cpu_time : float
        Duration of the planned task [s]; wall and CPU time of planning and certifying [s].
    baseline : float or None
        ``baseline_time_optimal_s``: the route's points as a ``waypoints`` task retimed
        time-optimally at the same safety [s] (None when that retiming does not exist).
    point_mass_duration : float
        Duration of the point-mass plan that shaped the path [s].
    lower_bound : LowerBound or None
        The derived lower bound (None where it is not derived: a tool-tip route with varying attitude).
    iterations : int
        Outer-optimisation candidates: segment allocations shaped by the point-mass SOCP (the best
        :data:`~smqtool.planning.plan.EXACT_CANDIDATES` of them retimed exactly).
    socp_solves : int
        SOCPs solved (path shaping and time-optimal retiming).
    repair_rounds : int
    repair_alpha : float
    passes : PassCheck
    safety, guaranteed_acceleration : float
        Safety margin; point-mass acceleration used to shape the path [m/s^2].
    outputs : dict of str to str
    robust : RobustCertification or None
        With an uncertainty set: the written task's robust certificate.
    path_kind : str
        ``spline`` (the planned B-spline path) or ``waypoints`` (the baseline's straight legs with their
        stops were faster and passed every check, so they were written instead).
    """

    status: PlanStatus
    reason: str
    route: str
    design: str
    task: Task
    task_file: str
    certification: Certification
    duration: float
    solve_time: float
    cpu_time: float
    baseline: float | None
    point_mass_duration: float
    lower_bound: LowerBound | None
    iterations: int
    socp_solves: int
    repair_rounds: int
    repair_alpha: float
    passes: PassCheck
    safety: float
    guaranteed_acceleration: float
    outputs: dict[str, str]
    robust: RobustCertification | None = None
    path_kind: str = "spline"

    @property
    def certified(self) -> bool:
        """The verdict."""
        return self.status is PlanStatus.CERTIFIED

    def to_dict(self) -> dict[str, Any]:
        """The JSON mapping (keys in docs/planning.md); no NaN or infinity."""
        lb = self.lower_bound
        cv = self.passes.corridor_violation
        return {
            "route": self.route,
            "design": self.design,
            "status": self.status.value,
            "reason": self.reason,
            "certified": self.certified,
            "task_file": self.task_file,
            "duration_s": self.duration,
            "solve_time_s": self.solve_time,
            "cpu_time_s": self.cpu_time,
            "baseline_time_optimal_s": self.baseline,
            "ratio_to_baseline": None if self.baseline is None else self.duration / self.baseline,
            "lower_bound_s": None if lb is None else lb.duration,
            "lower_bound": None
            if lb is None
            else {
                "distance_m": lb.distance,
                "acceleration_bound_m_s2": lb.acceleration,
                "ball_bound_s": lb.ball_bound,
                "directional_bound_s": lb.directional_bound,
            },
            "path": self.path_kind,
            "point_mass_duration_s": self.point_mass_duration,
            "iterations": self.iterations,
            "socp_solves": self.socp_solves,
            "repair": {"local_rounds": self.repair_rounds, "alpha": self.repair_alpha},
            "safety": self.safety,
            "guaranteed_acceleration_m_s2": self.guaranteed_acceleration,
            "certification": {
                "samples": int(self.certification.t.size),
                "infeasible_samples": self.certification.n_infeasible,
                "dense_samples": self.certification.dense_samples,
                "dense_infeasible": self.certification.dense_infeasible,
                "worst_utilisation": float(self.certification.worst.value),
            },
            "waypoints": [
                {"distance_m": float(d), "time_s": float(t), "speed_m_s": float(v)}
                for d, t, v in zip(self.passes.distance, self.passes.time, self.passes.speed, strict=True)
            ],
            "corridor_max_violation_m": None if not np.isfinite(cv) else cv,
            "robust": None if self.robust is None else self.robust.to_dict(),
            "outputs": dict(self.outputs),
        }
