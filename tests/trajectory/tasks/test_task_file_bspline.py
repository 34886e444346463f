"""``primitive: bspline`` tasks: exact derivatives, SO(3) attitude keys, files, errors."""

import math
from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.geometry.so3 import log_so3, rot_from_ypr
from smqtool.io.files import dump_yaml
from smqtool.trajectory.inverse_dynamics import attitude_kinematics
from smqtool.trajectory.tasks.bspline import control_csv_text, spline_points
from smqtool.trajectory.tasks.task import load_task
from smqtool.trajectory.tasks.writer import write_task

P = np.array([[0, 0, -1.5], [0.2, 0.1, -1.5], [0, 0, -1.5], [1.0, 0.5, -1.6], [2.0, 0.0, -1.4], [2.5, -0.3, -1.5]])


def _write(tmp: Path, keys=None, timing="minimum-jerk", control=P, name="b.yaml") -> Path:
    (tmp / "b.csv").write_text(control_csv_text(control))
    tr = {"primitive": "bspline", "control_csv": "b.csv", "duration_s": 3.0, "timing": timing}
    if keys is not None:
        tr["attitude_keys"] = keys
    doc = {"name": "b", "trajectory": tr}
    (tmp / name).write_text(dump_yaml(doc))
    return tmp / name


def test_the_curve_at_a_knot_is_the_b_spline_average():
    p, v, _, _ = spline_points(P, np.array([1.0 / 3.0]))
    np.testing.assert_allclose(p[0], (P[1] + 4 * P[2] + P[3]) / 6, atol=1e-12)
    np.testing.assert_allclose(v[0], (P[3] - P[1]) / 2 * 3, atol=1e-12)  # 3 segments: du = 1/3


