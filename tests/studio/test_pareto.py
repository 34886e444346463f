"""Pareto filter against brute-force dominance, including ties."""

import numpy as np
from hypothesis import given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from smqtool.studio.pareto import pareto_mask


def brute_force(F):
    m = len(F)
    keep = []
    for b in range(m):
        dominated = any(
            all(F[a][j] <= F[b][j] for j in range(len(F[b]))) and any(F[a][j] < F[b][j] for j in range(len(F[b])))
            for a in range(m)
        )
        keep.append(not dominated)
    return np.array(keep, dtype=bool)


@settings(max_examples=200, deadline=None)
@given(
    st.integers(1, 40).flatmap(
        lambda m: st.integers(1, 3).flatmap(
            # few distinct values so that ties (equal coordinates and equal rows) are common
            lambda k: arrays(np.float64, (m, k), elements=st.sampled_from([0.0, 1.0, 2.0, 3.0, np.inf]))
        )
    ),
    st.integers(1, 7),
)
def test_matches_brute_force(F, block):
    np.testing.assert_array_equal(pareto_mask(F, block=block), brute_force(F.tolist()))


def test_ties_are_all_kept_and_dominated_rows_dropped():
    F = np.array([[1.0, 2.0], [1.0, 2.0], [2.0, 1.0], [2.0, 2.0], [1.0, 3.0]])
    np.testing.assert_array_equal(pareto_mask(F), [True, True, True, False, False])


def test_random_continuous_data():
    rng = np.random.default_rng(7)
    F = rng.random((300, 3))
    np.testing.assert_array_equal(pareto_mask(F, block=64), brute_force(F.tolist()))
