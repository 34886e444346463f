"""Figures of a simulation run: pose tracking, actuators, Lyapunov function, joint stops, wrench orbit.

Each function takes the run's data and returns a matplotlib ``Figure`` (object
API with the Agg canvas, no pyplot, no global backend); the caller saves or
embeds it. Conventions, for legibility at the report's 90 dpi:

- one unit per axis; every axis label names its unit;
- long traces are decimated for display by bucket minimum and maximum
  (:func:`smqtool.report.simulation.display.envelope_index`), so no peak is lost;
- traces that may coincide (the quadrotors of a symmetric design, actual and
  desired) differ in line style, so that none hides another unseen;
- every infeasible and every saturated control step is marked (a tick on the
  time axis of the panels that show them), whatever the decimation;
- a fixed layout (no ``tight_layout`` pass: it costs a full extra draw).
"""

from __future__ import annotations

import numpy as np
from matplotlib.axes import Axes
from matplotlib.figure import Figure
from matplotlib.ticker import LogFormatter, NullFormatter
from numpy.typing import NDArray

from smqtool.model.platform import Platform
from smqtool.report.feasible_plot import plot_feasible_sets
from smqtool.report.simulation.display import envelope_index, sample_index, trace_style
from smqtool.simulation.result import SimulationResult, TimeSeries
from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
from smqtool.wrenchset.wrench_file import WrenchSamples

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = [
    "ORBIT_POINTS",
    "actuator_figure",
    "lyapunov_figure",
    "multibody_figure",
    "tracking_figure",
    "wrench_orbit_figure",
]

#: Wrench samples drawn in the orbit figure besides every infeasible or saturated one.
ORBIT_POINTS = 400
_FLAG = {"infeasible": ("tab:red", 0.025), "saturated": ("tab:orange", 0.075)}


def _mark_flags(ax: Axes, s: TimeSeries) -> None:
    """A tick on the time axis at every infeasible (red) and saturated (orange) control step."""
    for name, mask in (("infeasible", s.infeasible), ("saturated", s.saturated)):
        k = int(mask.sum())
        if k:
            color, y = _FLAG[name]
            ax.plot(s.t[mask], np.full(k, y), "|", color=color, ms=7, mew=1.0,
                    transform=ax.get_xaxis_transform(), label=f"{name} step ({k})")  # fmt: skip


def _trace(ax: Axes, t: FloatArray, y: FloatArray, *args: str, **kw: object) -> None:
    """Plot y(t), shape (m,), decimated for display (:func:`envelope_index`: each bucket's min and max kept)."""
    k = envelope_index(y)
    ax.plot(t[k], y[k], *args, **kw)  # type: ignore[arg-type]


def _legend_above(ax: Axes) -> None:
    """The legend in one row above the panel: it never hides a trace (and needs no "best" placement search)."""
    n = len(ax.get_legend_handles_labels()[1])
    ax.legend(fontsize=8, ncol=max(1, n), loc="lower left", bbox_to_anchor=(0.0, 1.0), frameon=False,
              borderaxespad=0.1, handlelength=2.5, columnspacing=1.2)  # fmt: skip


def _fault_marks(s: TimeSeries, names: tuple[str, ...] | None) -> list[tuple[float, str, str, str]]:
    """(t [s], label, colour, line style) of every quadrotor's failure and detection (scenario ``faults``)."""
    marks: list[tuple[float, str, str, str]] = []
    for flags, what, color, ls in ((s.failed, "fails", "tab:red", "--"), (s.detected, "detected", "tab:green", ":")):
        if flags is None:
            continue
        for i in range(flags.shape[1]):
            if flags[:, i].any():
                k = int(np.argmax(flags[:, i]))
                named = names is not None and i < len(names) and names[i] != f"q{i + 1}"
                who = f"q{i + 1} ({names[i]})" if named and names is not None else f"q{i + 1}"
                marks.append((float(s.t[k]), f"{who} {what}", color, ls))
    return marks


