"""The feasible control set U: support functions, ray shooting, capability figures, margins.

Modules that need cvxpy (the SOCP references in ``reference/``, the polytopes,
``queries``) are imported lazily, so that the check-design hot path
(``assessment``, ``figures``, ``rays``, ``margin``, ``support``) does not pay for cvxpy.
One capability path: :func:`capability` with a ray shooter (fast by default;
:func:`reference_capability` passes the cvxpy one).
"""

from importlib import import_module
from typing import Any

from smqtool.wrenchset.figures import Capability, capability
from smqtool.wrenchset.margin import Margin, wrench_margin_bracket
from smqtool.wrenchset.rays import FastRayShooter, RayBracket, RayShooting
from smqtool.wrenchset.support import projection_support, sector_support, support, support_point

__all__ = [
    "Capability",
    "FastRayShooter",
    "FeasibleSets",
    "Margin",
    "Polytope",
    "RayBracket",
    "RayShooter",
    "RayShooting",
    "SetApproximation",
    "SocpSupport",
    "approximate_set",
    "block_margin",
    "capability",
    "classify",
    "contains",
    "feasible_sets",
    "hover_margin",
    "reference_capability",
    "projection_support",
    "sector_support",
    "summarise",
    "support",
    "support_point",
    "wrench_margin",
    "wrench_margin_bracket",
]

_LAZY = {
    "RayShooter": "reference.cvxpy_rays",
    "reference_capability": "reference.cvxpy_rays",
    "hover_margin": "reference.cvxpy_rays",
    "SocpSupport": "reference.cvxpy_support",
    "FeasibleSets": "polytopes.force_moment_sets",
    "feasible_sets": "polytopes.force_moment_sets",
    "Polytope": "polytopes.polytope",
    "SetApproximation": "polytopes.polytope",
    "approximate_set": "polytopes.polytope",
    "block_margin": "queries",
    "classify": "queries",
    "contains": "queries",
    "summarise": "queries",
    "wrench_margin": "queries",
}


def __getattr__(name: str) -> Any:
    if name in _LAZY:
        return getattr(import_module(f"smqtool.wrenchset.{_LAZY[name]}"), name)
    raise AttributeError(f"module {__name__!r} has no attribute {name!r}")
