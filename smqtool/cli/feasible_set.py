"""``smqtool feasible-set compute|plot``: the feasible force and moment sets of a design (Fig. 4)."""

from __future__ import annotations

from collections.abc import Callable, Iterator
from contextlib import contextmanager
from pathlib import Path
from typing import TYPE_CHECKING, Annotated, Any

import typer
from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn
from rich.table import Table

from smqtool.cli._common import (
    SmqCommand,
    app,
    bad_option,
    check_output_file,
    check_output_folder,
    console,
    err_console,
    one_line,
    parse_dpi,
    print_inputs,
    print_json,
    safe,
)
from smqtool.errors import BudgetError

if TYPE_CHECKING:
    from smqtool.model.platform import Platform
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets

__all__ = ["feasible_app"]

feasible_app = typer.Typer(
    help="Feasible force and moment sets, meshes and figures.\n\n"
    "The sets of the paper's Fig. 4: polytopes with a proven error bound, meshes, figures.",
    no_args_is_help=True,
    rich_markup_mode=None,
)
app.add_typer(feasible_app, name="feasible-set")

# Kept here (not imported from the library) so that --help needs no solver import.
SLICES = ("none", "hover")
METHODS = ("closed-form", "socp")
MESH_FORMATS = ("stl", "ply", "obj", "glb")
TABLE_FORMATS = ("csv", "json")
#: Static figures (matplotlib) and the interactive page (plotly, ``--format html``).
FIG_SUFFIXES = (".png", ".pdf", ".svg", ".html")
FIG_FORMATS = tuple(x[1:] for x in FIG_SUFFIXES)
#: Strided wrench samples drawn by ``plot --wrenches`` (:data:`smqtool.report.feasible_plot.WRENCH_POINTS`,
#: kept here so that --help needs no matplotlib import; a test checks they agree).
WRENCH_POINTS = 20_000
#: File name of the figure in ``plot --out FOLDER`` (+ ``.<format>``).
FIGURE_NAME = "feasible-sets"

DesignArg = Annotated[str, typer.Argument(help="Design YAML file, or the name of a bundled design.")]
# Integers are parsed here (not by typer) so that a bad value is one "error:" line, exit 2.
DirectionsOpt = Annotated[
    str,
    typer.Option("--directions", metavar="N", help="Support directions per set (half uniform, half refined); >= 8."),
]
RefineOpt = Annotated[
    str, typer.Option("--refine", metavar="N", help="Sandwich refinement rounds (0 = uniform directions only).")
]
SliceOpt = Annotated[
    str, typer.Option("--slice", help="none: projections U_f, U_tau; hover: the other block held at G (SOCP).")
]
DpiOpt = Annotated[str, typer.Option("--dpi", metavar="N", help="Raster resolution [dots per inch], 10 to 1200.")]
MethodOpt = Annotated[str, typer.Option("--method", help="Support function of the projections: closed-form or socp.")]


def _choice(name: str, value: str, allowed: tuple[str, ...]) -> str:
    if value not in allowed:
        raise bad_option(name, f"must be one of {', '.join(allowed)} (got {value!r})")
    return value


def _int(name: str, text: str) -> int:
    try:
        return int(text)
    except ValueError:
        raise bad_option(name, f"must be an integer (got {text!r})") from None


def _resolution(directions: str, refine: str) -> tuple[int, int]:
    n, r = _int("--directions", directions), _int("--refine", refine)
    if n <= 0:
        raise bad_option("--directions", f"must be a positive integer (got {n})")
    if n < 8:
        raise bad_option("--directions", f"must be at least 8 (got {n})")
    from smqtool.wrenchset.polytopes.force_moment_sets import DEFAULT_DIRECTIONS, MAX_DIRECTIONS

    if n > MAX_DIRECTIONS:
        raise BudgetError(
            "--directions",
            f"{n:,} support directions exceed the limit of {MAX_DIRECTIONS:,}:"
            f" use fewer (default {DEFAULT_DIRECTIONS:,})",
        )
    if r < 0:
        raise bad_option("--refine", f"must be >= 0 (got {r})")
    return n, r


