"""Figure of the feasible force and moment sets in the manner of the paper's Fig. 4 (Section III-B).

Top row: the force set and the moment set as shaded 3-D surfaces (the inner
polytope; the outer one is within the stated Hausdorff bound of it), the
hover wrench G marked with a cross, optional wrench samples drawn as green dots
(feasible), orange triangles (feasible, allocation saturated) or red crosses
(infeasible). Bottom row: 2-D cross-sections through G (inner polytope solid,
outer dashed): the force set in the N-D plane, the moment set in its own plane
when it is planar (S2Q) and in the roll-pitch plane otherwise, with the same
wrench samples projected onto the section's plane. Axes are in F_O (NED); the
D axis points down the page, as in the world. Fixed layout (no
``tight_layout``: with 3-D axes it costs more than the drawing itself).

A wrench sample is "feasible" when the whole 6-D wrench is in U (allocation
exists); a sample whose force lies inside U_f can still be infeasible because
of its moment, and is drawn as infeasible in both panels. The plot uses
matplotlib's object API (``Figure``), never pyplot, so importing this module
does not touch the global backend; the caller saves the figure
(:func:`smqtool.report.figure_io.save_figure`).

Long wrench files are drawn decimated (:func:`decimate_samples`): every infeasible
sample, plus evenly strided samples up to about :data:`WRENCH_POINTS` (every k-th row
of the file, k = ceil(m / WRENCH_POINTS)); the title says so. A 10^6-row file is drawn
as about 20,000 points, not a million: the figure reads the same and takes a second
to draw instead of minutes. :func:`write_feasible_figure` writes ``feasible-set plot``'s file (this figure,
or the interactive page).
"""

from __future__ import annotations

from dataclasses import dataclass
from pathlib import Path
from typing import TYPE_CHECKING, cast

import numpy as np
import trimesh
from matplotlib.axes import Axes
from matplotlib.colors import LightSource
from matplotlib.figure import Figure
from matplotlib.ticker import MaxNLocator
from mpl_toolkits.mplot3d.art3d import Line3DCollection, Poly3DCollection
from mpl_toolkits.mplot3d.axes3d import Axes3D
from numpy.typing import NDArray

from smqtool.limits import WRENCH_POINTS
from smqtool.report.simulation.display import sample_index
from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
from smqtool.wrenchset.polytopes.polytope import Polytope, SetApproximation
from smqtool.wrenchset.wrench_file import WrenchSamples

if TYPE_CHECKING:
    from smqtool.allocation.batch import BatchAllocation
    from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["FIGURE_DPI", "WRENCH_POINTS", "SampleDecimation", "decimate_samples", "plot_feasible_sets",
           "write_feasible_figure"]  # fmt: skip

#: Raster resolution of the ``feasible-set plot`` figure unless ``--dpi`` is given [dots per inch].
FIGURE_DPI = 100


_AXES = ("N", "E", "D")
#: Axis symbols in plain text (no mathtext: parsing it costs ~0.2 s per process), e.g. "f_N [N]", "τ_E [N m]".
_SYM = {"force": "f", "moment": "\u03c4"}
_UNIT = {"force": "N", "moment": "N m"}
_COL = {"inner": "tab:blue", "outer": "tab:orange"}
#: Light from the upper left, in front of the viewer: the sets' facets are shaded by their orientation.
_LIGHT = LightSource(azdeg=315, altdeg=35)


@dataclass(frozen=True)
class SampleDecimation:
    """The wrench samples to draw out of a long file (:func:`decimate_samples`).

    Attributes
    ----------
    samples : WrenchSamples
        The kept rows, in file order (t [s], U (p, 6), F_O at x_c [N, N m]).
    inside : ndarray of bool, shape (p,)
        Membership of each kept row.
    total : int
        Rows of the file m.
    stride : int
        Every ``stride``-th row is kept (1: all of them); every infeasible row is kept too.
    """

    samples: WrenchSamples
    inside: NDArray[np.bool_]
    total: int
    stride: int

    @property
    def note(self) -> str | None:
        """What was drawn, for the figure's title and the command's message; None when every row was."""
        if self.stride == 1:
            return None
        bad = int((~self.inside).sum())
        return (
            f"{len(self.inside):,} of {self.total:,} wrench samples drawn: one row in every {self.stride} "
            f"and all {bad:,} infeasible ones"
        )


