"""The plant interface the closed loop drives, and the ``rigid`` and ``quadrotors`` plants.

A plant holds the true state of the platform. Per control step the runner
calls ``step(Lambda, wrench, dt, t, hook)``: the commanded thrust vectors
Lambda (n, 3), F_O [N], are held over ``dt`` [s] (zero-order hold), the plant
integrates with its own step :attr:`Plant.timestep`, asks ``wrench(t, state)``
for the external wrench (F_O at the system CoM x_c [N, N m]) at the start of
each of its steps and calls ``hook(state)`` after each (the runner records the
states there for the measurement delay). States are
:class:`~smqtool.control.signals.FrameState`, the layout the controllers read.

* :class:`RigidPlant`: the reduced dynamics, Eq. (4) (:mod:`smqtool.simulation.kernels.rigid`).
* :class:`QuadrotorsPlant`: Eq. (4) driven by the quadrotors' actual thrust
  vectors (:mod:`smqtool.simulation.plants.quadrotors`).
* ``mujoco``: :class:`smqtool.simulation.plants.mujoco_adapter.MujocoLoopPlant`.
"""

from __future__ import annotations

from collections.abc import Callable
from dataclasses import dataclass
from typing import NamedTuple, Protocol

import numpy as np
from numpy.typing import NDArray

from smqtool.control.signals import FrameState
from smqtool.errors import ArgumentError
from smqtool.model.platform import Platform
from smqtool.simulation.kernels.rigid import rigid_step
from smqtool.simulation.plants.quadrotors import QuadrotorBank

FloatArray = NDArray[np.float64]

__all__ = [
    "BankData", "FrameState", "JointStops", "Plant", "PlantData", "QuadrotorsPlant", "RigidPlant", "StepHook",
    "WrenchFn", "substeps",
]  # fmt: skip

#: External wrench at time t [s] for the state at the start of an integration step: (6,), F_O at x_c [N, N m].
WrenchFn = Callable[[float, FrameState], FloatArray]
#: Called with the state after each integration step.
StepHook = Callable[[FrameState], None]

_Z3 = np.zeros(3)


@dataclass(frozen=True)
class JointStops:
    """What the joint stops did over a run, per quadrotor.

    Attributes
    ----------
    steps : list of int
        Integration steps each joint spent on its stop.
    time_on_stop_s : list of float, optional
        The same as a time [s]; None for plants that model no stop torque.
    peak_torque_Nm : list of float, optional
        Largest stop-torque magnitude [N m]; None for plants without stop torques.
    """

    steps: list[int]
    time_on_stop_s: list[float] | None = None
    peak_torque_Nm: list[float] | None = None


class PlantData(NamedTuple):
    """The ``rigid`` / ``quadrotors`` plant in the compiled loop (:mod:`smqtool.simulation.kernels.loop`).

    Attributes
    ----------
    x, R, v, w : ndarray
        The true state, updated in place: x_c^w (3,) F_W [m], R_o (3, 3), v_c (3,), omega_o (3,) F_O.
    h : float
        Integration step [s].
    sub : int
        Integration steps per control step.
    m : float
        True mass [kg].
    J, Jinv : ndarray, shape (3, 3)
        True locked inertia and its inverse, F_O [kg m^2].
    g : float
        Gravity [m/s^2].
    B : ndarray, shape (6, 3n)
        The mapping of Eq. (6).
    actuators : bool
        The quadrotor bank runs (``quadrotors``).
    t : ndarray, shape (m,)
        Control times [s].
    """

    x: FloatArray
    R: FloatArray
    v: FloatArray
    w: FloatArray
    h: float
    sub: int
    m: float
    J: FloatArray
    Jinv: FloatArray
    g: float
    B: FloatArray
    actuators: bool
    t: FloatArray


class BankData(NamedTuple):
    """The quadrotor bank in the compiled loop (:class:`~smqtool.simulation.plants.quadrotors.QuadrotorBank`; zeros
    for the ``rigid`` plant): state ``R`` (n, 3, 3), ``w`` (n, 3), ``thrust`` (n,), updated in place; the
    quadrotors' inertias ``J``, ``Jinv`` (n, 3, 3); ``lambda_bar`` (n,) [N], ``p`` (n, 3), ``phi`` (n,) [rad];
    the attitude loop's ``bandwidth`` [rad/s] and ``damping``, the thrust ``lag`` [s]; the counts ``stops``
    (n,) of joint-stop steps and ``sat`` (1,) of saturated steps."""

    R: FloatArray
    w: FloatArray
    thrust: FloatArray
    J: FloatArray
    Jinv: FloatArray
    lambda_bar: FloatArray
    p: FloatArray
    phi: FloatArray
    bandwidth: float
    damping: float
    lag: float
    stops: FloatArray
    sat: FloatArray


