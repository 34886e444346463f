"""``plan_route`` on a bundled route (S3Q prototype), checked by a function independent of the planner.

The other bundled routes and s4q-square: tests/benchmarks/bench_plan.py (test time).
"""

from pathlib import Path

import numpy as np
import pytest
import yaml

from smqtool.errors import DesignError, InfeasibleError
from smqtool.io.loader import load_design
from smqtool.io.locate import routes_dir
from smqtool.planning.plan import plan_route, retime
from smqtool.planning.route_file import load_route, parse_route
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import load_task
from tests.planning.route_checks import RATE, independent_check


@pytest.fixture(scope="module")
def s3q():
    return load_design("s3q-prototype").platform


@pytest.fixture(scope="module", params=["zigzag-route"])  # the rectangle and s4q-square: tests/benchmarks/bench_plan.py
def planned(request, s3q, tmp_path_factory):
    folder = tmp_path_factory.mktemp(request.param)
    return request.param, plan_route(s3q, load_route(request.param), folder)


def test_planned_task_certifies_as_written(planned, s3q):
    name, res = planned
    assert res.certified, res.reason
    again = certify(s3q, load_task(res.task_file), rate=RATE)  # what certify-trajectory computes
    assert again.certified and again.dense_infeasible == 0 and again.dense_samples > 0


def test_passes_within_tolerance_inside_the_corridor_without_stopping(planned):
    name, res = planned
    chk = independent_check(routes_dir() / f"{name}.yaml", Path(res.task_file))
    assert np.all(np.array(chk["distance"]) <= np.array(chk["tolerance"]) + 1e-9), chk
    assert chk["inside"]
    assert min(chk["speed"][1:-1]) > 0.5, chk["speed"]  # through the interior waypoints at speed
    assert max(chk["end_speeds"]) < 1e-9  # rest to rest
    pts = yaml.safe_load((routes_dir() / f"{name}.yaml").read_text())["points"]
    np.testing.assert_allclose(chk["start"], pts[0]["position"], atol=1e-9)
    np.testing.assert_allclose(chk["end"], pts[-1]["position"], atol=1e-9)


def test_faster_than_the_baseline_and_above_the_bound(planned):
    name, res = planned
    limit = {"rectangle-route": 0.92, "zigzag-route": 0.85}[name]
    assert res.baseline is not None and res.duration <= limit * res.baseline
    assert res.lower_bound is not None and res.lower_bound.duration <= res.duration
    d = res.to_dict()
    assert {"duration_s", "solve_time_s", "task_file", "baseline_time_optimal_s"} <= set(d)
    assert d["ratio_to_baseline"] == pytest.approx(res.duration / res.baseline)


def _route(**extra):
    doc = {
        "name": "r",
        "points": [
            {"position": [0, 0, -1.5]},
            {"position": [0.6, 0, -1.5], "tolerance_m": 0.1},
            {"position": [0.6, 0.5, -1.5]},
        ],  # fmt: skip
    }
    doc.update(extra)
    return parse_route(doc, "r.yaml")


def test_a_waypoint_outside_the_corridor_is_unflyable(s3q, tmp_path):
    corridor = [
        {"min": [-0.2, -0.2, -1.7], "max": [0.3, 0.2, -1.3]},
        {"min": [0.1, -0.2, -1.7], "max": [0.3, 0.7, -1.3]},
    ]
    with pytest.raises(InfeasibleError, match=r"points\[1\].*outside the corridor"):
        plan_route(s3q, _route(corridor=corridor), tmp_path)
    assert list(tmp_path.iterdir()) == []


def test_a_pitch_no_cone_can_hold_is_unflyable(s3q, tmp_path):
    r = _route()
    doc = {"name": "r", "points": [{"position": [0, 0, -1.5]}, {"position": [0.6, 0, -1.5], "pitch_deg": 60},
                                   {"position": [0.6, 0.5, -1.5]}]}  # fmt: skip
    r = parse_route(doc, "r.yaml")
    with pytest.raises(InfeasibleError, match=r"points\[1\].*pitch 60 deg.*cannot tilt"):
        plan_route(s3q, r, tmp_path)


def test_rank5_designs_are_refused(s3q, tmp_path):
    s2q = load_design("s2q-prototype").platform
    with pytest.raises(DesignError, match="rank-6 design.*rank 5"):
        plan_route(s2q, _route(), tmp_path)


class _Stub:
    """A task flying A -> B -> A in 2 s, starting 1e-12 m off A and ending exactly at A."""

    start, duration = 0.0, 2.0

    def kinematics(self, t):
        from smqtool.trajectory.tasks.primitives import Kinematics

        x = np.where(t <= 1.0, t, 2.0 - t)
        pos = np.column_stack([x, np.zeros_like(t), np.zeros_like(t)])
        pos[0, 0] = 1e-12
        z = np.zeros_like(pos)
        vel = np.column_stack([np.where(t <= 1.0, 1.0, -1.0), np.zeros_like(t), np.zeros_like(t)])
        return Kinematics(t, pos, vel, z, z, z, z, z)


