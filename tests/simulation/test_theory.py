"""Closed-loop simulation against the theorems and conservation laws (Theorems 1-2, Lemma 1)."""

import numpy as np
import pytest

from smqtool.control.se3 import Gains
from smqtool.geometry.so3 import log_so3, vee
from smqtool.io import load_design
from smqtool.simulation import simulate
from smqtool.simulation.kernels.rigid import rigid_step
from smqtool.simulation.scenario.spec import EventSpec, ScenarioSpec
from smqtool.trajectory.tasks.task import load_task


@pytest.fixture(scope="module")
def s3q():
    return load_design("s3q-prototype").platform


def _ideal(**kw):
    base = dict(
        initial_position_error=np.array([0.15, -0.1, 0.08]),
        initial_attitude_error=np.radians([8.0, -5.0, 4.0]),
        control_rate_hz=1000.0,
        sim_rate_hz=1000.0,
    )
    base.update(kw)
    return ScenarioSpec(**base)


def test_s3q_lyapunov_is_non_increasing_and_matches_dissipation(s3q):
    """Theorem 1: dV/dt = -k_v |e_xi|^2 <= 0 (rigid plant, no noise, feasible task)."""
    r = simulate(s3q, load_task("s3q-rectangle"), _ideal(duration=8.0))
    s = r.series
    assert r.metrics.status == "completed" and r.metrics.infeasible_steps == 0
    V0 = s.V[0]
    # non-increasing to integration/ZOH tolerance: 1e-5 of V(0) per step
    assert np.diff(s.V).max() <= 1e-5 * V0
    # integrated identity V(T) - V(0) = -int k_v |e_xi|^2 dt, within 1 % of V(0)
    integral = np.trapezoid(s.dissipation, s.t)
    assert s.V[-1] - V0 == pytest.approx(-integral, abs=0.01 * V0)
    # tracking error converges toward zero
    ex = np.linalg.norm(s.e_x, axis=1)
    assert ex[-1] < 1e-3 * ex[0] + 1e-6
    assert s.e_att[-1] < 1e-3


def test_s2q_converges_from_v0_below_2kr_and_roll_stays_bounded():
    """Theorem 2 (V(0) < 2 k_r) and Lemma 1 (bounded roll) on the bundled circle."""
    p = load_design("s2q-prototype").platform
    sc = _ideal(duration=16.0, roll_damping=0.02)
    r = simulate(p, load_task("s2q-circle"), sc)
    s = r.series
    k_r = r.metrics.settings["gains"]["k_r"]
    assert s.V[0] < 2 * k_r
    assert np.diff(s.V).max() <= 1e-5 * s.V[0]
    ex = np.linalg.norm(s.e_x, axis=1)
    assert ex[-1] < 0.01 * ex[0] and s.e_att[-1] < 0.01 * s.e_att[0]
    assert np.abs(s.roll).max() < np.radians(10.0)
    assert r.metrics.roll_max_deg is not None and r.metrics.roll_max_deg < 10.0


def test_constant_external_wrench_settles_at_potential_offset(s3q):
    """Under a constant unmodelled wrench F_e the loop settles where grad(Phi)^T = F_e:
    e_x = f / k_x (CoM tracking), 1/2 k_r (eta E - E^T eta)^vee = tau (Section VI-B stiffness)."""
    g = Gains(k_x=20.0, k_r=12.0, k_v=8.0, eta=np.array([1.0, 1.1, 1.2]))
    f = np.array([2.0, -1.0, 1.5])
    tau = np.array([0.3, -0.2, 0.25])
    ev = EventSpec(0.0, 100.0, f, tau, "body", "com")
    sc = ScenarioSpec(duration=30.0, events=(ev,), control_rate_hz=500.0, sim_rate_hz=1000.0)
    r = simulate(s3q, load_task("s3q-hover"), sc, gains=g)
    s = r.series
    from smqtool.geometry.so3 import rot_from_ypr

    R = rot_from_ypr(*s.ypr[-1])
    Rd = rot_from_ypr(*s.ypr_d[-1])
    # position: k_x R^T e_x = f_body -> e_x = R f / k_x
    np.testing.assert_allclose(s.e_x[-1], R @ f / g.k_x, atol=1e-4)  # [m]
    E = Rd.T @ R
    eta = np.diag(g.eta)
    np.testing.assert_allclose(0.5 * g.k_r * vee(eta @ E - E.T @ eta), tau, atol=1e-4)  # [N m]
    # linearised prediction of the rotation: theta = ((tr eta) I - eta)^-1 2 tau / k_r
    theta = np.linalg.solve(np.trace(eta) * np.eye(3) - eta, 2 * tau / g.k_r)
    np.testing.assert_allclose(log_so3(E), theta, rtol=0.05)


