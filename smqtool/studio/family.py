"""Design families: a base design document plus parameter values -> one candidate design document.

The candidate is a plain mapping in the design-file schema (so it can be
validated by the design loader and written as YAML). Order of application:
``design.<path>`` scalars on the base document, then the layout (regular
polygon or collinear bar), joint-axis tilt, quadrotor fields, frame mass, and
last the frame model (frame mass and inertia from the final geometry).

Frame model (docs/studio.md): a hub of mass ``m_h`` with inertia ``J_h`` at the
centroid c of the attachment points, plus thin straight arms of ``rho`` kg per
metre. A polygon (or any base geometry) has one arm from c to each attachment
point; a bar is one rod between its end points. A thin rod of mass m from a to
b has inertia ``m/12 L^2 (I - u u^T)`` about its midpoint (u its unit
direction); the frame's mass, centre of mass and inertia about it follow by
the parallel-axis theorem.
"""

from __future__ import annotations

import copy
import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.studio.spec import FrameModel

FloatArray = NDArray[np.float64]

__all__ = ["candidate_doc", "frame_from_model", "polygon_positions", "bar_positions"]

_QUAD_FIELDS = ("mass", "inertia", "joint_axis", "joint_range_deg", "max_thrust")
_E3 = np.array([0.0, 0.0, 1.0])


def polygon_positions(n: int, circumradius: float) -> FloatArray:
    """Vertices of a regular n-gon in the N-E plane, the first on the North axis.

    Returns
    -------
    ndarray, shape (n, 3)
        Positions in F_O (NED) [m], centroid at the origin.
    """
    a = 2.0 * np.pi * np.arange(n) / n
    return _snap(np.column_stack([circumradius * np.cos(a), circumradius * np.sin(a), np.zeros(n)]), circumradius)


def _snap(x: FloatArray, scale: float) -> FloatArray:
    """Rounding noise (``|x| < 1e-13 scale``, e.g. cos(pi/2) = 6e-17) set to exactly 0; the rest :func:`tidy`."""
    return tidy(np.where(np.abs(x) < 1e-13 * scale, 0.0, x))


def tidy(x: FloatArray) -> FloatArray:
    """Generated numbers rounded to 15 significant digits (``0.6000000000000001`` -> ``0.6``).

    Applied to the numbers a candidate's generator computes (positions, joint axes, frame mass,
    centre of mass and inertia), before the document is evaluated: the design file written
    (``repr``, shortest round trip) is then short and is exactly the design that was evaluated.
    A relative change of at most 5e-15 (half a unit of the 15th digit).
    """
    a = np.asarray(x, dtype=float)
    return np.vectorize(lambda v: float(f"{v:.15g}"), otypes=[float])(a) if a.size else a


def bar_positions(n: int, spacing: float) -> FloatArray:
    """n equally spaced points on the N axis (the bar axis e1 of an S2Q), centred on the origin; (n, 3), F_O [m]."""
    x = (np.arange(n) - (n - 1) / 2.0) * spacing
    return tidy(np.column_stack([x, np.zeros(n), np.zeros(n)]))


def _rod(m: float, a: FloatArray, b: FloatArray) -> tuple[FloatArray, FloatArray]:
    """Midpoint [m] and inertia about it [kg m^2] of a thin rod of mass m from a to b."""
    d = b - a
    L = float(np.linalg.norm(d))
    u = d / L if L > 0 else np.zeros(3)
    return 0.5 * (a + b), m * L * L / 12.0 * (np.eye(3) - np.outer(u, u))


def frame_from_model(model: FrameModel, positions: FloatArray, bar: bool) -> tuple[float, FloatArray, FloatArray]:
    """Frame mass [kg], centre of mass (F_O) [m] and inertia about it [kg m^2] (module docstring).

    Parameters
    ----------
    model : FrameModel
    positions : ndarray, shape (n, 3)
        Attachment points in F_O [m].
    bar : bool
        One rod between the extreme points (a collinear bar) instead of a star of arms.
    """
    c = positions.mean(axis=0)
    parts: list[tuple[float, FloatArray, FloatArray]] = [(model.hub_mass, c, np.diag(model.hub_inertia))]
    if bar:
        d = positions - c
        axis = d[int(np.argmax(np.linalg.norm(d, axis=1)))]
        s = d @ (axis / np.linalg.norm(axis))
        a, b = positions[int(np.argmin(s))], positions[int(np.argmax(s))]
        arms = [(a, b)]
    else:
        arms = [(c, p) for p in positions]
    for a, b in arms:
        m = model.arm_mass_per_m * float(np.linalg.norm(b - a))
        if m > 0:
            mid, J = _rod(m, a, b)
            parts.append((m, mid, J))
    M = sum(p[0] for p in parts)
    com = sum(p[0] * p[1] for p in parts) / M
    J_tot = np.zeros((3, 3))
    for m, x, J in parts:
        r = x - com
        J_tot += J + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
    size = float(np.abs(positions).max()) or 1.0
    return float(tidy(np.array(M))), _snap(np.asarray(com, dtype=float), size), _snap(J_tot, float(np.abs(J_tot).max()))


def _set_path(doc: Any, path: str, value: float) -> None:
    node = doc
    toks = path.replace("[", ".[").split(".")[1:]
    for tok in toks[:-1]:
        node = node[int(tok[1:-1])] if tok.startswith("[") else node[tok]
    last = toks[-1]
    if last.startswith("["):
        node[int(last[1:-1])] = value
    else:
        node[last] = value


