"""Robust certification (issue 19, item 4) against nominal certification of designs with the parameters applied.

The independent construction: the payload is a point mass on the frame (the design's CoM moves), every
mass and the frame's inertia are scaled by k (so J_bar scales by k too: inside the box of
mass_scale x inertia_scale), the thrust bounds and joint ranges are changed, and the task is flown by
the nominal CoM, a tool tip of the new design; then the ordinary certificate of that design.
"""

from __future__ import annotations

import dataclasses
import os

import numpy as np
import pytest

from smqtool.io import load_design
from smqtool.model.platform import Frame, Platform
from smqtool.robust.certify import robust_certify
from smqtool.robust.uncertainty_file import parse_uncertainty
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import build_task, load_task


def with_parameters(p: Platform, k: float, kappa: float, dphi: float, m: float, r: np.ndarray) -> Platform:
    """The design with a parameter applied, built directly (module docstring)."""
    m_o = p.frame.mass * k + m
    c = m * r / m_o  # the frame's new CoM (frame CoM at the origin before)
    J = (
        p.frame.inertia * k
        + m * (float(r @ r) * np.eye(3) - np.outer(r, r))
        - m_o * (float(c @ c) * np.eye(3) - np.outer(c, c))
    )
    quads = tuple(
        dataclasses.replace(
            q,
            position=q.position - c,
            mass=q.mass * k,
            max_thrust=q.max_thrust * kappa,
            joint_range=q.joint_range + dphi,
        )
        for q in p.quadrotors
    )
    return Platform(name="param", frame=Frame(m_o, J), quadrotors=quads, gravity=p.gravity, tool_tip=p.x_c - c)


def _nominal_certified(p: Platform, task, params) -> bool:
    P = with_parameters(p, *params)
    t = build_task(dataclasses.replace(task.spec, point="tool-tip"))
    return certify(P, t, rate=20.0).certified


U = {
    "name": "u",
    # 0.65 kg is just inside the edge: at 0.7 kg the robust certificate fails (test below)
    "payload": {"mass_kg": [0, 0.65], "com_m": {"min": [-0.05, -0.05, 0.0], "max": [0.05, 0.05, 0.1]}},
    "mass_scale": [0.95, 1.05],
    "inertia_scale": [0.95, 1.05],
    "thrust_scale": [0.9, 1.0],
    "joint_range_deg_delta": [-2, 0],
}


def _random(rng, u):
    k = rng.uniform(*u.mass_scale)
    return (k, rng.uniform(*u.thrust_scale["*"]), rng.uniform(*u.joint_range_delta), rng.uniform(*u.payload_mass),
            rng.uniform(u.payload_com_min, u.payload_com_max))  # fmt: skip


def test_certified_robustly_means_certified_at_random_parameters():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")  # level: exact
    u = parse_uncertainty(U, "u.yaml")
    r = robust_certify(p, task, u, rate=20.0)
    assert r.certified and r.exact
    rng = np.random.default_rng(4)
    for _ in range(int(os.environ.get("SMQTOOL_ROBUST_PARAMETERS", "100"))):  # the 1,000: set it
        assert _nominal_certified(p, task, _random(rng, u))


def test_an_exact_not_certified_gives_a_witness_whose_design_fails_nominal_certification():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    u = parse_uncertainty({**U, "payload": {"mass_kg": [0, 0.7], "com_m": U["payload"]["com_m"]}}, "u.yaml")
    r = robust_certify(p, task, u, rate=20.0)
    assert not r.certified and r.exact and r.verdict == "not certified"
    w = r.witness
    assert w is not None and w.quadrotor.startswith("q")
    params = (
        w.vertex.mass_scale,
        u.thrust_scale["*"][0],
        u.joint_range_delta[0],
        w.vertex.payload_kg,
        w.vertex.payload_com_m,
    )
    assert not _nominal_certified(p, task, params)


def test_a_rotating_task_with_a_payload_box_is_labelled_conservative():
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-figure-eight")
    r = robust_certify(p, task, parse_uncertainty(U, "u.yaml"), rate=20.0)
    doc = r.to_dict()
    assert doc["exact"] is False
    assert doc["verdict"] == "certified" if r.certified else "conservative" in doc["verdict"]


def test_a_disturbance_box_is_exact_and_its_vertices_count():
    p = load_design("s6q-hexagon").platform
    u = parse_uncertainty({"name": "d", "disturbance": {"force_N": [1, 1, 1], "torque_Nm": [0.1, 0.1, 0.1]}}, "d")
    r = robust_certify(p, load_task("s3q-rectangle"), u, rate=20.0)
    assert r.exact and r.n_vertices == 64 and r.certified


def _with_external(task, force, torque):
    from smqtool.trajectory.tasks.spec import ExternalWrenchSpec

    ew = ExternalWrenchSpec(force=np.asarray(force, dtype=float), torque=np.asarray(torque, dtype=float))
    return build_task(dataclasses.replace(task.spec, external_wrench=ew))


def test_robust_alpha_is_the_largest_vertex_alpha_by_nominal_time_scaling():
    from smqtool.robust.time_scale import robust_time_scale
    from smqtool.trajectory.time_scaling import time_scale

    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    nominal = time_scale(p, task, rate=20.0).alpha
    none = robust_time_scale(p, task, parse_uncertainty({"name": "none"}, "n"), rate=20.0)
    assert none.alpha == pytest.approx(nominal, rel=1e-9)  # no uncertainty: the nominal alpha
    u = parse_uncertainty({"name": "d", "disturbance": {"force_N": [1.0, 1.5, 0.5], "torque_Nm": [0.1, 0.1, 0.1]}}, "d")
    r = robust_time_scale(p, task, u, rate=20.0)
    assert r.alpha > nominal and r.exact and r.check is not None and r.check.certified
    # the witness vertex as the task's external wrench: the ordinary time scaling gives the same alpha
    w = r.vertex
    at_witness = time_scale(p, _with_external(task, w.force_N, w.torque_Nm), rate=20.0).alpha
    assert r.alpha == pytest.approx(at_witness, rel=1e-6)
    rng = np.random.default_rng(8)
    for _ in range(8):  # and no disturbance of the box needs more
        f, t = rng.uniform(-1, 1, 3) * u.force_half_width, rng.uniform(-1, 1, 3) * u.torque_half_width
        assert time_scale(p, _with_external(task, f, t), rate=20.0).alpha <= r.alpha * (1 + 1e-9)


def test_robust_alpha_at_the_hover_edge_is_impossible_like_the_nominal_one(tmp_path):
    from smqtool.robust.time_scale import robust_time_scale
    from smqtool.trajectory.time_scaling import time_scale
    from tests.edge_designs import write_edge_designs

    p = load_design(write_edge_designs(tmp_path)["hover-edge"]).platform
    task = load_task("s3q-rectangle")
    nominal = time_scale(p, task, rate=20.0)
    r = robust_time_scale(p, task, parse_uncertainty({"name": "none"}, "n"), rate=20.0)
    assert nominal.alpha == float("inf") and r.alpha is None and "impossible" in r.reason
