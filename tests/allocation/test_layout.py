"""The output row layout (``kernels/layout.py``), shared by the kernels and Python: figures read at the
documented offsets equal figures recomputed from Lambda by ``AllocationResult.build``."""

import numpy as np
import pytest

from smqtool.allocation import AllocationStatus, make_allocator
from smqtool.allocation.kernels.layout import barrier_extra, offsets
from smqtool.allocation.result import AllocationResult
from smqtool.io import load_design
from tests.allocation.conftest import feasible_wrenches


def test_offsets_tile_the_row_without_gaps():
    for n in (2, 3, 6, 9):
        o = offsets(n, barrier_extra.py_func(n))
        assert (o.thrust, o.tilt, o.thrust_use, o.tilt_use, o.viol) == (3 * n, 4 * n, 5 * n, 6 * n, 7 * n)
        assert o.cost == o.viol + 3 and o.flags == o.cost + 1 and o.n_active == o.flags + 2 * n
        assert o.extra == o.n_active + 1 and o.width == o.extra + 2 * (3 * n - 6) + 5


@pytest.mark.parametrize(
    ("name", "solver"),
    [("s3q-prototype", "barrier"), ("s6q-hexagon", "dual"), ("collinear-3q", "dual"), ("s2q-prototype", "closed-form")],
)
def test_figures_at_the_layout_offsets_match_an_independent_build(name, solver, rng):
    p = load_design(name).platform
    alloc = make_allocator(p, solver)
    for U in feasible_wrenches(p, rng, 60):
        r = alloc.solve(U)
        assert r.status is AllocationStatus.OPTIMAL and r.solver == solver
        ref = AllocationResult.build(p, U, r.Lambda, solver, AllocationStatus.OPTIMAL, "", 0)
        assert r.cost == pytest.approx(ref.cost, rel=1e-13)
        for a in ("thrust", "thrust_use"):
            np.testing.assert_allclose(getattr(r, a), getattr(ref, a), rtol=1e-13)
        for a in ("tilt", "tilt_use"):  # atan2 in the kernels, arccos in build
            np.testing.assert_allclose(getattr(r, a), getattr(ref, a), atol=1e-6)
        np.testing.assert_allclose(r.violation, ref.violation, atol=1e-12)
        assert r.active == ref.active or np.any(np.abs(ref.thrust_use - (1 - 1e-6)) < 1e-9)
