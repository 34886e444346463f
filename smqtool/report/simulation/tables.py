"""Tables of a simulation run: the outcome at a glance, the metrics with units, the multibody effects.

One source for the HTML report (:mod:`smqtool.report.simulation.outputs`) and the
terminal (``smqtool simulate`` / ``run``): every figure is shown with its unit
and 3-4 significant digits (:func:`sig`). The outcome comes from
:func:`smqtool.simulation.result.outcome`; this module only gives it a colour:
green (completed), amber (completed with warnings), red (diverged or stopped).
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Any

from rich.markup import escape
from rich.table import Table

from smqtool.simulation.result import Metrics, Outcome, outcome, run_warnings

__all__ = [
    "OUTCOME_STYLE",
    "TableSection",
    "html_table",
    "metric_rows",
    "metrics_table",
    "multibody_section",
    "outcome_markup",
    "quadrotor_section",
    "sig",
]


@dataclass(frozen=True)
class Style:
    """How an outcome is coloured: a rich style, an HTML colour and CSS class."""

    rich: str
    html: str
    css: str


#: Colours of the outcomes (green / amber / red).
OUTCOME_STYLE: dict[Outcome, Style] = {
    Outcome.COMPLETED: Style("bold green", "#1b7a1e", "ok"),
    Outcome.WARNINGS: Style("bold dark_orange", "#b35c00", "warn"),
    Outcome.DIVERGED: Style("bold red", "#b00020", "bad"),
    Outcome.STOPPED: Style("bold red", "#b00020", "bad"),
}


@dataclass(frozen=True)
class TableSection:
    """A titled table of text cells (units in the column headers), with an optional note below it."""

    title: str
    columns: tuple[str, ...]
    rows: tuple[tuple[str, ...], ...]
    note: str = ""


def sig(x: float | int | None, digits: int = 4) -> str:
    """``x`` with ``digits`` significant digits (ints as they are; None or NaN as ``n/a``; ``inf``)."""
    if x is None:
        return "n/a"
    if isinstance(x, bool):
        return "yes" if x else "no"
    if isinstance(x, int):
        return str(x)
    x = float(x)
    if math.isnan(x):
        return "n/a"
    if math.isinf(x):
        return "inf" if x > 0 else "-inf"
    if x == 0:
        return "0"
    text = f"{x:.{digits}g}"
    return text.replace("e+0", "e").replace("e-0", "e-").replace("e+", "e")


def _pair(a: float | None, b: float | None, scale: float = 1.0) -> str:
    return " / ".join(sig(None if v is None else scale * v) for v in (a, b))


def metric_rows(
    m: Metrics, names: Sequence[str] | None = None, compile_time_s: float = 0.0
) -> list[tuple[str, str, str]]:
    """(metric, value, unit) rows of a run, in print order (per-quadrotor figures: :func:`quadrotor_section`).

    ``compile_time_s`` [s]: numba's compile time during the run (``SimulationResult.compile_time_s``);
    when positive, a row of its own after the wall time and the real-time factor, which leave it out.
    """
    w = outcome(m, tuple(names) if names is not None else None)[1]
    pointing = " (pointing)" if m.attitude_kind.startswith("pointing") else ""
    rows = [
        ("outcome", w, ""),
        ("simulated time", sig(m.simulated_s), "s"),
        ("control steps", str(m.control_steps), "-"),
        ("control / simulation rate", f"{sig(m.control_rate_hz)} / {sig(m.sim_rate_hz)}", "Hz"),
        ("position error RMS / max", _pair(m.position_rms_m, m.position_max_m, 100.0), "cm"),
        (f"attitude error RMS / max{pointing}", _pair(m.attitude_rms_deg, m.attitude_max_deg), "deg"),
    ]
    if m.roll_rms_deg is not None:
        rows.append(("roll about the bar RMS / max", _pair(m.roll_rms_deg, m.roll_max_deg), "deg"))
    rows += _fault_rows(m)
    rows += [
        ("infeasible commands", str(m.infeasible_steps), "steps"),
        ("saturated allocations", str(m.saturated_steps), "steps"),
        ("wall time", sig(m.wall_time_s), "s"),
        ("real-time factor", sig(m.real_time_factor), "-"),
    ]
    if compile_time_s > 0:  # the first run after an install: say the wall time leaves the compilation out
        rows[-2] = ("wall time, without compiling", rows[-2][1], rows[-2][2])
        rows.append(("compile time (first run only)", sig(compile_time_s), "s"))
    return rows


def _fault_rows(m: Metrics) -> list[tuple[str, str, str]]:
    """The rows of a run with ``faults``: each failure, then what the run did after the first (none without)."""
    f = m.faults
    if f is None:
        return []
    rows = []
    for e in f["events"]:
        mode = e["mode"] + (f" (x {e['thrust_scale']:g})" if e["thrust_scale"] is not None else "")
        det = "never detected" if e["detected_at_s"] is None else f"detected at {e['detected_at_s']:.4g} s"
        acts = "after the run" if e["acts_at_s"] is None else f"at {e['acts_at_s']:.4g} s"
        who = e["id"] if e["id"] == e["quadrotor"] else f"{e['id']} ({e['quadrotor']})"
        rows.append((f"failure of {who}", f"{mode} {acts}, {det}", ""))
    peak_x, peak_a = f["peak_position_error_m"], f["peak_attitude_error_deg"]
    if peak_x is not None and peak_a is not None:
        rows.append(("peak error after the failure", f"{sig(100 * peak_x)} cm / {sig(peak_a)} deg", "cm / deg"))
    said = f["reason"] if f["reason"].startswith(f["recovery"]) else f"{f['recovery']}: {f['reason']}"
    rows.append(("after the failure", said, ""))
    return rows


def quadrotor_section(m: Metrics, names: Sequence[str]) -> TableSection:
    """Per quadrotor: peak thrust use, peak tilt against the joint range, time on the stop."""
    stop_s = run_warnings(m)["joint_stop_s"]
    rows = tuple(
        (nm, sig(100 * m.peak_thrust_use[i]), sig(m.peak_tilt_deg[i]), sig(m.joint_range_deg[i]), sig(stop_s[i]))
        for i, nm in enumerate(names)
    )
    return TableSection(
        "Per quadrotor",
        ("quadrotor", "peak thrust use [%]", "peak tilt [deg]", "joint range [deg]", "time on the stop [s]"),
        rows,
    )


#: What the reduced-model plants leave out (the multibody section's note).
RIGID_NOTE = (
    "The rigid and quadrotors plants integrate the reduced model, Eq. (4): joints at the quadrotor CoMs, "
    "frictionless, and the cone only limits the commanded thrust direction. They cannot show torque passed "
    "through a joint stop to the frame, the sideways swing of a joint offset from the CoM, or joint friction; "
    "only this multibody plant does."
)


def multibody_section(m: Metrics, names: Sequence[str]) -> TableSection | None:
    """Per joint: time on the stop, peak stop torque, peak tilt against the cone (plants with stop torques).

    Returns
    -------
    TableSection or None
        None for plants that model no stop torque (``rigid``, ``quadrotors``).
    """
    if m.joint_time_on_stop_s is None or m.joint_peak_stop_torque_Nm is None:
        return None
    rows = tuple(
        (
            nm,
            sig(m.joint_time_on_stop_s[i]),
            sig(m.joint_peak_stop_torque_Nm[i]),
            sig(m.peak_tilt_deg[i]),
            sig(m.joint_range_deg[i]),
            sig(m.joint_range_deg[i] - m.peak_tilt_deg[i], 3),
        )
        for i, nm in enumerate(names)
    )
    cols = ("joint", "time on the stop [s]", "peak stop torque [N m]", "peak tilt [deg]", "cone half-angle [deg]",
            "margin to the cone [deg] (< 0: beyond it)")  # fmt: skip
    return TableSection("Multibody effects", cols, rows, RIGID_NOTE)


def fault_section(m: Metrics) -> TableSection | None:
    """The scenario's failures (when each acted and was detected) and what the run did after them.

    Returns
    -------
    TableSection or None
        None for a run without ``faults``.
    """
    f = m.faults
    if f is None:
        return None

    def when(v: float | None) -> str:
        return "never" if v is None else f"{v:.4g}"

    def who(e: dict[str, Any]) -> str:
        return e["id"] if e["id"] == e["quadrotor"] else f"{e['id']} ({e['quadrotor']})"

    def mode(e: dict[str, Any]) -> str:
        return e["mode"] + ("" if e["thrust_scale"] is None else f" x {e['thrust_scale']}")

    rows = tuple((who(e), mode(e), when(e["acts_at_s"]), when(e["detected_at_s"])) for e in f["events"])
    peak_x, peak_a, back = f["peak_position_error_m"], f["peak_attitude_error_deg"], f["recovery_time_s"]
    note = (
        f"After the first failure: {f['recovery']} ({f['reason']}); peak position error "
        f"{'n/a' if peak_x is None else sig(peak_x)} m, peak attitude error {'n/a' if peak_a is None else sig(peak_a)}"
        f" deg; back within {100 * f['band_m']:g} cm after {'n/a' if back is None else sig(back)} s. Lost: diverged, or"
        f" more than {f['lost_m']:g} m from the reference after a failure (the run ends there)."
    )
    return TableSection("Quadrotor failures", ("quadrotor", "mode", "acts at [s]", "detected at [s]"), rows, note)


def html_table(sec: TableSection, level: int = 3) -> str:
    """A :class:`TableSection` as an HTML heading, table and note."""
    esc = html.escape
    head = "".join(f"<th>{esc(c)}</th>" for c in sec.columns)
    body = "".join("<tr>" + "".join(f"<td>{esc(c)}</td>" for c in row) + "</tr>" for row in sec.rows)
    note = f'<p class="note">{esc(sec.note)}</p>' if sec.note else ""
    return f"<h{level}>{esc(sec.title)}</h{level}><table><tr>{head}</tr>{body}</table>{note}"


def outcome_markup(m: Metrics, names: Sequence[str] | None = None) -> str:
    """The outcome sentence in its colour, as rich markup (for the terminal)."""
    oc, reason = outcome(m, tuple(names) if names is not None else None)
    style = OUTCOME_STYLE[oc].rich
    return f"[{style}]{escape(reason)}[/{style}]"


def metrics_table(m: Metrics, names: Sequence[str] | None = None, compile_time_s: float = 0.0) -> list[Table]:
    """The terminal tables of a run: metrics with units (outcome coloured), then per quadrotor (:func:`metric_rows`)."""
    t = Table(title=f"{escape(m.design)} on {escape(m.task)} ({escape(m.scenario)}, {escape(m.plant)} plant)",
              title_justify="left")  # fmt: skip
    t.add_column("metric")
    t.add_column("value", justify="right")
    t.add_column("unit")
    for label, value, unit in metric_rows(m, names, compile_time_s):
        cell = outcome_markup(m, names) if label == "outcome" else escape(value)
        t.add_row(escape(label), cell, escape(unit))
    labels = list(names) if names is not None else [f"q{i + 1}" for i in range(len(m.peak_thrust_use))]
    tables = [t]
    for sec in (quadrotor_section(m, labels), multibody_section(m, labels)):
        if sec is None:
            continue
        q = Table(title=escape(sec.title), title_justify="left")
        for k, c in enumerate(sec.columns):
            q.add_column(escape(c), justify="left" if k == 0 else "right")
        for row in sec.rows:
            q.add_row(*(escape(c) for c in row))
        tables.append(q)
    return tables
