"""Robust design: what a design keeps under uncertainty and failures.

Layer: above ``trajectory/`` (the robust certificates will use its tasks and certification),
below ``control/``. :mod:`smqtool.robust.faults` assesses every failure case of a design through
the one capability path of :mod:`smqtool.wrenchset`.
"""

from smqtool.robust.faults import FaultAnalysis, FaultCase, analyse_faults

__all__ = ["FaultAnalysis", "FaultCase", "analyse_faults"]
