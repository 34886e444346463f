"""The MuJoCo plant (``plants.mujoco_plant``): reduced model (4), hover, joint stops, lag, attitude loop."""

from __future__ import annotations

import dataclasses
import subprocess
import sys

import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.errors import ArgumentError
from smqtool.geometry.so3 import exp_so3, rot_from_ypr, vee
from smqtool.io.loader import load_design
from smqtool.simulation.kernels.mujoco_controls import attitude_controls
from smqtool.simulation.plants.mjcf import cone_polygon

mujoco = pytest.importorskip("mujoco")

from smqtool.simulation.plants.mujoco_plant import FrameState, MujocoPlant  # noqa: E402

E3 = np.array([0.0, 0.0, 1.0])


def _platform(name):
    """A bundled design; ``s3q-offcentre`` is s3q-tilted with the quadrotors moved off the frame's CoM.

    Every bundled design has its system CoM at the frame's CoM (x_c = 0); the shifted one
    (x_c = (0.078, -0.055, 0.062) m) exercises the lever arm between them.
    """
    if name != "s3q-offcentre":
        return load_design(name).platform
    p = load_design("s3q-tilted").platform
    shift = np.array([0.1, -0.07, 0.08])
    quads = tuple(dataclasses.replace(q, position=q.position + shift) for q in p.quadrotors)
    return dataclasses.replace(p, name="s3q-offcentre", quadrotors=quads)


def _random_admissible(p, rng, frac=0.9):
    """Thrust vectors inside every joint's polygon (tilt <= frac * tilt_min) and bound, shape (n, 3), F_O [N]."""
    L = np.zeros((p.n, 3))
    for i, q in enumerate(p.quadrotors):
        tmin = cone_polygon(q.joint_range).tilt_min
        axis = np.cross(q.joint_axis, rng.normal(size=3))
        axis /= np.linalg.norm(axis)
        b = exp_so3(axis * frac * tmin * rng.uniform()) @ q.joint_axis
        L[i] = rng.uniform(0.2, 1.0) * q.max_thrust * b
    return L


@pytest.mark.parametrize("name", ["s3q-prototype", "s2q-prototype", "s3q-tilted", "s6q-hexagon", "s3q-offcentre"])
def test_frame_acceleration_equals_reduced_model(name):
    """Ideal joints at the CoMs: MuJoCo's frame accelerations = Eq. (4), M xi_dot + C xi + G = U + F_e, U = -B Lambda.

    Random admissible Lambda, frame attitude/velocity, quadrotor yaw, hinge rates, attitude torques
    and external wrench (F_W at x_c); tolerance 1e-9 (m/s^2, rad/s^2).
    """
    p = _platform(name)
    assert (name == "s3q-offcentre") == (np.linalg.norm(p.x_c) > 0.05)
    plant = MujocoPlant(p)
    m, d = plant.model, plant.data
    rng = np.random.default_rng(11)
    Jinv = np.linalg.inv(p.Jbar)
    for _ in range(10):
        L = _random_admissible(p, rng)
        R = exp_so3(rng.normal(size=3))
        v, w = rng.normal(size=3), rng.normal(size=3)
        plant.reset(FrameState(rng.normal(size=3), R, v, w), L, yaw=rng.uniform(-3, 3, size=p.n))
        hinge_dofs = np.arange(6, m.nv)
        d.qvel[hinge_dofs] = rng.normal(size=hinge_dofs.size)  # quadrotors spinning relative to the frame
        f_w, t_w = rng.normal(size=3), rng.normal(size=3)
        mujoco.mj_forward(m, d)
        plant._L[:] = L
        plant._wrench[:] = np.concatenate([f_w, t_w])
        attitude_controls(d.xmat, d.cvel, d.ctrl, d.xfrc_applied, plant._ids, plant._frame, plant._L,
                          plant._lam_bar, plant._J, plant._gains, plant._wrench, plant._x_c)  # fmt: skip
        mujoco.mj_forward(m, d)
        assert np.any(np.abs(d.ctrl[plant._ids[:, 2:]]) > 1e-3)  # the attitude torques are really on
        # MuJoCo: free joint qacc = [world acceleration of the frame origin; body angular acceleration]
        a0, wdot = d.qacc[0:3], d.qacc[3:6]
        x_c = p.x_c
        a_c = a0 + R @ (np.cross(wdot, x_c) + np.cross(w, np.cross(w, x_c)))  # world acc of the system CoM
        # reduced model, Eq. (4), F_O at x_c:
        #   R^T a_c = (u_f + f_e) / mbar + g R^T e3   and   Jbar w_dot + w x Jbar w = u_tau + t_e
        U = -p.B @ L.reshape(-1)
        fe, te = R.T @ f_w, R.T @ t_w
        np.testing.assert_allclose(R.T @ a_c, (U[:3] + fe) / p.mbar + p.gravity * R.T @ E3, atol=1e-9)
        np.testing.assert_allclose(wdot, Jinv @ (U[3:] + te - np.cross(w, p.Jbar @ w)), atol=1e-9)


