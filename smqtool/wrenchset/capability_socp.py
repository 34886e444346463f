"""Reference (cvxpy SOCP) capability figures of a design at level hover: payload, lateral force, torque, margin.

This is the **reference** the fast path is tested against: ``check-design`` and the
studio use :func:`smqtool.wrenchset.figures.fast_capability` (no SOCP solver) through
:func:`smqtool.wrenchset.assessment.assess_design`. The figures' definitions are the same:

Definitions (also in the README, "check-design figures"); all at level
attitude R_o = I, wrenches in F_O at the system CoM x_c:

* maximum payload at the CoM [kg]: ``max t/g - mbar`` over ``[-t e3; 0] in U``;
* maximum lateral force along a horizontal unit h [N]: ``max t`` with
  ``G + [t h; 0] in U`` (hovering level, zero moment);
* maximum horizontal force along h, any vertical force [N]: ``max t`` with
  ``[t h + z e3; 0] in U`` for some z (the horizontal extent of the force set
  at zero moment; gravity not subtracted);
* maximum pure torque about body axis e_k [N m]: ``max t`` with
  ``G + [0; t e_k] in U``; we report ``min(t(+e_k), t(-e_k))``;
* hover margin [N]: radius of the largest ball around G inside U when
  wrenches are measured as ``(u_f, u_tau / L)`` with L the characteristic
  length (RMS of |d_i|) — the analogue of the grasping epsilon metric. For a
  rank-deficient design, the ball is taken inside the actuated subspace.
"""

from __future__ import annotations

import warnings
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray
from scipy.optimize import minimize, minimize_scalar

from smqtool.allocation.socp_cvxpy import SocpAllocator, cone_constraints
from smqtool.errors import SolverError
from smqtool.model.actuation import RANK_RTOL
from smqtool.model.platform import Platform
from smqtool.wrenchset.support import support

FloatArray = NDArray[np.float64]

__all__ = ["Capability", "RayShooter", "capability", "hover_margin", "lateral_force"]


class RayShooter:
    """``max t >= 0  s.t.  U0 + t u in U`` as a parametrised SOCP (built once).

    Parameters
    ----------
    platform : Platform

    free : ndarray, shape (6, k), optional
        Wrench directions left free: ``U0 + t dir + free @ s in U`` for some s
        (e.g. the vertical force for the horizontal-force figure).
    """

    def __init__(self, platform: Platform, free: FloatArray | None = None) -> None:
        self.platform = platform
        self._U0 = cp.Parameter(6)
        self._dir = cp.Parameter(6)
        self._t = cp.Variable()
        lam = cp.Variable(3 * platform.n)
        target = self._U0 + self._t * self._dir
        if free is not None:
            target = target + np.asarray(free, dtype=float) @ cp.Variable(np.asarray(free).shape[1])
        cons = [platform.B @ lam == -target, self._t >= 0, *cone_constraints(platform, lam)]
        self._prob = cp.Problem(cp.Maximize(self._t), cons)

    def __call__(self, U0: ArrayLike, direction: ArrayLike) -> float:
        """Largest t >= 0 with ``U0 + t * direction`` feasible.

        Returns
        -------
        float
            t [unit of U over unit of direction]; -inf when U0 itself is infeasible.

        Raises
        ------
        SolverError
            On any other solver outcome.
        """
        self._U0.value = np.asarray(U0, dtype=float)
        self._dir.value = np.asarray(direction, dtype=float)
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # status is checked below
                self._prob.solve(solver=cp.CLARABEL)
        except cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed in ray shooting: {exc}") from None
        st = self._prob.status
        if st in (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE):
            return float("-inf")
        if st not in (cp.OPTIMAL, cp.OPTIMAL_INACCURATE) or self._t.value is None:
            raise SolverError(f"ray shooting ended with status {st!r}")
        return float(self._t.value)


def lateral_force(platform: Platform, shooter: RayShooter, heading: float) -> float:
    """Maximum horizontal force [N] along heading (rad from North towards East), level hover."""
    h = np.array([np.cos(heading), np.sin(heading), 0.0, 0.0, 0.0, 0.0])
    return max(shooter(platform.G(), h), 0.0)


def _min_lateral(platform: Platform, shooter: RayShooter, samples: int = 72) -> tuple[float, float]:
    """Minimum over horizontal directions of the lateral force: (value [N], heading [rad])."""
    hs = np.linspace(0.0, 2 * np.pi, samples, endpoint=False)
    vals = np.array([lateral_force(platform, shooter, h) for h in hs])
    k = int(np.argmin(vals))
    step = hs[1] - hs[0]
    res = minimize_scalar(
        lambda a: lateral_force(platform, shooter, a),
        bounds=(hs[k] - step, hs[k] + step),
        method="bounded",
        options={"xatol": 1e-5},
    )
    if res.fun < vals[k]:
        return float(res.fun), float(res.x % (2 * np.pi))
    return float(vals[k]), float(hs[k])


