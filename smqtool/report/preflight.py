"""What ``simulate`` and ``run`` add around a simulation's report: the steps before it, the folder, the writing.

The steps ``smqtool run`` makes before it simulates, as report tables: check-design and certification.

The figures come from :func:`smqtool.wrenchset.assessment.assess_design` and
:func:`smqtool.trajectory.certify.certify`; this module only lays them out, as
:class:`~smqtool.report.simulation.tables.TableSection` values that the simulation
report shows before its metrics (units in the column headers, 3-4 significant
digits); :func:`check_line` and :func:`certification_line` are the same steps on a terminal, and
:func:`flight_lines` the run's own lines (``run``'s third step, the metrics tables, the report's path).
:func:`default_out_dir` names the report's folder and :func:`write_simulation_report` writes the report
(:func:`smqtool.report.simulation.outputs.simulation_files`) with one atomic rename, all files or none;
:func:`flight_inputs` (the inputs loaded, the folder checked) and :func:`write_flight` (the provenance and the
report) are the two halves that ``simulate`` and ``run`` share around the flight.
"""

from __future__ import annotations

import math
import re
from collections.abc import Sequence
from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, Any

from smqtool.report.simulation.tables import TableSection, sig
from smqtool.trajectory.certify import Certification
from smqtool.wrenchset.assessment import DesignAssessment

if TYPE_CHECKING:
    from rich.console import RenderableType

    from smqtool.io.loader import Design
    from smqtool.model.platform import Platform
    from smqtool.report.provenance import Provenance
    from smqtool.simulation.result import SimulationResult
    from smqtool.simulation.scenario.spec import ScenarioSpec
    from smqtool.trajectory.tasks.task import Task
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

__all__ = ["DEFAULT_OUT", "Flight", "certification_line", "certification_section", "check_line", "default_out_dir",
           "design_section", "flight_inputs", "flight_lines", "preflight_sections", "write_flight",
           "write_simulation_report"]  # fmt: skip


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


def check_line(rep: DesignAssessment) -> str:
    """``run``'s first step on a terminal: actuation class, hover, payload, lateral force, hover margin (markup)."""
    from smqtool.report.terminal import plain as escape

    a, c, p = rep.actuation, rep.capability, rep.platform
    return (
        f"[bold]1. check-design[/bold] {escape(p.name)}: {escape(a.actuation_class)}, hover "
        f"{'feasible' if rep.hover.feasible else 'INFEASIBLE'}, payload {sig(c.max_payload_kg)} kg, "
        + (f"lateral force {sig(c.lateral_min_N)} N, " if c.lateral_min_N is not None else "")
        + f"hover margin {sig(c.margin.value)} N"
    )


def certification_line(cert: Certification) -> str:
    """``run``'s second step on a terminal: the verdict, the samples, the worst sample (markup)."""
    from smqtool.report.terminal import plain as escape

    w = cert.worst
    return (
        f"[bold]2. certify-trajectory[/bold] {escape(cert.task)}: "
        f"{'CERTIFIED' if cert.certified else 'NOT CERTIFIED'} ({cert.t.size} samples, "
        f"{cert.n_infeasible} infeasible; worst at t = {sig(w.time)} s, {escape(str(w.quadrotor))} {escape(w.limit)})"
    )


def flight_lines(res: SimulationResult, report: Path, step: bool = False) -> list[RenderableType]:
    """A run on a terminal: its metrics tables (:func:`~smqtool.report.simulation.tables.metrics_table`) and
    ``report: <path>``; with ``step``, first ``run``'s third step (scenario, plant, outcome; markup)."""
    from smqtool.report.simulation.tables import metrics_table, outcome_markup
    from smqtool.report.terminal import plain as escape

    m = res.metrics
    head: list[RenderableType] = []
    if step:
        head.append(
            f"[bold]3. simulate[/bold] ({escape(m.scenario)}, {escape(m.plant)} plant): "
            f"{outcome_markup(m, res.quadrotor_names)}"
        )
    return [*head, *metrics_table(m, res.quadrotor_names, res.compile_time_s), f"report: {escape(str(report))}"]


#: The default ``--out`` folder, named by command and plant so that ``run`` and ``simulate`` (or two
#: plants) never overwrite each other's output: ``smqtool-out/run_<design>_<task>``,
#: ``smqtool-out/simulate_<design>_<task>``, ``smqtool-out/simulate-mujoco_<design>_<task>``.
DEFAULT_OUT = "smqtool-out/<command>[-<plant>]_<design>_<task>"


