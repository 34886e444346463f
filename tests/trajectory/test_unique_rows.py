"""``feasibility.unique_rows``: numpy's ``unique(axis=0, return_inverse=True)``, the same result (seeded)."""

import numpy as np
import pytest

from smqtool.trajectory.feasibility import unique_rows


@pytest.mark.parametrize("m", [1, 2, 7, 500, 5000])
def test_unique_rows_equals_numpy(m: int) -> None:
    rng = np.random.default_rng(m)
    base = np.round(rng.standard_normal((max(1, m // 3), 6)), 1)  # rounded: many ties in every column
    U = base[rng.integers(0, base.shape[0], m)]
    if m > 2:
        U[0], U[1] = -0.0, 0.0  # equal as numbers, as numpy counts them
    uniq, inv = np.unique(U, axis=0, return_inverse=True)
    mine, mine_inv = unique_rows(U)
    assert np.array_equal(mine, uniq) and np.array_equal(mine_inv, inv.reshape(-1))
    assert np.array_equal(mine[mine_inv], U)
