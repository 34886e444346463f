"""``smqtool feasible-set compute|plot``: the feasible force and moment sets of a design (Fig. 4).

Calls :func:`smqtool.wrenchset.design_sets.compute_sets` (the sets, their summary, the files; ``plot``: and
:func:`~smqtool.wrenchset.design_sets.overlay` for ``--wrenches``); the document is
:func:`smqtool.report.documents.feasible_set.feasible_set_document`, the table
:func:`smqtool.report.terminal.feasible_set_lines`, the figures :mod:`smqtool.report.feasible_plot`.
"""

from __future__ import annotations

from collections.abc import Callable
from contextlib import AbstractContextManager
from functools import partial
from pathlib import Path
from typing import Annotated, Literal

import typer

from smqtool.cli._common import (
    DesignArg,
    DpiOpt,
    SmqCommand,
    app,
    check_output_folder,
    console,
    emit,
    print_inputs,
    safe,
)
from smqtool.io.out_paths import figure_path
from smqtool.limits import DEFAULT_DIRECTIONS, MAX_DIRECTIONS, WRENCH_POINTS

__all__ = ["feasible_app"]

feasible_app = typer.Typer(
    help="Feasible force and moment sets, meshes and figures.\n\n"
    "The sets of the paper's Fig. 4: polytopes with a proven error bound, meshes, figures.",
    no_args_is_help=True,
    rich_markup_mode=None,
)
app.add_typer(feasible_app, name="feasible-set")

#: File name of the figure in ``plot --out FOLDER`` (+ ``.<format>``).
FIGURE_NAME = "feasible-sets"

DirectionsOpt = Annotated[
    int,
    typer.Option(
        "--directions",
        metavar="N",
        min=8,
        max=MAX_DIRECTIONS,
        help="Support directions per set (half uniform, half refined), 8 to 50,000.",
    ),
]
RefineOpt = Annotated[
    int, typer.Option("--refine", metavar="N", min=0, help="Sandwich refinement rounds (0 = uniform directions only).")
]
SliceOpt = Annotated[
    Literal["none", "hover"],
    typer.Option("--slice", help="none: projections U_f, U_tau; hover: the other block held at G (SOCP)."),
]
MethodOpt = Annotated[
    Literal["closed-form", "socp"],
    typer.Option("--method", help="Support function of the projections: closed-form or socp."),
]
FigFormatOpt = Annotated[
    Literal["png", "pdf", "svg", "html"] | None,
    typer.Option(
        "--format",
        help="Figure format: png, pdf or svg (default png); html: an interactive page (rotatable 3-D meshes of "
        "the inner and outer bounds, G, the wrenches with hover text), one file that works offline.",
    ),
]


def _bar(directions: int, slice_: str, method: str) -> AbstractContextManager[Callable[[str, int], None] | None]:
    """The progress bars of the SOCP path (one per set), on a terminal's stderr."""
    from smqtool.report.console.progress import block_bars
    from smqtool.wrenchset.polytopes.force_moment_sets import expected_solves

    return block_bars(slice_ == "hover" or method == "socp", expected_solves(directions), "SOCP support")


@feasible_app.command("compute", cls=SmqCommand)
def compute_cmd(
    design: DesignArg,
    directions: DirectionsOpt = DEFAULT_DIRECTIONS,
    refine: RefineOpt = 4,
    slice_: SliceOpt = "none",
    method: MethodOpt = "closed-form",
    json_out: Annotated[bool, typer.Option("--json", help="Print the summary as JSON (stable keys).")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Directory for meshes and vertex/half-space tables.")
    ] = None,
    mesh_format: Annotated[
        Literal["stl", "ply", "obj", "glb"], typer.Option("--format", help="Mesh format: stl, ply, obj or glb.")
    ] = "stl",
    table_format: Annotated[
        Literal["csv", "json"], typer.Option("--tables", help="Vertex/half-space tables: csv or json.")
    ] = "csv",
) -> None:
    """Compute the sets: volumes, error bounds, G inside, margins.

    Volumes, Hausdorff bounds, whether G is inside, margins; optionally write meshes and tables (--out).
    """
    if out is not None:
        check_output_folder(out)
    from smqtool.io.loader import load_design
    from smqtool.report.documents.feasible_set import feasible_set_document
    from smqtool.report.terminal import feasible_set_lines
    from smqtool.wrenchset.design_sets import compute_sets

    d = load_design(design)
    with _bar(directions, slice_, method) as cb:
        r = compute_sets(d.platform, directions, refine, slice_, method, cb, out, (mesh_format, table_format))
    doc = feasible_set_document(d.platform, r.summary.sets, r.summary, str(d.path), refine, r.files)
    emit(doc, json_out, partial(feasible_set_lines, doc), inputs={"design": d.path})


WrenchesOpt = Annotated[
    Path | None,
    typer.Option(
        "--wrenches",
        help="CSV of t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3 to overlay, each row allocated (fast solver). "
        f"A file over {WRENCH_POINTS:,} rows is drawn decimated: every k-th row (k = ceil(rows / "
        f"{WRENCH_POINTS:,})) and every infeasible row; the figure's title says so.",
    ),
]
PlotOutOpt = Annotated[
    Path,
    typer.Option(
        "--out",
        help=f"Output folder: the figure is {FIGURE_NAME}.<format> in it. (Also accepted, as before: a figure "
        "file name ending in .png, .pdf, .svg or .html that is not an existing folder.)",
    ),
]


@feasible_app.command("plot", cls=SmqCommand)
def plot_cmd(
    design: DesignArg,
    out: PlotOutOpt,
    directions: DirectionsOpt = DEFAULT_DIRECTIONS,
    refine: RefineOpt = 4,
    slice_: SliceOpt = "none",
    method: MethodOpt = "closed-form",
    wrenches: WrenchesOpt = None,
    dpi: DpiOpt = None,
    fig_format: FigFormatOpt = None,
) -> None:
    """Plot the sets in 3-D and in sections, wrenches overlaid.

    A figure in the style of the paper's Fig. 4: force and moment sets in 3-D and in sections
    through G, G marked, the rows of --wrenches overlaid.
    """
    figure = figure_path(out, fig_format, FIGURE_NAME)
    from smqtool.io.loader import load_design
    from smqtool.report.feasible_plot import write_feasible_figure
    from smqtool.wrenchset.design_sets import overlay, read_overlay
    from smqtool.wrenchset.polytopes.force_moment_sets import feasible_sets

    samples = read_overlay(wrenches)  # a folder or a malformed CSV: exit 2 before any work
    d = load_design(design)
    with _bar(directions, slice_, method) as cb:
        sets = feasible_sets(d.platform, directions=directions, refine=refine, slice=slice_, method=method, progress=cb)
    batch = overlay(d.platform, samples)
    path, note = write_feasible_figure(d.platform, sets, figure, dpi, samples, batch)
    print_inputs({"design": d.path} | ({"wrench": wrenches} if wrenches is not None else {}))
    from smqtool.report.terminal import feasible_plot_line

    console.print(safe(feasible_plot_line(path, batch, note)), soft_wrap=True)
