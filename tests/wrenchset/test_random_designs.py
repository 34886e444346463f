"""The capability figures on seeded random designs, against independent SOCPs (issue 22).

* every figure of ``check-design`` on 200 random designs against the cvxpy ray shooter;
* the hover margin's sign against the allocator's verdict on 10^4 designs, half of them drawn
  within 2 % of the lift limit;
* outside the set, the margin against minus the projection distance computed by cvxpy;
* the fall-back to the reference SOCP when the fast continuation cannot close a bracket.
"""

from __future__ import annotations

import os

import cvxpy as cp
import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.errors import SolverError
from smqtool.io import load_design
from smqtool.model.platform import Platform
from smqtool.wrenchset import rays
from smqtool.wrenchset.assessment import assess_design
from smqtool.wrenchset.figures import AXES, CANNOT_HOVER
from smqtool.wrenchset.margin import wrench_margin_bracket
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.reference.clarabel_socp import ClarabelRay
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter
from tests.edge_designs import EDGE_DESIGNS, write_edge_designs
from tests.helpers import make_platform, random_design

#: Relative agreement asked for by the issue. Near zero the floor is RTOL * FLOOR * (largest thrust bound):
#: the cvxpy reference solves to Clarabel's default tolerance (1e-8), about 1e-7 N on these designs.
RTOL = 1e-6
FLOOR = 1e-2
UP = np.array([0.0, 0.0, -1.0, 0.0, 0.0, 0.0])


def _heading(deg: float) -> np.ndarray:
    a = np.radians(deg)
    return np.array([np.cos(a), np.sin(a), 0.0, 0.0, 0.0, 0.0])


def _close(fast: float, ref: float, scale: float) -> bool:
    return abs(fast - ref) <= RTOL * max(abs(ref), scale)


def _rescaled(p: Platform, factor: float) -> Platform:
    """The same design with every thrust bound multiplied by factor."""
    return make_platform(
        p.x, joint_axes=p.p, joint_range_deg=np.degrees(p.joint_range), max_thrust=p.max_thrust * factor
    )


def near_lift_limit(rng: np.random.Generator) -> Platform:
    """A random design whose thrusts are scaled so that its weight is within 2 % of its lift limit.

    Designs whose lift (zero moment) is below half their thrust sum are drawn again: their CoM is
    near or outside the attachment points' hull, and scaling them up would make thrust bounds of
    a million times the weight.
    """
    while True:
        p = random_design(rng)
        lift = FastRayShooter(p)(np.zeros(6), UP)
        if lift >= 0.5 * float(np.sum(p.max_thrust)):
            return _rescaled(p, p.mbar * p.gravity * rng.uniform(0.98, 1.02) / lift)


def cvxpy_distance(p: Platform, U0: np.ndarray) -> float:
    """Distance from U0 to the feasible set in the metric ``|(u_f, u_tau / L)|``, by cvxpy (independent)."""
    L = p.characteristic_length
    lam = cp.Variable((p.n, 3))
    cons = []
    for i in range(p.n):
        cons += [cp.norm(lam[i]) <= p.max_thrust[i], p.p[i] @ lam[i] >= np.cos(p.joint_range[i]) * cp.norm(lam[i])]
    U = -p.B @ cp.reshape(lam, (3 * p.n,), order="C")
    dz = cp.hstack([U[:3] - U0[:3], (U[3:] - U0[3:]) / L])
    prob = cp.Problem(cp.Minimize(cp.norm(dz)), cons)
    prob.solve(solver=cp.CLARABEL)
    assert prob.status == cp.OPTIMAL
    return float(prob.value)


