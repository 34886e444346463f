"""Fault tolerance (issue 19, item 3) against Proposition 1 and independent cvxpy computations."""

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.errors import ArgumentError
from smqtool.io import load_design
from smqtool.model.failures import with_failed
from smqtool.robust import analyse_faults
from smqtool.wrenchset.reference.cvxpy_rays import hover_margin


def test_the_s3q_prototype_is_not_fault_tolerant_it_loses_full_actuation_after_any_failure():
    fa = analyse_faults(load_design("s3q-prototype").platform, 1)
    assert not fa.fault_tolerant
    assert [c.rank for c in fa.cases] == [5, 5, 5]  # two attachment points are always collinear
    assert all("Proposition 1" in c.lost and "full actuation" in c.lost for c in fa.cases)
    assert fa.to_dict()["worst"]["rank"]["min"] == 5


def test_s6q_hexagon_stays_fully_actuated_and_its_reduced_hover_matches_cvxpy():
    p = load_design("s6q-hexagon").platform
    fa = analyse_faults(p, 1)
    assert fa.fault_tolerant and len(fa.cases) == 6
    for k, case in enumerate(fa.cases):
        assert case.rank == 6
        reduced = with_failed(p, [k])
        assert case.hover_feasible == SocpAllocator(reduced).solve(reduced.G()).feasible
        ref = hover_margin(reduced)  # 20,000 sampled support gaps + L-BFGS, checked by a cvxpy ray
        assert case.hover_margin == pytest.approx(ref.value, rel=1e-6)
    assert 0.4 < fa.worst()["hover_margin"]["min"] < 0.6  # "about 0.5 N" of margin left


def test_pairs_and_the_square_which_cannot_hover_on_three():
    fa = analyse_faults(load_design("s4q-square").platform, 1)
    assert not fa.fault_tolerant
    assert all(c.rank == 6 and not c.hover_feasible and c.hover_margin < 0 for c in fa.cases)
    assert all(c.min_lateral_N is None and c.max_payload_kg < 0 for c in fa.cases)
    pairs = analyse_faults(load_design("s6q-hexagon").platform, 2)
    assert len(pairs.cases) == 15
    doc = pairs.to_dict()
    assert doc["count"] == 2 and len(doc["cases"]) == 15 and doc["worst"]["hover_margin"]["min"] < 0


def test_bad_counts_are_refused():
    p = load_design("s3q-prototype").platform
    for count in (0, 3, 4):
        with pytest.raises(ArgumentError, match="faults"):
            analyse_faults(p, count)
    assert np.isfinite(analyse_faults(p, 2).cases[0].hover_margin)
