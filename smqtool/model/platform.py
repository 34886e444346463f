"""Frozen dataclasses for an SmQ platform and its reduced dynamics (Section II-B).

All vectors are in the frame body frame F_O, whose origin is the frame's own
centre of mass (paper, Eq. (1)); NED axes (docs/conventions.md, Section 1).
"""

from __future__ import annotations

from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.geometry.so3 import hat
from smqtool.model.actuation import ActuationAnalysis, analyse_actuation

FloatArray = NDArray[np.float64]

__all__ = ["Quadrotor", "Frame", "Platform"]

E3 = np.array([0.0, 0.0, 1.0])


@dataclass(frozen=True)
class Quadrotor:
    """One quadrotor on its passive spherical joint.

    Parameters
    ----------
    name : str
    position : ndarray, shape (3,)
        Joint / quadrotor CoM position x_i^o, frame F_O [m].
    mass : float
        m_i [kg].
    inertia : ndarray, shape (3, 3)
        J_i about the quadrotor's CoM, its own body frame F_i [kg m^2]. Used
        only by the quadrotor attitude dynamics (8); it does not enter Jbar.
    joint_axis : ndarray, shape (3,)
        Unit centre axis p_i of the joint cone, frame F_O (normalised on load).
    joint_range : float
        Half-angle phi_i of the joint cone (2) [rad], in (0, pi/2).
    max_thrust : float
        Thrust bound lambda_bar_i [N].
    joint_offset : float
        Joint centre to quadrotor CoM along the thrust axis [m]; + = joint above
        the CoM (NED). Only the MuJoCo model uses it; Eq. (4) assumes 0.
    joint_friction : float
        Dry friction of each joint hinge [N m]; only the MuJoCo model uses it.
    """

    name: str
    position: FloatArray
    mass: float
    inertia: FloatArray
    joint_axis: FloatArray
    joint_range: float
    max_thrust: float
    joint_offset: float = 0.0
    joint_friction: float = 0.0


@dataclass(frozen=True)
class Frame:
    """The rigid frame (or tool) carried by the quadrotors.

    Parameters
    ----------
    mass : float
        m_o [kg].
    inertia : ndarray, shape (3, 3)
        J_o about the frame's CoM, frame F_O [kg m^2].
    """

    mass: float
    inertia: FloatArray


