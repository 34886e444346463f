"""The platform after quadrotor failures: same mass properties, the failed columns gone from B."""

import dataclasses

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.errors import ArgumentError
from smqtool.io import load_design
from smqtool.model.failures import with_failed
from smqtool.model.platform import Platform


@pytest.mark.parametrize(("name", "failed"), [("s3q-tilted", (1,)), ("s6q-hexagon", (0, 3)), ("s4q-square", (2,))])
def test_mass_properties_and_remaining_geometry_are_the_intact_ones(name, failed):
    p = load_design(name).platform
    r = with_failed(p, failed)
    keep = [i for i in range(p.n) if i not in failed]
    assert r.n == p.n - len(failed)
    assert r.mbar == pytest.approx(p.mbar, rel=1e-15)
    np.testing.assert_allclose(r.Jbar, p.Jbar, atol=1e-14)
    np.testing.assert_allclose(r.d, p.d[keep], atol=1e-14)  # the remaining d_i (axes unchanged)
    np.testing.assert_allclose(r.B, p.B.reshape(6, p.n, 3)[:, keep].reshape(6, -1), atol=1e-14)
    # the frame's CoM is the body origin: the failed masses moved the origin to their joint CoM
    assert np.allclose(r.frame.inertia, r.frame.inertia.T)


def test_hover_verdict_equals_the_intact_platform_with_the_failed_thrust_bound_at_zero():
    # independent construction: the same platform, quadrotor 0 kept in B but unable to push
    p = load_design("s6q-hexagon").platform
    dead = dataclasses.replace(p.quadrotors[0], max_thrust=0.0)
    zeroed = Platform(name="zeroed", frame=p.frame, quadrotors=(dead, *p.quadrotors[1:]), gravity=p.gravity)
    a = SocpAllocator(with_failed(p, [0])).solve(p.G())
    with np.errstate(divide="ignore", invalid="ignore"):  # its thrust use is 0/0 for the dead one
        b = SocpAllocator(zeroed).solve(zeroed.G())
    assert a.feasible and b.feasible
    assert a.cost == pytest.approx(b.cost, rel=1e-5)  # the same minimum-norm allocation


def test_bad_failure_sets_are_refused():
    p = load_design("s3q-prototype").platform
    for bad in ([3], [0, 0], [0, 1, 2], [-1]):
        with pytest.raises(ArgumentError):
            with_failed(p, bad)
