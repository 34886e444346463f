"""Robust time-optimal retiming (issue 19, item 4: ``--time-optimal`` against the robust constraint).

Checked against independent computations: the nominal retiming (no uncertainty: the same profile),
every single vertex retimed on its own (a lower bound of the robust duration), the nominal retiming
of a design file with the witness applied (built directly: :func:`with_parameters`), and the robust
and nominal certificates of the written task.
"""

from __future__ import annotations

import dataclasses
import json

import numpy as np
import pytest

from smqtool.errors import InfeasibleError, TaskError
from smqtool.io import load_design
from smqtool.robust.certify import robust_certify
from smqtool.robust.spec import Uncertainty
from smqtool.robust.time_optimal import robust_time_optimal, run_robust_time_optimal
from smqtool.robust.uncertainty_file import parse_uncertainty
from smqtool.robust.vertices import vertices
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import build_task, load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path
from smqtool.trajectory.topp.reachability import ToppLimits, time_optimal
from tests.robust.test_robust_certify import with_parameters

GRID = 30
LIM = ToppLimits(safety=0.1)
BOX = {
    "name": "box",
    "payload": {"mass_kg": [0, 0.3], "com_m": {"min": [-0.03, -0.03, 0.0], "max": [0.03, 0.03, 0.05]}},
    "mass_scale": [0.95, 1.05],
    "thrust_scale": [0.9, 1.0],
    "joint_range_deg_delta": [-2, 0],
}


@pytest.fixture(scope="module")
def s3q():
    return load_design("s3q-prototype").platform


@pytest.fixture(scope="module")
def rect():
    return load_task("s3q-rectangle")


@pytest.fixture(scope="module")
def box_run(s3q, rect):
    u = parse_uncertainty(BOX, "box.yaml")
    return u, robust_time_optimal(s3q, rect, u, GRID, LIM)


def _point(u: Uncertainty, v, sJ: float = 1.0) -> Uncertainty:
    """The one-vertex set {v} with u's degraded corner (thrust and joint range at their lowest)."""
    k = u.thrust_scale["*"][0]
    return dataclasses.replace(
        u, name="vertex", payload_mass=(v.payload_kg, v.payload_kg), payload_com_min=v.payload_com_m,
        payload_com_max=v.payload_com_m, mass_scale=(v.mass_scale, v.mass_scale), inertia_scale=(sJ, sJ),
        thrust_scale={"*": (k, k)}, joint_range_delta=(u.joint_range_delta[0],) * 2,
        force_half_width=np.zeros(3), torque_half_width=np.zeros(3),
    )  # fmt: skip


def _witness_design(p, u, v):
    return with_parameters(p, v.mass_scale, u.thrust_scale["*"][0], u.joint_range_delta[0], v.payload_kg,
                           v.payload_com_m)  # fmt: skip


def test_without_uncertainty_it_is_the_nominal_time_optimal_profile(s3q, rect):
    nominal = time_optimal(s3q, geometric_path(rect), GRID, LIM, mvc=False)
    r = robust_time_optimal(s3q, rect, parse_uncertainty({"name": "none"}, "n"), GRID, LIM)
    assert r.n_vertices == 1
    assert r.result.duration == pytest.approx(nominal.duration, rel=1e-9)
    np.testing.assert_allclose(r.result.sdot, nominal.sdot, rtol=1e-9, atol=1e-12)


def test_a_box_is_slower_than_nominal_and_than_every_single_vertex(s3q, rect):
    u = parse_uncertainty(BOX, "box.yaml")
    g = 10  # a coarse grid: 18 single-vertex retimings
    r = robust_time_optimal(s3q, rect, u, g, LIM)
    nominal = time_optimal(s3q, geometric_path(rect), g, LIM, mvc=False).duration
    assert r.n_vertices == 18 and r.result.duration > nominal * 1.01
    singles = [robust_time_optimal(s3q, rect, _point(u, v), g, LIM).result.duration for v in vertices(u)]
    # the robust duration is the largest single-vertex one or more (to the SOCPs' accuracy)
    assert max(singles) <= r.result.duration * (1 + 1e-6)
    assert r.result.duration <= max(singles) * 1.05  # and not far beyond: a level task, one vertex mostly binds


