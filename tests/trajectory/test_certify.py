"""Certification and uniform time scaling, checked against the reference SOCP and ray shooting."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smqtool.allocation.socp_cvxpy import SocpAllocator
from smqtool.io import load_design
from smqtool.model.decomposition import PassiveDecomposition
from smqtool.trajectory.certify import certify
from smqtool.trajectory.feasibility import actuated_wrench, dense_times
from smqtool.trajectory.inverse_dynamics import required_wrench
from smqtool.trajectory.tasks.reader import bundled_tasks
from smqtool.trajectory.tasks.spec import AttitudeSpec, ExternalWrenchSpec, HoverSpec, TaskSpec
from smqtool.trajectory.tasks.task import build_task, load_task
from smqtool.trajectory.time_scaling import ALPHA_MARGIN, BELOW_FACTOR, time_scale
from smqtool.wrenchset.reference.cvxpy_rays import RayShooter

DESIGN = {"s3q": "s3q-prototype", "s2q": "s2q-prototype"}
PAPER = ["s3q-hover", "s3q-rectangle", "s2q-circle"]
N = 80  # samples: enough to resolve the peaks of these tasks, small enough for the SOCP reference


def _platform(task: str):
    return load_design(DESIGN[task[:3]]).platform


@pytest.mark.parametrize("name", PAPER)
def test_paper_tasks_certify_and_their_aggressive_versions_do_not(name):
    p = _platform(name)
    c = certify(p, load_task(name), samples=N)
    assert c.certified and c.n_infeasible == 0
    assert c.worst.measure == "utilisation" and 0 < c.worst.value < 1
    assert c.worst.value == pytest.approx(float(c.utilisation.max()))
    agg = certify(p, load_task(f"{name}-aggressive"), samples=N)
    assert not agg.certified and agg.n_infeasible > 0
    assert agg.worst.measure == "slowdown" and agg.worst.value > 1.2
    assert np.all(np.isinf(agg.utilisation[~agg.feasible]))


def test_local_slowdown_is_the_boundary_of_the_reference_socp():
    p = _platform("s3q")
    tk = load_task("s3q-rectangle-aggressive")
    c = certify(p, tk, samples=N)
    ref = SocpAllocator(p)
    W = c.wrench
    for k in np.flatnonzero(~c.feasible)[:6]:
        beta = 1.0 / c.slowdown[k] ** 2
        assert ref.solve(W.U_static[k] + beta * (1 - 1e-3) * W.U_dyn[k]).feasible
        assert not ref.solve(W.U_static[k] + beta * (1 + 1e-3) * W.U_dyn[k]).feasible


@pytest.mark.parametrize(
    ("name", "slower"), [("s3q-hover-aggressive", True), ("s2q-circle-aggressive", True), ("s2q-circle", False)]
)
def test_time_scale_alpha_certifies_below_does_not_and_matches_ray_shooting(name, slower):
    p = _platform(name)
    tk = load_task(name)
    ts = time_scale(p, tk, samples=N)
    assert ts.status == "scaled" and (ts.alpha > 1) == slower
    assert ts.check is not None and ts.check.certified
    assert ts.below_certified is False
    assert ts.retimed is not None and ts.retimed.duration == pytest.approx(ts.alpha * tk.duration)
    # independent: beta_max per sample by SOCP ray shooting along U_dyn from U_static, on the
    # between-sample grid the time scale is computed on (DENSE_FACTOR x the samples, >= 200 Hz)
    grid = dense_times(tk, tk.times(samples=N))
    W = actuated_wrench(p, tk, grid)
    ray = RayShooter(p)
    moving = np.flatnonzero(np.abs(W.U_dyn).max(axis=1) > 1e-9)
    beta = np.array([ray(W.U_static[k], W.U_dyn[k]) for k in moving])
    # alpha is rounded up by ALPHA_MARGIN off the boundary; bisection width 1e-6
    assert ts.alpha == pytest.approx((1 + ALPHA_MARGIN) / math.sqrt(beta.min()), rel=2e-4)
    assert BELOW_FACTOR == 0.98


def test_hover_is_static_and_an_impossible_static_load_cannot_be_rescued():
    p = _platform("s3q")
    assert time_scale(p, load_task("s3q-hover"), samples=5).status == "static"
    heavy = ExternalWrenchSpec(np.array([0.0, 0.0, 40.0]), np.zeros(3))  # 40 N pulling down: beyond 3 x 11.8 N - weight
    spec = TaskSpec("heavy", "", "com", AttitudeSpec(np.zeros(3)), HoverSpec(np.zeros(3), 2.0), heavy, "heavy.yaml")
    tk = build_task(spec)
    c = certify(p, tk, samples=5)
    assert not c.certified and c.worst.limit == "infeasible" and math.isinf(c.worst.value)
    assert not np.any(c.static_feasible)
    ts = time_scale(p, tk, samples=5)
    assert ts.status == "impossible" and math.isinf(ts.alpha) and "no time scale can help" in ts.reason


def test_per_quadrotor_peaks_are_the_maxima_over_samples():
    p = _platform("s3q")
    c = certify(p, load_task("s3q-rectangle"), samples=N)
    a = c.allocation
    for i, q in enumerate(c.peaks):
        assert q.thrust_use == pytest.approx(a.thrust_use[:, i].max())
        assert q.tilt == pytest.approx(a.tilt[:, i].max())
        assert q.thrust == pytest.approx(q.thrust_use * p.max_thrust[i])


@pytest.mark.parametrize("name", bundled_tasks())
def test_every_bundled_task_certifies_unless_it_is_an_aggressive_version(name):
    c = certify(_platform(name), load_task(name), samples=N)
    assert c.certified == (not name.endswith("-aggressive"))


def test_rank5_task_turning_yaw_and_pitch_together_leaves_roll_torque_to_internal_dynamics():
    """With roll held at 0 in R_d, combined yaw and pitch rates ask for torque about the bar; the
    certificate keeps only the actuated part (passive decomposition (31)), as the control law (37) does."""
    from smqtool.trajectory.tasks.spec import WaypointSpec, WaypointsSpec

    pts = (
        WaypointSpec(np.zeros(3), np.radians([0, 0, 0]), 0.0),
        WaypointSpec(np.zeros(3), np.radians([60, 20, 0]), 3.0),
    )
    spec = TaskSpec("turn", "", "com", AttitudeSpec(np.zeros(3), pointing=True), WaypointsSpec(pts), None, "turn.yaml")
    p = _platform("s2q")
    task = build_task(spec)
    c = certify(p, task, samples=21)
    assert c.certified
    full = required_wrench(p, task, c.t)
    # hand calculation: the torque about the bar (N^o) is J11 w1_dot + (J33 - J22) w2 w3, nonzero inside the turn
    w, wd, J = full.xi[:, 3:], full.xi_dot[:, 3:], p.Jbar
    roll_torque = J[0, 0] * wd[:, 0] + (J[2, 2] - J[1, 1]) * w[:, 1] * w[:, 2]
    np.testing.assert_allclose(full.U[:, 3], roll_torque, atol=1e-12)
    assert np.abs(roll_torque).max() > 1e-4  # [N m]
    # the full U_d is not producible there (reference SOCP) ...
    ref = SocpAllocator(p)
    big = np.flatnonzero(np.abs(roll_torque) > 1e-4)
    assert big.size and not any(ref.solve(full.U[k]).feasible for k in big)
    # ... the certified wrench is its actuated part: in range(B), and it differs from U_d by Omega_u^T Delta_u^T U_d
    N = np.linalg.svd(p.B)[0][:, 5]
    np.testing.assert_allclose(c.wrench.U @ N, 0, atol=1e-10)
    pd = PassiveDecomposition(p)
    np.testing.assert_allclose(full.U - c.wrench.U, full.U @ (pd.Omega_u.T @ pd.Delta_u.T).T, atol=1e-10)
    assert all(ref.solve(c.wrench.U[k]).feasible for k in big)


def test_solver_failures_in_bisection_probes_are_conservative(monkeypatch):
    """A probe whose solver fails counts as infeasible; alpha is still found and re-certified."""
    import smqtool.trajectory.feasibility as cert_mod
    from smqtool.errors import SolverError

    p = _platform("s3q")
    tk = load_task("s3q-hover-aggressive")
    ref = time_scale(p, tk, samples=40)
    orig = cert_mod.allocate_batch
    calls = {"n": 0}

    def flaky(platform, U, solver="auto"):
        calls["n"] += 1
        if np.asarray(U).shape[0] > 1 and calls["n"] % 3 == 0:
            raise SolverError("forced failure")  # batches fail; single samples succeed
        return orig(platform, U, solver)

    monkeypatch.setattr(cert_mod, "allocate_batch", flaky)
    ts = time_scale(p, tk, samples=40)
    assert ts.status == "scaled" and ts.check is not None and ts.check.certified and ts.below_certified is False
    # forced failures may cost one extra ALPHA_MARGIN step in the re-certification loop
    assert ref.alpha <= ts.alpha <= ref.alpha * (1 + ALPHA_MARGIN) ** 2 * (1 + 1e-9)
