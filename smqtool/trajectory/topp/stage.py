"""The per-stage SOCPs of the time-optimal retiming (:mod:`smqtool.trajectory.topp.reachability`), and its limits.

Stage i of the TOPP-RA-style reachability analysis asks for (u, x) = (s_ddot,
s_dot^2) admissible on grid interval i: the required wrench
U = a u + b x + c at both ends of the interval has an allocation with
Lambda_i in the (shrunk) cones (2) and bounds (12), plus optional limits on
the tracked point's speed and acceleration. The thrust vectors are extra
variables of each SOCP, so the feasible set is represented exactly.

Units: each SOCP works in normalised units, wrenches ``D^-1 U / sc`` (``D = diag(1, 1, 1, L, L, L)``, L
the characteristic length, sc the largest thrust bound) and thrusts ``Lambda / sc``, so that its
tolerances are relative to the design's own scales: a design under 1000 g with 1000 times the thrust,
or of kilometre size, gives the same iterations (in raw newtons the forward step of the S3Q prototype
under 1000 g ended in a Clarabel solver error).
"""

from __future__ import annotations

import math
import warnings
from dataclasses import dataclass
from typing import Protocol

import cvxpy as cp
import numpy as np
from numpy.typing import NDArray

from smqtool.errors import ArgumentError, SolverError
from smqtool.model.platform import Platform
from smqtool.trajectory.status import StageStatus
from smqtool.trajectory.topp.path_dynamics import PathDynamics

FloatArray = NDArray[np.float64]

__all__ = ["U_CAP", "X_CAP", "End", "Stage", "StageSolver", "ToppLimits", "stage_ends"]

#: Cap on x = s_dot^2 [1/s^2] (s in [0, 1]: the whole path in 10 ms) and on |s_ddot| [1/s^2].
X_CAP = 1.0e4
U_CAP = 1.0e6
_OK = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_INFEASIBLE = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
_CLARABEL = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9}


@dataclass(frozen=True)
class ToppLimits:
    """Extra limits on the retiming.

    Attributes
    ----------
    safety : float
        S in [0, 1): the sets are shrunk to (1 - S) lambda_bar_i and (1 - S) phi_i.
    max_speed : float or None
        Tracked point speed limit |x_dot| [m/s], F_W.
    max_accel : float or None
        Tracked point acceleration limit |x_ddot| [m/s^2], F_W (kinematic; gravity not included).
    sdot_start, sdot_end : float
        Boundary path speeds s_dot [1/s] (0, 0: rest to rest).
    """

    safety: float = 0.0
    max_speed: float | None = None
    max_accel: float | None = None
    sdot_start: float = 0.0
    sdot_end: float = 0.0

    def validate(self) -> None:
        """Raise ArgumentError for impossible values."""
        if not (0.0 <= self.safety < 1.0):
            raise ArgumentError("safety", f"must be in [0, 1), got {self.safety}")
        for name, v in (("max_speed", self.max_speed), ("max_accel", self.max_accel)):
            if v is not None and not (v > 0 and math.isfinite(v)):
                raise ArgumentError(name, f"must be a finite number > 0, got {v}")
        for name, v in (("sdot_start", self.sdot_start), ("sdot_end", self.sdot_end)):
            if not (v >= 0 and v * v <= X_CAP):
                raise ArgumentError(name, f"must be in [0, {math.sqrt(X_CAP):g}], got {v}")


#: One end of a stage: (A, Bx, C, Vu, Vx, Pu, Px) of U = A u + Bx x + C (A, Bx, C of shape (6,), or
#: (k, 6) for k parameter vertices), speed^2 = Vu u + Vx x and tracked-point acceleration Pu u + Px x.
End = tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]


