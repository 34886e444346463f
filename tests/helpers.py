"""Helpers shared by the tests (import as ``from tests.helpers import ...``)."""

from __future__ import annotations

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