@pytest.mark.parametrize("name", ["s3q-prototype", "s2q-prototype", "s6q-hexagon", "s3q-tilted", "s3q-offcentre"])
def test_hover_holds_level_with_the_attitude_loops(name):
    """Plant started and stepped (100 Hz control) with the hover allocation: level to 1e-6 rad, put to 1e-6 m, 5 s."""
    p = _platform(name)
    plant = MujocoPlant(p, thrust_lag=0.02)
    hov = allocate(p, p.G())
    worst = 0.0
    for _ in range(500):
        s = plant.step(hov.Lambda, dt=0.01)
        worst = max(worst, float(np.linalg.norm(vee(s.frame.R))))
    assert s.t == pytest.approx(5.0)
    assert worst < 1e-6
    assert np.linalg.norm(s.frame.x) < 1e-6  # the system CoM stays at the origin it started at
    assert not s.on_stop.any()
    np.testing.assert_allclose(s.thrust_vectors, hov.Lambda, atol=1e-6)


def _tilt_from_bodies(plant, p):
    """Angle between each thrust axis R_i e3 and its joint axis R_o p_i, from MuJoCo's body attitudes [rad]."""
    d = plant.data
    mujoco.mj_kinematics(plant.model, d)
    Ro = d.xmat[plant._frame].reshape(3, 3)
    b = d.xmat[plant._ids[:, 0]].reshape(-1, 3, 3)[:, :, 2]
    return np.arccos(np.clip(np.sum(b * (p.p @ Ro.T), axis=1), -1.0, 1.0))


@pytest.mark.parametrize("yaw_deg", [0.0, 45.0, 120.0, 250.0])
@pytest.mark.parametrize(("bandwidth", "solref"), [(20.0, 0.005), (40.0, 0.003)])
def test_cone_holds_when_commanded_beyond_it(yaw_deg, bandwidth, solref):
    """Commands 8 deg beyond the 32 deg cone in 16 directions (fixed frame, s3q, quadrotor yaw as given).

    Tilt = angle between the thrust axis R_i e3 and the joint axis R_o p_i, from the body attitudes
    (not from the hinge angles), checked at every 1 ms MuJoCo step for 0.4 s: it never exceeds
    phi + 0.5 deg. Then the quadrotor rests on its stop within the polygon's tilt error, and the stop
    torque balances the attitude loop's torque. The overshoot grows with the impact rate: with the
    default 40 rad/s loop and solref 0.005 s it reaches 0.61 deg (docs/mujoco.md), hence the pairs here
    (20 rad/s: the issue-11 probe's loop, default solref; 40 rad/s: a stiffer stop).
    """
    p = load_design("s3q-prototype").platform
    plant = MujocoPlant(p, fixed_frame=True, bandwidth=bandwidth, solref_stop=solref)
    phi = p.quadrotors[0].joint_range
    poly = cone_polygon(phi)
    hov = allocate(p, p.G()).Lambda
    for k in range(16):
        a = 2 * np.pi * k / 16 + 0.1 * np.arange(p.n)  # a slightly different direction per quadrotor
        L = np.zeros((p.n, 3))
        for i in range(p.n):
            axis = np.array([np.cos(a[i]), np.sin(a[i]), 0.0])
            L[i] = 6.0 * exp_so3(axis * (phi + np.radians(8.0))) @ E3
        plant.reset(Lambda=hov, yaw=np.radians(yaw_deg))
        worst = np.zeros(p.n)
        for _ in range(400):
            s = plant.step(L)
            worst = np.maximum(worst, _tilt_from_bodies(plant, p))
        assert worst.max() <= phi + np.radians(0.5), np.degrees(worst - phi)
        tilt = _tilt_from_bodies(plant, p)
        assert np.all(tilt >= poly.tilt_min - np.radians(0.05)) and s.on_stop.all()
        np.testing.assert_allclose(s.tilt, tilt, atol=1e-9)
        # nearly at rest on the stop: stop torque ~ -attitude-loop torque (some still slide slowly along an edge)
        tau_att = _attitude_torque_world(plant)
        np.testing.assert_allclose(s.stop_torque, -tau_att, atol=0.06 * np.abs(tau_att).max())


