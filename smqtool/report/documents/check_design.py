"""The document of ``check-design --json`` (stable keys, README "check-design").

With ``--require`` the command adds ``requirements`` (each requirement as given -> met) at the end
(:func:`design_check_document`).
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import TYPE_CHECKING, Any

from smqtool.report.documents.requirements import check_requirements, requirement_verdicts, split_requirements

if TYPE_CHECKING:
    from smqtool.robust.design_check import DesignCheck
    from smqtool.robust.faults import FaultAnalysis
    from smqtool.robust.figures import RobustCapability
    from smqtool.wrenchset.assessment import DesignAssessment

__all__ = ["check_design_document", "design_check_document"]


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


def design_check_document(c: DesignCheck, given: Sequence[str]) -> tuple[dict[str, Any], list[str]]:
    """The ``check-design --json`` document of ``c``, its ``requirements`` at the end, and those not met.

    Parameters
    ----------
    c : DesignCheck
        :func:`smqtool.robust.design_check.check_design`.
    given : sequence of str
        ``--require``: named requirements (``hover``, ``full-actuation``) and thresholds ``FIGURE<op>VALUE``.

    Returns
    -------
    tuple
        ``(doc, failed)``: the document, and one line per requirement not met (the named ones first).
    """
    named, thresholds = split_requirements(given)
    doc = check_design_document(c.assessment, c.robust, c.faults)
    failed_named = c.assessment.failed_requirements(named)
    failed = [*failed_named, *check_requirements(doc, thresholds)]
    doc["requirements"] = requirement_verdicts(doc, given, failed_named)
    return doc, failed
