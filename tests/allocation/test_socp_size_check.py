"""The SOCP allocators share the compiled solvers' size pre-check (issue 22, item 4).

Before it, Clarabel ended a wrench of 1e308 components with ``NumericalError``: ``allocate
--solver socp`` exited 3 (could not decide) where every other solver said infeasible.
"""

import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.allocation.result import AllocationStatus
from smqtool.allocation.socp_clarabel import ClarabelAllocator, beyond_thrust_reason, thrust_bounds
from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import load_design

HUGE = [np.full(6, 1e308), np.array([1e308, 0, 0, 0, 0, 0]), np.array([0, 0, 0, 0, 0, -1e300])]


@pytest.mark.parametrize("U", HUGE, ids=["all", "force", "torque"])
@pytest.mark.parametrize("cls", [ClarabelAllocator, SocpAllocator], ids=["clarabel", "cvxpy"])
def test_huge_wrench_is_infeasible_by_size(cls, U):
    p = load_design("s3q-prototype").platform
    r = cls(p).solve(U)
    assert r.status is AllocationStatus.INFEASIBLE
    assert "exceeds" in r.reason and r.iterations == 0
    word = "u_f" if np.max(np.abs(U[:3])) > 0 else "u_tau"
    assert word in r.reason


def test_every_solver_gives_the_same_verdict_on_1e308():
    p = load_design("s3q-prototype").platform
    for solver in ("socp", "barrier", "dual"):
        assert allocate(p, np.full(6, 1e308), solver=solver).status is AllocationStatus.INFEASIBLE


def test_bounds_are_the_sums_of_the_thrust_bounds():
    p = load_design("s3q-prototype").platform
    fmax, tmax = thrust_bounds(p)
    assert fmax == pytest.approx(float(np.sum(p.max_thrust)))
    assert tmax == pytest.approx(float(np.sum(np.linalg.norm(p.d, axis=1) * p.max_thrust)))
    # at the bound (inside the 1e-9 slack) the solvers decide; beyond it the size does
    assert beyond_thrust_reason(np.array([fmax, 0, 0, 0, 0, 0]), fmax, tmax) is None
    assert beyond_thrust_reason(np.array([0, 0, 0, 0, 0, 1.01 * tmax]), fmax, tmax) is not None
