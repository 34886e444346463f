"""Closed-form support function of U against the generic SOCP support function (docs/conventions.md, Section 3)."""

import zlib

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.errors import InfeasibleError, SmqError
from smqtool.io import load_design
from smqtool.io.loader import bundled_designs
from smqtool.wrenchset.reference.cvxpy_support import SocpSupport
from smqtool.wrenchset.support import projection_support, projection_support_point, support, support_point

REL = 1e-6  # acceptance tolerance (issue 3)


def _check(h_socp, h_cf, W, name):
    """Relative error where h > 0; where h == 0 exactly (w is normal to U at the origin,
    Lambda = 0) a relative error is undefined and we require |h_socp| < REL * |w| [N]."""
    zero = h_cf == 0
    err = np.abs(h_socp - h_cf)[~zero] / h_cf[~zero]
    assert err.max() < REL, f"{name}: worst relative error {err.max():.2e}"
    assert np.all(np.abs(h_socp[zero]) < REL * np.linalg.norm(W[zero], axis=1))


@pytest.mark.parametrize("name", bundled_designs())
def test_closed_form_matches_socp_on_1000_directions(name):
    P = load_design(name).platform
    rng = np.random.default_rng(zlib.crc32(name.encode()))
    W = rng.standard_normal((1000, 6)) * np.array([1, 1, 1, 3, 3, 3]) ** rng.integers(0, 2, (1000, 1))
    res = SocpSupport(P).many(W)
    h = support(P, W)
    assert np.all(h >= 0)  # 0 (Lambda = 0) is in U
    _check(res.values, h, W, name)
    # the SOCP maximisers attain their own values
    assert np.allclose(np.sum(res.points * W, axis=1), res.values, atol=1e-7)


@pytest.mark.parametrize("name", ["s3q-prototype", "s2q-prototype", "s6q-hexagon"])
@pytest.mark.parametrize("block", ["force", "moment"])
def test_projection_support_matches_socp(name, block):
    P = load_design(name).platform
    w = np.random.default_rng(7).standard_normal((150, 3))
    res = SocpSupport(P, block=block).many(w)
    h = projection_support(P, w, block)
    _check(res.values, h, w, f"{name} {block}")
    x = projection_support_point(P, w, block)
    assert np.allclose(np.sum(x * w, axis=1), h, rtol=1e-12, atol=1e-10)


@pytest.mark.parametrize("name", ["s3q-prototype", "s2q-prototype", "s3q-tilted"])
def test_support_points_attain_h_and_are_feasible(name):
    P = load_design(name).platform
    W = np.random.default_rng(3).standard_normal((40, 6))
    X = support_point(P, W)
    assert np.allclose(np.sum(X * W, axis=1), support(P, W), rtol=1e-12, atol=1e-10)
    alloc = SocpAllocator(P)
    assert all(alloc.solve(x).feasible for x in X)


def test_slice_support_is_below_projection_and_empty_slice_raises():
    P = load_design("s3q-prototype").platform
    G = P.G()
    w = np.random.default_rng(1).standard_normal((30, 3))
    sl = SocpSupport(P, block="moment", fix="force").many(w, fixed=G[:3])
    assert np.all(sl.values <= projection_support(P, w, "moment") + 1e-7)
    # the slice points really hold the force at G's force: allocate [G_f; tau]
    alloc = SocpAllocator(P)
    assert all(alloc.solve(np.concatenate([G[:3], t])).feasible for t in sl.points[:10])
    with pytest.raises(InfeasibleError):
        SocpSupport(P, block="moment", fix="force").solve([1, 0, 0], fixed=[0, 0, -1000.0])


def test_bad_block_combinations_are_rejected():
    P = load_design("s3q-prototype").platform
    with pytest.raises(SmqError):
        SocpSupport(P, block="force", fix="force")
    with pytest.raises(SmqError):
        SocpSupport(P, block="wrench", fix="moment")
    with pytest.raises(SmqError):
        SocpSupport(P, block="torque")