class Plant(Protocol):
    """What the closed loop needs from a plant."""

    name: str

    @property
    def timestep(self) -> float:
        """Integration step [s]."""
        ...

    def reset(self, state: FrameState, Lambda: FloatArray) -> None:
        """Start at ``state`` with the actuators settled on the thrust vectors Lambda (n, 3), F_O [N]."""
        ...

    def step(
        self, Lambda: FloatArray, wrench: WrenchFn | None, dt: float, t: float, hook: StepHook | None = None
    ) -> None:
        """Advance from time t [s] by dt [s] (a whole number of steps) with Lambda (n, 3), F_O [N], held."""
        ...

    def state(self) -> FrameState:
        """The current true state."""
        ...

    def thrust_vectors(self, Lambda_cmd: FloatArray) -> FloatArray:
        """Thrust vectors acting now, (n, 3), F_O [N], given the command just computed (n, 3)."""
        ...

    def joint_stops(self) -> JointStops:
        """The joint-stop record so far."""
        ...

    def stop_state(self) -> tuple[NDArray[np.bool_], FloatArray] | None:
        """Now, per joint: on its stop? (n,), and the stop torque's magnitude (n,) [N m]; None without stop torques."""
        ...


def substeps(dt: float, h: float) -> int:
    """Number of steps h [s] in dt [s]; ArgumentError unless a whole number >= 1."""
    k = int(round(dt / h))
    if k < 1 or abs(k * h - dt) > 1e-9 * max(1.0, dt):
        raise ArgumentError("dt", f"must be a whole number (>= 1) of steps {h:g} s, got {dt:g}")
    return k


class RigidPlant:
    """Eq. (4) with exact, instantaneous thrust: U = -B Lambda (Eq. (6)).

    Parameters
    ----------
    platform : Platform
        Geometry (B, gravity).
    h : float
        Integration step [s].
    mass : float
        True total mass [kg] (mismatch studies scale it).
    inertia : ndarray, shape (3, 3)
        True locked inertia about the CoM, F_O [kg m^2].
    """

    name = "rigid"
    #: Whether actuator states evolve within a step (then U is re-evaluated at every integration step).
    _actuators = False

    def __init__(self, platform: Platform, h: float, mass: float, inertia: FloatArray) -> None:
        self.platform = platform
        self._h = float(h)
        self._m = float(mass)
        self._J = np.ascontiguousarray(inertia, dtype=np.float64)
        self._Jinv = np.asarray(np.linalg.inv(self._J), dtype=np.float64)
        self._B = platform.B
        self._s = FrameState(np.zeros(3), np.eye(3), np.zeros(3), np.zeros(3))

    @property
    def timestep(self) -> float:
        """Integration step [s]."""
        return self._h

    def reset(self, state: FrameState, Lambda: FloatArray) -> None:
        """Start at ``state`` (Lambda is not needed: the thrust is exact)."""
        self._s = state

    def state(self) -> FrameState:
        """The current state."""
        return self._s

    def thrust_vectors(self, Lambda_cmd: FloatArray) -> FloatArray:
        """The command itself (exact thrust)."""
        return Lambda_cmd

    def joint_stops(self) -> JointStops:
        """No stops in the reduced model."""
        return JointStops([0] * self.platform.n)

    def stop_state(self) -> None:
        """No stop torques modelled."""
        return None

    def kernel_data(self, sub: int, t: FloatArray) -> tuple[PlantData, BankData]:
        """This plant's records for the compiled loop: its state (copies), ``sub`` steps per control step
        at the control times t (m,) [s], and the bank (zeros here)."""
        s = self._s
        x, R, v, w = (np.array(a, dtype=np.float64) for a in (s.x, s.R, s.v, s.w))
        p = self.platform
        B = np.array(self._B, dtype=np.float64, order="C")  # a copy: a fault changes it in place
        tc = np.ascontiguousarray(t, dtype=np.float64)
        data = PlantData(x, R, v, w, self._h, sub, self._m, self._J, self._Jinv, float(p.gravity), B,
                         self._actuators, tc)  # fmt: skip
        return data, self._bank_data()

    def _bank_data(self) -> BankData:
        n = self.platform.n
        z = np.zeros(n)
        return BankData(np.zeros((n, 3, 3)), np.zeros((n, 3)), z, np.zeros((n, 3, 3)), np.zeros((n, 3, 3)), z,
                        np.zeros((n, 3)), z, 0.0, 0.0, 1.0, np.zeros(n), np.zeros(1))  # fmt: skip

    def set_thrust_mapping(self, B: FloatArray) -> None:
        """The true mapping (6, 3n) from the quadrotors' thrust vectors to U from now on (faults, thrust scale:
        :meth:`smqtool.simulation.loop.faults.FaultRun.thrust_mapping`)."""
        self._B = np.ascontiguousarray(B, dtype=np.float64)

    def take_kernel_state(self, data: PlantData, bank: BankData) -> None:
        """Leave the plant on the compiled loop's final state (``data``, ``bank`` from :meth:`kernel_data`)."""
        self._s = FrameState(data.x.copy(), data.R.copy(), data.v.copy(), data.w.copy())

    def _applied(self, Lambda: FloatArray, R: FloatArray) -> FloatArray:
        """Control wrench U (6,), F_O [N, N m], during the next step (before it)."""
        return np.asarray(-self._B @ Lambda.reshape(-1), dtype=np.float64)

    def _actuate(self, Lambda: FloatArray, R: FloatArray) -> None:
        """Advance the actuators over the step (none here)."""

    def step(
        self, Lambda: FloatArray, wrench: WrenchFn | None, dt: float, t: float, hook: StepHook | None = None
    ) -> None:
        """Advance by dt with Lambda held; RKMK4 steps of :attr:`timestep`."""
        h, g = self._h, self.platform.gravity
        s = self._s
        x, R, v, w = s.x, s.R, s.v, s.w
        f, tau = _Z3, _Z3
        held = None if self._actuators else self._applied(Lambda, R)  # exact thrust: U is held over dt
        for j in range(substeps(dt, h)):
            if wrench is not None:
                Fe = wrench(t + j * h, s)
                f, tau = Fe[:3].copy(), Fe[3:].copy()
            if held is None:
                U = self._applied(Lambda, R)
                self._actuate(Lambda, R)
            else:
                U = held
            x, R, v, w = rigid_step(x, R, v, w, h, self._m, self._J, self._Jinv, g, U, _Z3, f, tau, _Z3)
            if wrench is not None or hook is not None:
                s = FrameState(x, R, v, w)
                if hook is not None:
                    hook(s)
        self._s = s if wrench is not None or hook is not None else FrameState(x, R, v, w)


