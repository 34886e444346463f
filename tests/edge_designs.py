"""Edge designs (issue 22, item 6): well-formed designs at the edges of the design space.

Every command must answer on each of them (a verdict, exit 0 or 1, or a documented
refusal, exit 2) and never give up (exit 3). The family:

* ``cannot-hover-1pc``: the S3Q prototype with its thrust cut so that the total lift is 0.99x the weight;
* ``hover-edge``: the S3Q prototype with the thrust that lifts exactly its weight (max payload 0 to
  round-off: vertical joint axes and the CoM on the centroid, so the lift is the sum of the thrusts);
* ``gram-frame``: a 1 g frame carried by three 5 g quadrotors on a 5 cm triangle, with the
  prototype's thrust-to-weight ratio (inertias scaled as m r^2);
* ``tiny-circle-50``: 50 prototype quadrotors on a circle of 0.1 mm radius;
* ``line-50``: 50 prototype quadrotors on a 4.9 m line along N (collinear: rank 5);
* ``kilometre``: the prototype on a triangle of 1 km side (frame inertia scaled by 10^6);
* ``gravity-1000g``: the prototype under 1000 g (gravity 9810 m/s^2, thrust x 1000).

Each text is built from numbers (not read from ``designs/``), so a change of the bundled
prototype does not move the edge.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from pathlib import Path

__all__ = ["EDGE_DESIGNS", "edge_design", "write_edge_designs"]

#: The S3Q prototype's numbers (designs/s3q-prototype.yaml, paper Section VI).
_G = 9.81
_FRAME_MASS = 0.51
_QUAD_MASS = 0.6
_THRUST = 11.8
_FRAME_J = (0.045, 0.045, 0.085)
_QUAD_J = (0.0034, 0.0034, 0.0060)
_RANGE_DEG = 32.0
_TRIANGLE = ((0.577350269, 0.0, 0.0), (-0.288675135, 0.5, 0.0), (-0.288675135, -0.5, 0.0))


def _num(x: float) -> str:
    """Shortest round-trip repr of a float, with a dot in the mantissa (a float in YAML 1.1 and 1.2: 6.0e-06)."""
    s = repr(float(x))
    mantissa, e, exponent = s.partition("e")
    return (mantissa if "." in mantissa else mantissa + ".0") + e + exponent


def _vec(v: tuple[float, ...] | list[float]) -> str:
    return "[" + ", ".join(_num(x) for x in v) + "]"


def _text(
    name: str,
    description: str,
    positions: list[tuple[float, float, float]],
    *,
    gravity: float = _G,
    frame_mass: float = _FRAME_MASS,
    frame_j: tuple[float, float, float] = _FRAME_J,
    quad_mass: float = _QUAD_MASS,
    quad_j: tuple[float, float, float] = _QUAD_J,
    thrust: float = _THRUST,
) -> str:
    """A design file's text: quadrotors with identical fields (in ``defaults``) at ``positions`` [m, F_O]."""
    quads = "".join(f"  - {{name: q{k + 1}, position: {_vec(p)}}}\n" for k, p in enumerate(positions))
    return (
        f"# Edge design of the test suite (tests/edge_designs.py): {description}\n"
        f"name: {name}\n"
        f"description: {description}\n"
        f"gravity: {_num(gravity)}\n"
        "frame:\n"
        f"  mass: {_num(frame_mass)}\n"
        f"  inertia: {_vec(frame_j)}\n"
        "defaults:\n"
        f"  mass: {_num(quad_mass)}\n"
        f"  inertia: {_vec(quad_j)}\n"
        "  joint_axis: [0.0, 0.0, 1.0]\n"
        f"  joint_range_deg: {_num(_RANGE_DEG)}\n"
        f"  max_thrust: {_num(thrust)}\n"
        "quadrotors:\n" + quads
    )


def _prototype_weight() -> float:
    return (_FRAME_MASS + 3 * _QUAD_MASS) * _G


