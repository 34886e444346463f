"""One certification of a task, as ``certify-trajectory`` asks for it: the certificate, the uniform time
scale, the time-optimal retiming and, over an uncertainty set, their robust counterparts.

:func:`certify_task` composes :func:`smqtool.trajectory.certify.certify`,
:func:`smqtool.trajectory.time_scaling.time_scale`, :func:`smqtool.trajectory.topp.run.run_time_optimal`,
:func:`smqtool.robust.certify.robust_certify`, :func:`smqtool.robust.time_scale.robust_time_scale` and
:func:`smqtool.robust.time_optimal.run_robust_time_optimal`, and returns what they computed as one
frozen :class:`TaskCertificate`, whose :attr:`~TaskCertificate.certified` is the verdict.
:func:`check_sampling` and :func:`retiming_limits` check the sampling and the time-optimal options before
any work.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING

from smqtool.errors import ArgumentError
from smqtool.io.schema import MAX_MAGNITUDE
from smqtool.trajectory.topp.reachability import MAX_GRID, ToppLimits

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.robust.certify import RobustCertification
    from smqtool.robust.spec import Uncertainty
    from smqtool.robust.time_optimal import RobustTimeOptimalRun
    from smqtool.robust.time_scale import RobustTimeScale
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.tasks.task import Task
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

__all__ = ["MIN_LIMIT", "Retiming", "TaskCertificate", "certify_task", "check_sampling", "retiming_limits"]

#: Smallest --max-speed [m/s] / --max-accel [m/s^2] (below it the retimed profile stalls numerically).
MIN_LIMIT = 1.0e-2


def check_sampling(samples: int | None, rate: float | None) -> None:
    """Refuse ``--samples`` together with ``--rate``, and a ``--rate`` that is not a finite number > 0.

    Raises
    ------
    ArgumentError
        Named ``--samples/--rate`` or ``--rate``.
    """
    if samples is not None and rate is not None:
        raise ArgumentError("--samples/--rate", "give one of them, not both")
    if rate is not None and not (rate > 0 and math.isfinite(rate)):
        raise ArgumentError("--rate", f"must be a finite number > 0, got {rate}")


@dataclass(frozen=True)
class Retiming:
    """The time-optimal retiming asked for: its limits and its grid.

    Attributes
    ----------
    limits : ToppLimits
        Safety margin and the optional speed and acceleration limits of the tracked point.
    grid : int
        Grid intervals N, 2 to :data:`~smqtool.trajectory.topp.reachability.MAX_GRID`.
    """

    limits: ToppLimits
    grid: int


def retiming_limits(grid: int, safety: float, max_speed: float | None, max_accel: float | None) -> Retiming:
    """The retiming of ``--time-optimal``, its options checked (before any work).

    Parameters
    ----------
    grid : int
        ``--grid``: grid intervals N.
    safety : float
        ``--safety``: the fraction lambda_bar and phi shrink by, in [0, 1).
    max_speed, max_accel : float or None
        ``--max-speed`` [m/s] and ``--max-accel`` [m/s^2], in [:data:`MIN_LIMIT`, MAX_MAGNITUDE] when given.

    Raises
    ------
    ArgumentError
        An option out of its range, named by its option (``--grid``, ``--safety``, ...).
    """
    if not 2 <= grid <= MAX_GRID:
        raise ArgumentError("--grid", f"must be in [2, {MAX_GRID:,}] (grid intervals), got {grid}")
    if not (0.0 <= safety < 1.0):
        raise ArgumentError("--safety", f"must be in [0, 1), got {safety}")
    for name, v, unit in (("--max-speed", max_speed, "m/s"), ("--max-accel", max_accel, "m/s^2")):
        if v is not None and not (MIN_LIMIT <= v <= MAX_MAGNITUDE):
            raise ArgumentError(name, f"must be in [{MIN_LIMIT:g}, {MAX_MAGNITUDE:g}] {unit}, got {v:g}")
    return Retiming(ToppLimits(safety=safety, max_speed=max_speed, max_accel=max_accel), grid)


@dataclass(frozen=True)
class TaskCertificate:
    """Everything :func:`certify_task` computed.

    Attributes
    ----------
    certification : Certification
        The nominal certificate, sample by sample.
    time_scaling : TimeScaling or None
        The smallest uniform time scale alpha (with ``time_scale`` or a retiming).
    time_optimal : TimeOptimalRun or None
        The time-optimal retiming, written and checked (with a retiming).
    sets : FeasibleSets or None
        The design's feasible force and moment sets (with ``sets``: the orbit figure's background).
    uncertainty : Uncertainty or None
        The uncertainty set the robust results are for.
    robust : RobustCertification or None
        The robust certificate (with an uncertainty set).
    robust_time_scale : RobustTimeScale or None
        The robust alpha (with an uncertainty set and ``time_scale``).
    robust_time_optimal : RobustTimeOptimalRun or None
        The retiming for every parameter of the set (with an uncertainty set and a retiming).
    """

    certification: Certification
    time_scaling: TimeScaling | None
    time_optimal: TimeOptimalRun | None
    sets: FeasibleSets | None
    uncertainty: Uncertainty | None
    robust: RobustCertification | None
    robust_time_scale: RobustTimeScale | None
    robust_time_optimal: RobustTimeOptimalRun | None

    @property
    def certified(self) -> bool:
        """The verdict: the robust retimed task's, else the robust certificate's, else the time-optimal
        retimed task's, else the nominal certificate's."""
        if self.robust_time_optimal is not None:
            return self.robust_time_optimal.certified
        if self.robust is not None:
            return self.robust.certified
        if self.time_optimal is not None:
            return self.time_optimal.certified
        return self.certification.certified


def certify_task(
    platform: Platform,
    task: Task,
    folder: Path,
    *,
    samples: int | None = None,
    rate: float | None = None,
    solver: str = "auto",
    time_scale: bool = False,
    retiming: Retiming | None = None,
    uncertainty: Uncertainty | None = None,
    sets: bool = False,
) -> TaskCertificate:
    """Certify ``task`` for ``platform``; time-scale, retime and certify robustly as asked.

    Parameters
    ----------
    platform : Platform
    task : Task
    folder : Path
        Where the retimings write their tasks (``<task>-time-optimal.*``, ``<task>-robust-time-optimal.*``).
    samples, rate :
        The sampling (one of them; as :func:`smqtool.trajectory.certify.certify`).
    solver : str
        The allocation solver of the nominal certificate and time scale.
    time_scale : bool
        Find the smallest uniform time scale alpha (also the robust one, with ``uncertainty``).
    retiming : Retiming, optional
        Retime time-optimally (with ``uncertainty``, also for every parameter of the set: check it first with
        :func:`smqtool.robust.time_optimal.check_exact`).
    uncertainty : Uncertainty, optional
        Certify for every parameter of this set too.
    sets : bool
        Compute the feasible sets (the ``--out`` orbit figure's background).

    Raises
    ------
    ArgumentError
        A robust retiming that would not be exact (a rotating task with a payload), before any work; a sampling
        over the budget, named by the option that set it (``--samples``, else ``--rate``).
    TaskError, BudgetError, SolverError
        As the functions composed.
    """
    from smqtool.trajectory.certify import certify
    from smqtool.trajectory.time_scaling import time_scale as find_time_scale

    if uncertainty is not None and retiming is not None:
        from smqtool.robust.time_optimal import check_exact

        check_exact(platform, task, uncertainty, retiming.grid)
    try:
        task.times(samples, rate)  # the sample budget
    except ArgumentError as exc:
        raise ArgumentError("--samples" if samples is not None else "--rate", exc.problem) from None
    cert = certify(platform, task, samples=samples, rate=rate, solver=solver)
    want_ts = time_scale or retiming is not None
    ts = find_time_scale(platform, task, samples=samples, rate=rate, solver=solver) if want_ts else None
    run = None
    if retiming is not None and ts is not None:
        from smqtool.trajectory.topp.run import run_time_optimal

        run = run_time_optimal(platform, task, folder, retiming.limits, ts, retiming.grid)
    feasible = None
    if sets:
        from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

        feasible = feasible_sets(platform)
    robust = _robust(platform, task, uncertainty, folder, samples, rate, time_scale, retiming, run)
    return TaskCertificate(cert, ts, run, feasible, uncertainty, *robust)


def _robust(
    platform: Platform,
    task: Task,
    u: Uncertainty | None,
    folder: Path,
    samples: int | None,
    rate: float | None,
    alpha: bool,
    retiming: Retiming | None,
    run: TimeOptimalRun | None,
) -> tuple[RobustCertification | None, RobustTimeScale | None, RobustTimeOptimalRun | None]:
    """The robust retiming (with ``retiming``), certificate and alpha (with ``alpha``) over ``u``."""
    if u is None:
        return None, None, None
    from smqtool.robust.certify import robust_certify
    from smqtool.robust.time_optimal import run_robust_time_optimal
    from smqtool.robust.time_scale import robust_time_scale

    rto = None
    if retiming is not None:
        nominal = run.result.duration if run is not None else None
        rto = run_robust_time_optimal(platform, task, u, folder, retiming.limits, retiming.grid, nominal)
    rc = robust_certify(platform, task, u, samples=samples, rate=rate)
    rts = robust_time_scale(platform, task, u, samples=samples, rate=rate) if alpha else None
    return rc, rts, rto
