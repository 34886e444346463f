"""Capability figures of a design at level hover: the one capability path, for any ray shooter.

:func:`capability` is written against the ray-shooter interface
(:class:`smqtool.wrenchset.rays.RayShooting`): with the default
:class:`~smqtool.wrenchset.rays.FastRayShooter` it is the hot path of ``check-design``, ``compare``
and the studio (no SOCP solver); with the cvxpy
:class:`~smqtool.wrenchset.reference.cvxpy_rays.RayShooter` it is the reference the tests check it
against.

Definitions (README, "check-design figures"); all at level attitude R_o = I,
wrenches in F_O at the system CoM x_c:

* maximum payload at the CoM [kg]: ``max t/g - mbar`` over ``[-t e3; 0] in U``;
* maximum lateral force along a horizontal unit h [N]: ``max t`` with
  ``G + [t h; 0] in U`` (hovering level, zero moment); the minimum over
  headings is sampled on 72 headings and refined by golden-section search;
* maximum horizontal force along +N, any vertical force [N]: ``max t`` with
  ``[t e1 + z e3; 0] in U`` for some z (gravity not subtracted);
* maximum pure torque about body axis e_k [N m]: ``max t`` with
  ``G + [0; t e_k] in U``; ``min(t(+e_k), t(-e_k))`` is reported;
* hover margin [N]: distance from G to the boundary of U in the metric
  ``(u_f, u_tau / L)`` (:mod:`smqtool.wrenchset.margin`, a certified bracket).

Every ray length is the certified lower bound of a bracket closed to 1e-10
relative (:mod:`smqtool.wrenchset.rays`); the cvxpy reference
:func:`smqtool.wrenchset.reference.cvxpy_rays.capability` computes the same figures by SOCP.
A ray whose bracket the fast continuation cannot close is handed to the reference SOCP
(:class:`smqtool.wrenchset.reference.clarabel_socp.ClarabelRay`); ``Capability.reference_solver``
names the figures that needed it.

A design that cannot hover at level attitude (G outside U) still has every figure that does
not assume hovering: the payload is then negative (minus the mass to remove before it can
hover), the horizontal force is defined as usual, and the hover margin is minus the certified
distance from G to U. The hovering figures (lateral forces and torques at hover) do not exist:
they are None, with the reason :data:`CANNOT_HOVER`.
"""

from __future__ import annotations

import math
from collections.abc import Callable
from dataclasses import dataclass
from typing import TypeVar

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import SolverError
from smqtool.model.platform import Platform
from smqtool.wrenchset.margin import Margin, wrench_margin_bracket
from smqtool.wrenchset.rays import FastRayShooter, RayShooting

FloatArray = NDArray[np.float64]
_T = TypeVar("_T")
#: A ray-shooter class: ``Shooter(platform, free)`` builds one (free: wrench directions left free).
Shooter = Callable[[Platform, FloatArray | None], RayShooting]

__all__ = [
    "AXES", "CANNOT_HOVER", "LATERAL_SAMPLES", "Capability", "Shooter", "capability", "golden_minimum", "min_lateral",
]  # fmt: skip

#: Why the hovering figures of a design that cannot hover are None.
CANNOT_HOVER = "cannot hover at level attitude (G is outside the feasible set)"

#: Body axes of the torque figures.
AXES = ("roll", "pitch", "yaw")
#: Headings sampled for the minimum lateral force.
LATERAL_SAMPLES = 72
_E3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
_GOLDEN = (math.sqrt(5.0) - 1.0) / 2.0


@dataclass(frozen=True)
class Capability:
    """Capability figures of a design (module docstring gives the definitions).

    Attributes
    ----------
    max_payload_kg : float
        Largest extra mass at the CoM that can hover level [kg] (negative: cannot hover).
    lateral_north_N, lateral_east_N : float or None
        Lateral force along +N / +E while hovering level with zero moment [N].
        These hovering figures (and the torques) are None when the design cannot hover.
    lateral_min_N : float or None
        Minimum over horizontal directions [N]; ``lateral_min_heading_deg`` where.
    lateral_min_heading_deg : float or None
    horizontal_N : float
        Maximum horizontal force along +N with any vertical force, zero moment [N].
    torque_Nm : dict of str to tuple of float, or None
        ``{'roll': (t(-e1), t(+e1)), 'pitch': ..., 'yaw': ...}`` [N m].
    margin : Margin
        Hover margin bracket (:class:`smqtool.wrenchset.margin.Margin`).
    reference_solver : tuple of str
        The figures (dotted ``check-design --json`` keys) for which some ray was handed to the
        reference SOCP because the fast continuation did not close its bracket.
    """

    max_payload_kg: float
    lateral_north_N: float | None
    lateral_east_N: float | None
    lateral_min_N: float | None
    lateral_min_heading_deg: float | None
    horizontal_N: float
    torque_Nm: dict[str, tuple[float, float]] | None
    margin: Margin
    reference_solver: tuple[str, ...] = ()

    def torque(self, axis: str) -> float | None:
        """Guaranteed pure torque about a body axis: min of both signs [N m]; None without hover."""
        return None if self.torque_Nm is None else min(self.torque_Nm[axis])


