"""The ``mujoco`` plant of the closed loop: :class:`~smqtool.simulation.plants.mujoco_plant.MujocoPlant` behind the
:class:`~smqtool.simulation.plants.base.Plant` interface.

The runner's controllers and allocation run at the control rate; MuJoCo steps
at the scenario's sim rate (its ``timestep`` = 1 / sim_rate_hz) with the
compiled per-quadrotor attitude loops (bandwidth, damping and thrust lag from
the scenario's ``low_level`` settings). The external wrench (scenario events,
the task's wrench, disturbances) is evaluated at every MuJoCo step and applied
to the frame at the system CoM.

Differences to the ``rigid`` plant
----------------------------------
The scenario's mass/inertia mismatch scales the model's total mass and locked
inertia about x_c as the ``rigid`` plant's (``smqtool.simulation.plants.mjcf_masses``
distributes it over the bodies). Time on the stop and the peak stop torque are sampled at the
control rate (the state after each control period), not at every MuJoCo step.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform
from smqtool.simulation.plants.base import JointStops, StepHook, WrenchFn, substeps
from smqtool.simulation.plants.mujoco_plant import MujocoPlant, MujocoState
from smqtool.simulation.scenario.spec import ScenarioSpec

FloatArray = NDArray[np.float64]

__all__ = ["MujocoLoopPlant"]

_Z6 = np.zeros(6)


class MujocoLoopPlant:
    """MuJoCo multibody plant for :func:`smqtool.simulation.loop.runner.simulate`.

    Parameters
    ----------
    platform : Platform
    h : float
        MuJoCo timestep [s].
    scenario : ScenarioSpec
        Low-level settings (attitude-loop bandwidth [rad/s], damping, thrust lag [s]).
    **mjcf : Any
        Further :func:`~smqtool.simulation.plants.mjcf.platform_to_mjcf` options (joint offset, friction, ...).

    Raises
    ------
    ArgumentError
        Without the mujoco package (``--plant``: ``pip install mujoco``).
    """

    name = "mujoco"

    def __init__(self, platform: Platform, h: float, scenario: ScenarioSpec, **mjcf: Any) -> None:
        self.sim = MujocoPlant(
            platform, bandwidth=scenario.low_level_bandwidth, damping=scenario.low_level_damping,
            thrust_lag=float(scenario.thrust_lag), timestep=h,
            mass_scale=scenario.mass_scale, inertia_scale=scenario.inertia_scale,
            **({} if scenario.payload is None else {"payload": (scenario.payload.mass_kg, scenario.payload.com_m)}),
            **mjcf,
        )  # fmt: skip
        self.platform = platform
        self._h = float(h)
        n = platform.n
        self._on_time = np.zeros(n)
        self._on_steps = np.zeros(n, dtype=int)
        self._peak = np.zeros(n)
        # MujocoPlant's layout: body/actuator ids and hinge qpos addresses
        self.layout = self.sim.kernel_data()
        self.body_ids = np.array(self.layout.ids[:, 0])
        self.thrust_ids = np.array(self.layout.ids[:, 1])
        self._hinge_q = np.array(self.layout.hinge_q)
        self._k, self._dt = 1, self._h
        self._xc_nonzero = bool(np.any(self.layout.x_c))
        # MjData's arrays are fixed views (reset works in place): look them up once
        d = self.sim.data
        self._xmat, self._qpos, self._qvel, self._force = d.xmat, d.qpos, d.qvel, d.actuator_force
        self._kinematics = self.sim.mujoco.mj_kinematics
        self._off = np.zeros(n, dtype=bool)
        self._no_torque = np.zeros((n, 3))
        self._now: MujocoState = self.sim.state()

    @property
    def timestep(self) -> float:
        """MuJoCo step [s]."""
        return self._h

    def reset(self, state: FrameState, Lambda: FloatArray) -> None:
        """Start at ``state`` with the quadrotors along Lambda (n, 3), F_O [N], thrusts settled."""
        self.sim.reset(state, Lambda)
        self._now = self.sim.state()

    def state(self) -> FrameState:
        """The current frame state."""
        return self._now.frame

    def thrust_vectors(self, Lambda_cmd: FloatArray) -> FloatArray:
        """The actual thrust vectors (after the attitude loops and the lag), (n, 3), F_O [N]."""
        return self._now.thrust_vectors

    def joint_stops(self) -> JointStops:
        """Control periods on the stop (as steps of the sim rate and as time) and the peak stop torque."""
        return JointStops(self._on_steps.tolist(), self._on_time.tolist(), self._peak.tolist())

    def stop_state(self) -> tuple[NDArray[np.bool_], FloatArray]:
        """Per joint: on its stop after the last step, and the stop torque's magnitude [N m]."""
        return self._now.on_stop, np.linalg.norm(self._now.stop_torque, axis=1)

    def step(
        self, Lambda: FloatArray, wrench: WrenchFn | None, dt: float, t: float, hook: StepHook | None = None
    ) -> None:
        """Advance by dt [s] with Lambda (n, 3), F_O [N], held; MuJoCo steps of :attr:`timestep`."""
        if dt != self._dt:
            self._k, self._dt = substeps(dt, self._h), dt
        k = self._k
        sim = self.sim
        L = np.ascontiguousarray(Lambda, dtype=np.float64)
        if L.shape != (self.platform.n, 3) or not math.isfinite(L.sum()):
            raise ArgumentError("Lambda", f"must be finite, shape ({self.platform.n}, 3), got {L.shape}")
        # MujocoPlant.advance holds its _L and _wrench; its step() would also rebuild the full state every call.
        if wrench is None and hook is None:
            sim.hold(L, _Z6)
            sim.advance(k)
        else:
            s = self._now.frame
            for j in range(k):
                W = _Z6 if wrench is None else wrench(t + j * self._h, s)
                sim.hold(L, np.concatenate([s.R @ W[:3], s.R @ W[3:]]))
                sim.advance(1)
                s = self._frame_state()
                if hook is not None:
                    hook(s)
        self._now = self._lean_state()
        if self._now.on_stop.any():
            on, tau = self.stop_state()
            self._on_steps += on * k
            self._on_time += on * dt
            self._peak = np.maximum(self._peak, tau)

    def stop_check(self, steps: int = 0, dt: float = 0.0) -> tuple[NDArray[np.bool_], FloatArray] | None:
        """After ``steps`` MuJoCo steps of dt [s] run outside :meth:`step` (and ``mj_kinematics``): the stops.

        Returns :meth:`stop_state` when a joint is on its stop (counting the period as :meth:`step`
        does), else None (no joint on its stop, no torque). For the compiled loop
        (:mod:`smqtool.simulation.loop.mujoco_compiled`), which leaves :meth:`state` stale until :meth:`refresh`.
        """
        d = self.sim.data
        ne = d.nefc
        if not (ne and (d.efc_type[:ne] == self.layout.limit_tendon).any()):
            return None
        on, torque = self.sim.stop_torques(self._xmat[self.layout.frame].reshape(3, 3).copy())
        tau = np.linalg.norm(torque, axis=1)
        if steps and on.any():
            self._on_steps += on * steps
            self._on_time += on * dt
            self._peak = np.maximum(self._peak, tau)
        return on, tau

    def refresh(self) -> None:
        """Re-read the state from MuJoCo's data (after stepping it outside :meth:`step`)."""
        self._now = self._lean_state()

    def _frame_state(self) -> FrameState:
        """The frame state now (``mj_kinematics`` on the current positions), as :meth:`MujocoPlant.state`."""
        sim = self.sim
        self._kinematics(sim.model, sim.data)
        Ro = self._xmat[self.layout.frame].reshape(3, 3).copy()
        qv = self._qvel
        w = qv[3:6].copy()
        if not self._xc_nonzero:
            return FrameState(self._qpos[0:3].copy(), Ro, Ro.T @ qv[0:3], w)
        xc = self.layout.x_c
        wxc = np.array([w[1] * xc[2] - w[2] * xc[1], w[2] * xc[0] - w[0] * xc[2], w[0] * xc[1] - w[1] * xc[0]])
        return FrameState(self._qpos[0:3] + Ro @ xc, Ro, Ro.T @ qv[0:3] + wxc, w)

    def _lean_state(self) -> MujocoState:
        """:meth:`MujocoPlant.state` without its per-call overheads (the same numbers; tested)."""
        sim = self.sim
        d = sim.data
        fs = self._frame_state()
        z = self._xmat[self.body_ids][:, 2::3]  # each quadrotor's body z axis, F_W
        thrust = self._force[self.thrust_ids][:, None] * (z @ fs.R)
        q = self._qpos[self._hinge_q]
        tilt = np.arccos(np.cos(q[:, 0]) * np.cos(q[:, 1]))  # a product of cosines needs no clip
        ne = d.nefc
        if ne and (d.efc_type[:ne] == self.layout.limit_tendon).any():
            on, torque = sim.stop_torques(fs.R)
        else:
            on, torque = self._off, self._no_torque
        return MujocoState(float(d.time), fs, thrust, tilt, on, torque)
