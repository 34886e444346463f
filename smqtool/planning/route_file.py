"""Route files: build a validated :class:`~smqtool.planning.route.RouteSpec` from the YAML mapping.

:mod:`smqtool.io` finds and parses the file (strict YAML); this module checks
the schema (unknown keys, out-of-range numbers and impossible combinations are
one line naming the file and the field) and converts degrees to radians::

    name: s3q-box-route                  # required
    description: ...                     # optional
    point: com                           # com | tool-tip (default com)
    attitude: level                      # level | waypoints | free (default: level, or
                                         #   waypoints when a point gives angles; free: the
                                         #   planner tilts the frame, yaw 0)
    points:                              # at least 2, at most MAX_POINTS
      - position: [0, 0, -1.5]           # F_W (NED) [m]; the route starts here at rest
      - position: [2, 0, -1.5]
        tolerance_m: 0.1                 # pass within this distance (default 0.05, <= MAX_TOLERANCE)
        yaw_deg: 0                       # optional angles (attitude: waypoints)
        stop: false                      # optional: come to rest here (passed exactly)
      - position: [2, 1, -1.5]           # the route ends here at rest
    corridor:                            # optional: the path stays in the union of the regions
      - {min: [-0.2, -0.2, -1.7], max: [2.2, 0.2, -1.3]}   # an axis-aligned box, F_W [m]
      - {A: [[1, 0, 0], ...], b: [2.2, ...]}               # or a convex polytope A x <= b
                                                           # (4 to 64 rows); consecutive regions overlap
    limits:                              # optional
      max_speed_mps: 2.0
      max_angular_rate_dps: 90
      safety: 0.1                        # share of thrust and cone kept in reserve (default 0.1)
"""

from __future__ import annotations

import math
from pathlib import Path
from typing import Any

import numpy as np
from scipy.optimize import linprog

from smqtool.errors import TaskError
from smqtool.io.files import bundled_names, resolve_named_file
from smqtool.io.loader import load_yaml
from smqtool.io.locate import routes_dir
from smqtool.io.schema import Reader, join
from smqtool.planning.route import ATTITUDES, DEFAULT_TOLERANCE, Region, RouteLimits, RoutePoint, RouteSpec

__all__ = ["MAX_POINTS", "MAX_TOLERANCE", "bundled_routes", "load_route", "parse_route"]

#: Most waypoints and corridor boxes in a route.
MAX_POINTS = 200
#: Largest pass tolerance [m].
MAX_TOLERANCE = 10.0
_ANGLES = ("yaw_deg", "pitch_deg", "roll_deg")


def bundled_routes() -> list[str]:
    """Names of the bundled route files (stems in ``designs/routes``)."""
    return bundled_names(routes_dir())


def load_route(spec: str | Path) -> RouteSpec:
    """Load and validate a route file (path or bundled name in ``designs/routes``).

    Raises
    ------
    TaskError
        ``FILE: field: problem`` for malformed or impossible input.
    """
    path = resolve_named_file(spec, routes_dir(), "route", TaskError)
    return parse_route(load_yaml(path, TaskError), str(path))


def _point(r: Reader, node: Any, path: str, last: bool, first: bool) -> tuple[RoutePoint, bool]:
    w = r.mapping(node, path, required=("position",), optional=(*_ANGLES, "tolerance_m", "stop"))
    ypr = np.zeros(3)
    for k, key in enumerate(_ANGLES):
        if key in w:
            ypr[k] = math.radians(r.number(w[key], join(path, key), ge=-180.0, le=180.0))
    if abs(ypr[1]) >= math.radians(89.0):
        raise r.fail(join(path, "pitch_deg"), "must be within (-89, 89) deg (ZYX angles are singular at +-90)")
    stop = False
    if "stop" in w:
        if not isinstance(w["stop"], bool):
            raise r.fail(join(path, "stop"), "must be true or false")
        stop = bool(w["stop"])
    end = first or last
    if end and ("tolerance_m" in w or "stop" in w):
        key = "tolerance_m" if "tolerance_m" in w else "stop"
        raise r.fail(
            join(path, key), "not allowed on the first or last point (the route starts and ends there at rest)"
        )
    if stop and "tolerance_m" in w:
        raise r.fail(join(path, "tolerance_m"), "not allowed with stop: true (a stop is passed exactly)")
    tol = 0.0 if end or stop else DEFAULT_TOLERANCE
    if "tolerance_m" in w:
        tol = r.number(w["tolerance_m"], join(path, "tolerance_m"), gt=0.0, le=MAX_TOLERANCE)
    return RoutePoint(r.vector(w["position"], join(path, "position")), ypr, tol, stop), any(k in w for k in _ANGLES)