class QuadrotorsPlant(RigidPlant):
    """Eq. (4) driven by the quadrotors' actual thrust vectors: attitude loops, thrust lag, kinematic stops.

    Parameters
    ----------
    platform, h, mass, inertia
        As :class:`RigidPlant`.
    bandwidth : float
        Attitude-loop natural frequency [rad/s].
    damping : float
        Attitude-loop damping ratio.
    thrust_lag : float
        First-order thrust lag [s].
    """

    name = "quadrotors"
    _actuators = True

    def __init__(
        self,
        platform: Platform,
        h: float,
        mass: float,
        inertia: FloatArray,
        bandwidth: float,
        damping: float,
        thrust_lag: float,
    ) -> None:
        super().__init__(platform, h, mass, inertia)
        self.bank = QuadrotorBank(platform, bandwidth, damping, thrust_lag)

    def reset(self, state: FrameState, Lambda: FloatArray) -> None:
        """Start at ``state`` with each quadrotor aligned with Lambda_i at rest."""
        self._s = state
        self.bank.reset(state.R, Lambda)

    def thrust_vectors(self, Lambda_cmd: FloatArray) -> FloatArray:
        """The quadrotors' actual thrust vectors lambda_i R_o^T R_i e3, (n, 3), F_O [N]."""
        return self.bank.thrust_vectors(self._s.R)

    def joint_stops(self) -> JointStops:
        """Steps on the (kinematic) stops; no torque is modelled."""
        return JointStops(self.bank.stop_steps.tolist())

    def _bank_data(self) -> BankData:
        b, p = self.bank, self.platform
        Jq = np.array([q.inertia for q in p.quadrotors])
        lag = float(b.thrust_lag)
        return BankData(b.R, b.w, b.thrust, Jq, np.linalg.inv(Jq), p.max_thrust, p.p, p.joint_range,
                        float(b.bandwidth), float(b.damping), lag, np.zeros(p.n), np.zeros(1))  # fmt: skip

    def take_kernel_state(self, data: PlantData, bank: BankData) -> None:
        """As :meth:`RigidPlant.take_kernel_state`, with the bank's joint-stop and saturation counts (its state
        arrays are the bank's own, updated in place)."""
        super().take_kernel_state(data, bank)
        self.bank.stop_steps += bank.stops.astype(int)
        self.bank.saturated_steps += int(bank.sat[0])

    def _applied(self, Lambda: FloatArray, R: FloatArray) -> FloatArray:
        return np.asarray(-self._B @ self.bank.thrust_vectors(R).reshape(-1), dtype=np.float64)

    def _actuate(self, Lambda: FloatArray, R: FloatArray) -> None:
        self.bank.step(self._h, R, Lambda)