def decimate_samples(
    samples: WrenchSamples, inside: NDArray[np.bool_], max_points: int = WRENCH_POINTS
) -> SampleDecimation:
    """Keep every infeasible sample and every k-th row (k = ceil(m / max_points)) for drawing.

    Parameters
    ----------
    samples : WrenchSamples
        m rows (t [s], U (m, 6), F_O at x_c [N, N m]).
    inside : ndarray of bool, shape (m,)
        Membership of each row in the feasible set.
    max_points : int
        About this many strided rows are kept (all m when m <= max_points).

    Returns
    -------
    SampleDecimation
    """
    m = len(inside)
    idx = sample_index(m, max_points, ~inside)
    stride = max(1, int(np.ceil(m / max_points)))
    kept = WrenchSamples(t=samples.t[idx], U=samples.U[idx], source=samples.source)
    return SampleDecimation(samples=kept, inside=inside[idx], total=m, stride=stride)


def _label(block: str, k: int) -> str:
    return f"{_SYM[block]}_{_AXES[k]} [{_UNIT[block]}]"


def _sample_groups(
    inside: NDArray[np.bool_], saturated: NDArray[np.bool_] | None
) -> list[tuple[NDArray[np.bool_], dict[str, object]]]:
    """The wrench samples by kind, each with its marker: feasible, saturated (feasible), infeasible (drawn last)."""
    sat = np.zeros_like(inside) if saturated is None else saturated & inside
    groups: list[tuple[NDArray[np.bool_], dict[str, object]]] = [
        (inside & ~sat, {"s": 6, "c": "tab:green", "label": "wrench: feasible"}),
        (sat, {"s": 18, "marker": "^", "c": "tab:orange", "label": "wrench: saturated"}),
        (~inside, {"s": 36, "marker": "x", "c": "tab:red", "linewidths": 1.5, "label": "wrench: infeasible"}),
    ]
    return [(mask, kw) for mask, kw in groups if mask.any()]


def _draw_3d(
    ax: Axes3D,
    s: SetApproximation,
    block: str,
    g: FloatArray,
    pts: FloatArray | None,
    inside: NDArray[np.bool_] | None,
    saturated: NDArray[np.bool_] | None = None,
) -> None:
    poly = s.inner
    if len(poly.faces):
        ax.add_collection3d(
            Poly3DCollection(
                poly.vertices[poly.faces],
                facecolors=_COL["inner"],
                alpha=0.45,
                edgecolor="none",
                shade=s.dimension == 3,
                lightsource=_LIGHT,
            )
        )
    elif len(poly.vertices) == 2:
        ax.add_collection3d(Line3DCollection([poly.vertices], colors=_COL["inner"], linewidths=3))
    allp = [poly.vertices, g[None]]
    ax.scatter(*g, marker="x", s=90, c="k", linewidths=2, label="G (hover)", depthshade=False)
    if pts is not None and inside is not None:
        for mask, kw in _sample_groups(inside, saturated):
            ax.scatter(*pts[mask].T, depthshade=False, **kw)
        allp.append(pts)
    P = np.vstack(allp)
    lo, hi = P.min(axis=0), P.max(axis=0)
    span = max(float((hi - lo).max()), 1e-9)
    half = np.maximum(0.5 * (hi - lo), 0.2 * span) + 0.05 * span  # a flat set still gets a readable box
    mid = 0.5 * (lo + hi)
    lo, hi = mid - half, mid + half
    ax.set_xlim(lo[0], hi[0])
    ax.set_ylim(lo[1], hi[1])
    ax.set_zlim(hi[2], lo[2])  # D down the page
    ax.set_box_aspect(hi - lo)
    for k, setter in enumerate((ax.set_xlabel, ax.set_ylabel, ax.set_zlabel)):
        setter(_label(block, k), fontsize=8)
    for axis in (ax.xaxis, ax.yaxis, ax.zaxis):
        axis.set_major_locator(MaxNLocator(5))  # fewer ticks: legible at 90 dpi, and each tick costs a text layout
    ax.tick_params(labelsize=7)
    shape = {3: "volume", 2: "planar", 1: "segment", 0: "point"}[s.dimension]
    ax.set_title(
        f"{s.name} set ({shape}), F_O, NED\nHausdorff bound {s.hausdorff_bound:.3g} {s.unit} "
        f"({100 * s.relative_bound:.2f}% of diameter)",
        fontsize=9,
    )
    ax.legend(fontsize=7, loc="upper left")


