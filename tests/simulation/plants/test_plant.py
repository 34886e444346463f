"""The plant interface (smqtool.simulation.plants.base) and the controllers' state/reference inputs."""

from __future__ import annotations

import subprocess
import sys

import numpy as np
import pytest

from smqtool.control.reference import sample_reference
from smqtool.control.s2q import S2QController
from smqtool.control.se3 import Gains, SE3Controller
from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError
from smqtool.geometry.so3 import exp_so3
from smqtool.io.loader import load_design
from smqtool.simulation import simulate
from smqtool.simulation.kernels.rigid import rigid_step
from smqtool.simulation.plants.base import QuadrotorsPlant, RigidPlant, substeps
from smqtool.simulation.plants.quadrotors import QuadrotorBank
from smqtool.simulation.scenario.spec import ScenarioSpec
from smqtool.trajectory.tasks.task import load_task

Z3 = np.zeros(3)


def _state(rng):
    return FrameState(rng.normal(size=3), exp_so3(rng.normal(size=3)), rng.normal(size=3), rng.normal(size=3))


def test_rigid_plant_steps_the_kernel_with_wrench_and_hook():
    """step(dt) = dt/h kernel steps; wrench asked at t + j h on the pre-step state; hook after each step."""
    rng = np.random.default_rng(3)
    p = load_design("s3q-prototype").platform
    J = p.Jbar * 1.1
    plant = RigidPlant(p, 1e-3, 1.2 * p.mbar, J)
    s0 = _state(rng)
    plant.reset(s0, np.zeros((p.n, 3)))
    Lam = rng.normal(size=(p.n, 3))
    asked, seen = [], []

    def wrench(t, s):
        asked.append((t, s))
        return np.concatenate([s.R.T @ np.array([1.0, -2.0, 0.5]), s.w * 0.1])

    plant.step(Lam, wrench, 4e-3, 2.0, seen.append)
    x, R, v, w = s0.x, s0.R, s0.v, s0.w
    U = -p.B @ Lam.reshape(-1)
    for j in range(4):
        assert asked[j][0] == pytest.approx(2.0 + j * 1e-3, abs=1e-15)
        np.testing.assert_array_equal(asked[j][1].R, R)
        Fe = np.concatenate([R.T @ np.array([1.0, -2.0, 0.5]), w * 0.1])
        x, R, v, w = rigid_step(x, R, v, w, 1e-3, 1.2 * p.mbar, J, np.linalg.inv(J), p.gravity, U, Z3,
                                Fe[:3].copy(), Fe[3:].copy(), Z3)  # fmt: skip
        np.testing.assert_allclose(seen[j].x, x, rtol=0, atol=1e-13)
    assert len(asked) == len(seen) == 4
    s = plant.state()
    np.testing.assert_allclose(np.concatenate([s.x, s.R.ravel(), s.v, s.w]),
                               np.concatenate([x, R.ravel(), v, w]), rtol=0, atol=1e-13)  # fmt: skip
    np.testing.assert_array_equal(plant.thrust_vectors(Lam), Lam)
    assert plant.joint_stops().steps == [0] * p.n and plant.joint_stops().time_on_stop_s is None
    assert plant.stop_state() is None


def test_quadrotors_plant_drives_the_frame_with_the_actual_thrust():
    rng = np.random.default_rng(4)
    p = load_design("s3q-prototype").platform
    plant = QuadrotorsPlant(p, 1e-3, p.mbar, p.Jbar, 40.0, 0.8, 0.02)
    bank = QuadrotorBank(p, 40.0, 0.8, 0.02)
    s0 = FrameState(Z3, exp_so3(0.1 * rng.normal(size=3)), Z3, Z3)
    L0 = np.tile([0.0, 0.0, -p.mbar * p.gravity / p.n], (p.n, 1))
    plant.reset(s0, L0)
    bank.reset(s0.R, L0)
    Lam = L0 + 0.5 * rng.normal(size=(p.n, 3))
    plant.step(Lam, None, 3e-3, 0.0)
    x, R, v, w = s0.x, s0.R, s0.v, s0.w
    for _ in range(3):
        U = -p.B @ bank.thrust_vectors(R).reshape(-1)
        bank.step(1e-3, R, Lam)
        x, R, v, w = rigid_step(x, R, v, w, 1e-3, p.mbar, p.Jbar, np.linalg.inv(p.Jbar), p.gravity, U, Z3, Z3, Z3, Z3)
    np.testing.assert_allclose(plant.state().R, R, rtol=0, atol=1e-13)
    np.testing.assert_allclose(plant.thrust_vectors(Lam), bank.thrust_vectors(R), rtol=0, atol=1e-12)
    # the bank moved: the actual thrust is not the command
    assert np.abs(plant.thrust_vectors(Lam) - Lam).max() > 1e-3


def test_substeps_needs_a_whole_number():
    assert substeps(2e-3, 1e-3) == 2
    for bad in (1.5e-3, 0.0):
        with pytest.raises(ArgumentError):
            substeps(bad, 1e-3)


def test_controllers_read_state_and_reference_sample():
    """control(state, sample) is the positional fast path / numpy law on the same numbers."""
    rng = np.random.default_rng(5)
    for name, task_name, cls in (("s3q-prototype", "s3q-rectangle", SE3Controller),
                                 ("s2q-prototype", "s2q-circle", S2QController)):  # fmt: skip
        p = load_design(name).platform
        task = load_task(task_name)
        ref = sample_reference(p, task, np.linspace(task.start, task.start + 2.0, 5))
        ctrl = cls(p, Gains(k_x=7.0, k_r=5.0, k_v=3.0), ref.d_e)
        for k in range(5):
            s = _state(rng)
            Fe = rng.normal(size=6)
            U, V, diss = ctrl.control(s, ref.sample(k, Fe))
            out = ctrl(s.x, s.R, np.concatenate([s.v, s.w]), ref.x[k], ref.v[k], ref.a[k], ref.R[k], ref.w[k],
                       ref.w_dot[k], Fe)  # fmt: skip
            np.testing.assert_allclose(U, out.U, rtol=1e-10, atol=1e-10)
            assert V == pytest.approx(out.V, rel=1e-10) and diss == pytest.approx(out.dissipation, rel=1e-10)


def test_rigid_run_has_no_stop_torque_fields():
    p = load_design("s3q-prototype").platform
    r = simulate(p, load_task("s3q-rectangle"), ScenarioSpec(duration=0.2))
    doc = r.metrics.to_dict()
    assert "joint_time_on_stop_s" not in doc and "joint_peak_stop_torque_Nm" not in doc
    assert r.series.on_stop is None and r.series.stop_torque is None


@pytest.mark.parametrize("command", ["simulate", "run"])
def test_plant_mujoco_without_the_package_exits_2(tmp_path, command):
    """`--plant mujoco` without mujoco: exit 2, naming the package and `pip install mujoco`."""
    code = (
        "import sys; sys.modules['mujoco'] = None\n"
        "from smqtool.__main__ import run\n"
        f"sys.argv = ['smqtool', '{command}', 's3q-prototype', 's3q-rectangle', '--plant', 'mujoco',"
        f" '--out', {str(tmp_path / 'o')!r}]\n"
        "run()\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True)
    assert out.returncode == 2, out.stdout + out.stderr
    text = " ".join((out.stdout + out.stderr).split())
    assert "mujoco" in text and "pip install mujoco" in text
