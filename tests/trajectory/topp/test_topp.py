"""Time-optimal retiming (TOPP-RA-style reachability with exact SOCP stages)."""

from __future__ import annotations

import math

import numpy as np
import pytest

from smqtool.errors import InfeasibleError, SmqError
from smqtool.io.loader import load_design
from smqtool.trajectory.tasks.reader import parse_task
from smqtool.trajectory.tasks.task import build_task, load_task
from smqtool.trajectory.topp.path_dynamics import geometric_path, path_dynamics
from smqtool.trajectory.topp.reachability import ToppLimits, _grid, time_optimal

CLIMB = 2.0  # [m]


def _climb(external: dict | None = None) -> object:
    doc = {
        "name": "climb",
        "attitude": {"yaw_deg": 0, "pitch_deg": 0, "roll_deg": 0},
        "trajectory": {"primitive": "line", "start": [0, 0, -0.5], "end": [0, 0, -0.5 - CLIMB], "duration_s": 3.0},
    }
    if external:
        doc["external_wrench"] = external
    return build_task(parse_task(doc, "climb.yaml"))


@pytest.fixture(scope="module")
def s3q():
    return load_design("s3q-prototype").platform


def test_vertical_climb_is_bang_bang_with_the_analytic_duration(s3q) -> None:
    """Level symmetric platform, rest to rest: up at (n lambda_bar - mbar g)/mbar, brake at g (thrust >= 0)."""
    assert np.allclose(s3q.d.sum(axis=0), 0.0, atol=1e-4)  # symmetric: full thrust gives no torque
    a1 = (s3q.n * s3q.max_thrust[0] - s3q.mbar * s3q.gravity) / s3q.mbar
    a2 = s3q.gravity
    v = math.sqrt(2 * CLIMB * a1 * a2 / (a1 + a2))
    T = v / a1 + v / a2
    res = time_optimal(s3q, geometric_path(_climb()), grid=200, mvc=False)
    # the interpolation scheme is exact for piecewise-constant acceleration: only the switch interval errs
    assert res.duration == pytest.approx(T, rel=1e-5)
    acc = res.sddot * CLIMB  # tracked-point acceleration along the climb [m/s^2]
    up = np.isclose(acc, a1, rtol=1e-4)
    down = np.isclose(acc, -a2, rtol=1e-4)
    assert (up | down).sum() >= res.sddot.size - 2  # bang-bang: at most the switching interval(s) in between
    k_switch = np.flatnonzero(down)[0]
    assert np.all(up[: k_switch - 1]) and np.all(down[k_switch:])
    s_switch = a2 / (a1 + a2)  # fraction of the climb spent accelerating
    assert abs(res.s[k_switch] - s_switch) <= 2.0 / 200
    coarse = time_optimal(s3q, geometric_path(_climb()), grid=50, mvc=False)
    assert coarse.duration == pytest.approx(T, rel=1e-5)


def test_safety_margin_and_speed_limit(s3q) -> None:
    path = geometric_path(_climb())
    base = time_optimal(s3q, path, grid=60, mvc=False)
    safe = time_optimal(s3q, path, grid=60, limits=ToppLimits(safety=0.1), mvc=False)
    assert safe.duration > base.duration
    a1 = (s3q.n * 0.9 * s3q.max_thrust[0] - s3q.mbar * s3q.gravity) / s3q.mbar
    assert np.max(safe.sddot * CLIMB) == pytest.approx(a1, rel=1e-4)
    lim = time_optimal(s3q, path, grid=60, limits=ToppLimits(max_speed=1.0), mvc=False)
    assert np.max(lim.sdot * CLIMB) <= 1.0 + 1e-6
    assert lim.duration > CLIMB / 1.0  # cannot beat the speed limit
    acc = time_optimal(s3q, path, grid=60, limits=ToppLimits(max_accel=2.0), mvc=False)
    assert np.max(np.abs(acc.sddot * CLIMB)) <= 2.0 + 1e-6
    assert acc.duration == pytest.approx(2 * math.sqrt(CLIMB / 2.0), rel=2e-2)  # bang-bang at +-2 m/s^2


def test_profile_is_feasible_at_the_grid_and_reaches_the_mvc(s3q) -> None:
    """Independent check of every stage: allocate U = a s_ddot + b s_dot^2 + c with the reference SOCP."""
    from smqtool.allocation.socp_cvxpy import SocpAllocator

    path = geometric_path(load_task("s3q-rectangle-aggressive"))
    res = time_optimal(s3q, path, grid=40, limits=ToppLimits(safety=0.02))
    D = path_dynamics(s3q, path, res.s[:-1])
    U = D.wrench(res.sdot[:-1], res.sddot)
    alloc = SocpAllocator(s3q)
    for k in range(U.shape[0]):
        r = alloc.solve(U[k])
        assert r.feasible
        assert r.thrust_use.max() <= 0.98 + 1e-5 and r.tilt_use.max() <= 0.98 + 1e-4
    assert np.all(res.sdot <= res.mvc + 1e-6)
    assert np.any(res.sdot[1:-1] >= res.mvc[1:-1] * (1 - 1e-3))  # some stage is speed-limited by the sets