def _region(r: Reader, node: Any, p: str) -> Region:
    if isinstance(node, dict) and ("A" in node or "b" in node):
        m = r.mapping(node, p, required=("A", "b"))
        rows = r.sequence(m["A"], join(p, "A"), min_len=4, max_len=64)
        A = np.array([r.vector(a, join(join(p, "A"), i)) for i, a in enumerate(rows)])
        b = np.array([r.number(v, join(join(p, "b"), i)) for i, v in enumerate(r.sequence(m["b"], join(p, "b")))])
        if b.size != A.shape[0]:
            raise r.fail(join(p, "b"), f"must have one entry per row of A ({A.shape[0]}), got {b.size}")
        norms = np.linalg.norm(A, axis=1)
        if np.any(norms < 1e-9):
            raise r.fail(join(p, "A"), "rows must be non-zero normals")
        reg = Region(A / norms[:, None], b / norms)
        if _interior(reg.A, reg.b) is None:
            raise r.fail(p, "is empty or thinner than 1 mm (A x <= b)")
        return reg
    bx = r.mapping(node, p, required=("min", "max"))
    lo, hi = r.vector(bx["min"], join(p, "min")), r.vector(bx["max"], join(p, "max"))
    if np.any(hi - lo < 1e-3):
        raise r.fail(join(p, "max"), f"must exceed min by at least 1 mm on every axis, got min {lo.tolist()}")
    return Region.box(lo, hi)


def _interior(A: Any, b: Any) -> Any:
    """A point at least 0.5 mm inside ``A x <= b`` (unit rows), or None (one LP; bounded by +-1e6)."""
    res = linprog(np.zeros(3), A_ub=A, b_ub=b - 5e-4, bounds=[(-1e6, 1e6)] * 3, method="highs")
    return res.x if res.status == 0 else None


def _corridor(r: Reader, node: Any) -> tuple[Region, ...]:
    regions: list[Region] = []
    for k, bn in enumerate(r.sequence(node, "corridor", min_len=1, max_len=MAX_POINTS)):
        p = join("corridor", k)
        reg = _region(r, bn, p)
        if regions:
            prev = regions[-1]
            if _interior(np.vstack([prev.A, reg.A]), np.concatenate([prev.b, reg.b])) is None:
                raise r.fail(p, f"must overlap the previous region (corridor[{k - 1}])")
        regions.append(reg)
    return tuple(regions)


def _limits(r: Reader, node: Any) -> RouteLimits:
    m = r.mapping(node, "limits", required=(), optional=("max_speed_mps", "max_angular_rate_dps", "safety"))
    v = r.number(m["max_speed_mps"], "limits.max_speed_mps", gt=0.0, le=1e3) if "max_speed_mps" in m else None
    w = None
    if "max_angular_rate_dps" in m:
        w = math.radians(r.number(m["max_angular_rate_dps"], "limits.max_angular_rate_dps", gt=0.0, le=1e5))
    s = r.number(m.get("safety", 0.1), "limits.safety", ge=0.0, lt=0.9)
    return RouteLimits(v, w, s)


def parse_route(doc: Any, source: str) -> RouteSpec:
    """Validate a parsed route document (see the module docstring).

    Raises
    ------
    TaskError
        One line naming ``source``, the dotted field and the problem.
    """
    r = Reader(source, error=TaskError)
    opt = ("description", "point", "attitude", "corridor", "limits")
    top = r.mapping(doc, "", required=("name", "points"), optional=opt)
    nodes = r.sequence(top["points"], "points", min_len=2, max_len=MAX_POINTS)
    pts, angled = [], []
    for k, n in enumerate(nodes):
        pt, a = _point(r, n, join("points", k), k == len(nodes) - 1, k == 0)
        pts.append(pt)
        angled.append(a)
    for k in range(1, len(pts)):
        if np.linalg.norm(pts[k].position - pts[k - 1].position) < 1e-3:
            raise r.fail(join(join("points", k), "position"), "is within 1 mm of the previous point")
    att = "waypoints" if any(angled) else "level"
    if "attitude" in top:
        att = r.string(top["attitude"], "attitude")
        if att not in ATTITUDES:
            raise r.fail("attitude", f"must be one of {', '.join(ATTITUDES)}, got {att!r}")
        if att != "waypoints" and any(angled):
            k = angled.index(True)
            raise r.fail(join("points", k), f"gives angles, which need attitude: waypoints (attitude is {att})")
    point = r.string(top.get("point", "com"), "point")
    if point not in ("com", "tool-tip"):
        raise r.fail("point", f"must be one of com, tool-tip, got {point!r}")
    return RouteSpec(
        name=r.name(top["name"], "name"),
        description=r.string(top.get("description", ""), "description"),
        point=point,
        attitude=att,
        points=tuple(pts),
        corridor=_corridor(r, top["corridor"]) if "corridor" in top else (),
        limits=_limits(r, top["limits"]) if "limits" in top else RouteLimits(),
        source=source,
    )
