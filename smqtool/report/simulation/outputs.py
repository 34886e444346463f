"""Outputs of ``smqtool simulate`` and ``run``: a self-contained HTML report, metrics.json, timeseries.csv.

The HTML embeds every figure as a base64 PNG, so it reads offline and can be
mailed as one file. It opens with the outcome at a glance, in colour (green:
completed; amber: completed with warnings, with their counts; red: diverged or
stopped; :func:`smqtool.simulation.result.outcome`), then the provenance (smqtool
version, command line, UTC time, input files with their SHA-256), the steps
before the simulation when ``run`` made it (check-design, certification), the
metrics with units, the multibody effects (plants with joint-stop torques), and
the interactive 3-D views (the commanded wrench orbit inside the rotatable feasible sets, when
they are given, and the flown path against the reference: :mod:`smqtool.report.interactive`,
plotly.js embedded inline once, so the report stays one file that works offline), and the static
figures (:mod:`smqtool.report.simulation.figures`).

This module only presents: the wrench-orbit figure takes feasible sets the
caller computed (:func:`smqtool.wrenchset.polytopes.force_moment_sets.feasible_sets`), and
:func:`simulation_files` returns the files' contents; the caller writes them
(atomically: :func:`smqtool._atomic.write_folder_atomic`).
"""

from __future__ import annotations

import base64
import html
from collections.abc import Sequence
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure

from smqtool.io.tables import matrix_csv_text
from smqtool.model.platform import Platform
from smqtool.report.figure_io import figure_png
from smqtool.report.interactive import path_view, plotly_script, simulation_orbit, view_div, wrench_view
from smqtool.report.provenance import Provenance
from smqtool.report.serialize import dumps, nonfinite_as_json
from smqtool.report.simulation.figures import (
    actuator_figure,
    lyapunov_figure,
    multibody_figure,
    tracking_figure,
    wrench_orbit_figure,
)
from smqtool.report.simulation.tables import (
    OUTCOME_STYLE,
    TableSection,
    fault_section,
    html_table,
    metric_rows,
    multibody_section,
    quadrotor_section,
)
from smqtool.simulation.result import Metrics, SimulationResult, TimeSeries, outcome
from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

if TYPE_CHECKING:
    import plotly.graph_objects as go

__all__ = [
    "FILES",
    "actuator_figure",
    "lyapunov_figure",
    "metrics_doc",
    "metrics_json",
    "multibody_figure",
    "simulation_files",
    "timeseries_header",
    "tracking_figure",
    "wrench_orbit_figure",
]

#: The files :func:`simulation_files` returns, by role.
FILES = {"metrics": "metrics.json", "timeseries": "timeseries.csv", "report": "report.html"}
#: Resolution of the figures embedded in the report [dots per inch].
REPORT_DPI = 90


def _png(fig: Figure, dpi: int = REPORT_DPI) -> str:
    return base64.b64encode(figure_png(fig, dpi=dpi)).decode("ascii")


def timeseries_header(names: tuple[str, ...], stops: bool = False, faults: bool = False) -> list[str]:
    """Columns of ``timeseries.csv`` (units in brackets).

    Parameters
    ----------
    names : tuple of str
        Quadrotor names.
    stops : bool
        The plant reports joint-stop torques (``mujoco``): per joint, ``<name>_on_stop``
        (0/1) and ``<name>_stop_torque_Nm`` are appended after the last column of the
        other plants (whose columns are unchanged).
    faults : bool
        The scenario has ``faults``: per quadrotor, ``<name>_failed`` and ``<name>_detected`` (0/1)
        come last.
    """
    cols = ["t_s"]
    cols += [f"x_{a}_m" for a in "NED"] + [f"xd_{a}_m" for a in "NED"]
    cols += [f"{a}_deg" for a in ("yaw", "pitch", "roll")] + [f"{a}_d_deg" for a in ("yaw", "pitch", "roll")]
    cols += ["pos_err_m", "att_err_deg", "bar_roll_deg", "V_J", "dissipation_W"]
    cols += [f"Ucmd_{c}" for c in ("fN_N", "fE_N", "fD_N", "tN_Nm", "tE_Nm", "tD_Nm")]
    for nm in names:
        cols += [f"{nm}_L{a}_N" for a in "NED"] + [f"{nm}_thrust_use", f"{nm}_tilt_deg"]
    cols += ["infeasible", "saturated"]
    if stops:
        for nm in names:
            cols += [f"{nm}_on_stop", f"{nm}_stop_torque_Nm"]
    if faults:
        for nm in names:
            cols += [f"{nm}_failed", f"{nm}_detected"]
    return cols


