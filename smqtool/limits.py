"""The bounds and defaults of work that more than one layer states: one definition each, light to import.

The command line's ``--help`` shows them without importing numpy or a solver, and the library
checks them (the wrench-set, retiming and figure code import them from here).
"""

from __future__ import annotations

__all__ = ["DEFAULT_DIRECTIONS", "DEFAULT_RATE", "MAX_DIRECTIONS", "MAX_GRID", "WRENCH_POINTS"]

#: Sample rate of a task's certificate when neither the samples nor the rate is given [Hz] (``certify-trajectory``,
#: ``run``, :func:`smqtool.certify`, the planner's and the studio's task figures).
DEFAULT_RATE = 100.0
#: Default number of support directions per feasible set (``feasible-set``, ``compare``, the studio's volumes).
DEFAULT_DIRECTIONS = 1000
#: Most support directions per set one call may ask for (memory and qhull time grow with it).
MAX_DIRECTIONS = 50_000
#: Most grid intervals of a time-optimal retiming (two SOCPs per interval and point, plus the maximum velocity curve).
MAX_GRID = 20_000
#: Wrench samples drawn from a long file in ``feasible-set plot``, besides every infeasible one.
WRENCH_POINTS = 20_000
