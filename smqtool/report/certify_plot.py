"""Files written by ``certify-trajectory --out``: the per-sample CSV, the utilisation plot, the wrench orbit.

The orbit is written twice: as a static figure (``<task>-orbit.png``, for papers) and as an
interactive page (``<task>-orbit.html``: the force and moment orbits inside the rotatable sets,
each sample coloured by its utilisation, hover text with t and the limiting quadrotor, infeasible
samples as red crosses; :func:`smqtool.report.interactive.wrench_view`).

The plots are functions of the data that return a matplotlib ``Figure`` (object
API with the Agg canvas, never pyplot: headless, no global state);
:func:`write_certification_outputs` saves them with the CSV, atomically (temporary
files, then rename; see :mod:`smqtool._atomic`): an error or interrupt leaves no partial file.
:func:`write_retimed_task` writes the task retimed by ``--time-scale``, and :func:`write_certificate_files`
every file of one ``certify-trajectory`` run.
"""

from __future__ import annotations

import math
from collections.abc import Iterator
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from smqtool._atomic import atomic_path
from smqtool.errors import ArgumentError
from smqtool.io.tables import rows_csv_text
from smqtool.model.platform import Platform
from smqtool.report.feasible_plot import plot_feasible_sets
from smqtool.report.figure_io import save_figure
from smqtool.report.interactive import certification_orbit, html_page, wrench_view
from smqtool.report.simulation.display import trace_style
from smqtool.trajectory.certify import Certification
from smqtool.trajectory.tasks.task import Task
from smqtool.trajectory.time_scaling import TimeScaling
from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
from smqtool.wrenchset.wrench_file import WrenchSamples

if TYPE_CHECKING:
    from smqtool.robust.certification import TaskCertificate

__all__ = ["csv_header", "orbit_page", "plot_utilisation", "write_certificate_files", "write_certification_csv",
           "write_certification_outputs", "write_retimed_task"]  # fmt: skip

_WRENCH = ("fx_N", "fy_N", "fz_N", "tx_Nm", "ty_Nm", "tz_Nm")


def csv_header(platform: Platform) -> list[str]:
    """Column names of the certification CSV (documented in the README)."""
    cols = ["t_s", *_WRENCH, "feasible", "static_feasible", "utilisation", "slowdown"]
    for q in platform.quadrotors:
        cols += [f"thrust_use_{q.name}", f"tilt_use_{q.name}", f"thrust_N_{q.name}", f"tilt_deg_{q.name}"]
    return cols


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:.9g}"


def _rows(platform: Platform, cert: Certification) -> Iterator[list[str]]:
    a = cert.allocation
    U = cert.wrench.U
    for k in range(U.shape[0]):
        feas = bool(cert.feasible[k])
        row = [_fmt(float(cert.t[k])), *(_fmt(float(v)) for v in U[k])]
        row += [str(int(feas)), str(int(cert.static_feasible[k])), _fmt(float(cert.utilisation[k]))]
        row += [_fmt(float(cert.slowdown[k]))]
        for i in range(platform.n):
            if feas:
                row += [
                    _fmt(float(a.thrust_use[k, i])),
                    _fmt(float(a.tilt_use[k, i])),
                    _fmt(float(a.thrust_use[k, i] * platform.max_thrust[i])),
                    _fmt(math.degrees(float(a.tilt[k, i]))),
                ]
            else:
                row += ["", "", "", ""]  # no allocation exists at an infeasible sample
        yield row


def _write_csv(path: Path, platform: Platform, cert: Certification) -> None:
    path.write_text(rows_csv_text(csv_header(platform), _rows(platform, cert)), encoding="utf-8", newline="")


def write_certification_csv(path: Path, platform: Platform, cert: Certification) -> Path:
    """Write U_d(t) with per-sample feasibility and utilisation (one row per sample), atomically."""
    with atomic_path(path) as tmp:
        _write_csv(tmp, platform, cert)
    return path


def plot_utilisation(platform: Platform, cert: Certification) -> Figure:
    """Per-quadrotor thrust and tilt use over time, infeasible samples shaded (9 x 5.5 inches).

    Parameters
    ----------
    platform : Platform
    cert : Certification
        Its allocation's ``thrust_use``/``tilt_use``, shape (m, n) [-], over ``cert.t`` [s].

    Returns
    -------
    Figure
    """
    a = cert.allocation
    t = cert.t
    fig = Figure(figsize=(9, 5.5), layout="constrained")  # no pyplot: no global backend state
    axes = fig.subplots(2, 1, sharex=True)
    feas = cert.feasible
    for i, q in enumerate(platform.quadrotors):
        tu = np.where(feas, a.thrust_use[:, i], np.nan)  # gaps where no allocation exists
        au = np.where(feas, a.tilt_use[:, i], np.nan)
        axes[0].plot(t, tu, label=q.name, **trace_style(i, 1.3))
        axes[1].plot(t, au, label=q.name, **trace_style(i, 1.3))
    labels = ("thrust use |Lambda_i| / lambda_bar_i [-]", "tilt use (angle to p_i) / phi_i [-]")
    for ax, what in zip(axes, labels, strict=True):
        ax.axhline(1.0, color="k", ls="--", lw=0.8)
        ax.set_ylabel(what, fontsize=8)
        ax.set_ylim(0.0, 1.1)
        ax.grid(alpha=0.3)
        if np.any(~feas):
            ax.fill_between(t, 0, 1.1, where=~feas, color="red", alpha=0.15, step="mid", label="infeasible")
    axes[0].legend(fontsize=7, ncol=min(platform.n + 1, 6), loc="lower right")
    axes[1].set_xlabel("t [s]")
    verdict = "certified" if cert.certified else f"NOT certified ({cert.n_infeasible} infeasible samples)"
    axes[0].set_title(f"{cert.task} on {cert.design}: {verdict}", fontsize=10)
    return fig