@dataclass(frozen=True)
class HoverMargin:
    """Largest wrench ball around G inside U (scaled wrench metric).

    Attributes
    ----------
    radius : float
        Ball radius [N] in the metric ``|(du_f, du_tau / L)|``; negative when G
        lies outside U (then minus its distance).
    direction : ndarray, shape (6,)
        Unit direction (scaled coordinates) along which the ball touches the boundary.
    length : float
        L [m], the torque-to-force scale.
    ray_check : float
        Independent check: the SOCP ray length from G along that direction
        (equals ``sampled`` at the true minimiser).
    sampled : float
        The support-function minimum found by sampling + L-BFGS-B [N].
    """

    radius: float
    direction: FloatArray
    length: float
    ray_check: float
    sampled: float


def _actuated_basis(platform: Platform, D: FloatArray) -> FloatArray:
    U, s, _ = np.linalg.svd(platform.B)
    r = int(np.sum(s > RANK_RTOL * s[0]))
    Q, _ = np.linalg.qr(np.linalg.solve(D, U[:, :r]))
    return np.asarray(Q, dtype=float)


def hover_margin(
    platform: Platform, shooter: RayShooter | None = None, samples: int = 20000, seed: int = 0
) -> HoverMargin:
    """Hover margin: ``min_{|w|=1} h_U(D^-1 w) - (D^-1 w).G`` over the actuated subspace.

    Sampled on ``samples`` seeded directions with the closed-form support
    function, refined by L-BFGS-B from the 8 best, then checked by SOCP ray
    shooting along the minimising direction; the smaller of the two (both
    upper bounds of the true radius) is reported.
    """
    L = platform.characteristic_length
    D = np.diag([1.0, 1.0, 1.0, L, L, L])
    Dinv = np.linalg.inv(D)
    Q = _actuated_basis(platform, D)
    G = platform.G()
    rng = np.random.default_rng(seed)
    Y = rng.standard_normal((samples, Q.shape[1]))

    def f_many(Yb: FloatArray) -> FloatArray:
        Wp = (Yb / np.linalg.norm(Yb, axis=1, keepdims=True)) @ Q.T
        Wu = Wp @ Dinv
        return np.asarray(support(platform, Wu) - Wu @ G, dtype=float)

    vals = f_many(Y)
    best_y, best_f = Y[int(np.argmin(vals))], float(vals.min())
    for k in np.argsort(vals)[:8]:
        res = minimize(lambda y: float(f_many(y[None])[0]), Y[k], method="L-BFGS-B")
        if res.fun < best_f:
            best_y, best_f = res.x, float(res.fun)
    w = Q @ (best_y / np.linalg.norm(best_y))
    shooter = shooter or RayShooter(platform)
    ray = shooter(G, D @ w) if best_f > 0 else float("nan")
    # Both the sampled minimum and the ray along its direction are upper bounds of the true
    # radius (equal at the true minimiser): report the smaller.
    radius = min(best_f, ray) if best_f > 0 else best_f
    return HoverMargin(radius=radius, direction=w, length=L, ray_check=ray, sampled=best_f)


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
    lateral_min_N : float
        Minimum over horizontal directions [N]; ``lateral_min_heading_deg`` where.
    horizontal_N : float
        Maximum horizontal force along +N with any vertical force, zero moment [N].
    torque_Nm : dict of str to tuple of float
        ``{'roll': (t(-e1), t(+e1)), 'pitch': ..., 'yaw': ...}`` [N m].
    margin : HoverMargin
    """

    max_payload_kg: float
    lateral_north_N: float | None
    lateral_east_N: float | None
    lateral_min_N: float | None
    lateral_min_heading_deg: float | None
    horizontal_N: float
    torque_Nm: dict[str, tuple[float, float]] | None
    margin: HoverMargin

    def torque(self, axis: str) -> float | None:
        """Guaranteed pure torque about a body axis: min of both signs [N m]; None without hover."""
        return None if self.torque_Nm is None else min(self.torque_Nm[axis])


def capability(platform: Platform) -> Capability:
    """Compute every capability figure of a design (see module docstring)."""
    shoot = RayShooter(platform)
    G = platform.G()
    t_up = shoot(np.zeros(6), np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]))
    payload = t_up / platform.gravity - platform.mbar
    e3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    horizontal = max(RayShooter(platform, free=e3)(np.zeros(6), np.array([1.0, 0, 0, 0, 0, 0])), 0.0)
    hover_ok = SocpAllocator(platform).solve(G).feasible
    if hover_ok:
        north = lateral_force(platform, shoot, 0.0)
        east = lateral_force(platform, shoot, np.pi / 2)
        lmin, lhead = _min_lateral(platform, shoot)
        torque: dict[str, tuple[float, float]] = {}
        for k, ax in enumerate(("roll", "pitch", "yaw")):
            e = np.zeros(6)
            e[3 + k] = 1.0
            torque[ax] = (max(shoot(G, -e), 0.0), max(shoot(G, e), 0.0))
    else:
        # Hovering figures do not exist when the design cannot hover: None, not 0.
        return Capability(
            max_payload_kg=float(payload),
            lateral_north_N=None,
            lateral_east_N=None,
            lateral_min_N=None,
            lateral_min_heading_deg=None,
            horizontal_N=horizontal,
            torque_Nm=None,
            margin=hover_margin(platform, shoot),
        )
    return Capability(
        max_payload_kg=float(payload),
        lateral_north_N=north,
        lateral_east_N=east,
        lateral_min_N=lmin,
        lateral_min_heading_deg=float(np.degrees(lhead)),
        horizontal_N=horizontal,
        torque_Nm=torque,
        margin=hover_margin(platform, shoot),
    )
