"""Outputs of ``smqtool simulate``: a self-contained HTML report, metrics.json, timeseries.csv.

The HTML embeds every figure as a base64 PNG, so it reads offline and can be
mailed as one file. Every file is written atomically (temporary file, then
rename), so an interrupted run leaves no partial output.
"""

from __future__ import annotations

import base64
import html
import io
import json
import os
from pathlib import Path

os.environ.setdefault("MPLBACKEND", "Agg")

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
from matplotlib.figure import Figure  # noqa: E402

from smqtool._atomic import write_text_atomic  # noqa: E402
from smqtool.model.platform import Platform  # noqa: E402
from smqtool.simulation.result import SimulationResult, TimeSeries  # noqa: E402

__all__ = ["timeseries_header", "write_simulation_outputs"]


def _png(fig: Figure) -> str:
    buf = io.BytesIO()
    fig.savefig(buf, format="png", dpi=90)
    plt.close(fig)
    return base64.b64encode(buf.getvalue()).decode("ascii")


def _fig_tracking(s: TimeSeries) -> Figure:
    fig, axs = plt.subplots(2, 2, figsize=(11, 6), sharex=True)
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


def _fig_actuators(s: TimeSeries, platform: Platform, names: tuple[str, ...]) -> Figure:
    fig, axs = plt.subplots(1, 2, figsize=(11, 3.6), sharex=True)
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


def _fig_lyapunov(s: TimeSeries) -> Figure:
    fig, ax = plt.subplots(figsize=(11, 3.2))
    ax.semilogy(s.t, np.maximum(s.V, 1e-16), label="V (measured state)")
    ax.semilogy(s.t, np.maximum(s.dissipation, 1e-16), label="k_v |e|^2 = -dV/dt (theory)", alpha=0.7)
    ax.set_xlabel("t [s]")
    ax.set_ylabel("[J], [W]")
    ax.grid(alpha=0.3, which="both")
    ax.legend(fontsize=8)
    fig.tight_layout()
    return fig


def _fig_wrench_sets(result: SimulationResult, platform: Platform) -> str | None:
    """The commanded wrench orbit over the feasible sets (Fig. 4 style), as base64 PNG."""
    from smqtool.report.feasible_plot import plot_feasible_sets
    from smqtool.wrenchset.feasible_sets import feasible_sets
    from smqtool.wrenchset.wrench_file import WrenchSamples

    s = result.series
    sets = feasible_sets(platform)
    stride = max(1, s.t.size // 400)
    samples = WrenchSamples(t=s.t[::stride], U=s.U_cmd[::stride], source="simulation")
    with _TmpPng() as tmp:
        plot_feasible_sets(sets, tmp, wrenches=samples, inside=~s.infeasible[::stride], dpi=70)
        return base64.b64encode(tmp.read_bytes()).decode("ascii")


class _TmpPng:
    """A temporary PNG path, removed on exit."""

    def __enter__(self) -> Path:
        import tempfile

        fd, name = tempfile.mkstemp(suffix=".png")
        os.close(fd)
        self.path = Path(name)
        return self.path

    def __exit__(self, *exc: object) -> None:
        self.path.unlink(missing_ok=True)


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
    data = np.hstack(cols)
    buf = io.StringIO()
    buf.write(",".join(timeseries_header(names)) + "\n")
    np.savetxt(buf, data, delimiter=",", fmt="%.9g")
    return buf.getvalue()


_CSS = (
    "body{font-family:sans-serif;max-width:1100px;margin:2em auto;color:#222} "
    "td{padding:2px 10px;border-bottom:1px solid #ddd;font-size:13px} img{max-width:100%} "
    ".ok{color:#176b1a;font-weight:bold} .bad{color:#b00020;font-weight:bold} pre{background:#f5f5f5;padding:8px}"
)


def _html(result: SimulationResult, figs: list[tuple[str, str]]) -> str:
    m = result.metrics
    d = m.to_dict()
    rows = "".join(
        f"<tr><td>{html.escape(k)}</td><td>{html.escape(json.dumps(v) if not isinstance(v, str) else v)}</td></tr>"
        for k, v in d.items()
        if k != "settings"
    )
    settings = html.escape(json.dumps(d["settings"], indent=2))
    ok = m.status == "completed"
    banner = f'<p class="{"ok" if ok else "bad"}">Status: {html.escape(m.status)}</p>'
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


def write_simulation_outputs(
    result: SimulationResult, platform: Platform, out_dir: str | Path, wrench_sets: bool = True
) -> dict[str, Path]:
    """Write ``report.html``, ``metrics.json`` and ``timeseries.csv`` into ``out_dir``.

    Parameters
    ----------
    result : SimulationResult
    platform : Platform
        The design (for limits and the feasible sets).
    out_dir : path
    wrench_sets : bool
        Include the wrench orbit over the feasible sets (costs ~1 s).

    Returns
    -------
    dict of str to Path
        ``{"report": ..., "metrics": ..., "timeseries": ...}``.
    """
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    s = result.series
    figs = [
        ("Pose tracking and errors", _png(_fig_tracking(s))),
        (
            "Per-quadrotor thrust vs limit and tilt vs joint range",
            _png(_fig_actuators(s, platform, result.quadrotor_names)),
        ),
        ("Lyapunov function", _png(_fig_lyapunov(s))),
    ]
    if wrench_sets:
        sets_png = _fig_wrench_sets(result, platform)
        if sets_png is not None:
            figs.append(("Commanded wrench over the feasible sets (x: infeasible, policy applied)", sets_png))
    paths = {
        "metrics": write_text_atomic(out / "metrics.json", json.dumps(result.metrics.to_dict(), indent=2) + "\n"),
        "timeseries": write_text_atomic(out / "timeseries.csv", _timeseries_csv(s, result.quadrotor_names)),
        "report": write_text_atomic(out / "report.html", _html(result, figs)),
    }
    return paths