def _section(poly: Polytope, origin: FloatArray, normal: FloatArray) -> FloatArray:
    """Boundary segments of a solid polytope cut by a plane, shape (k, 2, 3)."""
    mesh = trimesh.Trimesh(poly.vertices, poly.faces, process=False)
    seg = trimesh.intersections.mesh_plane(mesh, plane_normal=normal, plane_origin=origin)
    return np.asarray(seg, dtype=float).reshape(-1, 2, 3)


def _draw_2d(
    ax: Axes,
    s: SetApproximation,
    block: str,
    g: FloatArray,
    pts: FloatArray | None = None,
    inside: NDArray[np.bool_] | None = None,
    saturated: NDArray[np.bool_] | None = None,
) -> None:
    if s.dimension == 2 and s.normal is not None:
        k_n = int(np.argmax(np.abs(s.normal)))
        axis_aligned = abs(s.normal[k_n]) > 1 - 1e-9
        keep = [k for k in range(3) if k != k_n]
        for kind, poly, ls in (("inner", s.inner, "-"), ("outer", s.outer, "--")):
            if axis_aligned:
                ring = poly.vertices[:, keep]
            else:
                ring = (poly.vertices - s.origin) @ s.basis
            ring = np.vstack([ring, ring[:1]])
            ax.plot(ring[:, 0], ring[:, 1], ls, color=_COL[kind], lw=1.2, label=f"{kind} polygon")
        gp = g[keep] if axis_aligned else (g - s.origin) @ s.basis
        if axis_aligned:
            ax.set_xlabel(_label(block, keep[0]), fontsize=8)
            ax.set_ylabel(_label(block, keep[1]), fontsize=8)
            if keep[1] == 2:
                ax.invert_yaxis()
        else:
            ax.set_xlabel(f"in-plane axis {np.round(s.basis[:, 0], 3).tolist()} [{s.unit}]", fontsize=8)
            ax.set_ylabel(f"in-plane axis {np.round(s.basis[:, 1], 3).tolist()} [{s.unit}]", fontsize=8)
        title = f"{s.name} set: its plane (normal {np.round(s.normal, 3).tolist()})"
    elif s.dimension == 3:
        cut = 1 if block == "force" else 2  # N-D plane for forces, roll-pitch plane for moments
        keep = [k for k in range(3) if k != cut]
        nrm = np.eye(3)[cut]
        for kind, poly, ls in (("inner", s.inner, "-"), ("outer", s.outer, "--")):
            seg = _section(poly, g, nrm)[:, :, keep]  # (k, 2, 2): one line with NaN breaks, not k lines
            path = np.concatenate([seg, np.full((len(seg), 1, 2), np.nan)], axis=1).reshape(-1, 2)
            ax.plot(path[:, 0], path[:, 1], ls, color=_COL[kind], lw=1.2, label=f"{kind} polytope")
        gp = g[keep]
        ax.set_xlabel(_label(block, keep[0]), fontsize=8)
        ax.set_ylabel(_label(block, keep[1]), fontsize=8)
        if keep[1] == 2:
            ax.invert_yaxis()
        axis_aligned = True
        title = f"{s.name} set: section {_SYM[block]}_{_AXES[cut]} = {g[cut] + 0.0:.3g} {s.unit} (through G)"
    else:
        ax.set_axis_off()
        ax.set_title(f"{s.name} set is {'a segment' if s.dimension == 1 else 'a point'}", fontsize=9)
        return
    if pts is not None and inside is not None:  # projected onto the section's plane (all samples, not only on it)
        proj = pts[:, keep] if s.dimension == 3 or axis_aligned else (pts - s.origin) @ s.basis
        for mask, kw in _sample_groups(inside, saturated):
            kw = dict(kw, label=f"{kw['label']} (projected)")
            ax.scatter(proj[mask, 0], proj[mask, 1], **kw)  # type: ignore[arg-type]
    ax.plot(gp[0], gp[1], "kx", ms=9, mew=2, label="G (hover)")
    ax.set_aspect("equal", adjustable="datalim")
    ax.grid(alpha=0.3)
    ax.xaxis.set_major_locator(MaxNLocator(7))
    ax.yaxis.set_major_locator(MaxNLocator(7))
    ax.tick_params(labelsize=7)
    ax.set_title(title, fontsize=9)
    ax.legend(fontsize=7)


