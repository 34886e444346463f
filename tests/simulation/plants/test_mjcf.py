"""MJCF export (smqtool.simulation.plants.mjcf): the file loads in MuJoCo, its conventions, the cone polygon."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smqtool.allocation import allocate
from smqtool.errors import ArgumentError
from smqtool.io.loader import load_design
from smqtool.simulation.plants.mjcf import (
    cone_polygon,
    export_mjcf,
    hinge_angles,
    mjcf_names,
    neutral_rotation,
    platform_to_mjcf,
)

mujoco = pytest.importorskip("mujoco")

HOVER_DESIGNS = ("s3q-prototype", "s2q-prototype", "s6q-hexagon", "s3q-tilted")


def _rotation_angle(R: np.ndarray) -> float:
    return float(np.arccos(np.clip((np.trace(R) - 1.0) / 2.0, -1.0, 1.0)))


@pytest.mark.parametrize("name", HOVER_DESIGNS)
def test_exported_file_hovers_level_with_constant_hover_controls(name, tmp_path):
    """Plain MuJoCo, no smqtool in the loop: keyframe 'hover' + constant controls hold level to 1e-6 rad over 5 s."""
    p = load_design(name).platform
    path = export_mjcf(p, tmp_path / f"{name}.xml")
    m = mujoco.MjModel.from_xml_path(str(path))
    d = mujoco.MjData(m)
    mujoco.mj_resetDataKeyframe(m, d, mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_KEY, "hover"))
    # the keyframe's thrusts are the min-norm hover allocation, recomputed here
    hov = allocate(p, p.G())
    assert hov.feasible
    thrust_ids = [mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_ACTUATOR, f"{q}_thrust") for q in mjcf_names(p)]
    np.testing.assert_allclose(d.ctrl[thrust_ids], np.linalg.norm(hov.Lambda, axis=1), atol=1e-9)
    frame = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "frame")
    worst = 0.0
    for _ in range(5000):  # 5 s at 1 kHz
        mujoco.mj_step(m, d)
        worst = max(worst, _rotation_angle(d.xmat[frame].reshape(3, 3)))
    assert worst < 1e-6
    assert np.linalg.norm(d.qpos[:3]) < 1e-6  # and stays put [m]


def test_mass_properties_match_the_platform():
    """Total mass mbar and system CoM x_c (Eq. (4)); locked inertia Jbar = MuJoCo's composite inertia minus the J_i."""
    p = load_design("s3q-tilted").platform
    m = mujoco.MjModel.from_xml_string(platform_to_mjcf(p))
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    frame = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, "frame")
    assert m.body_subtreemass[frame] == pytest.approx(p.mbar, rel=1e-12)
    np.testing.assert_allclose(d.subtree_com[frame], p.x_c, atol=1e-12)
    # angular block of the mass matrix at zero hinge angles: frame dofs 3..5 (body frame = F_O here)
    M = np.zeros((m.nv, m.nv))
    mujoco.mj_fullM(m, d, M)  # MuJoCo >= 3.3 signature (m, d, dst)
    # about the frame origin; move Jbar (about x_c) there and add the quadrotors' own inertias (in F_O)
    J_own = sum(neutral_rotation(q.joint_axis) @ q.inertia @ neutral_rotation(q.joint_axis).T for q in p.quadrotors)
    c = p.x_c
    J_origin = p.Jbar + p.mbar * (c @ c * np.eye(3) - np.outer(c, c)) + J_own
    np.testing.assert_allclose(M[3:6, 3:6], J_origin, atol=1e-12)


def test_hinge_convention_and_inverse():
    """MuJoCo's thrust axis (body z) = R_n (sin q2, -sin q1 cos q2, cos q1 cos q2); hinge_angles inverts it."""
    p = load_design("s6q-hexagon").platform
    m = mujoco.MjModel.from_xml_string(platform_to_mjcf(p, fixed_frame=True))
    d = mujoco.MjData(m)
    rng = np.random.default_rng(3)
    names = mjcf_names(p)
    for _ in range(20):
        q = rng.uniform(-0.5, 0.5, size=(p.n, 3))
        d.qpos[:] = q.ravel()
        mujoco.mj_kinematics(m, d)
        for i, nm in enumerate(names):
            b = d.xmat[mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, nm)].reshape(3, 3)[:, 2]
            q1, q2 = q[i, 0], q[i, 1]
            Rn = neutral_rotation(p.quadrotors[i].joint_axis)
            expect = Rn @ np.array([np.sin(q2), -np.sin(q1) * np.cos(q2), np.cos(q1) * np.cos(q2)])
            np.testing.assert_allclose(b, expect, atol=1e-12)
            np.testing.assert_allclose(hinge_angles(Rn, 3.0 * b), (q1, q2), atol=1e-12)
            tilt = np.arccos(np.clip(b @ p.quadrotors[i].joint_axis, -1, 1))
            assert tilt == pytest.approx(np.arccos(np.cos(q1) * np.cos(q2)), abs=1e-7)


