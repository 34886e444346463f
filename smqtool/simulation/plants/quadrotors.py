"""The ``quadrotors`` plant's actuators: attitude dynamics (8), low-level control, thrust lag, joint stops.

Each quadrotor i tracks the attitude that points its thrust along ``R_o Lambda_i``
(Appendix, Eq. (46)): with its current yaw kept, ``Lambda_hat = R_e3(yaw)^T R_o
Lambda_i / |Lambda_i|``, roll ``= -asin(Lambda_hat_2)``, pitch
``= atan2(Lambda_hat_1, Lambda_hat_3)``. A geometric PD attitude loop
(``tau = -K_R e_R - K_w omega + omega x J omega``, natural frequency ``bandwidth``
and damping ratio ``damping`` per axis) drives the attitude dynamics (8); the
thrust magnitude follows ``|Lambda_i|`` through a first-order lag, saturated at
lambda_bar_i. The thrust vector on the frame is ``lambda_i R_o^T R_i e3``.

Differences to the paper
------------------------
The joint stop is modelled kinematically: when a quadrotor's thrust axis leaves
its cone, its attitude is rotated back onto the cone's boundary and the
angular-velocity component that drives it outward is removed. Each such step is
counted and reported as a joint-stop event. The paper's prototypes use the
vendor's onboard attitude loop; ours is a stand-in with stated bandwidth.
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from smqtool.geometry.so3 import exp_so3, rot_from_ypr, vee
from smqtool.model.platform import Platform
from smqtool.simulation.kernels.quadrotors import quad_bank_step

FloatArray = NDArray[np.float64]

__all__ = ["QuadrotorBank", "commanded_attitude"]

E3 = np.array([0.0, 0.0, 1.0])


def commanded_attitude(R_o: FloatArray, Lambda_i: FloatArray, yaw: float) -> FloatArray:
    """Attitude command of Eq. (46) for one quadrotor, shape (3, 3).

    Parameters
    ----------
    R_o : ndarray, shape (3, 3)
        Frame attitude.
    Lambda_i : ndarray, shape (3,)
        Desired thrust vector, F_O [N] (non-zero).
    yaw : float
        Yaw kept for the quadrotor [rad] (free, Appendix).
    """
    cz, sz = np.cos(yaw), np.sin(yaw)
    Rz = np.array([[cz, -sz, 0.0], [sz, cz, 0.0], [0.0, 0.0, 1.0]])
    lh = Rz.T @ (R_o @ Lambda_i) / np.linalg.norm(Lambda_i)
    roll = -np.arcsin(np.clip(lh[1], -1.0, 1.0))
    pitch = np.arctan2(lh[0], lh[2])
    return rot_from_ypr(yaw, pitch, roll)


@dataclass
class QuadrotorBank:
    """Mutable state of the n quadrotors of the ``quadrotors`` plant.

    Attributes
    ----------
    R : ndarray, shape (n, 3, 3)
        Quadrotor attitudes R_i (F_i -> F_W).
    w : ndarray, shape (n, 3)
        Body rates omega_i, F_i [rad/s].
    thrust : ndarray, shape (n,)
        Thrust magnitudes lambda_i [N].
    stop_steps : ndarray, shape (n,)
        Integration steps each quadrotor spent on its joint stop.
    saturated_steps : int
        Steps with some commanded thrust above lambda_bar.
    """

    platform: Platform
    bandwidth: float
    damping: float
    thrust_lag: float
    R: FloatArray = field(init=False)
    w: FloatArray = field(init=False)
    thrust: FloatArray = field(init=False)
    stop_steps: FloatArray = field(init=False)
    saturated_steps: int = 0

    def reset(self, R_o: FloatArray, Lambda: FloatArray) -> None:
        """Start aligned with the thrust vectors Lambda (n, 3) at rest."""
        n = self.platform.n
        self.R = np.array([commanded_attitude(R_o, Lambda[i], 0.0) for i in range(n)])
        self.w = np.zeros((n, 3))
        self.thrust = np.linalg.norm(Lambda, axis=1)
        self.stop_steps = np.zeros(n, dtype=int)

    def thrust_vectors(self, R_o: FloatArray) -> FloatArray:
        """Lambda_i = lambda_i R_o^T R_i e3, shape (n, 3), F_O [N]."""
        return self.thrust[:, None] * np.einsum("ji,njk,k->ni", R_o, self.R, E3)

    def step(self, h: float, R_o: FloatArray, Lambda_cmd: FloatArray) -> None:
        """Advance the quadrotors by h [s] under the thrust command (n, 3) [N], held over the step.

        Runs the compiled kernel; :meth:`step_reference` is the same maths in numpy (tested equal).
        """
        p = self.platform
        if not hasattr(self, "_J"):
            self._J = np.array([q.inertia for q in p.quadrotors])
            self._Jinv = np.linalg.inv(self._J)
        sat, stops = quad_bank_step(
            self.R, self.w, self.thrust, self._J, self._Jinv, np.ascontiguousarray(Lambda_cmd, dtype=float), R_o,
            p.max_thrust, p.p, p.joint_range, self.bandwidth, self.damping, self.thrust_lag, h,
        )  # fmt: skip
        self.saturated_steps += int(sat)
        self.stop_steps += stops.astype(int)

    def step_reference(self, h: float, R_o: FloatArray, Lambda_cmd: FloatArray) -> None:
        """Numpy version of :meth:`step` (readable reference)."""
        p = self.platform
        wn, z = self.bandwidth, self.damping
        lam_c = np.linalg.norm(Lambda_cmd, axis=1)
        if np.any(lam_c > p.max_thrust * (1 + 1e-9)):
            self.saturated_steps += 1
        lam_c = np.minimum(lam_c, p.max_thrust)
        for i, q in enumerate(p.quadrotors):
            J = q.inertia
            yaw = float(np.arctan2(self.R[i, 1, 0], self.R[i, 0, 0]))
            Rc = commanded_attitude(R_o, Lambda_cmd[i], yaw) if lam_c[i] > 1e-9 else self.R[i]

            def wdot(Ri: FloatArray, wi: FloatArray, Rc: FloatArray = Rc, J: FloatArray = J) -> FloatArray:
                # Eq. (8): J w_dot + w x J w = tau, with tau = -K_R e_R - K_w w + w x J w
                eR = 0.5 * vee(Rc.T @ Ri - Ri.T @ Rc)
                tau = -(wn * wn) * (J @ eR) - 2 * z * wn * (J @ wi) + np.cross(wi, J @ wi)
                return np.asarray(np.linalg.solve(J, tau - np.cross(wi, J @ wi)), dtype=float)

            # RK4 on the rates with exponential-map attitude updates (first-order dexp, step << 1/bandwidth)
            Ri, wi = self.R[i], self.w[i]
            k1 = wdot(Ri, wi)
            k2 = wdot(Ri @ exp_so3(0.5 * h * wi), wi + 0.5 * h * k1)
            w2 = wi + 0.5 * h * k1
            k3 = wdot(Ri @ exp_so3(0.5 * h * w2), wi + 0.5 * h * k2)
            w3 = wi + 0.5 * h * k2
            k4 = wdot(Ri @ exp_so3(h * w3), wi + h * k3)
            w4 = wi + h * k3
            self.R[i] = Ri @ exp_so3(h / 6 * (wi + 2 * w2 + 2 * w3 + w4))
            self.w[i] = wi + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
        # first-order thrust lag, exact discretisation
        a = np.exp(-h / self.thrust_lag)
        self.thrust = a * self.thrust + (1 - a) * lam_c
        self._joint_stops(R_o)

    def _joint_stops(self, R_o: FloatArray) -> None:
        p = self.platform
        for i in range(p.n):
            b = R_o.T @ self.R[i] @ E3  # thrust axis in F_O
            c = float(np.clip(b @ p.p[i], -1.0, 1.0))
            ang = float(np.arccos(c))
            if ang <= p.joint_range[i]:
                continue
            self.stop_steps[i] += 1
            axis = np.cross(b, p.p[i])
            na = np.linalg.norm(axis)
            axis = axis / na if na > 1e-12 else np.array([1.0, 0.0, 0.0])
            # rotate back onto the boundary about 'axis' (F_O), i.e. by (ang - phi) towards p
            corr = R_o @ exp_so3(axis * (ang - p.joint_range[i])) @ R_o.T
            self.R[i] = corr @ self.R[i]
            # remove the outward angular-velocity component (about -axis, in F_i)
            a_i = self.R[i].T @ (R_o @ axis)
            out = float(self.w[i] @ a_i)
            if out < 0:
                self.w[i] = self.w[i] - out * a_i
