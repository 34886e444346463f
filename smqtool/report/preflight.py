"""The steps ``smqtool run`` makes before it simulates, as report tables: check-design and certification.

The figures come from :func:`smqtool.wrenchset.assessment.assess_design` and
:func:`smqtool.trajectory.certify.certify`; this module only lays them out, as
:class:`~smqtool.report.simulation.tables.TableSection` values that the simulation
report shows before its metrics (units in the column headers, 3-4 significant
digits).
"""

from __future__ import annotations

import math

from smqtool.report.simulation.tables import TableSection, sig
from smqtool.trajectory.certify import Certification
from smqtool.wrenchset.assessment import DesignAssessment

__all__ = ["certification_section", "design_section", "preflight_sections"]


def design_section(rep: DesignAssessment) -> TableSection:
    """Step 1, check-design: actuation, hover and the capability figures."""
    a, c = rep.actuation, rep.capability
    rows: list[tuple[str, str, str]] = [
        ("actuation class", a.actuation_class, ""),
        ("rank B(d) / condition number", f"{a.rank} / {sig(a.condition_number)}", "- / -"),
        ("hover at level attitude", "feasible" if rep.hover.feasible else "INFEASIBLE", ""),
        ("total mass", sig(rep.platform.mbar), "kg"),
    ]
    labels = {
        "max_payload_kg": ("max payload at CoM", "kg"),
        "max_lateral_force_N.min_over_directions": ("max lateral force, min over directions", "N"),
        "max_horizontal_force_N": ("max horizontal force, any vertical force", "N"),
        "max_torque_Nm.roll": ("max pure torque, roll", "N m"),
        "max_torque_Nm.pitch": ("max pure torque, pitch", "N m"),
        "max_torque_Nm.yaw": ("max pure torque, yaw", "N m"),
        "hover_margin": (f"hover margin, L = {sig(c.margin.length, 3)} m", "N"),
    }
    figures = rep.reference_figures()
    for key, (label, unit) in labels.items():
        val = figures.get(key)
        rows.append((label, "n/a (cannot hover)" if val is None else sig(val), unit))
    return TableSection(f"1. check-design: {rep.platform.name}", ("figure", "value", "unit"), tuple(rows))


def certification_section(cert: Certification) -> TableSection:
    """Step 2, certification: the verdict, the worst sample and each quadrotor's peak use."""
    w = cert.worst
    verdict = "CERTIFIED" if cert.certified else f"NOT CERTIFIED ({cert.n_infeasible} infeasible samples)"
    span = float(cert.t[-1] - cert.t[0]) if cert.t.size > 1 else 0.0
    rows: list[tuple[str, str, str]] = [
        ("verdict", verdict, ""),
        ("samples", str(cert.t.size), "-"),
        ("time certified", sig(span), "s"),
        ("infeasible samples", str(cert.n_infeasible), "-"),
        ("worst sample", f"t = {sig(w.time)} s, {w.quadrotor or '-'} {w.limit}, {w.measure} {sig(w.value)}", ""),
    ]
    if cert.dense_samples:
        rows.append(("dense check between samples", f"{cert.dense_infeasible} of {cert.dense_samples} infeasible",
                     "-"))  # fmt: skip
    for q in cert.peaks:
        rows.append((f"{q.name}: peak thrust use / tilt use", f"{sig(100 * q.thrust_use)} / {sig(100 * q.tilt_use)}",
                     "% / %"))  # fmt: skip
        rows.append((f"{q.name}: peak thrust / tilt", f"{sig(q.thrust)} / {sig(math.degrees(q.tilt))}", "N / deg"))
    return TableSection(f"2. certify-trajectory: {cert.task}", ("figure", "value", "unit"), tuple(rows))


def preflight_sections(rep: DesignAssessment, cert: Certification) -> tuple[TableSection, ...]:
    """Both steps, in order."""
    return design_section(rep), certification_section(cert)