def plot_feasible_sets(
    sets: FeasibleSets,
    wrenches: WrenchSamples | None = None,
    inside: NDArray[np.bool_] | None = None,
    saturated: NDArray[np.bool_] | None = None,
    note: str | None = None,
) -> Figure:
    """The Fig.-4 style figure of ``sets`` (computed by :func:`smqtool.wrenchset.polytopes.force_moment_sets`).

    Parameters
    ----------
    sets : FeasibleSets
    wrenches : WrenchSamples, optional
        Wrench samples to overlay (their force and moment parts).
    inside : ndarray of bool, shape (m,), optional
        Membership of each sample in the feasible set (required with ``wrenches``).
    saturated : ndarray of bool, shape (m,), optional
        Samples whose allocation is on a constraint (drawn as orange triangles when feasible).
    note : str, optional
        A second title line, e.g. :attr:`SampleDecimation.note`.

    Returns
    -------
    Figure
        11 x 9.5 inches; save it with :func:`smqtool.report.figure_io.save_figure`.
    """
    fig = Figure(figsize=(11, 9.5))
    fig.subplots_adjust(left=0.06, right=0.98, bottom=0.06, top=0.90, wspace=0.22, hspace=0.25)
    which = "hover slices" if sets.slice == "hover" else "projections"
    title = f"{sets.design}: feasible force and moment sets ({which}, {sets.method})"
    fig.suptitle(title if note is None else f"{title}\n{note}", fontsize=11)
    for col, block in enumerate(("force", "moment")):
        s = sets.set(block)
        g = sets.G_block(block)
        pts = None if wrenches is None else wrenches.U[:, :3] if block == "force" else wrenches.U[:, 3:]
        ax3 = cast(Axes3D, fig.add_subplot(2, 2, 1 + col, projection="3d", computed_zorder=False))  # samples on top
        _draw_3d(ax3, s, block, g, pts, inside, saturated)
        _draw_2d(fig.add_subplot(2, 2, 3 + col), s, block, g, pts, inside, saturated)
    return fig


def write_feasible_figure(
    platform: Platform,
    sets: FeasibleSets,
    path: Path,
    dpi: int | None,
    samples: WrenchSamples | None = None,
    batch: BatchAllocation | None = None,
) -> tuple[Path, str | None]:
    """Write the figure of ``feasible-set plot``: a static one (by ``path``'s suffix) or the interactive page.

    Parameters
    ----------
    platform : Platform
    sets : FeasibleSets
    path : Path
        ``.png``, ``.pdf``, ``.svg`` (:func:`plot_feasible_sets`, decimated wrenches) or ``.html``
        (rotatable meshes, G and every wrench allocated, :func:`smqtool.report.interactive.wrench_view`).
    dpi : int or None
        Raster resolution [dots per inch]; None: :data:`FIGURE_DPI`.
    samples : WrenchSamples, optional
        Wrenches to overlay, with ``batch`` (:func:`smqtool.allocation.allocate_batch` of ``samples.U``).
    batch : BatchAllocation, optional

    Returns
    -------
    (Path, str or None)
        The file written (atomically) and the decimation note (None when every sample is drawn).
    """
    from smqtool._atomic import write_text_atomic
    from smqtool.report.figure_io import save_figure
    from smqtool.report.interactive import allocation_orbit, html_page, wrench_view

    drawn = decimate_samples(samples, batch.feasible) if samples is not None and batch is not None else None
    note = drawn.note if drawn is not None else None
    if path.suffix.lower() == ".html":
        orbit = None if samples is None or batch is None else allocation_orbit(platform, samples.t, batch)
        title = f"{sets.design}: feasible force and moment sets ({sets.slice} slice, {sets.method})"
        return write_text_atomic(path, html_page(title, [(title, wrench_view(sets, orbit, title=title))])), note
    fig = (
        plot_feasible_sets(sets) if drawn is None else plot_feasible_sets(sets, drawn.samples, drawn.inside, note=note)
    )
    return save_figure(fig, path, dpi=FIGURE_DPI if dpi is None else dpi), note
