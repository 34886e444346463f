"""Worst-case capability figures (issue 19, item 2): exact at the vertices, both ways."""

from __future__ import annotations

import numpy as np
import pytest

from smqtool.errors import DesignError
from smqtool.io import load_design
from smqtool.robust.figures import robust_capability
from smqtool.robust.spec import Uncertainty
from smqtool.robust.uncertainty_file import load_uncertainty, parse_uncertainty
from smqtool.robust.vertices import Vertex, degraded, hover_wrenches
from smqtool.wrenchset.figures import capability
from smqtool.wrenchset.rays import FastRayShooter
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter

NORTH = np.array([1.0, 0, 0, 0, 0, 0])
UP = np.array([0.0, 0, -1, 0, 0, 0])


def _u(**kw) -> Uncertainty:
    return parse_uncertainty({"name": "t", **kw}, "t.yaml")


def test_thrust_scale_gives_the_analytic_payload_on_the_s3q_prototype():
    p = load_design("s3q-prototype").platform
    for kappa in (0.85, 0.9, 1.0):
        r = robust_capability(p, _u(thrust_scale=[kappa, 1.0]))
        want = p.n * kappa * p.max_thrust[0] / p.gravity - p.mbar  # n kappa lambda_bar / g - mbar
        assert r.figures["max_payload_kg"].value == pytest.approx(want, rel=1e-8)  # rays closed to 1e-9


def test_a_north_disturbance_box_takes_its_width_off_the_north_lateral_force():
    p = load_design("s3q-prototype").platform
    nominal = capability(p, _hover(p)).lateral_north_N
    for F in (0.5, 2.0):
        r = robust_capability(p, _u(disturbance={"force_N": [F, 0, 0]}))
        assert r.figures["max_lateral_force_N.north"].value == pytest.approx(nominal - F, rel=1e-9)
        assert r.n_vertices == 2


def _hover(p):
    from smqtool.allocation import allocate

    return allocate(p, p.G()).Lambda


def _sample(rng: np.random.Generator, u: Uncertainty) -> tuple[dict[str, float], Vertex]:
    """A random parameter of the set: thrust and range factors, and an affine part."""
    kt = rng.uniform(*u.thrust_scale.get("*", (1.0, 1.0)))
    dr = rng.uniform(*u.joint_range_delta)
    v = Vertex(
        rng.uniform(*u.mass_scale),
        rng.uniform(*u.payload_mass),
        rng.uniform(u.payload_com_min, u.payload_com_max),
        rng.uniform(-u.force_half_width, u.force_half_width),
        rng.uniform(-u.torque_half_width, u.torque_half_width),
    )
    return {"thrust": kt, "range": dr}, v


def _figures_at(p, scale: dict[str, float], v: Vertex, shooter) -> dict[str, float]:
    """The nominal definitions at one parameter: the design with it applied (rays of ``shooter``)."""
    u = _u(thrust_scale=[scale["thrust"], scale["thrust"]])
    P = degraded(p, Uncertainty(name="x", thrust_scale=u.thrust_scale, joint_range_delta=(scale["range"],) * 2))
    W = hover_wrenches(P, [v])[0]
    shoot = shooter(P, None)
    weight = (v.mass_scale * P.mbar + v.payload_kg) * P.gravity
    lift = W + np.array([0, 0, weight, 0, 0, 0])
    out = {"max_payload_kg": shoot(lift, UP) / P.gravity - weight / P.gravity}
    out["max_lateral_force_N.north"] = max(shoot(W, NORTH), 0.0)
    out["max_torque_Nm.yaw"] = min(max(shoot(W, np.eye(6)[5]), 0.0), max(shoot(W, -np.eye(6)[5]), 0.0))
    return out


FIELD = {
    "payload": {"mass_kg": [0, 0.5], "com_m": {"min": [-0.02, -0.02, 0.0], "max": [0.02, 0.02, 0.04]}},
    "mass_scale": [0.95, 1.05],
    "thrust_scale": [0.85, 1.0],
    "joint_range_deg_delta": [-2, 0],
    "disturbance": {"force_N": [1, 1, 0.5], "torque_Nm": [0.1, 0.1, 0.1]},
}


@pytest.mark.parametrize("name", ["s4q-square", "s6q-hexagon"])
def test_robust_figures_are_never_above_random_parameters_and_equal_their_witness(name):
    p = load_design(name).platform
    u = _u(**{k: v for k, v in FIELD.items() if k != "disturbance"}, disturbance={"force_N": [1, 1, 0.5]})
    r = robust_capability(p, u)
    keys = ("max_payload_kg", "max_lateral_force_N.north", "max_torque_Nm.yaw")
    rng = np.random.default_rng(19)
    for _ in range(300):
        scale, v = _sample(rng, u)
        got = _figures_at(p, scale, v, FastRayShooter)
        for key in keys:
            assert r.figures[key].value <= got[key] + 1e-9 * max(1.0, abs(got[key])), key
    lowest = {"thrust": u.thrust_scale["*"][0], "range": u.joint_range_delta[0]}
    for key in keys:  # the witness applied to the design gives the robust figure (cvxpy rays: independent)
        ref = _figures_at(p, lowest, r.figures[key].witness, RayShooter)[key]
        assert r.figures[key].value == pytest.approx(ref, rel=1e-6, abs=1e-6)


def test_bundled_uncertainty_files_load_and_bad_ones_name_the_field():
    assert load_uncertainty("s3q-payload-1kg").payload_mass == (0.0, 1.0)
    bad = [
        ({"mass_scale": [1.1, 0.9]}, "mass_scale"),
        ({"mass_scale": []}, "mass_scale"),
        ({"thrust_scale": [0.5, float("nan")]}, "thrust_scale[1]"),
        ({"payload": {"mass_kg": [0, 1], "com_m": {"min": [0, 0, 1], "max": [0, 0, 0]}}}, "payload.com_m.min[2]"),
        ({"faults": {"count": 3}}, "faults.count"),
        ({"disturbance": {"force_N": [-1, 0, 0]}}, "disturbance.force_N[0]"),
        ({"bogus": 1}, "bogus"),
        ({"thrust_scale": 1e308}, "thrust_scale"),  # found by the fuzz suite: a TypeError before
    ]
    for doc, field in bad:
        with pytest.raises(DesignError) as e:
            parse_uncertainty({"name": "b", **doc}, "b.yaml")
        assert e.value.source == "b.yaml" and e.value.field == field, (doc, e.value)
    p = load_design("s3q-prototype").platform
    with pytest.raises(DesignError) as e:
        robust_capability(p, _u(thrust_scale={"q9": [0.5, 1]}))
    assert e.value.field == "thrust_scale.q9"
    with pytest.raises(DesignError) as e:
        robust_capability(load_design("s2q-prototype").platform, _u(faults={"count": 2}))
    assert e.value.field == "faults.count" and "below the 2 quadrotors" in str(e.value)
