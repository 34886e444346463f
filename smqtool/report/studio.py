"""Figures, the HTML report and the files of ``smqtool design sweep`` / ``optimize``.

Plot functions take arrays and return a matplotlib Figure (the caller saves
it); :func:`sweep_html` builds one self-contained HTML page (figures embedded
as base64 PNG). Missing metric values are NaN here (not drawn). The studio computes
(:func:`smqtool.studio.sweep.run_sweep`, :func:`smqtool.studio.optimize.optimize`, the best designs' sets
:func:`smqtool.studio.outputs.best_design_sets`); :func:`write_sweep_report` and :func:`write_optimum`
lay the results out and write them, each file atomically.
"""

from __future__ import annotations

import base64
import html
from collections.abc import Mapping, MutableMapping, Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from matplotlib.figure import Figure
from numpy.typing import NDArray

from smqtool.report.figure_io import figure_png

if TYPE_CHECKING:
    from rich.console import Console
    from rich.table import Table

    from smqtool.studio.optimize import OptimizeOutcome
    from smqtool.studio.sweep import SweepOutcome
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

__all__ = [
    "candidate_tables",
    "cell",
    "figure_png",
    "outcome_figures",
    "plot_convergence",
    "plot_metrics_vs_parameters",
    "plot_pareto",
    "plural",
    "report_metrics",
    "sweep_html",
    "workers_warning",
    "write_optimum",
    "write_sweep_report",
]

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]


def _scatter(ax: object, x: FloatArray, y: FloatArray, feasible: BoolArray, front: BoolArray) -> None:
    a = ax  # matplotlib Axes
    other = ~feasible
    a.scatter(x[other], y[other], s=10, c="0.75", label="infeasible / failed")  # type: ignore[attr-defined]
    a.scatter(x[feasible & ~front], y[feasible & ~front], s=14, c="tab:blue", label="feasible")  # type: ignore[attr-defined]
    a.scatter(x[front], y[front], s=36, c="tab:red", marker="*", label="Pareto front")  # type: ignore[attr-defined]
    a.grid(alpha=0.3)  # type: ignore[attr-defined]


def plot_pareto(labels: Sequence[str], F: FloatArray, feasible: BoolArray, front: BoolArray, title: str) -> Figure:
    """Objectives of every candidate, the feasible ones and the Pareto front.

    Parameters
    ----------
    labels : sequence of str, length k
        Objective names (with "min"/"max").
    F : ndarray, shape (m, k)
        Objective values in their own units (NaN: missing).
    feasible, front : ndarray of bool, shape (m,)
    title : str
    """
    k = F.shape[1]
    pairs = [(0, 1)] if k == 2 else [(i, j) for i in range(k) for j in range(i + 1, k)][:3]
    fig = Figure(figsize=(5.2 * max(1, len(pairs)), 4.4))
    fig.suptitle(title, fontsize=10)
    if k == 1:
        ax = fig.add_subplot(1, 1, 1)
        _scatter(ax, np.arange(F.shape[0], dtype=float), F[:, 0], feasible, front)
        ax.set_xlabel("candidate")
        ax.set_ylabel(labels[0])
        ax.legend(fontsize=7)
    for n, (i, j) in enumerate(pairs if k > 1 else []):
        ax = fig.add_subplot(1, len(pairs), n + 1)
        _scatter(ax, F[:, i], F[:, j], feasible, front)
        ax.set_xlabel(labels[i])
        ax.set_ylabel(labels[j])
        if n == 0:
            ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def plot_metrics_vs_parameters(
    param_names: Sequence[str], P: FloatArray, metric_names: Sequence[str], M: FloatArray, feasible: BoolArray
) -> Figure:
    """Each metric against each swept parameter (one panel each; feasible candidates in blue).

    Parameters
    ----------
    param_names : sequence of str, length p
    P : ndarray, shape (m, p)
        Parameter values.
    metric_names : sequence of str, length q
    M : ndarray, shape (m, q)
        Metric values (NaN: missing).
    feasible : ndarray of bool, shape (m,)
    """
    p, q = len(param_names), len(metric_names)
    fig = Figure(figsize=(3.2 * p + 0.5, 2.4 * q + 0.6))
    for r in range(q):
        for c in range(p):
            ax = fig.add_subplot(q, p, r * p + c + 1)
            ax.scatter(P[~feasible, c], M[~feasible, r], s=8, c="0.7")
            ax.scatter(P[feasible, c], M[feasible, r], s=10, c="tab:blue")
            ax.grid(alpha=0.3)
            ax.tick_params(labelsize=7)
            if r == q - 1:
                ax.set_xlabel(param_names[c], fontsize=8)
            if c == 0:
                ax.set_ylabel(metric_names[r], fontsize=8)
    fig.suptitle("metrics against swept parameters (blue: feasible, grey: infeasible or failed)", fontsize=10)
    fig.tight_layout()
    return fig


