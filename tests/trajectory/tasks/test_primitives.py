"""Primitives: analytic derivatives against central finite differences, closed-form path facts."""

from __future__ import annotations

import math
import warnings

import numpy as np
import pytest

from smqtool.trajectory.tasks.primitives import Timing, _rect_length, _rectangle_segs, build_primitive, smoothstep
from smqtool.trajectory.tasks.reader import load_task_spec
from smqtool.trajectory.tasks.spec import (
    CircleSpec,
    HoverSpec,
    LineSpec,
    RectangleSpec,
    TimingSpec,
    WaypointSpec,
    WaypointsSpec,
)

H = 1e-5  # FD step [s]; central-difference error ~ H^2 |f'''| / 6, far below the tolerances
RTOL, ATOL = 1e-6, 1e-6  # relative to the derivative's scale; absolute [SI]

C0 = np.array([0.3, -0.2, -1.5])
TIMINGS = [TimingSpec("constant"), TimingSpec("ramp", 1.5), TimingSpec("minimum-jerk")]
rad = math.radians


def _waypoints() -> WaypointsSpec:
    return WaypointsSpec(
        (
            WaypointSpec(np.array([0.0, 0.0, -1.0]), np.radians([0.0, 0.0, 0.0]), 0.0),
            WaypointSpec(np.array([1.0, 0.5, -1.4]), np.radians([40.0, 10.0, -5.0]), 2.0),
            WaypointSpec(np.array([1.0, 0.5, -1.4]), np.radians([40.0, 10.0, -5.0]), 1.0),
            WaypointSpec(np.array([-0.5, 1.0, -1.2]), np.radians([-20.0, -8.0, 12.0]), 3.0),
        )
    )


CASES = {
    "hover": HoverSpec(C0, 5.0),
    **{f"line-{t.law}": LineSpec(C0, np.array([2.0, 1.0, -2.5]), 6.0, t) for t in TIMINGS},
    **{f"circle-{t.law}": CircleSpec(C0, 0.7, 1.5, rad(30), 1, 8.0, t) for t in TIMINGS},
    "circle-ccw": CircleSpec(C0, 0.4, 2.0, rad(-60), -1, 6.0, TimingSpec("ramp", 0.8)),
    **{f"rectangle-{t.law}": RectangleSpec(C0, np.array([2.0, 1.0]), 0.25, 1.5, 1, 12.0, t) for t in TIMINGS},
    "rectangle-ccw": RectangleSpec(C0, np.array([1.0, 1.6]), 0.5, 1.0, -1, 10.0, TimingSpec("ramp", 2.0)),
    "waypoints": _waypoints(),
}


def _check(f_plus, f_minus, deriv, name):
    fd = (f_plus - f_minus) / (2 * H)
    scale = max(1.0, float(np.abs(deriv).max()))
    np.testing.assert_allclose(fd, deriv, rtol=0, atol=ATOL + RTOL * scale, err_msg=name)


def _smooth_mask(spec, t):
    """Samples whose FD stencil stays inside one smooth piece (rectangle: one segment; waypoints: one segment)."""
    if isinstance(spec, RectangleSpec):
        segs = _rectangle_segs(spec)
        bounds = np.array([g.s0 for g in segs] + [segs[-1].s0 + segs[-1].length])
        L = _rect_length(spec)
        tm = Timing(spec.timing, spec.duration)
        s_lo, s_hi = L * tm(t - 3 * H)[0], L * tm(t + 3 * H)[0]
        return ~np.any((bounds[None, :] > s_lo[:, None]) & (bounds[None, :] < s_hi[:, None]), axis=1)
    knots = []
    if isinstance(spec, WaypointsSpec):
        knots = np.cumsum([p.duration for p in spec.points]).tolist()
    elif getattr(spec, "timing", None) is not None and spec.timing.law == "ramp":
        knots = [spec.timing.ramp, spec.duration - spec.timing.ramp]
    mask = np.ones(t.size, dtype=bool)
    for k in knots:
        mask &= np.abs(t - k) > 3 * H
    return mask


@pytest.mark.parametrize("name", list(CASES))
def test_analytic_derivatives_match_finite_differences(name):
    spec = CASES[name]
    prim = build_primitive(spec, np.radians([10.0, 5.0, -3.0]))
    rng = np.random.default_rng(7)
    t = np.sort(rng.uniform(4 * H, prim.duration - 4 * H, 400))
    t = t[_smooth_mask(spec, t)]
    k, kp, km = prim.evaluate(t), prim.evaluate(t + H), prim.evaluate(t - H)
    _check(kp.position, km.position, k.velocity, f"{name}: velocity")
    _check(kp.velocity, km.velocity, k.acceleration, f"{name}: acceleration")
    _check(kp.acceleration, km.acceleration, k.jerk, f"{name}: jerk")
    _check(kp.ypr, km.ypr, k.ypr_rate, f"{name}: angle rate")
    _check(kp.ypr_rate, km.ypr_rate, k.ypr_acc, f"{name}: angle acceleration")


