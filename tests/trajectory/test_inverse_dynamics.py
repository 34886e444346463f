"""Inverse dynamics U_d (Eq. (4) with (18)-(19)) against hand calculations and finite differences."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.geometry.so3 import rot_from_ypr, vee
from smqtool.io import load_design
from smqtool.trajectory.inverse_dynamics import attitude_kinematics, required_wrench
from smqtool.trajectory.tasks.spec import (
    AttitudeSpec,
    CircleSpec,
    ExternalWrenchSpec,
    HoverSpec,
    TaskSpec,
    TimingSpec,
    WaypointSpec,
    WaypointsSpec,
)
from smqtool.trajectory.tasks.task import build_task, load_task

E3 = np.array([0.0, 0.0, 1.0])
S3Q = load_design("s3q-prototype").platform
S2Q = load_design("s2q-prototype").platform


def _task(traj, *, point="com", ypr=(0.0, 0.0, 0.0), pointing=False, ext=None):
    att = AttitudeSpec(np.radians(ypr), pointing=pointing, field="attitude.roll_deg")
    return build_task(TaskSpec("t", "", point, att, traj, ext, "test.yaml"))


def test_hover_requires_exactly_gravity_for_any_fixed_attitude():
    for ypr in [(0, 0, 0), (30, 10, -5), (-120, -20, 15)]:
        tk = _task(HoverSpec(np.array([0, 0, -1.5]), 3.0), ypr=ypr)
        W = required_wrench(S3Q, tk, tk.times(samples=11))
        R = rot_from_ypr(*np.radians(ypr))
        np.testing.assert_allclose(W.U, np.tile(S3Q.G(R), (11, 1)), atol=1e-12)
        assert np.all(W.U_dyn == 0)


def test_bundled_hover_task_gives_g():
    tk = load_task("s3q-hover")
    W = required_wrench(S3Q, tk, tk.times(samples=7))
    np.testing.assert_allclose(W.U, np.tile(S3Q.G(), (7, 1)), atol=1e-12)


@pytest.mark.parametrize(
    ("platform", "point", "ypr", "pointing"), [(S3Q, "com", (0, 0, 0), False), (S2Q, "tool-tip", (45, 0, 0), True)]
)
def test_circle_at_constant_speed_needs_mbar_v2_over_r(platform, point, ypr, pointing):
    r, laps, T = 0.5, 2.0, 6.0
    tk = _task(
        CircleSpec(np.array([0, 0, -1.5]), r, laps, 0.0, 1, T, TimingSpec("constant")),
        point=point,
        ypr=ypr,
        pointing=pointing,
    )
    W = required_wrench(platform, tk, tk.times(samples=97))
    v = 2 * math.pi * r * laps / T
    f_world = np.einsum("mij,mj->mi", W.R, W.U[:, :3])  # back to F_W
    horiz = np.linalg.norm(f_world[:, :2], axis=1)
    np.testing.assert_allclose(horiz, platform.mbar * v**2 / r, rtol=1e-10)
    np.testing.assert_allclose(f_world[:, 2], -platform.mbar * platform.gravity, rtol=1e-12)
    np.testing.assert_allclose(W.U[:, 3:], 0.0, atol=1e-12)  # constant attitude: no torque


def test_attitude_kinematics_match_finite_differences_of_r():
    rng = np.random.default_rng(3)
    h = 1e-6
    for _ in range(50):
        a0, ad, add = rng.uniform(-1, 1, 3), rng.uniform(-2, 2, 3), rng.uniform(-3, 3, 3)

        def at(t, a0=a0, ad=ad, add=add):
            """Angles with constant second derivative, their rate and acceleration at time t."""
            return (a0 + ad * t + 0.5 * add * t**2)[None], (ad + add * t)[None], add[None]

        R, w, wd = attitude_kinematics(*at(0.0))
        Rp, wp, _ = attitude_kinematics(*at(h))
        Rm, wm, _ = attitude_kinematics(*at(-h))
        np.testing.assert_allclose(R[0], rot_from_ypr(*a0), atol=1e-14)
        np.testing.assert_allclose(vee(R[0].T @ (Rp[0] - Rm[0]) / (2 * h)), w[0], atol=1e-7)
        np.testing.assert_allclose((wp[0] - wm[0]) / (2 * h), wd[0], atol=1e-6)


def _moving_attitude_task(point):
    pts = (
        WaypointSpec(np.array([0.0, 0.0, -1.0]), np.radians([0, 0, 0]), 0.0),
        WaypointSpec(np.array([0.8, -0.4, -1.3]), np.radians([50, 12, -8]), 2.0),
        WaypointSpec(np.array([-0.3, 0.6, -1.1]), np.radians([-30, -6, 10]), 2.5),
    )
    return _task(WaypointsSpec(pts), point=point)


@pytest.mark.parametrize("point", ["com", "tool-tip"])
def test_required_wrench_matches_newton_euler_by_finite_differences(point):
    """Independent check: force = mbar R^T (x_c_ddot - g e3), torque = R^T d/dt(R Jbar omega) by FD."""
    p = replace(S3Q, tool_tip=np.array([0.3, 0.2, 0.15]))  # a tool tip off every axis
    tk = _moving_attitude_task(point)
    h = 1e-4
    t = np.linspace(0.05, 4.45, 41)
    t = t[np.abs(t - 2.0) > 3 * h]
    W, Wp, Wm = (required_wrench(p, tk, t + s) for s in (0.0, h, -h))
    Wpp, Wmm = required_wrench(p, tk, t + 2 * h), required_wrench(p, tk, t - 2 * h)
    # CoM acceleration from positions only (5-point stencil), in F_W
    a_c = (-Wpp.x_c + 16 * Wp.x_c - 30 * W.x_c + 16 * Wm.x_c - Wmm.x_c) / (12 * h**2)
    f = p.mbar * np.einsum("mji,mj->mi", W.R, a_c - p.gravity * E3)
    np.testing.assert_allclose(W.U[:, :3], f, atol=2e-5 * p.mbar * 10)
    # tool-tip mapping (18): x_e = x_c + R d_e follows the task's path
    np.testing.assert_allclose(
        W.x_c + W.R @ p.d_e if point == "tool-tip" else W.x_c, tk.kinematics(t).position, atol=1e-12
    )
    # torque: rate of change of angular momentum about the CoM, world frame, by FD
    Hw = lambda w: np.einsum("mij,jk,mk->mi", w.R, p.Jbar, w.xi[:, 3:])  # noqa: E731
    tau = np.einsum("mji,mj->mi", W.R, (Hw(Wp) - Hw(Wm)) / (2 * h))
    np.testing.assert_allclose(W.U[:, 3:], tau, atol=1e-6)


def test_uniform_time_scaling_scales_the_dynamic_part_by_one_over_alpha_squared():
    tk = _moving_attitude_task("tool-tip")
    p = replace(S3Q, tool_tip=np.array([0.3, 0.2, 0.15]))
    t = np.linspace(0.0, tk.duration, 33)
    W = required_wrench(p, tk, t)
    for alpha in (0.5, 1.7, 3.0):
        Wa = required_wrench(p, tk.retimed(alpha), alpha * t)
        np.testing.assert_allclose(Wa.U_static, W.U_static, atol=1e-12)
        np.testing.assert_allclose(Wa.U, W.U_static + W.U_dyn / alpha**2, atol=1e-9)


def test_external_wrench_enters_with_minus_sign_and_moves_to_the_com():
    f_w = np.array([3.0, -1.0, 2.0])
    ext = ExternalWrenchSpec(f_w, np.zeros(3), "world", "tool-tip")
    tk = _task(HoverSpec(np.zeros(3), 1.0), point="tool-tip", ypr=(45, 0, 0), pointing=True, ext=ext)
    W = required_wrench(S2Q, tk, np.array([0.0, 0.5]))
    R = rot_from_ypr(math.radians(45), 0, 0)
    f_o = R.T @ f_w
    expect = S2Q.G(R) - np.concatenate([f_o, np.cross(S2Q.d_e, f_o)])
    np.testing.assert_allclose(W.U, np.tile(expect, (2, 1)), atol=1e-12)


def test_rank5_design_rejects_roll_and_rank6_rejects_pointing():
    with pytest.raises(TaskError, match="roll about its bar is not controllable"):
        required_wrench(S2Q, _task(HoverSpec(np.zeros(3), 1.0), ypr=(0, 0, 10)), np.array([0.0]))
    with pytest.raises(TaskError, match="fully actuated"):
        required_wrench(S3Q, _task(HoverSpec(np.zeros(3), 1.0), ypr=(10, 0, 0), pointing=True), np.array([0.0]))
    with pytest.raises(TaskError, match="no tool_tip"):
        required_wrench(S3Q, _task(HoverSpec(np.zeros(3), 1.0), point="tool-tip"), np.array([0.0]))


def test_pointing_puts_the_bar_along_the_asked_direction():
    col = load_design("collinear-3q").platform  # bar along E^o: pointing needs the alignment rotation
    yaw, pitch = math.radians(30), math.radians(-10)
    tk = _task(HoverSpec(np.zeros(3), 1.0), ypr=(30, -10, 0), pointing=True)
    W = required_wrench(col, tk, np.array([0.0]))
    bar = (col.d[-1] - col.d[0]) / np.linalg.norm(col.d[-1] - col.d[0])
    expect = np.array([math.cos(pitch) * math.cos(yaw), math.cos(pitch) * math.sin(yaw), -math.sin(pitch)])
    np.testing.assert_allclose(W.R[0] @ bar, expect, atol=1e-12)
