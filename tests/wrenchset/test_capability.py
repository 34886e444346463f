"""Capability figures against independent computations (bisection on feasibility, hand calculations)."""

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import load_design
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter, hover_margin, reference_capability


def _bisect(feasible, lo, hi, tol):
    """Largest t in [lo, hi] with feasible(t), assuming monotone feasibility."""
    assert feasible(lo) and not feasible(hi)
    while hi - lo > tol:
        mid = 0.5 * (lo + hi)
        lo, hi = (mid, hi) if feasible(mid) else (lo, mid)
    return lo


@pytest.fixture(scope="module")
def caps():
    out = {}
    for name in ("s3q-prototype", "s2q-prototype", "s3q-tilted"):
        p = load_design(name).platform
        out[name] = (p, reference_capability(p))
    return out


@pytest.mark.parametrize("name", ["s3q-prototype", "s2q-prototype", "s3q-tilted"])
def test_payload_and_lateral_force_agree_with_bisection(caps, name):
    p, c = caps[name]
    alloc = SocpAllocator(p)
    g, G = p.gravity, p.G()
    # payload: extra mass at the CoM, level hover (bisection on the allocator's verdict)
    m = _bisect(lambda m: alloc.solve(np.array([0, 0, -(p.mbar + m) * g, 0, 0, 0])).feasible, 0.0, 10.0, 1e-6)
    assert c.max_payload_kg == pytest.approx(m, abs=1e-4)  # [kg]
    for heading, val in (
        (0.0, c.lateral_north_N),
        (np.pi / 2, c.lateral_east_N),
        (np.radians(c.lateral_min_heading_deg), c.lateral_min_N),
    ):
        h = np.array([np.cos(heading), np.sin(heading), 0, 0, 0, 0])
        t = _bisect(lambda t, h=h: alloc.solve(G + t * h).feasible, 0.0, 100.0, 1e-6)
        assert val == pytest.approx(t, abs=1e-3)  # [N]


def test_lateral_minimum_is_a_minimum_over_a_fine_sweep(caps):
    p, c = caps["s3q-tilted"]
    shoot = RayShooter(p)
    for a in np.linspace(0, 2 * np.pi, 37):
        h = np.array([np.cos(a), np.sin(a), 0, 0, 0, 0])
        assert shoot(p.G(), h) >= c.lateral_min_N - 1e-6


def test_hand_calculations_for_vertical_identical_quadrotors(caps):
    for name in ("s3q-prototype", "s2q-prototype"):
        p, c = caps[name]
        lam, phi = p.max_thrust[0], p.joint_range[0]
        # payload: all thrust vertical, thrust-bound active: n lambda_bar / g - mbar
        assert c.max_payload_kg == pytest.approx(p.n * lam / p.gravity - p.mbar, rel=1e-6)
        # lateral at hover: cone-bound active on all, thrust not: mbar g tan(phi)
        assert p.mbar * p.gravity / p.n / np.cos(phi) < lam
        assert c.lateral_north_N == pytest.approx(p.mbar * p.gravity * np.tan(phi), rel=1e-6)
        assert c.lateral_min_N == pytest.approx(p.mbar * p.gravity * np.tan(phi), rel=1e-5)
        # horizontal extent with free vertical force: n lambda_bar sin(phi)
        assert c.horizontal_N == pytest.approx(p.n * lam * np.sin(phi), rel=1e-6)


def test_s2q_cannot_roll_and_s3q_torques_match_bisection(caps):
    p2, c2 = caps["s2q-prototype"]
    assert c2.torque("roll") == pytest.approx(0.0, abs=1e-7)
    p, c = caps["s3q-prototype"]
    alloc = SocpAllocator(p)
    for k, ax in enumerate(("roll", "pitch", "yaw")):
        for sign, val in zip((-1, 1), c.torque_Nm[ax], strict=True):
            e = np.zeros(6)
            e[3 + k] = sign
            t = _bisect(lambda t, e=e: alloc.solve(p.G() + t * e).feasible, 0.0, 50.0, 1e-6)
            assert val == pytest.approx(t, abs=1e-3)  # [N m]


@pytest.mark.parametrize("name", ["s3q-prototype", "s2q-prototype"])
def test_hover_margin_ball_is_inside_and_touches(caps, name):
    p, c = caps[name]
    m = c.margin
    assert m.value > 0
    # Tight: the SOCP ray along the minimising direction ends at the ball (1e-6 relative), and the
    # independent sampled reference finds the same margin
    assert m.ray == pytest.approx(m.value, rel=1e-6)
    assert hover_margin(p).value == pytest.approx(m.value, rel=1e-6)
    # Inside: rays in random directions of the actuated subspace are at least as long.
    shoot = RayShooter(p)
    L = m.length
    D = np.diag([1, 1, 1, L, L, L])
    rng = np.random.default_rng(5)
    N = np.linalg.svd(p.B)[0][:, np.linalg.matrix_rank(p.B) :]
    for _ in range(40):
        u = rng.standard_normal(6)
        # project (in scaled coordinates) onto the actuated subspace D^-1 range(B)
        Q, _ = np.linalg.qr(np.linalg.solve(D, np.linalg.svd(p.B)[0][:, : 6 - N.shape[1]]))
        u = Q @ (Q.T @ u)
        u /= np.linalg.norm(u)
        assert shoot(p.G(), D @ u) >= m.value * (1 - 1e-6)


@pytest.mark.parametrize("name", ["s6q-hexagon", "s4q-square", "collinear-3q"])
def test_hover_margin_sampling_meets_the_ray_on_other_designs(name):
    p = load_design(name).platform
    m = hover_margin(p)
    assert m.ray == pytest.approx(m.sampled, rel=1e-6)


def test_hover_margin_is_negative_when_hover_is_impossible():
    from tests.helpers import make_platform

    p = make_platform(np.array([[0.5, 0, 0], [-0.25, 0.43, 0], [-0.25, -0.43, 0]]), frame_mass=2.5, max_thrust=5.0)
    assert not SocpAllocator(p).solve(p.G()).feasible
    assert hover_margin(p, samples=4000).value < 0
