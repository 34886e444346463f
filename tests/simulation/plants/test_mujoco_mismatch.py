"""Mass/inertia mismatch in the MuJoCo model (``plants.mjcf_masses``) and the design file's joint fields."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest
import yaml

from smqtool.errors import ArgumentError, DesignError
from smqtool.geometry.so3 import exp_so3
from smqtool.io.loader import load_design, parse_design
from smqtool.simulation import simulate
from smqtool.simulation.plants.mjcf import mjcf_names, neutral_rotation, platform_to_mjcf
from smqtool.simulation.plants.mjcf_masses import point_mass_inertia, scaled_bodies
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import load_task

mujoco = pytest.importorskip("mujoco")

from smqtool.simulation.kernels.mujoco_controls import attitude_controls  # noqa: E402
from smqtool.simulation.plants.mujoco_plant import FrameState, MujocoPlant  # noqa: E402

E3 = np.array([0.0, 0.0, 1.0])
SCALES = [(1.05, 1.2), (0.9, 0.8), (1.3, 1.0), (0.8, 1.1)]


def _offcentre():
    """s3q-tilted with the quadrotors moved off the frame's CoM (x_c != 0, a non-diagonal Jbar)."""
    p = load_design("s3q-tilted").platform
    quads = tuple(dataclasses.replace(q, position=q.position + np.array([0.1, -0.07, 0.08])) for q in p.quadrotors)
    return dataclasses.replace(p, name="s3q-offcentre", quadrotors=quads)


def _platform(name):
    return _offcentre() if name == "s3q-offcentre" else load_design(name).platform


def test_point_mass_part_of_jbar():
    """Jbar = J_o + P (Eq. (4)), P from the parallel-axis theorem body by body."""
    for p in (load_design("s6q-hexagon").platform, _offcentre()):
        P = p.frame.mass * (p.x_c @ p.x_c * np.eye(3) - np.outer(p.x_c, p.x_c))
        for q in p.quadrotors:
            r = q.position - p.x_c
            P = P + q.mass * (r @ r * np.eye(3) - np.outer(r, r))
        np.testing.assert_allclose(point_mass_inertia(p), P, atol=1e-14)
        np.testing.assert_allclose(p.frame.inertia + P, p.Jbar, atol=1e-14)


@pytest.mark.parametrize("name", ["s3q-prototype", "s3q-offcentre"])
@pytest.mark.parametrize("ms, js", SCALES)
def test_model_mass_properties_are_the_rigid_plants_true_ones(name, ms, js):
    """MuJoCo's total mass, CoM and composite inertia give m_true = ms mbar and J_true = js Jbar about x_c."""
    p = _platform(name)
    m = mujoco.MjModel.from_xml_string(platform_to_mjcf(p, mass_scale=ms, inertia_scale=js))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    frame = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "frame")
    assert m.body_subtreemass[frame] == pytest.approx(ms * p.mbar, rel=1e-12)
    np.testing.assert_allclose(d.subtree_com[frame], p.x_c, atol=1e-12)
    # composite inertia about the frame origin (mass matrix, zero hinge angles), moved to x_c, minus the J_i
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)
    J_own = sum(neutral_rotation(q.joint_axis) @ q.inertia @ neutral_rotation(q.joint_axis).T for q in p.quadrotors)
    c = p.x_c
    J_about_xc = M[3:6, 3:6] - J_own - ms * p.mbar * (c @ c * np.eye(3) - np.outer(c, c))
    np.testing.assert_allclose(J_about_xc, js * p.Jbar, atol=1e-12)
    # the quadrotors' own inertias are the design's
    for q, qn in zip(p.quadrotors, mjcf_names(p), strict=True):
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, qn)
        np.testing.assert_allclose(np.sort(m.body_inertia[b]), np.sort(np.linalg.eigvalsh(q.inertia)), rtol=1e-12)
        assert m.body_mass[b] == pytest.approx(min(ms, js) * q.mass, rel=1e-14)
    # the extra mass (ms > js) sits at x_c, welded to the frame
    ballast = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "frame_ballast")
    assert (ballast >= 0) == (ms > js)
    if ballast >= 0:
        np.testing.assert_allclose(m.body_pos[ballast], p.x_c, atol=1e-15)
        assert m.body_mass[ballast] == pytest.approx((ms - js) * p.mbar, rel=1e-12)


@pytest.mark.parametrize("name", ["s3q-prototype", "s3q-offcentre"])
@pytest.mark.parametrize("ms, js", [(1.05, 1.2), (1.3, 0.9)])
def test_frame_accelerations_follow_eq4_with_the_true_mass_and_inertia(name, ms, js):
    """Ideal joints, random admissible thrusts and states: MuJoCo = Eq. (4) with m_true, J_true to 1e-9."""
    p = _platform(name)
    plant = MujocoPlant(p, mass_scale=ms, inertia_scale=js)
    m, d = plant.model, plant.data
    rng = np.random.default_rng(5)
    m_true, J_true = ms * p.mbar, js * p.Jbar
    for _ in range(5):
        L = np.zeros((p.n, 3))
        for i, q in enumerate(p.quadrotors):
            axis = np.cross(q.joint_axis, rng.normal(size=3))
            L[i] = rng.uniform(0.3, 0.9) * q.max_thrust * exp_so3(axis / np.linalg.norm(axis) * 0.4) @ q.joint_axis
        R, v, w = exp_so3(rng.normal(size=3)), rng.normal(size=3), rng.normal(size=3)
        plant.reset(FrameState(rng.normal(size=3), R, v, w), L)
        d.qvel[6:] = rng.normal(size=m.nv - 6)
        mujoco.mj_forward(m, d)
        plant._L[:] = L
        attitude_controls(d.xmat, d.cvel, d.ctrl, d.xfrc_applied, plant._ids, plant._frame, plant._L,
                          plant._lam_bar, plant._J, plant._gains, plant._wrench, plant._x_c)  # fmt: skip
        mujoco.mj_forward(m, d)
        a0, wdot = d.qacc[0:3], d.qacc[3:6]
        c = p.x_c
        a_c = a0 + R @ (np.cross(wdot, c) + np.cross(w, np.cross(w, c)))
        U = -p.B @ L.reshape(-1)
        np.testing.assert_allclose(R.T @ a_c, U[:3] / m_true + p.gravity * R.T @ E3, atol=1e-9)
        np.testing.assert_allclose(wdot, np.linalg.solve(J_true, U[3:] - np.cross(w, J_true @ w)), atol=1e-9)
        # and it is not the design's model
        assert np.abs(wdot - np.linalg.solve(p.Jbar, U[3:] - np.cross(w, p.Jbar @ w))).max() > 1e-3


