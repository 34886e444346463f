"""Benchmark and acceptance figures of ``smqtool plan`` (issue 21).

Run: pytest tests/benchmarks/bench_plan.py -o addopts="" -s

* a 10-waypoint 3-D route in a box corridor planned and certified on s3q-prototype: target <= 10 s
  (CPU time of ``plan_route`` up to the certified task, ``time.process_time``; the wall time, the
  SOCPs and the outer iterations are printed beside it);
* every bundled route on s3q-prototype and s4q-square: certified as written, every waypoint passed
  within its tolerance at speed inside the corridor (the independent 1 kHz check), the ratio to
  ``baseline_time_optimal_s`` and the lower bound;
* the ratio table for tolerances 0.05, 0.1 and 0.25 m (rectangle and zig-zag, S3Q prototype);
* the gain of ``attitude: free`` over the level plan on both routes;
* waypoint attitudes with a body-rate limit, and a route with a stop (never slower than its baseline).
"""

from __future__ import annotations

import time
from dataclasses import replace
from pathlib import Path

import numpy as np
import pytest

from smqtool.io.loader import load_design
from smqtool.io.locate import routes_dir
from smqtool.planning.plan import plan_route
from smqtool.planning.route_file import bundled_routes, load_route, parse_route
from smqtool.trajectory.certify import certify
from smqtool.trajectory.tasks.task import load_task
from tests.planning.route_checks import RATE, independent_check

#: 10 waypoints, 9 axis-aligned legs climbing and descending, a box of half-width 0.25 m around each leg.
_POINTS = [[0, 0, -1.5], [1.2, 0, -1.5], [1.2, 1.0, -1.5], [1.2, 1.0, -2.1], [2.4, 1.0, -2.1], [2.4, 0, -2.1],
           [3.6, 0, -2.1], [3.6, 0, -1.5], [3.6, 1.2, -1.5], [4.8, 1.2, -1.5]]  # fmt: skip


def ten_waypoint_route() -> dict:
    pts = [{"position": p} if k in (0, len(_POINTS) - 1) else {"position": p, "tolerance_m": 0.15}
           for k, p in enumerate(_POINTS)]  # fmt: skip
    boxes = []
    for a, b in zip(_POINTS[:-1], _POINTS[1:], strict=True):
        lo = [min(x, y) - 0.25 for x, y in zip(a, b, strict=True)]
        hi = [max(x, y) + 0.25 for x, y in zip(a, b, strict=True)]
        boxes.append({"min": lo, "max": hi})
    return {"name": "ten-waypoints", "points": pts, "corridor": boxes}


def test_bench_ten_waypoints(tmp_path: Path) -> None:
    import yaml

    doc = ten_waypoint_route()
    src = tmp_path / "ten-waypoints.yaml"
    src.write_text(yaml.safe_dump(doc))
    pl = load_design("s3q-prototype").platform
    route = parse_route(doc, str(src))
    c0, w0 = time.process_time(), time.perf_counter()
    res = plan_route(pl, route, tmp_path / "out")
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    chk = independent_check(src, Path(res.task_file))
    print(
        f"\nten-waypoints on s3q-prototype: {res.status.value}, {res.duration:.3f} s "
        f"(baseline {res.baseline:.3f} s, ratio {res.duration / res.baseline:.3f}; lower bound "
        f"{res.lower_bound.duration:.3f} s)\n  plan + certify: {res.cpu_time:.2f} s CPU, {res.solve_time:.2f} s wall; "
        f"{res.iterations} outer iterations, {res.socp_solves} SOCPs, repair rounds {res.repair_rounds}; "
        f"with baseline and bound: {cpu:.2f} s CPU, {wall:.2f} s wall"
    )
    assert res.certified
    assert all(d <= t + 1e-9 for d, t in zip(chk["distance"], chk["tolerance"], strict=True)) and chk["inside"]
    assert min(chk["speed"][1:-1]) > 0.3
    assert res.cpu_time <= 10.0


