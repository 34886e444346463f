"""The infeasible-command policy: the nearest feasible wrench (an SOCP projection).

Checked by hand and against the closed-form support function.
"""

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.control.saturation import NearestFeasible
from smqtool.io import load_design
from smqtool.wrenchset.support import support


@pytest.fixture(scope="module")
def s3q():
    return load_design("s3q-prototype").platform


def test_feasible_wrench_projects_onto_itself(s3q):
    U = s3q.G() + np.array([2.0, -1.0, 0.5, 0.2, -0.1, 0.3])
    assert SocpAllocator(s3q).solve(U).feasible
    pr = NearestFeasible(s3q)(U)
    np.testing.assert_allclose(pr.U, U, atol=1e-4)  # eps tie-break biases by ~1e-5 N
    assert pr.distance < 1e-4


def test_triple_weight_projects_to_full_vertical_thrust(s3q):
    """3 G straight up is beyond n lambda_bar: the nearest feasible wrench is all thrust vertical, 3 x 11.8 N."""
    pr = NearestFeasible(s3q)(3 * s3q.G())
    np.testing.assert_allclose(pr.U, [0, 0, -3 * 11.8, 0, 0, 0], atol=1e-4)
    assert pr.distance == pytest.approx(3 * s3q.mbar * s3q.gravity - 3 * 11.8, abs=1e-4)


def test_projection_is_on_the_boundary_and_optimal_by_support_function(s3q):
    """Outside the set, the projection p satisfies w.p = h(w) for w = W^2 (U - p) (first-order optimality)."""
    rng = np.random.default_rng(40)
    proj = NearestFeasible(s3q)
    L = s3q.characteristic_length
    W2 = np.diag([1, 1, 1, 1 / L**2, 1 / L**2, 1 / L**2])
    for _ in range(10):
        U = s3q.G() + 40 * rng.standard_normal(6) * np.array([1, 1, 1, 0.3, 0.3, 0.3])
        if SocpAllocator(s3q).solve(U).feasible:
            continue
        pr = proj(U)
        w = W2 @ (U - pr.U)
        assert w @ pr.U == pytest.approx(float(support(s3q, w)), rel=1e-4, abs=1e-5)