def test_derivatives_match_finite_differences(tmp_path):
    keys = [{"u": 0.0}, {"u": 0.4, "yaw_deg": 30, "pitch_deg": 10}, {"u": 1.0, "yaw_deg": -20, "roll_deg": 15}]
    task = load_task(_write(tmp_path, keys))
    t = np.linspace(0.05, 2.95, 40)
    h = 1e-5
    k0, kp, km = task.kinematics(t), task.kinematics(t + h), task.kinematics(t - h)
    np.testing.assert_allclose(k0.velocity, (kp.position - km.position) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(k0.acceleration, (kp.velocity - km.velocity) / (2 * h), atol=1e-5)
    np.testing.assert_allclose(k0.ypr_rate, (kp.ypr - km.ypr) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(k0.ypr_acc, (kp.ypr_rate - km.ypr_rate) / (2 * h), atol=1e-5)


def test_attitude_moves_along_the_so3_geodesic_between_keys(tmp_path):
    keys = [{"u": 0.0, "yaw_deg": 10}, {"u": 1.0, "yaw_deg": 40, "pitch_deg": 20, "roll_deg": -10}]
    task = load_task(_write(tmp_path, keys, timing="constant"))
    R0, R1 = rot_from_ypr(math.radians(10), 0, 0), rot_from_ypr(math.radians(40), math.radians(20), math.radians(-10))
    axis = log_so3(R0.T @ R1)
    k = task.kinematics(np.linspace(0.1, 2.9, 15))
    R, w, _ = attitude_kinematics(k.ypr, k.ypr_rate, k.ypr_acc)
    for Ri in R:  # every attitude on the geodesic: log(R0^T R) parallel to the axis
        v = log_so3(R0.T @ Ri)
        assert np.linalg.norm(np.cross(v, axis)) < 1e-9 * (1 + np.linalg.norm(v))
    # the body rate is along the same (body-frame) axis
    np.testing.assert_allclose(np.cross(w, axis), 0.0, atol=1e-9)
    assert task.kinematics(np.array([0.0])).ypr[0] == pytest.approx(np.radians([10, 0, 0]), abs=1e-12)
    assert task.kinematics(np.array([3.0])).ypr[0] == pytest.approx(np.radians([40, 20, -10]), abs=1e-12)


def test_rest_to_rest_with_minimum_jerk_timing(tmp_path):
    task = load_task(_write(tmp_path))
    k = task.kinematics(np.array([0.0, 3.0]))
    np.testing.assert_allclose(k.velocity, 0.0, atol=1e-12)
    np.testing.assert_allclose(k.position[0], (P[0] + 4 * P[1] + P[2]) / 6, atol=1e-12)


def test_written_folder_moves_and_reloads(tmp_path):
    task = load_task(_write(tmp_path))
    out = tmp_path / "out"
    out.mkdir()
    write_task(task.spec, out / "copy.yaml")
    assert (out / "copy.csv").is_file()
    again = load_task(out / "copy.yaml")
    t = np.linspace(0, 3, 11)
    np.testing.assert_allclose(again.kinematics(t).position, task.kinematics(t).position, atol=1e-15)


def test_retimed_multiplies_the_duration(tmp_path):
    task = load_task(_write(tmp_path))
    slow = task.retimed(2.0)
    assert slow.duration == pytest.approx(6.0)
    np.testing.assert_allclose(slow.kinematics(np.array([2.0])).position, task.kinematics(np.array([1.0])).position)


@pytest.mark.parametrize(
    ("keys", "field"),
    [
        ([{"u": 0.1}, {"u": 1.0}], "trajectory.attitude_keys[0].u"),
        ([{"u": 0.0}, {"u": 0.5}], "trajectory.attitude_keys[1].u"),
        ([{"u": 0.0}, {"u": 0.5}, {"u": 0.5}, {"u": 1.0}], "trajectory.attitude_keys[2].u"),
        ([{"u": 0.0, "pitch_deg": 89.5}, {"u": 1.0}], "trajectory.attitude_keys[0].pitch_deg"),
        ([{"u": 0.0, "bad": 1}, {"u": 1.0}], "trajectory.attitude_keys[0].bad"),
    ],
)
def test_bad_attitude_keys_name_the_field(tmp_path, keys, field):
    with pytest.raises(TaskError) as e:
        load_task(_write(tmp_path, keys))
    assert f"{field}:" in str(e.value) and "b.yaml" in str(e.value)


def test_bad_control_csv_names_the_file(tmp_path):
    path = _write(tmp_path)
    (tmp_path / "b.csv").write_text("north,east\n0,0\n")
    with pytest.raises(TaskError, match=r"b\.csv: header"):
        load_task(path)
    (tmp_path / "b.csv").write_text(control_csv_text(P[:3]))
    with pytest.raises(TaskError, match="at least 4 control points"):
        load_task(path)
    (tmp_path / "b.csv").write_text("north,east,down\n0,0,nan\n1,1,1\n2,2,2\n3,3,3\n")
    with pytest.raises(TaskError, match="line 2"):
        load_task(path)


def test_angle_columns_make_the_attitude_a_b_spline(tmp_path):
    A = np.radians([[0, 0, 0], [0, 0, 0], [0, 0, 0], [10, -5, 3], [20, 5, -3], [20, 0, 0]])
    path = _write(tmp_path, control=np.column_stack([P, A]))
    task = load_task(path)
    t = np.linspace(0.05, 2.95, 30)
    h = 1e-5
    k0, kp, km = task.kinematics(t), task.kinematics(t + h), task.kinematics(t - h)
    np.testing.assert_allclose(k0.ypr_rate, (kp.ypr - km.ypr) / (2 * h), atol=1e-6)
    np.testing.assert_allclose(k0.ypr_acc, (kp.ypr_rate - km.ypr_rate) / (2 * h), atol=1e-5)
    _, _, e = (None, None, task.kinematics(np.array([3.0])).ypr[0])
    np.testing.assert_allclose(e, (A[3] + 4 * A[4] + A[5]) / 6, atol=1e-12)  # the last knot
    with pytest.raises(TaskError, match="give one"):
        load_task(_write(tmp_path, keys=[{"u": 0.0}, {"u": 1.0}], control=np.column_stack([P, A]), name="c.yaml"))
