"""Result object and status of the optimal thrust allocation (9)-(12).

Every allocator says what it found with an :class:`AllocationStatus` and a
free-text ``reason`` (the evidence). The one way to say "infeasible" is
``status is AllocationStatus.INFEASIBLE`` (no allocation exists, the reason
gives the certificate); ``UNDECIDED`` means the numerics could not decide and
no allocation is returned either. ``feasible`` is ``status is OPTIMAL``.
"""

from __future__ import annotations

import enum
import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.kernels.core import CONE_TOL, EQ_TOL
from smqtool.errors import ArgumentError, InfeasibleError, UndecidedError
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = [
    "CONE_TOL",
    "EQ_TOL",
    "VIOLATION_TOL",
    "AllocationResult",
    "AllocationStatus",
    "check_wrench",
    "constraint_violation",
    "fill_row",
    "meets_tolerance",
]

#: The SOCP accepts its own (interior-point) answer when it violates (10)-(12) by at most this,
#: relative to max(1, |U|_inf) [N]; answers of the other solvers meet ``EQ_TOL`` / ``CONE_TOL``.
VIOLATION_TOL = 1e-6


class AllocationStatus(enum.StrEnum):
    """What an allocation found (str-valued: JSON and comparisons with strings see the value)."""

    #: An allocation meeting the solver's documented tolerances.
    OPTIMAL = "optimal"
    #: No allocation exists; ``reason`` gives the evidence (a certificate).
    INFEASIBLE = "infeasible"
    #: The numerics could not decide; ``reason`` says why. Not an allocation.
    UNDECIDED = "undecided"


_OPTIMAL = AllocationStatus.OPTIMAL


def check_wrench(U: ArrayLike) -> FloatArray:
    """U as a float array (6,); ArgumentError on a wrong shape or a NaN/inf entry (finite extremes pass)."""
    Uv = np.array(U, dtype=float).reshape(-1)
    vals = Uv.tolist()
    if len(vals) != 6:
        raise ArgumentError("U", f"a wrench has 6 components, got shape {np.shape(U)}")
    # a finite sum means no NaN/inf (cheaper than np.isfinite); an overflowing sum is checked one by one
    if not math.isfinite(sum(vals)) and not all(map(math.isfinite, vals)):
        raise ArgumentError("U", f"wrench contains NaN or infinite values: {vals}")
    return Uv


def meets_tolerance(U: FloatArray, violation: FloatArray) -> bool:
    """Whether violations (3,) [N] of an allocation of U meet ``EQ_TOL max(1, |U|_inf)`` and ``CONE_TOL``."""
    return bool(
        violation[0] <= EQ_TOL * max(1.0, float(np.max(np.abs(U))))
        and violation[1] <= CONE_TOL
        and violation[2] <= CONE_TOL
    )


def constraint_violation(platform: Platform, U: FloatArray, Lambda: FloatArray) -> FloatArray:
    """Violations of (10), the cone (2) and the thrust bound (12), each >= 0 [N].

    Parameters
    ----------
    platform : Platform
    U : ndarray, shape (6,)
        Wrench asked for, F_O at x_c [N, N m].
    Lambda : ndarray, shape (n, 3)
        Thrust vectors, F_O [N].

    Returns
    -------
    ndarray, shape (3,)
        ``[max |B Lambda + U|, max (|L_i| cos phi_i - p_i.L_i)+, max (|L_i| - lambda_bar_i)+]``.
    """
    L = np.asarray(Lambda, dtype=float)
    eq = float(np.max(np.abs(platform.B @ L.reshape(-1) + U)))
    nrm = np.linalg.norm(L, axis=1)
    cone = float(np.max(np.maximum(nrm * np.cos(platform.joint_range) - np.sum(platform.p * L, axis=1), 0.0)))
    thr = float(np.max(np.maximum(nrm - platform.max_thrust, 0.0)))
    return np.array([eq, cone, thr])