def _attitude_torque_world(plant):
    d = plant.data
    Ri = d.xmat[plant._ids[:, 0]].reshape(-1, 3, 3)
    return np.einsum("nij,nj->ni", Ri, d.ctrl[plant._ids[:, 2:]])


def test_stop_torque_balances_the_attitude_loop_at_rest():
    """Fixed level frame, 3 s on the stop: stop torque = -attitude torque (the thrust passes through the joint),
    and equals the torque rebuilt from MuJoCo's qfrc_constraint on the hinge dofs."""
    p = load_design("s3q-prototype").platform
    plant = MujocoPlant(p, fixed_frame=True)
    phi = p.quadrotors[0].joint_range
    L = np.array([6.0 * exp_so3(np.array([np.cos(a), np.sin(a), 0.0]) * (phi + 0.15)) @ E3 for a in (0.0, 0.1, 0.2)])
    plant.reset(Lambda=allocate(p, p.G()).Lambda, yaw=np.radians(45.0))
    s = plant.step(L, dt=3.0)
    tau_att = _attitude_torque_world(plant)
    assert s.on_stop.all() and np.abs(tau_att).max() > 0.1
    np.testing.assert_allclose(s.stop_torque, -tau_att, atol=1e-3)
    d = plant.data
    for i in range(p.n):
        A = d.xaxis[plant._hinge_j[i]]
        Q = d.qfrc_constraint[plant.model.jnt_dofadr[plant._hinge_j[i]]]
        np.testing.assert_allclose(s.stop_torque[i], np.linalg.solve(A, Q), atol=1e-9)


def _reference_controls(plant, p):
    """Numpy transcription of the attitude loop (Eq. (46) + geometric PD), per quadrotor: (thrust, tau body)."""
    d = plant.data
    Ro = d.xmat[plant._frame].reshape(3, 3)
    wn, z = plant._gains
    out = []
    for i in range(p.n):
        b_id = plant._ids[i, 0]
        Ri = d.xmat[b_id].reshape(3, 3)
        w = Ri.T @ d.cvel[b_id, :3]
        Li = plant._L[i]
        yaw = np.arctan2(Ri[1, 0], Ri[0, 0])
        Rz = rot_from_ypr(yaw, 0.0, 0.0)
        lh = Rz.T @ Ro @ Li / np.linalg.norm(Li)
        Rc = rot_from_ypr(yaw, np.arctan2(lh[0], lh[2]), -np.arcsin(lh[1]))
        eR = 0.5 * vee(Rc.T @ Ri - Ri.T @ Rc)
        J = p.quadrotors[i].inertia
        tau = -(wn**2) * J @ eR - 2 * z * wn * J @ w + np.cross(w, J @ w)
        out.append((min(np.linalg.norm(Li), p.max_thrust[i]), tau))
    return out


def test_compiled_attitude_loop_matches_numpy_reference():
    p = load_design("s6q-hexagon").platform
    plant = MujocoPlant(p)
    rng = np.random.default_rng(5)
    for _ in range(5):
        plant.reset(FrameState(np.zeros(3), exp_so3(0.3 * rng.normal(size=3)), np.zeros(3), rng.normal(size=3)),
                    _random_admissible(p, rng), yaw=rng.uniform(-3, 3, p.n))  # fmt: skip
        plant.data.qvel[6:] = rng.normal(size=plant.model.nv - 6)
        mujoco.mj_forward(plant.model, plant.data)
        plant._L[:] = _random_admissible(p, rng) * 1.5
        d = plant.data
        attitude_controls(d.xmat, d.cvel, d.ctrl, d.xfrc_applied, plant._ids, plant._frame, plant._L,
                          plant._lam_bar, plant._J, plant._gains, plant._wrench, plant._x_c)  # fmt: skip
        for i, (lam, tau) in enumerate(_reference_controls(plant, p)):
            assert d.ctrl[plant._ids[i, 1]] == pytest.approx(lam, abs=1e-12)
            np.testing.assert_allclose(d.ctrl[plant._ids[i, 2:]], tau, atol=1e-10)


