"""The document of ``check-design --json`` (stable keys, README "check-design").

With ``--require`` the command adds ``requirements`` (each requirement as given -> met) at the end.
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from smqtool.robust.faults import FaultAnalysis
    from smqtool.robust.figures import RobustCapability
    from smqtool.wrenchset.assessment import DesignAssessment

__all__ = ["check_design_document"]


def check_design_document(
    rep: DesignAssessment,
    robust: RobustCapability | None = None,
    faults: FaultAnalysis | None = None,
) -> dict[str, Any]:
    """The assessment's figures, with the worst cases and the failure cases when they were asked for.

    Parameters
    ----------
    rep : DesignAssessment
        :func:`smqtool.wrenchset.assessment.assess_design`.
    robust : RobustCapability, optional
        ``--uncertainty``: the key ``robust``.
    faults : FaultAnalysis, optional
        ``--faults``: the keys ``faults`` (the cases), ``fault_tolerant`` and ``faults_summary``.
    """
    doc = rep.to_dict()
    if robust is not None:
        doc["robust"] = robust.to_dict()
    if faults is not None:
        d = faults.to_dict()
        doc |= {"faults": d["cases"], "fault_tolerant": d["fault_tolerant"], "faults_summary": d}
    return doc
