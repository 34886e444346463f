"""Tracking in R^3 x S^2 for two-quadrotor (rank-5) platforms (Section V, Eqs. (31)-(39)).

Passive decomposition: ``xi = Delta nu``, ``U = Omega^T u`` with
``Delta_u = [S(d_1) d_2; d_2 - d_1]`` (Eq. (32)) spanning null(B^T),
``Omega_a^T`` an orthonormal basis of range(B),
``Delta_a = M^-1 Omega_a^T (Omega_a M^-1 Omega_a^T)^-1`` and
``Omega_u^T = M Delta_u (Delta_u^T M Delta_u)^-1``. The control (37) acts on the
fully actuated nu_a dynamics (33); the unactuated roll nu_u (34) is left to
its internal (pendulum-like) dynamics (Lemma 1).

Differences to the paper
------------------------
* ``Omega_a^T`` is any basis of span[B]; we take the orthonormal one from the SVD
  of B, so ``u_a`` is expressed in that basis.
* Eq. (35) prints ``S_bar = [I -S(d_e); 0 -S(r_e^o)]``, but the line above it in
  the paper, ``dPhi/dt = ... + k_r r_d^T R_o S(r_e^o) e_omega``, and a direct
  differentiation give ``+S(r_e^o)`` in the second block; with the printed sign
  the pointing loop is destabilising (the simulation diverges). We use
  ``S_bar = [I -S(d_e); 0 S(r_e^o)]``; a test checks
  ``dPhi/dt = grad(Phi) . (nu_a - nu_ad)`` (36) by finite differences. ``S_bar
  Delta_u = 0`` holds with either sign since ``r_e`` is parallel to ``d_2 - d_1``.
"""

from __future__ import annotations

from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.control.records import LAW_S2Q, ControllerData, controller_data
from smqtool.control.se3 import ControlOutput, Gains, desired_twist
from smqtool.control.signals import FrameState, ReferenceSample
from smqtool.errors import DesignError
from smqtool.geometry.so3 import cross3, hat
from smqtool.model.decomposition import PassiveDecomposition
from smqtool.model.platform import Platform

FloatArray = NDArray[np.float64]

__all__ = ["PassiveDecomposition", "S2QController"]