@dataclass(frozen=True)
class AllocationResult:
    """Outcome of allocating one wrench U to thrust vectors Lambda (Eqs. (9)-(12)).

    Attributes
    ----------
    U : ndarray, shape (6,)
        Wrench asked for, F_O at the system CoM [N, N m].
    status : AllocationStatus
        OPTIMAL, INFEASIBLE or UNDECIDED (see the module docstring).
    reason : str
        How the solver got there / the evidence, free text (may be empty).
    solver : str
        ``socp``, ``barrier``, ``dual`` or ``closed-form``.
    iterations : int
        Solver iterations (0 for closed forms).
    cost : float
        1/2 |Lambda|^2 [N^2] (Eq. (9)); +inf when infeasible.
    thrust : ndarray, shape (n,)
        |Lambda_i| [N] (zeros when infeasible).
    tilt : ndarray, shape (n,)
        Angle between Lambda_i and its joint axis p_i [rad] (zeros when infeasible).
    thrust_use, tilt_use : ndarray, shape (n,)
        thrust / lambda_bar_i and tilt / phi_i (1 = at the limit).
    active : tuple of str
        Constraints within 1e-6 relative of their limit, e.g. ``"q2:thrust"``.
    violation : ndarray, shape (3,)
        See :func:`constraint_violation` (zeros when infeasible).
    """

    U: FloatArray
    status: AllocationStatus
    reason: str
    solver: str
    iterations: int
    cost: float
    thrust: FloatArray
    tilt: FloatArray
    thrust_use: FloatArray
    tilt_use: FloatArray
    active: tuple[str, ...]
    violation: FloatArray
    _Lambda: FloatArray = field(repr=False)

    @property
    def feasible(self) -> bool:
        """Whether thrust vectors inside every cone and bound produce U (status OPTIMAL)."""
        return self.status is AllocationStatus.OPTIMAL

    @property
    def status_text(self) -> str:
        """``"status (reason)"``, or the status alone without a reason (the JSON ``status`` value)."""
        return f"{self.status.value} ({self.reason})" if self.reason else self.status.value

    @property
    def Lambda_stored(self) -> FloatArray:
        """The stored thrust vectors (n, 3), F_O [N], whatever the status (the allocators' own hand-overs).

        :attr:`Lambda` is the checked read (it raises unless the result is feasible); this one is for
        the allocators, which relabel or polish a result before anyone reads it.
        """
        return self._Lambda

    @property
    def Lambda(self) -> FloatArray:
        """Thrust vectors Lambda_i, shape (n, 3), F_O [N].

        Raises
        ------
        InfeasibleError
            When the wrench is infeasible: there is no allocation to return.
        UndecidedError
            When the solver could not decide.
        """
        if self.status is AllocationStatus.UNDECIDED:
            raise UndecidedError(f"wrench {np.round(self.U, 4).tolist()}: {self.solver} {self.status_text}")
        if not self.feasible:
            raise InfeasibleError(f"wrench {np.round(self.U, 4).tolist()} is infeasible ({self.solver}: {self.reason})")
        return self._Lambda

    def to_dict(self, names: Sequence[str]) -> dict[str, Any]:
        """JSON-ready summary (keys documented in the README, "smqtool allocate").

        Parameters
        ----------
        names : sequence of str, length n
            Quadrotor names, in platform order.
        """
        doc: dict[str, Any] = {
            "feasible": bool(self.feasible),
            "solver": self.solver,
            "status": self.status_text,
            "iterations": int(self.iterations),
            "wrench": {"force_N": self.U[:3].tolist(), "torque_Nm": self.U[3:].tolist()},
            "cost_N2": float(self.cost) if self.feasible else None,
            "active": list(self.active),
            "violation_N": self.violation.tolist() if self.feasible else None,
            "quadrotors": [],
        }
        for i, name in enumerate(names):
            q: dict[str, Any] = {"name": name}
            if self.feasible:
                q.update(
                    Lambda_N=self._Lambda[i].tolist(),
                    thrust_N=float(self.thrust[i]),
                    thrust_use=float(self.thrust_use[i]),
                    tilt_deg=float(np.degrees(self.tilt[i])),
                    tilt_use=float(self.tilt_use[i]),
                )
            doc["quadrotors"].append(q)
        return doc

    @classmethod
    def trusted(cls, U: FloatArray, reason: str, **fields: Any) -> AllocationResult:
        """Internal fast constructor for the compiled solvers (about 1.5 us cheaper than ``__init__``).

        Skips the frozen-dataclass ``__setattr__`` path; the caller passes every
        field but ``U``, ``status`` and ``reason`` (an OPTIMAL result), already of the
        right type and shape.
        """
        obj = object.__new__(cls)
        d = obj.__dict__
        d["U"] = U
        d["status"] = _OPTIMAL
        d["reason"] = reason
        d.update(fields)
        return obj

    @classmethod
    def build(
        cls,
        platform: Platform,
        U: FloatArray,
        Lambda: FloatArray | None,
        solver: str,
        status: AllocationStatus,
        reason: str,
        iterations: int,
    ) -> AllocationResult:
        """Assemble a result, computing the per-quadrotor figures from Lambda.

        Lambda is None exactly when status is not OPTIMAL (no allocation).
        """
        n = platform.n
        if (Lambda is None) != (status is not AllocationStatus.OPTIMAL):
            raise ArgumentError("Lambda", f"an allocation goes with status OPTIMAL only (status {status!r})")
        if Lambda is None:
            z = np.zeros(n)
            return cls(
                U, status, reason, solver, iterations, float("inf"), z, z, z, z, (), np.zeros(3), np.zeros((n, 3))
            )
        L = np.asarray(Lambda, dtype=float).reshape(n, 3)
        thrust = np.linalg.norm(L, axis=1)
        cosang = np.sum(platform.p * L, axis=1) / np.maximum(thrust, 1e-300)
        tilt = np.where(thrust > 1e-12, np.arccos(np.clip(cosang, -1.0, 1.0)), 0.0)
        tu = thrust / platform.max_thrust
        au = tilt / platform.joint_range
        active: list[str] = []
        for i, q in enumerate(platform.quadrotors):
            if tu[i] > 1 - 1e-6:
                active.append(f"{q.name}:thrust")
            if au[i] > 1 - 1e-6 and thrust[i] > 1e-9:
                active.append(f"{q.name}:joint")
        return cls(
            U=np.asarray(U, dtype=float),
            status=status,
            reason=reason,
            solver=solver,
            iterations=iterations,
            cost=0.5 * float(np.sum(L * L)),
            thrust=thrust,
            tilt=tilt,
            thrust_use=tu,
            tilt_use=au,
            active=tuple(active),
            violation=constraint_violation(platform, np.asarray(U, dtype=float), L),
            _Lambda=L,
        )


def fill_row(
    r: AllocationResult,
    i: int,
    feasible: NDArray[np.bool_],
    undecided: NDArray[np.bool_],
    Lambda: FloatArray,
    cost: FloatArray,
    tilt: FloatArray,
    thrust_use: FloatArray,
) -> None:
    """Write one result into row i of stacked batch arrays (zeros / +inf cost when infeasible).

    Shapes: feasible, undecided (m,), Lambda (m, n, 3) [N], cost (m,) [N^2], tilt (m, n) [rad], thrust_use (m, n).
    """
    feasible[i] = r.feasible
    undecided[i] = r.status is AllocationStatus.UNDECIDED
    if r.feasible:
        Lambda[i] = r._Lambda
        cost[i] = r.cost
        tilt[i] = r.tilt
        thrust_use[i] = r.thrust_use
    else:
        Lambda[i] = 0.0
        cost[i] = np.inf
        tilt[i] = 0.0
        thrust_use[i] = 0.0
