"""Speed-profile figure of ``certify-trajectory --time-optimal``: s_dot vs s with the maximum velocity curve.

matplotlib object API (``Figure`` with the Agg canvas, never pyplot); the caller
saves it (:func:`smqtool.report.figure_io.save_figure`), or :func:`write_speed_profile` (110 dpi by default).
"""

from __future__ import annotations

from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from smqtool.trajectory.topp.reachability import X_CAP, ToppResult

if TYPE_CHECKING:
    from smqtool.trajectory.topp.run import TimeOptimalRun

__all__ = ["plot_speed_profile", "write_speed_profile"]

FloatArray = NDArray[np.float64]


def plot_speed_profile(result: ToppResult, title: str, uniform: tuple[FloatArray, FloatArray] | None = None) -> Figure:
    """The speed profile figure (8 x 6.5 inches).

    Top: s_dot(s) of the time-optimal profile [1/s], the maximum velocity curve
    (capped values, where the path does not bound the speed, drawn at the top
    of the axis) and the upper bound of the controllable sets. Bottom: the
    tracked point's speed |p'(s)| s_dot [m/s] over time.

    Parameters
    ----------
    result : ToppResult
    title : str
    uniform : (s, s_dot), optional
        The uniformly time-scaled task's s_dot(s) [1/s], shapes (k,), for reference.

    Returns
    -------
    Figure
    """
    fig = Figure(figsize=(8.0, 6.5))
    fig.subplots_adjust(left=0.09, right=0.98, bottom=0.08, top=0.95, hspace=0.3)  # fixed: no tight_layout pass
    ax, ax2 = fig.subplots(2, 1)
    top = float(np.nanmax(result.sdot)) * 1.6 + 1e-9
    mvc = result.mvc.copy()
    capped = mvc >= np.sqrt(X_CAP) * (1 - 1e-6)
    mvc[capped] = np.inf
    if np.any(np.isfinite(result.mvc)):
        ax.plot(result.s, np.minimum(mvc, top), color="0.5", lw=1.2, label="maximum velocity curve")
    ax.plot(
        result.s,
        np.sqrt(result.controllable[:, 1]),
        color="tab:orange",
        lw=0.9,
        ls="--",
        label="controllable set (upper)",
    )
    ax.plot(result.s, result.sdot, color="tab:blue", lw=1.8, label=f"time optimal ({result.duration:.3f} s)")
    if uniform is not None:
        ax.plot(uniform[0], uniform[1], color="tab:green", lw=1.0, ls=":", label="uniform time scaling")
    ax.set_ylim(0.0, top)
    ax.set_xlim(0.0, 1.0)
    ax.set_xlabel("path parameter s [-]")
    ax.set_ylabel("s_dot [1/s]")
    ax.set_title(title)
    ax.legend(loc="best", fontsize=8)
    ax.grid(alpha=0.3)
    speed = np.linalg.norm(result.dynamics.points.d1, axis=1) * result.sdot
    ax2.plot(result.t, speed, color="tab:blue", lw=1.5)
    ax2.set_xlabel("t [s]")
    ax2.set_ylabel("tracked point speed [m/s]")
    ax2.grid(alpha=0.3)
    return fig


def write_speed_profile(
    run: TimeOptimalRun, task: str, design: str, folder: Path, dpi: int | None = None
) -> dict[str, str]:
    """Save ``<task>-speed-profile.png`` of a time-optimal run into ``folder``; the run's files with it.

    Parameters
    ----------
    run : TimeOptimalRun
        :func:`smqtool.trajectory.topp.run.run_time_optimal` (which wrote the retimed task into ``folder``).
    task, design : str
        The task's and the design's names (the file name, the title).
    folder : Path
    dpi : int, optional
        Raster resolution [dots per inch] (default 110).

    Returns
    -------
    dict of str to str
        ``retimed_task`` and ``retimed_csv`` (the time-optimal task), ``time_optimal_task`` (the same YAML,
        under a name that ``--time-scale``'s own ``retimed_task`` does not replace) and ``speed_profile``.
        When the figure cannot be written, the run's files are removed before the error propagates.
    """
    from smqtool.report.figure_io import save_figure

    outputs = dict(run.outputs)
    outputs["time_optimal_task"] = run.outputs["retimed_task"]
    try:
        plot = folder / f"{task}-speed-profile.png"
        title = f"{task} on {design}: time-optimal speed profile"
        save_figure(plot_speed_profile(run.result, title, run.uniform_profile), plot, dpi=dpi or 110)
    except BaseException:
        for f in run.outputs.values():
            Path(f).unlink(missing_ok=True)
        raise
    outputs["speed_profile"] = str(plot)
    return outputs