def _flatten_quads(doc: dict[str, Any]) -> None:
    """Move per-quadrotor fields shared by the first quadrotor into defaults (for a regenerated layout)."""
    defaults = dict(doc.get("defaults") or {})
    first = doc["quadrotors"][0] if doc.get("quadrotors") else {}
    for key in _QUAD_FIELDS:
        if key in first and isinstance(first, dict):
            defaults[key] = first[key]
    doc["defaults"] = defaults


def _layout(doc: dict[str, Any], params: dict[str, float]) -> bool:
    """Regenerate the quadrotor positions for a polygon or bar parameter set; True for a bar."""
    if "polygon.n" in params:
        n = int(params["polygon.n"])
        R = params.get("polygon.circumradius_m")
        if R is None:
            R = params["polygon.side_m"] / (2.0 * math.sin(math.pi / n))
        pos = polygon_positions(n, R)
    elif "bar.n" in params:
        pos = bar_positions(int(params["bar.n"]), params["bar.spacing_m"])
    else:
        return False
    _flatten_quads(doc)
    doc["quadrotors"] = [{"name": f"q{k + 1}", "position": p.tolist()} for k, p in enumerate(pos)]
    doc["frame"].pop("com", None)
    if "bar.n" not in params or not _on_n_axis(doc.get("tool_tip")):
        doc.pop("tool_tip", None)  # a bar keeps a tool tip on its line (Eq. (17)); a polygon drops it
    return "bar.n" in params


def _on_n_axis(tip: Any) -> bool:
    return (
        isinstance(tip, list)
        and len(tip) == 3
        and all(isinstance(v, int | float) for v in tip)
        and (abs(tip[1]) < 1e-12 and abs(tip[2]) < 1e-12)
    )


def _positions(doc: dict[str, Any]) -> FloatArray:
    com = np.asarray(doc["frame"].get("com", [0.0, 0.0, 0.0]), dtype=float)
    return np.array([np.asarray(q["position"], dtype=float) for q in doc["quadrotors"]]) - com


def _tilt(doc: dict[str, Any], degrees: float, outward: bool) -> None:
    """Joint axes p_i = cos(t) e3 +- sin(t) r_i, r_i the horizontal unit vector from the centroid to quadrotor i."""
    pos = _positions(doc)
    c = pos.mean(axis=0)
    t = math.radians(degrees)
    for q, p in zip(doc["quadrotors"], pos, strict=True):
        r = p - c
        r[2] = 0.0
        nr = float(np.linalg.norm(r))
        radial = r / nr if nr > 1e-9 else np.zeros(3)
        axis = math.cos(t) * _E3 + (1.0 if outward else -1.0) * math.sin(t) * radial
        q["joint_axis"] = [float(x) for x in tidy(axis)]


def _quad_field(doc: dict[str, Any], key: str, value: float) -> None:
    doc.setdefault("defaults", {})
    doc["defaults"] = dict(doc["defaults"] or {}) | {key: value}
    for q in doc["quadrotors"]:
        if isinstance(q, dict):
            q.pop(key, None)


def _scale_inertia(node: Any, factor: float) -> Any:
    if isinstance(node, list):
        return [_scale_inertia(v, factor) for v in node]
    if isinstance(node, (int, float)) and not isinstance(node, bool):
        return float(tidy(np.array(float(node) * factor)))
    return node


def candidate_doc(
    base_doc: dict[str, Any], params: dict[str, float], frame_model: FrameModel | None, name: str
) -> dict[str, Any]:
    """The design document of one candidate (module docstring for the order of application).

    Parameters
    ----------
    base_doc : dict
        The base design file as parsed YAML (not modified).
    params : dict
        Parameter name -> value (names of :data:`smqtool.studio.sweep_file.PARAMETERS`
        or ``design.<dotted path>``).
    frame_model : FrameModel or None
    name : str
        The candidate design's name.

    Returns
    -------
    dict
        A design document; its validity is checked when it is loaded.
    """
    doc = copy.deepcopy(base_doc)
    doc.pop("reference", None)
    for key, v in params.items():
        if key.startswith("design."):
            _set_path(doc, key, v)
    if not isinstance(doc.get("frame"), dict) or not isinstance(doc.get("quadrotors"), list) or not doc["quadrotors"]:
        return doc  # malformed base: let the loader report it
    bar = _layout(doc, params)
    for key, outward in (("tilt.outward_deg", True), ("tilt.inward_deg", False)):
        if key in params:
            _tilt(doc, params[key], outward)
    for key, fld in (("joint_range_deg", "joint_range_deg"), ("max_thrust_N", "max_thrust"), ("quad_mass_kg", "mass")):
        if key in params:
            _quad_field(doc, fld, params[key])
    if "frame_mass_kg" in params:
        old = float(doc["frame"]["mass"])
        doc["frame"]["mass"] = params["frame_mass_kg"]
        doc["frame"]["inertia"] = _scale_inertia(doc["frame"]["inertia"], params["frame_mass_kg"] / old)
    if frame_model is not None:
        pos = _positions(doc) + np.asarray(doc["frame"].get("com", [0.0, 0.0, 0.0]), dtype=float)
        M, com, J = frame_from_model(frame_model, pos, bar)
        doc["frame"] = {"mass": M, "inertia": J.tolist(), "com": com.tolist()}
    doc["name"] = name
    doc["description"] = f"candidate of a design sweep from {base_doc.get('name', 'base')}"
    return doc
