"""Quadrotor failures in flight, a payload and a thrust scale: what the true plant and the controller do.

Built once per run by :func:`fault_plan` from the scenario's ``faults``, ``payload`` and
``thrust_scale`` (:mod:`smqtool.simulation.scenario.spec`); both loops (the reference
:mod:`~smqtool.simulation.loop.python_loop` and the compiled ones) drive a :class:`FaultRun`
the same way, so that they agree to rounding.

Timing
------
A fault at ``at_s`` acts from the first control step k_f with ``t_k >= at_s`` (to 1e-9 s): the
plant integrates the period after step k_f with the failed quadrotor. It is detected at the
first control step k_d with ``t_k >= at_s + detected_after_s``; the command of step k_d is the
first one allocated without it. Both instants are exact to one control period and are logged
(``TimeSeries.failed``, ``TimeSeries.detected``).

True plant
----------
Each quadrotor delivers a fraction ``eff_i`` of its command (``thrust_scale`` for all, times a
``weak`` fault's scale; 0 once ``dead``), capped at ``eff_i`` times its bound λ̄_i: in the
``rigid`` and ``quadrotors`` plants through the thrust mapping, ``U = -B diag(eff) Lambda``
(Eq. (6); the bank saturates at λ̄_i first); in the ``mujoco`` plant the thrust actuator gets
``eff_i min(|Lambda_i|, λ̄_i)`` and a dead quadrotor's attitude torques are off too. A
``stuck`` quadrotor keeps giving the thrust vector of the last command before the failure (step
k_f - 1; the initial hover allocation when k_f = 0), F_O: in the ``rigid`` and ``quadrotors``
plants as a constant body wrench from t_{k_f} on (its column block of B is zeroed), in
``mujoco`` as its attitude loop's frozen command. A failed quadrotor keeps its mass at its joint
(in MuJoCo it stays on its cone-limited joint and can swing to its stop).

Controller
----------
Undetected, the allocator goes on as if nothing happened. From k_d on it allocates on the
platform the controller then believes in: a dead or stuck quadrotor dropped
(:func:`smqtool.model.failures.with_failed`, its mass kept; the wrench a stuck one still gives,
from its frozen command, is taken off each command before the others share it), a weak one with
its bound scaled by the fault's ``thrust_scale`` (its command divided by that scale, so that it
delivers what was allocated). The global ``thrust_scale`` and the payload stay unknown to the controller.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from numpy.typing import ArrayLike, NDArray

from smqtool.allocation.batch import Allocator, make_allocator
from smqtool.allocation.kernels.record import AllocatorData, no_kernel
from smqtool.allocation.result import AllocationResult
from smqtool.errors import SmqError
from smqtool.model.failures import with_failed
from smqtool.model.platform import Platform
from smqtool.simulation.scenario.spec import EventSpec, FaultMode, ScenarioSpec

FloatArray = NDArray[np.float64]

__all__ = [
    "FaultPlan",
    "FaultRun",
    "ReducedAllocator",
    "fault_plan",
    "payload_events",
    "payload_mass_properties",
    "LOST_POSITION_M",
]

_INF = math.inf
#: After a fault acts, a platform this far from its reference [m] is lost: the run ends there (as diverged).
LOST_POSITION_M = 1.0


def step_at(t: float, t0: float, rate: float) -> int:
    """The first control step k with ``t0 + k / rate >= t`` (to 1e-9 s), >= 0."""
    return max(0, int(math.ceil((t - t0) * rate - 1e-9 * rate)))


def payload_mass_properties(
    platform: Platform, scenario: ScenarioSpec, mass: float, inertia: FloatArray
) -> tuple[float, FloatArray]:
    """True mass [kg] and locked inertia about x_c (3, 3), F_O [kg m^2], with the scenario's payload added.

    ``mass`` and ``inertia`` are the true values without it (the mismatch applied). The reduced
    plants keep x_c (the design's CoM) as their reference point: the payload adds its mass and its
    point-mass inertia about x_c; its weight's moment about x_c is an external wrench
    (:func:`payload_events`). The coupling of the CoM offset ``m_p r / M`` with the frame's
    acceleration is neglected (exact in MuJoCo, which models the payload as a body).
    """
    pl = scenario.payload
    if pl is None or pl.mass_kg == 0.0:
        return mass, inertia
    r = pl.com_m - platform.x_c
    return mass + pl.mass_kg, inertia + pl.mass_kg * (float(r @ r) * np.eye(3) - np.outer(r, r))


def payload_events(platform: Platform, scenario: ScenarioSpec) -> tuple[EventSpec, ...]:
    """The payload weight's moment about x_c as two world-frame forces (a couple), for the reduced plants.

    Its weight ``m_p g e3`` (F_W) at the payload and the opposite force at x_c: no net force (the
    weight itself comes with the mass, :func:`payload_mass_properties`), the moment ``r x R^T m_p g e3``.
    """
    pl = scenario.payload
    if pl is None or pl.mass_kg == 0.0 or not np.any(pl.com_m - platform.x_c):
        return ()
    f = np.array([0.0, 0.0, pl.mass_kg * platform.gravity])
    z = np.zeros(3)
    return (
        EventSpec(-_INF, _INF, f, z.copy(), "world", np.asarray(pl.com_m, dtype=float)),
        EventSpec(-_INF, _INF, -f, z.copy(), "world", "com"),
    )


class ReducedAllocator:
    """The allocator after detection: on the platform the controller believes in, returning all n rows.

    Parameters
    ----------
    platform : Platform
        The design.
    dropped : list of int
        Dead or stuck quadrotors the controller knows of (rows 0 in the result).
    weak : dict of int to float
        Weak quadrotors the controller knows of, with their thrust scales in (0, 1].
    solver : str
        As :func:`smqtool.allocation.batch.make_allocator`.
    known : ndarray, shape (6,), optional
        The wrench, F_O at x_c [N, N m], the dropped quadrotors still give as far as the controller
        knows (a stuck one's frozen command): taken off every command before it is allocated.
    """

    def __init__(
        self,
        platform: Platform,
        dropped: list[int],
        weak: dict[int, float],
        solver: str,
        known: FloatArray | None = None,
    ) -> None:
        p = platform
        if weak:
            quads = tuple(
                replace(q, max_thrust=q.max_thrust * weak.get(i, 1.0)) for i, q in enumerate(platform.quadrotors)
            )
            p = replace(p, quadrotors=quads)
        if dropped:
            p = with_failed(p, dropped)
        self.platform = p
        self.n = platform.n
        self.keep = np.array([i for i in range(platform.n) if i not in dropped], dtype=np.int64)
        self.gain = np.array([1.0 / weak.get(int(i), 1.0) for i in self.keep])
        self.inner: Allocator = make_allocator(p, solver)
        self.name = self.inner.name
        self.known = np.zeros(6) if known is None else np.asarray(known, dtype=float)

    def adjust(self, U: ArrayLike) -> FloatArray:
        """The wrench (6,) left to allocate on the believed platform for the command U (6,)."""
        return np.asarray(U, dtype=float) - self.known

    def kernel_data(self) -> AllocatorData:
        """No kernel: the compiled loops allocate in Python after a detection."""
        return no_kernel(self.n)

    def expand(self, L: FloatArray) -> FloatArray:
        """The command (n, 3), F_O [N], of an allocation on the believed platform (its quadrotors' rows)."""
        out = np.zeros((self.n, 3))
        out[self.keep] = L * self.gain[:, None]
        return out

    def solve(self, U: ArrayLike) -> AllocationResult:
        """The believed platform's allocation of U (6,) less the known wrench (its ``Lambda`` has that
        platform's rows)."""
        return self.inner.solve(self.adjust(U))


@dataclass(frozen=True)
class FaultPlan:
    """When things change in a run (control steps) and what.

    Attributes
    ----------
    k_fail, k_detect : tuple of int
        Per fault (scenario order): the control step it acts from, the step it is detected at
        (-1: never, or after the run).
    eff0 : ndarray, shape (n,)
        Delivered fraction of every quadrotor before any fault (the global thrust scale).
    changes : tuple of int
        Sorted control steps at which something changes (within the run).
    active : bool
        Some fault, payload or thrust scale (False: the fault-free run, nothing to do).
    """

    k_fail: tuple[int, ...]
    k_detect: tuple[int, ...]
    eff0: FloatArray
    changes: tuple[int, ...]
    active: bool


def fault_plan(platform: Platform, scenario: ScenarioSpec, t_ctrl: FloatArray, rate: float) -> FaultPlan:
    """The run's :class:`FaultPlan` (control times t_ctrl (m,) [s] at ``rate`` [Hz])."""
    t0, m = float(t_ctrl[0]), int(t_ctrl.size)
    kf, kd = [], []
    for f in scenario.faults:
        kf.append(step_at(f.at_s, t0, rate))
        d = -1 if f.detected_after_s is None else step_at(f.at_s + f.detected_after_s, t0, rate)
        kd.append(d if d < m else -1)
    changes = tuple(sorted({k for k in kf + kd if 0 <= k < m}))
    eff0 = np.full(platform.n, float(scenario.thrust_scale))
    active = bool(scenario.faults or scenario.thrust_scale != 1.0 or scenario.payload is not None)
    return FaultPlan(tuple(kf), tuple(kd), eff0, changes, active)


class FaultRun:
    """A run's fault state as the loop goes (one per run; both loops call it alike).

    Parameters
    ----------
    platform : Platform
    scenario : ScenarioSpec
    plan : FaultPlan
    solver : str
        The run's allocation solver (for the allocator after detection).
    mujoco : bool
        The plant models the quadrotors as bodies (stuck: a frozen command; else a constant wrench).
    """

    def __init__(
        self, platform: Platform, scenario: ScenarioSpec, plan: FaultPlan, t_ctrl: FloatArray, solver: str, mujoco: bool
    ) -> None:
        self.platform, self.scenario, self.plan, self.solver, self.mujoco = platform, scenario, plan, solver, mujoco
        self.t_ctrl = t_ctrl
        n = platform.n
        self.eff = plan.eff0.copy()
        #: frozen commands of stuck quadrotors, NaN rows elsewhere, F_O [N]
        self.frozen = np.full((n, 3), np.nan)
        #: wrenches of stuck quadrotors (rigid/quadrotors plants), as events
        self.events: tuple[EventSpec, ...] = ()
        self.allocator: ReducedAllocator | None = None
        self.note = ""
        self.detected = np.zeros(n, dtype=bool)
        #: (first step, eff (n,), frozen (n, 3)) of each stretch of the run, for the delivered-thrust log
        self.segments: list[tuple[int, FloatArray, FloatArray]] = [(0, self.eff.copy(), self.frozen.copy())]
        self._last_change = -1
        #: a fault acts: the loops end the run at LOST_POSITION_M instead of the divergence bound
        self.armed = False

    def due(self, k: int) -> bool:
        """Something changes at control step k."""
        return k in self.plan.changes and k != self._last_change

    def next_change(self, k: int) -> int:
        """The first change step >= k (a large number when none is left)."""
        for c in self.plan.changes:
            if c >= k and c != self._last_change:
                return c
        return 1 << 62

    def apply(self, k: int, last_cmd: FloatArray) -> tuple[bool, bool]:
        """Apply the changes of control step k; ``last_cmd`` (n, 3) is the command of step k - 1 (F_O [N]).

        Returns (the plant changed, the allocator changed).
        """
        self._last_change = k
        plant = alloc = False
        for j, f in enumerate(self.scenario.faults):
            i = f.quadrotor
            if self.plan.k_fail[j] == k:
                plant = self.armed = True
                if f.mode is FaultMode.WEAK:
                    self.eff[i] *= f.thrust_scale
                elif f.mode is FaultMode.DEAD:
                    self.eff[i] = 0.0
                else:  # stuck
                    self.frozen[i] = last_cmd[i]
                    if not self.mujoco:
                        self.events = self.events + (self._stuck_event(k, i, last_cmd[i]),)
            if self.plan.k_detect[j] == k:
                alloc = True
                self.detected[i] = True
        if alloc:
            self._reallocate()
        if plant:
            self.segments.append((k, self.eff.copy(), self.frozen.copy()))
        return plant, alloc

    def _stuck_event(self, k: int, i: int, L: FloatArray) -> EventSpec:
        """The wrench (F_O at x_c) of quadrotor i frozen on command L (3,), from control step k on."""
        B = self.platform.B
        U = -(B[:, 3 * i : 3 * i + 3] @ (self.eff[i] * np.asarray(L, dtype=float)))
        return EventSpec(float(self.t_ctrl[k]), _INF, U[:3].copy(), U[3:].copy(), "body", "com")

    def _reallocate(self) -> None:
        dropped, weak = [], {}
        known = np.zeros(6)
        B = self.platform.B
        for f in self.scenario.faults:
            i = f.quadrotor
            if not self.detected[i]:
                continue
            if f.mode is FaultMode.WEAK:
                weak[i] = f.thrust_scale
            else:
                dropped.append(i)
                if f.mode is FaultMode.STUCK:
                    known -= B[:, 3 * i : 3 * i + 3] @ self.frozen[i]
        try:
            self.allocator = ReducedAllocator(self.platform, dropped, weak, self.solver, known)
        except SmqError as e:  # no quadrotor left, or none the solver can use: the controller cannot do better
            self.note = f"after detection, no allocation without the failed quadrotors ({e}); the allocator goes on"

    def thrust_mapping(self, B: FloatArray) -> FloatArray:
        """The true plant's mapping (6, 3n) from the design's B (6, 3n) (rigid/quadrotors): ``B diag(eff)``,
        with a stuck quadrotor's block zero (its wrench is an event)."""
        e = np.where(np.isnan(self.frozen[:, 0]), self.eff, 0.0)
        return np.ascontiguousarray(B * np.repeat(e, 3)[None, :])

    def delivered_log(self, L: FloatArray, m: int) -> None:
        """Turn the logged commands L (>= m, n, 3) of the rigid/quadrotors plants into delivered thrust vectors."""
        for s, (k0, eff, frozen) in enumerate(self.segments):
            k1 = self.segments[s + 1][0] if s + 1 < len(self.segments) else m
            if k0 >= m:
                break
            if np.all(eff == 1.0) and np.isnan(frozen).all():
                continue
            seg = L[k0:k1]
            seg *= eff[None, :, None]
            stuck = ~np.isnan(frozen[:, 0])
            seg[:, stuck] = (frozen[stuck] * eff[stuck, None])[None]

    def series(self, m: int) -> tuple[NDArray[np.bool_], NDArray[np.bool_]]:
        """(failed, detected), each (m, n) bool: per control step, the quadrotors failed and detected by then."""
        n = self.platform.n
        failed, detected = np.zeros((m, n), dtype=bool), np.zeros((m, n), dtype=bool)
        for j, f in enumerate(self.scenario.faults):
            if 0 <= self.plan.k_fail[j] < m:
                failed[self.plan.k_fail[j] :, f.quadrotor] = True
            if 0 <= self.plan.k_detect[j] < m:
                detected[self.plan.k_detect[j] :, f.quadrotor] = True
        return failed, detected

    def delivered(self, L: FloatArray) -> FloatArray:
        """What the MuJoCo quadrotors are commanded: frozen rows for stuck ones, ``eff`` times the command."""
        out = L * self.eff[:, None]
        stuck = ~np.isnan(self.frozen[:, 0])
        if stuck.any():
            out[stuck] = self.frozen[stuck] * self.eff[stuck, None]
        return out