@dataclass(frozen=True, eq=False)
class Platform:
    """An SmQ platform: a frame and n >= 1 quadrotors (paper, Section II).

    Derived quantities (mass properties, B(d)) are computed once and cached.

    Parameters
    ----------
    name : str
    frame : Frame
    quadrotors : tuple of Quadrotor
    gravity : float
        g [m/s^2], acting along +e3 of F_W (NED).
    tool_tip : ndarray, shape (3,) or None
        Tool-tip position x_e^o, frame F_O [m]; None when the design has no tool.
    description : str
    """

    name: str
    frame: Frame
    quadrotors: tuple[Quadrotor, ...]
    gravity: float = 9.81
    tool_tip: FloatArray | None = None
    description: str = ""
    source: str = field(default="", compare=False)

    # ---- sizes and stacked parameters -------------------------------------------------
    @property
    def n(self) -> int:
        """Number of quadrotors n."""
        return len(self.quadrotors)

    @cached_property
    def x(self) -> FloatArray:
        """x_i^o, shape (n, 3): attachment points, frame F_O [m]."""
        return np.array([q.position for q in self.quadrotors], dtype=float)

    @cached_property
    def p(self) -> FloatArray:
        """p_i, shape (n, 3): unit joint axes, frame F_O."""
        return np.array([q.joint_axis for q in self.quadrotors], dtype=float)

    @cached_property
    def joint_range(self) -> FloatArray:
        """phi_i, shape (n,): joint-cone half-angles [rad]."""
        return np.array([q.joint_range for q in self.quadrotors], dtype=float)

    @cached_property
    def max_thrust(self) -> FloatArray:
        """lambda_bar_i, shape (n,): thrust bounds [N]."""
        return np.array([q.max_thrust for q in self.quadrotors], dtype=float)

    @cached_property
    def masses(self) -> FloatArray:
        """m_i, shape (n,): quadrotor masses [kg]."""
        return np.array([q.mass for q in self.quadrotors], dtype=float)

    # ---- mass properties, Eq. (4) ---------------------------------------------------------
    @cached_property
    def mbar(self) -> float:
        """Total mass mbar = m_o + sum m_i [kg] (Eq. (4))."""
        return float(self.frame.mass + self.masses.sum())

    @cached_property
    def x_c(self) -> FloatArray:
        """System CoM x_c^o = sum m_i x_i^o / mbar, shape (3,), frame F_O [m]."""
        return np.asarray(self.masses @ self.x / self.mbar, dtype=float)

    @cached_property
    def d(self) -> FloatArray:
        """d_i = x_i^o - x_c^o, shape (n, 3): attachment points about the system CoM, F_O [m]."""
        return self.x - self.x_c

    @cached_property
    def d_e(self) -> FloatArray:
        """d_e = x_e^o - x_c^o, shape (3,): tool tip about the system CoM, F_O [m] (Eq. (18)).

        Zero (the CoM itself) when the design has no tool tip.
        """
        if self.tool_tip is None:
            return np.zeros(3)
        return np.asarray(self.tool_tip - self.x_c, dtype=float)

    @cached_property
    def Jbar(self) -> FloatArray:
        """Locked inertia about x_c, shape (3, 3), F_O [kg m^2] (Eq. (4)).

        ``Jbar = J_o - sum_i m_i S(x_i^o) S(x_i^o - x_c^o)``: the frame plus the
        quadrotors as point masses; the quadrotors' own inertias do not enter
        because they turn freely on their joints (docs/conventions.md, Section 2).
        """
        S = hat(self.x)
        Sd = hat(self.d)
        J = self.frame.inertia - np.einsum("i,ijk,ikl->jl", self.masses, S, Sd)
        return np.asarray(0.5 * (J + J.T), dtype=float)

    @cached_property
    def M(self) -> FloatArray:
        """Lumped inertia M = blkdiag(mbar I, Jbar), shape (6, 6) (Eq. (4))."""
        M = np.zeros((6, 6))
        M[:3, :3] = self.mbar * np.eye(3)
        M[3:, 3:] = self.Jbar
        return M

    def C(self, omega: ArrayLike) -> FloatArray:
        """Coriolis matrix C(omega) = blkdiag(S(mbar omega), -S(Jbar omega)), shape (6, 6) (Eq. (4)).

        Parameters
        ----------
        omega : array_like, shape (3,)
            Frame angular velocity omega_o, frame F_O [rad/s].
        """
        w = np.asarray(omega, dtype=float)
        C = np.zeros((6, 6))
        C[:3, :3] = hat(self.mbar * w)
        C[3:, 3:] = -hat(self.Jbar @ w)
        return C

    def G(self, R: ArrayLike | None = None) -> FloatArray:
        """Gravity wrench G(R) = [-mbar g R^T e3; 0], shape (6,), F_O at x_c [N, N m] (Eq. (4)).

        Parameters
        ----------
        R : array_like, shape (3, 3), optional
            Frame attitude R_o (F_O to F_W); identity (level) by default.
        """
        Rm = np.eye(3) if R is None else np.asarray(R, dtype=float)
        out = np.zeros(6)
        out[:3] = -self.mbar * self.gravity * (Rm.T @ E3)
        return out

    # ---- mapping matrix, Eq. (7) ------------------------------------------------------------
    @cached_property
    def B(self) -> FloatArray:
        """Mapping matrix B(d) = [I ... I; S(d_1) ... S(d_n)], shape (6, 3n) (Eq. (7))."""
        Bm = np.zeros((6, 3 * self.n))
        Sd = hat(self.d)
        for i in range(self.n):
            Bm[:3, 3 * i : 3 * i + 3] = np.eye(3)
            Bm[3:, 3 * i : 3 * i + 3] = Sd[i]
        return Bm

    @cached_property
    def actuation(self) -> ActuationAnalysis:
        """Actuation analysis of B(d): rank, Proposition 1, null spaces (computed once per platform)."""
        return analyse_actuation(self)

    @cached_property
    def characteristic_length(self) -> float:
        """L = RMS of |d_i| [m]: the length used to compare torques with forces.

        The hover margin measures wrenches as ``(u_f, u_tau / L)`` so that both
        parts are in newtons. Falls back to 1 m for a single quadrotor at the CoM.
        """
        r = float(np.sqrt(np.mean(np.sum(self.d**2, axis=1))))
        return r if r > 1e-9 else 1.0