def orbit_page(platform: Platform, cert: Certification, sets: FeasibleSets) -> str:
    """The interactive page of ``<task>-orbit.html``: the task's wrench orbit inside the sets (one file, offline)."""
    verdict = "certified" if cert.certified else f"NOT certified ({cert.n_infeasible} infeasible samples)"
    title = f"{cert.task} on {cert.design}: {verdict}"
    view = wrench_view(sets, certification_orbit(platform, cert), title=f"{title}: wrench orbit inside the sets")
    return html_page(title, [("Task wrench orbit inside the feasible force and moment sets", view)])


def write_certification_outputs(
    out_dir: Path, platform: Platform, cert: Certification, sets: FeasibleSets | None = None, dpi: int | None = None
) -> dict[str, Path]:
    """Write the certification files into ``out_dir``: all or none (atomic renames at the end).

    Files: ``<task>-certify.csv`` (:func:`write_certification_csv`),
    ``<task>-utilisation.png`` (:func:`plot_utilisation`) and, when ``sets`` is
    given, ``<task>-orbit.png``: the wrench orbit U_d(t) over the feasible force
    and moment sets in the manner of Fig. 4 (feasible samples as dots,
    infeasible ones as red crosses; :func:`smqtool.report.feasible_plot.plot_feasible_sets`),
    and ``<task>-orbit.html``, the same orbit in rotatable 3-D (:func:`orbit_page`).
    ``dpi`` sets the raster resolution of both figures (default: 110 and 100).

    Returns
    -------
    dict
        ``{"csv": path, "plot": path[, "orbit": path, "orbit_html": path]}``.
    """
    paths = {"csv": out_dir / f"{cert.task}-certify.csv", "plot": out_dir / f"{cert.task}-utilisation.png"}
    if sets is not None:
        paths["orbit"] = out_dir / f"{cert.task}-orbit.png"
        paths["orbit_html"] = out_dir / f"{cert.task}-orbit.html"
    with atomic_path(paths["csv"]) as tmp_csv, atomic_path(paths["plot"]) as tmp_png:
        _write_csv(tmp_csv, platform, cert)
        save_figure(plot_utilisation(platform, cert), tmp_png, dpi=dpi or 110)
        if sets is not None:
            with atomic_path(paths["orbit"]) as tmp_orbit:
                orbit = WrenchSamples(t=cert.t, U=cert.wrench.U, source=cert.task)
                save_figure(plot_feasible_sets(sets, orbit, inside=cert.feasible), tmp_orbit, dpi=dpi or 100)
                with atomic_path(paths["orbit_html"]) as tmp_html:
                    tmp_html.write_text(orbit_page(platform, cert, sets), encoding="utf-8")
    return paths


def write_retimed_task(platform: Platform, task: Task, ts: TimeScaling, folder: Path) -> str:
    """Write ``<task>-retimed.yaml`` (the task retimed by alpha, ``--time-scale``) into ``folder``; returns its path."""
    from smqtool.trajectory.tasks.writer import write_task

    if ts.retimed is None:
        raise ArgumentError("time_scale", f"no retimed task to write: {ts.reason}")
    header = (
        f"Task {task.name} ({task.spec.source}) retimed by smqtool certify-trajectory --time-scale\n"
        f"for design {platform.name}: alpha = {ts.alpha:.9g} (x_d(t / alpha)); {ts.reason}"
    )
    return str(write_task(ts.retimed.spec, folder / f"{task.name}-retimed.yaml", header)[-1])


def write_certificate_files(
    platform: Platform, task: Task, c: TaskCertificate, folder: Path, report: bool, time_scale: bool, dpi: int | None
) -> dict[str, str]:
    """Write the files of one ``certify-trajectory`` run into ``folder``; returns them by role.

    Parameters
    ----------
    platform : Platform
    task : Task
    c : TaskCertificate
        :func:`smqtool.robust.certification.certify_task`'s result (its retimings already wrote their tasks
        into ``folder``).
    folder : Path
    report : bool
        ``--out``: the certification files (:func:`write_certification_outputs`; the orbit with ``c.sets``).
    time_scale : bool
        ``--time-scale``: the task retimed by alpha, when there is one (:func:`write_retimed_task`).
    dpi : int or None
        Raster resolution of the figures (default: each figure's own).

    Returns
    -------
    dict of str to str
        The certification files (``csv``, ``plot``, ``orbit``, ``orbit_html``), the time-optimal run's
        (:func:`smqtool.report.topp_plot.write_speed_profile`), ``retimed_task`` (``--time-scale``'s replaces
        the time-optimal one) and the robust retiming's, in that order.
    """
    from smqtool.report.topp_plot import write_speed_profile

    run = c.time_optimal
    run_outputs = write_speed_profile(run, task.name, platform.name, folder, dpi) if run is not None else {}
    outputs: dict[str, str] = {}
    if report:
        written = write_certification_outputs(folder, platform, c.certification, c.sets, dpi=dpi)
        outputs |= {k: str(v) for k, v in written.items()}
    outputs |= run_outputs
    ts = c.time_scaling
    if time_scale and ts is not None and ts.retimed is not None:
        outputs["retimed_task"] = write_retimed_task(platform, task, ts, folder)
    if c.robust_time_optimal is not None:
        outputs |= c.robust_time_optimal.outputs
    return outputs
