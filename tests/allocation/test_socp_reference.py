"""The reference SOCP allocator on cases with known answers."""

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.errors import InfeasibleError
from smqtool.io import bundled_designs, load_design

SYMMETRIC = ["s3q-prototype", "s2q-prototype", "s4q-square", "collinear-3q"]


@pytest.mark.parametrize("name", SYMMETRIC)
def test_hover_of_symmetric_designs_is_equal_share_straight_down(name):
    p = load_design(name).platform
    r = SocpAllocator(p).solve(p.G())
    assert r.feasible
    expect = np.tile([0.0, 0.0, p.mbar * p.gravity / p.n], (p.n, 1))
    np.testing.assert_allclose(r.Lambda, expect, atol=1e-6)  # [N]
    assert r.violation.max() <= 1e-7


@pytest.mark.parametrize("name", bundled_designs())
def test_far_wrench_is_infeasible_and_lambda_not_returned(name):
    p = load_design(name).platform
    U = p.G() * 10  # ten times the weight: beyond sum of thrust bounds for every bundled design
    assert 10 * p.mbar * p.gravity > p.max_thrust.sum()
    r = SocpAllocator(p).solve(U)
    assert not r.feasible and "infeasible" in r.status
    with pytest.raises(InfeasibleError):
        _ = r.Lambda


def test_rank5_wrench_outside_range_is_infeasible():
    p = load_design("s2q-prototype").platform
    U = p.G().copy()
    U[3] = 0.1  # roll torque about the bar: unactuated (Eq. (16))
    assert not SocpAllocator(p).solve(U).feasible