def test_momentum_conserved_without_control_or_gravity():
    rng = np.random.default_rng(30)
    A = rng.standard_normal((3, 3))
    J = A @ A.T + np.eye(3) * 0.1
    Ji = np.linalg.inv(J)
    m = 2.3
    x, R, v, w = np.zeros(3), np.eye(3), rng.standard_normal(3), 3 * rng.standard_normal(3)
    z = np.zeros(3)
    p0, L0 = m * R @ v, R @ J @ w
    for _ in range(5000):
        x, R, v, w = rigid_step(x, R, v, w, 1e-3, m, J, Ji, 0.0, np.zeros(6), z, z, z, z)
    np.testing.assert_allclose(m * R @ v, p0, rtol=1e-9, atol=1e-9)  # linear momentum, F_W (RK4 truncation)
    np.testing.assert_allclose(R @ J @ w, L0, rtol=1e-9, atol=1e-10)  # angular momentum, F_W
    np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)  # stays on SO(3)


def test_quadrotors_plant_approaches_rigid_as_low_level_loop_gets_fast(s3q):
    task = load_task("s3q-rectangle")
    common = dict(
        duration=6.0, initial_position_error=np.array([0.1, 0.0, 0.05]), sim_rate_hz=2000.0, control_rate_hz=500.0
    )
    rigid = simulate(s3q, task, ScenarioSpec(**common), plant="rigid").series
    diffs = []
    for bw, lag in ((20.0, 0.05), (60.0, 0.01), (200.0, 0.002)):
        q = simulate(
            s3q, task, ScenarioSpec(low_level_bandwidth=bw, thrust_lag=lag, **common), plant="quadrotors"
        ).series
        diffs.append(float(np.sqrt(np.mean(np.sum((q.x - rigid.x) ** 2, axis=1)))))
    assert diffs[0] > diffs[1] > diffs[2]
    assert diffs[2] < 2e-3  # [m] RMS difference to the rigid plant with a 200 rad/s, 2 ms loop


def test_compiled_quadrotor_step_matches_numpy_reference(s3q):
    from smqtool.simulation.plants.quadrotors import QuadrotorBank

    rng = np.random.default_rng(31)
    a = QuadrotorBank(s3q, bandwidth=40.0, damping=0.7, thrust_lag=0.03)
    b = QuadrotorBank(s3q, bandwidth=40.0, damping=0.7, thrust_lag=0.03)
    from smqtool.geometry.so3 import exp_so3

    Ro = exp_so3(0.2 * rng.standard_normal(3))
    L0 = np.tile([0.0, 0.0, 7.5], (3, 1))
    a.reset(Ro, L0)
    b.reset(Ro, L0)
    for k in range(300):
        # commands that wander, some beyond the joint range (to exercise the stops)
        L = L0 + 6.0 * np.sin(0.05 * k) * rng.standard_normal((3, 3))
        if 100 <= k < 200:
            L[:, 0] += 12.0  # ~60 deg off the joint axis: drives the quadrotors onto their stops
        a.step(1e-3, Ro, L)
        b.step_reference(1e-3, Ro, L)
    np.testing.assert_allclose(a.R, b.R, atol=1e-10)
    np.testing.assert_allclose(a.w, b.w, atol=1e-8)
    np.testing.assert_allclose(a.thrust, b.thrust, atol=1e-10)
    np.testing.assert_array_equal(a.stop_steps, b.stop_steps)
    assert a.stop_steps.sum() > 0


def test_task_external_wrench_is_applied_in_the_plant_and_fed_forward(s3q, tmp_path):
    """A hover task expecting a constant 5 N push: the plant applies it and (20) feeds it forward: no offset."""
    t = tmp_path / "push.yaml"
    t.write_text(
        "name: push\nexternal_wrench: {force_N: [5, 0, 0], torque_Nm: [0, 0, 0], frame: world, point: com}\n"
        "trajectory: {primitive: hover, position: [0, 0, -1.5], duration_s: 5}\n"
    )
    r = simulate(s3q, load_task(t), ScenarioSpec())
    assert np.abs(r.series.e_x).max() < 1e-6  # [m]


def test_collinear_three_quadrotor_design_flies_with_the_rank5_controller(tmp_path):
    p = load_design("collinear-3q").platform  # bar along E^o
    t = tmp_path / "h.yaml"
    t.write_text(
        "name: h\nattitude: {pointing: {yaw_deg: 90, pitch_deg: 0}}\n"
        "trajectory: {primitive: hover, position: [0, 0, -1.5], duration_s: 3}\n"
    )
    r = simulate(p, load_task(t), ScenarioSpec(duration=3.0, initial_position_error=np.array([0.05, 0, 0])))
    assert r.metrics.status == "completed" and r.metrics.controller.startswith("S2Q")
    assert np.linalg.norm(r.series.e_x[-1]) < 0.2 * 0.05


def test_s2q_tool_tip_off_the_bar_is_rejected(tmp_path):
    from smqtool.control.s2q import S2QController
    from smqtool.control.se3 import Gains
    from smqtool.errors import DesignError
    from tests.helpers import make_platform

    p = make_platform(np.array([[-0.5, 0, 0], [0.5, 0, 0]]))
    with pytest.raises(DesignError, match=r"Eq\. \(17\)"):
        S2QController(p, Gains(), np.array([1.0, 0.3, 0.0]))


def test_measurement_delay_has_integration_step_resolution(s3q):
    sc = ScenarioSpec(duration=1.0, delay=0.003, initial_position_error=np.array([0.1, 0, 0]))
    m = simulate(s3q, load_task("s3q-hover"), sc).metrics
    assert m.settings["sensor"]["delay_effective_s"] == pytest.approx(0.003)
