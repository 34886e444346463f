"""Parametric trajectory primitives with analytic derivatives (hover, line, circle, rectangle, waypoints).

A primitive maps time t [s] to the tracked point's position in F_W (NED) [m]
and its first three derivatives, and to ZYX attitude angles with their first
two derivatives. Everything is closed form, vectorised over samples.

Paths (line, circle, rectangle) are parametrised by arc length s and flown
with a timing law s(t) (:class:`Timing`):

``constant``
    s = L t / T (constant speed; the speed jumps at the ends).
``ramp``
    speed rises from 0 with the quintic smoothstep sigma over ``ramp`` seconds,
    cruises, and falls symmetrically (C^2 speed, so finite jerk).
``minimum-jerk``
    s = L sigma(t / T), rest to rest (the minimum-jerk point-to-point profile,
    Flash & Hogan 1985), sigma(u) = 10u^3 - 15u^4 + 6u^5.

The chain rule gives v = p' s_dot, a = p'' s_dot^2 + p' s_ddot and
j = p''' s_dot^3 + 3 p'' s_dot s_ddot + p' s_dddot with p' = dp/ds.

Differences to the paper: the paper does not give its test trajectories
(Section VI only names them); these primitives and the rounded-corner
rectangle are our choice. On the rectangle the curvature jumps where arcs meet
lines, so acceleration (and U_d) is piecewise continuous there.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.trajectory.tasks.spec import (
    CircleSpec,
    HoverSpec,
    LineSpec,
    RectangleSpec,
    TimingSpec,
    WaypointsSpec,
)

FloatArray = NDArray[np.float64]

__all__ = ["Kinematics", "Timing", "Primitive", "smoothstep", "build_primitive"]


@dataclass(frozen=True)
class Kinematics:
    """Sampled desired motion of the tracked point.

    Attributes
    ----------
    t : ndarray, shape (m,)
        Times [s].
    position, velocity, acceleration, jerk : ndarray, shape (m, 3)
        Tracked point x_d and its derivatives, F_W (NED) [m, m/s, m/s^2, m/s^3].
    ypr, ypr_rate, ypr_acc : ndarray, shape (m, 3)
        ZYX angles [yaw, pitch, roll] of R_d and their first two time
        derivatives [rad, rad/s, rad/s^2].
    """

    t: FloatArray
    position: FloatArray
    velocity: FloatArray
    acceleration: FloatArray
    jerk: FloatArray
    ypr: FloatArray
    ypr_rate: FloatArray
    ypr_acc: FloatArray


def smoothstep(u: ArrayLike, order: int = 0) -> FloatArray:
    """Quintic smoothstep sigma(u) = 10u^3 - 15u^4 + 6u^5 on [0, 1] or its derivatives.

    Parameters
    ----------
    u : array_like
        Normalised time, clipped to [0, 1].
    order : int
        0..3: sigma, sigma', sigma'', sigma'''; -1: the integral int_0^u sigma.
    """
    x = np.clip(np.asarray(u, dtype=float), 0.0, 1.0)
    if order == -1:
        return np.asarray(2.5 * x**4 - 3 * x**5 + x**6)
    coeffs = {
        0: lambda v: 10 * v**3 - 15 * v**4 + 6 * v**5,
        1: lambda v: 30 * v**2 - 60 * v**3 + 30 * v**4,
        2: lambda v: 60 * v - 180 * v**2 + 120 * v**3,
        3: lambda v: 60 - 360 * v + 360 * v**2,
    }
    return np.asarray(coeffs[order](x))


@dataclass(frozen=True)
class Timing:
    """Timing law f(t) in [0, 1] (fraction of the path) and its derivatives on [0, T].

    Parameters
    ----------
    spec : TimingSpec
    duration : float
        T [s].
    """

    spec: TimingSpec
    duration: float

    def __call__(self, t: ArrayLike) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
        """``(f, f_dot, f_ddot, f_dddot)``, each shape (m,) [1, 1/s, 1/s^2, 1/s^3]."""
        T = self.duration
        tt = np.clip(np.asarray(t, dtype=float), 0.0, T)
        law = self.spec.law
        if law == "constant":
            z = np.zeros_like(tt)
            return tt / T, np.full_like(tt, 1.0 / T), z, z.copy()
        if law == "minimum-jerk":
            u = tt / T
            return smoothstep(u), smoothstep(u, 1) / T, smoothstep(u, 2) / T**2, smoothstep(u, 3) / T**3
        r = self.spec.ramp
        vc = 1.0 / (T - r)
        f = np.empty_like(tt)
        fd = np.empty_like(tt)
        fdd = np.empty_like(tt)
        fddd = np.empty_like(tt)
        a = tt < r
        b = tt > T - r
        c = ~(a | b)
        u = tt[a] / r
        f[a], fd[a], fdd[a], fddd[a] = (
            vc * r * smoothstep(u, -1),
            vc * smoothstep(u),
            vc * smoothstep(u, 1) / r,
            vc * smoothstep(u, 2) / r**2,
        )
        u = (T - tt[b]) / r
        f[b], fd[b], fdd[b], fddd[b] = (
            1.0 - vc * r * smoothstep(u, -1),
            vc * smoothstep(u),
            -vc * smoothstep(u, 1) / r,
            vc * smoothstep(u, 2) / r**2,
        )
        f[c], fd[c], fdd[c], fddd[c] = vc * (0.5 * r + (tt[c] - r)), vc, 0.0, 0.0
        return f, fd, fdd, fddd


# ---- paths in arc length ---------------------------------------------------------------------
@dataclass(frozen=True)
class _Segment:
    """A line (radius 0) or a circular arc in the horizontal plane, parametrised by arc length."""

    s0: float
    length: float
    start: FloatArray  # (2,) line start / arc centre [m]
    direction: FloatArray  # (2,) unit line direction (unused for arcs)
    radius: float = 0.0
    theta0: float = 0.0
    sign: float = 1.0


def _eval_segments(segs: tuple[_Segment, ...], s: FloatArray) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray]:
    """Position and d/ds, d2/ds2, d3/ds3 (each (m, 2)) along a chain of segments."""
    starts = np.array([g.s0 for g in segs])
    idx = np.clip(np.searchsorted(starts, s, side="right") - 1, 0, len(segs) - 1)
    p = np.zeros((s.size, 2))
    d1 = np.zeros_like(p)
    d2 = np.zeros_like(p)
    d3 = np.zeros_like(p)
    for k, g in enumerate(segs):
        sel = idx == k
        if not np.any(sel):
            continue
        ds = s[sel] - g.s0
        if g.radius == 0.0:
            p[sel] = g.start + ds[:, None] * g.direction
            d1[sel] = g.direction
        else:
            th = g.theta0 + g.sign * ds / g.radius
            c, sn = np.cos(th), np.sin(th)
            radial = np.stack([c, sn], axis=1)
            tangent = g.sign * np.stack([-sn, c], axis=1)
            p[sel] = g.start + g.radius * radial
            d1[sel] = tangent
            d2[sel] = -radial / g.radius
            d3[sel] = -tangent / g.radius**2
    return p, d1, d2, d3


def _circle_segs(spec: CircleSpec) -> tuple[_Segment, ...]:
    L = 2 * math.pi * spec.radius * spec.laps
    return (_Segment(0.0, L, spec.center[:2], np.zeros(2), spec.radius, spec.start_angle, float(spec.direction)),)


def _rectangle_segs(spec: RectangleSpec) -> tuple[_Segment, ...]:
    """One lap clockwise from above, from mid north side heading east; mirrored (E -> -E) for ccw."""
    a, b = float(spec.size[0]), float(spec.size[1])
    rc = spec.corner_radius
    corners = [
        (a / 2 - rc, b / 2 - rc),
        (-a / 2 + rc, b / 2 - rc),
        (-a / 2 + rc, -b / 2 + rc),
        (a / 2 - rc, -b / 2 + rc),
    ]
    sides = [b / 2 - rc, a - 2 * rc, b - 2 * rc, a - 2 * rc]
    heads = [(0.0, 1.0), (-1.0, 0.0), (0.0, -1.0), (1.0, 0.0)]
    raw: list[tuple[str, float, tuple[float, float], tuple[float, float], float]] = []
    pos = (a / 2, 0.0)
    for k in range(4):
        raw.append(("line", sides[k], pos, heads[k], 0.0))
        raw.append(("arc", 0.5 * math.pi * rc, corners[k], (0.0, 0.0), k * 0.5 * math.pi))
        cx, cy = corners[k]
        th = (k + 1) * 0.5 * math.pi
        pos = (cx + rc * math.cos(th), cy + rc * math.sin(th))
    raw.append(("line", b / 2 - rc, pos, heads[0], 0.0))
    mirror = np.array([1.0, float(spec.direction)])
    lap: list[_Segment] = []
    s = 0.0
    for kind, length, start, head, th0 in raw:
        if length <= 1e-12:
            continue
        st = np.asarray(start) * mirror
        if kind == "line":
            lap.append(_Segment(s, length, st, np.asarray(head) * mirror))
        else:
            # mirroring E -> -E maps angle th to -th and reverses the sense of travel
            lap.append(_Segment(s, length, st, np.zeros(2), rc, th0 * spec.direction, float(spec.direction)))
        s += length
    n_laps = int(math.ceil(spec.laps - 1e-12))
    segs = [
        _Segment(g.s0 + k * s, g.length, g.start, g.direction, g.radius, g.theta0, g.sign)
        for k in range(n_laps)
        for g in lap
    ]
    return tuple(segs)


# ---- primitives ----------------------------------------------------------------------------------
@dataclass(frozen=True)
class Primitive:
    """An evaluable primitive built from its spec (see :func:`build_primitive`).

    Attributes
    ----------
    spec : HoverSpec | LineSpec | CircleSpec | RectangleSpec | WaypointsSpec
    ypr : ndarray, shape (3,)
        Constant attitude angles [rad] (unused by waypoints, which carry their own).
    """

    spec: HoverSpec | LineSpec | CircleSpec | RectangleSpec | WaypointsSpec
    ypr: FloatArray

    @property
    def start(self) -> float:
        """Start time [s] (always 0 for primitives)."""
        return 0.0

    @property
    def duration(self) -> float:
        """Duration T [s]."""
        return float(self.spec.duration)

    def evaluate(self, t: ArrayLike) -> Kinematics:
        """Sample the primitive at times ``t`` (m,) [s], clipped to [0, T]."""
        tt = np.atleast_1d(np.asarray(t, dtype=float))
        m = tt.size
        sp = self.spec
        if isinstance(sp, WaypointsSpec):
            return _eval_waypoints(sp, tt)
        ang = np.tile(self.ypr, (m, 1))
        z = np.zeros((m, 3))
        if isinstance(sp, HoverSpec):
            return Kinematics(tt, np.tile(sp.position, (m, 1)), z, z.copy(), z.copy(), ang, z.copy(), z.copy())
        if isinstance(sp, LineSpec):
            L = float(np.linalg.norm(sp.end - sp.start))
            u = (sp.end - sp.start) / L
            f, fd, fdd, fddd = Timing(sp.timing, sp.duration)(tt)
            pos = sp.start + (L * f)[:, None] * u
            return Kinematics(
                tt, pos, (L * fd)[:, None] * u, (L * fdd)[:, None] * u, (L * fddd)[:, None] * u, ang, z, z.copy()
            )
        segs = _circle_segs(sp) if isinstance(sp, CircleSpec) else _rectangle_segs(sp)
        L = 2 * math.pi * sp.radius * sp.laps if isinstance(sp, CircleSpec) else _rect_length(sp)
        f, fd, fdd, fddd = Timing(sp.timing, sp.duration)(tt)
        s, sd, sdd, sddd = L * f, L * fd, L * fdd, L * fddd
        p2, d1, d2, d3 = _eval_segments(segs, s)
        sdc, sddc, sdddc = sd[:, None], sdd[:, None], sddd[:, None]
        v2 = d1 * sdc
        a2 = d2 * sdc**2 + d1 * sddc
        j2 = d3 * sdc**3 + 3 * d2 * sdc * sddc + d1 * sdddc
        pos = np.column_stack([p2, np.full(m, sp.center[2])])

        def lift(x: FloatArray) -> FloatArray:
            return np.column_stack([x, np.zeros(m)])

        return Kinematics(tt, pos, lift(v2), lift(a2), lift(j2), ang, z, z.copy())


def _rect_length(sp: RectangleSpec) -> float:
    a, b = float(sp.size[0]), float(sp.size[1])
    rc = sp.corner_radius
    return (2 * (a + b) - (8 - 2 * math.pi) * rc) * sp.laps


def _eval_waypoints(sp: WaypointsSpec, t: FloatArray) -> Kinematics:
    """Rest-to-rest minimum-jerk segments in position and in the ZYX angles."""
    P = np.array([w.position for w in sp.points])
    A = np.array([w.ypr for w in sp.points])
    T = np.array([w.duration for w in sp.points[1:]])
    t0 = np.concatenate([[0.0], np.cumsum(T)])
    tt = np.clip(t, 0.0, t0[-1])
    k = np.clip(np.searchsorted(t0, tt, side="right") - 1, 0, len(T) - 1)
    Tk = T[k]
    u = (tt - t0[k]) / Tk
    dP = P[k + 1] - P[k]
    dA = A[k + 1] - A[k]
    s0, s1, s2, s3 = (smoothstep(u, o)[:, None] for o in range(4))
    Tc = Tk[:, None]
    return Kinematics(
        t=tt,
        position=P[k] + dP * s0,
        velocity=dP * s1 / Tc,
        acceleration=dP * s2 / Tc**2,
        jerk=dP * s3 / Tc**3,
        ypr=A[k] + dA * s0,
        ypr_rate=dA * s1 / Tc,
        ypr_acc=dA * s2 / Tc**2,
    )


def build_primitive(
    spec: HoverSpec | LineSpec | CircleSpec | RectangleSpec | WaypointsSpec, ypr: ArrayLike
) -> Primitive:
    """An evaluable primitive with constant attitude angles ``ypr`` (3,) [rad]."""
    return Primitive(spec, np.asarray(ypr, dtype=float).reshape(3))