@pytest.mark.parametrize("design", ["s3q-prototype", "s4q-square"])
@pytest.mark.parametrize("name", bundled_routes())
def test_bench_bundled_routes(tmp_path: Path, design: str, name: str) -> None:
    pl = load_design(design).platform
    res = plan_route(pl, load_route(name), tmp_path)
    again = certify(pl, load_task(res.task_file), rate=100.0)
    chk = independent_check(routes_dir() / f"{name}.yaml", Path(res.task_file))
    speeds = ", ".join(f"{v:.2f}" for v in chk["speed"][1:-1])
    print(
        f"\n{name} on {design}: {res.duration:.3f} s, baseline {res.baseline:.3f} s, ratio "
        f"{res.duration / res.baseline:.3f}, lower bound {res.lower_bound.duration:.3f} s; certified as written "
        f"{again.certified} (dense {again.dense_samples} pts, {again.dense_infeasible} infeasible); "
        f"pass distances {[round(d, 3) for d in chk['distance'][1:-1]]} m, speeds {speeds} m/s; "
        f"in corridor {chk['inside']}; {res.cpu_time:.2f} s CPU"
    )
    assert res.certified and again.certified
    assert all(d <= t + 1e-9 for d, t in zip(chk["distance"], chk["tolerance"], strict=True)) and chk["inside"]
    assert min(chk["speed"][1:-1]) > 0.3


@pytest.mark.parametrize("name", ["rectangle-route", "zigzag-route"])
def test_bench_tolerance_table(tmp_path: Path, name: str) -> None:
    pl = load_design("s3q-prototype").platform
    base = load_route(name)
    print(f"\n{name} on s3q-prototype (safety 0.1)")
    print(f"{'tolerance m':>12s} {'planned s':>10s} {'baseline s':>11s} {'ratio':>7s} {'lower bound s':>14s}")
    for tol in (0.05, 0.1, 0.25):
        pts = tuple(p if p.tolerance == 0 else replace(p, tolerance=tol) for p in base.points)
        r = plan_route(pl, replace(base, points=pts), tmp_path / f"{tol}")
        assert r.certified
        print(f"{tol:12.2f} {r.duration:10.3f} {r.baseline:11.3f} {r.duration / r.baseline:7.3f} "
              f"{r.lower_bound.duration:14.3f}")  # fmt: skip


@pytest.mark.parametrize("name", ["rectangle-route", "zigzag-route"])
def test_bench_free_attitude(tmp_path: Path, name: str) -> None:
    """The gain of ``attitude: free`` (the frame tilts into the acceleration) over the level plan."""
    pl = load_design("s3q-prototype").platform
    level = load_route(name)
    lv = plan_route(pl, level, tmp_path / "level")
    fr = plan_route(pl, replace(level, attitude="free"), tmp_path / "free")
    task = load_task(fr.task_file)
    import numpy as np

    tilt = np.degrees(np.abs(task.kinematics(np.linspace(0, task.duration, 2001)).ypr[:, 1:]).max())
    chk = independent_check(routes_dir() / f"{name}.yaml", Path(fr.task_file))
    print(
        f"\n{name} on s3q-prototype: level {lv.duration:.3f} s, free {fr.duration:.3f} s "
        f"(gain {100 * (1 - fr.duration / lv.duration):.1f} %, ratio to baseline {fr.duration / fr.baseline:.3f}, "
        f"largest tilt {tilt:.1f} deg); free certified {fr.certified}, {fr.cpu_time:.2f} s CPU"
    )
    assert fr.certified and fr.duration <= lv.duration and chk["inside"]
    assert all(d <= t + 1e-9 for d, t in zip(chk["distance"], chk["tolerance"], strict=True))


def _tube(a, b, half: float, ext: float) -> dict:
    """The polytope {A x <= b} of a tube of half-width ``half`` around the leg a -> b, ``ext`` beyond its ends."""
    import numpy as np

    a, b = np.asarray(a, float), np.asarray(b, float)
    t = (b - a) / np.linalg.norm(b - a)
    n1 = np.cross(t, [0.0, 0.0, 1.0])
    n1 /= np.linalg.norm(n1)
    n2 = np.cross(t, n1)
    rows, off = [], []
    for n in (n1, n2):
        rows += [n.tolist(), (-n).tolist()]
        off += [float(n @ a + half), float(-n @ a + half)]
    rows += [t.tolist(), (-t).tolist()]
    off += [float(t @ b + ext), float(-t @ a + ext)]
    return {"A": rows, "b": off}


