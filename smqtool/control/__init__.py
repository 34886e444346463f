"""Tracking controllers: SE(3) for rank-6 designs (Eq. (20)), R^3 x S^2 for S2Q (Eq. (37))."""

from smqtool.control.reference import Reference, sample_reference
from smqtool.control.s2q import S2QController
from smqtool.control.se3 import ControlOutput, Gains, SE3Controller, desired_twist
from smqtool.control.signals import FrameState, ReferenceSample
from smqtool.model.decomposition import PassiveDecomposition

__all__ = [
    "ControlOutput",
    "FrameState",
    "Gains",
    "PassiveDecomposition",
    "Reference",
    "ReferenceSample",
    "S2QController",
    "SE3Controller",
    "desired_twist",
    "sample_reference",
]