def _timeseries_csv(s: TimeSeries, names: tuple[str, ...]) -> str:
    cols = [
        s.t[:, None], s.x, s.x_d, np.degrees(s.ypr), np.degrees(s.ypr_d),
        np.linalg.norm(s.e_x, axis=1)[:, None], np.degrees(s.e_att)[:, None], np.degrees(s.roll)[:, None],
        s.V[:, None], s.dissipation[:, None], s.U_cmd,
    ]  # fmt: skip
    for i in range(len(names)):
        cols += [s.Lambda[:, i, :], s.thrust_use[:, i : i + 1], np.degrees(s.tilt[:, i : i + 1])]
    cols += [s.infeasible[:, None].astype(float), s.saturated[:, None].astype(float)]
    stops = False
    if s.on_stop is not None and s.stop_torque is not None:
        stops = True
        for i in range(len(names)):
            cols += [s.on_stop[:, i : i + 1].astype(float), s.stop_torque[:, i : i + 1]]
    faults = s.failed is not None and s.detected is not None
    if s.failed is not None and s.detected is not None:
        for i in range(len(names)):
            cols += [s.failed[:, i : i + 1].astype(float), s.detected[:, i : i + 1].astype(float)]
    return matrix_csv_text(",".join(timeseries_header(names, stops, faults)), np.hstack(cols), fmt="%.9g")


_CSS = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222} "
    "table{border-collapse:collapse;margin:4px 0} th{text-align:left;font-size:13px;padding:2px 10px;"
    "border-bottom:2px solid #bbb} td{padding:2px 10px;border-bottom:1px solid #ddd;font-size:13px} "
    "img{max-width:100%} .note{font-size:12px;color:#555;max-width:900px} "
    ".status{font-size:18px;font-weight:bold;padding:6px 12px;border-radius:4px;color:#fff;display:inline-block} "
    + " ".join(f".{st.css}{{background:{st.html}}}" for st in OUTCOME_STYLE.values())
    + " pre{background:#f5f5f5;padding:8px} code{font-size:12px}"
)


def metrics_doc(m: Metrics, provenance: Provenance | None = None, compile_time_s: float = 0.0) -> dict[str, object]:
    """The ``metrics.json`` document: :meth:`Metrics.to_dict` (undefined figures null) plus ``provenance``.

    ``compile_time_s`` [s] (``SimulationResult.compile_time_s``) follows ``real_time_factor``: the
    wall time numba spent compiling during the run, which ``wall_time_s`` and ``real_time_factor`` leave out.
    """
    doc: dict[str, object] = {}
    for key, value in nonfinite_as_json(m.to_dict()).items():
        doc[key] = value
        if key == "real_time_factor":
            doc["compile_time_s"] = float(compile_time_s)
    if provenance is not None:
        doc["provenance"] = provenance.to_dict()
    return doc


def metrics_json(m: Metrics, provenance: Provenance | None = None, compile_time_s: float = 0.0) -> str:
    """The text of ``metrics.json`` (and of ``simulate --json``): undefined figures as null, never NaN."""
    return dumps(metrics_doc(m, provenance, compile_time_s)) + "\n"


def _provenance_html(p: Provenance) -> str:
    esc = html.escape
    rows = [("smqtool version", esc(p.version)), ("command line", f"<code>{esc(p.command_line)}</code>"),
            ("time (UTC)", esc(p.timestamp_utc))]  # fmt: skip
    rows += [(f"{f.role} file", f"<code>{esc(f.path)}</code><br><code>sha256 {esc(f.sha256)}</code>") for f in p.files]
    body = "".join(f"<tr><td>{k}</td><td>{v}</td></tr>" for k, v in rows)
    return f"<h2>Provenance</h2><table>{body}</table>"


def _compiled(seconds: float) -> str:
    """The compile time's clause of the report's first sentence (empty when nothing compiled)."""
    return f", after {seconds:.3g} s compiling kernels (first run only, not counted)" if seconds > 0 else ""


def _metrics_html(result: SimulationResult) -> str:
    m, names = result.metrics, result.quadrotor_names
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{html.escape(v)}</td><td>{html.escape(u)}</td></tr>"
        for k, v, u in metric_rows(m, names, result.compile_time_s)
    )
    table = f"<h2>Metrics</h2><table><tr><th>metric</th><th>value</th><th>unit</th></tr>{rows}</table>"
    faults = fault_section(m)
    return table + html_table(quadrotor_section(m, names)) + ("" if faults is None else html_table(faults))


