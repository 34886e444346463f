"""Presentation of ``smqtool compare``: one table of figures across designs, bar charts, set outlines, HTML.

The studio computes the figures (:func:`smqtool.studio.outputs.build_comparison`: the studio's own
metric functions) and passes them here as a :class:`Comparison`; this module only lays them out. Plot
functions return matplotlib Figures; :func:`write_compare_files` saves the ``--out`` folder. The
``--json`` document is :func:`smqtool.report.documents.compare.compare_document`.
"""

from __future__ import annotations

import html
import math
from collections.abc import Sequence
from pathlib import Path
from typing import TYPE_CHECKING

import numpy as np
from numpy.typing import NDArray
from rich.table import Table

from smqtool.report.design import PlainTable
from smqtool.report.simulation.display import trace_style
from smqtool.studio.outputs import FIGURE_ROWS, Comparison, Row, best_index

if TYPE_CHECKING:
    import plotly.graph_objects as go
    from matplotlib.figure import Figure

    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

FloatArray = NDArray[np.float64]

__all__ = ["FIGURE_ROWS", "Comparison", "Row", "best_index", "compare_html", "compare_lines", "compare_table",
           "plot_bars", "plot_set_outlines", "write_compare_files"]  # fmt: skip


def _cell(v: float | bool | None, note: str) -> str:
    if v is None:
        return note or "n/a"
    if isinstance(v, bool):
        return "yes" if v else "no"
    if isinstance(v, int):
        return str(v)
    if math.isinf(v):
        return "inf"
    return f"{v:.4g}" if abs(v) >= 1e4 or (v != 0 and abs(v) < 1e-3) else f"{v:.3f}"


def compare_table(cmp: Comparison) -> Table:
    """Rich table: one row per figure, one column per design; the best value of each row marked ``*``."""
    t = PlainTable(title="Design comparison (* = best in the row)", title_justify="left")
    t.add_column("figure")
    t.add_column("better")
    for d in cmp.designs:
        t.add_column(d, justify="right")
    for row in cmp.rows:
        best = set(best_index(row)) if len(cmp.designs) > 1 else set()
        cells = [
            _cell(v, n) + (" *" if i in best else "")
            for i, (v, n) in enumerate(zip(row.values, row.notes, strict=True))
        ]
        t.add_row(row.label, row.better, *cells)
    return t


def compare_lines(cmp: Comparison, files: dict[str, str], out: Path | None) -> list[Table | str]:
    """What ``compare`` prints: the table (:func:`compare_table`), then the files written into ``out``, if any."""
    from smqtool.report.console.streams import safe

    names = ", ".join(Path(f).name for f in files.values())
    wrote = [safe(f"wrote {len(files)} files into {out}: {names}")] if files else []
    return [compare_table(cmp), *wrote]


