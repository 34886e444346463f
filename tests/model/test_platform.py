"""Mass properties, dynamics matrices and B(d) analysis (Eq. (4), (7), Proposition 1, Eq. (16))."""

import numpy as np
import pytest

from smqtool.geometry.so3 import hat, rot_from_ypr
from smqtool.model.actuation import analyse_actuation
from tests.helpers import make_platform


def _random_noncollinear(rng, n):
    while True:
        pts = rng.uniform(-1, 1, (n, 3))
        a = np.cross(pts[1] - pts[0], pts[2] - pts[0])
        if np.linalg.norm(a) > 0.05:
            return pts


def test_rank6_for_random_noncollinear_sets():
    rng = np.random.default_rng(10)
    for n in range(3, 9):
        for _ in range(25):
            plat = make_platform(_random_noncollinear(rng, n), masses=rng.uniform(0.2, 1.0, n))
            a = analyse_actuation(plat)
            assert a.rank == 6 and a.fully_actuated
            assert a.noncollinear_triple is not None and a.unactuated_axis is None
            assert a.internal_forces.shape == (3 * n, 3 * n - 6)
            assert a.actuation_class == "full SE(3)"


def test_rank5_for_random_collinear_sets_with_axis_along_line():
    rng = np.random.default_rng(11)
    for n in range(2, 9):
        for _ in range(25):
            p0, u = rng.uniform(-1, 1, 3), rng.standard_normal(3)
            u /= np.linalg.norm(u)
            s = np.sort(rng.uniform(-1, 1, n))
            s[1:] = s[:-1] + np.maximum(np.diff(s), 0.05)  # distinct points
            plat = make_platform(p0 + s[:, None] * u, masses=rng.uniform(0.2, 1.0, n))
            a = analyse_actuation(plat)
            assert a.rank == 5 and not a.fully_actuated
            assert a.noncollinear_triple is None
            assert abs(abs(a.unactuated_axis @ u) - 1) < 1e-9
            # null(B^T) is pure rotation about the line through the CoM-relative points
            N = a.unactuated[:, 0]
            np.testing.assert_allclose(N @ plat.B, 0, atol=1e-10)
            assert "unactuated" in a.actuation_class


def test_two_quadrotor_null_space_matches_eq16():
    rng = np.random.default_rng(12)
    for _ in range(50):
        plat = make_platform(rng.uniform(-1, 1, (2, 3)))
        d1, d2 = plat.d
        eq16 = np.concatenate([np.cross(d1, d2), d2 - d1])
        N = analyse_actuation(plat).unactuated[:, 0]
        # parallel: |cos| = 1
        assert abs(abs(eq16 @ N) / np.linalg.norm(eq16) - 1) < 1e-9
        np.testing.assert_allclose(eq16 @ plat.B, 0, atol=1e-12)


def test_jbar_equals_direct_point_mass_sum_about_com():
    rng = np.random.default_rng(13)
    for n in range(1, 8):
        A = rng.standard_normal((3, 3))
        J0 = A @ A.T + 0.01 * np.eye(3)
        plat = make_platform(
            rng.uniform(-1, 1, (n, 3)), masses=rng.uniform(0.1, 1, n), frame_mass=0.7, frame_inertia=J0
        )
        # Independent: parallel-axis theorem, written as sum m (|r|^2 I - r r^T) about x_c.
        c = plat.x_c
        direct = J0 + 0.7 * ((c @ c) * np.eye(3) - np.outer(c, c))
        for xi, mi in zip(plat.x, plat.masses, strict=True):
            r = xi - c
            direct += mi * ((r @ r) * np.eye(3) - np.outer(r, r))
        np.testing.assert_allclose(plat.Jbar, direct, rtol=1e-12, atol=1e-14)
        # sum m_i d_i = m_o x_c, since the frame CoM is the body origin (Section II-A)
        np.testing.assert_allclose(plat.masses @ plat.d, 0.7 * c, atol=1e-13)


def test_com_and_mass():
    plat = make_platform(
        np.array([[1.0, 0, 0], [0, 1.0, 0], [0, 0, 1.0]]), frame_mass=1.0, masses=np.array([1.0, 2.0, 3.0])
    )
    assert plat.mbar == pytest.approx(7.0)
    np.testing.assert_allclose(plat.x_c, [1 / 7, 2 / 7, 3 / 7])


def test_internal_forces_are_pairwise_pulls():
    rng = np.random.default_rng(14)
    plat = make_platform(_random_noncollinear(rng, 5))
    Z = analyse_actuation(plat).internal_forces
    P = Z @ Z.T  # projector onto null(B)
    for i in range(5):
        for j in range(i + 1, 5):
            e = plat.d[j] - plat.d[i]
            v = np.zeros(15)
            v[3 * i : 3 * i + 3], v[3 * j : 3 * j + 3] = e, -e
            np.testing.assert_allclose(plat.B @ v, 0, atol=1e-12)
            np.testing.assert_allclose(P @ v, v, atol=1e-12)


def test_coriolis_skew_gravity_and_B_structure():
    rng = np.random.default_rng(15)
    plat = make_platform(_random_noncollinear(rng, 4))
    for _ in range(20):
        w = rng.standard_normal(3)
        C = plat.C(w)
        np.testing.assert_allclose(C + C.T, 0, atol=1e-14)
        xi = rng.standard_normal(6)
        # C xi = [w x mbar v ; -(Jbar w) x w] (Eq. (4))
        np.testing.assert_allclose(
            C @ xi, np.concatenate([np.cross(plat.mbar * w, xi[:3]), -np.cross(plat.Jbar @ w, xi[3:])]), atol=1e-12
        )
    R = rot_from_ypr(0.3, -0.2, 0.5)
    np.testing.assert_allclose(plat.G(R), np.concatenate([-plat.mbar * plat.gravity * R.T @ [0, 0, 1], np.zeros(3)]))
    lam = rng.standard_normal((4, 3))
    # B Lambda = [sum L_i; sum d_i x L_i]
    np.testing.assert_allclose(
        plat.B @ lam.reshape(-1), np.concatenate([lam.sum(0), np.cross(plat.d, lam).sum(0)]), atol=1e-12
    )
    np.testing.assert_allclose(plat.B[3:, 3:6], hat(plat.d[1]))