def figure_pairs(p: Platform) -> tuple[list[tuple[float, float]], bool]:
    """(fast figure, cvxpy SOCP ray) pairs of every ray figure of ``check-design``, and whether it hovers."""
    a = assess_design(p)  # never raises: every well-formed design gets its figures
    c = a.capability
    ref, side = RayShooter(p), RayShooter(p, free=np.array([[0.0], [0], [1], [0], [0], [0]]))
    pairs = [
        ((c.max_payload_kg + p.mbar) * p.gravity, ref(np.zeros(6), UP)),
        (c.horizontal_N, max(side(np.zeros(6), _heading(0.0)), 0.0)),
    ]
    assert (c.margin.value > 0) == a.hover.feasible or (a.hover.feasible and c.margin.value == 0.0)
    if a.hover.feasible:
        G = p.G()
        pairs += [
            (c.lateral_north_N, max(ref(G, _heading(0.0)), 0.0)),
            (c.lateral_east_N, max(ref(G, _heading(90.0)), 0.0)),
            (c.lateral_min_N, max(ref(G, _heading(c.lateral_min_heading_deg)), 0.0)),
        ]
        for k, ax in enumerate(AXES):
            e = np.zeros(6)
            e[3 + k] = 1.0
            pairs += [(c.torque_Nm[ax][0], max(ref(G, -e), 0.0)), (c.torque_Nm[ax][1], max(ref(G, e), 0.0))]
        if c.margin.value > 0:  # a boundary distance: the SOCP ray along its direction has that length
            L = c.margin.length
            pairs.append((c.margin.value, ref(G, np.diag([1, 1, 1, L, L, L]) @ c.margin.direction)))
    return pairs, a.hover.feasible


def test_every_figure_of_200_random_designs_matches_the_socp_ray_shooter():
    rng = np.random.default_rng(2022)
    checked = hovering = 0
    for _ in range(200):
        p = random_design(rng)
        pairs, hovers = figure_pairs(p)
        hovering += hovers
        sc = float(np.max(p.max_thrust))
        for fast, socp in pairs:
            assert _close(fast, socp, FLOOR * sc), (p.x.tolist(), fast, socp)
            checked += 1
    assert hovering >= 40  # the draw exercises the hovering figures too
    assert checked >= 200 * 2 + hovering * 10


@pytest.mark.parametrize("name", EDGE_DESIGNS)
def test_every_figure_of_the_edge_designs_matches_the_socp_ray_shooter(name, tmp_path):
    p = load_design(write_edge_designs(tmp_path)[name]).platform
    if name == "hover-edge":
        # G is the top point of the set (every thrust vertical at its bound): the reference SOCPs have
        # no interior there and cvxpy's Clarabel fails, so the figures are checked analytically. Any
        # push or torque needs a tilt, which costs lift: every hovering figure is 0, the payload 0.
        c = assess_design(p).capability
        sc = float(np.max(p.max_thrust))
        hovering = [c.lateral_north_N, c.lateral_east_N, c.lateral_min_N, c.margin.value]
        hovering += [t for pair in c.torque_Nm.values() for t in pair]
        assert max(abs(v) for v in hovering) <= RTOL * sc
        assert abs(c.max_payload_kg) * p.gravity <= RTOL * sc
        assert c.max_payload_kg >= 0.0  # it hovers: the hover allocation certifies a lift of the weight
        return
    pairs, _ = figure_pairs(p)
    sc = float(np.max(p.max_thrust))
    for fast, socp in pairs:
        assert _close(fast, socp, FLOOR * sc), (name, fast, socp)


@pytest.mark.slow
def test_the_hover_margin_sign_agrees_with_the_allocator_on_random_designs():
    """1,000 designs in the default run (about 6 s); ``SMQTOOL_MARGIN_DESIGNS=10000`` for the issue's count."""
    rng = np.random.default_rng(10_000)
    counts = {True: 0, False: 0}
    total = int(os.environ.get("SMQTOOL_MARGIN_DESIGNS", "1000"))
    for k in range(total):
        p = near_lift_limit(rng) if k % 2 else random_design(rng)
        h = allocate(p, p.G())
        m = wrench_margin_bracket(p, p.G(), h.Lambda if h.feasible else None)
        counts[h.feasible] += 1
        if h.feasible:
            assert m.value >= 0.0 and m.lower >= 0.0, (k, m)
        else:
            assert m.value < 0.0 and m.lower <= m.value, (k, m)
    assert min(counts.values()) >= total // 10  # both sides of the boundary are well represented