def plot_bars(cmp: Comparison, row: Row) -> Figure:
    """Bar chart of one numeric row across designs (best bar highlighted)."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(max(4.0, 1.2 * len(cmp.designs) + 2), 3.2))
    ax = fig.add_subplot(1, 1, 1)
    vals = [float(v) if isinstance(v, int | float) and math.isfinite(float(v)) else 0.0 for v in row.values]
    best = set(best_index(row))
    colors = ["tab:green" if i in best else "tab:blue" for i in range(len(vals))]
    bars = ax.bar(range(len(vals)), vals, color=colors)
    ax.bar_label(bars, labels=[_cell(v, n) for v, n in zip(row.values, row.notes, strict=True)], fontsize=8)
    ax.margins(y=0.15)  # room for the value labels
    ax.set_xticks(range(len(vals)), list(cmp.designs), rotation=20, ha="right")
    ax.set_title(f"{row.label} ({row.better} is better)", fontsize=9)
    fig.tight_layout()
    return fig


def plot_set_outlines(names: Sequence[str], outlines: Sequence[dict[str, FloatArray]]) -> Figure:
    """The force and moment sets of every design on shared axes, as outlines of planar projections.

    Parameters
    ----------
    names : sequence of str
        Design names.
    outlines : sequence of dict
        Per design, ``{"force:xy": P, "force:xz": P, "moment:xy": P, "moment:xz": P}`` with P of
        shape (m, 2): boundary points (closed-form support points) of the projection of U_f
        [N] or U_tau [N m] onto the N-E (xy) or N-D (xz) plane of F_O, in angular order.
    """
    from matplotlib.figure import Figure

    fig = Figure(figsize=(10, 9))
    fig.subplots_adjust(left=0.08, right=0.98, bottom=0.06, top=0.96, wspace=0.22, hspace=0.25)  # fixed layout
    panels = [
        ("force:xy", "force set U_f, N-E projection", "u_f,N [N]", "u_f,E [N]"),
        ("force:xz", "force set U_f, N-D projection", "u_f,N [N]", "u_f,D [N]"),
        ("moment:xy", "moment set U_tau, N-E projection", "u_tau,N [N m]", "u_tau,E [N m]"),
        ("moment:xz", "moment set U_tau, N-D projection", "u_tau,N [N m]", "u_tau,D [N m]"),
    ]
    for k, (key, title, xl, yl) in enumerate(panels):
        ax = fig.add_subplot(2, 2, k + 1)
        for i, (name, o) in enumerate(zip(names, outlines, strict=True)):
            P = np.vstack([o[key], o[key][:1]])
            ax.plot(P[:, 0], P[:, 1], label=name, **trace_style(i, 1.4))  # shared edges stay visible as dashes
        if key.endswith("xz"):
            ax.invert_yaxis()  # D down the page, as in the world
        ax.set_title(title, fontsize=9)
        ax.set_xlabel(xl)
        ax.set_ylabel(yl)
        ax.set_aspect("equal", adjustable="datalim")
        ax.grid(True, alpha=0.3)
    fig.axes[0].legend(fontsize=8)
    return fig


def compare_html(
    cmp: Comparison, bar_files: dict[str, str], sets_file: str | None, view: go.Figure | None = None
) -> str:
    """An HTML page (images referenced by relative file name): the table, bars, sets.

    ``view`` (:func:`smqtool.report.interactive.compare_view`) is embedded as an interactive 3-D view of
    the sets, with plotly.js inline (the page then needs no network).
    """
    from smqtool.report.interactive import plotly_script, view_div

    esc = html.escape
    head = "".join(f"<th>{esc(d)}</th>" for d in cmp.designs)
    body = []
    for row in cmp.rows:
        best = set(best_index(row)) if len(cmp.designs) > 1 else set()
        cells = "".join(
            f"<td class='{'best' if i in best else ''}'>{esc(_cell(v, n))}</td>"
            for i, (v, n) in enumerate(zip(row.values, row.notes, strict=True))
        )
        body.append(f"<tr><td>{esc(row.label)}</td><td>{esc(row.better)}</td>{cells}</tr>")
    imgs = "".join(f"<figure><img src='{esc(f)}' alt='{esc(k)}'></figure>" for k, f in bar_files.items())
    sets = f"<h2>Force and moment sets</h2><img src='{esc(sets_file)}' alt='sets'>" if sets_file else ""
    if view is not None:
        sets = f"<h2>Force and moment sets in 3-D (click a design in the legend to hide it)</h2>" \
               f"{view_div(view, 'view-sets')}{sets}"  # fmt: skip
    srcs = "".join(f"<li>{esc(d)}: {esc(s)}</li>" for d, s in zip(cmp.designs, cmp.sources, strict=True))
    return (
        "<!DOCTYPE html><html><head><meta charset='utf-8'><title>smqtool compare</title><style>"
        "body{font-family:sans-serif;margin:2em}table{border-collapse:collapse}"
        "td,th{border:1px solid #bbb;padding:3px 8px;text-align:right}td:first-child{text-align:left}"
        "td.best{background:#cfc;font-weight:bold}figure{display:inline-block;margin:4px}img{max-width:100%}"
        f"</style>{plotly_script() if view is not None else ''}</head><body><h1>Design comparison</h1>"
        f"<ul>{srcs}</ul><p>Best value per row highlighted; the 'better' column says which direction wins.</p>"
        f"<table><tr><th>figure</th><th>better</th>{head}</tr>{''.join(body)}</table>"
        f"<h2>Figures</h2>{imgs}{sets}</body></html>"
    )


def write_compare_files(
    cmp: Comparison,
    outlines: Sequence[dict[str, FloatArray]],
    out: Path,
    dpi: int | None = None,
    sets: Sequence[FeasibleSets] | None = None,
) -> dict[str, str]:
    """Write ``compare.html``, ``compare.json``, ``sets.png`` and one bar chart per numeric figure into ``out``.

    Parameters
    ----------
    cmp : Comparison
    outlines : sequence of dict
        One per design: :func:`smqtool.studio.outputs.set_outlines` (boundary points, N and N m).
    out : Path
        The folder (created).
    dpi : int, optional
        Raster resolution of the figures [dots per inch] (default 90).
    sets : sequence of FeasibleSets, optional
        One per design: ``compare.html`` then also holds the sets overlaid in rotatable 3-D, a legend toggle
        per design (:func:`smqtool.report.interactive.compare_view`).

    Returns
    -------
    dict of str to str
        Every file written: ``html``, ``json``, ``sets`` and ``bar <row key>`` (``bar-<row key>.png``) -> path.
    """
    from smqtool._atomic import write_text_atomic
    from smqtool.report.documents.compare import compare_document
    from smqtool.report.figure_io import save_figure
    from smqtool.report.interactive import compare_view
    from smqtool.report.serialize import dumps

    out.mkdir(parents=True, exist_ok=True)
    bars: dict[str, str] = {}
    for row in cmp.rows:
        if any(isinstance(v, int | float) and not isinstance(v, bool) for v in row.values):
            name = "bar-" + row.key.replace(".", "-").replace("/", "-") + ".png"
            save_figure(plot_bars(cmp, row), out / name, dpi=dpi or 90)
            bars[row.key] = name
    save_figure(plot_set_outlines(cmp.designs, outlines), out / "sets.png", dpi=dpi or 90)
    write_text_atomic(out / "compare.json", dumps(compare_document(cmp)) + "\n")
    view = compare_view(cmp.designs, list(sets)) if sets is not None else None
    html_path = write_text_atomic(out / "compare.html", compare_html(cmp, bars, "sets.png", view))
    files = {"html": str(html_path), "json": str(out / "compare.json"), "sets": str(out / "sets.png")}
    return files | {f"bar {key}": str(out / name) for key, name in bars.items()}
