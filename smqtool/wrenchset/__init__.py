"""The feasible control set U: support functions, capability figures."""

from smqtool.wrenchset.capability import Capability, RayShooter, capability, hover_margin
from smqtool.wrenchset.support import sector_support, support

__all__ = ["Capability", "RayShooter", "capability", "hover_margin", "sector_support", "support"]