def _heading(a: float) -> FloatArray:
    return np.array([math.cos(a), math.sin(a), 0.0, 0.0, 0.0, 0.0])


def golden_minimum(f: Callable[[float], float], samples: int = LATERAL_SAMPLES) -> tuple[float, float]:
    """Minimum of ``f`` over headings [rad]: ``samples`` even samples, then golden-section search to 1e-7 rad.

    Returns ``(value, heading)``, the heading in [0, 2 pi). The search runs in the bracket of the best
    sample (its two neighbours).
    """
    hs = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    vals = np.array([f(float(a)) for a in hs])
    k = int(np.argmin(vals))
    step = float(hs[1] - hs[0])
    lo, hi = hs[k] - step, hs[k] + step
    x1, x2 = hi - _GOLDEN * (hi - lo), lo + _GOLDEN * (hi - lo)
    f1, f2 = f(x1), f(x2)
    while hi - lo > 1e-7:
        if f1 <= f2:
            hi, x2, f2 = x2, x1, f1
            x1 = hi - _GOLDEN * (hi - lo)
            f1 = f(x1)
        else:
            lo, x1, f1 = x1, x2, f2
            x2 = lo + _GOLDEN * (hi - lo)
            f2 = f(x2)
    best = min((float(vals[k]), float(hs[k])), (f1, x1), (f2, x2))
    return best[0], float(best[1] % (2 * np.pi))


def min_lateral(
    platform: Platform, shoot: RayShooting, samples: int = LATERAL_SAMPLES, start: FloatArray | None = None
) -> tuple[float, float]:
    """Minimum over horizontal headings of the hovering lateral force: (value [N], heading [rad]).

    :func:`golden_minimum` of the ray length from ``start`` (6,), the wrench hovering needs (G by
    default), each ray warm-started from the last one's normal.
    """
    G = platform.G() if start is None else start
    last: list[FloatArray | None] = [None]

    def f(a: float) -> float:
        br = shoot.bracket(G, _heading(a), start=last[0])
        last[0] = br.normal
        return max(br.value, 0.0)

    return golden_minimum(f, samples)


def capability(platform: Platform, hover_Lambda: FloatArray | None, shooter: Shooter = FastRayShooter) -> Capability:
    """Every capability figure of a design (module docstring).

    Parameters
    ----------
    platform : Platform
    hover_Lambda : ndarray, shape (n, 3), or None
        A feasible allocation of G at level attitude [N] (for the certified lower bound of
        the hover margin), or None when the design cannot hover (no hovering figures then).
    shooter : class, optional
        The ray shooter (:class:`~smqtool.wrenchset.rays.RayShooting`); the fast one by default.

    Returns
    -------
    Capability
    """
    shoot = shooter(platform, None)
    side = shooter(platform, _E3)
    G = platform.G()
    used: list[str] = []

    def figure(key: str, compute: Callable[[], _T]) -> _T:
        before = shoot.reference_calls + side.reference_calls
        try:
            value = compute()
        except SolverError as exc:  # the reference failed too: name the figure
            raise SolverError(f"figure {key}: {exc}") from None
        if shoot.reference_calls + side.reference_calls > before:
            used.append(key)
        return value

    t_up = figure("max_payload_kg", lambda: shoot(np.zeros(6), np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])))
    payload = t_up / platform.gravity - platform.mbar
    if hover_Lambda is not None:  # the hover allocation itself certifies a lift of at least the weight
        payload = max(payload, 0.0)
    horizontal = figure("max_horizontal_force_N", lambda: max(side(np.zeros(6), _heading(0.0)), 0.0))
    margin = wrench_margin_bracket(platform, G, hover_Lambda, shooter=shoot)
    if hover_Lambda is None:
        return Capability(float(payload), None, None, None, None, horizontal, None, margin, tuple(used))
    north = figure("max_lateral_force_N.north", lambda: max(shoot(G, _heading(0.0)), 0.0))
    east = figure("max_lateral_force_N.east", lambda: max(shoot(G, _heading(np.pi / 2)), 0.0))
    lmin, lhead = figure("max_lateral_force_N.min_over_directions", lambda: min_lateral(platform, shoot))
    torque: dict[str, tuple[float, float]] = {}

    def both_signs(k: int) -> Callable[[], tuple[float, float]]:
        e = np.eye(6)[3 + k]
        return lambda: (max(shoot(G, -e), 0.0), max(shoot(G, e), 0.0))

    for k, ax in enumerate(AXES):
        torque[ax] = figure(f"max_torque_Nm.{ax}", both_signs(k))
    return Capability(
        max_payload_kg=float(payload),
        lateral_north_N=north,
        lateral_east_N=east,
        lateral_min_N=lmin,
        lateral_min_heading_deg=float(np.degrees(lhead)),
        horizontal_N=horizontal,
        torque_Nm=torque,
        margin=margin,
        reference_solver=tuple(used),
    )