def figure_path(out: Path, fig_format: str | None) -> Path:
    """The figure file of ``plot --out OUT [--format F]``, checked writable (nothing is created yet).

    ``OUT`` is a folder (the figure is ``feasible-sets.<F>`` in it), unless it ends in a figure suffix and is not
    an existing folder: then it is the figure file itself (the option's former meaning), in the format of its suffix.
    The format ``html`` is the interactive page (rotatable meshes, :func:`smqtool.report.interactive.wrench_view`).
    """
    if fig_format is not None:
        _choice("--format", fig_format, FIG_FORMATS)
    if out.suffix.lower() in FIG_SUFFIXES and not out.is_dir():
        if fig_format is not None and out.suffix.lower() != "." + fig_format:
            raise bad_option("--format", f"{fig_format} contradicts the figure file name {one_line(str(out))}")
        check_output_file(out)
        return out
    check_output_folder(out)
    return out / f"{FIGURE_NAME}.{fig_format or 'png'}"


@contextmanager
def _progress(active: bool, total: int) -> Iterator[Callable[[str, int], None] | None]:
    """A rich progress bar on stderr for the SOCP path (one task per set)."""
    if not active:
        yield None
        return
    with Progress(
        TextColumn("{task.description}"),
        BarColumn(),
        MofNCompleteColumn(),
        TimeElapsedColumn(),
        console=err_console,
        transient=True,
        disable=not err_console.is_terminal,  # a non-terminal would get a stray empty line
    ) as bar:
        tasks: dict[str, Any] = {}

        def update(block: str, done: int) -> None:
            if block not in tasks:
                tasks[block] = bar.add_task(f"SOCP support, {block} set", total=total)
            bar.update(tasks[block], completed=min(done, total))

        yield update


def _build(platform: Platform, directions: int, refine: int, slice_: str, method: str) -> FeasibleSets:
    from smqtool.wrenchset.polytopes.force_moment_sets import expected_solves, feasible_sets

    with _progress(slice_ == "hover" or method == "socp", expected_solves(directions)) as cb:
        return feasible_sets(platform, directions=directions, refine=refine, slice=slice_, method=method, progress=cb)


def summary(platform: Platform, sets: FeasibleSets, source: str, refine: int) -> dict[str, Any]:
    """The ``compute --json`` document (stable keys, README "feasible-set")."""
    from smqtool.wrenchset.polytopes.export import set_to_dict
    from smqtool.wrenchset.queries import summarise

    rep = summarise(platform, sets)
    out: dict[str, Any] = {
        "design": platform.name,
        "source": source,
        "slice": sets.slice,
        "method": sets.method,
        "directions": sets.force.directions,
        "refine": refine,
        "G": (sets.G + 0.0).tolist(),
        "G_feasible": rep.G_feasible,
        "G_in_interior": rep.G_in_interior,
        "full_dimensional": rep.full_dimensional,
        "hover_margin_N": rep.hover_margin.value,
        "hover_margin_lower_bound_N": rep.hover_margin.lower if rep.hover_margin.lower > float("-inf") else None,
        "characteristic_length_m": rep.hover_margin.length,
        "sets": {},
    }
    for block in ("force", "moment"):
        d = set_to_dict(sets.set(block), with_polytopes=False)
        bm = rep.block_margin(block)
        d["G_point"] = (sets.G_block(block) + 0.0).tolist()
        d["G_margin"] = {"lower": bm.lower, "upper": bm.upper}
        out["sets"][block] = d
    return out


