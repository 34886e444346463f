"""The MuJoCo multibody plant: frame, quadrotors on cone-limited spherical joints, attitude loops (stand-alone).

:class:`MujocoPlant` builds the model of :func:`smqtool.simulation.plants.mjcf.platform_to_mjcf`
and advances it at the control rate: :meth:`MujocoPlant.step` holds the
commanded thrust vectors Lambda (F_O) and an external wrench (F_W, at the
system CoM) over ``dt`` and runs ``dt / timestep`` MuJoCo steps, each
``mj_step1`` -> compiled attitude loops (:mod:`smqtool.simulation.kernels.mujoco_controls`)
-> ``mj_step2``. Each quadrotor tracks the attitude of Eq. (46) that points its
thrust along ``R_o Lambda_i`` and sets the thrust magnitude ``min(|Lambda_i|,
lambda_bar_i)``; the frame feels what the joints transmit, including the stops'
torque when a quadrotor is pushed beyond its cone (``docs/mujoco.md``).

State conventions are the ``rigid`` plant's (``smqtool.simulation.kernels.rigid``):
system-CoM position x_c^w (F_W, NED), attitude R_o, CoM velocity v_c and rate
omega_o in F_O, where x_c is the design's system CoM x_c^o, a point fixed in
the frame.

The ``mujoco`` package is optional: it is imported when a plant is built, and
its absence raises ``ArgumentError('--plant', 'needs the mujoco package ...')``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, NamedTuple

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError, InfeasibleError
from smqtool.model.platform import Platform
from smqtool.simulation.kernels.mujoco_controls import GAIN_BANDWIDTH, GAIN_DAMPING, attitude_controls
from smqtool.simulation.plants.mjcf import hinge_angles, hover_thrusts, mjcf_names, neutral_rotation, platform_to_mjcf

FloatArray = NDArray[np.float64]

__all__ = ["INSTALL_HINT", "FrameState", "MujocoKernelData", "MujocoPlant", "MujocoState", "import_mujoco"]


class MujocoKernelData(NamedTuple):
    """The model's layout and the attitude loops' settings, for compiled loops around MuJoCo's step.

    Attributes
    ----------
    ids : ndarray, shape (n, 5), int64
        Per quadrotor: its body, then its thrust, tau_x, tau_y, tau_z actuators.
    frame : int
        The frame's body id.
    hinge_q : ndarray, shape (n, 3), int
        qpos addresses of each joint's tilt_x, tilt_y and yaw hinges.
    lam_bar : ndarray, shape (n,)
        Thrust bounds [N].
    J : ndarray, shape (n, 3, 3)
        Quadrotor inertias [kg m^2] (the attitude loops' model).
    gains : ndarray, shape (2,)
        Attitude-loop natural frequency [rad/s] and damping ratio (entries ``GAIN_BANDWIDTH``,
        ``GAIN_DAMPING`` of :mod:`smqtool.simulation.kernels.mujoco_controls`).
    x_c : ndarray, shape (3,)
        System CoM in the frame's body frame, F_O [m].
    limit_tendon : int
        MuJoCo's constraint type of a tendon limit (a joint on its stop).
    """

    ids: NDArray[np.int64]
    frame: int
    hinge_q: NDArray[np.int64]
    lam_bar: FloatArray
    J: FloatArray
    gains: FloatArray
    x_c: FloatArray
    limit_tendon: int


#: How to install the MuJoCo plant's dependency: the ``mujoco`` extra (pyproject.toml), or the package itself.
INSTALL_HINT = 'pip install "smqtool[mujoco]" (from a source tree: pip install ".[mujoco]"; or pip install mujoco)'


def import_mujoco() -> Any:
    """The ``mujoco`` module, or ArgumentError naming the package and the command that installs it."""
    try:
        import mujoco
    except ImportError:  # pragma: no cover - exercised only without mujoco
        raise ArgumentError("--plant", f"mujoco needs the mujoco package: {INSTALL_HINT}") from None
    return mujoco


@dataclass(frozen=True)
class MujocoState:
    """Plant state after a step.

    Attributes
    ----------
    t : float
        MuJoCo time [s].
    frame : FrameState
    thrust_vectors : ndarray, shape (n, 3)
        Actual thrust vectors Lambda_i = lambda_i R_o^T R_i e3, F_O [N] (lambda_i
        the thrust actuator's force, after its lag).
    tilt : ndarray, shape (n,)
        Angle between each thrust axis and its joint axis, ``acos(cos q1 cos q2)`` [rad].
    on_stop : ndarray of bool, shape (n,)
        Whether a cone tendon limit of the joint was in the last step's constraints.
    stop_torque : ndarray, shape (n, 3)
        Torque the stop exerted on quadrotor i in the last step, about its joint
        centre, F_O [N m] (the frame feels the opposite); from the tendon-limit
        forces ``efc_force``.
    """

    t: float
    frame: FrameState
    thrust_vectors: FloatArray
    tilt: FloatArray
    on_stop: NDArray[np.bool_]
    stop_torque: FloatArray


class MujocoPlant:
    """MuJoCo model of a platform with per-quadrotor attitude loops.

    Parameters
    ----------
    platform : Platform
    bandwidth : float
        Attitude-loop natural frequency [rad/s] (as the ``quadrotors`` plant's).
    damping : float
        Attitude-loop damping ratio.
    **mjcf : Any
        Options of :func:`~smqtool.simulation.plants.mjcf.platform_to_mjcf`
        (joint_offset, joint_friction, thrust_lag, solref_stop, cone_sides,
        cone_fit, timestep, fixed_frame, mass_scale, inertia_scale); the joint
        offset and friction default to the design file's. The attitude loops
        use the design's quadrotor inertias J_i, which a mismatch leaves as
        they are (:mod:`smqtool.simulation.plants.mjcf_masses`).

    Attributes
    ----------
    model, data : mujoco.MjModel, mujoco.MjData
        The MuJoCo objects (read them freely; :meth:`reset` re-initialises ``data``).

    Notes
    -----
    The plant starts as :meth:`reset` with no arguments leaves it (level hover);
    for a design that cannot hover it starts in MuJoCo's neutral pose with zero
    controls instead, and :meth:`reset` needs an explicit ``Lambda``.
    """

    def __init__(self, platform: Platform, *, bandwidth: float = 40.0, damping: float = 0.8, **mjcf: Any) -> None:
        if not (math.isfinite(bandwidth) and bandwidth > 0 and math.isfinite(damping) and damping > 0):
            raise ArgumentError("bandwidth/damping", f"must be > 0, got {bandwidth:g}, {damping:g}")
        mj = import_mujoco()
        self._mj = mj
        self.platform = platform
        self.fixed_frame = bool(mjcf.get("fixed_frame", False))
        self.xml = platform_to_mjcf(platform, **mjcf)
        self.model = mj.MjModel.from_xml_string(self.xml)
        self.data = mj.MjData(self.model)
        self._lookup(mj, mjcf_names(platform))
        self._J = np.ascontiguousarray([q.inertia for q in platform.quadrotors], dtype=float)
        self._Rn = np.array([neutral_rotation(q.joint_axis) for q in platform.quadrotors])
        self._gains = np.empty(2)
        self._gains[GAIN_BANDWIDTH], self._gains[GAIN_DAMPING] = bandwidth, damping
        self._lam_bar = np.array(platform.max_thrust, dtype=float)  # a copy: set_thrust_fraction changes it in place
        self._x_c = np.ascontiguousarray(platform.x_c, dtype=float)
        self._L = np.zeros((platform.n, 3))
        self._wrench = np.zeros(6)
        try:
            self.reset()
        except InfeasibleError:  # no level hover: leave MuJoCo's neutral pose until reset(Lambda=...)
            mj.mj_forward(self.model, self.data)

    def _lookup(self, mj: Any, names: tuple[str, ...]) -> None:
        m = self.model
        obj = mj.mjtObj

        def nid(kind: Any, name: str) -> int:
            return int(mj.mj_name2id(m, kind, name))

        self._frame = nid(obj.mjOBJ_BODY, "frame")
        acts = ("thrust", "tau_x", "tau_y", "tau_z")
        self._ids = np.array(
            [[nid(obj.mjOBJ_BODY, q)] + [nid(obj.mjOBJ_ACTUATOR, f"{q}_{a}") for a in acts] for q in names],
            dtype=np.int64,
        )
        self._hinge_q = np.array([[m.jnt_qposadr[nid(obj.mjOBJ_JOINT, f"{q}_{j}")] for j in ("tilt_x", "tilt_y", "yaw")]
                                  for q in names])  # fmt: skip
        self._hinge_j = np.array([[nid(obj.mjOBJ_JOINT, f"{q}_{j}") for j in ("tilt_x", "tilt_y", "yaw")]
                                  for q in names])  # fmt: skip
        owner = np.full(m.ntendon, -1)
        for i, q in enumerate(names):
            for t in range(m.ntendon):
                if mj.mj_id2name(m, obj.mjOBJ_TENDON, t).startswith(f"{q}_cone"):
                    owner[t] = i
        self._tendon_owner = owner
        # fixed tendon coefficients on (tilt_x, tilt_y), in the model's wrap order
        self._tendon_coef = np.array([m.wrap_prm[m.tendon_adr[t] : m.tendon_adr[t] + 2] for t in range(m.ntendon)])
        act = np.asarray(m.actuator_actadr)
        self._act_of_thrust = act[self._ids[:, 1]]
        self._cnstr_limit_tendon = int(mj.mjtConstraint.mjCNSTR_LIMIT_TENDON)

    @property
    def timestep(self) -> float:
        """MuJoCo step [s]."""
        return float(self.model.opt.timestep)

    @property
    def mujoco(self) -> Any:
        """The ``mujoco`` module this plant steps with."""
        return self._mj

    def kernel_data(self) -> MujocoKernelData:
        """The model's layout and the attitude loops' settings (the arrays :meth:`advance` uses)."""
        return MujocoKernelData(self._ids, self._frame, self._hinge_q, self._lam_bar, self._J, self._gains,
                                self._x_c, self._cnstr_limit_tendon)  # fmt: skip

    def set_thrust_fraction(self, eff: FloatArray) -> None:
        """From now on quadrotor i's thrust is capped at ``eff[i]`` times its bound (n,); 0: dead, no thrust
        and no attitude torques (its attitude loop's inertia is zeroed: the loop's torques are linear in it).
        Its command is scaled by the caller (:meth:`smqtool.simulation.loop.faults.FaultRun.delivered`).
        Changes the kernel data's arrays in place."""
        e = np.asarray(eff, dtype=float)
        self._lam_bar[:] = self.platform.max_thrust * e
        for i, q in enumerate(self.platform.quadrotors):
            self._J[i] = q.inertia if e[i] > 0 else 0.0

    def hold(self, Lambda: FloatArray, wrench: FloatArray) -> None:
        """Hold Lambda (n, 3), F_O [N], and the external wrench (6,), F_W [N, N m], for :meth:`advance` (unchecked)."""
        self._L, self._wrench = Lambda, wrench

    def reset(self, state: FrameState | None = None, Lambda: ArrayLike | None = None, yaw: ArrayLike = 0.0) -> None:
        """Start at rest relative to the frame, quadrotors along Lambda, thrusts (and lag states) at |Lambda|.

        Parameters
        ----------
        state : FrameState, optional
            Initial frame state; level at the origin, at rest, by default
            (ignored with ``fixed_frame``).
        Lambda : array_like, shape (n, 3), optional
            Initial thrust vectors, F_O [N], each non-zero and inside its cone;
            the level hover allocation by default.
        yaw : float or array_like, shape (n,)
            Quadrotor yaw hinge angles [rad].

        Raises
        ------
        InfeasibleError
            Lambda not given and the design cannot hover at level attitude.
        """
        mj, m, d = self._mj, self.model, self.data
        n = self.platform.n
        L = hover_thrusts(self.platform) if Lambda is None else np.asarray(Lambda, dtype=float)
        if L.shape != (n, 3) or not np.all(np.isfinite(L)) or np.any(np.linalg.norm(L, axis=1) <= 0):
            raise ArgumentError("Lambda", f"must be finite and non-zero, shape ({n}, 3), got {L.shape}")
        cos_tilt = np.sum(L * self.platform.p, axis=1) / np.linalg.norm(L, axis=1)
        if np.any(cos_tilt < np.cos(self.platform.joint_range) - 1e-12):
            raise ArgumentError("Lambda", "an initial thrust vector lies outside its joint cone")
        yaws = np.broadcast_to(np.asarray(yaw, dtype=float), (n,))
        mj.mj_resetData(m, d)
        if not self.fixed_frame:
            s = state or FrameState(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3))
            R = np.asarray(s.R, dtype=float)
            quat = np.zeros(4)
            mj.mju_mat2Quat(quat, np.ascontiguousarray(R).ravel())
            d.qpos[0:3] = np.asarray(s.x) - R @ self._x_c
            d.qpos[3:7] = quat
            d.qvel[0:3] = R @ (np.asarray(s.v) - np.cross(np.asarray(s.w), self._x_c))
            d.qvel[3:6] = s.w
        for i in range(n):
            q1, q2 = hinge_angles(self._Rn[i], L[i])
            d.qpos[self._hinge_q[i]] = (q1, q2, yaws[i])
        lam = np.minimum(np.linalg.norm(L, axis=1), self._lam_bar)
        d.ctrl[self._ids[:, 1]] = lam
        ok = self._act_of_thrust >= 0
        d.act[self._act_of_thrust[ok]] = lam[ok]
        self._L = np.ascontiguousarray(L)
        self._wrench = np.zeros(6)
        mj.mj_forward(m, d)

    def step(self, Lambda: ArrayLike, wrench: ArrayLike | None = None, dt: float | None = None) -> MujocoState:
        """Advance by dt with the commands held; returns the new state.

        Parameters
        ----------
        Lambda : array_like, shape (n, 3)
            Commanded thrust vectors, F_O [N].
        wrench : array_like, shape (6,), optional
            External force [N] and torque [N m] on the frame, F_W, acting at the
            system CoM x_c (the arm turns with the frame within the step).
        dt : float, optional
            Control period [s], a whole number of timesteps; one timestep by default.

        Returns
        -------
        MujocoState
        """
        L = np.ascontiguousarray(Lambda, dtype=float)
        if L.shape != self._L.shape or not np.all(np.isfinite(L)):
            raise ArgumentError("Lambda", f"must be finite, shape {self._L.shape}, got {L.shape}")
        W = np.zeros(6) if wrench is None else np.ascontiguousarray(wrench, dtype=float)
        if W.shape != (6,) or not np.all(np.isfinite(W)):
            raise ArgumentError("wrench", f"must be finite, shape (6,), got {W.shape}")
        self._L, self._wrench = L, W
        self.advance(self._steps(dt))
        return self.state()

    def _steps(self, dt: float | None) -> int:
        if dt is None:
            return 1
        k = int(round(dt / self.timestep))
        if k < 1 or abs(k * self.timestep - dt) > 1e-9 * max(1.0, dt):
            raise ArgumentError("dt", f"must be a whole number (>= 1) of timesteps {self.timestep:g} s, got {dt:g}")
        return k

    def advance(self, steps: int) -> None:
        """Run ``steps`` MuJoCo steps with the current commands (the hot loop: three calls per step)."""
        mj, m, d = self._mj, self.model, self.data
        step1, step2 = mj.mj_step1, mj.mj_step2
        xmat, cvel, ctrl, xfrc = d.xmat, d.cvel, d.ctrl, d.xfrc_applied
        ids, fid, L, lb, J, g, W, xc = self._ids, self._frame, self._L, self._lam_bar, self._J, self._gains, \
            self._wrench, self._x_c  # fmt: skip
        for _ in range(steps):
            step1(m, d)
            attitude_controls(xmat, cvel, ctrl, xfrc, ids, fid, L, lb, J, g, W, xc)
            step2(m, d)

    def state(self) -> MujocoState:
        """The current state (``mj_kinematics`` on the current positions; constraint forces are the last step's)."""
        mj, m, d = self._mj, self.model, self.data
        mj.mj_kinematics(m, d)
        Ro = d.xmat[self._frame].reshape(3, 3).copy()
        if self.fixed_frame:
            fs = FrameState(Ro @ self._x_c, Ro, np.zeros(3), np.zeros(3))
        else:
            w = d.qvel[3:6].copy()
            v = Ro.T @ d.qvel[0:3] + np.cross(w, self._x_c)
            fs = FrameState(d.qpos[0:3] + Ro @ self._x_c, Ro, v, w)
        n = self.platform.n
        Ri = d.xmat[self._ids[:, 0]].reshape(n, 3, 3)
        lam = np.asarray(d.actuator_force[self._ids[:, 1]])  # thrust magnitudes after the lag [N]
        thrust = lam[:, None] * (Ri[:, :, 2] @ Ro)
        q = d.qpos[self._hinge_q]
        tilt = np.arccos(np.clip(np.cos(q[:, 0]) * np.cos(q[:, 1]), -1.0, 1.0))
        on_stop, torque = self.stop_torques(Ro)
        return MujocoState(float(d.time), fs, thrust, tilt, on_stop, torque)

    def stop_torques(self, Ro: FloatArray) -> tuple[NDArray[np.bool_], FloatArray]:
        """Per joint: on the stop?, and the stop's torque on the quadrotor, F_O [N m], for frame attitude Ro.

        Reads the last step's constraint forces.
        """
        d = self.data
        n = self.platform.n
        Q = np.zeros((n, 2))
        on = np.zeros(n, dtype=bool)
        ne = int(d.nefc)
        rows = np.flatnonzero(np.asarray(d.efc_type[:ne]) == self._cnstr_limit_tendon)
        for r in rows.tolist():
            t = int(d.efc_id[r])
            i = int(self._tendon_owner[t])
            if i < 0:
                continue
            on[i] = True
            # efc_force >= 0 pushes back into the range: -coef at the upper limit, +coef at the lower one
            side = -1.0 if d.ten_length[t] > 0 else 1.0
            Q[i] += side * float(d.efc_force[r]) * self._tendon_coef[t]
        torque = np.zeros((n, 3))
        for i in np.flatnonzero(on).tolist():
            A = d.xaxis[self._hinge_j[i]]  # (3 hinges, 3) world axes
            tau_w = np.linalg.solve(A, np.array([Q[i, 0], Q[i, 1], 0.0]))
            torque[i] = Ro.T @ tau_w
        return on, torque
