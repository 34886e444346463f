"""A sampled task too short to fly, or with samples too close in time (issue 22, item 4).

Before: a CSV whose time column scaled to 1e-300 s printed FITPACK's RuntimeWarning and its
source line, then an error naming ``--rate`` (an option the user had not given), and
``simulate`` on it ended with a traceback; samples 1e-300 s apart among 1 s steps gave
"U: wrenches contain NaN". Now each is one line naming the task file (or the CSV and its line).
"""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.trajectory.tasks.reader import load_task_spec
from smqtool.trajectory.tasks.task import build_task


def _task(tmp: Path, times: np.ndarray, time_scale: float | None = None) -> Path:
    rows = [f"{float(t)!r},{0.1 * k},{0.05 * k * k},-1.5" for k, t in enumerate(times)]
    (tmp / "traj.csv").write_text("t,north,east,down\n" + "\n".join(rows) + "\n")
    scale = "" if time_scale is None else f"\n  time_scale: {time_scale!r}"
    task = tmp / "short.yaml"
    task.write_text(f"name: short\ntrajectory:\n  primitive: sampled\n  csv: traj.csv{scale}\n")
    return task


@pytest.mark.parametrize(
    "times, scale, words",
    [
        (np.arange(40) * 1e-3, 1e-298, "lasts 3.9e-300 s (its t column spans 0.039 s x time_scale 1e-298)"),
        (np.arange(40) * 2.5e-302, None, "lasts 9.75e-301 s (its t column spans 9.75e-301 s)"),
        (np.arange(8) * 1e-4, None, "lasts 0.0007 s"),
    ],
)
def test_too_short_sampled_task_is_one_line_naming_the_task_file(tmp_path, times, scale, words):
    task = _task(tmp_path, times, scale)
    with pytest.raises(TaskError) as ei:
        build_task(load_task_spec(task))
    msg = str(ei.value)
    assert msg.startswith(f"{task}: trajectory: the sampled trajectory") and "\n" not in msg
    assert words in msg and "too short: at least 0.001 s" in msg


def test_a_millisecond_is_enough(tmp_path):
    task = _task(tmp_path, np.arange(11) * 1e-4)  # exactly MIN_DURATION
    assert build_task(load_task_spec(task)).duration == pytest.approx(1e-3)


def test_samples_too_close_in_time_name_the_csv_line(tmp_path):
    task = _task(tmp_path, np.array([0, 1e-300, 2e-300, 3e-300, 1, 2, 3, 4, 5.0]))
    with pytest.raises(TaskError) as ei:
        build_task(load_task_spec(task))
    assert "traj.csv: line 3, t: 1e-300 s is 1e-300 s after the previous time" in str(ei.value)


@pytest.mark.parametrize("command", ["certify-trajectory", "simulate"])
def test_cli_says_one_line_and_no_warning(tmp_path, command):
    task = _task(tmp_path, np.arange(40) * 1e-3, 1e-298)
    args = [sys.executable, "-m", "smqtool", command, "s3q-prototype", str(task)]
    if command == "simulate":
        args += ["--out", str(tmp_path / "out")]
    r = subprocess.run(args, capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert r.returncode == 2, r.stderr
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1, r.stderr
    assert "short.yaml: trajectory: the sampled trajectory" in lines[0] and "--rate" not in lines[0]
    assert not (tmp_path / "out").exists()