def test_thrust_lag_is_exact_first_order():
    """filterexact: after k steps the thrust is lam1 + (lam0 - lam1) exp(-k h / tau), to 1e-12 N."""
    p = load_design("s3q-prototype").platform
    tau = 0.03
    plant = MujocoPlant(p, thrust_lag=tau, fixed_frame=True)
    hov = allocate(p, p.G()).Lambda
    lam0 = np.linalg.norm(hov, axis=1)
    s = plant.step(1.5 * hov, dt=0.05)
    h = plant.timestep
    k = round(0.05 / h)
    act = plant.data.act[plant._act_of_thrust]
    np.testing.assert_allclose(act, 1.5 * lam0 + (lam0 - 1.5 * lam0) * np.exp(-k * h / tau), atol=1e-12)
    # the reported thrust is the force of the last step (one step behind the lag state)
    np.testing.assert_allclose(np.linalg.norm(s.thrust_vectors, axis=1),
                               1.5 * lam0 - 0.5 * lam0 * np.exp(-(k - 1) * h / tau), atol=1e-12)  # fmt: skip


def test_reset_state_round_trip():
    p = _platform("s3q-offcentre")
    plant = MujocoPlant(p)
    rng = np.random.default_rng(2)
    fs = FrameState(rng.normal(size=3), exp_so3(rng.normal(size=3)), rng.normal(size=3), rng.normal(size=3))
    plant.reset(fs, _random_admissible(p, rng))
    s = plant.state()
    for a, b in ((s.frame.x, fs.x), (s.frame.R, fs.R), (s.frame.v, fs.v), (s.frame.w, fs.w)):
        np.testing.assert_allclose(a, b, atol=1e-12)


def test_bad_arguments():
    p = load_design("s3q-prototype").platform
    plant = MujocoPlant(p)
    hov = allocate(p, p.G()).Lambda
    with pytest.raises(ArgumentError, match="dt"):
        plant.step(hov, dt=0.0015)
    with pytest.raises(ArgumentError, match="Lambda"):
        plant.step(hov[:2])
    with pytest.raises(ArgumentError, match="wrench"):
        plant.step(hov, wrench=np.zeros(3))
    with pytest.raises(ArgumentError, match="Lambda"):
        plant.reset(Lambda=np.zeros((p.n, 3)))
    with pytest.raises(ArgumentError, match="outside its joint cone"):
        plant.reset(Lambda=hov + np.array([10.0, 0.0, 0.0]))  # 53 deg off the axis


def test_without_mujoco_one_line_error_and_xml_still_works():
    """``mujoco`` unimportable: the MJCF text is still produced; a plant raises ArgumentError('--plant')."""
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "from smqtool.io.loader import load_design\n"
        "from smqtool.simulation.plants.mjcf import platform_to_mjcf\n"
        "from smqtool.simulation.plants.mujoco_plant import MujocoPlant\n"
        "from smqtool.errors import ArgumentError\n"
        "p = load_design('s3q-prototype').platform\n"
        "assert platform_to_mjcf(p).startswith('<?xml')\n"
        "try:\n    MujocoPlant(p)\nexcept ArgumentError as e:\n    print(e)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == (
        'option --plant: mujoco needs the mujoco package: pip install "smqtool[mujoco]" '
        '(from a source tree: pip install ".[mujoco]"; or pip install mujoco)'
    )


def test_stop_torque_reaches_the_free_frame():
    """Free frame, all quadrotors pushed 8 deg beyond their cones: Eq. (4) holds only with the stops' reaction.

    At the same instant (``mj_forward``): ``Jbar w_dot + w x Jbar w = u_tau - sum_i tau_stop,i`` (F_O) to 1e-9,
    with u_tau from the actual thrust vectors; without the stop torques the residual is large.
    """
    p = load_design("s3q-prototype").platform
    plant = MujocoPlant(p)
    phi = p.quadrotors[0].joint_range
    L = np.tile(6.0 * exp_so3(np.array([1.0, 0.0, 0.0]) * (phi + np.radians(8.0))) @ E3, (p.n, 1))
    plant.step(L, dt=0.1)
    m, d = plant.model, plant.data
    mujoco.mj_forward(m, d)
    Ro = d.xmat[plant._frame].reshape(3, 3).copy()
    on, tau_stop = plant.stop_torques(Ro)
    assert on.all() and np.abs(tau_stop).max() > 0.05
    w, wdot = d.qvel[3:6], d.qacc[3:6]
    Ri = d.xmat[plant._ids[:, 0]].reshape(-1, 3, 3)
    Lam = d.actuator_force[plant._ids[:, 1]][:, None] * (Ri[:, :, 2] @ Ro)  # actual thrust vectors, F_O
    u_tau = (-p.B @ Lam.reshape(-1))[3:]
    lhs = p.Jbar @ wdot + np.cross(w, p.Jbar @ w)
    np.testing.assert_allclose(lhs, u_tau - tau_stop.sum(axis=0), atol=1e-9)
    assert np.abs(lhs - u_tau).max() > 0.05
