"""Each allocator's kernel record for the compiled closed loop (``kernel_data()``, issue 23)."""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.allocation.barrier import BarrierAllocator
from smqtool.allocation.closed_form import ClosedFormAllocator
from smqtool.allocation.dual import DUAL_CERT_TOL, DualAllocator
from smqtool.allocation.kernels import closed_form as CF
from smqtool.allocation.kernels import dual as DK
from smqtool.allocation.kernels.record import ALLOC_CLOSED_FORM, ALLOC_DUAL, ALLOC_PYTHON, AllocatorData
from smqtool.allocation.socp_clarabel import ClarabelAllocator
from smqtool.io import load_design


def test_dual_record_runs_the_dual_kernel_as_solve_does():
    """The record's data, run through the kernel, give the allocation ``solve`` gives (cold start)."""
    p = load_design("s3q-prototype").platform
    a = DualAllocator(p)
    d = a.kernel_data()
    assert isinstance(d, AllocatorData) and d.kind == ALLOC_DUAL and d.n == p.n and not d.warm
    assert d.tol == a.tol and d.cert_tol == DUAL_CERT_TOL
    U = p.G(np.eye(3)) * 1.1
    row = np.empty(d.width)
    DK.dual_one(U, d.D, d.n, d.tol, d.cert_tol, d.warm, row)
    np.testing.assert_array_equal(row[: 3 * p.n].reshape(p.n, 3), a.solve(U).Lambda)


def test_closed_form_record_runs_the_closed_form_kernel_as_solve_does():
    p = load_design("s2q-prototype").platform
    a = ClosedFormAllocator(p)
    d = a.kernel_data()
    assert d.kind == ALLOC_CLOSED_FORM and d.n == p.n
    U = p.G(np.eye(3))
    row = np.empty(d.width)
    CF.cf_one(U, d.geo, d.lim, d.ell, row)
    np.testing.assert_array_equal(row[: 3 * p.n].reshape(p.n, 3), a.solve(U).Lambda)


@pytest.mark.parametrize("cls", [BarrierAllocator, ClarabelAllocator])
def test_allocators_without_a_loop_kernel_say_so(cls):
    """``barrier`` and ``socp`` have no kernel in the loop: every command goes to their ``solve``."""
    p = load_design("s3q-prototype").platform
    d = cls(p).kernel_data()
    assert d.kind == ALLOC_PYTHON and d.n == p.n and d.width == 9 * p.n + 5
