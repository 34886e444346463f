"""Controllers against independent checks: one-forms by finite differences, decomposition identities."""

import numpy as np
import pytest

from smqtool.control._s2q_kernel import s2q_control
from smqtool.control.s2q import S2QController
from smqtool.control.se3 import Gains, SE3Controller, desired_twist
from smqtool.geometry.so3 import exp_so3
from smqtool.io import load_design
from smqtool.model.decomposition import PassiveDecomposition


def _random_case(rng):
    R = exp_so3(rng.standard_normal(3))
    return dict(
        x=rng.standard_normal(3), R=R, v=rng.standard_normal(3), w=rng.standard_normal(3),
        xd=rng.standard_normal(3), vd=rng.standard_normal(3), Rd=exp_so3(rng.standard_normal(3)),
        wd=rng.standard_normal(3),
    )  # fmt: skip


def _motion(c, t):
    """Actual and desired poses at time t (first-order exact motion for the central difference)."""
    x = c["x"] + t * c["R"] @ c["v"] + 0.5 * t * t * c["R"] @ np.cross(c["w"], c["v"])
    R = c["R"] @ exp_so3(t * c["w"])
    return x, R, c["xd"] + t * c["vd"], c["Rd"] @ exp_so3(t * c["wd"])


@pytest.mark.parametrize("design", ["s3q-prototype", "s6q-hexagon"])
def test_se3_one_form_matches_finite_difference_of_potential(design):
    """dPhi/dt = grad(Phi) . (xi - xi_d) (Section IV-A), with a tool-tip offset d_e != 0."""
    p = load_design(design).platform
    rng = np.random.default_rng(20)
    for _ in range(50):
        c = _random_case(rng)
        d_e = rng.standard_normal(3)
        ctrl = SE3Controller(p, Gains(k_x=3.0, k_r=2.0, eta=np.array([1.0, 1.5, 2.2])), d_e)
        dt = 1e-6
        phi = [ctrl.potential(*_motion(c, s)) for s in (-dt, dt)]
        fd = (phi[1] - phi[0]) / (2 * dt)
        xi_d, _ = desired_twist(c["R"], c["w"], c["Rd"], c["vd"], np.zeros(3), c["wd"], np.zeros(3), d_e)
        an = ctrl.grad_potential(c["x"], c["R"], c["xd"], c["Rd"]) @ (np.concatenate([c["v"], c["w"]]) - xi_d)
        assert an == pytest.approx(fd, rel=1e-6, abs=1e-7)


def test_desired_twist_derivative_matches_finite_difference():
    rng = np.random.default_rng(21)
    for _ in range(30):
        c = _random_case(rng)
        d_e, ad, wdd = rng.standard_normal(3), rng.standard_normal(3), rng.standard_normal(3)
        dt = 1e-6

        def xi_d(t, c=c, ad=ad, wdd=wdd, d_e=d_e):
            R = c["R"] @ exp_so3(t * c["w"])
            Rd = c["Rd"] @ exp_so3(t * c["wd"] + 0.5 * t * t * wdd)
            return desired_twist(R, c["w"], Rd, c["vd"] + t * ad, ad, c["wd"] + t * wdd, wdd, d_e)[0]

        fd = (xi_d(dt) - xi_d(-dt)) / (2 * dt)
        an = desired_twist(c["R"], c["w"], c["Rd"], c["vd"], ad, c["wd"], wdd, d_e)[1]
        np.testing.assert_allclose(an, fd, rtol=1e-6, atol=1e-6)


def test_passive_decomposition_identities():
    """Omega Delta = I, Delta_a^T M Delta_u = 0, Delta_u spans null(B^T) (Section V-A)."""
    p = load_design("s2q-prototype").platform
    pd = PassiveDecomposition(p)
    Om = np.vstack([pd.Omega_a, pd.Omega_u])
    De = np.hstack([pd.Delta_a, pd.Delta_u])
    np.testing.assert_allclose(Om @ De, np.eye(6), atol=1e-12)
    np.testing.assert_allclose(pd.Delta_a.T @ p.M @ pd.Delta_u, 0, atol=1e-12)
    np.testing.assert_allclose(pd.Delta_u[:, 0] @ p.B, 0, atol=1e-12)
    # C_u = Delta_u^T C Delta_u = 0 and C_au + C_ua^T = 0 (passivity preserved)
    rng = np.random.default_rng(22)
    for _ in range(10):
        C = p.C(rng.standard_normal(3))
        assert abs((pd.Delta_u.T @ C @ pd.Delta_u).item()) < 1e-12
        np.testing.assert_allclose(pd.Delta_a.T @ C @ pd.Delta_u + (pd.Delta_u.T @ C @ pd.Delta_a).T, 0, atol=1e-12)