def _finish(axs: list[Axes], xlabel: bool = True, s: TimeSeries | None = None,
            names: tuple[str, ...] | None = None) -> None:  # fmt: skip
    """Grid, ticks, the time label, and a vertical line at each failure and detection (with ``s``)."""
    marks = _fault_marks(s, names) if s is not None else []
    for ax in axs:
        for t, label, color, ls in marks:
            ax.axvline(t, color=color, ls=ls, lw=1.0, alpha=0.8)
            ax.text(t, 0.98, f" {label}", transform=ax.get_xaxis_transform(), rotation=90, va="top", ha="left",
                    fontsize=7, color=color)  # fmt: skip
        ax.grid(alpha=0.3)
        ax.tick_params(labelsize=8)
        if xlabel:
            ax.set_xlabel("t [s]", fontsize=9)


def tracking_figure(s: TimeSeries) -> Figure:
    """Tracked point and attitude vs desired (dashed), position and attitude errors over time (11 x 6 inches).

    Parameters
    ----------
    s : TimeSeries
        ``t`` [s], ``x``/``x_d`` F_W [m], ``ypr``/``ypr_d`` [rad], ``e_x`` [m], ``e_att``/``roll`` [rad].
    """
    fig = Figure(figsize=(11, 6))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.09, top=0.93, wspace=0.18, hspace=0.2)
    axs = fig.subplots(2, 2, sharex=True)
    att, att_d = np.degrees(s.ypr), np.degrees(s.ypr_d)
    for j, (pos, ang) in enumerate(zip("NED", ("yaw", "pitch", "roll"), strict=True)):
        _trace(axs[0, 0], s.t, s.x[:, j], color=f"C{j}", lw=1.6, label=pos)
        _trace(axs[0, 1], s.t, att[:, j], color=f"C{j}", lw=1.6, label=ang)
    for j in range(3):  # desired on top, dashed: an exact track shows as a dashed line over a solid one
        _trace(axs[0, 0], s.t, s.x_d[:, j], "k--", lw=0.8, label="desired" if j == 0 else None)
        _trace(axs[0, 1], s.t, att_d[:, j], "k--", lw=0.8, label="desired" if j == 0 else None)
    axs[0, 0].set_ylabel("tracked point, F_W [m]", fontsize=9)
    axs[0, 1].set_ylabel("attitude, ZYX [deg]", fontsize=9)
    _trace(axs[1, 0], s.t, 100 * np.linalg.norm(s.e_x, axis=1), color="C0", lw=1.2, label="|position error|")
    axs[1, 0].set_ylabel("|position error| [cm]", fontsize=9)
    _trace(axs[1, 1], s.t, np.degrees(s.e_att), color="C0", lw=1.2, label="attitude / pointing error")
    if np.any(s.roll):
        _trace(axs[1, 1], s.t, np.degrees(s.roll), color="C3", ls="--", lw=1.2, label="roll about the bar (unactuated)")
    axs[1, 1].set_ylabel("attitude error [deg]", fontsize=9)
    for ax in (axs[1, 0], axs[1, 1]):
        _mark_flags(ax, s)
    for ax in axs.flat:
        _legend_above(ax)
    _finish(list(axs[0]), xlabel=False, s=s)
    _finish(list(axs[1]), s=s)
    return fig


def actuator_figure(s: TimeSeries, platform: Platform, names: tuple[str, ...]) -> Figure:
    """Per-quadrotor thrust |Lambda_i| [N] vs limit and tilt [deg] vs joint range (11 x 3.6 inches).

    Quadrotors differ in colour and line style (those of a symmetric design overlap
    as visibly dashed lines); infeasible and saturated steps are ticked on the time axis.
    """
    fig = Figure(figsize=(11, 3.6))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.14, top=0.88, wspace=0.18)
    axs = fig.subplots(1, 2, sharex=True)
    thrust = s.thrust_use * platform.max_thrust
    tilt = np.degrees(s.tilt)
    for ax, y in ((axs[0], thrust), (axs[1], tilt)):
        for i, nm in enumerate(names):
            _trace(ax, s.t, y[:, i], label=nm, **trace_style(i))
        _mark_flags(ax, s)
    axs[0].axhline(float(platform.max_thrust.min()), color="r", ls="--", lw=1, label="limit lambda_bar")
    axs[1].axhline(float(np.degrees(platform.joint_range.min())), color="r", ls="--", lw=1, label="joint range phi")
    axs[0].set_ylabel("thrust |Lambda_i| [N]", fontsize=9)
    axs[1].set_ylabel("tilt from the joint axis [deg]", fontsize=9)
    for ax in axs:
        _legend_above(ax)
    _finish(list(axs), s=s, names=names)
    return fig


