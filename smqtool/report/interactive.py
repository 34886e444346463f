"""Interactive 3-D views (plotly) of every report: the feasible sets, the wrench orbit, the flown path.

One function per view, called by every command that shows it:

- :func:`wrench_view`: U_f and U_tau as rotatable meshes (inner polytope solid, outer one
  translucent: the set lies between them), the hover wrench G, and optionally a wrench orbit
  inside them, each sample coloured by its utilisation, infeasible samples as red crosses, and
  hover text with t, the utilisation and the limiting quadrotor (``feasible-set plot --format
  html``, ``certify-trajectory --out``, the ``simulate``/``run`` report);
- :func:`path_view`: the flown path of the tracked point against the reference (``simulate``/``run``);
- :func:`compare_view`: several designs' sets overlaid, one legend entry per design that toggles
  all of its traces (``compare --out``).

The orbit's samples come from :func:`certification_orbit` or :func:`simulation_orbit` (a
:class:`WrenchOrbit`). :func:`html_page` makes a one-file page that works offline: plotly.js is
embedded inline once (about 4.8 MB), and every view is a ``div`` of class ``smq-view``. Axes
are in F_O (NED) with the D axis reversed, so that "down" is down on screen as in the world.
This module only presents: it takes data and returns figures or HTML text; the caller writes them.
"""

from __future__ import annotations

import html
from collections.abc import Sequence
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any

import numpy as np
from numpy.typing import NDArray

from smqtool.report.simulation.display import sample_index

if TYPE_CHECKING:
    import plotly.graph_objects as go

    from smqtool.allocation.batch import BatchAllocation
    from smqtool.model.platform import Platform
    from smqtool.simulation.result import SimulationResult
    from smqtool.trajectory.certify import Certification
    from smqtool.wrenchset.polytopes.force_moment_sets import FeasibleSets
    from smqtool.wrenchset.polytopes.polytope import SetApproximation

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = [
    "ORBIT_POINTS",
    "VIEW_CLASS",
    "WrenchOrbit",
    "allocation_orbit",
    "certification_orbit",
    "compare_view",
    "html_page",
    "path_view",
    "plotly_script",
    "simulation_orbit",
    "view_div",
    "wrench_view",
]

#: Orbit (and path) samples drawn at most, besides every infeasible one: a 20 s run at 500 Hz is decimated.
ORBIT_POINTS = 4000
#: CSS class of every view's ``div`` (the browser test finds the views by it).
VIEW_CLASS = "smq-view"
_AXES = ("N", "E", "D")
_SYM = {"force": "f", "moment": "\u03c4"}
_UNIT = {"force": "N", "moment": "N m"}
#: One colour per design (plotly's default cycle); the inner/outer meshes of one design share it.
_PALETTE = ("#1f77b4", "#ff7f0e", "#2ca02c", "#d62728", "#9467bd", "#8c564b", "#e377c2", "#7f7f7f")
#: Ticks per 3-D axis at most: each label is turned into triangles in JavaScript when a scene opens
#: (plotly's WebGL axes), the largest part of a report's opening time after shader compilation.
_TICKS = 5
#: The figure's height [px]; its width follows the page (``responsive``), so 1280 px wide windows never scroll.
VIEW_HEIGHT = 560


@dataclass(frozen=True)
class WrenchOrbit:
    """Wrench samples to draw inside the sets.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Sample times [s].
    U : ndarray, shape (m, 6)
        Wrenches ``[u_f, u_tau]`` in F_O at x_c [N, N m].
    utilisation : ndarray, shape (m,)
        Colour of each sample [-]: 0 idle, 1 a quadrotor on its thrust or joint limit (clipped to [0, 1]).
    feasible : ndarray of bool, shape (m,)
        False: drawn as a red cross.
    label : tuple of str
        Per sample, the hover line after t and the utilisation (the limiting quadrotor and its limit).
    name : str
        Legend entry of the orbit, e.g. "task wrench U_d(t)".
    """

    t: FloatArray
    U: FloatArray
    utilisation: FloatArray
    feasible: BoolArray
    label: tuple[str, ...]
    name: str


def _limiting(thrust_use: FloatArray, tilt_use: FloatArray, names: Sequence[str]) -> tuple[FloatArray, list[str]]:
    """Per sample the largest use [-] and "limiting: <quad> (<thrust|tilt>)"; shapes (m, n) -> (m,)."""
    both = np.stack([np.nan_to_num(thrust_use, nan=0.0), np.nan_to_num(tilt_use, nan=0.0)], axis=2)  # (m, n, 2)
    flat = both.reshape(both.shape[0], -1)
    k = flat.argmax(axis=1)
    use = flat[np.arange(flat.shape[0]), k]
    kinds = ("thrust", "tilt")
    return use, [f"limiting: {names[j // 2]} ({kinds[j % 2]})" for j in k]


