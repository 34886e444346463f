"""What the commands print on a terminal: lines (rich markup, inputs escaped) and rich tables.

Each function builds the renderables of one command's human output from its result objects and
returns them in print order; the command prints them (``for r in lines: console.print(r)``):
``allocate`` (:func:`allocation_lines`), ``certify-trajectory`` (:func:`task_certificate_lines`: the
:func:`certification_lines`, :func:`time_optimal_lines` and :func:`robust_certificate_line`) and
``feasible-set compute`` (:func:`feasible_set_lines`), ``design sweep`` (:func:`sweep_lines`,
:func:`interrupted_sweep_message`) and ``design optimize`` (:func:`optimum_lines`). The ``--json``
documents are in :mod:`smqtool.report.documents`.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Mapping, Sequence
from typing import TYPE_CHECKING, Any

import numpy as np
from rich.markup import escape
from rich.table import Table

if TYPE_CHECKING:
    from pathlib import Path

    from rich.console import Console, RenderableType

    from smqtool.allocation.batch import BatchAllocation
    from smqtool.allocation.result import AllocationResult
    from smqtool.robust.certification import TaskCertificate
    from smqtool.studio.optimize import OptimizeOutcome
    from smqtool.studio.sweep import SweepOutcome
    from smqtool.trajectory.certify import Certification
    from smqtool.trajectory.time_scaling import TimeScaling
    from smqtool.trajectory.topp.run import TimeOptimalRun

__all__ = [
    "plain",
    "allocation_lines",
    "certification_lines",
    "feasible_plot_line",
    "feasible_set_lines",
    "interrupted_sweep_message",
    "optimum_lines",
    "robust_certificate_line",
    "sweep_lines",
    "task_certificate_lines",
    "time_optimal_lines",
]


def plain(text: str) -> str:
    """``text`` for a rich console: every non-printable character escaped (it stays one line), markup escaped."""
    return escape(
        "".join(c if c.isprintable() or c == " " else c.encode("unicode_escape").decode("ascii") for c in text)
    )


def _wvec(v: np.ndarray) -> str:
    """A wrench part (3,) as ``[a, b, c]`` with 4 decimals, or 4 significant digits when large (no overflow)."""
    return "[" + ", ".join(f"{x:.4f}" if abs(x) < 1e6 else f"{x:.4g}" for x in v.tolist()) + "]"


def allocation_lines(design: str, names: Sequence[str], res: AllocationResult, hover: bool) -> list[RenderableType]:
    """``allocate``: the wrench, the verdict and, when feasible, the thrust vectors and the active limits."""
    U = res.U
    what = "hover wrench G" if hover else "wrench"
    out: list[RenderableType] = [
        f"[bold]{plain(design)}[/bold]: {what} u_f = {_wvec(U[:3])} N, u_tau = {_wvec(U[3:])} N m (F_O at x_c)",
        f"{'FEASIBLE' if res.feasible else 'INFEASIBLE'} — solver {plain(res.solver)}: "
        f"{plain(res.status_text)}, {res.iterations} iterations",
    ]
    if not res.feasible:
        return out
    t = Table(title_justify="left")
    for col in ("quadrotor", "Lambda_i, F_O [N]", "thrust [N]", "% max", "tilt [deg]", "% range"):
        t.add_column(escape(col), justify="right")
    for i, q in enumerate(names):
        t.add_row(
            plain(q),
            " ".join(f"{v:+.3f}" for v in res.Lambda[i]),
            f"{res.thrust[i]:.4f}",
            f"{100 * res.thrust_use[i]:.1f}",
            f"{np.degrees(res.tilt[i]):.3f}",
            f"{100 * res.tilt_use[i]:.1f}",
        )
    out.append(t)
    out.append(f"cost 1/2|Lambda|^2 = {res.cost:.6g} N^2; active limits: {', '.join(res.active) or 'none'}")
    out.append(f"constraint violations [N]: {escape(str([float(f'{v:.2e}') for v in res.violation]))}")
    return out


def _worst_line(c: Certification) -> str:
    from smqtool.trajectory.status import Limit, Measure

    w = c.worst
    if w.measure is Measure.UTILISATION:
        use = f"{100 * w.value:.1f}% of its limit"
        return f"worst sample: t = {w.time:.3f} s, {escape(w.quadrotor)} {w.limit} limit at {use}"
    if w.limit is Limit.UNACTUATED:
        return (
            f"worst sample: t = {w.time:.3f} s needs a wrench along an unactuated direction "
            "(e.g. torque about the bar, Eq. (16)): infeasible at any speed"
        )
    if math.isinf(w.value) and not c.static_feasible[w.index]:
        return f"worst sample: t = {w.time:.3f} s is infeasible even at rest (static part G - F_e)"
    if math.isinf(w.value):
        return f"worst sample: t = {w.time:.3f} s: {escape(w.reason)}"
    return (
        f"worst sample: t = {w.time:.3f} s is infeasible; it alone needs {w.value:.3f}x slower, "
        f"where {escape(w.quadrotor)} hits its {w.limit} limit"
    )


def _peaks_table(c: Certification) -> Table:
    t = Table(title="Per-quadrotor peaks (feasible samples)", title_justify="left")
    for col in ("quad", "thrust N", "thrust %", "at s", "tilt deg", "tilt %", "at s"):
        t.add_column(escape(col), justify="right")
    for q in c.peaks:
        tt = "—" if q.thrust_time is None else f"{q.thrust_time:.3f}"
        at = "—" if q.tilt_time is None else f"{q.tilt_time:.3f}"
        t.add_row(escape(q.name), f"{q.thrust:.3f}", f"{100 * q.thrust_use:.1f}", tt,
                  f"{math.degrees(q.tilt):.2f}", f"{100 * q.tilt_use:.1f}", at)  # fmt: skip
    return t


def certification_lines(c: Certification, ts: TimeScaling | None, outputs: Mapping[str, str]) -> list[RenderableType]:
    """``certify-trajectory``: the verdict, the worst sample, the peaks table, the time scale, the files written."""
    verdict = "[green]CERTIFIED[/green]" if c.certified else "[red]NOT CERTIFIED[/red]"
    out: list[RenderableType] = [
        f"[bold]{escape(c.task)}[/bold] on [bold]{escape(c.design)}[/bold]: {verdict} "
        f"({c.t.size} samples over {c.t[-1] - c.t[0]:.3f} s, {c.n_infeasible} infeasible; solver {c.allocation.solver})"
    ]
    if c.dense_infeasible:
        out.append(
            f"[red]between the samples[/red]: {c.dense_infeasible} of {c.dense_samples} points of the dense check "
            f"are infeasible (first at t = {c.dense_first_infeasible_time:.3f} s): sample more densely to see them"
        )
    out += [_worst_line(c), _peaks_table(c)]
    if ts is not None:
        out.append(f"time scale: {escape(ts.reason)}")
        if ts.check is not None and ts.below_certified is not None:
            ok = "certified" if ts.check.certified else "NOT certified"
            below = "NOT certified" if not ts.below_certified else "[red]certified (unexpected)[/red]"
            out.append(f"  check: retimed by alpha = {ts.alpha:.6g} {ok}; by 0.98 alpha {below}")
    out += [f"wrote {what}: {escape(path)}" for what, path in outputs.items()]
    return out


def time_optimal_lines(r: TimeOptimalRun) -> list[RenderableType]:
    """``certify-trajectory --time-optimal``: the duration against the uniform scale, the profile, the check."""
    from smqtool.trajectory.status import ScaleStatus

    res = r.result
    uni = (
        f"{r.uniform_duration:.3f} s (alpha = {r.uniform.alpha:.4g})"
        if r.uniform.status is ScaleStatus.SCALED
        else r.uniform.status
    )
    out: list[RenderableType] = [
        f"time optimal: {res.duration:.3f} s on a {res.s.size - 1}-interval grid (safety {res.limits.safety:g}; "
        f"{res.solves} SOCPs in {r.runtime:.2f} s); uniform time scaling: {escape(uni)}"
    ]
    if r.profile is not None:
        out.append(
            f"  exact profile at {r.profile.samples} samples: {r.profile.infeasible} infeasible, "
            f"peak utilisation {100 * r.profile.worst_utilisation:.1f}%"
        )
    else:
        out.append(f"  exact profile check failed: {escape(r.profile_error)}")
    if r.check is not None:
        ok = "[green]certified[/green]" if r.check.certified else "[red]NOT certified[/red]"
        extra = (
            "" if r.check.certified
            else f" ({r.check.n_infeasible} infeasible; first worst at t = {r.check.worst.time:.3f} s)"
        )  # fmt: skip
        out.append(f"  retimed task at {r.check_samples} samples: {ok}{extra}")
    else:
        out.append(f"  retimed task: [red]certification failed[/red]: {escape(r.check_error)}")
    return out


def robust_certificate_line(r: Mapping[str, Any]) -> str:
    """One line (no markup): the robust verdict, its witness, and the robust alpha (``--uncertainty``)."""
    text = f"robust ({r['uncertainty']}, {r['vertices']} vertices): {r['verdict']}"
    w = r["witness"]
    if w is not None:
        where = f"payload {w['payload_kg']:g} kg at {w['payload_com_m']}"
        text += f"; witness: {where}, t = {w['time_s']:.3f} s, {w['quadrotor']} ({w['reason']})"
    ts = r.get("time_scale")
    if ts is not None:
        text += f"; robust alpha = {ts['alpha']:.6g}" if ts["alpha"] is not None else f"; no alpha: {ts['reason']}"
    return text


def task_certificate_lines(
    c: TaskCertificate, outputs: Mapping[str, str], robust: Mapping[str, Any] | None
) -> list[RenderableType]:
    """``certify-trajectory``: :func:`certification_lines`, :func:`time_optimal_lines` and the robust lines.

    Parameters
    ----------
    c : TaskCertificate
        :func:`smqtool.robust.certification.certify_task`'s result.
    outputs : Mapping of str to str
        The files written, by role.
    robust : Mapping or None
        The document's ``robust`` object (:func:`smqtool.report.documents.certification.robust_document`).
    """
    from rich.text import Text

    from smqtool.report.robust import robust_time_optimal_line

    out = certification_lines(c.certification, c.time_scaling, outputs)
    out += time_optimal_lines(c.time_optimal) if c.time_optimal is not None else []
    if robust is not None:  # plain Text: the names in it are not read as markup, and not highlighted
        out.append(Text(robust_certificate_line(robust)))
    if robust is not None and "time_optimal" in robust:
        out.append(Text(robust_time_optimal_line(robust["time_optimal"])))
    return out


def _vec(v: Sequence[float]) -> str:
    return "[" + ", ".join(f"{x + 0.0:.4g}" for x in v) + "]"


_POWER = {"volume": "^3", "area": "^2", "length": "", "point": ""}


def feasible_set_lines(doc: Mapping[str, Any]) -> list[RenderableType]:
    """``feasible-set compute``: the two sets side by side, from the ``--json`` document; the files written."""
    t = Table(title_justify="left")
    for h in ("quantity", "force set", "moment set"):
        t.add_column(h)
    sets = [doc["sets"]["force"], doc["sets"]["moment"]]

    def row(label: str, fmt: Callable[[dict[str, Any]], str]) -> None:
        t.add_row(plain(label), *(plain(fmt(s)) for s in sets))

    row("set", lambda s: s["set"])
    row("dimension", lambda s: f"{s['dimension']}" + (f" (planar, normal {_vec(s['normal'])})" if s["normal"] else ""))
    row(
        "measure inner … outer",
        lambda s: (
            f"{s['measure']} {s['measure_inner']:.5g} … {s['measure_outer']:.5g} [{s['unit']}]" + _POWER[s["measure"]]
        ),
    )
    row("diameter", lambda s: f"{s['diameter']:.4g} [{s['unit']}]")
    row("Hausdorff bound", lambda s: f"{s['hausdorff_bound']:.3g} [{s['unit']}] = {100 * s['relative_bound']:.3f}%")
    row("G point", lambda s: f"{_vec(s['G_point'])} [{s['unit']}]")
    row(
        "G margin lower … upper", lambda s: f"{s['G_margin']['lower']:.4g} … {s['G_margin']['upper']:.4g} [{s['unit']}]"
    )
    where = "interior" if doc["full_dimensional"] else "relative interior"
    return [
        f"[bold]{plain(doc['design'])}[/bold] feasible sets ({plain(doc['slice'])} slice, "
        f"{plain(doc['method'])} support, {doc['directions']} directions)",
        t,
        f"G feasible (allocation): {doc['G_feasible']}; G in the {where}: {doc['G_in_interior']}",
        f"hover margin {doc['hover_margin_N']:.4g} N (wrench metric (u_f, u_tau/L), "
        f"L = {doc['characteristic_length_m']:.4g} m)",
        *(f"wrote {plain(f)}" for f in doc.get("files", [])),
    ]


def feasible_plot_line(path: Path, batch: BatchAllocation | None, note: str | None) -> str:
    """The line of ``feasible-set plot``: the figure written and how many ``--wrenches`` samples are feasible.

    ``note`` is the figure's decimation note (said for a static figure; the page shows it itself).
    """
    msg = f"wrote {path}"
    if batch is None:
        return msg
    msg += f" ({int(batch.feasible.sum())} of {len(batch.feasible)} wrench samples feasible"
    if batch.undecided.any():
        msg += f", {int(batch.undecided.sum())} undecided, drawn as infeasible"
    return msg + (")" if note is None or path.suffix == ".html" else f"; {note})")


def _front(outcome: SweepOutcome, console: Console) -> list[RenderableType]:
    from smqtool.report.studio import candidate_tables, cell, plural

    spec = outcome.spec
    by = {r.index: r for r in outcome.rows}
    shown = list(dict.fromkeys([o.metric for o in spec.objectives] + [c.metric for c in spec.constraints]))
    names = spec.parameter_names() + shown
    idx = outcome.pareto[:10]
    cells = [[f"{by[i].params[p]:g}" for p in spec.parameter_names()] + [cell(by[i].metrics.get(m)) for m in shown]
             for i in idx]  # fmt: skip
    more = f", the first {len(idx)} shown" if len(outcome.pareto) > len(idx) else ""
    title = f"Pareto front ({plural(len(outcome.pareto), 'candidate')}, best first{more})"
    return list(candidate_tables(console, title, names, [str(i) for i in idx], cells))


def _shortfall(outcome: SweepOutcome) -> list[RenderableType]:
    """No candidate meets the constraints: which failed for how many, and which candidate came closest."""
    from smqtool.report.studio import cell, plural
    from smqtool.studio.sweep import shortfall

    spec = outcome.spec
    sf = shortfall(spec, outcome.rows)
    n_ok = len(outcome.rows) - sum(k for _, k in sf.statuses)
    out: list[RenderableType] = [
        f"[red]no candidate meets every constraint[/red] ({n_ok} of {len(outcome.rows)} with status ok):"
    ]
    out += [f"  {plural(k, 'candidate')} {escape(status)} (no constraint can be met)" for status, k in sf.statuses]
    out += [f"  {escape(text)}: failed by {k} of the {n_ok} ok" for text, k in sf.failed]
    if sf.closest is None:
        return out
    r = next(r for r in outcome.rows if r.index == sf.closest)
    params = ", ".join(f"{k} = {v:g}" for k, v in r.params.items())
    values = "; ".join(
        f"{c.metric} = {cell(r.metrics.get(c.metric))} ({'met' if ok else 'needs ' + c.text})"
        for c, ok in zip(spec.constraints, r.verdicts, strict=True)
    )
    out.append(
        f"  closest: candidate {r.index} ({escape(params)}): {escape(values)}"
        f" (total normalised violation {sf.closest_violation:.3g})"
    )
    return out


def sweep_lines(outcome: SweepOutcome, report: Path, console: Console) -> list[RenderableType]:
    """``design sweep``: the counts, the Pareto front (or why nothing is feasible), the files written.

    ``console`` is where the lines will be printed (its width decides the front's layout).
    """
    from smqtool.report.studio import plural

    spec, rows = outcome.spec, outcome.rows
    bad: dict[str, int] = {}
    for r in rows:
        if r.status != "ok":
            bad[r.status] = bad.get(r.status, 0) + 1
    feas = sum(r.feasible for r in rows)
    extra = ", ".join(f"{n} {s}" for s, n in sorted(bad.items()))
    out: list[RenderableType] = [
        f"[bold]{escape(spec.name)}[/bold]: {plural(len(rows), 'candidate')} ({outcome.evaluated} evaluated, "
        f"{outcome.resumed} resumed); {feas} {'meets' if feas == 1 else 'meet'} every constraint"
        + (f"; {escape(extra)}" if extra else "")
    ]
    if outcome.pareto:
        out += _front(outcome, console)
    elif spec.constraints and not feas:
        out += _shortfall(outcome)
    for what, p in list(outcome.files.items()) + [(f"best design {i}", p) for i, p in outcome.best]:
        out.append(f"wrote {what}: {escape(str(p))}")
    out.append(f"wrote report: {escape(str(report))}")
    return out


def interrupted_sweep_message(gone: Sequence[str], kept: int, total: int, results: Path) -> str:
    """The truth about what an interrupted sweep left: ``kept`` of ``total`` rows in ``results``, ``gone`` removed."""
    if not results.exists():
        return "interrupted before any candidate finished: nothing was written"
    removed = f" ({', '.join(gone)} removed: they are written once every row is done)" if gone else ""
    if kept < total:
        return f"interrupted: {kept} of {total} rows are kept in {results}{removed}; rerun the same command to resume"
    return (
        f"interrupted while writing the outputs: all {total} rows are kept in {results}{removed}; rerun the same "
        "command to write pareto.csv, best/ and report.html (nothing is evaluated again)"
    )


def optimum_lines(o: OptimizeOutcome, files: Mapping[str, Path]) -> list[RenderableType]:
    """``design optimize``: the optimum, its parameters, its objective and constraints, the files written."""
    from smqtool.report.studio import cell, plural

    spec = o.spec
    obj = spec.objectives[0]
    verdict = "[green]meets every constraint[/green]" if o.feasible else "[red]does NOT meet the constraints[/red]"
    constraints = "".join(
        f"; {escape(c.text)}: {'yes' if v else 'no'}" for c, v in zip(spec.constraints, o.verdicts, strict=True)
    )
    return [
        f"[bold]{escape(spec.name)}[/bold]: optimum after {plural(o.generations, 'generation')}, "
        f"{plural(o.evaluations, 'evaluation')} ({escape(o.message)}); {verdict}",
        "  " + escape(", ".join(f"{k} = {v:.6g}" for k, v in o.params.items())),
        f"  {obj.sense} {escape(obj.metric)} = {cell(o.result.metrics.get(obj.metric))}" + constraints,
        *(f"wrote {what}: {escape(str(p))}" for what, p in files.items()),
    ]
