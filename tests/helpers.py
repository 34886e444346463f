"""Helpers shared by the tests (import as ``from tests.helpers import ...``)."""

from __future__ import annotations

import dataclasses
from typing import Any

import numpy as np

from smqtool.model.platform import Frame, Platform, Quadrotor


def make_platform(
    positions: np.ndarray,
    *,
    frame_mass: float = 0.5,
    masses: np.ndarray | None = None,
    joint_axes: np.ndarray | None = None,
    joint_range_deg: float | np.ndarray = 32.0,
    max_thrust: float | np.ndarray = 11.8,
    frame_inertia: np.ndarray | None = None,
) -> Platform:
    """A platform built directly from arrays (no YAML), for property-style tests.

    ``joint_range_deg`` and ``max_thrust`` are one value for every quadrotor or one per quadrotor.
    """
    pos = np.asarray(positions, dtype=float)
    n = pos.shape[0]
    phi = np.broadcast_to(np.asarray(joint_range_deg, dtype=float), (n,))
    lbar = np.broadcast_to(np.asarray(max_thrust, dtype=float), (n,))
    m = np.full(n, 0.6) if masses is None else np.asarray(masses, dtype=float)
    P = np.tile([0.0, 0.0, 1.0], (n, 1)) if joint_axes is None else np.asarray(joint_axes, dtype=float)
    P = P / np.linalg.norm(P, axis=1, keepdims=True)
    quads = tuple(
        Quadrotor(
            f"q{i + 1}",
            pos[i],
            float(m[i]),
            np.diag([0.003, 0.003, 0.006]),
            P[i],
            float(np.radians(phi[i])),
            float(lbar[i]),
        )
        for i in range(n)
    )
    J = np.diag([0.05, 0.05, 0.09]) if frame_inertia is None else frame_inertia
    return Platform(name="test", frame=Frame(frame_mass, J), quadrotors=quads)


def run_both_engines(design: str, task: Any, scenario: Any, plant: str = "rigid", **kw: Any) -> tuple[Any, Any]:
    """The same run with ``engine="python"`` (the reference loop) and ``engine="compiled"``."""
    from smqtool.io import load_design
    from smqtool.simulation import simulate
    from smqtool.trajectory.tasks.task import load_task

    p = load_design(design).platform
    t = load_task(task) if isinstance(task, str) else task
    a = simulate(p, t, scenario, plant=plant, engine="python", **kw)
    b = simulate(p, t, scenario, plant=plant, engine="compiled", **kw)
    return a, b


def assert_same_run(a: Any, b: Any, rtol: float) -> None:
    """Same structure, status and counts; every series and metric within rtol (absolute rtol near zero)."""
    ma, mb = a.metrics.to_dict(), b.metrics.to_dict()
    assert ma.keys() == mb.keys()
    for k in ma:
        if k in ("wall_time_s", "real_time_factor"):
            continue
        va, vb = ma[k], mb[k]
        if isinstance(va, float) or (isinstance(va, list) and va and isinstance(va[0], float)):
            np.testing.assert_allclose(vb, va, rtol=rtol, atol=rtol, err_msg=k)
        else:
            assert va == vb, k
    for f in dataclasses.fields(a.series):
        xa, xb = getattr(a.series, f.name), getattr(b.series, f.name)
        if xa is None:
            assert xb is None, f.name
            continue
        assert xa.shape == xb.shape and xa.dtype == xb.dtype, f.name
        if xa.dtype == bool:
            np.testing.assert_array_equal(xb, xa, err_msg=f.name)
        else:
            np.testing.assert_allclose(xb, xa, rtol=rtol, atol=rtol, err_msg=f.name)
    assert a.quadrotor_names == b.quadrotor_names


def random_design(rng: np.random.Generator, lift_ratio: tuple[float, float] = (0.9, 2.0)) -> Platform:
    """A seeded random design of 3-6 quadrotors (issue 22's distribution).

    Attachment points 0.3-0.9 m from the frame's centre (and within 0.1 m of its plane), joint axes
    within 20 degrees of vertical, joint ranges 15-45 degrees, thrust bounds of random shares whose sum
    is ``lift_ratio`` (drawn uniformly in the interval) times the weight.
    """
    n = int(rng.integers(3, 7))
    r, a, z = rng.uniform(0.3, 0.9, n), rng.uniform(0, 2 * np.pi, n), rng.uniform(-0.1, 0.1, n)
    tilt, az = np.radians(rng.uniform(0, 20, n)), rng.uniform(0, 2 * np.pi, n)
    axes = np.c_[np.sin(tilt) * np.cos(az), np.sin(tilt) * np.sin(az), np.cos(tilt)]
    share = rng.uniform(0.5, 1.5, n)
    weight = (0.5 + 0.6 * n) * 9.81
    lbar = share / share.sum() * rng.uniform(*lift_ratio) * weight
    return make_platform(
        np.c_[r * np.cos(a), r * np.sin(a), z],
        joint_axes=axes,
        joint_range_deg=rng.uniform(15, 45, n),
        max_thrust=lbar,
    )
