"""The dual kernel's batch variants (one thread, parallel) equal the one-wrench kernel, and share its compilation."""

from __future__ import annotations

import os
import subprocess
import sys

import numpy as np
import pytest

from smqtool.allocation.dual import DUAL_CERT_TOL, DualAllocator
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels import dual as DK
from smqtool.io import load_design


@pytest.mark.parametrize("name", ["s3q-prototype", "s6q-hexagon", "s4q-square"])
def test_serial_and_parallel_batches_equal_row_by_row_solves(name):
    p = load_design(name).platform
    a = DualAllocator(p)
    rng = np.random.default_rng(12)
    G = p.G()
    scale = np.array([1.0, 1.0, 1.0, 0.1, 0.1, 0.1]) * float(np.linalg.norm(G))
    W = np.ascontiguousarray(G + rng.normal(size=(300, 6)) * scale * rng.uniform(0.0, 0.6, (300, 1)))
    width = DK.dual_out_width(p.n)
    one = np.zeros((W.shape[0], width))
    st_one = np.array([DK.dual_one(W[i], a.D, p.n, a.tol, DUAL_CERT_TOL, False, one[i]) for i in range(W.shape[0])])
    serial, parallel = np.zeros_like(one), np.zeros_like(one)
    st_serial, st_parallel = np.zeros(W.shape[0], np.int64), np.zeros(W.shape[0], np.int64)
    DK.dual_rows(W, a.D, p.n, a.tol, DUAL_CERT_TOL, False, serial, st_serial)
    DK.dual_many(W, a.D, p.n, a.tol, DUAL_CERT_TOL, False, parallel, st_parallel)
    assert len(set(st_one.tolist())) > 1  # the sample has feasible and infeasible wrenches
    np.testing.assert_array_equal(st_serial, st_one)
    np.testing.assert_array_equal(st_parallel, st_one)
    np.testing.assert_array_equal(serial, one)  # bit for bit: the same compiled row solve
    np.testing.assert_array_equal(parallel, one)


def test_small_batches_do_not_use_the_parallel_kernel(monkeypatch):
    p = load_design("s3q-prototype").platform
    a = DualAllocator(p)
    used = []
    monkeypatch.setattr(DK, "dual_many", lambda *args: used.append("parallel"))
    a.solve_batch(np.tile(p.G(), (10, 1)))
    assert used == []
    monkeypatch.setattr(core, "PARALLEL_MIN", 5)
    a.solve_batch(np.tile(p.G(), (10, 1)))
    assert used == ["parallel"]


_ONE_SPECIALISATION = """
import numpy as np
from smqtool.allocation.dual import DUAL_CERT_TOL, DualAllocator
from smqtool.allocation.kernels import core
from smqtool.allocation.kernels import dual as DK
from smqtool.io import load_design
p = load_design("s3q-prototype").platform
a = DualAllocator(p)
W = np.tile(p.G(), (4, 1))
out = np.zeros((4, DK.dual_out_width(p.n)))
st = np.zeros(4, np.int64)
DK.dual_one(W[0], a.D, p.n, a.tol, DUAL_CERT_TOL, False, out[0])
DK.dual_rows(W, a.D, p.n, a.tol, DUAL_CERT_TOL, False, out, st)
DK.dual_many(W, a.D, p.n, a.tol, DUAL_CERT_TOL, False, out, st)
print(len(DK._solve_row.signatures))
"""


@pytest.mark.slow
def test_the_row_solve_compiles_once_for_all_three_entry_points(tmp_path):
    """A literal ``False`` passed inside a kernel once made numba compile ``_solve_row`` twice (~15 s)."""
    env = dict(os.environ, NUMBA_CACHE_DIR=str(tmp_path))  # empty cache: every kernel compiles here
    r = subprocess.run(
        [sys.executable, "-c", _ONE_SPECIALISATION], env=env, capture_output=True, text=True, timeout=600
    )
    assert r.returncode == 0, r.stderr
    assert r.stdout.strip() == "1"