def _render(doc: dict[str, Any]) -> None:
    console.print(
        f"[bold]{safe(doc['design'])}[/bold] feasible sets ({safe(doc['slice'])} slice, "
        f"{safe(doc['method'])} support, {doc['directions']} directions)"
    )
    t = Table(title_justify="left")
    for h in ("quantity", "force set", "moment set"):
        t.add_column(h)
    sets = [doc["sets"]["force"], doc["sets"]["moment"]]
    pw = {"volume": "^3", "area": "^2", "length": "", "point": ""}

    def row(label: str, fmt: Callable[[dict[str, Any]], str]) -> None:
        t.add_row(safe(label), *(safe(fmt(s)) for s in sets))

    row("set", lambda s: s["set"])
    row("dimension", lambda s: f"{s['dimension']}" + (f" (planar, normal {_vec(s['normal'])})" if s["normal"] else ""))
    row(
        "measure inner … outer",
        lambda s: f"{s['measure']} {s['measure_inner']:.5g} … {s['measure_outer']:.5g} [{s['unit']}]{pw[s['measure']]}",
    )
    row("diameter", lambda s: f"{s['diameter']:.4g} [{s['unit']}]")
    row("Hausdorff bound", lambda s: f"{s['hausdorff_bound']:.3g} [{s['unit']}] = {100 * s['relative_bound']:.3f}%")
    row("G point", lambda s: f"{_vec(s['G_point'])} [{s['unit']}]")
    row(
        "G margin lower … upper", lambda s: f"{s['G_margin']['lower']:.4g} … {s['G_margin']['upper']:.4g} [{s['unit']}]"
    )
    console.print(t)
    where = "interior" if doc["full_dimensional"] else "relative interior"
    console.print(f"G feasible (allocation): {doc['G_feasible']}; G in the {where}: {doc['G_in_interior']}")
    console.print(
        f"hover margin {doc['hover_margin_N']:.4g} N (wrench metric (u_f, u_tau/L), "
        f"L = {doc['characteristic_length_m']:.4g} m)"
    )
    for f in doc.get("files", []):
        console.print(f"wrote {safe(f)}", soft_wrap=True)


def _vec(v: list[float]) -> str:
    return "[" + ", ".join(f"{x + 0.0:.4g}" for x in v) + "]"


@feasible_app.command("compute", cls=SmqCommand)
def compute_cmd(
    design: DesignArg,
    directions: DirectionsOpt = "1000",
    refine: RefineOpt = "4",
    slice_: SliceOpt = "none",
    method: MethodOpt = "closed-form",
    json_out: Annotated[bool, typer.Option("--json", help="Print the summary as JSON (stable keys).")] = False,
    out: Annotated[
        Path | None, typer.Option("--out", help="Directory for meshes and vertex/half-space tables.")
    ] = None,
    mesh_format: Annotated[str, typer.Option("--format", help="Mesh format: stl, ply, obj or glb.")] = "stl",
    table_format: Annotated[str, typer.Option("--tables", help="Vertex/half-space tables: csv or json.")] = "csv",
) -> None:
    """Compute the sets: volumes, error bounds, G inside, margins.

    Volumes, Hausdorff bounds, whether G is inside, margins; optionally write meshes and tables (--out).
    """
    _choice("--slice", slice_, SLICES)
    _choice("--method", method, METHODS)
    _choice("--format", mesh_format, MESH_FORMATS)
    _choice("--tables", table_format, TABLE_FORMATS)
    n_dir, n_ref = _resolution(directions, refine)
    if out is not None:
        check_output_folder(out)
    from smqtool.io.loader import load_design

    d = load_design(design)
    sets = _build(d.platform, n_dir, n_ref, slice_, method)
    doc = summary(d.platform, sets, str(d.path), n_ref)
    if out is not None:
        from smqtool.wrenchset.polytopes.export import export_sets

        doc["files"] = [str(p) for p in export_sets(sets, out, mesh_format, table_format)]
    if json_out:
        print_json(doc)
    else:
        print_inputs({"design": d.path})
        _render(doc)