def test_pass_check_takes_the_ends_at_the_ends_when_the_route_closes():
    from smqtool.planning.checks import pass_check

    r = parse_route({"name": "loop", "points": [{"position": [0, 0, 0]}, {"position": [1, 0, 0], "tolerance_m": 0.1},
                                                {"position": [0, 0, 0]}]}, "loop.yaml")  # fmt: skip
    chk = pass_check(r, _Stub(), 100.0)
    assert chk.time.tolist() == pytest.approx([0.0, 1.0, 2.0])
    assert chk.distance[1] == pytest.approx(0.0, abs=1e-9)


def test_uncertainty_plans_against_every_vertex(s3q, tmp_path):
    from smqtool.robust.uncertainty_file import parse_uncertainty

    doc = {"name": "sag", "thrust_scale": [0.95, 1.0], "disturbance": {"force_N": [1.0, 0.0, 0.0], "frame": "world"}}
    u = parse_uncertainty(doc, "sag.yaml")
    route = _route()
    robust = plan_route(s3q, route, tmp_path, u, compare=False)
    assert robust.certified and robust.robust is not None and robust.robust.certified
    assert robust.robust.witness is None and robust.to_dict()["robust"]["uncertainty"] == "sag"
    # the same path retimed nominally is faster: the robust profile is bound by a gust vertex
    base = load_task(tmp_path / "r-planned-base.yaml")
    assert retime(s3q, route, base, 200).duration < 0.99 * robust.duration


def test_a_failed_plan_leaves_no_files_or_folders(s3q, tmp_path, monkeypatch):
    from smqtool.errors import SolverError
    from smqtool.planning import plan as plan_module

    def fail(*args, **kwargs):
        raise SolverError("stage SOCP failed")

    monkeypatch.setattr(plan_module, "_search", fail)
    with pytest.raises(SolverError):
        plan_route(s3q, _route(), tmp_path / "a" / "b")
    assert list(tmp_path.iterdir()) == []


def test_free_attitude_tilts_into_the_acceleration(s3q, tmp_path):
    """The tilted control angles: level at the ends, pitched forward (nose down, -pitch) while accelerating north."""
    from smqtool.planning.free_attitude import tilted_controls
    from smqtool.planning.spline_path import SplinePath
    from smqtool.planning.task_files import base_task

    route = parse_route({"name": "line", "points": [{"position": [0, 0, -1.5]}, {"position": [2, 0, -1.5]}]}, "l.yaml")
    n = 11
    P = np.column_stack([np.linspace(-0.2, 2.2, n), np.zeros(n), np.full(n, -1.5)])
    P[0], P[1], P[2] = [0.0, 0, -1.5], [0.0, 0, -1.5], [0.0, 0, -1.5]
    P[-1], P[-2], P[-3] = [2.0, 0, -1.5], [2.0, 0, -1.5], [2.0, 0, -1.5]
    path = SplinePath(P, np.array([n - 3]), 0.1, 0)
    base = base_task(route, path, tmp_path, "")
    prof = retime(s3q, route, base, 50)
    C = tilted_controls(path, base, prof, s3q.gravity, 0.5, 1)
    assert C.shape == (n, 6)
    np.testing.assert_allclose(C[:3, 3:], 0.0)
    np.testing.assert_allclose(C[-3:, 3:], 0.0)
    np.testing.assert_allclose(C[:, 3], 0.0)  # yaw 0
    np.testing.assert_allclose(C[:, 5], 0.0, atol=1e-12)  # no lateral motion: no roll
    assert C[3, 4] < 0 < C[-4, 4]  # pitched forward while speeding up north, back while braking


def test_a_path_socp_stopped_by_its_iteration_limit_is_infeasible_without_warnings(recwarn):
    """A start on the corridor's boundary: Clarabel stops at its iteration limit (user_limit) at this h.

    cvxpy then evaluated the objective of the unfinished solve and warned "overflow encountered in square"
    (a warning the user saw; the fuzz contract forbids them); the solve now counts as infeasible, silently.
    """
    from smqtool.planning.spline_path import PathProblem

    doc = {"name": "edge", "points": [{"position": [0, 0, -1.5]}, {"position": [0.6, 0, -1.5], "tolerance_m": 0.1},
                                      {"position": [0.6, 0.5, -1.5]}],
           "corridor": [{"min": [0, -0.3, -1.8], "max": [0.9, 0.3, -1.2]},
                        {"min": [0.3, -0.3, -1.8], "max": [0.9, 0.8, -1.2]}],
           "limits": {"max_speed_mps": 3.0}}  # fmt: skip
    prob = PathProblem(parse_route(doc, "edge.yaml"), np.array([11, 11]), 3.98)
    assert prob.solve(0.07969) is None
    assert prob.problem.status == "user_limit"
    assert not [w for w in recwarn if issubclass(w.category, RuntimeWarning)]
