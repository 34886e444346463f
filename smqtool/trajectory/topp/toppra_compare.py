"""Comparison with TOPP-RA (the ``toppra`` package) on polytopes of the 6-D feasible set 𝒰.

TOPP-RA's ``SecondOrderConstraint`` accepts ``F w <= g`` on the wrench
``w = U`` only, so it cannot say "there exist Lambda_i in K_i with
-B Lambda = U". It needs a polytope of 𝒰 in H-form. The construction here is
sound in both directions, using m unit directions w_k in wrench space
(seeded Gaussian directions in the scaled coordinates [u_f; u_tau / l], l the
platform's characteristic length, mapped back and normalised):

* **outer** ``P_out = {U : w_k.U <= h_𝒰(w_k)}`` with the exact closed-form
  support function (docs/conventions.md §3): every half-space contains 𝒰, so
  𝒰 ⊂ P_out;
* **inner** ``P_in = conv{x_𝒰(w_k)}``, the hull of the exact support points
  (each is -B Lambda* with Lambda*_i in K_i, a point of 𝒰), turned into
  H-form by Qhull in 6-D: P_in ⊂ 𝒰.

With P_in ⊂ 𝒰 ⊂ P_out at every grid point, the same discretisation (TOPP-RA's
first-order interpolation scheme, which :mod:`smqtool.trajectory.topp.reachability` also
uses) gives durations T_out <= T_exact <= T_in up to solver tolerances. The
path is handed to toppra as the 1-D geometric path q(s) = s, with the inverse
dynamics U = a(q) q_ddot + b(q) q_dot^2 + c(q) of
:mod:`smqtool.trajectory.topp.path_dynamics`, so toppra's coefficients are ours.
Only rank-6 designs (a full-dimensional 𝒰) and paths without interior stops
are supported.
"""

from __future__ import annotations

import time
from dataclasses import dataclass
from typing import Any

import numpy as np
from numpy.typing import NDArray
from scipy.spatial import ConvexHull, QhullError

from smqtool.errors import SmqError, SolverError
from smqtool.model.platform import Platform
from smqtool.trajectory.topp.path_dynamics import GeometricPath, path_dynamics
from smqtool.wrenchset.support import support, support_point

FloatArray = NDArray[np.float64]

__all__ = ["WrenchPolytopes", "wrench_polytopes", "ToppraRun", "run_toppra"]


@dataclass(frozen=True)
class WrenchPolytopes:
    """H-form polytopes of 𝒰: rows [F | g] meaning F U <= g.

    Attributes
    ----------
    inner, outer : ndarray, shape (h, 7)
        F_O at x_c; F unit-free rows (unit normals), g [N / N m mix, as w.U].
    directions : int
        m, the directions used.
    """

    inner: FloatArray
    outer: FloatArray
    directions: int


def wrench_polytopes(platform: Platform, directions: int = 400, seed: int = 0) -> WrenchPolytopes:
    """Inner and outer polytopes of 𝒰 from ``directions`` support directions (module docstring).

    Raises
    ------
    SolverError
        Qhull fails (e.g. a rank-deficient design: 𝒰 is flat in 6-D).
    """
    rng = np.random.default_rng(seed)
    Z = rng.standard_normal((directions, 6))
    scale = np.array([1.0, 1.0, 1.0, *(3 * [1.0 / platform.characteristic_length])])
    W = Z * scale
    W /= np.linalg.norm(W, axis=1, keepdims=True)
    h = support(platform, W)
    X = support_point(platform, W)
    try:
        hull = ConvexHull(X)
    except QhullError as exc:
        raise SolverError(f"design {platform.name}: 6-D hull of 𝒰 failed (rank-deficient design?): {exc}") from None
    if hull.volume <= 0:
        raise SolverError("degenerate 6-D hull")
    inner = np.column_stack([hull.equations[:, :6], -hull.equations[:, 6]])
    outer = np.column_stack([W, h])
    return WrenchPolytopes(inner, outer, directions)


@dataclass(frozen=True)
class ToppraRun:
    """toppra's result on a polytope.

    Attributes
    ----------
    duration : float
        sum 2 Delta_i / (sqrt(x_i) + sqrt(x_{i+1})) from toppra's x = s_dot^2 on the grid [s].
    runtime : float
        Wall time of toppra's parameterisation (constraint set-up + passes) [s].
    sdot : ndarray, shape (N+1,)
        [1/s].
    """

    duration: float
    runtime: float
    sdot: FloatArray


def run_toppra(platform: Platform, path: GeometricPath, grid: FloatArray, H: FloatArray) -> ToppraRun:
    """TOPP-RA with ``SecondOrderConstraint`` F U <= g (H = [F | g]) on ``grid`` (interpolation scheme).

    Raises
    ------
    SmqError
        toppra is not installed (``pip install smqtool[bench]``).
    SolverError
        toppra finds no profile.
    """
    try:
        import toppra as ta
        import toppra.algorithm as algo
        import toppra.constraint as constraint
    except ImportError:
        raise SmqError("the toppra comparison needs the optional 'bench' extra (pip install toppra)") from None
    F = np.ascontiguousarray(H[:, :6])
    g = np.ascontiguousarray(H[:, 6])

    def inv_dyn(q: Any, qd: Any, qdd: Any) -> FloatArray:
        D = path_dynamics(platform, path, np.atleast_1d(q)[:1])
        return np.asarray(D.a[0] * qdd[0] + D.b[0] * qd[0] ** 2 + D.c[0])

    t0 = time.perf_counter()
    geo = ta.SplineInterpolator(np.linspace(0, 1, 5), np.linspace(0, 1, 5)[:, None], bc_type="natural")
    pc = constraint.SecondOrderConstraint(
        inv_dyn, lambda q: F, lambda q: g, dof=1, discretization_scheme=constraint.DiscretizationType.Interpolation
    )
    inst = algo.TOPPRA([pc], geo, gridpoints=np.asarray(grid), solver_wrapper="seidel")
    _, sd, _ = inst.compute_parameterization(0.0, 0.0, return_data=False)
    runtime = time.perf_counter() - t0
    if sd is None:
        raise SolverError("toppra found no parameterisation")
    sd = np.asarray(sd, dtype=float)
    den = sd[:-1] + sd[1:]
    return ToppraRun(float(np.sum(2 * np.diff(grid) / den)), runtime, sd)