@feasible_app.command("plot", cls=SmqCommand)
def plot_cmd(
    design: DesignArg,
    out: Annotated[
        Path,
        typer.Option(
            "--out",
            help=f"Output folder: the figure is {FIGURE_NAME}.<format> in it. (Also accepted, as before: a figure "
            "file name ending in .png, .pdf, .svg or .html that is not an existing folder.)",
        ),
    ],
    directions: DirectionsOpt = "1000",
    refine: RefineOpt = "4",
    slice_: SliceOpt = "none",
    method: MethodOpt = "closed-form",
    wrenches: Annotated[
        Path | None,
        typer.Option(
            "--wrenches",
            help="CSV of t,u_f1,u_f2,u_f3,u_tau1,u_tau2,u_tau3 to overlay, each row allocated (fast solver). "
            f"A file over {WRENCH_POINTS:,} rows is drawn decimated: every k-th row (k = ceil(rows / "
            f"{WRENCH_POINTS:,})) and every infeasible row; the figure's title says so.",
        ),
    ] = None,
    dpi: DpiOpt = "100",
    fig_format: Annotated[
        str | None,
        typer.Option(
            "--format",
            help="Figure format: png, pdf or svg (default png); html: an interactive page (rotatable 3-D meshes of "
            "the inner and outer bounds, G, the wrenches with hover text), one file that works offline.",
        ),
    ] = None,
) -> None:
    """Plot the sets in 3-D and in sections, wrenches overlaid.

    A figure in the style of the paper's Fig. 4: force and moment sets in 3-D and in sections
    through G, G marked, the rows of --wrenches overlaid.
    """
    _choice("--slice", slice_, SLICES)
    _choice("--method", method, METHODS)
    n_dir, n_ref = _resolution(directions, refine)
    figure = figure_path(out, fig_format)
    n_dpi = parse_dpi(dpi)
    assert n_dpi is not None
    from smqtool.io.loader import load_design
    from smqtool.wrenchset.wrench_file import load_wrench_csv

    if wrenches is not None and wrenches.is_dir():
        raise bad_option("--wrenches", f"{one_line(str(wrenches)) or repr(str(wrenches))} is a folder, not a CSV file")
    samples = load_wrench_csv(wrenches) if wrenches is not None else None
    d = load_design(design)
    sets = _build(d.platform, n_dir, n_ref, slice_, method)
    drawn = None
    if samples is not None:
        from smqtool.allocation import allocate_batch
        from smqtool.report.feasible_plot import decimate_samples

        batch = allocate_batch(d.platform, samples.U)
        drawn = decimate_samples(samples, batch.feasible)
    if figure.suffix.lower() == ".html":
        path = _write_page(d.platform, sets, figure, None if samples is None else (samples.t, batch))
    else:
        from smqtool.report.feasible_plot import plot_feasible_sets
        from smqtool.report.figure_io import save_figure

        fig = (
            plot_feasible_sets(sets)
            if drawn is None
            else plot_feasible_sets(sets, drawn.samples, drawn.inside, note=drawn.note)
        )
        path = save_figure(fig, figure, dpi=n_dpi)
    print_inputs({"design": d.path} | ({"wrench": wrenches} if wrenches is not None else {}))
    msg = f"wrote {path}"
    if samples is not None and drawn is not None:
        msg += f" ({int(batch.feasible.sum())} of {len(batch.feasible)} wrench samples feasible"
        if batch.undecided.any():
            msg += f", {int(batch.undecided.sum())} undecided, drawn as infeasible"
        msg += ")" if drawn.note is None or path.suffix == ".html" else f"; {drawn.note})"
    console.print(safe(msg), soft_wrap=True)


def _write_page(platform: Platform, sets: FeasibleSets, path: Path, allocated: tuple[Any, Any] | None) -> Path:
    """The interactive page of ``plot --format html``: the sets' meshes, G and the allocated wrenches, atomically."""
    from smqtool._atomic import write_text_atomic
    from smqtool.report.interactive import allocation_orbit, html_page, wrench_view

    orbit = None if allocated is None else allocation_orbit(platform, allocated[0], allocated[1])
    title = f"{sets.design}: feasible force and moment sets ({sets.slice} slice, {sets.method})"
    return write_text_atomic(path, html_page(title, [(title, wrench_view(sets, orbit, title=title))]))
