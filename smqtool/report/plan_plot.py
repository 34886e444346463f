"""What ``smqtool plan`` shows: its figure (the path with the waypoints and the corridor, the speed, thrust and
tilt use) and its terminal lines (:func:`plan_lines`).

matplotlib object API (``Figure`` with the Agg canvas, never pyplot); :func:`write_plan_plot` saves it
(:func:`smqtool.report.figure_io.save_figure`). The ``--json`` document is :mod:`smqtool.report.documents.plan`.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from matplotlib.figure import Figure
from matplotlib.patches import Circle, Polygon
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from smqtool.planning.result import PlanResult
from smqtool.planning.route import RouteSpec

FloatArray = NDArray[np.float64]

__all__ = ["plan_lines", "plot_plan", "write_plan_plot"]


def _corridor(ax: object, route: RouteSpec, cols: tuple[int, int]) -> None:
    """Each corridor region's projection on the plane of axes ``cols`` (0 = N, 1 = E, 2 = D), shaded."""
    for k, reg in enumerate(route.corridor):
        V = reg.vertices()[:, list(cols)]
        if V.shape[0] < 3:
            continue
        try:
            hull = V[ConvexHull(V).vertices]
        except QhullError:
            continue
        lab = "corridor" if k == 0 else None
        patch = Polygon(hull, closed=True, fc="tab:green", ec="tab:green", alpha=0.12, lw=0.8, label=lab)
        ax.add_patch(patch)  # type: ignore[attr-defined]


def plot_plan(result: PlanResult, route: RouteSpec) -> Figure:
    """The plan figure (11 x 8 inches).

    Top left: the path seen from above (east right, north up) with the waypoints, their tolerance
    circles and the corridor; top right: north vs down (altitude up). Bottom left: the tracked
    point's speed [m/s] over time, waypoint passes marked. Bottom right: per quadrotor, thrust use
    |Lambda_i| / lambda_bar_i and tilt use tilt_i / phi_i over time (limit at 1).

    Parameters
    ----------
    result : PlanResult
    route : RouteSpec

    Returns
    -------
    Figure
    """
    task, cert = result.task, result.certification
    t = np.linspace(task.start, task.start + task.duration, 2000)
    k = task.kinematics(t)
    fig = Figure(figsize=(11.0, 8.0))
    fig.subplots_adjust(left=0.07, right=0.98, bottom=0.07, top=0.92, hspace=0.3, wspace=0.22)
    (top, side), (spd, use) = fig.subplots(2, 2)
    W, tol = route.positions, route.tolerances
    views = ((top, (1, 0), ("east [m]", "north [m]"), 1.0), (side, (0, 2), ("north [m]", "up [m]"), -1.0))
    for ax, (cx, cy), (lx, ly), sy in views:
        _corridor(ax, route, (cx, cy))
        if sy < 0:  # altitude up: flip the D axis of the patches
            for p in ax.patches:
                xy = p.get_xy()
                xy[:, 1] *= -1
                p.set_xy(xy)
        ax.plot(k.position[:, cx], sy * k.position[:, cy], color="tab:blue", lw=1.5, label="planned path")
        ax.plot(W[:, cx], sy * W[:, cy], "k--", lw=0.7, label="straight legs")
        for w, d in zip(W, tol, strict=True):
            if d > 0:
                ax.add_patch(Circle((w[cx], sy * w[cy]), d, fc="none", ec="tab:red", lw=0.8))
        ax.plot(W[:, cx], sy * W[:, cy], "o", color="tab:red", ms=4, label="waypoints (tolerance circles)")
        ax.set_xlabel(lx)
        ax.set_ylabel(ly)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(alpha=0.3)
    top.legend(fontsize=7, loc="best")
    top.set_title("seen from above", fontsize=9)
    side.set_title("seen from the east", fontsize=9)
    spd.plot(t, np.linalg.norm(k.velocity, axis=1), color="tab:blue")
    for tp in result.passes.time[1:-1]:
        spd.axvline(tp, color="tab:red", lw=0.6, ls=":")
    spd.set_xlabel("t [s]")
    spd.set_ylabel("speed [m/s]")
    spd.set_title("speed (dotted: waypoint passes)", fontsize=9)
    spd.grid(alpha=0.3)
    names = [q.name for q in cert.peaks]
    a = cert.allocation
    for i, nm in enumerate(names):
        line = use.plot(cert.t, a.thrust_use[:, i], lw=1.0, label=f"{nm} thrust")[0]
        use.plot(cert.t, a.tilt_use[:, i], lw=1.0, ls="--", color=line.get_color(), label=f"{nm} tilt")
    use.axhline(1.0, color="k", lw=0.8)
    use.set_ylim(0.0, 1.1)
    use.set_xlabel("t [s]")
    use.set_ylabel("use of the limit")
    use.set_title("per quadrotor: thrust use (solid), tilt use (dashed)", fontsize=9)
    use.legend(fontsize=7, ncol=2, loc="lower right")
    use.grid(alpha=0.3)
    ratio = ""
    if result.baseline is not None:
        ratio = f", {result.duration / result.baseline:.3f}x the stop-at-every-waypoint baseline"
    fig.suptitle(f"{route.name} on {result.design}: {result.duration:.3f} s{ratio}", fontsize=11)
    return fig


def write_plan_plot(result: PlanResult, route: RouteSpec, folder: Path, dpi: int | None = None) -> Path:
    """Save :func:`plot_plan` as ``<route>-planned.png`` in ``folder`` (``dpi`` default 110); returns the path."""
    from smqtool.report.figure_io import save_figure

    return save_figure(plot_plan(result, route), folder / f"{route.name}-planned.png", dpi or 110)


def plan_lines(doc: Mapping[str, Any]) -> list[str]:
    """The terminal lines of a plan document (:func:`smqtool.report.documents.plan.plan_document`)."""
    verdict = "CERTIFIED" if doc["certified"] else "NOT CERTIFIED"
    base = doc["baseline_time_optimal_s"]
    vs = f"baseline {base:.3f} s (ratio {doc['ratio_to_baseline']:.3f})" if base is not None else "no baseline"
    lb = doc["lower_bound_s"]
    bound = f"; lower bound {lb:.3f} s" if lb is not None else ""
    c = doc["certification"]
    out = [
        f"{doc['route']} on {doc['design']}: {verdict}, {doc['duration_s']:.3f} s; {vs}{bound}",
        f"  solved in {doc['solve_time_s']:.2f} s ({doc['cpu_time_s']:.2f} s CPU), {doc['iterations']} candidate "
        f"paths, {doc['socp_solves']} SOCPs; path: {doc['path']}; repair: {doc['repair']['local_rounds']} local "
        f"rounds, alpha {doc['repair']['alpha']:.4g}",
        f"  certified at {c['samples']} samples and {c['dense_samples']} between them: "
        f"{c['infeasible_samples']} + {c['dense_infeasible']} infeasible, peak use {100 * c['worst_utilisation']:.1f}%",
    ]
    for k, w in enumerate(doc["waypoints"][1:-1], start=1):
        out.append(
            f"  points[{k}]: passed at {w['distance_m']:.3f} m, t = {w['time_s']:.3f} s, {w['speed_m_s']:.2f} m/s"
        )
    if doc["robust"] is not None:
        r = doc["robust"]
        out.append(f"  robust ({r['uncertainty']}, {r['vertices']} vertices): {r['verdict']}")
    for key, path in doc["outputs"].items():
        out.append(f"wrote {key}: {path}")
    return out