def test_s2q_one_form_matches_finite_difference_of_potential():
    """dPhi/dt = grad(Phi) . (nu_a - nu_ad) (Eq. (36)) with the tool tip on the bar (Eq. (17))."""
    p = load_design("s2q-prototype").platform
    ctrl = S2QController(p, Gains(k_x=4.0, k_r=3.0), p.d_e)
    rng = np.random.default_rng(23)
    for _ in range(50):
        c = _random_case(rng)
        dt = 1e-6
        phi = [ctrl.potential(*_motion(c, s)) for s in (-dt, dt)]
        fd = (phi[1] - phi[0]) / (2 * dt)
        xi_d, _ = desired_twist(c["R"], c["w"], c["Rd"], c["vd"], np.zeros(3), c["wd"], np.zeros(3), p.d_e)
        e_a = ctrl.pd.Omega_a @ (np.concatenate([c["v"], c["w"]]) - xi_d)
        an = ctrl.grad_potential(c["x"], c["R"], c["xd"], c["Rd"]) @ e_a
        assert an == pytest.approx(fd, rel=1e-6, abs=1e-7)


def test_s2q_command_is_in_range_of_B():
    p = load_design("s2q-prototype").platform
    ctrl = S2QController(p, Gains(), p.d_e)
    rng = np.random.default_rng(24)
    N = PassiveDecomposition(p).Delta_u[:, 0]
    for _ in range(20):
        c = _random_case(rng)
        out = ctrl(
            c["x"],
            c["R"],
            np.concatenate([c["v"], c["w"]]),
            c["xd"],
            c["vd"],
            np.zeros(3),
            c["Rd"],
            c["wd"],
            np.zeros(3),
        )
        assert abs(N @ out.U) < 1e-10 * max(1.0, np.abs(out.U).max())


def test_compiled_se3_kernel_matches_numpy_reference():
    p = load_design("s3q-tilted").platform
    rng = np.random.default_rng(25)
    for _ in range(50):
        c = _random_case(rng)
        d_e = rng.standard_normal(3) * 0.3
        ctrl = SE3Controller(p, Gains(k_x=7.0, k_r=5.0, k_v=3.0, eta=np.array([1.0, 1.3, 1.7])), d_e)
        args = (c["x"], c["R"], np.concatenate([c["v"], c["w"]]), c["xd"], c["vd"], rng.standard_normal(3), c["Rd"],
                c["wd"], rng.standard_normal(3), rng.standard_normal(6))  # fmt: skip
        ref = ctrl(*args)
        U, V, diss = ctrl.fast(*args)
        np.testing.assert_allclose(U, ref.U, rtol=1e-12, atol=1e-11)
        assert V == pytest.approx(ref.V, rel=1e-12)
        assert diss == pytest.approx(ref.dissipation, rel=1e-12)


def test_compiled_s2q_kernel_matches_numpy_reference():
    """The compiled loop's S2Q law (control/_s2q_kernel.py) against S2QController.__call__ (numpy)."""
    p = load_design("s2q-prototype").platform
    rng = np.random.default_rng(26)
    g = Gains(k_x=9.0, k_r=4.0, k_v=2.5)
    for d_e in (np.zeros(3), p.d_e):
        ctrl = S2QController(p, g, d_e)
        data = ctrl.kernel_data()
        for _ in range(30):
            c = _random_case(rng)
            a, wdd, Fe = rng.standard_normal(3), rng.standard_normal(3), rng.standard_normal(6)
            xi = np.concatenate([c["v"], c["w"]])
            ref = ctrl(c["x"], c["R"], xi, c["xd"], c["vd"], a, c["Rd"], c["wd"], wdd, Fe)
            U, V, diss = s2q_control(c["x"], c["R"], xi, c["xd"], c["vd"], a, c["Rd"], c["wd"], wdd, data, Fe)
            np.testing.assert_allclose(U, ref.U, rtol=1e-12, atol=1e-11)
            assert V == pytest.approx(ref.V, rel=1e-12)
            assert diss == pytest.approx(ref.dissipation, rel=1e-12)
