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


def test_objectives_differing_in_the_15th_digit_tie():
    """The README example's hover margins 13.353767841818959 / ...957 / ...962 (issue 22): all on the front."""
    from smqtool.studio.pareto import front_order

    F = np.array(
        [
            [3.11, -9.636],
            [3.85, -13.353767841818959],
            [3.85, -13.353767841818957],
            [3.85, -13.353767841818962],
            [3.85 + 1e-14, -13.0],
        ]
    )
    np.testing.assert_array_equal(pareto_mask(F), [True, True, True, True, False])
    assert front_order(F[:4], [17, 30, 31, 32]) == [17, 30, 31, 32]
    assert front_order(F[:4][::-1], [32, 31, 30, 17]) == [17, 30, 31, 32]  # full ties: lowest index first


def test_differences_above_the_tolerance_still_dominate():
    F = np.array([[1.0, 2.0], [1.0, 2.0 + 1e-6], [1.0 - 1e-12, 2.0 + 1e-6], [np.inf, 0.0], [np.inf, 1.0]])
    np.testing.assert_array_equal(pareto_mask(F), [True, False, False, True, False])
