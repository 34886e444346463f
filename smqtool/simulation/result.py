"""Result objects of a closed-loop simulation: time series and metrics."""

from __future__ import annotations

import copy
import enum
import re
from dataclasses import dataclass, fields
from typing import Any

import numpy as np
from numpy.typing import NDArray

FloatArray = NDArray[np.float64]
BoolArray = NDArray[np.bool_]

__all__ = ["Metrics", "Outcome", "SimStatus", "SimulationResult", "TimeSeries", "outcome", "run_warnings"]


class SimStatus(enum.StrEnum):
    """How a closed-loop run ended (str-valued: the JSON ``status`` is the value)."""

    COMPLETED = "completed"
    """The whole duration was simulated."""
    DIVERGED = "diverged"
    """The tracking error left the divergence bounds or the state became non-finite."""
    STOPPED = "stopped"
    """The ``stop`` infeasible policy ended the run at an infeasible command."""


class Outcome(enum.StrEnum):
    """The verdict of a run at a glance (str-valued: the JSON ``outcome`` is the value).

    Finer than :class:`SimStatus`: a run that simulated the whole duration is
    ``COMPLETED`` only if no command was infeasible, no allocation saturated and
    no joint touched its stop; otherwise ``WARNINGS`` (see :func:`run_warnings`).
    """

    COMPLETED = "completed"
    """The whole duration was simulated, with no infeasible, saturated or joint-stop step."""
    WARNINGS = "completed with warnings"
    """The whole duration was simulated, but with infeasible commands, saturation or joint stops."""
    DIVERGED = "diverged"
    """The run diverged (:attr:`SimStatus.DIVERGED`)."""
    STOPPED = "stopped"
    """The ``stop`` infeasible policy ended the run (:attr:`SimStatus.STOPPED`)."""


_AT_TIME = re.compile(r"at t = ([-+0-9.eE]+) s")


def _parse_status(text: str) -> tuple[SimStatus, str, float | None]:
    """Split a status sentence such as ``"diverged at t = 1.250 s"`` into (status, reason, time)."""
    for st in SimStatus:
        if text == st.value:
            return st, "", None
        if text.startswith(st.value):
            found = _AT_TIME.search(text)
            return st, text, float(found.group(1)) if found else None
    raise ValueError(f"unknown simulation status {text!r} (one of: {', '.join(s.value for s in SimStatus)})")


@dataclass(frozen=True)
class TimeSeries:
    """Logged at every control step (the control rate).

    Attributes
    ----------
    t : ndarray, shape (m,)
        [s].
    x, x_d : ndarray, shape (m, 3)
        Tracked point, actual (true state) and desired, F_W [m].
    ypr, ypr_d : ndarray, shape (m, 3)
        Frame attitude and desired attitude as ZYX angles (yaw, pitch, roll) [rad].
    e_x : ndarray, shape (m, 3)
        Position error of the tracked point (true state), F_W [m].
    e_att : ndarray, shape (m,)
        Attitude error (S3Q: rotation angle of R_d^T R_o; S2Q: pointing-direction angle) [rad].
    roll : ndarray, shape (m,)
        Rotation about the bar relative to the desired frame (S2Q, Lemma 1) [rad]; zeros for rank 6.
    V : ndarray, shape (m,)
        Lyapunov function (Theorem 1 / 2) evaluated on the controller's (measured) state [J].
    dissipation : ndarray, shape (m,)
        ``k_v |e|^2`` [W], the theorem's ``-dV/dt`` for the ideal closed loop.
    U_cmd, U_applied : ndarray, shape (m, 6)
        Commanded wrench and the wrench the thrust vectors produce, F_O at x_c [N, N m].
    Lambda : ndarray, shape (m, n, 3)
        Thrust vectors acting on the frame, F_O [N].
    thrust_use, tilt : ndarray, shape (m, n)
        |Lambda_i| / lambda_bar_i [-] and the angle to p_i [rad].
    infeasible, saturated : ndarray of bool, shape (m,)
        Commanded wrench infeasible (policy applied) / allocation on a constraint.
    on_stop, stop_torque : ndarray, shape (m, n), optional
        Joint i on its stop (bool) / magnitude of the stop's torque [N m]; None for
        plants without stop torques (``rigid``, ``quadrotors``).
    failed, detected : ndarray of bool, shape (m, n), optional
        Quadrotor i has failed / its failure is detected by control step k (scenario ``faults``,
        :mod:`smqtool.simulation.loop.faults`); None for a run without faults.
    """

    t: FloatArray
    x: FloatArray
    x_d: FloatArray
    ypr: FloatArray
    ypr_d: FloatArray
    e_x: FloatArray
    e_att: FloatArray
    roll: FloatArray
    V: FloatArray
    dissipation: FloatArray
    U_cmd: FloatArray
    U_applied: FloatArray
    Lambda: FloatArray
    thrust_use: FloatArray
    tilt: FloatArray
    infeasible: BoolArray
    saturated: BoolArray
    on_stop: BoolArray | None = None
    stop_torque: FloatArray | None = None
    failed: BoolArray | None = None
    detected: BoolArray | None = None


