"""Statuses of the trajectory results: str-valued enums (their values are what JSON prints).

Every result that carries one of these also carries a free-text ``reason``
for people. How "infeasible" is said (one way per question):

* a sample: :class:`Limit` ``INFEASIBLE`` (no slow-down makes it feasible;
  its static part G - F_e is outside the feasible set) or ``UNACTUATED`` (it
  needs a wrench along an unactuated direction, Eq. (16));
* uniform time scaling: :class:`ScaleStatus` ``IMPOSSIBLE`` (no time scale
  certifies the task);
* time-optimal retiming: no result at all -- :func:`~smqtool.trajectory.topp.reachability.time_optimal`
  raises :class:`~smqtool.errors.InfeasibleError` (there is no profile to
  return); :class:`StageStatus` only records how well each stage was solved.
"""

from __future__ import annotations

from enum import StrEnum

__all__ = ["Limit", "Measure", "ScaleStatus", "StageStatus"]


class Limit(StrEnum):
    """Which limit a sample meets (:class:`~smqtool.trajectory.certify.WorstSample`)."""

    THRUST = "thrust"
    """|Lambda_i| <= lambda_bar_i (12)."""
    JOINT = "joint"
    """The tilt of Lambda_i within the joint range phi_i (2)."""
    UNACTUATED = "unactuated"
    """Infeasible at any speed: a wrench component along an unactuated direction (Eq. (16))."""
    INFEASIBLE = "infeasible"
    """Infeasible at any speed: no allocation even when slowed down (static part infeasible)."""


class Measure(StrEnum):
    """What :attr:`WorstSample.value` measures."""

    UTILISATION = "utilisation"
    """Feasible sample: the largest thrust or tilt use (1 = at the limit)."""
    SLOWDOWN = "slowdown"
    """Infeasible sample: the local time-scale factor it alone needs (inf when none helps)."""


class ScaleStatus(StrEnum):
    """Outcome of uniform time scaling (:class:`~smqtool.trajectory.time_scaling.TimeScaling`)."""

    SCALED = "scaled"
    """A smallest time scale alpha was found and checked."""
    STATIC = "static"
    """U_d does not change with timing (or stays feasible beyond a 10^4 speed-up): any speed."""
    IMPOSSIBLE = "impossible"
    """No time scale can help: the task is infeasible at every speed."""


class StageStatus(StrEnum):
    """How a forward-pass stage of the time-optimal retiming was solved (``ToppResult.status``)."""

    OPTIMAL = "optimal"
    OPTIMAL_INACCURATE = "optimal_inaccurate"
    """The solver stopped at reduced accuracy; the stage's step is still used."""
    END = "end"
    """The last grid point (no stage to solve)."""