def stage_ends(D: PathDynamics, Dn: PathDynamics, i: int, d2: float) -> list[End]:
    """Both ends of stage i (s_i with (u, x); s_{i+1} with (u, x + d2 u)), for u and x at s_i.

    ``Dn`` holds the coefficients at the grid points seen from the left (the end of an interval;
    differs from ``D`` at waypoint corners). With ``d2 = 0`` both ends are s_i. ``D.a`` etc. may carry
    a leading vertex axis, shape (V, m, 6): then A, Bx, C have shape (V, 6).
    """
    j = min(i + 1, D.s.size - 1) if d2 > 0 else i
    out: list[End] = []
    for E, k, shift in ((D, i, 0.0), (Dn if d2 > 0 else D, j, d2)):
        P = E.points
        v2 = float(P.d1[k] @ P.d1[k])
        a, b = E.a[..., k, :], E.b[..., k, :]
        out.append((a + b * shift, b, E.c[..., k, :], np.array(v2 * shift), np.array(v2),
                    P.d1[k] + P.d2[k] * shift, P.d2[k]))  # fmt: skip
    return out


class Stage(Protocol):
    """What the reachability passes ask of a stage solver (:class:`StageSolver`, or one over vertices)."""

    @property
    def solves(self) -> int:
        """SOCPs solved so far."""
        ...

    def holds_at_rest(self, D: PathDynamics, i: int) -> bool:
        """Is the static wrench at grid point i feasible?"""
        ...

    def x_range(
        self, D: PathDynamics, Dn: PathDynamics, i: int, d2: float, lo: float, hi: float
    ) -> tuple[float, float] | None:
        """[min x, max x] admissible on interval i with x + d2 u in [lo, hi]; None when empty."""
        ...

    def max_u(
        self, D: PathDynamics, Dn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, StageStatus] | None:
        """Largest u admissible on interval i with x fixed; None when none."""
        ...


