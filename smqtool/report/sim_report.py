"""Outputs of ``smqtool simulate``: a self-contained HTML report, metrics.json, timeseries.csv.

The HTML embeds every figure as a base64 PNG, so it reads offline and can be
mailed as one file. This module only presents: the figures are functions of the
data returning a matplotlib ``Figure`` (object API with the Agg canvas, no
pyplot, no global backend), the wrench-orbit figure takes feasible sets the
caller computed (:func:`smqtool.wrenchset.force_moment_sets.feasible_sets`), and
:func:`simulation_files` returns the files' contents; the caller writes them
(atomically: :func:`smqtool._atomic.write_folder_atomic`).
"""

from __future__ import annotations

import base64
import html

import numpy as np
from matplotlib.figure import Figure

from smqtool.design.tables import matrix_csv_text
from smqtool.model.platform import Platform
from smqtool.report.feasible_plot import plot_feasible_sets
from smqtool.report.figure_io import figure_png
from smqtool.report.serialize import dumps, nonfinite_as_json
from smqtool.simulation.result import Metrics, SimulationResult, TimeSeries
from smqtool.wrenchset.force_moment_sets import FeasibleSets
from smqtool.wrenchset.wrench_file import WrenchSamples

__all__ = [
    "FILES",
    "actuator_figure",
    "lyapunov_figure",
    "metrics_json",
    "simulation_files",
    "timeseries_header",
    "tracking_figure",
    "wrench_orbit_figure",
]

#: The files :func:`simulation_files` returns, by role.
FILES = {"metrics": "metrics.json", "timeseries": "timeseries.csv", "report": "report.html"}


def _png(fig: Figure, dpi: int = 90) -> str:
    return base64.b64encode(figure_png(fig, dpi=dpi)).decode("ascii")


def tracking_figure(s: TimeSeries) -> Figure:
    """Tracked point and attitude vs desired, position and attitude errors over time (11 x 6 inches)."""
    fig = Figure(figsize=(11, 6))
    axs = fig.subplots(2, 2, sharex=True)
    for k, lab in enumerate("NED"):
        axs[0, 0].plot(s.t, s.x[:, k], label=f"{lab}")
        axs[0, 0].plot(s.t, s.x_d[:, k], "k--", lw=0.8)
    axs[0, 0].set_ylabel("tracked point [m] (dashed: desired)")
    axs[0, 0].legend(fontsize=8)
    for k, lab in enumerate(("yaw", "pitch", "roll")):
        axs[0, 1].plot(s.t, np.degrees(s.ypr[:, k]), label=lab)
        axs[0, 1].plot(s.t, np.degrees(s.ypr_d[:, k]), "k--", lw=0.8)
    axs[0, 1].set_ylabel("attitude [deg] (dashed: desired)")
    axs[0, 1].legend(fontsize=8)
    axs[1, 0].plot(s.t, 100 * np.linalg.norm(s.e_x, axis=1))
    axs[1, 0].set_ylabel("|position error| [cm]")
    axs[1, 1].plot(s.t, np.degrees(s.e_att), label="attitude / pointing error")
    if np.any(s.roll):
        axs[1, 1].plot(s.t, np.degrees(s.roll), label="roll about the bar (unactuated)")
    axs[1, 1].set_ylabel("[deg]")
    axs[1, 1].legend(fontsize=8)
    for ax in axs[1]:
        ax.set_xlabel("t [s]")
    for ax in axs.flat:
        ax.grid(alpha=0.3)
    fig.tight_layout()
    return fig