def allocation_orbit(
    platform: Platform, t: FloatArray, batch: BatchAllocation, name: str = "wrench samples"
) -> WrenchOrbit:
    """Wrench samples allocated by :func:`smqtool.allocation.allocate_batch`, coloured by their largest use.

    Parameters
    ----------
    platform : Platform
    t : ndarray, shape (m,)
        Sample times [s].
    batch : BatchAllocation
        Its ``U`` (m, 6) [N, N m], ``feasible`` and ``thrust_use``/``tilt_use`` (m, n) [-].
    name : str
        Legend entry.
    """
    use, label = _limiting(batch.thrust_use, batch.tilt_use, [q.name for q in platform.quadrotors])
    label = [lab if ok else "infeasible: no allocation" for lab, ok in zip(label, batch.feasible, strict=True)]
    return WrenchOrbit(
        t=np.asarray(t, dtype=float), U=np.asarray(batch.U, dtype=float),
        utilisation=np.where(batch.feasible, np.clip(use, 0.0, 1.0), 1.0),
        feasible=np.asarray(batch.feasible, dtype=bool), label=tuple(label), name=name,
    )  # fmt: skip


def certification_orbit(platform: Platform, cert: Certification) -> WrenchOrbit:
    """The task's wrench orbit U_d(t) of a certification, coloured by ``cert.utilisation``.

    Hover text: the quadrotor with the largest thrust or tilt use at that sample (none where infeasible).
    """
    a = cert.allocation
    _, label = _limiting(a.thrust_use, a.tilt_use, [q.name for q in platform.quadrotors])
    label = [lab if ok else "infeasible: no allocation" for lab, ok in zip(label, cert.feasible, strict=True)]
    return WrenchOrbit(
        t=np.asarray(cert.t, dtype=float),
        U=np.asarray(cert.wrench.U, dtype=float),
        utilisation=np.clip(np.nan_to_num(cert.utilisation, nan=1.0, posinf=1.0), 0.0, 1.0),
        feasible=np.asarray(cert.feasible, dtype=bool),
        label=tuple(label),
        name="task wrench U_d(t)",
    )


def simulation_orbit(platform: Platform, result: SimulationResult) -> WrenchOrbit:
    """The commanded wrench U_cmd(t) of a simulation, coloured by the largest thrust or tilt use.

    Tilt use is the tilt over the joint range phi_i; infeasible control steps (the policy applied) are crosses.
    """
    s = result.series
    tilt_use = s.tilt / platform.joint_range[None, :]
    use, label = _limiting(s.thrust_use, tilt_use, result.quadrotor_names)
    return WrenchOrbit(
        t=s.t, U=s.U_cmd, utilisation=np.clip(use, 0.0, 1.0), feasible=~s.infeasible,
        label=tuple(label), name="commanded wrench U_cmd(t)",
    )  # fmt: skip


def _mesh(
    s: SetApproximation, which: str, color: str, group: str, scene: str, show: bool, opacity: float = 0.5
) -> go.BaseTraceType:
    """The inner (``opacity``) or outer (fainter) polytope of one set as a Mesh3d, or a line/point when degenerate."""
    import plotly.graph_objects as go

    poly = s.inner if which == "inner" else s.outer
    v = poly.vertices
    name = f"{group}: {which} bound" if group else f"{which} bound"
    common: dict[str, Any] = {"name": name, "legendgroup": group or which, "showlegend": show, "scene": scene}
    if len(poly.faces):
        return go.Mesh3d(
            x=v[:, 0], y=v[:, 1], z=v[:, 2], i=poly.faces[:, 0], j=poly.faces[:, 1], k=poly.faces[:, 2],
            color=color, opacity=opacity if which == "inner" else 0.12, flatshading=True, hoverinfo="skip",
            lighting={"ambient": 0.75, "diffuse": 0.5, "specular": 0.05, "roughness": 0.9}, **common,
        )  # fmt: skip
    return go.Scatter3d(x=v[:, 0], y=v[:, 1], z=v[:, 2], mode="lines+markers", line={"color": color, "width": 6},
                        marker={"size": 3, "color": color}, hoverinfo="skip", **common)  # fmt: skip


