"""The dual semismooth Newton allocator against the reference SOCP, the barrier method and closed forms.

Tolerances (acceptance of issue 4, as for the barrier solver): Lambda within
1e-5 relative and cost within 1e-6 relative of the SOCP (Clarabel at 1e-10
tolerances), constraint violations <= 1e-9, the same feasibility verdicts.
The sector projection, its Jacobian and the infeasibility certificate are each
checked against an independent computation (cvxpy projection, central finite
differences, the closed-form support function of docs/conventions.md Section 3).
"""

import cvxpy as cp
import numpy as np
import pytest

from smqtool.allocation import allocate, allocate_batch
from smqtool.allocation.dual import DUAL_CERT_TOL, DualAllocator
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels import dual as DK
from smqtool.allocation.kernels import dual_newton as DN
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.errors import ArgumentError
from smqtool.io import load_design
from smqtool.wrenchset.support import sector_support, support, support_point
from tests.allocation.conftest import (
    assert_all_infeasible,
    assert_allocation_valid,
    feasible_wrenches,
    infeasible_wrenches,
    inside_lambdas,
    rel_err,
)

RANK6 = ["s3q-prototype", "s3q-tilted", "s4q-square", "s6q-hexagon"]
N_FEASIBLE = 1200  # per design (plus 300 near hover and 200 with a quadrotor switched off)


def _unit(rng, m):
    v = rng.normal(size=(m, 3))
    return v / np.linalg.norm(v, axis=1, keepdims=True)


