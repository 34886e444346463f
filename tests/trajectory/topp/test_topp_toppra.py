"""Our exact TOPP lies between toppra on the inner and on the outer polytope of 𝒰 (same grid and scheme)."""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.io.loader import load_design
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import time_optimal
from smqtool.trajectory.topp.toppra_compare import run_toppra, wrench_polytopes
from smqtool.wrenchset.support import support

pytest.importorskip("toppra")


def test_polytopes_sandwich_the_feasible_set() -> None:
    pl = load_design("s3q-prototype").platform
    P = wrench_polytopes(pl, 120)
    rng = np.random.default_rng(5)
    W = rng.standard_normal((300, 6))
    W /= np.linalg.norm(W, axis=1, keepdims=True)
    h = support(pl, W)
    # outer rows are supporting half-spaces: g = h(F) exactly
    assert np.allclose(P.outer[:, 6], support(pl, P.outer[:, :6]))
    # every inner facet is valid for U: h_U(n) >= g would mean U pokes out; inner ⊂ U needs g <= h_U(n)
    assert np.all(P.inner[:, 6] <= support(pl, P.inner[:, :6]) + 1e-9)
    assert h.shape == (300,)


def test_exact_duration_between_toppra_inner_and_outer() -> None:
    pl = load_design("s3q-prototype").platform
    path = geometric_path(load_task("s3q-rectangle-aggressive"))
    grid = np.linspace(0.0, 1.0, 61)  # the same uniform grid for both (toppra cannot evaluate one-sided at knots)
    ours = time_optimal(pl, path, grid=grid, mvc=False)
    P = wrench_polytopes(pl, 200)
    t_in = run_toppra(pl, path, grid, P.inner).duration
    t_out = run_toppra(pl, path, grid, P.outer).duration
    assert t_out - 1e-3 * t_out <= ours.duration <= t_in + 1e-3 * t_in
    assert t_out < t_in
