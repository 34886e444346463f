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