def _sector_points(rng, p, phi, lb, m):
    """Random points of the sector K (m, 3), a third of them on its cone surface, a third on its sphere."""
    e = np.cross(p, [1.0, 0.0, 0.0]) if abs(p[0]) < 0.9 else np.cross(p, [0.0, 1.0, 0.0])
    e /= np.linalg.norm(e)
    f = np.cross(p, e)
    th = phi * np.sqrt(rng.uniform(size=m))
    th[: m // 3] = phi
    r = lb * rng.uniform(size=m)
    r[m // 3 : 2 * m // 3] = lb
    az = rng.uniform(0, 2 * np.pi, size=m)
    d = np.cos(th)[:, None] * p + (np.sin(th) * np.cos(az))[:, None] * e + (np.sin(th) * np.sin(az))[:, None] * f
    return r[:, None] * d


@pytest.mark.filterwarnings("ignore:Solution may be inaccurate")
@pytest.mark.parametrize("phi_deg", [0.5, 20.0, 32.0, 60.0, 90.0])
def test_projection_onto_a_sector_is_the_euclidean_projection(phi_deg):
    """x = P_K(v) iff x in K and (v - x).(y - x) <= 0 for every y in K (checked on 3000 sampled y),
    and it agrees with the cvxpy projection (Clarabel, default tolerances, to 1e-4)."""
    rng = np.random.default_rng(5)
    p, lb, phi = _unit(rng, 1)[0], 1.3, np.radians(phi_deg)
    Y = _sector_points(rng, p, phi, lb, 3000)
    x_var, v_par = cp.Variable(3), cp.Parameter(3)
    prob = cp.Problem(
        cp.Minimize(cp.sum_squares(x_var - v_par)),
        [cp.norm(x_var) <= lb, np.cos(phi) * cp.norm(x_var) <= p @ x_var],
    )
    x, J = np.empty(3), np.empty((3, 3))
    seen = {"interior": 0, "sphere": 0, "cone": 0, "rim": 0, "apex": 0}
    for v in rng.normal(size=(150, 3)) * 1.5:
        rho = DN.project(*v, p, np.cos(phi), np.sin(phi), lb, x, J)
        nx = np.linalg.norm(x)
        assert nx <= lb * (1 + 1e-15) and p @ x >= np.cos(phi) * nx - 1e-15
        assert np.max((Y - x) @ (v - x)) <= 1e-12
        v_par.value = v
        prob.solve(solver=cp.CLARABEL)
        if prob.status == cp.OPTIMAL:
            assert np.linalg.norm(x - v) <= np.linalg.norm(x_var.value - v) + 1e-5  # cvxpy's accuracy
            np.testing.assert_allclose(x, x_var.value, atol=1e-4)
        # support function of the sector: lb |P_C(v)| against the closed form
        assert lb * rho == pytest.approx(sector_support(v, p, phi, lb), rel=1e-9, abs=1e-12)
        on_cone = abs(p @ x - np.cos(phi) * nx) < 1e-12
        on_sphere = abs(nx - lb) < 1e-12
        if nx == 0:
            seen["apex"] += 1
        elif on_cone:
            seen["rim" if on_sphere else "cone"] += 1
        else:
            seen["sphere" if on_sphere else "interior"] += 1
    assert sum(k > 0 for k in seen.values()) >= 3, seen  # several regions of the projection are visited


@pytest.mark.parametrize("phi_deg", [5.0, 32.0, 90.0])
def test_projection_jacobian_matches_finite_differences(phi_deg):
    rng = np.random.default_rng(6)
    p, lb, phi = _unit(rng, 1)[0], 1.0, np.radians(phi_deg)
    c, s = np.cos(phi), np.sin(phi)
    x, J, xp, xm, Jd = np.empty(3), np.empty((3, 3)), np.empty(3), np.empty(3), np.empty((3, 3))
    h = 1e-6
    for v in rng.normal(size=(300, 3)) * 1.5:
        DN.project(*v, p, c, s, lb, x, J)
        Jfd = np.empty((3, 3))
        for k in range(3):
            e = np.zeros(3)
            e[k] = h
            DN.project(*(v + e), p, c, s, lb, xp, Jd)
            DN.project(*(v - e), p, c, s, lb, xm, Jd)
            Jfd[:, k] = (xp - xm) / (2 * h)
        np.testing.assert_allclose(J, Jfd, atol=1e-6)  # random points are a.s. away from the kinks
        np.testing.assert_allclose(J, J.T, atol=1e-14)


def _socp_arrays(p, W):
    ref = ClarabelAllocator(p)
    R = [ref.solve(U) for U in W]
    feas = np.array([r.feasible for r in R])
    L = np.array([r.Lambda if r.feasible else np.zeros((p.n, 3)) for r in R])
    cost = np.array([r.cost for r in R])
    return feas, L, cost


def _switched_off(p, rng, m):
    """Feasible wrenches made with one random quadrotor at zero thrust (optimal allocations near an apex)."""
    L = inside_lambdas(p, rng, m)
    L[np.arange(m), rng.integers(0, p.n, size=m)] = 0.0
    return -(L.reshape(m, -1) @ p.B.T)


@pytest.mark.parametrize("name", RANK6)
def test_matches_socp_and_barrier_on_random_feasible_wrenches(name, rng):
    p = load_design(name).platform
    W = np.vstack(
        [
            feasible_wrenches(p, rng, N_FEASIBLE),
            p.G() + rng.normal(size=(300, 6)) * np.r_[2.0, 2.0, 2.0, 0.3, 0.3, 0.3],
            _switched_off(p, rng, 200),
        ]
    )
    b = allocate_batch(p, W, solver="dual")
    feas, L, cost = _socp_arrays(p, W)
    assert feas[:N_FEASIBLE].all() and feas[-200:].all()
    np.testing.assert_array_equal(b.feasible, feas)
    ok = feas
    assert rel_err(b.Lambda[ok], L[ok]).max() < 1e-5
    assert (np.abs(b.cost[ok] - cost[ok]) / cost[ok]).max() < 1e-6
    active = (b.thrust_use[ok] > 1 - 1e-6) | (b.tilt_use[ok] > 1 - 1e-6)
    assert active.any(axis=1).sum() >= 200  # the constraints are exercised
    # and the paper's method (an independent algorithm on other coordinates) agrees more tightly still
    bb = allocate_batch(p, W, solver="barrier")
    np.testing.assert_array_equal(bb.feasible, b.feasible)
    assert rel_err(b.Lambda[ok], bb.Lambda[ok]).max() < 1e-6


@pytest.mark.parametrize("name", RANK6)
def test_returned_solutions_violate_constraints_by_at_most_1e_9(name, rng):
    p = load_design(name).platform
    alloc = DualAllocator(p)
    for U in np.vstack([feasible_wrenches(p, rng, 250), _switched_off(p, rng, 50)]):
        r = alloc.solve(U)
        assert r.feasible and r.solver == "dual", r.status
        assert r.violation.max() <= 1e-9, r.violation
        assert_allocation_valid(p, U, r.Lambda, eq=1e-9, cone=1e-12)


@pytest.mark.parametrize("name", RANK6)
def test_infeasible_wrenches_come_with_a_separating_hyperplane(name, rng):
    p = load_design(name).platform
    W, w = infeasible_wrenches(p, rng, 300)
    assert np.all(np.sum(w * W, axis=1) > support(p, w))  # independent certificate
    b = allocate_batch(p, W, solver="dual")
    assert_all_infeasible(b)
    assert b.solver == "dual"
    alloc = DualAllocator(p)
    out = np.empty(DK.dual_out_width(p.n))
    for U in W[:60]:
        st = DK.dual_one(U, alloc.D, p.n, alloc.tol, DUAL_CERT_TOL, False, out)
        assert st == core.INFEASIBLE
        wu, gap = alloc.separation(U, *alloc.z_and_margin(out))
        # the dual's hyperplane, checked with the closed-form support function of the feasible set
        assert gap > 0 and wu @ U - support(p, wu[None])[0] == pytest.approx(gap, rel=1e-6, abs=1e-9)
    r = alloc.solve(W[0])
    assert not r.feasible and r.status_text.startswith("infeasible (dual certificate")
    feas, _, _ = _socp_arrays(p, W[:100])
    assert not feas.any()


@pytest.mark.parametrize("name", ["s3q-prototype", "s6q-hexagon"])
def test_wrenches_on_the_boundary_agree_with_the_socp(name):
    """Support points, exactly on the boundary of the set (no strictly feasible allocation exists)."""
    p = load_design(name).platform
    rng = np.random.default_rng(3)
    W = support_point(p, rng.normal(size=(60, 6)))
    alloc, ref = DualAllocator(p), ClarabelAllocator(p)
    undecided = 0
    for U in W:
        r, s = alloc.solve(U), ref.solve(U)
        undecided += r.status == "undecided"
        assert r.feasible == s.feasible or r.status == "undecided"
        if r.solver == "socp":
            assert "boundary" in r.reason or "failed" in r.reason or "missed" in r.reason
        if r.feasible:
            # relative 1e-5, absolute 1e-9 N where the support point is U = 0 (Lambda = 0)
            assert np.linalg.norm(r.Lambda - s.Lambda) <= 1e-5 * np.linalg.norm(s.Lambda) + 1e-9
            assert_allocation_valid(p, U, r.Lambda, eq=1e-9 * max(1, np.abs(U).max()), cone=1e-9)
    assert undecided <= len(W) // 2, undecided


def test_hover_and_an_extreme_point():
    p = load_design("s3q-prototype").platform
    r = allocate(p, p.G(), solver="dual")
    assert r.iterations == 0 and "unconstrained" in r.reason
    np.testing.assert_allclose(r.Lambda, np.tile([0, 0, p.mbar * p.gravity / 3], (3, 1)), atol=1e-12)
    L0 = p.max_thrust[:, None] * p.p  # full thrust along every axis: the extreme point in -e3 force
    r = DualAllocator(p).solve(-(p.B @ L0.ravel()))
    assert r.feasible and r.solver == "dual" and r.violation.max() <= 1e-9
    np.testing.assert_allclose(r.Lambda, L0, atol=1e-9)
    assert set(r.active) == {f"q{i}:thrust" for i in (1, 2, 3)}


def test_newton_converges_in_few_steps(rng):
    """Semismooth Newton is locally quadratic: constrained random wrenches need only a handful of steps."""
    p = load_design("s6q-hexagon").platform
    alloc = DualAllocator(p)
    R = [alloc.solve(U) for U in feasible_wrenches(p, rng, 400)]
    assert all(r.solver == "dual" for r in R)  # no hand-over hides a slow solve
    its = np.array([r.iterations for r in R])
    assert (its > 0).sum() >= 100 and its.max() <= 12


def test_nan_is_refused():
    with pytest.raises(ArgumentError, match="NaN"):
        DualAllocator(load_design("s3q-prototype").platform).solve([0, 0, np.nan, 0, 0, 0])


@pytest.mark.parametrize("name", ["collinear-3q", "s2q-prototype"])
def test_rank5_designs_match_socp_and_the_closed_form(name, rng):
    """Collinear attachment points (rank B = 5): the dual works in the 5-D range of B."""
    from smqtool.allocation.closed_form import closed_form_eligible

    p = load_design(name).platform
    W = np.vstack([feasible_wrenches(p, rng, 800), _switched_off(p, rng, 100)])
    b = allocate_batch(p, W, solver="dual")
    feas, L, cost = _socp_arrays(p, W)
    assert feas.all() and b.feasible.all() and b.solver == "dual"
    assert rel_err(b.Lambda, L).max() < 1e-5
    assert (np.abs(b.cost - cost) / cost).max() < 1e-6
    active = (b.thrust_use > 1 - 1e-6) | (b.tilt_use > 1 - 1e-6)
    assert active.any(axis=1).sum() >= 100
    if closed_form_eligible(p) is None:  # the S2Q: an exact closed form to compare with
        cf = allocate_batch(p, W, solver="closed-form")
        assert rel_err(b.Lambda, cf.Lambda).max() < 1e-7
    Wi, w = infeasible_wrenches(p, rng, 200)  # in range(B), beyond the support function
    assert not allocate_batch(p, Wi, solver="dual").feasible.any()


def test_rank5_torque_about_the_bar_is_infeasible_with_its_certificate():
    """A wrench with a component along null(B^T) (Eq. (16)) beyond 1e-9 cannot be produced."""
    from smqtool.model.actuation import analyse_actuation

    p = load_design("collinear-3q").platform
    Nv = analyse_actuation(p).unactuated[:, 0]
    alloc = DualAllocator(p)
    for eps, expect in ((1e-6, False), (1e-11, True)):
        r = alloc.solve(p.G() + eps * Nv)
        assert r.feasible == expect, r.status_text
        if not expect:
            assert r.status_text.startswith("infeasible (dual certificate") and f"{eps:.3g}" in r.reason
    out = np.empty(DK.dual_out_width(p.n))
    U = p.G() + 1e-6 * Nv
    assert DK.dual_one(U, alloc.D, p.n, alloc.tol, DUAL_CERT_TOL, False, out) == core.INFEASIBLE
    wu, gap = alloc.separation(U, *alloc.z_and_margin(out))
    assert gap == pytest.approx(1e-6, rel=1e-6)
    assert wu @ U - support(p, wu[None])[0] == pytest.approx(gap, rel=1e-6, abs=1e-12)


@pytest.mark.parametrize("name", [*RANK6, "collinear-3q"])
def test_dual_gradient_and_hessian_match_finite_differences(name):
    """grad g = Ut + Bt L(z) and H = sum_i Bt_i J_i Bt_i^T, against central differences of g and of grad g."""
    p = load_design(name).platform
    alloc = DualAllocator(p)
    Bt, Ts, pp, c, sn, lb, _, _, _, sc, Hi, *_ = DK._unpack(alloc.D, p.n)
    r_ = int(np.round(np.trace(Bt @ Bt.T)))
    np.testing.assert_allclose(Bt @ Bt.T, np.diag([1.0] * r_ + [0.0] * (6 - r_)), atol=1e-12)  # rows of (10)
    rng = np.random.default_rng(8)
    N = 3 * p.n
    L, r, H, x, q, b = np.empty(N), np.empty(6), np.empty((6, 6)), np.empty(3), np.empty(6), np.empty(6)
    rp, rm, Hd = np.empty(6), np.empty(6), np.empty((6, 6))

    def ev(z, r_out, H_out):
        return DN.evaluate(z, Ut, Bt, Hi, pp, c, sn, lb, L, r_out, H_out, True, x, q, b)[0]

    h = 1e-6
    for _ in range(40):
        Ut = Ts @ feasible_wrenches(p, rng, 1)[0]
        z = Ut + rng.normal(size=6) * 0.3  # a dual point where some quadrotors are projected
        ev(z, r, H)
        Hs = np.tril(H) + np.tril(H, -1).T
        g_fd, H_fd = np.empty(6), np.empty((6, 6))
        for k in range(6):
            e = np.zeros(6)
            e[k] = h
            g_fd[k] = (ev(z + e, rp, Hd) - ev(z - e, rm, Hd)) / (2 * h)
            H_fd[:, k] = -(rp - rm) / (2 * h)  # Hessian of -g
        np.testing.assert_allclose(r, g_fd, atol=1e-7)
        np.testing.assert_allclose(Hs, H_fd, atol=1e-5)


def _random_platform(rng, n):
    """n quadrotors at random points with tilted axes, unequal ranges (10-60 deg) and bounds (5-20 N)."""
    from tests.helpers import make_platform

    pos = rng.normal(size=(n, 3)) * np.r_[0.5, 0.5, 0.1]
    axes = np.c_[rng.normal(size=(n, 2)) * 0.3, np.ones(n)]
    return make_platform(
        pos, joint_axes=axes, joint_range_deg=rng.uniform(10, 60, size=n), max_thrust=rng.uniform(5, 20, size=n)
    )


def test_random_platforms_with_unequal_limits_match_socp_and_certificates_hold():
    """Unequal lambda_bar_i and phi_i (every bundled design has equal ones): SOCP agreement and exact certificates."""
    rng = np.random.default_rng(21)
    for n in (3, 4, 5, 7):
        p = _random_platform(rng, n)
        alloc = DualAllocator(p)
        W = np.vstack([feasible_wrenches(p, rng, 150), _switched_off(p, rng, 50)])
        b = allocate_batch(p, W, solver="dual")
        feas, L, cost = _socp_arrays(p, W)
        np.testing.assert_array_equal(b.feasible, feas)
        assert feas.all() and rel_err(b.Lambda, L).max() < 1e-5
        Wi, _ = infeasible_wrenches(p, rng, 60)
        out = np.empty(DK.dual_out_width(n))
        for U in Wi:
            assert DK.dual_one(U, alloc.D, n, alloc.tol, DUAL_CERT_TOL, False, out) == core.INFEASIBLE
            wu, gap = alloc.separation(U, *alloc.z_and_margin(out))
            assert gap > 0 and wu @ U - support(p, wu[None])[0] == pytest.approx(gap, rel=1e-6, abs=1e-9)


@pytest.mark.parametrize("name", ["s3q-prototype", "s4q-square", "s6q-hexagon", "collinear-3q"])
def test_verdicts_just_inside_and_outside_the_boundary(name):
    """Support points scaled by 1 -+ 1e-7: feasible inside; outside infeasible wherever h(w) > 0 (else the
    scaled point stays on the supporting plane). At most 1 % may be left to the SOCP, and at most 1 % of the
    inside points may be counted infeasible (the conservative side) by a hand-over."""
    from smqtool.model.actuation import analyse_actuation

    p = load_design(name).platform
    act = analyse_actuation(p)
    rng = np.random.default_rng(3)
    w = rng.normal(size=(300, 6))
    if act.rank < 6:
        w -= (w @ act.unactuated) @ act.unactuated.T
    S, h = support_point(p, w), support(p, w)
    alloc = DualAllocator(p)
    inside = [alloc.solve(U * (1 - 1e-7)) for U in S]
    outside = [alloc.solve(U * (1 + 1e-7)) for U in S]
    assert sum(not r.feasible for r in inside) <= 3
    assert not any(r.feasible for r, hk in zip(outside, h, strict=True) if hk > 1e-6)
    handed = sum(r.solver != "dual" for r in inside + outside)
    assert handed <= 6, handed
    assert max(r.violation.max() for r in inside if r.feasible) <= 1e-9 * np.abs(S).max()


def test_warm_start_from_the_socp_multipliers_polishes_and_clarabel_failures_are_conservative(monkeypatch):
    from smqtool.errors import SolverError

    p = load_design("s3q-prototype").platform
    alloc = DualAllocator(p)
    U = feasible_wrenches(p, np.random.default_rng(2), 40)
    n, e = p.n, alloc._lay.extra
    for Uk in U:  # Clarabel's multipliers y map to the kernel's z = pinv(T^T) y / sc: a warm start at the optimum
        ref = alloc._socp().solve(Uk)
        out = np.empty(DK.dual_out_width(n))
        out[e : e + 6] = alloc._zmap @ alloc._socp().last_multipliers / alloc.sc
        assert DK.dual_one(Uk, alloc.D, n, alloc.tol, DUAL_CERT_TOL, True, out) == core.OPTIMAL
        assert out[e + 6] <= 4  # a few Newton steps from Clarabel's point
        assert np.linalg.norm(out[: 3 * n] - ref.Lambda.ravel()) <= 1e-5 * np.linalg.norm(ref.Lambda)
    # an undecided wrench whose SOCP fails: undecided, says so, and the batch does not raise
    r = alloc._hand_over(U[0], core.BOUNDARY)
    assert r.feasible and "polished by dual Newton" in r.reason and r.violation.max() <= 1e-9

    def boom(self, Uv):
        raise SolverError("Clarabel returned status 'NumericalError'")

    monkeypatch.setattr(ClarabelAllocator, "solve", boom)
    r = alloc._hand_over(U[0], core.BOUNDARY)
    assert not r.feasible and r.status == "undecided" and "socp failed" in r.reason


def test_nearly_collinear_and_ill_conditioned_designs():
    """Middle quadrotor 1e-9 m off the line (rank decided 5): no false certificates; 1e-8 m (rank 6 with
    sigma_min/sigma_max ~ 5e-9): every feasible answer meets (10) to 1e-9 max(1, |U|), else the SOCP decides."""
    from tests.helpers import make_platform

    rng = np.random.default_rng(4)
    for delta in (1e-9, 1e-8):
        p = make_platform(np.array([[-0.5, 0, 0], [0.0, delta, 0], [0.5, 0, 0]]))
        W = feasible_wrenches(p, rng, 200)
        b = allocate_batch(p, W, solver="dual")
        assert b.feasible.all(), delta
        alloc = DualAllocator(p)
        for U in W[:50]:
            r = alloc.solve(U)
            assert r.feasible and r.violation.max() <= 1e-9 * max(1.0, np.abs(U).max()), (delta, r.status_text)


def test_huge_wrenches_are_infeasible_with_a_finite_certificate():
    p = load_design("s6q-hexagon").platform
    alloc = DualAllocator(p)
    for scale in (1e3, 1e155, 1e300):
        U = p.G() * scale
        r = alloc.solve(U)
        assert not r.feasible and r.status_text.startswith("infeasible (dual certificate")
        assert "inf" not in r.reason[30:]
        assert not allocate_batch(p, U[None], solver="dual").feasible[0]