def test_time_optimal_beats_uniform_scaling_on_aggressive_tasks() -> None:
    from smqtool.trajectory.time_scaling import time_scale

    for design, name in [("s3q-prototype", "s3q-rectangle-aggressive"), ("s3q-prototype", "s3q-hover-aggressive")]:
        pl = load_design(design).platform
        tk = load_task(name)
        ts = time_scale(pl, tk, samples=201)
        res = time_optimal(pl, geometric_path(tk), grid=60, mvc=False)
        assert res.duration < 0.9 * ts.alpha * tk.duration


def test_bad_inputs(s3q) -> None:
    path = geometric_path(_climb())
    with pytest.raises(SmqError, match="at least 2"):
        time_optimal(s3q, path, grid=1)
    with pytest.raises(SmqError, match="safety"):
        time_optimal(s3q, path, grid=10, limits=ToppLimits(safety=1.0))
    heavy = _climb({"force_N": [0, 0, 40.0], "torque_Nm": [0, 0, 0]})  # 40 N down: more than hover can carry
    with pytest.raises(InfeasibleError, match="start of the path.*cannot be held at rest"):
        time_optimal(s3q, geometric_path(heavy), grid=10, mvc=False)


def test_exact_profile_is_feasible_between_grid_points() -> None:
    """Interpolation scheme: the constraints also hold inside the intervals (collocation alone fails here)."""
    from smqtool.trajectory.topp.retime import check_profile

    pl = load_design("s2q-prototype").platform
    path = geometric_path(load_task("s2q-circle-aggressive"))
    res = time_optimal(pl, path, grid=60, limits=ToppLimits(safety=0.02), mvc=False)
    chk = check_profile(pl, res, path, 4 * 60 + 1)
    assert chk.infeasible == 0
    assert 0.9 < chk.worst_utilisation <= 1.0  # the profile does use the sets


def test_stage_problems_are_dpp(s3q) -> None:
    from smqtool.trajectory.topp.reachability import StageSolver

    st = StageSolver(s3q, ToppLimits(max_speed=2.0, max_accel=5.0))
    assert st._p1.is_dcp(dpp=True) and st._p2.is_dcp(dpp=True)


@pytest.mark.parametrize("design", ["s3q-prototype", "s4q-square"])
def test_straight_lines_in_random_directions_match_ray_shooting(design: str) -> None:
    """Level attitude, straight line: b = 0, a = mbar L R^T d, c = G, so the profile is bang-bang with

    A_1 = t_max(G, +[d; 0]) / mbar and A_2 = t_max(G, -[d; 0]) / mbar from the independent SOCP ray shooter,
    T = v/A_1 + v/A_2, v = sqrt(2 L A_1 A_2 / (A_1 + A_2)).
    """
    from smqtool.wrenchset.reference.cvxpy_rays import RayShooter

    pl = load_design(design).platform
    ray = RayShooter(pl)
    G = pl.G(np.eye(3))
    rng = np.random.default_rng(11)
    for _ in range(3):
        d = rng.standard_normal(3)
        d /= np.linalg.norm(d)
        L = float(rng.uniform(0.5, 2.0))
        start = np.array([0.0, 0.0, -1.5])
        doc = {
            "name": "line",
            "trajectory": {
                "primitive": "line",
                "start": start.tolist(),
                "end": (start + L * d).tolist(),
                "duration_s": 2.0,
            },
        }
        path = geometric_path(build_task(parse_task(doc, "line.yaml")))
        a1 = ray(G, np.concatenate([d, np.zeros(3)])) / pl.mbar
        a2 = ray(G, np.concatenate([-d, np.zeros(3)])) / pl.mbar
        v = math.sqrt(2 * L * a1 * a2 / (a1 + a2))
        res = time_optimal(pl, path, grid=40, mvc=False)
        assert res.duration == pytest.approx(v / a1 + v / a2, rel=1e-4)


def test_coarse_grid_keeps_both_ends() -> None:
    """A stop/knot within a quarter interval of 0 or 1 used to replace the end point (issue 14: --grid 2)."""
    for n in (2, 3, 5):
        s = _grid(n, np.array([0.1, 0.5, 0.95]))
        assert s[0] == 0.0 and s[-1] == 1.0 and np.all(np.diff(s) > 0)
        assert np.all(np.isin([0.1, 0.5, 0.95], s))
