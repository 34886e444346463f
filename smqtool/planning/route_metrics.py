"""The studio's route metrics of a design: ``routes.<route>.planned_s``, the duration ``smqtool plan`` achieves.

Here, below the studio (which registers :func:`route_family` among its metric families and checks
names with :func:`route_problem`), so that the studio package keeps its size.

``<route>`` is a route name as ``smqtool plan`` looks it up (``./designs/routes`` first, then the bundled
routes). The value is the duration [s] of the planned, certified task (:func:`smqtool.planning.plan.plan_route`,
the same call as the command, its files written to a temporary folder and dropped); ``inf`` when no
trajectory can fly the route on the candidate or the planned task does not certify; None (no such figure)
for a design of rank < 6, which ``plan`` refuses. So a design can be chosen by how fast it flies a route.
"""

from __future__ import annotations

import functools
import math
import tempfile
from pathlib import Path
from typing import Protocol

from smqtool.errors import InfeasibleError, TaskError
from smqtool.io.loader import Design
from smqtool.planning.plan import plan_route
from smqtool.planning.route import RouteSpec
from smqtool.planning.route_file import load_route

__all__ = ["ROUTE_QUANTITIES", "route_family", "route_metric", "route_problem", "route_values"]

#: Quantities of a route metric ``routes.<route>.<quantity>``.
ROUTE_QUANTITIES = ("planned_s",)

Value = float | bool | int | None


def route_metric(name: str) -> tuple[str, str] | None:
    """``(route, quantity)`` of a ``routes.<route>.<quantity>`` metric name, else None."""
    if not name.startswith("routes."):
        return None
    route, _, quantity = name[len("routes.") :].rpartition(".")
    if not route or quantity not in ROUTE_QUANTITIES:
        return None
    return route, quantity


@functools.lru_cache(maxsize=16)
def _route(name: str) -> RouteSpec:
    return load_route(name)


def route_problem(name: str) -> str | None:
    """Why the route of metric ``name`` cannot be used (one sentence), or None when it can."""
    rm = route_metric(name)
    if rm is None:
        return f"unknown route metric {name!r} (use routes.<route>.{{{','.join(ROUTE_QUANTITIES)}}})"
    try:
        r = _route(rm[0])
    except TaskError as exc:
        return str(exc)
    if r.attitude == "free":
        return f"route {rm[0]}: attitude: free is not implemented by plan"
    return None


def route_values(design: Design, metrics: tuple[str, ...]) -> dict[str, Value]:
    """The ``routes.<route>.planned_s`` metrics asked for (module docstring)."""
    out: dict[str, Value] = {}
    for m in metrics:
        rm = route_metric(m)
        if rm is None:
            continue
        if design.platform.actuation.rank < 6:
            out[m] = None
            continue
        with tempfile.TemporaryDirectory(prefix="smqtool-route-") as tmp:
            try:
                res = plan_route(design.platform, _route(rm[0]), Path(tmp), compare=False)
            except InfeasibleError:
                out[m] = math.inf
                continue
        out[m] = res.duration if res.certified else math.inf
    return out


class _Settings(Protocol):
    """What :func:`route_family` reads of the studio's ``EvalSettings`` (the metric names asked for)."""

    @property
    def metrics(self) -> tuple[str, ...]: ...


def route_family(design: Design, settings: _Settings) -> dict[str, Value]:
    """The metric family of :data:`smqtool.studio.evaluate.METRIC_FAMILIES`: :func:`route_values`."""
    return route_values(design, settings.metrics)