def test_bench_zigzag_in_a_tube_0p3_m_wide(tmp_path: Path) -> None:
    """The bundled zig-zag's tube has half-width 0.3 m; here the tube is 0.3 m wide (half-width 0.15 m)."""
    import yaml

    doc = yaml.safe_load((routes_dir() / "zigzag-route.yaml").read_text())
    pts = [p["position"] for p in doc["points"]]
    doc["corridor"] = [_tube(a, b, 0.15, 0.2) for a, b in zip(pts[:-1], pts[1:], strict=True)]
    doc["name"] = "zigzag-narrow"
    src = tmp_path / "zigzag-narrow.yaml"
    src.write_text(yaml.safe_dump(doc))
    pl = load_design("s3q-prototype").platform
    res = plan_route(pl, parse_route(doc, str(src)), tmp_path / "out")
    chk = independent_check(src, Path(res.task_file))
    print(
        f"\nzig-zag in a tube of half-width 0.15 m on s3q-prototype: {res.duration:.3f} s, baseline "
        f"{res.baseline:.3f} s, ratio {res.duration / res.baseline:.3f}; pass distances "
        f"{[round(d, 3) for d in chk['distance'][1:-1]]} m; in corridor {chk['inside']}"
    )
    assert res.certified and chk["inside"]
    assert all(d <= t + 1e-9 for d, t in zip(chk["distance"], chk["tolerance"], strict=True))


# ---- longer checks of the planner's options (out of the default run for its time budget) -----------------
@pytest.fixture(scope="module")
def s3q():
    return load_design("s3q-prototype").platform


def test_waypoint_attitudes_and_a_rate_limit_are_kept(s3q, tmp_path):
    """Yaw and pitch at the waypoints (SO(3) keys), a body-rate limit (cap + repair), certified as written."""
    from smqtool.trajectory.inverse_dynamics import attitude_kinematics

    doc = {"name": "turn", "limits": {"max_angular_rate_dps": 60},
           "points": [{"position": [0, 0, -1.5]}, {"position": [0.6, 0, -1.5], "tolerance_m": 0.1, "yaw_deg": 60,
                       "pitch_deg": 5}, {"position": [0.6, 0.5, -1.5], "yaw_deg": 90}]}  # fmt: skip
    res = plan_route(s3q, parse_route(doc, "turn.yaml"), tmp_path)
    assert res.certified, res.reason
    task = load_task(res.task_file)
    t = np.linspace(0.0, task.duration, 5001)
    k = task.kinematics(t)
    _, w, _ = attitude_kinematics(k.ypr, k.ypr_rate, k.ypr_acc)
    assert np.degrees(np.linalg.norm(w, axis=1).max()) <= 60.0
    np.testing.assert_allclose(np.degrees(k.ypr[-1]), [90, 0, 0], atol=1e-9)
    i = int(np.argmin(np.linalg.norm(k.position - [0.6, 0, -1.5], axis=1)))
    assert np.degrees(k.ypr[i, 0]) == pytest.approx(60, abs=15)  # near the waypoint's yaw where it passes it
    assert certify(s3q, task, rate=RATE).certified
    assert res.baseline is not None and res.duration < res.baseline  # the baseline is rate-limited too


def test_a_stop_route_is_never_slower_than_the_baseline(s3q, tmp_path):
    """At a stop the C2 spline makes a cusp; the straight legs with their stops win and are written instead."""
    doc = {"name": "stop", "points": [{"position": [0, 0, -1.5]}, {"position": [0.6, 0, -1.5], "stop": True},
                                      {"position": [0.6, 0.5, -1.5]}]}  # fmt: skip
    res = plan_route(s3q, parse_route(doc, "stop.yaml"), tmp_path)
    assert res.certified and res.path_kind == "waypoints"
    assert res.duration <= res.baseline
    assert sorted(p.name for p in tmp_path.iterdir()) == ["stop-planned-base.yaml", "stop-planned.csv",
                                                          "stop-planned.yaml"]  # fmt: skip
    task = load_task(res.task_file)
    assert certify(s3q, task, rate=RATE).certified
    t1 = res.passes.time[1]  # the closest sample of the 1 kHz check: the stop is within a millisecond of it
    k = task.kinematics(np.linspace(t1 - 1e-3, t1 + 1e-3, 2001))
    assert np.min(np.linalg.norm(k.velocity, axis=1)) < 1e-5  # a grid step of 1 us at about 5 m/s^2
    assert np.min(np.linalg.norm(k.position - [0.6, 0, -1.5], axis=1)) < 1e-9
