"""A platform after some of its quadrotors failed: no thrust, their masses still on the frame.

A failed quadrotor j gives ``Lambda_j = 0`` but stays attached at its joint. The reduced
platform has the remaining quadrotors only (so B(d) (7) loses the column block of j) and a
frame that carries the failed quadrotors as point masses. The frame's CoM is at the body origin
by convention (docs/conventions.md, Section 2), so the body origin moves to the combined CoM of
the frame and the failed quadrotors, and every position is translated with it (axes unchanged).
Mass mbar, the CoM and the locked inertia Jbar (4) are those of the intact platform, and so are
the remaining d_i.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import replace

import numpy as np

from smqtool.errors import ArgumentError
from smqtool.model.platform import Frame, Platform

__all__ = ["with_failed"]


def _point_inertia(m: float, r: np.ndarray) -> np.ndarray:
    """Inertia of a point mass m [kg] at r (3,) about the origin [kg m^2]: ``m (|r|^2 I - r r^T)``."""
    return m * (float(r @ r) * np.eye(3) - np.outer(r, r))


def with_failed(platform: Platform, failed: Sequence[int]) -> Platform:
    """The platform after the quadrotors with indices ``failed`` lost their thrust (module docstring).

    Parameters
    ----------
    platform : Platform
    failed : sequence of int
        Indices (design-file order) of the failed quadrotors; at least one quadrotor must remain.

    Returns
    -------
    Platform
        Named ``"<name> without <q>, <q>"``.

    Raises
    ------
    ArgumentError
        An index out of range, repeated, or no quadrotor left.
    """
    idx = sorted(int(i) for i in failed)
    n = platform.n
    if len(set(idx)) != len(idx) or any(i < 0 or i >= n for i in idx):
        raise ArgumentError("failed", f"quadrotor indices must be distinct and in 0..{n - 1}, got {list(failed)}")
    if len(idx) >= n:
        raise ArgumentError("failed", f"at least one of the {n} quadrotors must remain")
    gone = [platform.quadrotors[i] for i in idx]
    m_o = platform.frame.mass + sum(q.mass for q in gone)
    c = sum((q.mass * q.position for q in gone), np.zeros(3)) / m_o
    J = platform.frame.inertia + sum((_point_inertia(q.mass, q.position) for q in gone), np.zeros((3, 3)))
    J = J - _point_inertia(m_o, c)  # parallel-axis theorem: about the new origin c
    keep = tuple(replace(q, position=q.position - c) for i, q in enumerate(platform.quadrotors) if i not in idx)
    tip = None if platform.tool_tip is None else platform.tool_tip - c
    return Platform(
        name=f"{platform.name} without {', '.join(q.name for q in gone)}",
        frame=Frame(m_o, 0.5 * (J + J.T)),
        quadrotors=keep,
        gravity=platform.gravity,
        tool_tip=tip,
        description=platform.description,
        source=platform.source,
    )