def lyapunov_figure(s: TimeSeries) -> Figure:
    """Lyapunov function V [J] and the theorem's dissipation k_v |e|^2 [W], log scale, one unit each (11 x 3.2).

    Parameters
    ----------
    s : TimeSeries
        ``V`` [J] (measured state) and ``dissipation`` [W] over ``t`` [s].
    """
    fig = Figure(figsize=(11, 3.2))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.15, top=0.88, wspace=0.18)
    axs = fig.subplots(1, 2, sharex=True)
    for ax, y, lab, unit in (
        (axs[0], s.V, "V (measured state)", "V [J]"),
        (axs[1], s.dissipation, "k_v |e|^2 = -dV/dt (theory)", "k_v |e|^2 [W]"),
    ):
        _trace(ax, s.t, np.maximum(y, 1e-16), color="C0", lw=1.2, label=lab)
        ax.set_yscale("log")
        ax.yaxis.set_major_formatter(LogFormatter(labelOnlyBase=True))  # "1e-05": plain text, no mathtext parse
        ax.yaxis.set_minor_formatter(NullFormatter())
        ax.set_ylabel(unit, fontsize=9)
        _legend_above(ax)
        ax.grid(alpha=0.3, which="both")
    _finish(list(axs), s=s)
    return fig


def multibody_figure(s: TimeSeries, platform: Platform, names: tuple[str, ...]) -> Figure:
    """Joint stops (plants with stop torques): stop torque [N m] and when each joint is on its stop (11 x 3.6).

    Parameters
    ----------
    s : TimeSeries
        With ``stop_torque`` (m, n) [N m] and ``on_stop`` (m, n) bool (not None).
    """
    if s.stop_torque is None or s.on_stop is None:
        raise ValueError("multibody_figure needs a time series with stop torques (the mujoco plant)")
    fig = Figure(figsize=(11, 3.6))
    fig.subplots_adjust(left=0.07, right=0.99, bottom=0.14, top=0.88, wspace=0.18)
    axs = fig.subplots(1, 2, sharex=True)
    for i, nm in enumerate(names):
        _trace(axs[0], s.t, s.stop_torque[:, i], label=nm, **trace_style(i))
        on = s.on_stop[:, i]
        axs[1].fill_between(s.t, i - 0.35, i + 0.35, where=on, step="mid", color=f"C{i % 10}", lw=0)
        axs[1].text(1.0, i + 0.37, f"{100 * on.mean():.3g}% of the time ", transform=axs[1].get_yaxis_transform(),
                    ha="right", va="bottom", fontsize=8)  # fmt: skip
    axs[0].set_ylim(bottom=0.0)
    _legend_above(axs[0])
    axs[0].set_ylabel("stop torque |tau_stop,i| [N m]", fontsize=9)
    axs[1].set_yticks(range(len(names)), list(names))
    axs[1].set_ylim(-0.6, len(names) - 0.1)
    axs[1].set_ylabel("joint", fontsize=9)
    axs[1].set_title("joint on its stop (filled)", fontsize=9, loc="left")
    _finish(list(axs), s=s, names=names)
    return fig


def wrench_orbit_figure(result: SimulationResult, sets: FeasibleSets) -> Figure:
    """The commanded wrench orbit over the feasible sets (Fig. 4 style), in 3-D and in the 2-D sections.

    About :data:`ORBIT_POINTS` evenly spaced samples, plus every infeasible and
    every saturated control step, whatever the run's length.

    Parameters
    ----------
    result : SimulationResult
        Its ``series.U_cmd``, shape (m, 6), F_O at x_c [N, N m], ``series.infeasible``, ``series.saturated``.
    sets : FeasibleSets
        The design's feasible sets, computed by the caller.
    """
    s = result.series
    idx = sample_index(s.t.size, ORBIT_POINTS, s.infeasible | s.saturated)
    samples = WrenchSamples(t=s.t[idx], U=s.U_cmd[idx], source="simulation")
    return plot_feasible_sets(sets, wrenches=samples, inside=~s.infeasible[idx], saturated=s.saturated[idx])