@pytest.mark.parametrize("law", ["constant", "ramp", "minimum-jerk"])
def test_timing_laws_cover_the_path_exactly_once(law):
    tm = Timing(TimingSpec(law, 1.2 if law == "ramp" else 0.0), 5.0)
    t = np.linspace(0.0, 5.0, 20001)
    f, fd, fdd, _ = tm(t)
    assert f[0] == pytest.approx(0.0, abs=1e-15) and f[-1] == pytest.approx(1.0, abs=1e-12)
    assert np.all(np.diff(f) >= -1e-15)  # monotone: never runs backwards
    # integral of the speed is the distance (trapezoid, independent of the closed form of f)
    assert np.trapezoid(fd, t) == pytest.approx(1.0, rel=1e-7)
    if law != "constant":
        assert fd[0] == pytest.approx(0.0, abs=1e-12) and fd[-1] == pytest.approx(0.0, abs=1e-12)  # rest to rest
        assert fdd[0] == pytest.approx(0.0, abs=1e-12)


def test_smoothstep_integral_and_derivatives_are_consistent():
    u = np.linspace(0, 1, 1001)
    assert np.trapezoid(smoothstep(u), u) == pytest.approx(float(smoothstep(1.0, -1)), rel=1e-6)
    for o in range(3):
        fd = np.gradient(smoothstep(u, o), u)
        np.testing.assert_allclose(fd[2:-2], smoothstep(u, o + 1)[2:-2], atol=1e-3)


def test_circle_at_constant_speed_has_speed_and_centripetal_acceleration():
    r, laps, T = 0.8, 2.0, 10.0
    prim = build_primitive(CircleSpec(C0, r, laps, 0.0, 1, T, TimingSpec("constant")), np.zeros(3))
    k = prim.evaluate(np.linspace(0, T, 500))
    v = 2 * math.pi * r * laps / T
    np.testing.assert_allclose(np.linalg.norm(k.velocity, axis=1), v, rtol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(k.acceleration, axis=1), v**2 / r, rtol=1e-12)
    # acceleration points to the centre; the path keeps its height
    inward = C0 - k.position
    np.testing.assert_allclose(k.acceleration, inward / r * v**2 / r, atol=1e-12)
    np.testing.assert_allclose(np.linalg.norm(k.position[:, :2] - C0[:2], axis=1), r, rtol=1e-12)
    assert np.all(k.position[:, 2] == C0[2])


@pytest.mark.parametrize("direction", [1, -1])
def test_rectangle_path_closes_stays_on_outline_and_has_right_length(direction):
    a, b, rc = 2.0, 1.0, 0.25
    spec = RectangleSpec(np.zeros(3), np.array([a, b]), rc, 1.0, direction, 10.0, TimingSpec("constant"))
    k = build_primitive(spec, np.zeros(3)).evaluate(np.linspace(0, 10.0, 20001))
    np.testing.assert_allclose(k.position[0], k.position[-1], atol=1e-12)
    np.testing.assert_allclose(k.position[0], [a / 2, 0, 0], atol=1e-12)
    # polyline length (independent of the closed form) and the bounding box
    seg = np.linalg.norm(np.diff(k.position, axis=0), axis=1).sum()
    assert seg == pytest.approx(2 * (a + b) - (8 - 2 * math.pi) * rc, rel=1e-6)
    assert np.abs(k.position[:, 0]).max() == pytest.approx(a / 2, abs=1e-12)
    assert np.abs(k.position[:, 1]).max() == pytest.approx(b / 2, abs=1e-9)
    # constant speed; curvature only in the corners, equal to 1 / rc there
    np.testing.assert_allclose(np.linalg.norm(k.velocity, axis=1), seg / 10.0, rtol=1e-5)
    acc = np.linalg.norm(k.acceleration, axis=1)
    assert acc.max() == pytest.approx((seg / 10.0) ** 2 / rc, rel=1e-5)
    # first move: clockwise seen from above heads east, counter-clockwise heads west
    assert np.sign(k.velocity[1, 1]) == direction


@pytest.mark.parametrize(
    "text",
    [
        "{primitive: circle, center: [0, 0, -1], radius: 1.0e6, laps: 1000, duration_s: 1.0e-3, timing: minimum-jerk}",
        "{primitive: circle, center: [0, 0, -1], radius: 1.0e-6, duration_s: 2.0e-3, timing: ramp, ramp_s: 1.0e-3}",
        "{primitive: rectangle, center: [0, 0, -1], size: [1.0e6, 1.0e6], corner_radius: 1.0e-6, laps: 1000,"
        " duration_s: 2.0e-3, timing: ramp, ramp_s: 1.0e-3}",
    ],
)
def test_extremes_the_task_reader_accepts_evaluate_finite_without_warnings(text, tmp_path):
    """The task-file floors (schema.MIN_DURATION / MIN_LENGTH) keep every derivative finite (issue 14)."""
    f = tmp_path / "t.yaml"
    f.write_text(f"name: t\ntrajectory: {text}\n", encoding="utf-8")
    spec = load_task_spec(f).trajectory
    prim = build_primitive(spec, np.zeros(3))
    t = np.linspace(prim.start, prim.start + prim.duration, 2001)
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        k = prim.evaluate(t)
    for name in ("position", "velocity", "acceleration", "jerk"):
        assert np.all(np.isfinite(getattr(k, name))), name
