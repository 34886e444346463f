"""SE(3) tracking control of fully actuated SmQ platforms (Section IV-A, Eq. (20), Theorem 1).

``U = M xi_d_dot + C xi_d - k_v e_xi - grad(Phi)^T + G - F_e`` with the potential
``Phi = 1/2 k_x |e_x|^2 + k_r Psi_R``, ``Psi_R = 1/2 tr(eta - eta R_d^T R_o)``.

Differences to the paper
------------------------
The paper prints the one-form as ``[I 0; -S(d_e) I] [k_x R^T e_x; k_r (...)^vee]``.
Differentiating Phi along (18) gives ``[I 0; +S(d_e) I]`` (the transpose of the
``[I -S(d_e)]`` map of (35), which the S2Q section uses consistently); we use
the latter, and a test checks ``dPhi/dt = grad(Phi) . (xi - xi_d)`` by finite
differences. The two agree when the tracked point is the CoM (d_e = 0).

The paper's attitude part of the one-form, ``k_r (eta R_d^T R_o - R_o^T R_d eta)^vee``,
is twice the derivative of its own ``k_r Psi_R`` with the factor 1/2 in Psi_R;
we keep Psi_R as printed and use ``1/2 k_r (...)^vee`` (as Lee et al. do), so that
the Lyapunov function V of Theorem 1 decreases as ``dV/dt = -k_v |e_xi|^2``.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from smqtool.control._se3_kernel import se3_control
from smqtool.control.records import LAW_SE3, ControllerData, controller_data
from smqtool.control.signals import FrameState, ReferenceSample
from smqtool.geometry.so3 import cross3, hat, vee3
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["Gains", "ControlOutput", "SE3Controller", "desired_twist"]

_ZERO6 = np.zeros(6)


@dataclass(frozen=True)
class Gains:
    """Controller gains (Eqs. (20), (37)).

    Attributes
    ----------
    k_x : float
        Position stiffness [N/m].
    k_r : float
        Attitude stiffness [N m] (S3Q: scales Psi_R; S2Q: scales 1 - r_d.r_e).
    k_v : float
        Damping on e_xi (same numeric gain on the force and moment rows, as in (20)) [N s/m | N m s].
    eta : ndarray, shape (3,)
        Distinct positive weights of Psi_R (S3Q only) [-].
    """

    k_x: float = 20.0
    k_r: float = 12.0
    k_v: float = 6.0
    eta: FloatArray = field(default_factory=lambda: np.array([1.0, 1.1, 1.2]))


@dataclass(frozen=True)
class ControlOutput:
    """One evaluation of a tracking controller.

    Attributes
    ----------
    U : ndarray, shape (6,)
        Commanded wrench [u_f; u_tau], F_O at x_c [N, N m].
    V : float
        Lyapunov function value (Theorem 1 or 2) [J].
    e_x : ndarray, shape (3,)
        Tracked-point position error x_e - x_d, F_W [m].
    e_att : float
        Attitude error angle [rad]: angle of R_d^T R_o (S3Q) or between r_e and r_d (S2Q).
    dissipation : float
        ``k_v |e|^2`` [W]: minus the rate of V that the theorem predicts for the ideal
        closed loop (e = e_xi for (21), e = e_a for (38)).
    """

    U: FloatArray
    V: float
    e_x: FloatArray
    e_att: float
    dissipation: float


def desired_twist(
    R: FloatArray,
    w: FloatArray,
    Rd: FloatArray,
    vd_w: FloatArray,
    ad_w: FloatArray,
    wd: FloatArray,
    wd_dot: FloatArray,
    d_e: FloatArray,
) -> tuple[FloatArray, FloatArray]:
    """xi_d and its time derivative along the actual attitude (Section IV-A).

    ``xi_d = [S(d_e) R^T R_d w_d + R^T x_d_dot; R^T R_d w_d]``; with A = R^T R_d,
    ``A_dot = -S(w) A + A S(w_d)``.

    Parameters
    ----------
    R : ndarray, shape (3, 3)
        Actual attitude R_o.
    w : ndarray, shape (3,)
        Actual body rate omega_o, F_O [rad/s].
    Rd : ndarray, shape (3, 3)
    vd_w, ad_w : ndarray, shape (3,)
        x_d_dot, x_d_ddot in F_W [m/s, m/s^2] (note R_d v_d = x_d_dot, Eq. (19)).
    wd, wd_dot : ndarray, shape (3,)
        omega_d and its derivative, F_D [rad/s, rad/s^2].
    d_e : ndarray, shape (3,)
        Tracked point from the CoM, F_O [m].

    Returns
    -------
    xi_d, xi_d_dot : ndarray, shape (6,)
    """
    A = R.T @ Rd
    wdo = A @ wd
    wdo_dot = -cross3(w, wdo) + A @ wd_dot
    vw = R.T @ vd_w
    vw_dot = -cross3(w, vw) + R.T @ ad_w
    xi_d = np.concatenate([cross3(d_e, wdo) + vw, wdo])
    xi_d_dot = np.concatenate([cross3(d_e, wdo_dot) + vw_dot, wdo_dot])
    return xi_d, xi_d_dot


class SE3Controller:
    """Eq. (20) for any rank-6 design; the model may differ from the plant (mismatch studies).

    Parameters
    ----------
    platform : Platform
        The controller's model (mbar, Jbar, g).
    gains : Gains
    d_e : ndarray, shape (3,)
        Tracked point from the system CoM, F_O [m] (zero for CoM tracking).
    """

    def __init__(self, platform: Platform, gains: Gains, d_e: FloatArray) -> None:
        self.platform = platform
        self.gains = gains
        self.d_e = np.asarray(d_e, dtype=float)
        self._M = platform.M
        self._eta = np.diag(np.asarray(gains.eta, dtype=float))
        self._Sde = hat(self.d_e)
        self._data = controller_data(LAW_SE3, platform, gains, self.d_e)

    def kernel_data(self) -> ControllerData:
        """The record of this law in the compiled closed loop (:mod:`smqtool.control.records`)."""
        return self._data

    def potential(self, x_c: FloatArray, R: FloatArray, xd: FloatArray, Rd: FloatArray) -> float:
        """Phi = 1/2 k_x |e_x|^2 + k_r 1/2 tr(eta - eta R_d^T R) [J]."""
        e_x = x_c + R @ self.d_e - xd
        return float(
            0.5 * self.gains.k_x * e_x @ e_x + self.gains.k_r * 0.5 * np.trace(self._eta - self._eta @ Rd.T @ R)
        )

    def grad_potential(self, x_c: FloatArray, R: FloatArray, xd: FloatArray, Rd: FloatArray) -> FloatArray:
        """One-form grad(Phi)^T, shape (6,), such that dPhi/dt = grad(Phi) . (xi - xi_d)."""
        g = self.gains
        e_x = x_c + R @ self.d_e - xd
        fx = g.k_x * (R.T @ e_x)
        E = Rd.T @ R
        fr = 0.5 * g.k_r * vee3(self._eta @ E - E.T @ self._eta)
        return np.concatenate([fx, self._Sde @ fx + fr])

    def control(self, state: FrameState, ref: ReferenceSample) -> tuple[FloatArray, float, float]:
        """(U, V, dissipation) of Eq. (20) for a (measured) state and a reference sample (compiled kernel).

        U is shape (6,), F_O at x_c [N, N m]; V [J]; dissipation ``k_v |e_xi|^2`` [W].
        """
        U, V, diss = se3_control(
            state.x, state.R, np.concatenate([state.v, state.w]), ref.x, ref.v, ref.a, ref.R, ref.w, ref.w_dot,
            self._data, _ZERO6 if ref.F_e is None else ref.F_e,
        )  # fmt: skip
        return U, float(V), float(diss)

    def fast(
        self,
        x_c: FloatArray,
        R: FloatArray,
        xi: FloatArray,
        xd: FloatArray,
        vd_w: FloatArray,
        ad_w: FloatArray,
        Rd: FloatArray,
        wd: FloatArray,
        wd_dot: FloatArray,
        F_e: FloatArray | None = None,
    ) -> tuple[FloatArray, float, float]:
        """(U, V, dissipation) of Eq. (20) through the compiled kernel (the simulation's hot path)."""
        Fe = _ZERO6 if F_e is None else F_e
        U, V, diss = se3_control(x_c, R, xi, xd, vd_w, ad_w, Rd, wd, wd_dot, self._data, Fe)
        return U, float(V), float(diss)

    def __call__(
        self,
        x_c: FloatArray,
        R: FloatArray,
        xi: FloatArray,
        xd: FloatArray,
        vd_w: FloatArray,
        ad_w: FloatArray,
        Rd: FloatArray,
        wd: FloatArray,
        wd_dot: FloatArray,
        F_e: FloatArray | None = None,
    ) -> ControlOutput:
        """Evaluate Eq. (20).

        Parameters
        ----------
        x_c : ndarray, shape (3,)
            System CoM position, F_W [m].
        R : ndarray, shape (3, 3)
            Frame attitude R_o.
        xi : ndarray, shape (6,)
            [v_c; omega_o], F_O [m/s, rad/s].
        xd, vd_w, ad_w : ndarray, shape (3,)
            Desired tracked point and derivatives, F_W.
        Rd, wd, wd_dot
            Desired attitude, rate and acceleration (F_D).
        F_e : ndarray, shape (6,), optional
            Expected external wrench at x_c, F_O (feed-forward), zero by default.
        """
        p = self.platform
        w = xi[3:]
        xi_d, xi_d_dot = desired_twist(R, w, Rd, vd_w, ad_w, wd, wd_dot, self.d_e)
        e_xi = xi - xi_d
        # C(omega) xi_d with C = blkdiag(S(mbar w), -S(Jbar w)) (Eq. (4))
        C_xi_d = np.concatenate([p.mbar * cross3(w, xi_d[:3]), -cross3(p.Jbar @ w, xi_d[3:])])
        grad = self.grad_potential(x_c, R, xd, Rd)
        U = self._M @ xi_d_dot + C_xi_d - self.gains.k_v * e_xi - grad + p.G(R)
        if F_e is not None:
            U = U - F_e
        V = self.potential(x_c, R, xd, Rd) + 0.5 * float(e_xi @ self._M @ e_xi)
        e_x = x_c + R @ self.d_e - xd
        c = np.clip(0.5 * (np.trace(Rd.T @ R) - 1.0), -1.0, 1.0)
        diss = self.gains.k_v * float(e_xi @ e_xi)
        return ControlOutput(U=U, V=V, e_x=e_x, e_att=float(np.arccos(c)), dissipation=diss)