def _scene(titles: Sequence[str], points: FloatArray) -> dict[str, Any]:
    """A scene's layout: axis titles, D reversed (down is down), one length unit per axis over a readable box.

    The box holds ``points`` (shape (p, 3)); an axis along which they are flat (a planar set, a straight
    path) still spans at least a fifth of the longest one, so that the scene never degenerates to a line.
    """
    P = points[np.all(np.isfinite(points), axis=1)]
    lo, hi = (P.min(axis=0), P.max(axis=0)) if len(P) else (np.zeros(3), np.ones(3))
    span = max(float((hi - lo).max()), 1e-9)
    half = np.maximum(0.5 * (hi - lo), 0.2 * span) + 0.05 * span
    mid = 0.5 * (lo + hi)
    lo, hi = mid - half, mid + half
    axes = {
        f"{c}axis": {"title": {"text": titles[k]}, "nticks": _TICKS, "range": [float(lo[k]), float(hi[k])]}
        for k, c in enumerate("xyz")
    }
    axes["zaxis"]["range"] = [float(hi[2]), float(lo[2])]  # D down the screen
    ratio = (hi - lo) / (hi - lo).max()
    return axes | {
        "aspectmode": "manual", "aspectratio": {c: float(r) for c, r in zip("xyz", ratio, strict=True)},
        "camera": {"eye": {"x": 1.6, "y": 1.3, "z": 0.8}},
    }  # fmt: skip


def _block_titles(block: str) -> list[str]:
    return [f"{_SYM[block]}_{_AXES[k]} [{_UNIT[block]}]" for k in range(3)]


def _orbit_traces(orbit: WrenchOrbit, block: str, scene: str, first: bool) -> list[go.BaseTraceType]:
    """The orbit's samples (coloured by utilisation) and its infeasible ones (red crosses), decimated."""
    import plotly.graph_objects as go

    idx = sample_index(len(orbit.t), ORBIT_POINTS, ~orbit.feasible)
    P = orbit.U[idx, :3] if block == "force" else orbit.U[idx, 3:]
    text = [
        f"t = {orbit.t[i]:.3f} s<br>utilisation {100 * orbit.utilisation[i]:.1f}%<br>{html.escape(orbit.label[i])}"
        for i in idx
    ]
    ok = orbit.feasible[idx]
    traces: list[go.BaseTraceType] = []
    if ok.any():
        colorbar = {"title": {"text": "utilisation"}, "len": 0.6, "x": 1.0} if first else None
        traces.append(go.Scatter3d(
            x=P[ok, 0], y=P[ok, 1], z=P[ok, 2], mode="markers", name=orbit.name, legendgroup="orbit",
            showlegend=first, scene=scene, text=[t for t, o in zip(text, ok, strict=True) if o], hoverinfo="text",
            marker={"size": 3, "color": orbit.utilisation[idx][ok], "colorscale": "Viridis", "cmin": 0.0,
                    "cmax": 1.0, "showscale": first, "colorbar": colorbar},
        ))  # fmt: skip
    if (~ok).any():
        traces.append(go.Scatter3d(
            x=P[~ok, 0], y=P[~ok, 1], z=P[~ok, 2], mode="markers", name="infeasible samples",
            legendgroup="infeasible", showlegend=first, scene=scene, hoverinfo="text",
            text=[t for t, o in zip(text, ok, strict=True) if not o],
            marker={"size": 5, "symbol": "x", "color": "#d62728"},
        ))  # fmt: skip
    return traces


def _hover_point(g: FloatArray, scene: str, first: bool, unit: str) -> go.BaseTraceType:
    import plotly.graph_objects as go

    text = f"G (hover): [{g[0]:.4g}, {g[1]:.4g}, {g[2]:.4g}] {unit}"
    return go.Scatter3d(x=[g[0]], y=[g[1]], z=[g[2]], mode="markers", name="G (hover)", legendgroup="G",
                        showlegend=first, scene=scene, text=[text], hoverinfo="text",
                        marker={"size": 7, "symbol": "diamond", "color": "black"})  # fmt: skip


def _two_scenes(title: str, subtitles: tuple[str, str]) -> go.Figure:
    """An empty figure with a force scene (left) and a moment scene (right)."""
    from plotly.subplots import make_subplots

    fig = make_subplots(rows=1, cols=2, specs=[[{"type": "scene"}, {"type": "scene"}]], subplot_titles=subtitles,
                        horizontal_spacing=0.02)  # fmt: skip
    fig.update_layout(
        title={"text": html.escape(title).replace("&lt;br&gt;", "<br>")}, height=VIEW_HEIGHT,
        margin={"l": 0, "r": 0, "t": 70, "b": 0}, legend={"orientation": "h", "y": -0.02},
    )  # fmt: skip
    return fig