def test_the_witness_vertex_alone_is_the_nominal_retiming_of_its_design_file(s3q, rect, box_run):
    u, r = box_run
    alone = robust_time_optimal(s3q, rect, _point(u, r.witness, r.witness_inertia_scale), GRID, LIM).result
    P = _witness_design(s3q, u, r.witness)
    tip = build_task(dataclasses.replace(rect.spec, point="tool-tip"))  # the nominal CoM, flown on P
    independent = time_optimal(P, geometric_path(tip), GRID, LIM, mvc=False)
    assert alone.duration == pytest.approx(independent.duration, rel=1e-5)
    assert r.result.duration >= independent.duration * (1 - 1e-6)


def test_the_written_task_certifies_robustly_and_at_the_witness(s3q, rect, tmp_path):
    u = parse_uncertainty(BOX, "box.yaml")
    run = run_robust_time_optimal(s3q, rect, u, tmp_path, LIM, GRID, nominal_duration=1.0)
    assert run.certified and run.check is not None and run.check.exact
    doc = run.to_dict()
    json.dumps(doc, allow_nan=False)
    assert doc["retimed_certified"] is True and doc["duration_s"] == run.retiming.result.duration
    assert doc["robust_retimed_task"].endswith("s3q-rectangle-robust-time-optimal.yaml")
    retimed = load_task(doc["robust_retimed_task"])
    assert robust_certify(s3q, retimed, u, samples=201).certified
    P = _witness_design(s3q, u, run.retiming.witness)
    tip = build_task(dataclasses.replace(retimed.spec, point="tool-tip"))
    assert certify(P, tip, samples=201).certified


def test_a_rotating_task_with_a_payload_is_refused_in_one_line(s3q):
    task = load_task("s3q-figure-eight")
    with pytest.raises(TaskError, match="rotates") as exc:
        robust_time_optimal(s3q, task, parse_uncertainty(BOX, "box.yaml"), GRID, LIM)
    assert "\n" not in str(exc.value) and "--time-scale" in str(exc.value)


def test_no_robust_retiming_when_a_vertex_cannot_hover(s3q, rect, tmp_path):
    u = parse_uncertainty({"name": "heavy", "payload": {"mass_kg": [0, 1.0]}, "thrust_scale": [0.9, 1.0]}, "h")
    with pytest.raises(InfeasibleError, match="cannot be held at rest"):
        robust_time_optimal(s3q, rect, u, GRID, LIM)
    run = run_robust_time_optimal(s3q, rect, u, tmp_path, LIM, GRID)  # a verdict, not bad input
    doc = run.to_dict()
    json.dumps(doc, allow_nan=False)
    assert run.retiming is None and not run.certified and doc["duration_s"] is None
    assert "no robust retiming" in doc["reason"] and not list(tmp_path.iterdir())


def test_a_rotating_task_without_payload_keeps_a_small_working_set(s3q):
    """256 vertices (mass, inertia and a disturbance box) on the rotating figure-eight: the working set keeps
    only the vertices that hold each stage's optimum (it once grew past 32, and cvxpy's compilation of a
    64-vertex stage ran out of memory)."""
    box = {"force_N": [0.5, 0.5, 0.2], "torque_Nm": [0.05, 0.05, 0.05]}
    u = parse_uncertainty({"name": "d", "inertia_scale": [0.8, 1.2], "mass_scale": [0.95, 1.05],
                           "disturbance": box}, "d")  # fmt: skip
    task = load_task("s3q-figure-eight")
    r = robust_time_optimal(s3q, task, u, 10, LIM)
    nominal = time_optimal(s3q, geometric_path(task), 10, LIM, mvc=False).duration
    assert r.n_vertices == 256 and r.max_working_set <= 12 and r.result.duration > nominal
