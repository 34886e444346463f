"""The force set U_f, the moment set U_tau and their hover slices as polytope pairs (Section III-B, Fig. 4).

* ``U_f = {u_f : [u_f; u_tau] in U} = -sum_i K_i`` and
  ``U_tau = -sum_i S(d_i) K_i`` are the projections of the feasible control set
  ``U = {-B Lambda : Lambda_i in K_i}`` (docs/conventions.md, Section 3); their support
  functions have the closed form of :mod:`smqtool.wrenchset.support`, or come
  from the SOCP of :mod:`smqtool.wrenchset.reference.cvxpy_support` (``method="socp"``).
* The **hover slices** hold the other block at the hover wrench
  ``G = [-mbar g e3; 0]`` (level attitude): the forces available while the
  moment is ``0``, and the moments available while the force is ``-mbar g e3``.
  They have no closed form and always use the SOCP.

Accuracy: with the closed form, support values and points are exact to
round-off, so the bound of :mod:`smqtool.wrenchset.polytopes.polytope` is a proof. On
the SOCP path they are accurate to Clarabel's tolerances (1e-9 relative,
:data:`smqtool.wrenchset.reference.cvxpy_support.CLARABEL_OPTIONS`), and the bound holds
up to that.

Differences to the paper: Fig. 4 shows the projections only; the slices are
the sets that matter when the other block is pinned (e.g. hovering while
pushing sideways), and they are smaller.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import ArgumentError, BudgetError
from smqtool.limits import DEFAULT_DIRECTIONS, MAX_DIRECTIONS
from smqtool.model.platform import Platform
from smqtool.wrenchset.polytopes.polytope import Oracle, SetApproximation, approximate_set
from smqtool.wrenchset.reference.cvxpy_support import SocpSupport
from smqtool.wrenchset.support import BLOCKS, projection_support, projection_support_point

FloatArray = NDArray[np.float64]
Progress = Callable[[int], None]

__all__ = [
    "DEFAULT_DIRECTIONS",
    "DEFAULT_REFINE",
    "MAX_DIRECTIONS",
    "METHODS",
    "SLICES",
    "FeasibleSets",
    "expected_solves",
    "feasible_sets",
    "set_oracle",
]

#: Default number of refinement rounds (README, "feasible-set"); the directions' default and bound: smqtool.limits.
DEFAULT_REFINE = 4
METHODS = ("closed-form", "socp")
SLICES = ("none", "hover")
_UNITS = {"force": "N", "moment": "N m"}
_OTHER = {"force": "moment", "moment": "force"}


def set_oracle(
    platform: Platform,
    block: str,
    method: str = "closed-form",
    fixed: FloatArray | None = None,
    progress: Progress | None = None,
) -> Oracle:
    """Support oracle ``W (m, 3) -> (h (m,), X (m, 3))`` of a force/moment set or slice.

    Parameters
    ----------
    platform : Platform
    block : {"force", "moment"}
    method : {"closed-form", "socp"}
        Ignored (always SOCP) when ``fixed`` is given.
    fixed : ndarray, shape (3,), optional
        Value of the other block for a slice [N m when block is force, N when moment].
    progress : callable, optional
        Called with the running number of SOCP solves (SOCP path only).
    """
    if block not in BLOCKS:
        raise ArgumentError("block", f"must be force or moment, not {block!r}")
    if method not in METHODS:
        raise ArgumentError("method", f"must be one of {', '.join(METHODS)}, not {method!r}")
    if fixed is None and method == "closed-form":

        def closed(W: FloatArray) -> tuple[FloatArray, FloatArray]:
            return projection_support(platform, W, block), projection_support_point(platform, W, block)

        return closed
    solver = SocpSupport(platform, block=block, fix=None if fixed is None else _OTHER[block])
    done = [0]

    def step(k: int) -> None:
        if progress is not None:
            progress(done[0] + k)

    def socp(W: FloatArray) -> tuple[FloatArray, FloatArray]:
        res = solver.many(W, fixed=fixed, progress=step)
        done[0] += len(W)
        return res.values, res.points

    return socp


@dataclass(frozen=True)
class FeasibleSets:
    """Polytope pairs of the force and moment sets of one design (or of their hover slices).

    Attributes
    ----------
    design : str
        Platform name.
    slice : str
        ``"none"`` (projections U_f, U_tau) or ``"hover"`` (slices at G).
    method : str
        ``"closed-form"`` or ``"socp"`` (slices are always ``"socp"``).
    G : ndarray, shape (6,)
        Hover wrench ``[-mbar g e3; 0]`` at level attitude, F_O at x_c [N, N m].
    force : SetApproximation
        U_f, or the forces available with the moment held at G's moment.
    moment : SetApproximation
        U_tau, or the moments available with the force held at G's force.
    """

    design: str
    slice: str
    method: str
    G: FloatArray
    force: SetApproximation
    moment: SetApproximation

    def set(self, block: str) -> SetApproximation:
        """The approximation of ``"force"`` or ``"moment"``."""
        return self.force if block == "force" else self.moment

    def G_block(self, block: str) -> FloatArray:
        """G's force (or moment) part, shape (3,) [N or N m]."""
        return np.asarray(self.G[BLOCKS[block]], dtype=float)