def test_neutral_rotation_is_the_smallest_rotation_to_p():
    rng = np.random.default_rng(0)
    for _ in range(50):
        p = rng.normal(size=3)
        p /= np.linalg.norm(p)
        R = neutral_rotation(p)
        np.testing.assert_allclose(R @ [0, 0, 1], p, atol=1e-12)
        np.testing.assert_allclose(R.T @ R, np.eye(3), atol=1e-12)
        # smallest rotation: its angle equals the angle between e3 and p
        assert _rotation_angle(R) == pytest.approx(np.arccos(p[2]), abs=1e-7)


@pytest.mark.parametrize("fit", ["inscribed", "circumscribed"])
@pytest.mark.parametrize("sides", [8, 16, 32])
def test_cone_polygon_against_the_exact_cone(fit, sides):
    """Sampled hinge angles: inscribed: inside the polygon => tilt <= phi; circumscribed: tilt <= phi => inside."""
    phi = math.radians(32.0)
    poly = cone_polygon(phi, sides, fit)
    rng = np.random.default_rng(sides)
    q = rng.uniform(-0.7, 0.7, size=(200_000, 2))
    inside = np.all(np.abs(q @ poly.normals.T) <= poly.limits, axis=1)
    tilt = np.arccos(np.cos(q[:, 0]) * np.cos(q[:, 1]))
    # the circle estimate; the exact region is a little longer along the diagonals, hence the 1.25 below
    err = phi * (1 - math.cos(math.pi / sides)) if fit == "inscribed" else phi * (1 / math.cos(math.pi / sides) - 1)
    if fit == "inscribed":
        assert tilt[inside].max() <= phi + 1e-12
        assert poly.tilt_max == pytest.approx(phi, abs=1e-9)
        assert 0 < phi - poly.tilt_min <= 1.25 * err
        assert tilt[~inside].min() >= poly.tilt_min - 1e-9
    else:
        assert np.all(inside[tilt <= phi])
        assert poly.tilt_min == pytest.approx(phi, abs=1e-9)
        assert 0 < poly.tilt_max - phi <= 1.25 * err
        assert tilt[inside].max() <= poly.tilt_max + 1e-9


def test_tendon_ranges_are_radians_and_options_reach_the_model():
    p = load_design("s3q-prototype").platform
    xml = platform_to_mjcf(p, thrust_lag=0.03, joint_friction=0.01, joint_offset=0.02, solref_stop=0.004, cone_sides=12)
    m = mujoco.MjModel.from_xml_string(xml)
    poly = cone_polygon(p.quadrotors[0].joint_range, 12)
    assert m.ntendon == 6 * p.n
    np.testing.assert_allclose(m.tendon_range[:6, 1], poly.limits, atol=1e-15)
    np.testing.assert_allclose(m.tendon_solref_lim[:, 0], 0.004)
    np.testing.assert_allclose(m.dof_frictionloss[6:], 0.01)
    thrust = [i for i in range(m.nu) if mujoco.mj_id2name(m, mujoco.mjtObj.mjOBJ_ACTUATOR, i).endswith("_thrust")]
    assert list(m.actuator_dyntype[thrust]) == [mujoco.mjtDyn.mjDYN_FILTEREXACT] * p.n
    np.testing.assert_allclose(m.actuator_dynprm[thrust, 0], 0.03)
    np.testing.assert_allclose(m.actuator_ctrlrange[thrust, 1], p.max_thrust)
    assert m.na == p.n and m.key_act[0] == pytest.approx(m.key_ctrl[0, thrust])  # lag state starts at hover
    # CoM 2 cm below the joint (joint above the CoM), along body +z
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    for i, nm in enumerate(mjcf_names(p)):
        b = mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_BODY, nm)
        np.testing.assert_allclose(d.xipos[b], p.x[i] + 0.02 * p.p[i], atol=1e-12)


def test_fixed_frame_has_no_free_joint():
    p = load_design("s2q-prototype").platform
    m = mujoco.MjModel.from_xml_string(platform_to_mjcf(p, fixed_frame=True))
    assert m.nq == 3 * p.n and m.nkey == 1


@pytest.mark.parametrize(
    ("kw", "name"),
    [
        ({"cone_sides": 6}, "cone_sides"),
        ({"cone_sides": 9}, "cone_sides"),
        ({"cone_fit": "best"}, "cone_fit"),
        ({"joint_friction": -1.0}, "joint_friction"),
        ({"thrust_lag": float("nan")}, "thrust_lag"),
        ({"solref_stop": 0.001}, "solref_stop"),
        ({"timestep": 0.0}, "timestep"),
        ({"joint_offset": 2.0}, "joint_offset"),
    ],
)
def test_bad_options_raise_argument_error(kw, name):
    p = load_design("s3q-prototype").platform
    with pytest.raises(ArgumentError) as err:
        platform_to_mjcf(p, **kw)
    assert err.value.name == name


def test_xml_is_deterministic():
    p = load_design("s3q-prototype").platform
    assert platform_to_mjcf(p) == platform_to_mjcf(p)
