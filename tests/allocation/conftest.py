"""Seeded wrench generators shared by the allocation tests.

Feasible wrenches are ``U = -B Lambda`` with every ``Lambda_i`` strictly inside
its sector K_i; certainly-infeasible ones are pushed past the closed-form
support function h(w) of the feasible set along a random direction w (a
wrench with ``w.U > h(w)`` cannot be in the set: an independent certificate).
"""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.model.actuation import analyse_actuation
from smqtool.model.platform import Platform
from smqtool.wrenchset.support import support


def inside_lambdas(platform: Platform, rng: np.random.Generator, m: int, shrink: float = 0.98) -> np.ndarray:
    """Random thrust vectors strictly inside every K_i, shape (m, n, 3) [N]."""
    n = platform.n
    out = np.empty((m, n, 3))
    for i in range(n):
        p = platform.p[i]
        e = np.cross(p, [1.0, 0.0, 0.0])
        if np.linalg.norm(e) < 0.3:
            e = np.cross(p, [0.0, 1.0, 0.0])
        e /= np.linalg.norm(e)
        f = np.cross(p, e)
        th = shrink * platform.joint_range[i] * np.sqrt(rng.uniform(size=m))
        az = rng.uniform(0, 2 * np.pi, size=m)
        mag = platform.max_thrust[i] * rng.uniform(1 - shrink, shrink, size=m)
        dirs = np.cos(th)[:, None] * p + (np.sin(th) * np.cos(az))[:, None] * e + (np.sin(th) * np.sin(az))[:, None] * f
        out[:, i] = mag[:, None] * dirs
    return out


def feasible_wrenches(platform: Platform, rng: np.random.Generator, m: int) -> np.ndarray:
    """``U = -B Lambda`` for random interior Lambda, shape (m, 6) [N, N m]."""
    L = inside_lambdas(platform, rng, m).reshape(m, -1)
    return -(L @ platform.B.T)


def infeasible_wrenches(
    platform: Platform, rng: np.random.Generator, m: int, in_range: bool = True
) -> tuple[np.ndarray, np.ndarray]:
    """Wrenches with ``w.U > h(w)`` (certainly infeasible) and their directions w, shapes (m, 6).

    With ``in_range`` the directions (and so the pushes) stay inside range(B),
    so that rank-5 designs are tested on their limits rather than only on the
    unactuated direction.
    """
    U0 = feasible_wrenches(platform, rng, m)
    w = rng.normal(size=(m, 6))
    if in_range:
        N = analyse_actuation(platform).unactuated
        w -= (w @ N) @ N.T
    w /= np.linalg.norm(w, axis=1, keepdims=True)
    h = support(platform, w)
    gap = h - np.sum(w * U0, axis=1)  # >= 0
    margin = gap * rng.uniform(0.01, 1.0, size=m) + 1e-3
    U = U0 + (gap + margin)[:, None] * w
    assert np.all(np.sum(w * U, axis=1) > h)
    return U, w


def assert_allocation_valid(platform: Platform, U: np.ndarray, L: np.ndarray, eq: float, cone: float) -> None:
    """Recompute from Lambda (n, 3) [N], independently of the solver's figures: (10) to ``eq`` [N, N m],
    the SOC-form joint cone (2) and the bound (12) to ``cone`` [N]."""
    np.testing.assert_allclose(-(platform.B @ L.ravel()), U, atol=eq)
    nrm = np.linalg.norm(L, axis=1)
    assert np.all(np.sum(platform.p * L, axis=1) - nrm * np.cos(platform.joint_range) >= -cone)
    assert np.all(nrm <= platform.max_thrust + cone)


def assert_all_infeasible(b) -> None:
    """A BatchAllocation with every row infeasible, filled as documented (zeros, +inf cost)."""
    assert not b.feasible.any()
    assert np.all(np.isinf(b.cost)) and not b.Lambda.any() and not b.tilt.any() and not b.thrust_use.any()


def rel_err(a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Per-sample ``|a - b| / |b|`` over all trailing axes."""
    m = a.shape[0]
    return np.linalg.norm((a - b).reshape(m, -1), axis=1) / np.linalg.norm(b.reshape(m, -1), axis=1)


@pytest.fixture
def rng() -> np.random.Generator:
    return np.random.default_rng(20261213)