def actuator_figure(s: TimeSeries, platform: Platform, names: tuple[str, ...]) -> Figure:
    """Per-quadrotor thrust |Lambda_i| [N] vs limit and tilt [deg] vs joint range (11 x 3.6 inches)."""
    fig = Figure(figsize=(11, 3.6))
    axs = fig.subplots(1, 2, sharex=True)
    for i, nm in enumerate(names):
        axs[0].plot(s.t, s.thrust_use[:, i] * platform.max_thrust[i], label=nm)
        axs[1].plot(s.t, np.degrees(s.tilt[:, i]), label=nm)
    axs[0].axhline(float(platform.max_thrust.min()), color="r", ls="--", lw=1, label="limit")
    axs[1].axhline(float(np.degrees(platform.joint_range.min())), color="r", ls="--", lw=1, label="joint range")
    axs[0].set_ylabel("thrust |Lambda_i| [N]")
    axs[1].set_ylabel("tilt from joint axis [deg]")
    for ax in axs:
        ax.set_xlabel("t [s]")
        ax.grid(alpha=0.3)
        ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def lyapunov_figure(s: TimeSeries) -> Figure:
    """Lyapunov function V [J] and the theorem's dissipation k_v |e|^2 [W], log scale (11 x 3.2 inches)."""
    fig = Figure(figsize=(11, 3.2))
    ax = fig.subplots()
    ax.semilogy(s.t, np.maximum(s.V, 1e-16), label="V (measured state)")
    ax.semilogy(s.t, np.maximum(s.dissipation, 1e-16), label="k_v |e|^2 = -dV/dt (theory)", alpha=0.7)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[J], [W]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def wrench_orbit_figure(result: SimulationResult, sets: FeasibleSets) -> Figure:
    """The commanded wrench orbit over the feasible sets (Fig. 4 style), at most ~400 samples.

    Parameters
    ----------
    result : SimulationResult
        Its ``series.U_cmd``, shape (m, 6), F_O at x_c [N, N m], and ``series.infeasible``.
    sets : FeasibleSets
        The design's feasible sets, computed by the caller.
    """
    s = result.series
    stride = max(1, s.t.size // 400)
    samples = WrenchSamples(t=s.t[::stride], U=s.U_cmd[::stride], source="simulation")
    return plot_feasible_sets(sets, wrenches=samples, inside=~s.infeasible[::stride])


def timeseries_header(names: tuple[str, ...]) -> list[str]:
    """Columns of ``timeseries.csv`` (units in brackets)."""
    cols = ["t_s"]
    cols += [f"x_{a}_m" for a in "NED"] + [f"xd_{a}_m" for a in "NED"]
    cols += [f"{a}_deg" for a in ("yaw", "pitch", "roll")] + [f"{a}_d_deg" for a in ("yaw", "pitch", "roll")]
    cols += ["pos_err_m", "att_err_deg", "bar_roll_deg", "V_J", "dissipation_W"]
    cols += [f"Ucmd_{c}" for c in ("fN_N", "fE_N", "fD_N", "tN_Nm", "tE_Nm", "tD_Nm")]
    for nm in names:
        cols += [f"{nm}_L{a}_N" for a in "NED"] + [f"{nm}_thrust_use", f"{nm}_tilt_deg"]
    cols += ["infeasible", "saturated"]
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
    return matrix_csv_text(",".join(timeseries_header(names)), np.hstack(cols), fmt="%.9g")


_CSS = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222} "
    "td{padding:2px 10px;border-bottom:1px solid #ddd;font-size:13px} img{max-width:100%} "
    ".ok{color:#176b1a;font-weight:bold} .bad{color:#b00020;font-weight:bold} pre{background:#f5f5f5;padding:8px}"
)


def metrics_json(m: Metrics) -> str:
    """The text of ``metrics.json`` (and of ``simulate --json``): undefined figures as null, never NaN."""
    return dumps(nonfinite_as_json(m.to_dict())) + "\n"


def _html(result: SimulationResult, figs: list[tuple[str, str]]) -> str:
    m = result.metrics
    d = nonfinite_as_json(m.to_dict())
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{html.escape(v if isinstance(v, str) else dumps(v, indent=None))}</td></tr>"
        for k, v in d.items()
        if k != "settings"
    )
    settings = html.escape(dumps(d["settings"], indent=2))
    status = m.reason or d["status"]
    banner = f'<p class="{"ok" if m.completed else "bad"}">Status: {html.escape(status)}</p>'
    body = "".join(
        f'<h2>{html.escape(t)}</h2><img alt="{html.escape(t)}" src="data:image/png;base64,{b}"/>' for t, b in figs
    )
    title = f"{html.escape(m.design)} on {html.escape(m.task)}"
    return f"""<!DOCTYPE html>
<html lang="en"><head><meta charset="utf-8"><title>smqtool simulation: {title}</title>
<style>{_CSS}</style>
</head><body>
<h1>Simulation report: {title}</h1>
<p>Scenario <b>{html.escape(m.scenario)}</b>, plant <b>{html.escape(m.plant)}</b>,
controller {html.escape(m.controller)}; {m.simulated_s:.2f} s simulated in {m.wall_time_s:.2f} s
(real-time factor {m.real_time_factor:.1f}).</p>
{banner}
<h2>Metrics</h2><table>{rows}</table>
<h2>Settings that produced them</h2><pre>{settings}</pre>
{body}
<p style="font-size:11px;color:#666">Generated by smqtool. Position errors are of the tracked point (true state);
V is evaluated on the controller's measured state.</p>
</body></html>
"""


def simulation_files(result: SimulationResult, platform: Platform, sets: FeasibleSets | None = None) -> dict[str, str]:
    """The contents of ``metrics.json``, ``timeseries.csv`` and ``report.html`` (keys: :data:`FILES` values).

    Parameters
    ----------
    result : SimulationResult
    platform : Platform
        The design (thrust limits and joint ranges for the actuator figure).
    sets : FeasibleSets, optional
        The design's feasible sets; when given, the report includes the commanded
        wrench orbit over them (:func:`wrench_orbit_figure`).

    Returns
    -------
    dict of str to str
        File name -> text, in the order they should be written.
    """
    with np.errstate(over="ignore", invalid="ignore"):  # a diverged run's last samples may be huge or non-finite
        return _files(result, platform, sets)


def _files(result: SimulationResult, platform: Platform, sets: FeasibleSets | None) -> dict[str, str]:
    s = result.series
    figs = [
        ("Pose tracking and errors", _png(tracking_figure(s))),
        (
            "Per-quadrotor thrust vs limit and tilt vs joint range",
            _png(actuator_figure(s, platform, result.quadrotor_names)),
        ),
        ("Lyapunov function", _png(lyapunov_figure(s))),
    ]
    if sets is not None:
        title = "Commanded wrench over the feasible sets (x: infeasible, policy applied)"
        figs.append((title, _png(wrench_orbit_figure(result, sets), dpi=70)))
    return {
        FILES["metrics"]: metrics_json(result.metrics),
        FILES["timeseries"]: _timeseries_csv(s, result.quadrotor_names),
        FILES["report"]: _html(result, figs),
    }