class S2QController:
    """Eq. (37): pointing-direction and tool-tip tracking for an S2Q platform.

    Parameters
    ----------
    platform : Platform
        Controller model; two attachment points (rank 5).
    gains : Gains
        k_x, k_r, k_v (eta unused).
    d_e : ndarray, shape (3,)
        Tool tip from the CoM, F_O [m]; must lie on the line of the bar (Eq. (17)).
    """

    def __init__(self, platform: Platform, gains: Gains, d_e: FloatArray) -> None:
        self.platform = platform
        self.gains = gains
        self.d_e = np.asarray(d_e, dtype=float)
        self.pd = PassiveDecomposition(platform)
        r = self.pd.r_e
        off = float(np.linalg.norm(cross3(r, self.d_e - platform.d[0])))
        if off > 1e-6 * float(np.linalg.norm(platform.d[-1] - platform.d[0])):
            what = "the tracked point (tool tip)" if np.any(self.d_e) else "the system CoM (the tracked point)"
            raise DesignError(
                platform.source or platform.name,
                "tool_tip" if np.any(self.d_e) else "quadrotors",
                f"{what} is {off:.3g} m off the line of the quadrotors: S2Q tracking needs it on that line "
                "(Eq. (17), Theorem 2)",
            )
        # S_bar = [I -S(d_e); 0 +S(r_e)] (Eq. (35), sign of the second block corrected; module docstring)
        Sb = np.zeros((6, 6))
        Sb[:3, :3] = np.eye(3)
        Sb[:3, 3:] = -hat(self.d_e)
        Sb[3:, 3:] = hat(r)
        self._SbDa = Sb @ self.pd.Delta_a
        self._M = platform.M

    def kernel_data(self) -> ControllerData:
        """The record of this law in the compiled closed loop (:mod:`smqtool.control.records`)."""
        return controller_data(LAW_S2Q, self.platform, self.gains, self.d_e, self.packed())

    def packed(self) -> tuple[FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray, FloatArray]:
        """The constant matrices of the compiled law (:func:`smqtool.control._s2q_kernel.s2q_control`), contiguous.

        Omega_a^T (6, 5), Delta_a (6, 5), S_bar Delta_a (6, 5), M_a (5, 5), Omega_u (6,), Delta_u (6,), r_e (3,).
        """
        pd = self.pd
        mats = (pd.Omega_a.T, pd.Delta_a, self._SbDa, pd.M_a, pd.Omega_u.reshape(-1), pd.Delta_u[:, 0], pd.r_e)
        return tuple(np.ascontiguousarray(a, dtype=np.float64) for a in mats)  # type: ignore[return-value]

    def potential(self, x_c: FloatArray, R: FloatArray, xd: FloatArray, Rd: FloatArray) -> float:
        """Phi = 1/2 k_x |e_x|^2 + k_r (1 - r_d^w . r_e^w) [J]."""
        e_x = x_c + R @ self.d_e - xd
        r = self.pd.r_e
        return float(0.5 * self.gains.k_x * e_x @ e_x + self.gains.k_r * (1.0 - (Rd @ r) @ (R @ r)))

    def grad_potential(self, x_c: FloatArray, R: FloatArray, xd: FloatArray, Rd: FloatArray) -> FloatArray:
        """grad(Phi), shape (5,), with dPhi/dt = grad(Phi) . (nu_a - nu_ad) (Eq. (36))."""
        e_x = x_c + R @ self.d_e - xd
        r_d = Rd @ self.pd.r_e
        return np.asarray(np.concatenate([self.gains.k_x * (R.T @ e_x), self.gains.k_r * (R.T @ r_d)]) @ self._SbDa)

    def control(self, state: FrameState, ref: ReferenceSample) -> tuple[FloatArray, float, float]:
        """(U, V, dissipation) of Eq. (37) for a (measured) state and a reference sample; as
        :meth:`SE3Controller.control`."""
        out = self(state.x, state.R, np.concatenate([state.v, state.w]), ref.x, ref.v, ref.a, ref.R, ref.w,
                   ref.w_dot, ref.F_e)  # fmt: skip
        return out.U, out.V, out.dissipation

    def fast(self, *args: Any, **kwargs: Any) -> tuple[FloatArray, float, float]:
        """(U, V, dissipation) of :meth:`__call__`; the interface of :meth:`SE3Controller.fast` (numpy here)."""
        out = self(*args, **kwargs)
        return out.U, out.V, out.dissipation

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
        """Evaluate Eq. (37) and return U = Omega_a^T u_a (u_u = 0). Arguments as :class:`SE3Controller`."""
        p, pd, g = self.platform, self.pd, self.gains
        w = xi[3:]
        xi_d, xi_d_dot = desired_twist(R, w, Rd, vd_w, ad_w, wd, wd_dot, self.d_e)
        nu_a, nu_u = pd.Omega_a @ xi, (pd.Omega_u @ xi).item()
        nu_ad, nu_ad_dot = pd.Omega_a @ xi_d, pd.Omega_a @ xi_d_dot
        C = p.C(w)
        Ca = pd.Delta_a.T @ C @ pd.Delta_a
        Cau = pd.Delta_a.T @ C @ pd.Delta_u[:, 0]
        G = p.G(R)
        e_x = x_c + R @ self.d_e - xd
        r_d = Rd @ pd.r_e
        grad = self.grad_potential(x_c, R, xd, Rd)
        e_a = nu_a - nu_ad
        u_a = Cau * nu_u + pd.Delta_a.T @ G + pd.M_a @ nu_ad_dot + Ca @ nu_ad - g.k_v * e_a - grad
        if F_e is not None:
            u_a = u_a - pd.Delta_a.T @ F_e
        U = pd.Omega_a.T @ u_a
        V = self.potential(x_c, R, xd, Rd) + 0.5 * float(e_a @ pd.M_a @ e_a)
        c = float(np.clip((R @ pd.r_e) @ r_d, -1.0, 1.0))
        diss = g.k_v * float(e_a @ e_a)
        return ControlOutput(U=U, V=V, e_x=e_x, e_att=float(np.arccos(c)), dissipation=diss)