def plot_convergence(evaluations: FloatArray, best: FloatArray, feasible: BoolArray, label: str) -> Figure:
    """Best score per generation of the optimiser.

    Parameters
    ----------
    evaluations : ndarray, shape (g,)
        Objective evaluations so far at each generation.
    best : ndarray, shape (g,)
        Best objective value (own sign and unit; NaN while no candidate is feasible).
    feasible : ndarray of bool, shape (g,)
    label : str
    """
    fig = Figure(figsize=(6.4, 4.0))
    ax = fig.add_subplot(1, 1, 1)
    ax.plot(evaluations[feasible], best[feasible], "o-", ms=3, c="tab:blue", label="best feasible")
    if np.any(~feasible):
        for e in evaluations[~feasible]:
            ax.axvline(e, c="0.85", lw=0.8)
    ax.set_xlabel("objective evaluations")
    ax.set_ylabel(label)
    ax.set_title("differential evolution: convergence (grey: no feasible candidate yet)", fontsize=9)
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7)
    fig.tight_layout()
    return fig


def _img(png: bytes, caption: str) -> str:
    data = base64.b64encode(png).decode("ascii")
    return f'<figure><img src="data:image/png;base64,{data}"/><figcaption>{html.escape(caption)}</figcaption></figure>'


def sweep_html(
    title: str,
    summary: Sequence[tuple[str, str]],
    table_head: Sequence[str],
    table_rows: Sequence[Sequence[str]],
    figures: Sequence[tuple[str, bytes]],
) -> str:
    """One self-contained HTML page: a summary, the best candidates' table, the figures.

    Parameters
    ----------
    title : str
    summary : sequence of (label, value)
    table_head, table_rows : the best candidates (text cells)
    figures : sequence of (caption, PNG bytes)
    """
    parts = [
        "<!DOCTYPE html><html><head><meta charset='utf-8'>",
        f"<title>{html.escape(title)}</title>",
        "<style>body{font-family:sans-serif;margin:2em;max-width:1400px} td,th{padding:2px 8px;font-size:13px}"
        " table{border-collapse:collapse} tr:nth-child(even){background:#f3f3f3} img{max-width:100%}"
        " figcaption{font-size:13px;color:#444}</style></head><body>",
        f"<h1>{html.escape(title)}</h1><table>",
    ]
    parts += [f"<tr><th align=left>{html.escape(k)}</th><td>{html.escape(v)}</td></tr>" for k, v in summary]
    parts.append("</table><h2>Best candidates</h2><table><tr>")
    parts += [f"<th>{html.escape(h)}</th>" for h in table_head]
    parts.append("</tr>")
    for row in table_rows:
        parts.append("<tr>" + "".join(f"<td>{html.escape(c)}</td>" for c in row) + "</tr>")
    parts.append("</table><h2>Figures</h2>")
    parts += [_img(png, cap) for cap, png in figures]
    parts.append("</body></html>\n")
    return "\n".join(parts)


def _floats(values: Sequence[object]) -> FloatArray:
    return np.array([np.nan if v is None else float(v) for v in values], dtype=float)  # type: ignore[arg-type]


def sweep_figures(
    param_names: Sequence[str],
    params: Sequence[dict[str, float]],
    metric_names: Sequence[str],
    metrics: Sequence[Mapping[str, object]],
    objectives: Sequence[tuple[str, str]],
    feasible: BoolArray,
    front: BoolArray,
    title: str,
) -> list[tuple[str, Figure]]:
    """The figures of a sweep report: the Pareto scatter and each metric against each parameter.

    Parameters
    ----------
    param_names : the swept parameters
    params : one dict per candidate (parameter -> value)
    metric_names : the metrics to plot against the parameters
    metrics : one dict per candidate (metric -> value or None)
    objectives : (sense, metric) pairs
    feasible, front : ndarray of bool, shape (m,)
    title : str
    """
    figs: list[tuple[str, Figure]] = []
    if objectives:
        F = np.column_stack([_floats([m.get(o) for m in metrics]) for _, o in objectives])
        labels = [f"{o} ({'min' if s == 'minimize' else 'max'})" for s, o in objectives]
        figs.append(
            (
                "Objectives of every candidate; the Pareto front of the feasible ones",
                plot_pareto(labels, F, feasible, front, title),
            )
        )
    numeric = [
        n
        for n in metric_names
        if any(isinstance(m.get(n), float | int) and not isinstance(m.get(n), bool) for m in metrics)
    ]
    if numeric and param_names:
        P = np.column_stack([_floats([p[n] for p in params]) for n in param_names])
        M = np.column_stack([_floats([m.get(n) for m in metrics]) for n in numeric])
        figs.append(
            (
                "Each metric against each swept parameter",
                plot_metrics_vs_parameters(param_names, P, numeric, M, feasible),
            )
        )
    return figs