def _fit_scenes(fig: go.Figure, force: Sequence[FloatArray], moment: Sequence[FloatArray]) -> go.Figure:
    """Lay out the force scene around the ``force`` points and the moment scene around the ``moment`` ones."""
    fig.update_layout(scene=_scene(_block_titles("force"), np.vstack(force)),
                      scene2=_scene(_block_titles("moment"), np.vstack(moment)))  # fmt: skip
    return fig


def wrench_view(sets: FeasibleSets, orbit: WrenchOrbit | None = None, title: str | None = None) -> go.Figure:
    """U_f and U_tau as rotatable meshes, G, and optionally a wrench orbit inside them (two 3-D scenes).

    Parameters
    ----------
    sets : FeasibleSets
        From :func:`smqtool.wrenchset.polytopes.force_moment_sets.feasible_sets`; its inner and outer polytopes are
        drawn (the true set lies between them, within the Hausdorff bound in the scene's title).
    orbit : WrenchOrbit, optional
        Samples drawn as points coloured by utilisation, infeasible ones as red crosses (at most
        about :data:`ORBIT_POINTS` strided samples plus every infeasible one).
    title : str, optional
        Default: "<design>: feasible force and moment sets".

    Returns
    -------
    plotly.graph_objects.Figure
    """
    subtitles = tuple(
        f"{s.name} set, Hausdorff bound {s.hausdorff_bound:.3g} {s.unit}" for s in (sets.force, sets.moment)
    )
    title = title or f"{sets.design}: feasible force and moment sets"
    if orbit is not None and len(orbit.t) > ORBIT_POINTS:
        drawn = len(sample_index(len(orbit.t), ORBIT_POINTS, ~orbit.feasible))
        title += f"<br>{drawn:,} of {len(orbit.t):,} samples drawn: evenly strided, and every infeasible one"
    fig = _two_scenes(title, (subtitles[0], subtitles[1]))
    pts: list[list[FloatArray]] = [[], []]
    for k, block in enumerate(("force", "moment")):
        s, scene, first = sets.set(block), "scene" if k == 0 else "scene2", k == 0
        fig.add_trace(_mesh(s, "inner", "#1f77b4", "", scene, first, 0.5 if orbit is None else 0.25))
        fig.add_trace(_mesh(s, "outer", "#9ecae1", "", scene, first))  # a lighter blue: the two blend, not grey
        fig.add_trace(_hover_point(sets.G_block(block), scene, first, s.unit))
        pts[k] += [s.outer.vertices, sets.G_block(block)[None]]
        if orbit is not None:
            for tr in _orbit_traces(orbit, block, scene, first):
                fig.add_trace(tr)
            pts[k].append(orbit.U[:, 3 * k : 3 * k + 3])
    return _fit_scenes(fig, pts[0], pts[1])


def compare_view(names: Sequence[str], sets: Sequence[FeasibleSets]) -> go.Figure:
    """Several designs' U_f and U_tau overlaid: one colour and one legend entry (a toggle) per design.

    Each design's inner polytope is drawn translucent in its colour (the outer one is within the
    Hausdorff bound of ``feasible-set compute``, and would only blur the overlay), in its legend group:
    clicking the design's legend entry hides or shows it in both scenes.
    """
    fig = _two_scenes("Feasible force and moment sets (inner polytopes), overlaid: click a design to hide it",
                      ("force sets U_f", "moment sets U_tau"))  # fmt: skip
    pts: list[list[FloatArray]] = [[], []]
    for i, (name, fs) in enumerate(zip(names, sets, strict=True)):
        color = _PALETTE[i % len(_PALETTE)]
        for k, block in enumerate(("force", "moment")):
            scene = "scene" if k == 0 else "scene2"
            inner = _mesh(fs.set(block), "inner", color, name, scene, k == 0, 0.3)
            inner.update(name=name)
            fig.add_trace(inner)
            pts[k].append(fs.set(block).outer.vertices)
    return _fit_scenes(fig, pts[0], pts[1])