def test_unit_scales_keep_the_design_and_bad_scales_are_refused():
    p = load_design("s3q-prototype").platform
    b = scaled_bodies(p)
    assert b.frame_mass == p.frame.mass and np.array_equal(b.frame_inertia, p.frame.inertia)
    assert platform_to_mjcf(p, mass_scale=1.0, inertia_scale=1.0) == platform_to_mjcf(p)
    # far apart: still a physical frame inertia (J_o' = s_J J_o + (s_J - a) P, both weights >= 0)
    for ms, js in ((1.5, 0.3), (0.5, 3.0)):
        bm = scaled_bodies(p, ms, js)
        ev = np.linalg.eigvalsh(bm.frame_inertia)
        assert ev[0] > 0 and ev[0] + ev[1] >= ev[2] * (1 - 1e-12)
    for kw in ({"mass_scale": 0.0}, {"inertia_scale": float("nan")}):
        with pytest.raises(ArgumentError):
            platform_to_mjcf(p, **kw)


_DESIGN = """
name: joints
frame: {mass: 0.5, inertia: [0.04, 0.04, 0.08]}
defaults: {mass: 0.6, inertia: [0.003, 0.003, 0.006], joint_axis: [0, 0, 1], joint_range_deg: 32, max_thrust: 12,
           joint_offset: -0.02, joint_friction: 0.01}
quadrotors:
  - {position: [0.5, 0, 0], joint_offset: 0.03}
  - {position: [-0.25, 0.43, 0]}
  - {position: [-0.25, -0.43, 0], joint_friction: 0}
"""


def test_design_file_joint_fields_reach_the_model():
    """``joint_offset`` / ``joint_friction`` (per quadrotor or in defaults) are the model's unless overridden."""
    p = parse_design(yaml.safe_load(_DESIGN), "joints.yaml").platform
    assert [q.joint_offset for q in p.quadrotors] == [0.03, -0.02, -0.02]
    assert [q.joint_friction for q in p.quadrotors] == [0.01, 0.01, 0.0]
    m = mujoco.MjModel.from_xml_string(platform_to_mjcf(p))
    for i, qn in enumerate(mjcf_names(p)):
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, qn)
        np.testing.assert_allclose(m.body_ipos[b], [0.0, 0.0, p.quadrotors[i].joint_offset], atol=1e-15)
        j = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_JOINT, f"{qn}_tilt_x")
        assert m.dof_frictionloss[m.jnt_dofadr[j]] == p.quadrotors[i].joint_friction
    m0 = mujoco.MjModel.from_xml_string(platform_to_mjcf(p, joint_offset=0.0, joint_friction=0.0))
    assert np.all(m0.body_ipos[1:, 2] == 0.0) and np.all(m0.dof_frictionloss == 0.0)
    # the bundled designs have ideal joints
    assert all(
        q.joint_offset == 0.0 and q.joint_friction == 0.0 for q in load_design("s3q-prototype").platform.quadrotors
    )
    for bad, field in (("joint_offset: 2", "defaults.joint_offset"), ("joint_friction: -1", "defaults.joint_friction")):
        doc = yaml.safe_load(_DESIGN.replace("joint_offset: -0.02, joint_friction: 0.01", bad))
        with pytest.raises(DesignError, match=field.replace(".", r"\.")):
            parse_design(doc, "joints.yaml")


def test_closed_loop_mismatch_follows_the_rigid_plant():
    """Rigid-plant assumptions (no lag, fast loops) with 5 % mass and 20 % inertia error: 10 s of the S3Q rectangle.

    The mujoco plant follows the rigid plant run with the same mismatch to 1 mm and 0.05 deg; the mismatch
    itself moves the rigid plant's track by more than 5 mm, so a plant ignoring it would fail.
    """
    p = load_design("s3q-prototype").platform
    task = load_task("s3q-rectangle")
    ideal = ScenarioSpec(duration=10.0, thrust_lag=0.0, low_level_bandwidth=200.0)
    sc = dataclasses.replace(ideal, mass_scale=1.05, inertia_scale=1.2)
    a = simulate(p, task, sc, plant="rigid")
    b = simulate(p, task, sc, plant="mujoco")
    a0 = simulate(p, task, ideal, plant="rigid")
    assert a.metrics.completed and b.metrics.completed
    assert np.abs(a.series.x - b.series.x).max() <= 1e-3
    assert np.degrees(np.abs(a.series.e_att - b.series.e_att).max()) <= 0.05
    assert np.abs(a.series.x - a0.series.x).max() > 5e-3