def _html(
    result: SimulationResult,
    figs: list[tuple[str, str]],
    provenance: Provenance | None,
    preflight: Sequence[TableSection],
    multibody_fig: str | None,
    views: str = "",
) -> str:
    m = result.metrics
    esc = html.escape
    oc, reason = outcome(m, result.quadrotor_names)
    banner = f'<p class="status {OUTCOME_STYLE[oc].css}">Status: {esc(reason)}</p>'
    settings = esc(dumps(nonfinite_as_json(m.to_dict())["settings"], indent=2))
    pre = "".join(html_table(sec) for sec in preflight)
    pre = f"<h2>Before the simulation</h2>{pre}" if pre else ""
    mb = multibody_section(m, result.quadrotor_names)
    multibody = ""
    if mb is not None:
        multibody = html_table(mb, level=2)
        if multibody_fig is not None:
            multibody += f'<img alt="joint stops" src="data:image/png;base64,{multibody_fig}"/>'
    body = "".join(f'<h2>{esc(t)}</h2><img alt="{esc(t)}" src="data:image/png;base64,{b}"/>' for t, b in figs)
    title = f"{esc(m.design)} on {esc(m.task)}"
    marks = "; dashed red and dotted green lines mark each failure and its detection" if m.faults else ""
    prov = _provenance_html(provenance) if provenance is not None else ""
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>smqtool simulation: {title}</title>
<style>{_CSS}</style>
{plotly_script() if views else ""}
</head><body>
<h1>Simulation report: {title}</h1>
{banner}
<p>Scenario <b>{esc(m.scenario)}</b>, plant <b>{esc(m.plant)}</b>,
controller {esc(m.controller)}; {m.simulated_s:.4g} s simulated in {m.wall_time_s:.3g} s
(real-time factor {m.real_time_factor:.3g}){_compiled(result.compile_time_s)}.</p>
{prov}
{pre}
{_metrics_html(result)}
{multibody}
{views}
{body}
<h2>Settings that produced them</h2><pre>{settings}</pre>
<p class="note">Generated by smqtool. Position errors are of the tracked point (true state);
V is evaluated on the controller's measured state. Ticks on the time axes mark every infeasible (red)
and saturated (orange) control step{marks}; long traces are drawn decimated (bucket minimum and maximum).</p>
</body></html>
"""


def _views_html(views: Sequence[tuple[str, go.Figure]]) -> str:
    """The interactive section: one heading and one plotly ``div`` per view."""
    body = "".join(f"<h3>{html.escape(h)}</h3>{view_div(f, f'view-{k}')}" for k, (h, f) in enumerate(views))
    note = ('<p class="note">Drag to rotate, scroll to zoom, double-click to reset; hover a sample for its time, '
            "utilisation and limiting quadrotor; click a legend entry to hide it.</p>")  # fmt: skip
    return f"<h2>Interactive 3-D views</h2>{note}{body}"


def simulation_files(
    result: SimulationResult,
    platform: Platform,
    sets: FeasibleSets | None = None,
    provenance: Provenance | None = None,
    preflight: Sequence[TableSection] = (),
    dpi: int | None = None,
) -> dict[str, str]:
    """The contents of ``metrics.json``, ``timeseries.csv`` and ``report.html`` (keys: :data:`FILES` values).

    Parameters
    ----------
    result : SimulationResult
    platform : Platform
        The design (thrust limits and joint ranges for the actuator figure).
    sets : FeasibleSets, optional
        The design's feasible sets; when given, the report includes the commanded
        wrench orbit over them (:func:`wrench_orbit_figure`).
    provenance : Provenance, optional
        Written into ``metrics.json`` (key ``provenance``) and the report.
    preflight : sequence of TableSection
        Results of the steps before the simulation (``run``: check-design, certification),
        shown in the report before the metrics.
    dpi : int, optional
        Resolution of the embedded figures [dots per inch] (default :data:`REPORT_DPI`).

    Returns
    -------
    dict of str to str
        File name -> text, in the order they should be written.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's last samples may be huge or non-finite
        return _files(result, platform, sets, provenance, preflight, dpi or REPORT_DPI)


def _files(
    result: SimulationResult,
    platform: Platform,
    sets: FeasibleSets | None,
    provenance: Provenance | None,
    preflight: Sequence[TableSection],
    dpi: int,
) -> dict[str, str]:
    s, names = result.series, result.quadrotor_names
    figs = [
        ("Pose tracking and errors", _png(tracking_figure(s), dpi)),
        ("Per-quadrotor thrust vs limit and tilt vs joint range", _png(actuator_figure(s, platform, names), dpi)),
        ("Lyapunov function and dissipation", _png(lyapunov_figure(s), dpi)),
    ]
    views = [("Flown path against the reference (3-D, rotatable)", path_view(result))]
    if sets is not None:
        title = "Commanded wrench over the feasible sets (x: infeasible, policy applied; triangle: saturated)"
        figs.append((title, _png(wrench_orbit_figure(result, sets), dpi)))
        orbit = wrench_view(sets, simulation_orbit(platform, result), title=f"{result.metrics.design}: commanded "
                            "wrench inside the feasible sets (colour: largest thrust or tilt use)")  # fmt: skip
        views.insert(0, ("Commanded wrench orbit inside the feasible sets (3-D, rotatable)", orbit))
    mb = None
    if s.stop_torque is not None and s.on_stop is not None and (s.on_stop.any() or np.any(s.stop_torque > 0)):
        mb = _png(multibody_figure(s, platform, names), dpi)  # (no figure of nothing: no joint touched its stop)
    return {
        FILES["metrics"]: metrics_json(result.metrics, provenance, result.compile_time_s),
        FILES["timeseries"]: _timeseries_csv(s, names),
        FILES["report"]: _html(result, figs, provenance, preflight, mb, _views_html(views)),
    }