@dataclass(frozen=True)
class Metrics:
    """Summary figures of a run (``metrics.json``); angles in degrees, lengths in metres.

    ``status`` says how the run ended; ``reason`` (free text, empty for a completed
    run) and ``stopped_at_s`` (simulated time of the divergence or stop [s], None for a
    completed run) say why and when. A status sentence given as ``status`` (``"diverged
    at t = 1.250 s"``) is split into the three (the runner may pass either form).
    """

    design: str
    task: str
    scenario: str
    plant: str
    controller: str
    status: SimStatus | str
    simulated_s: float
    position_rms_m: float
    position_max_m: float
    attitude_rms_deg: float
    attitude_max_deg: float
    attitude_kind: str
    roll_rms_deg: float | None
    roll_max_deg: float | None
    peak_thrust_use: list[float]
    peak_tilt_deg: list[float]
    joint_range_deg: list[float]
    infeasible_steps: int
    saturated_steps: int
    control_steps: int
    joint_stop_steps: list[int]
    control_rate_hz: float
    sim_rate_hz: float
    wall_time_s: float
    real_time_factor: float
    settings: dict[str, Any]
    reason: str = ""
    stopped_at_s: float | None = None
    joint_time_on_stop_s: list[float] | None = None
    joint_peak_stop_torque_Nm: list[float] | None = None
    #: the scenario's failures and what the run did after them (:mod:`smqtool.simulation.loop.fault_metrics`)
    faults: dict[str, Any] | None = None

    def __post_init__(self) -> None:
        if not isinstance(self.status, SimStatus):
            st, reason, at = _parse_status(str(self.status))
            object.__setattr__(self, "status", st)
            if reason and not self.reason:
                object.__setattr__(self, "reason", reason)
            if at is not None and self.stopped_at_s is None:
                object.__setattr__(self, "stopped_at_s", at)

    @property
    def completed(self) -> bool:
        """Whether the whole duration was simulated."""
        return self.status == SimStatus.COMPLETED

    def to_dict(self) -> dict[str, Any]:
        """Plain dict with stable keys (README, "simulate"); the JSON document is made from it in report/.

        ``status`` is the :class:`SimStatus` value; ``reason`` and ``stopped_at_s`` are
        present only for a run that did not complete. Floats are passed as they are
        (an undefined figure of a diverged run may be NaN; the JSON writer makes it null).
        """
        doc = {f.name: getattr(self, f.name) for f in fields(self) if f.name not in ("reason", "stopped_at_s")}
        for key in ("joint_time_on_stop_s", "joint_peak_stop_torque_Nm", "faults"):  # absent when not modelled
            if doc[key] is None:
                del doc[key]
        doc["status"] = SimStatus(self.status).value
        settings = doc.pop("settings")  # added keys go before it: "settings" stays last
        doc["outcome"] = outcome(self)[0].value
        doc["warnings"] = run_warnings(self)
        doc["settings"] = copy.deepcopy(settings)
        if not self.completed:
            doc["reason"] = self.reason
            doc["stopped_at_s"] = self.stopped_at_s
        return doc


@dataclass(frozen=True)
class SimulationResult:
    """A closed-loop run: what happened (time series) and how well (metrics).

    ``compile_time_s`` is the wall time numba spent compiling kernels during the run [s]
    (the first run after an install; 0 when they came from the cache). It is not part of
    ``metrics.wall_time_s`` nor of ``metrics.real_time_factor``.
    """

    series: TimeSeries
    metrics: Metrics
    quadrotor_names: tuple[str, ...]
    compile_time_s: float = 0.0


def run_warnings(m: Metrics) -> dict[str, Any]:
    """What makes a run "completed with warnings": counts and times (the JSON ``warnings``).

    Returns
    -------
    dict
        ``infeasible_steps`` and ``saturated_steps`` (control steps, int) and
        ``joint_stop_s``: time each joint spent on its stop [s], one float per
        quadrotor (the plant's measured time when it reports one, otherwise the
        stop's integration steps over the simulation rate).
    """
    if m.joint_time_on_stop_s is not None:
        stop_s = [float(v) for v in m.joint_time_on_stop_s]
    else:
        stop_s = [float(k) / m.sim_rate_hz if m.sim_rate_hz > 0 else float(k) for k in m.joint_stop_steps]
    return {"infeasible_steps": int(m.infeasible_steps), "saturated_steps": int(m.saturated_steps),
            "joint_stop_s": stop_s}  # fmt: skip


def _plural(k: int, one: str, many: str) -> str:
    return f"{k} {one if k == 1 else many}"


def outcome(m: Metrics, names: tuple[str, ...] | None = None) -> tuple[Outcome, str]:
    """Classify a run: :class:`Outcome` and a one-line reason (with counts for the warnings).

    Parameters
    ----------
    m : Metrics
    names : tuple of str, optional
        Quadrotor names for the joint-stop warning (default ``joint 1``, ``joint 2``...).

    Returns
    -------
    (Outcome, str)
        E.g. ``(Outcome.WARNINGS, "completed with warnings: 2 infeasible commands, 460
        saturated steps")``; a diverged or stopped run's reason is its status sentence.
    """
    if m.status == SimStatus.DIVERGED:
        return Outcome.DIVERGED, m.reason or Outcome.DIVERGED.value
    if m.status == SimStatus.STOPPED:
        return Outcome.STOPPED, m.reason or Outcome.STOPPED.value
    w = run_warnings(m)
    parts = []
    if w["infeasible_steps"]:
        parts.append(_plural(w["infeasible_steps"], "infeasible command", "infeasible commands"))
    if w["saturated_steps"]:
        parts.append(_plural(w["saturated_steps"], "saturated step", "saturated steps"))
    labels = names if names is not None and len(names) == len(w["joint_stop_s"]) else None
    stops = [
        f"{labels[i] if labels else f'joint {i + 1}'} on its stop {sec:.3g} s"
        for i, sec in enumerate(w["joint_stop_s"])
        if sec > 0
    ]
    parts += stops
    if m.faults is not None and m.faults.get("recovery") == "not recovered":
        parts.append(f"not recovered after the failure ({m.faults.get('reason', '')})")
    if not parts:
        return Outcome.COMPLETED, Outcome.COMPLETED.value
    return Outcome.WARNINGS, f"{Outcome.WARNINGS.value}: {', '.join(parts)}"
