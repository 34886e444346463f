"""The cheap membership certificate tries every candidate allocation of a row at once: the rows it proves
are those the one-candidate-at-a-time test proves, and none the allocator refuses."""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.allocation.batch import allocate_batch
from smqtool.io import load_design
from smqtool.robust import membership as M
from smqtool.robust.uncertainty_file import load_uncertainty
from smqtool.robust.vertices import degraded, hover_wrenches, vertices


def _sequential(P, T):
    """The certificate as the module docstring states it: each alpha, each inverse, each row in turn."""
    T0 = T.mean(axis=0)
    base = allocate_batch(P, T0[None])
    if not base.feasible[0]:
        return np.zeros(len(T), dtype=bool)
    k = M._basis(P)
    L0 = base.Lambda[0].reshape(-1)
    L0 = L0 + k.Bp @ (-T0 - k.B @ L0)
    move = k.N @ (k.N.T @ (k.Lc - L0))
    out = np.zeros(len(T), dtype=bool)
    for a in M.ALPHAS:
        La = L0 + a * move
        rho = M.sector_slack(P, La.reshape(1, P.n, 3))[0]
        for inv in (k.Bp, M._weighted_inverse(k.B, rho)):
            if inv is None:
                continue
            for r in range(len(T)):
                lam = (La + inv @ (T0 - T[r])).reshape(1, P.n, 3)
                out[r] |= bool(np.all(M.sector_slack(P, lam) > k.tol))
    return out


@pytest.mark.parametrize("name", ["s4q-square", "s8q-octagon"])
def test_the_vectorised_certificate_proves_what_the_sequential_one_proves(name):
    P = degraded(load_design(name).platform, load_uncertainty("field-conditions"))
    W = hover_wrenches(P, vertices(load_uncertainty("field-conditions")))[::24]
    rng = np.random.default_rng(11)
    for scale in (1.0, 4.0, 8.0):  # inside, near and beyond the boundary: every candidate gets used
        T = W + scale * rng.standard_normal(W.shape) * np.r_[1, 1, 1, 0.1, 0.1, 0.1]
        got = M._cheap(P, T)
        np.testing.assert_array_equal(got, _sequential(P, T))
        assert not np.any(got & ~np.asarray(allocate_batch(P, T).feasible, dtype=bool))


@pytest.mark.parametrize("name", ["s3q-prototype", "s4q-square", "s6q-hexagon"])
def test_the_stacked_weighted_inverses_are_the_single_ones(name):
    P = load_design(name).platform
    rng = np.random.default_rng(2)
    nones = 0
    for _ in range(40):  # slacks with some thrusts at a limit (rho = 0): some stacks not invertible
        rho = np.abs(rng.standard_normal((3, P.n))) * rng.integers(0, 2, (3, P.n))
        for got, want in zip(M._weighted_inverses(P.B, rho), [M._weighted_inverse(P.B, r) for r in rho], strict=True):
            assert (got is None) == (want is None)
            if want is not None:
                np.testing.assert_allclose(got, want, rtol=1e-10, atol=1e-12 * np.abs(want).max())
                np.testing.assert_allclose(P.B @ got, np.eye(6), atol=1e-8)
            nones += want is None
    assert nones > 0  # some are not invertible


def test_without_the_cheap_certificate_the_verdict_is_the_allocators():
    P = degraded(load_design("s4q-square").platform, load_uncertainty("field-conditions"))
    W = hover_wrenches(P, vertices(load_uncertainty("field-conditions")))[::12]
    T = W + 4.0 * np.random.default_rng(4).standard_normal(W.shape) * np.r_[1, 1, 1, 0.1, 0.1, 0.1]
    want = np.asarray(allocate_batch(P, T).feasible, dtype=bool)
    assert 0 < want.sum() < len(T)
    np.testing.assert_array_equal(M.members(P, T, cheap=False), want)
    np.testing.assert_array_equal(M.members(P, T), want)