def path_view(result: SimulationResult) -> go.Figure:
    """The flown path of the tracked point against the reference, in F_O (NED, D reversed) [m]."""
    import plotly.graph_objects as go

    s = result.series
    idx = sample_index(len(s.t), ORBIT_POINTS)
    fig = go.Figure()
    for what, X, style in (("reference x_d", s.x_d, {"color": "#7f7f7f", "width": 5, "dash": "dash"}),
                           ("flown x", s.x, {"color": "#1f77b4", "width": 4})):  # fmt: skip
        P = np.where(np.isfinite(X[idx]), X[idx], np.nan)
        text = [f"t = {s.t[i]:.3f} s" for i in idx]
        fig.add_trace(go.Scatter3d(x=P[:, 0], y=P[:, 1], z=P[:, 2], mode="lines", name=what, line=style, text=text,
                                   hoverinfo="text+name"))  # fmt: skip
    m = result.metrics
    fig.update_layout(
        title={"text": html.escape(f"{m.design} on {m.task}: flown path against the reference")},
        height=VIEW_HEIGHT, margin={"l": 0, "r": 0, "t": 50, "b": 0}, legend={"orientation": "h", "y": -0.02},
        scene=_scene([f"{a} [m]" for a in _AXES], np.vstack([s.x[idx], s.x_d[idx]])),
    )  # fmt: skip
    return fig


#: Draws each view when it comes within 400 px of the window (a report with several 3-D views opens at
#: once, and each scene's WebGL set-up is paid when it is looked at); each view's figure is JSON in a
#: ``<script type="application/json">`` beside its ``div``.
_LAZY_JS = """document.addEventListener('DOMContentLoaded', function () {
  var cfg = {responsive: true, displaylogo: false};
  function draw(el) {
    if (el.dataset.drawn) return;
    el.dataset.drawn = '1';
    var fig = JSON.parse(document.getElementById(el.id + '-data').textContent);
    Plotly.newPlot(el, fig.data, fig.layout, cfg);
  }
  var plots = document.querySelectorAll('.VIEW_CLASS > .smq-plot');
  if (!('IntersectionObserver' in window)) { plots.forEach(draw); return; }
  var seen = new IntersectionObserver(function (entries) {
    entries.forEach(function (e) { if (e.isIntersecting) { seen.unobserve(e.target); draw(e.target); } });
  }, {rootMargin: '400px'});
  plots.forEach(function (el) { seen.observe(el); });
});""".replace("VIEW_CLASS", VIEW_CLASS)


def plotly_script() -> str:
    """plotly.js inline and the views' drawing script, as ``<script>`` elements (once per page, in its head).

    The page then needs no network (plotly.js's own attribution links, inside its code, are never loaded).
    """
    from plotly.offline import get_plotlyjs

    return f'<script type="text/javascript">{get_plotlyjs()}</script><script>{_LAZY_JS}</script>'


def view_div(fig: go.Figure, div_id: str) -> str:
    """One view: a ``div`` of class :data:`VIEW_CLASS` with the plot's ``div`` and the figure as JSON.

    Needs :func:`plotly_script` in the page's head, which draws it when it comes into sight.
    """
    data = fig.to_json().replace("</", "<\\/")  # no "</script>" inside the element ("\/" is "/" in JSON)
    return (
        f'<div class="{VIEW_CLASS}"><div id="{div_id}" class="smq-plot" style="width:100%;height:{VIEW_HEIGHT}px">'
        f'</div><script type="application/json" id="{div_id}-data">{data}</script></div>'
    )


def html_page(title: str, views: Sequence[tuple[str, go.Figure]], intro: str = "") -> str:
    """A one-file page with plotly.js inline and the ``views`` (heading, figure), one below the other.

    ``intro`` is trusted HTML put after the title (callers escape what they insert).
    """
    esc = html.escape
    body = "".join(f"<h2>{esc(h)}</h2>{view_div(f, f'view-{k}')}" for k, (h, f) in enumerate(views))
    return (
        f'<!DOCTYPE html>\n<html lang="en"><head><meta charset="utf-8"><title>{esc(title)}</title>'
        f"<style>body{{font-family:sans-serif;max-width:1200px;margin:1em auto;padding:0 1em;color:#222}}"
        f".{VIEW_CLASS}{{width:100%}} .note{{font-size:12px;color:#555}}</style>{plotly_script()}</head><body>"
        f"<h1>{esc(title)}</h1>{intro}{body}"
        '<p class="note">Drag to rotate, scroll to zoom, double-click to reset; click a legend entry to hide it. '
        "Axes in F_O (NED), D pointing down the screen. Generated by smqtool.</p></body></html>\n"
    )
