"""Path dynamics U = a s_ddot + b s_dot^2 + c against the time-domain inverse dynamics (required_wrench)."""

from __future__ import annotations

import dataclasses

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.io.loader import load_design
from smqtool.trajectory.inverse_dynamics import required_wrench
from smqtool.trajectory.tasks.primitives import Timing, smoothstep
from smqtool.trajectory.tasks.reader import parse_task
from smqtool.trajectory.tasks.task import build_task, load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path, path_dynamics

TOL = 1e-9  # relative to 1 + max|U|: both sides are closed form


@pytest.mark.parametrize(
    ("design", "task"),
    [
        ("s3q-prototype", "s3q-rectangle-aggressive"),
        ("s2q-prototype", "s2q-circle-aggressive"),
        ("s3q-prototype", "s3q-rectangle"),
    ],
)
def test_arc_length_paths_match_required_wrench_under_the_task_timing(design: str, task: str) -> None:
    pl = load_design(design).platform
    tk = load_task(task)
    path = geometric_path(tk)
    assert path.parameter == "arc-length"
    t = np.linspace(0.0, tk.duration, 613)
    f, fd, fdd, _ = Timing(tk.spec.trajectory.timing, tk.duration)(t)  # s(t) = fraction of arc length
    U = path_dynamics(pl, path, f).wrench(fd, fdd)
    W = required_wrench(pl, tk, t).U
    assert np.abs(U - W).max() <= TOL * (1 + np.abs(W).max())


def _waypoint_task(point: str) -> dict:
    return {
        "name": "wp",
        "point": point,
        "trajectory": {
            "primitive": "waypoints",
            "points": [
                {"position": [0.0, 0.0, -1.0]},
                {"position": [0.4, 0.3, -1.2], "duration_s": 1.3, "yaw_deg": 40, "pitch_deg": 10, "roll_deg": -15},
                {"position": [0.4, 0.3, -1.2], "duration_s": 0.5, "yaw_deg": 40, "pitch_deg": 10, "roll_deg": -15},
                {"position": [-0.2, 0.5, -0.8], "duration_s": 0.9, "yaw_deg": -20, "pitch_deg": -5, "roll_deg": 5},
            ],
        },
    }


@pytest.mark.parametrize("point", ["com", "tool-tip"])
def test_segment_paths_with_attitude_and_tool_tip_match_required_wrench(point: str) -> None:
    """Waypoints with rotating attitude (Coriolis term) and an off-axis tool tip (CoM mapping, Eq. (18)).

    The task's own timing on segment k is s = knot_k + h_k sigma(u), u = (t - t_k)/T_k,
    so s_dot = h_k sigma'(u)/T_k and s_ddot = h_k sigma''(u)/T_k^2.
    """
    pl = dataclasses.replace(load_design("s3q-prototype").platform, tool_tip=np.array([0.3, -0.2, 0.15]))
    tk = build_task(parse_task(_waypoint_task(point), "wp.yaml"))
    path = geometric_path(tk)
    assert path.parameter == "segments" and path.breaks.size == 1  # the hold is dropped, one corner stays
    knots = np.concatenate([[0.0], path.breaks, [1.0]])
    segs = [(0.0, 1.3, 0), (1.8, 0.9, 1)]  # (start time, duration, segment index); skip the hold
    for t0, T, k in segs:
        t = t0 + T * np.linspace(0.02, 0.98, 97)
        u = (t - t0) / T
        h = knots[k + 1] - knots[k]
        s = knots[k] + h * smoothstep(u)
        U = path_dynamics(pl, path, s).wrench(h * smoothstep(u, 1) / T, h * smoothstep(u, 2) / T**2)
        W = required_wrench(pl, tk, t).U
        assert np.abs(U - W).max() <= TOL * (1 + np.abs(W).max())


def test_path_derivatives_match_finite_differences() -> None:
    tk = load_task("s3q-rectangle-aggressive")
    path = geometric_path(tk)
    s = np.random.default_rng(3).uniform(0.02, 0.98, 50)
    h = 1e-6
    P, Pp, Pm = path.evaluate(s), path.evaluate(s + h), path.evaluate(s - h)
    fd1 = (Pp.position - Pm.position) / (2 * h)
    ok = np.abs(np.linalg.norm(P.d1, axis=1) - path.scale) < 1e-9  # unit speed in arc length times L
    assert ok.all()
    # away from the arc/line junctions the FD derivatives agree
    smooth = np.linalg.norm(Pp.d2 - Pm.d2, axis=1) < 1e-6
    assert smooth.sum() > 30
    assert np.abs(fd1 - P.d1)[smooth].max() < 1e-5
    fd2 = (Pp.d1 - Pm.d1) / (2 * h)
    assert np.abs(fd2 - P.d2)[smooth].max() < 1e-3


def test_hover_has_no_path() -> None:
    with pytest.raises(TaskError, match="hover has no path"):
        geometric_path(load_task("s3q-hover"))