class StageSolver:
    """The per-stage SOCPs with Lambda as auxiliary variables, built once (DPP) and re-solved.

    Stage i constrains (u, x) at both ends of its interval (first-order
    interpolation scheme of TOPP-RA): at s_i with (u, x) and at s_{i+1} with
    (u, x + 2 Delta_i u), each with its own thrust vectors. The region in
    (u, x) is convex, so where a, b, c vary little over an interval the
    constraints hold in between too (pure collocation, s_i only, lets x grow
    unchecked inside the interval). Without a successor (the last grid point,
    the maximum velocity curve) both ends are the same point.

    With ``slots = k > 1`` every end has k wrench constraints U_j = A_j u + Bx_j x + C_j, each with
    its own thrust vectors in the same sectors, and one (u, x) for all (the parameter vertices of a
    robust retiming, :mod:`smqtool.trajectory.topp.stage_vertices`).

    Parameters
    ----------
    platform : Platform
    limits : ToppLimits
    slots : int
        Wrench constraints per end (1: the nominal retiming).
    """

    def __init__(self, platform: Platform, limits: ToppLimits, slots: int = 1) -> None:
        n = platform.n
        S = limits.safety
        self.limits = limits
        self.slots = slots
        sc = float(np.max(platform.max_thrust))
        #: Wrench row scales sc D [N, N m]: parameters are divided by them (module docstring).
        self.row_scale = sc * np.r_[np.ones(3), np.full(3, platform.characteristic_length)]
        lam_bar = platform.max_thrust * (1.0 - S) / sc
        phi = platform.joint_range * (1.0 - S)
        self.solves = 0
        #: (u, x) of the last x_range's two solutions (min x, max x), or of the last max_u.
        self.last: list[tuple[float, float]] = []
        B = platform.B * (sc / self.row_scale)[:, None]  # D^-1 B: maps Lambda / sc to D^-1 U / sc

        def admissible(au: cp.Expression, rest: cp.Expression) -> list[cp.Constraint]:
            """-B Lambda = au + rest with Lambda_i in the (shrunk) sectors K_i."""
            lam = cp.Variable(3 * n)
            out: list[cp.Constraint] = [B @ lam == -(au + rest)]
            for i in range(n):
                li = lam[3 * i : 3 * i + 3]
                out.append(cp.SOC(cp.Constant(float(lam_bar[i])), li))
                out.append(cp.SOC((platform.p[i] / math.cos(float(phi[i]))) @ li, li))
            return out

        def par(k: int | None = None, nonneg: bool = False) -> cp.Parameter:
            return cp.Parameter(k, nonneg=nonneg) if k else cp.Parameter(nonneg=nonneg)

        def per_slot() -> list[list[cp.Parameter]]:
            return [[par(6) for _ in range(slots)] for _ in range(2)]

        # Per end e in (0: s_i, 1: s_{i+1}) and slot j: U_ej = A_ej u + Bx_ej x + C_ej, speed^2 = Vu_e u + Vx_e x,
        # tracked-point acceleration = Pu_e u + Px_e x.
        self.A, self.Bx, self.C = per_slot(), per_slot(), per_slot()
        self.Vu, self.Vx = [par() for _ in range(2)], [par() for _ in range(2)]
        self.Pu, self.Px = [par(3) for _ in range(2)], [par(3) for _ in range(2)]
        self.d2 = par(nonneg=True)
        self.lo, self.hi, self.w = par(), par(), par()
        #: Per slot, its allocation equations (both ends) in each problem: their duals say which slots hold the optimum.
        self._eq1: list[list[cp.Constraint]] = [[] for _ in range(slots)]
        self._eq2: list[list[cp.Constraint]] = [[] for _ in range(slots)]
        #: Per slot, the largest dual of its allocation equations at the last solve(s) (0: not binding).
        self.duals = np.zeros(slots)
        u, x = cp.Variable(), cp.Variable()
        cons: list[cp.Constraint] = [x >= 0, x <= X_CAP, cp.abs(u) <= U_CAP]
        cons += [x + self.d2 * u >= self.lo, x + self.d2 * u <= self.hi]
        for e in range(2):
            for j in range(slots):
                adm = admissible(self.A[e][j] * u, self.Bx[e][j] * x + self.C[e][j])
                self._eq1[j].append(adm[0])
                cons += adm
            if limits.max_speed is not None:
                cons.append(self.Vu[e] * u + self.Vx[e] * x <= limits.max_speed**2)
            if limits.max_accel is not None:
                cons.append(cp.norm(self.Pu[e] * u + self.Px[e] * x) <= limits.max_accel)
        self._u1, self._x1 = u, x
        self._p1 = cp.Problem(cp.Minimize(self.w * x), cons)
        # Forward step: x fixed, so x-terms are parameters (DPP forbids parameter products).
        self.fA, self.fC = per_slot(), per_slot()
        self.fVu, self.fVr = [par() for _ in range(2)], [par() for _ in range(2)]
        self.fPu, self.fPc = [par(3) for _ in range(2)], [par(3) for _ in range(2)]
        self.fd2, self.flo, self.fhi = par(nonneg=True), par(), par()
        u2 = cp.Variable()
        cons2: list[cp.Constraint] = [cp.abs(u2) <= U_CAP, self.fd2 * u2 >= self.flo, self.fd2 * u2 <= self.fhi]
        for e in range(2):
            for j in range(slots):
                adm = admissible(self.fA[e][j] * u2, self.fC[e][j])
                self._eq2[j].append(adm[0])
                cons2 += adm
            if limits.max_speed is not None:
                cons2.append(self.fVu[e] * u2 <= self.fVr[e])
            if limits.max_accel is not None:
                cons2.append(cp.norm(self.fPu[e] * u2 + self.fPc[e]) <= limits.max_accel)
        self._u2 = u2
        self._p2 = cp.Problem(cp.Maximize(u2), cons2)

    def _solve(self, prob: cp.Problem) -> str:
        self.solves += 1
        try:
            with warnings.catch_warnings():
                warnings.simplefilter("ignore", UserWarning)  # "solution may be inaccurate": status kept per stage
                prob.solve(solver=cp.CLARABEL, **_CLARABEL)
        except cp.error.SolverError:
            return "solver_error"
        return str(prob.status)

    @staticmethod
    def _slot_duals(eqs: list[list[cp.Constraint]]) -> FloatArray:
        """The largest |dual| of each slot's allocation equations (NaN-free: a missing dual counts as binding)."""
        out = np.empty(len(eqs))
        for j, cs in enumerate(eqs):
            vals = [c.dual_value for c in cs]
            out[j] = np.inf if any(v is None for v in vals) else max(float(np.max(np.abs(v))) for v in vals)
        return out

    def _slot(self, M: FloatArray, j: int) -> FloatArray:
        """Row j of a per-slot coefficient (a (6,) coefficient serves every slot)."""
        return M if M.ndim == 1 else M[j]

    def holds_at_rest(self, D: PathDynamics, i: int) -> bool:
        """Is the static wrench c at grid point i feasible (u = 0, x = 0)?"""
        return self.max_u(D.at(i), D.at(i), 0, 0.0, 1.0, 0.0, 0.0) is not None

    def x_range(
        self, D: PathDynamics, Dn: PathDynamics, i: int, d2: float, lo: float, hi: float
    ) -> tuple[float, float] | None:
        """[min x, max x] admissible on interval i with x + d2 u in [lo, hi]; None when empty.

        Raises
        ------
        SolverError
            Any status other than optimal / infeasible.
        """
        return self.x_range_ends(stage_ends(D, Dn, i, d2), d2, lo, hi, f"stage {i} (s = {D.s[i]:.6g})")

    def x_range_ends(self, ends: list[End], d2: float, lo: float, hi: float, where: str) -> tuple[float, float] | None:
        """:meth:`x_range` for the ends of :func:`stage_ends` (``where`` names the stage in errors)."""
        r = self.row_scale
        for e, (A, Bx, C, Vu, Vx, Pu, Px) in enumerate(ends):
            for j in range(self.slots):
                self.A[e][j].value, self.Bx[e][j].value = self._slot(A, j) / r, self._slot(Bx, j) / r
                self.C[e][j].value = self._slot(C, j) / r
            self.Vu[e].value, self.Vx[e].value = float(Vu), float(Vx)
            self.Pu[e].value, self.Px[e].value = Pu, Px
        self.d2.value, self.lo.value, self.hi.value = d2, lo, hi
        out, self.last = [], []
        self.duals = np.zeros(self.slots)
        for w in (1.0, -1.0):
            self.w.value = w
            st = self._solve(self._p1)
            if st in _INFEASIBLE:
                return None
            if st not in _OK or self._x1.value is None or self._u1.value is None:
                raise SolverError(f"{where}: controllable-set SOCP returned {st}")
            out.append(float(self._x1.value))
            self.last.append((float(self._u1.value), float(self._x1.value)))
            self.duals = np.maximum(self.duals, self._slot_duals(self._eq1))
        return max(out[0], 0.0), max(out[1], 0.0)

    def max_u(
        self, D: PathDynamics, Dn: PathDynamics, i: int, x: float, d2: float, lo: float, hi: float
    ) -> tuple[float, StageStatus] | None:
        """Largest u admissible on interval i with x fixed and x + d2 u in [lo, hi]; None when none."""
        return self.max_u_ends(stage_ends(D, Dn, i, d2), x, d2, lo, hi, f"stage {i} (s = {D.s[i]:.6g})")

    def max_u_ends(
        self, ends: list[End], x: float, d2: float, lo: float, hi: float, where: str
    ) -> tuple[float, StageStatus] | None:
        """:meth:`max_u` for the ends of :func:`stage_ends`."""
        r = self.row_scale
        for e, (A, Bx, C, Vu, Vx, Pu, Px) in enumerate(ends):
            for j in range(self.slots):
                self.fA[e][j].value = self._slot(A, j) / r
                self.fC[e][j].value = (self._slot(Bx, j) * x + self._slot(C, j)) / r
            vmax2 = self.limits.max_speed**2 if self.limits.max_speed is not None else 0.0
            self.fVu[e].value, self.fVr[e].value = float(Vu), vmax2 - float(Vx) * x
            self.fPu[e].value, self.fPc[e].value = Pu, Px * x
        self.fd2.value, self.flo.value, self.fhi.value = d2, lo - x, hi - x
        st = self._solve(self._p2)
        if st in _INFEASIBLE:
            return None
        if st not in _OK or self._u2.value is None:
            raise SolverError(f"{where}: forward-step SOCP returned {st}")
        self.last = [(float(self._u2.value), x)]
        self.duals = self._slot_duals(self._eq2)
        return float(self._u2.value), StageStatus(st)
