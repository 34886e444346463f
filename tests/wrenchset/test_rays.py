"""Fast ray shooting (smoothed-dual continuation) against the cvxpy SOCP reference and its own certificates."""

import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.io import bundled_designs, load_design
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter
from smqtool.wrenchset.support import support
from tests.helpers import make_platform

#: Agreement with the cvxpy reference (Clarabel's default tolerances are ~1e-8).
REL = 1e-6


def _random_platform(seed: int):
    rng = np.random.default_rng(seed)
    n = int(rng.integers(3, 7))
    pos = np.column_stack([rng.uniform(-0.6, 0.6, (n, 2)), rng.uniform(-0.05, 0.05, n)])
    axes = np.column_stack([rng.uniform(-0.3, 0.3, (n, 2)), np.ones(n)])
    return make_platform(
        pos,
        joint_axes=axes,
        joint_range_deg=rng.uniform(15, 45, n),
        max_thrust=rng.uniform(9, 14, n),
    )


def _cases():
    out = [(name, load_design(name).platform) for name in bundled_designs()]
    out += [(f"random-{s}", _random_platform(s)) for s in (1, 2, 3)]
    return out


@pytest.mark.parametrize(("name", "p"), _cases(), ids=[c[0] for c in _cases()])
def test_fast_rays_match_the_socp_reference(name, p):
    fast, ref = FastRayShooter(p), RayShooter(p)
    rng = np.random.default_rng(7)
    G = p.G()
    starts = [np.zeros(6)] + [G] * 8
    dirs = [np.array([0, 0, -1.0, 0, 0, 0])] + list(rng.standard_normal((8, 6)))
    for U0, u in zip(starts, dirs, strict=True):
        r = ref(U0, u)
        b = fast.bracket(U0, u)
        if not np.isfinite(r):
            assert not np.isfinite(b.value)
            continue
        assert b.lo <= b.hi + 1e-12 * max(1.0, abs(b.hi))
        assert b.value == pytest.approx(r, rel=REL, abs=1e-7)


def test_bracket_certificates_are_genuine():
    """lo: the wrench U0 + lo u is allocatable; hi: the returned normal bounds the ray by h(w) - w.U0."""
    p = load_design("s3q-tilted").platform
    fast = FastRayShooter(p)
    rng = np.random.default_rng(3)
    G = p.G()
    for u in rng.standard_normal((6, 6)):
        b = fast.bracket(G, u)
        w = b.normal
        assert w @ u == pytest.approx(1.0, rel=1e-9)
        assert (support(p, w) - w @ G) == pytest.approx(b.hi, rel=1e-9)
        inside = allocate(p, G + b.lo * (1 - 1e-7) * u)
        outside = allocate(p, G + b.hi * (1 + 1e-5) * u)
        assert inside.feasible and not outside.feasible


def test_free_direction_and_rank_five():
    """Horizontal force with free vertical force; a rank-5 design cannot push torque about its bar."""
    p = load_design("s3q-prototype").platform
    e3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    t = FastRayShooter(p, free=e3)(np.zeros(6), [1.0, 0, 0, 0, 0, 0])
    assert t == pytest.approx(RayShooter(p, free=e3)(np.zeros(6), np.array([1.0, 0, 0, 0, 0, 0])), rel=REL)
    c = load_design("collinear-3q").platform
    assert c.actuation.rank == 5
    N = np.linalg.svd(c.B)[0][:, 5]  # the wrench direction no allocation produces
    assert FastRayShooter(c)(c.G(), N) == 0.0
    assert FastRayShooter(c)(c.G() + 0.1 * N, [1.0, 0, 0, 0, 0, 0]) == float("-inf")
