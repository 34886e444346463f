"""assess_design: fast capability figures against the cvxpy reference, physics checks (issue 13), margins (issue 14)."""

import dataclasses

import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.io import bundled_designs, load_design
from smqtool.wrenchset.assessment import assess_design
from smqtool.wrenchset.margin import wrench_margin_bracket
from smqtool.wrenchset.queries import wrench_margin
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter
from smqtool.wrenchset.support import support
from tests.wrenchset.test_rays import _random_platform

REL = 1e-6


def _heading(a):
    return np.array([np.cos(a), np.sin(a), 0, 0, 0, 0])


def _reference_figures(p):
    """The figures by SOCP ray shooting (cvxpy), for the directions the fast path reports."""
    shoot = RayShooter(p)
    G = p.G()
    e3 = np.array([[0.0], [0.0], [1.0], [0.0], [0.0], [0.0]])
    out = {
        "max_payload_kg": shoot(np.zeros(6), np.array([0, 0, -1.0, 0, 0, 0])) / p.gravity - p.mbar,
        "max_horizontal_force_N": max(RayShooter(p, free=e3)(np.zeros(6), _heading(0.0)), 0.0),
    }
    if allocate(p, G).feasible:
        out["max_lateral_force_N.north"] = shoot(G, _heading(0.0))
        out["max_lateral_force_N.east"] = shoot(G, _heading(np.pi / 2))
        for k, ax in enumerate(("roll", "pitch", "yaw")):
            e = np.zeros(6)
            e[3 + k] = 1.0
            out[f"max_torque_signed_Nm.{ax}.negative"] = shoot(G, -e)
            out[f"max_torque_signed_Nm.{ax}.positive"] = shoot(G, e)
    return out, shoot


_CASES = [load_design(n) for n in bundled_designs()] + [_random_platform(s) for s in (1, 2, 3)]


@pytest.mark.parametrize(
    "d", _CASES, ids=[getattr(d, "name", None) or d.platform.name for d in _CASES[:-3]] + ["r1", "r2", "r3"]
)
def test_fast_figures_match_the_cvxpy_reference(d):
    a = assess_design(d, hover="fast")
    figs = a.figures()
    ref, shoot = _reference_figures(a.platform)
    for key, val in ref.items():
        assert figs[key] == pytest.approx(val, rel=REL, abs=1e-7), key
    if a.hover.feasible:  # the minimum lateral force: the SOCP ray at the reported heading, and no lower sample
        h = np.radians(figs["max_lateral_force_N.min_heading_deg"])
        assert figs["max_lateral_force_N.min_over_directions"] == pytest.approx(
            shoot(a.platform.G(), _heading(h)), rel=REL
        )
        for t in np.linspace(0, 2 * np.pi, 13):
            assert shoot(a.platform.G(), _heading(t)) >= figs["max_lateral_force_N.min_over_directions"] * (1 - REL)
    # hover margin: a boundary point at that distance exists (SOCP ray along the direction)
    m = a.capability.margin
    if m.value > 0:
        D = np.diag([1, 1, 1, m.length, m.length, m.length])
        assert shoot(a.platform.G(), D @ m.direction) == pytest.approx(m.value, rel=REL)
        assert m.lower <= m.value


def test_socp_and_fast_hover_agree_and_json_keys_are_stable():
    d = load_design("s3q-tilted")
    a, b = assess_design(d, hover="socp"), assess_design(d)
    assert a.to_dict().keys() == b.to_dict().keys()
    assert np.allclose(a.hover.thrust, b.hover.thrust, rtol=1e-7)
    figs = a.figures()
    assert figs["rank"] == 6 and figs["hover.feasible"] is True
    assert all(isinstance(v, bool | int | float) for v in figs.values())


def _with_range(p, phi_deg):
    quads = tuple(dataclasses.replace(q, joint_range=float(np.radians(phi_deg))) for q in p.quadrotors)
    return dataclasses.replace(p, quadrotors=quads)


def test_physics_of_the_s3q_prototype_over_joint_range():
    """Issue 13 on the S3Q prototype for phi = 10..60 deg.

    Payload n lambda/g - mbar; lateral force n min((mbar g/n) tan phi, sqrt(lambda^2 - (mbar g/n)^2));
    the hover margin never decreases with phi.
    """
    base = load_design("s3q-prototype").platform
    assert np.allclose(base.p, [0, 0, 1]) and np.allclose(base.d[:, 2], 0)  # vertical axes, coplanar with the CoM
    lam, n, g, mbar = float(base.max_thrust[0]), base.n, base.gravity, base.mbar
    fz = mbar * g / n
    margins = []
    for phi in np.linspace(10, 60, 11):
        p = _with_range(base, phi)
        a = assess_design(p, hover="fast")
        c = a.capability
        assert c.max_payload_kg == pytest.approx(n * lam / g - mbar, rel=1e-6)
        lateral = n * min(fz * np.tan(np.radians(phi)), np.sqrt(lam**2 - fz**2))
        for v in (c.lateral_north_N, c.lateral_east_N, c.lateral_min_N):
            assert v == pytest.approx(lateral, rel=1e-6)
        margins.append(c.margin.value)
    # non-decreasing up to the rays' bracket width (1e-9 relative, smqtool.wrenchset.rays.GAP_TOL)
    assert np.all(np.diff(margins) >= -2e-9 * np.max(margins))


def test_collinear_design_reports_rank_five():
    a = assess_design(load_design("collinear-3q"), hover="fast")
    assert a.figures()["rank"] == 5 and a.figures()["fully_actuated"] is False


def test_issue14_margin_is_not_larger_than_a_known_direction():
    """feasible-set reported 5.700087 N on s3q-tilted while w ~ (0, 0, -0.447, 0.775, -0.447, 0) gives 5.697398 N."""
    p = load_design("s3q-tilted").platform
    L = p.characteristic_length
    D = np.diag([1, 1, 1, L, L, L])

    def gap(w):
        w = np.asarray(w, float) / np.linalg.norm(w)
        wu = np.linalg.solve(D, w)
        return float(support(p, wu) - wu @ p.G())

    m = wrench_margin(p, p.G())
    assert m.value <= 5.697398 and m.value < 5.700087 - 1e-3
    # no direction of a dense local search around the reported one, nor a fresh sample, is lower
    rng = np.random.default_rng(11)
    for y in rng.standard_normal((3000, 6)):
        assert gap(y) >= m.lower
    for y in m.direction + 1e-3 * rng.standard_normal((200, 6)):
        assert gap(y) >= m.value - 1e-9
    # the check-design margin is the same routine
    assert assess_design(load_design("s3q-tilted"), hover="fast").capability.margin.value == pytest.approx(
        m.value, rel=1e-12
    )


def test_margin_lower_bound_is_certified_by_sampling():
    p = load_design("s6q-hexagon").platform
    lam = allocate(p, p.G()).Lambda
    m = wrench_margin_bracket(p, p.G(), lam, samples=500)
    L = m.length
    rng = np.random.default_rng(5)
    Y = rng.standard_normal((5000, 6))
    W = Y / np.linalg.norm(Y, axis=1, keepdims=True)
    Wu = W / np.array([1, 1, 1, L, L, L])
    gaps = support(p, Wu) - Wu @ p.G()
    assert gaps.min() >= m.lower
    assert gaps.min() >= m.value - 1e-9  # 5000 fresh samples find nothing below the converged minimum