def candidate_tables(
    console: Console, title: str, names: Sequence[str], labels: Sequence[str], cells: Sequence[Sequence[str]]
) -> list[Table]:
    """Candidates as a rich table that fits ``console``'s width.

    One row per candidate when that fits; otherwise transposed, one row per
    column name (full names, nothing cut) and the candidates side by side, in
    as many blocks as the width needs.

    Parameters
    ----------
    console : rich Console
        Where the tables will be printed (its width decides the layout).
    title : str
    names : sequence of str
        Column names (the parameters and metrics).
    labels : sequence of str
        One label per candidate (e.g. its index).
    cells : sequence of sequence of str
        ``cells[i][j]``: candidate i, column j.
    """
    from rich.table import Table
    from rich.text import Text

    wide = Table(title=Text(title), title_justify="left")
    for col in ["cand.", *names]:
        wide.add_column(Text(col), justify="right", no_wrap=True)
    for lab, row in zip(labels, cells, strict=True):
        wide.add_row(Text(lab), *[Text(c) for c in row])
    natural = console.measure(wide, options=console.options.update_width(10**5)).maximum
    if natural <= console.width or not labels:
        return [wide]
    name_w = max(len(n) for n in [*names, "candidate"]) + 4
    col_w = max(len(c) for c in [*labels, *(c for row in cells for c in row)]) + 3
    per = max(1, (console.width - name_w - 1) // col_w)
    out = []
    for k in range(0, len(labels), per):
        part = range(k, min(k + per, len(labels)))
        t = Table(title=Text(title) if k == 0 else None, title_justify="left")
        t.add_column("candidate", no_wrap=True)
        for i in part:
            t.add_column(Text(labels[i]), justify="right", no_wrap=True)
        for j, n in enumerate(names):
            t.add_row(Text(n), *[Text(cells[i][j]) for i in part])
        out.append(t)
    return out


def outcome_figures(outcome: SweepOutcome, shown: Sequence[str]) -> list[tuple[str, Figure]]:
    """:func:`sweep_figures` of a finished sweep (its rows, feasibility and Pareto front), ``shown`` metrics."""
    rows = outcome.rows
    front = np.array([r.index in set(outcome.pareto) for r in rows], dtype=bool)
    feasible = np.array([r.feasible for r in rows], dtype=bool)
    spec = outcome.spec
    return sweep_figures(
        spec.parameter_names(),
        [r.params for r in rows],
        list(shown),
        [r.metrics for r in rows],
        [(o.sense, o.metric) for o in spec.objectives],
        feasible,
        front,
        spec.name,
    )


def workers_warning(workers: int | None) -> str | None:
    """The warning for ``--workers`` above this machine's cores (:func:`smqtool.parallel.cores`), or None."""
    from smqtool.parallel import cores

    n_cores = cores()
    if workers is None or workers <= n_cores:
        return None
    return (
        f"warning: --workers {workers} is more than the {plural(n_cores, 'core')} of this machine: the extra "
        "worker processes only add start-up time and memory (leave --workers out to let the command choose)"
    )


def plural(k: int, word: str) -> str:
    """``1 candidate``, ``2 candidates``."""
    return f"{k} {word}" if k == 1 else f"{k} {word}s"


def cell(v: object) -> str:
    """A metric value in a table: ``—`` when missing, ``yes``/``no``, else 4 significant digits."""
    if v is None:
        return "—"
    if isinstance(v, bool):
        return "yes" if v else "no"
    return f"{float(v):.4g}"  # type: ignore[arg-type]


def report_metrics(outcome: SweepOutcome) -> list[str]:
    """The metrics shown in the report: the objectives', the constraints', then mass, payload, hover margin."""
    spec = outcome.spec
    shown = [o.metric for o in spec.objectives] + [c.metric for c in spec.constraints]
    return list(dict.fromkeys(m for m in shown + ["mass_kg", "max_payload_kg", "hover_margin"] if m in spec.metrics))


def write_sweep_report(
    outcome: SweepOutcome, best_sets: Sequence[tuple[int, Path, FeasibleSets]], out: Path, dpi: int | None = None
) -> Path:
    """Write ``report.html`` into ``out``: the summary, the figures, the Pareto front and the best designs' sets.

    Parameters
    ----------
    outcome : SweepOutcome
    best_sets : sequence of (int, Path, FeasibleSets)
        :func:`smqtool.studio.outputs.best_design_sets`.
    out : Path
        The sweep's folder.
    dpi : int, optional
        Raster resolution of the figures [dots per inch] (default 90, the sets 70).
    """
    from smqtool._atomic import write_text_atomic
    from smqtool.report.feasible_plot import plot_feasible_sets

    spec = outcome.spec
    shown = report_metrics(outcome)
    rows = outcome.rows
    pngs = [(cap, figure_png(f, dpi=dpi or 90)) for cap, f in outcome_figures(outcome, shown)]
    for idx, path, sets in best_sets:
        caption = f"Feasible force and moment sets of candidate {idx} ({path.name})"
        pngs.append((caption, figure_png(plot_feasible_sets(sets), dpi=dpi or 70)))
    by = {r.index: r for r in rows}
    head = ["candidate"] + spec.parameter_names() + shown
    table = [
        [str(i)]
        + [f"{by[i].params[p]:g}" for p in spec.parameter_names()]
        + [cell(by[i].metrics.get(m)) for m in shown]
        for i in outcome.pareto[:50]
    ]
    n_ok, n_feasible = sum(r.status == "ok" for r in rows), sum(r.feasible for r in rows)
    summary = [
        ("sweep file", spec.source),
        ("base design", str(spec.base)),
        ("candidates", f"{len(rows)} ({n_ok} ok, {n_feasible} feasible)"),
        ("constraints", "; ".join(c.text for c in spec.constraints) or "none"),
        ("objectives", "; ".join(f"{o.sense} {o.metric}" for o in spec.objectives) or "none"),
        ("Pareto front", plural(len(outcome.pareto), "candidate")),
    ]
    page = sweep_html(f"Design sweep {spec.name}", summary, head, table, pngs)
    return write_text_atomic(out / "report.html", page)


def write_optimum(o: OptimizeOutcome, out: Path, dpi: int | None) -> dict[str, Path]:
    """Write ``<name>-optimum.yaml``, ``history.csv`` and ``convergence.png`` into ``out``: role -> path.

    ``dpi``: the plot's raster resolution [dots per inch] (default 90). An interrupted write (Ctrl-C) removes
    the files already written, so that no partial output is kept.
    """
    files: dict[str, Path] = {}
    try:
        _write_optimum_files(o, out, dpi, files)
    except KeyboardInterrupt:
        for f in files.values():
            f.unlink(missing_ok=True)
        raise
    return files


def _write_optimum_files(o: OptimizeOutcome, out: Path, dpi: int | None, files: MutableMapping[str, Path]) -> None:
    """:func:`write_optimum`, each file put into ``files`` as soon as it is written."""
    from smqtool._atomic import write_bytes_atomic
    from smqtool.io.design_writer import write_design
    from smqtool.io.sweep_table import write_table

    spec = o.spec
    obj = spec.objectives[0]
    params = ", ".join(f"{k} = {v:g}" for k, v in o.params.items())
    head = (
        f"Optimum of design sweep {spec.name} ({spec.source}) by smqtool design optimize\n"
        f"{params}\n{obj.sense} {obj.metric} = {o.result.metrics.get(obj.metric)}; "
        f"meets every constraint: {o.feasible}"
    )
    files["optimum"] = write_design(out / f"{spec.name}-optimum.yaml", o.doc, head)
    names = spec.parameter_names()
    rows = [
        [str(h.generation), str(h.evaluations), "true" if h.feasible else "false"]
        + ["" if h.objective is None else repr(h.objective), repr(h.violation)]
        + [repr(h.best_params[n]) for n in names]
        for h in o.history
    ]
    files["history"] = write_table(
        out / "history.csv", ["generation", "evaluations", "feasible", obj.metric, "violation"] + names, rows
    )
    ev = np.array([h.evaluations for h in o.history], dtype=float)
    best = np.array([np.nan if h.objective is None or not h.feasible else h.objective for h in o.history])
    feas = np.array([h.feasible for h in o.history], dtype=bool)
    png = figure_png(plot_convergence(ev, best, feas, f"{obj.metric} ({obj.sense})"), dpi=dpi or 90)

    def save(p: Path) -> None:
        p.write_bytes(png)

    files["convergence plot"] = write_bytes_atomic(out / "convergence.png", save)
