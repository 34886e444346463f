"""Reproducibility: a figure does not depend on what the process computed before (issue 23, the 1e-14 flake).

Two CLI tests once saw two identical in-process computations differ at the 1e-14 level. The state that
survives between calls (the per-platform allocators of :func:`smqtool.allocation.allocate`, the ray shooter's
last bracket) must not change a result: these tests compute, disturb that state, and compute again, bit for bit.
"""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.io.loader import load_design
from smqtool.wrenchset import FastRayShooter
from smqtool.wrenchset.assessment import assess_design

DISTURB = np.array([3.0, -2.0, 5.0, 0.3, -0.2, 0.1])  # [N, N m], off the hover wrench


def _disturb(platform, shooter=None):
    """Use the state kept between calls: allocations of other wrenches, rays in other directions."""
    rng = np.random.default_rng(1)
    for _ in range(5):
        allocate(platform, platform.G() + DISTURB * rng.uniform(-1, 1, 6))
    if shooter is not None:
        for _ in range(5):
            shooter.bracket(platform.G(), rng.normal(size=6))


@pytest.mark.parametrize("name", ["s3q-prototype", "s6q-hexagon"])
def test_the_assessment_of_a_design_does_not_depend_on_earlier_work(name):
    first = assess_design(load_design(name)).to_dict()
    again = load_design(name)
    _disturb(again.platform)
    assert assess_design(again).to_dict() == first  # the same platform object, after other work on it
    assert assess_design(load_design(name)).to_dict() == first  # a fresh one, after all that


def test_a_ray_does_not_depend_on_the_rays_shot_before():
    p = load_design("s3q-prototype").platform
    G, up, side = p.G(), np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0]), np.array([1.0, 0.0, 0.0, 0.0, 0.0, 0.0])
    cold = [FastRayShooter(p, None).bracket(np.zeros(6), up), FastRayShooter(p, None).bracket(G, side)]
    shooter = FastRayShooter(p, None)
    _disturb(p, shooter)
    warm = [shooter.bracket(np.zeros(6), up), shooter.bracket(G, side)]
    for a, b in zip(cold, warm, strict=True):
        assert (a.lo, a.hi, a.steps) == (b.lo, b.hi, b.steps) and np.array_equal(a.normal, b.normal)
