"""CSV trajectories: validation, and the smoothing-spline derivatives against the analytic ones."""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.trajectory.tasks.sampled import read_trajectory_csv
from smqtool.trajectory.tasks.spec import AttitudeSpec, SampledSpec, TaskSpec
from smqtool.trajectory.tasks.task import build_task

W = 1.3  # [rad/s] test signal frequency


def _signal(t):
    pos = np.column_stack([0.5 * np.sin(W * t), 0.3 * np.cos(0.7 * W * t), -1.5 + 0.1 * np.sin(2 * W * t)])
    vel = np.column_stack([0.5 * W * np.cos(W * t), -0.21 * W * np.sin(0.7 * W * t), 0.2 * W * np.cos(2 * W * t)])
    acc = np.column_stack(
        [-0.5 * W**2 * np.sin(W * t), -0.147 * W**2 * np.cos(0.7 * W * t), -0.4 * W**2 * np.sin(2 * W * t)]
    )
    yaw = 0.4 * np.sin(W * t)
    return pos, vel, acc, yaw, 0.4 * W * np.cos(W * t), -0.4 * W**2 * np.sin(W * t)


def _write(path: Path, t, pos, yaw=None):
    lines = ["# test trajectory", "t,north,east,down" + (",yaw_deg,pitch_deg,roll_deg" if yaw is not None else "")]
    for k in range(t.size):
        row = [t[k], *pos[k]] + ([math.degrees(yaw[k]), 0.0, 0.0] if yaw is not None else [])
        lines.append(",".join(f"{x:.17g}" for x in row))
    path.write_text("\n".join(lines) + "\n")


def _task(csv: Path, noise=0.0, attitude_given=False, alpha=1.0):
    spec = SampledSpec(csv, position_noise=noise, time_scale=alpha)
    return build_task(
        TaskSpec("s", "", "com", AttitudeSpec(np.zeros(3), given=attitude_given), spec, None, "task.yaml")
    )


def test_interpolating_spline_derivatives_match_the_analytic_signal(tmp_path):
    t = np.linspace(0.0, 8.0, 801)  # 100 Hz
    pos, vel, acc, yaw, yawd, yawdd = _signal(t)
    _write(tmp_path / "a.csv", t, pos, yaw)
    tk = _task(tmp_path / "a.csv")
    tq = np.linspace(0.5, 7.5, 333)  # interior, off the samples
    k = tk.kinematics(tq)
    p2, v2, a2, y2, yd2, ydd2 = _signal(tq)
    np.testing.assert_allclose(k.position, p2, atol=1e-9)
    np.testing.assert_allclose(k.velocity, v2, atol=1e-7)
    np.testing.assert_allclose(k.acceleration, a2, atol=1e-5)
    np.testing.assert_allclose(k.ypr[:, 0], y2, atol=1e-9)
    np.testing.assert_allclose(k.ypr_rate[:, 0], yd2, atol=1e-7)
    np.testing.assert_allclose(k.ypr_acc[:, 0], ydd2, atol=1e-5)
    assert tk.start == 0.0 and tk.duration == pytest.approx(8.0)


def test_smoothing_spline_honours_the_noise_level_and_recovers_acceleration(tmp_path):
    rng = np.random.default_rng(11)
    sigma = 1e-3  # [m]
    t = np.linspace(0.0, 8.0, 801)
    pos, _, acc, *_ = _signal(t)
    noisy = pos + rng.normal(0, sigma, pos.shape)
    _write(tmp_path / "n.csv", t, noisy)
    k = _task(tmp_path / "n.csv", noise=sigma).kinematics(t)
    resid = np.sqrt(np.mean((k.position - noisy) ** 2, axis=0))
    assert np.all(resid <= sigma * 1.001)  # FITPACK criterion: sum of squares <= m sigma^2
    inner = slice(100, -100)
    err_smooth = np.sqrt(np.mean((k.acceleration[inner] - acc[inner]) ** 2))
    raw = np.gradient(np.gradient(noisy, t, axis=0), t, axis=0)  # naive double differentiation
    err_raw = np.sqrt(np.mean((raw[inner] - acc[inner]) ** 2))
    assert err_smooth < 0.1 * err_raw


def test_time_scale_is_exact_for_splines(tmp_path):
    t = np.linspace(1.0, 5.0, 201)
    pos, *_ = _signal(t)
    _write(tmp_path / "s.csv", t, pos)
    tk, tk2 = _task(tmp_path / "s.csv"), _task(tmp_path / "s.csv", alpha=2.0)
    assert tk2.start == pytest.approx(2.0) and tk2.duration == pytest.approx(8.0)
    tq = np.linspace(1.2, 4.8, 50)
    a, b = tk.kinematics(tq), tk2.kinematics(2.0 * tq)
    np.testing.assert_allclose(b.position, a.position, atol=1e-12)
    np.testing.assert_allclose(b.velocity, a.velocity / 2, atol=1e-10)
    np.testing.assert_allclose(b.acceleration, a.acceleration / 4, atol=1e-9)


BAD = {
    "non-monotone": ("t,north,east,down\n0,0,0,0\n1,0,0,0\n0.5,0,0,0\n2,0,0,0\n3,0,0,0\n4,0,0,0\n", "backwards"),
    "duplicate": ("t,north,east,down\n0,0,0,0\n1,0,0,0\n1,0,0,0\n2,0,0,0\n3,0,0,0\n4,0,0,0\n", "duplicate time"),
    "nan": ("t,north,east,down\n0,0,0,0\n1,0,nan,0\n2,0,0,0\n3,0,0,0\n4,0,0,0\n5,0,0,0\n", "finite"),
    "text": ("t,north,east,down\n0,0,0,0\n1,0,x,0\n2,0,0,0\n3,0,0,0\n4,0,0,0\n5,0,0,0\n", "not a number"),
    "missing-column": ("t,north,east\n0,0,0\n", "lacks column 'down'"),
    "short-row": ("t,north,east,down\n0,0,0,0\n1,0,0\n", "fields"),
    "few-rows": ("t,north,east,down\n0,0,0,0\n1,0,0,0\n", "at least 6"),
    "partial-angles": ("t,north,east,down,yaw_deg\n0,0,0,0,0\n", "all of"),
    "unknown-column": ("t,north,east,down,speed\n0,0,0,0,1\n", "unknown column"),
    "empty": ("# nothing\n", "empty"),
}


@pytest.mark.parametrize("case", list(BAD))
def test_bad_csv_is_rejected_naming_file_line_and_problem(tmp_path, case):
    text, msg = BAD[case]
    f = tmp_path / f"{case}.csv"
    f.write_text(text)
    with pytest.raises(TaskError, match=msg) as ei:
        read_trajectory_csv(f)
    assert str(ei.value).startswith(str(f))
    assert "\n" not in str(ei.value)


def test_attitude_in_both_task_and_csv_is_rejected(tmp_path):
    t = np.linspace(0, 1, 10)
    _write(tmp_path / "b.csv", t, np.zeros((10, 3)), yaw=np.zeros(10))
    with pytest.raises(TaskError, match="given twice"):
        _task(tmp_path / "b.csv", attitude_given=True)
