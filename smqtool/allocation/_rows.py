"""Result objects from the output rows of the compiled allocators (barrier and dual), in one place.

A kernel output row holds ``Lambda (3n) [N]`` first and, at an offset ``fig``,
the figures block written by :func:`smqtool.allocation._nbcore.finish`:
``thrust (n) [N] | tilt (n) [rad] | thrust use (n) | tilt use (n) | violations (3) [N]``.
Each solver's own module documents the rest of its row.
"""

from __future__ import annotations

from collections.abc import Callable, Sequence

import numpy as np
from numpy.typing import NDArray

from smqtool.allocation._nbcore import BOUNDARY, FAILED, OPTIMAL
from smqtool.allocation.result import AllocationResult, fill_row

FloatArray = NDArray[np.float64]

__all__ = ["batch_rows", "relabel_socp", "row_result"]


def row_result(
    U: FloatArray,
    out: FloatArray,
    fig: int,
    names: Sequence[str],
    solver: str,
    status: str,
    iterations: int,
    cost: float,
    flags: Sequence[float],
) -> AllocationResult:
    """An optimal result from one output row ``out`` (a fresh array: its views are kept).

    Parameters
    ----------
    U : ndarray, shape (6,)
        The wrench [N, N m].
    out : ndarray
        The row; ``Lambda = out[:3n]``, the figures block at ``out[fig:]``.
    fig : int
        Offset of the figures block.
    names : sequence of str, length n
        Quadrotor names.
    solver, status : str
    iterations : int
    cost : float
        1/2 |Lambda|^2 [N^2].
    flags : sequence of float, length 2n
        ``[thrust_i, joint_i]`` active flags (1.0 / 0.0), see ``_nbcore.active_flags``.
    """
    n = len(names)
    blk = out[fig : fig + 4 * n].reshape(4, n)  # thrust, tilt, thrust use, tilt use
    active: list[str] = []
    for i in range(n):
        if flags[2 * i]:
            active.append(f"{names[i]}:thrust")
        if flags[2 * i + 1]:
            active.append(f"{names[i]}:joint")
    return AllocationResult._trusted(
        U=U,
        feasible=True,
        solver=solver,
        status=status,
        iterations=iterations,
        cost=cost,
        thrust=blk[0],
        tilt=blk[1],
        thrust_use=blk[2],
        tilt_use=blk[3],
        active=tuple(active),
        violation=out[fig + 4 * n : fig + 4 * n + 3],
        _Lambda=out[: 3 * n].reshape(n, 3),
    )


def relabel_socp(
    U: FloatArray, r: AllocationResult, status: str, res: AllocationResult | None = None
) -> AllocationResult:
    """A hand-over to the SOCP: solver ``socp``, the given status, r's iterations and res's figures (default r)."""
    f = r if res is None else res
    return AllocationResult(
        U=U,
        feasible=r.feasible,
        solver="socp",
        status=status,
        iterations=r.iterations,
        cost=f.cost,
        thrust=f.thrust,
        tilt=f.tilt,
        thrust_use=f.thrust_use,
        tilt_use=f.tilt_use,
        active=f.active,
        violation=f.violation,
        _Lambda=f._Lambda,
    )


def batch_rows(
    W: FloatArray,
    outs: FloatArray,
    status: NDArray[np.int64],
    n: int,
    fig: int,
    cost_col: int,
    hand_over: Callable[[FloatArray, int], AllocationResult],
) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, int]:
    """Stacked batch arrays from the kernels' output rows; BOUNDARY / FAILED rows go to ``hand_over(U, status)``.

    Returns
    -------
    feasible : (m,) bool
    Lambda : (m, n, 3) [N], zeros where infeasible
    cost : (m,) [N^2], +inf where infeasible
    tilt : (m, n) [rad], zeros where infeasible
    thrust_use : (m, n), zeros where infeasible
    handed : int
        Number of samples handed over.
    """
    m = W.shape[0]
    L = outs[:, : 3 * n].reshape(m, n, 3)
    tilt = outs[:, fig + n : fig + 2 * n]
    tu = outs[:, fig + 2 * n : fig + 3 * n]
    cost = outs[:, cost_col]
    feas = status == OPTIMAL
    hand = np.flatnonzero((status == BOUNDARY) | (status == FAILED))
    for i in hand:
        fill_row(hand_over(W[i], int(status[i])), int(i), feas, L, cost, tilt, tu)
    return feas, L, cost, tilt, tu, int(hand.size)