def cannot_hover_1pc() -> str:
    """Total lift 0.99x the weight: level hover is infeasible by 1 %."""
    return _text(
        "edge-cannot-hover-1pc",
        "S3Q prototype whose total lift is 0.99x its weight",
        list(_TRIANGLE),
        thrust=0.99 * _prototype_weight() / 3,
    )


def hover_edge() -> str:
    """Total lift equal to the weight: hover only at full thrust, max payload 0 to round-off."""
    return _text(
        "edge-hover-edge",
        "S3Q prototype whose total lift is exactly its weight",
        list(_TRIANGLE),
        thrust=_prototype_weight() / 3,
    )


def gram_frame() -> str:
    """A 1 g frame, three 5 g quadrotors on a 5 cm triangle, the prototype's thrust-to-weight ratio."""
    s, qm, fm = 0.05, 0.005, 0.001
    ratio = 3 * _THRUST / _prototype_weight()
    return _text(
        "edge-gram-frame",
        "1 g frame, three 5 g quadrotors on a 5 cm triangle",
        [(s * x, s * y, s * z) for x, y, z in _TRIANGLE],
        frame_mass=fm,
        frame_j=(fm * s**2 / 4, fm * s**2 / 4, fm * s**2 / 2),
        quad_mass=qm,
        quad_j=(qm * 0.01**2, qm * 0.01**2, 2 * qm * 0.01**2),
        thrust=ratio * (fm + 3 * qm) * _G / 3,
    )


def tiny_circle_50() -> str:
    """50 prototype quadrotors on a circle of 0.1 mm radius (attachment points 12.6 um apart)."""
    r, n = 1e-4, 50
    pos = [(r * math.cos(2 * math.pi * k / n), r * math.sin(2 * math.pi * k / n), 0.0) for k in range(n)]
    return _text("edge-tiny-circle-50", "50 quadrotors on a circle of 0.1 mm radius", pos)


def line_50() -> str:
    """50 prototype quadrotors 0.1 m apart on a line along N (collinear: rank 5, Proposition 1)."""
    n = 50
    pos = [(0.1 * (k - (n - 1) / 2), 0.0, 0.0) for k in range(n)]
    return _text("edge-line-50", "50 quadrotors on a 4.9 m line along N", pos)


def kilometre() -> str:
    """The prototype on a triangle of 1 km side (frame inertia scaled by 10^6, as m r^2)."""
    s = 1000.0
    return _text(
        "edge-kilometre",
        "S3Q prototype on a triangle of 1 km side",
        [(s * x, s * y, s * z) for x, y, z in _TRIANGLE],
        frame_j=tuple(j * s**2 for j in _FRAME_J),  # type: ignore[arg-type]
    )


def gravity_1000g() -> str:
    """The prototype under 1000 g (gravity 9810 m/s^2), thrust scaled by 1000 so that it hovers as before."""
    return _text(
        "edge-gravity-1000g",
        "S3Q prototype under 1000 g, thrust x 1000",
        list(_TRIANGLE),
        gravity=1000 * _G,
        thrust=1000 * _THRUST,
    )


#: name -> function returning the design file's text.
EDGE_DESIGNS: dict[str, Callable[[], str]] = {
    "cannot-hover-1pc": cannot_hover_1pc,
    "hover-edge": hover_edge,
    "gram-frame": gram_frame,
    "tiny-circle-50": tiny_circle_50,
    "line-50": line_50,
    "kilometre": kilometre,
    "gravity-1000g": gravity_1000g,
}


def edge_design(name: str) -> str:
    """The text of one edge design (a key of EDGE_DESIGNS)."""
    return EDGE_DESIGNS[name]()


def write_edge_designs(folder: Path) -> dict[str, Path]:
    """Write every edge design to ``folder/<key>.yaml``; returns key -> path."""
    folder.mkdir(parents=True, exist_ok=True)
    out = {}
    for key, make in EDGE_DESIGNS.items():
        path = folder / f"{key}.yaml"
        path.write_text(make(), encoding="utf-8")
        out[key] = path
    return out