def test_outside_the_margin_is_minus_the_cvxpy_projection_distance():
    rng = np.random.default_rng(77)
    seen = 0
    while seen < 40:
        p = near_lift_limit(rng) if seen % 2 else random_design(rng, (0.9, 1.3))
        a = assess_design(p)
        if a.hover.feasible:
            continue
        seen += 1
        dist = cvxpy_distance(p, p.G())
        floor = RTOL * FLOOR * float(np.max(p.max_thrust))
        assert a.capability.margin.value == pytest.approx(-dist, rel=RTOL, abs=floor)
        assert a.capability.margin.lower <= a.capability.margin.value < 0
        doc = a.to_dict()
        assert doc["hover_margin"] < 0 and doc["max_lateral_force_N"]["north"] is None
        assert doc["unavailable"]["max_torque_Nm"] == CANNOT_HOVER


def test_a_design_that_cannot_hover_gets_its_non_hovering_figures_exactly():
    # s3q-prototype-like: three vertical quadrotors; thrust bounds at 99 % of the weight / 3
    a = np.radians([0.0, 120.0, 240.0])
    d = np.c_[np.cos(a), np.sin(a), np.zeros(3)] / np.sqrt(3.0)  # 1 m sides, centred on the frame
    weight = (0.5 + 3 * 0.6) * 9.81
    p = make_platform(d, max_thrust=0.99 * weight / 3)
    a = assess_design(p)
    assert not a.hover.feasible
    # payload: all thrust vertical at the bound, the mass to remove is 1 % of the weight
    assert a.capability.max_payload_kg == pytest.approx(3 * p.max_thrust[0] / p.gravity - p.mbar, rel=1e-9)
    assert a.capability.max_payload_kg < 0
    # G is 1 % of the weight below the top of a vertical segment of forces: distance 0.01 W
    assert a.capability.margin.value == pytest.approx(-0.01 * weight, rel=1e-6)
    assert a.capability.lateral_north_N is None and a.capability.torque_Nm is None


def test_a_bracket_the_continuation_cannot_close_goes_to_the_reference_socp(monkeypatch):
    p = random_design(np.random.default_rng(3))
    fast = assess_design(p).capability
    monkeypatch.setattr(rays.FastRayShooter, "_kernel", lambda self, *a: None)  # the continuation never closes
    slow = assess_design(p).capability
    assert "max_payload_kg" in slow.reference_solver and "max_horizontal_force_N" in slow.reference_solver
    assert not fast.reference_solver
    sc = float(np.max(p.max_thrust))
    assert _close(slow.max_payload_kg * p.gravity, fast.max_payload_kg * p.gravity, FLOOR * sc)
    assert _close(slow.horizontal_N, fast.horizontal_N, FLOOR * sc)
    if fast.lateral_north_N is not None:
        assert _close(slow.lateral_north_N, fast.lateral_north_N, FLOOR * sc)
        assert _close(slow.torque("yaw"), fast.torque("yaw"), FLOOR * sc)


def test_when_the_reference_fails_too_the_error_names_the_figure_and_the_status(monkeypatch):
    p = random_design(np.random.default_rng(3))
    monkeypatch.setattr(rays.FastRayShooter, "_kernel", lambda self, *a: None)

    def failing(self, U0, direction):
        raise SolverError("reference ray (Clarabel) ended with status 'NumericalError'")

    monkeypatch.setattr(ClarabelRay, "bracket", failing)
    with pytest.raises(SolverError, match=r"^figure max_payload_kg: .*'NumericalError'"):
        assess_design(p)


def test_a_vanishing_thrust_bound_still_gets_its_figures():
    """max_thrust 1e-300 N: the projection SOCP would meet only round-off; the far-away bracket answers."""
    d = np.c_[np.cos(np.radians([0.0, 120.0, 240.0])), np.sin(np.radians([0.0, 120.0, 240.0])), np.zeros(3)]
    p = make_platform(d / np.sqrt(3.0), max_thrust=1e-300)
    c = assess_design(p).capability
    weight = p.mbar * p.gravity
    assert c.margin.value == pytest.approx(-weight, rel=1e-9)  # G is |G| away from a set of size 1e-300
    assert c.max_payload_kg == pytest.approx(-p.mbar, rel=1e-9)
