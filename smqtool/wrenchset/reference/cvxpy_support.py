"""Generic support function of the feasible set and of its slices, as a parametrised SOCP.

``h(w) = max w.U_b  s.t.  U = -B Lambda,  Lambda_i in K_i  [,  U_o = c]``

where ``U_b`` is the block being looked at (the whole wrench, the force
``u_f`` or the moment ``u_tau``) and, for a *slice*, the other block ``U_o`` is
held at a given value ``c`` (docs/conventions.md, Section 3: slices have no closed form).
The problem is built once with cvxpy parameters (DPP) for ``w`` and ``c`` and
re-solved per direction with Clarabel. Without a fixed block it must agree
with the closed form of :mod:`smqtool.wrenchset.support` (tested on 1,000
random directions per bundled design).

The cone is the second-order-cone form (2) (:func:`smqtool.allocation.socp_cvxpy.cone_constraints`),
never the double cone (11).
"""

from __future__ import annotations

import warnings
from collections.abc import Callable
from dataclasses import dataclass

import cvxpy as cp
import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.socp_cvxpy import cone_constraints
from smqtool.errors import ArgumentError, InfeasibleError, SolverError
from smqtool.model.platform import Platform
from smqtool.wrenchset.support import BLOCKS

FloatArray = NDArray[np.float64]
Progress = Callable[[int], None]

__all__ = ["SocpSupport", "SupportSamples"]

_OK = (cp.OPTIMAL, cp.OPTIMAL_INACCURATE)
_INFEASIBLE = (cp.INFEASIBLE, cp.INFEASIBLE_INACCURATE)
#: Clarabel tolerances used for support values (tighter than the defaults).
CLARABEL_OPTIONS = {"tol_gap_abs": 1e-9, "tol_gap_rel": 1e-9, "tol_feas": 1e-9}


@dataclass(frozen=True)
class SupportSamples:
    """Support values and support points of a set for many directions.

    Attributes
    ----------
    directions : ndarray, shape (m, k)
        Directions w (k = 6 for the whole wrench, 3 for a block), F_O.
    values : ndarray, shape (m,)
        ``h(w)`` [N or N m per unit of w].
    points : ndarray, shape (m, k)
        Maximisers ``U*`` (points of the set, on its boundary) [N or N m].
    """

    directions: FloatArray
    values: FloatArray
    points: FloatArray


class SocpSupport:
    """Support function ``max w.U_b`` over U (or a slice of U), built once and re-solved.

    Parameters
    ----------
    platform : Platform
    block : {"wrench", "force", "moment"}
        The coordinates looked at: the whole 6-D wrench or one 3-D block.
    fix : {None, "force", "moment"}
        The block held fixed (a slice); must differ from ``block`` and is only
        allowed when ``block`` is a 3-D block.

    Examples
    --------
    Forces available while the moment is held at the hover moment (zero):

    >>> h = SocpSupport(platform, block="force", fix="moment")   # doctest: +SKIP
    >>> h.solve([0, 0, -1], fixed=[0, 0, 0]).value                 # doctest: +SKIP
    """

    def __init__(self, platform: Platform, block: str = "wrench", fix: str | None = None) -> None:
        if block not in ("wrench", *BLOCKS):
            raise ArgumentError("block", f"must be wrench, force or moment, not {block!r}")
        if fix is not None and (fix not in BLOCKS or block == "wrench" or fix == block):
            raise ArgumentError("fix", f"cannot fix {fix!r} while looking at {block!r}")
        self.platform = platform
        self.block = block
        self.fix = fix
        self.dim = 6 if block == "wrench" else 3
        self._w = cp.Parameter(self.dim, name="w")
        self._lam = cp.Variable(3 * platform.n, name="Lambda")
        U = -(platform.B @ self._lam)
        self._Ub = U if block == "wrench" else U[BLOCKS[block]]
        cons = list(cone_constraints(platform, self._lam))
        self._c: cp.Parameter | None = None
        if fix is not None:
            self._c = cp.Parameter(3, name="fixed")
            cons.append(U[BLOCKS[fix]] == self._c)
        self._prob = cp.Problem(cp.Maximize(self._w @ self._Ub), cons)

    def solve(self, w: ArrayLike, fixed: ArrayLike | None = None) -> tuple[float, FloatArray]:
        """Support value and a support point for one direction.

        Parameters
        ----------
        w : array_like, shape (dim,)
            Direction (6 for ``block="wrench"``, else 3), F_O.
        fixed : array_like, shape (3,), optional
            Value of the fixed block [N or N m]; required for a slice.

        Returns
        -------
        value : float
            ``h(w)`` [N or N m per unit of w].
        point : ndarray, shape (dim,)
            A maximiser (a point of the set) [N or N m].

        Raises
        ------
        InfeasibleError
            The slice is empty (no feasible wrench has that fixed block).
        SolverError
            Any other non-optimal solver outcome.
        """
        self._set(w, fixed)
        return self._solve_current()

    def _set(self, w: ArrayLike, fixed: ArrayLike | None) -> None:
        self._w.value = np.asarray(w, dtype=float).reshape(self.dim)
        if self._c is not None:
            if fixed is None:
                raise ArgumentError("value", f"the slice with {self.fix} fixed needs a value for it")
            self._c.value = np.asarray(fixed, dtype=float).reshape(3)

    def _solve_current(self) -> tuple[float, FloatArray]:
        try:
            with warnings.catch_warnings():
                # "Solution may be inaccurate": the status below is checked instead.
                warnings.simplefilter("ignore", UserWarning)
                self._prob.solve(solver=cp.CLARABEL, **CLARABEL_OPTIONS)
        except cp.error.SolverError as exc:
            raise SolverError(f"Clarabel failed on a support direction: {exc}") from None
        st = self._prob.status
        if st in _INFEASIBLE:
            fixed = None if self._c is None or self._c.value is None else np.round(self._c.value, 6).tolist()
            raise InfeasibleError(f"the slice with {self.fix} = {fixed} is empty (solver status {st})")
        if st not in _OK or self._prob.value is None or self._Ub.value is None:
            raise SolverError(f"support SOCP ended with status {st!r}")
        return float(self._prob.value), np.asarray(self._Ub.value, dtype=float).reshape(self.dim)

    def many(self, W: ArrayLike, fixed: ArrayLike | None = None, progress: Progress | None = None) -> SupportSamples:
        """Support values and points for many directions (one re-solve each).

        Parameters
        ----------
        W : array_like, shape (m, dim)
            Directions, F_O.
        fixed : array_like, shape (3,), optional
            Value of the fixed block for a slice [N or N m].
        progress : callable, optional
            Called with the number of directions done after each solve (for a
            progress bar in the CLI; the library never prints).

        Returns
        -------
        SupportSamples
        """
        W2 = np.atleast_2d(np.asarray(W, dtype=float))
        vals = np.empty(W2.shape[0])
        pts = np.empty((W2.shape[0], self.dim))
        for k, w in enumerate(W2):
            self._set(w, fixed)
            vals[k], pts[k] = self._solve_current()
            if progress is not None:
                progress(k + 1)
        return SupportSamples(directions=W2, values=vals, points=pts)
