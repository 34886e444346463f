"""The document of ``run --json``: the three steps' results and the report's path (README "run")."""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING, Any

if TYPE_CHECKING:
    from smqtool.report.provenance import Provenance
    from smqtool.simulation.result import SimulationResult
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.tasks.task import Task
    from smqtool.wrenchset.assessment import DesignAssessment

__all__ = ["run_document"]


def run_document(
    rep: DesignAssessment,
    task: Task | None = None,
    cert: Certification | None = None,
    sim: tuple[SimulationResult, Provenance, Path] | None = None,
) -> dict[str, Any]:
    """``check_design``, ``certification``, ``simulation`` and ``report``: null for a step not reached.

    Parameters
    ----------
    rep : DesignAssessment
        The first step (``check-design --json``'s document).
    task, cert : Task and Certification, optional
        The second step (``certify-trajectory --json``'s certificate, with the task's name and file).
    sim : (SimulationResult, Provenance, Path), optional
        The third step: the run, its provenance (``metrics.json``'s document) and the report written.
    """
    from smqtool.report.documents.certification import certification_dict
    from smqtool.report.simulation.outputs import metrics_doc

    doc: dict[str, Any] = {"check_design": rep.to_dict(), "certification": None, "simulation": None, "report": None}
    if task is not None and cert is not None:
        doc["certification"] = {"task": task.name, "task_file": task.spec.source} | certification_dict(cert)
    if sim is not None:
        res, prov, report = sim
        doc["simulation"] = metrics_doc(res.metrics, prov, res.compile_time_s)
        doc["report"] = str(report)
    return doc
