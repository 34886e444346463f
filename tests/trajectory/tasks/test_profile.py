"""``primitive: profile`` tasks: exact evaluation of a base path under a stored speed profile."""

from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.io.loader import designs_dir
from smqtool.trajectory.tasks.profile import profile_csv_text
from smqtool.trajectory.tasks.task import load_task

BASE = designs_dir() / "tasks" / "s3q-rectangle.yaml"


def _write(tmp_path: Path, s: np.ndarray, sd: np.ndarray) -> Path:
    (tmp_path / "p.csv").write_text(profile_csv_text(s, sd))
    y = tmp_path / "t.yaml"
    y.write_text(f"name: t\ntrajectory: {{primitive: profile, base_task: {BASE}, profile_csv: p.csv}}\n")
    return y


def test_profile_kinematics_match_finite_differences_and_the_path(tmp_path):
    s = np.linspace(0, 1, 41)
    sd = 0.05 + 0.2 * np.sin(np.pi * s)  # rest-free smooth-ish profile
    task = load_task(_write(tmp_path, s, sd))
    t = np.linspace(0.05, task.duration - 0.05, 400)
    k = task.kinematics(t)
    h = 1e-5
    kp, km = task.kinematics(t + h), task.kinematics(t - h)
    np.testing.assert_allclose((kp.position - km.position) / (2 * h), k.velocity, atol=1e-6)
    # acceleration jumps only at grid times (s_ddot constant per interval): compare away from them
    tr = task.trajectory
    away = np.min(np.abs(t[:, None] - tr.t[None, :]), axis=1) > 10 * h
    fd_acc = (kp.velocity - km.velocity) / (2 * h)
    np.testing.assert_allclose(fd_acc[away], k.acceleration[away], atol=1e-4)
    # at the grid times the speed is the stored sdot times |p'(s)| (arc-length path: |p'| = L)
    kg = task.kinematics(tr.t[1:-1])
    L = tr.path.scale
    np.testing.assert_allclose(np.linalg.norm(kg.velocity, axis=1), sd[1:-1] * L, rtol=1e-9)
    # duration from the profile: sum 2 ds / (sdot_i + sdot_i+1)
    assert task.duration == pytest.approx(float(np.sum(2 * np.diff(s) / (sd[:-1] + sd[1:]))), rel=1e-12)


def test_profile_time_scale(tmp_path):
    s = np.linspace(0, 1, 11)
    task = load_task(_write(tmp_path, s, np.full(11, 0.1)))
    slow = task.retimed(2.0)
    assert slow.duration == pytest.approx(2 * task.duration)
    np.testing.assert_allclose(slow.kinematics([2 * 3.0]).velocity, task.kinematics([3.0]).velocity / 2, atol=1e-12)


@pytest.mark.parametrize(
    "text, words",
    [
        ("s,v\n0,1\n1,1\n", "header"),
        ("s,sdot\n0,1\n0.5,-1\n1,1\n", "must be >= 0"),
        ("s,sdot\n0,1\n0.7,1\n0.5,1\n1,1\n", "increase strictly"),
        ("s,sdot\n0,0\n0.5,0\n1,0\n", "0 at both ends"),
        ("s,sdot\n0,1\n0.4,0\n0.5,0\n1,0\n", "interval \\[0.4, 0.5\\]"),
        ("s,sdot\n0,1\n0.5,x\n1,1\n", "not a number"),
    ],
)
def test_bad_profile_csv(tmp_path, text, words):
    (tmp_path / "p.csv").write_text(text)
    y = tmp_path / "t.yaml"
    y.write_text(f"name: t\ntrajectory: {{primitive: profile, base_task: {BASE}, profile_csv: p.csv}}\n")
    with pytest.raises(TaskError, match=words):
        load_task(y)


def test_missing_base_task(tmp_path):
    y = tmp_path / "t.yaml"
    y.write_text("name: t\ntrajectory: {primitive: profile, base_task: nope.yaml, profile_csv: p.csv}\n")
    with pytest.raises(TaskError, match="trajectory.base_task: no such task file"):
        load_task(y)