def default_out_dir(command: str, plant: str, design: str, task: str) -> Path:
    """``smqtool-out/<command>[-<plant>]_<design>_<task>`` (no plant part for the default ``rigid``).

    Anything but letters, digits and ``_.-`` in the name is replaced by ``_``.
    """
    head = command if plant == "rigid" else f"{command}-{plant}"
    return Path("smqtool-out") / re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{head}_{design}_{task}")


def write_simulation_report(
    res: SimulationResult,
    platform: Platform,
    out_dir: Path,
    sets: FeasibleSets | None = None,
    provenance: Provenance | None = None,
    preflight: Sequence[TableSection] = (),
    dpi: int | None = None,
) -> dict[str, Path]:
    """Write ``metrics.json``, ``timeseries.csv`` and ``report.html`` into ``out_dir``: all or none.

    Parameters
    ----------
    res : SimulationResult
    platform : Platform
    out_dir : Path
        The folder (created; files of the same names replaced).
    sets : FeasibleSets, optional
        The design's feasible sets: the report then draws the commanded wrench over them.
    provenance : Provenance, optional
        The input files, version and command line (:func:`smqtool.report.provenance.collect_provenance`).
    preflight : sequence of TableSection
        ``run``: the check-design and certification sections (:func:`smqtool.report.preflight.preflight_sections`).
    dpi : int, optional
        Raster resolution of the report's figures [dots per inch] (default: each figure's own).

    Returns
    -------
    dict of str to Path
        ``{"metrics": ..., "timeseries": ..., "report": ...}``.
    """
    from smqtool._atomic import write_folder_atomic
    from smqtool.report.simulation.outputs import FILES, simulation_files

    files = simulation_files(res, platform, sets, provenance=provenance, preflight=preflight, dpi=dpi)
    written = write_folder_atomic(out_dir, files)
    return {role: written[name] for role, name in FILES.items()}


@dataclass(frozen=True)
class Flight:
    """The inputs of one closed-loop run (``simulate``, ``run``) and the folder of its report.

    Attributes
    ----------
    design : Design
    task : Task
    scenario : ScenarioSpec
        ``--gains`` and ``--duration`` applied.
    used : dict
        Each input's role (``design``, ``task``, ``scenario``, ``gains``) -> the file read.
    out_dir : Path
        The report's folder (checked writable; not created).
    """

    design: Design
    task: Task
    scenario: ScenarioSpec
    used: dict[str, Any]
    out_dir: Path


def flight_inputs(
    command: str,
    design: str,
    task: str,
    scenario: str | None,
    gains: Path | None,
    duration: float | None,
    plant: str,
    out: Path | None,
) -> Flight:
    """Check ``--out`` (when given), load the inputs (:func:`smqtool.simulation.scenario.inputs.load_inputs`),
    then name and check the report's folder (``out``, else :func:`default_out_dir` of ``command``).

    Raises
    ------
    ArgumentError
        A folder that cannot be written (naming ``--out``).
    SmqError
        A file is missing or malformed (its reader's error).
    """
    from smqtool.io.out_paths import check_output_folder
    from smqtool.simulation.scenario.inputs import load_inputs

    if out is not None:
        check_output_folder(out)
    d, tk, sc, used = load_inputs(design, task, scenario, gains, duration)
    out_dir = out or default_out_dir(command, plant, d.platform.name, tk.name)
    check_output_folder(out_dir)
    return Flight(d, tk, sc, used, out_dir)


def write_flight(
    flight: Flight,
    res: SimulationResult,
    argv: Sequence[str],
    sets: FeasibleSets | None = None,
    preflight: Sequence[TableSection] = (),
    dpi: int | None = None,
) -> tuple[Provenance, dict[str, Path]]:
    """The run's provenance (its input files, version, ``argv``) and its report (:func:`write_simulation_report`).

    Returns
    -------
    tuple
        ``(provenance, paths)``, ``paths`` as :func:`write_simulation_report` returns them.
    """
    from smqtool.report.provenance import collect_provenance

    prov = collect_provenance(flight.used, argv)
    paths = write_simulation_report(res, flight.design.platform, flight.out_dir, sets, prov, preflight, dpi)
    return prov, paths
