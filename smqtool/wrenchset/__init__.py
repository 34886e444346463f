"""The feasible control set U: support functions, capability figures."""

from smqtool.wrenchset.capability import Capability, RayShooter, capability, hover_margin
from smqtool.wrenchset.feasible_sets import FeasibleSets, feasible_sets
from smqtool.wrenchset.polytope import Polytope, SetApproximation, approximate_set
from smqtool.wrenchset.queries import block_margin, classify, contains, summarise, wrench_margin
from smqtool.wrenchset.socp_support import SocpSupport
from smqtool.wrenchset.support import projection_support, sector_support, support, support_point

__all__ = [
    "Capability",
    "RayShooter",
    "capability",
    "hover_margin",
    "sector_support",
    "support",
    "FeasibleSets",
    "Polytope",
    "SetApproximation",
    "SocpSupport",
    "approximate_set",
    "block_margin",
    "classify",
    "contains",
    "feasible_sets",
    "projection_support",
    "summarise",
    "support_point",
    "wrench_margin",
]