def feasible_sets(
    platform: Platform,
    directions: int = DEFAULT_DIRECTIONS,
    refine: int = DEFAULT_REFINE,
    slice: str = "none",
    method: str = "closed-form",
    progress: Callable[[str, int], None] | None = None,
) -> FeasibleSets:
    """Build the inner/outer polytopes of the force and moment sets (or their hover slices).

    Parameters
    ----------
    platform : Platform
    directions : int
        Support directions per set (>= 8): half uniform, half added by ``refine``
        sandwich rounds where the gap is largest (no refinement: all uniform).
    refine : int
        Refinement rounds (>= 0).
    slice : {"none", "hover"}
    method : {"closed-form", "socp"}
        Support function for the projections; slices always use the SOCP.
    progress : callable, optional
        ``progress(block, solves_done)`` on the SOCP path.

    Returns
    -------
    FeasibleSets

    Raises
    ------
    SmqError
        Bad ``directions``, ``refine``, ``slice`` or ``method``.
    BudgetError
        ``directions`` above :data:`MAX_DIRECTIONS`.
    InfeasibleError
        A hover slice is empty (the design cannot hold G's force and moment together).
    """
    if directions < 8:
        raise ArgumentError("directions", f"must be at least 8, not {directions}")
    if directions > MAX_DIRECTIONS:
        raise BudgetError(
            "directions",
            f"{directions:,} support directions exceed the limit of {MAX_DIRECTIONS:,}: use fewer"
            f" (default {DEFAULT_DIRECTIONS:,})",
        )
    if refine < 0:
        raise ArgumentError("refine", f"must be >= 0, not {refine}")
    if slice not in SLICES:
        raise ArgumentError("slice", f"must be one of {', '.join(SLICES)}, not {slice!r}")
    G = platform.G()
    used = "socp" if slice == "hover" else method
    out: dict[str, SetApproximation] = {}
    for block in ("force", "moment"):
        fixed = np.asarray(G[BLOCKS[_OTHER[block]]], dtype=float) if slice == "hover" else None

        def prog(k: int, b: str = block) -> None:
            if progress is not None:
                progress(b, k)

        oracle = set_oracle(platform, block, method, fixed, prog)
        name = block if slice == "none" else f"{block} | {_OTHER[block]} = G"
        out[block] = approximate_set(oracle, directions, name, _UNITS[block], used, refine=refine)
    return FeasibleSets(design=platform.name, slice=slice, method=used, G=G, force=out["force"], moment=out["moment"])


def expected_solves(directions: int) -> int:
    """Upper bound on oracle evaluations of one set (for a progress bar's total)."""
    return 2 * directions + 7
