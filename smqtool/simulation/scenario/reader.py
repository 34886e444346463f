"""Scenario and gains files: build a :class:`~smqtool.simulation.scenario.spec.ScenarioSpec` from the YAML mapping.

:mod:`smqtool.io` finds and parses the file (strict YAML); this module
checks the schema. Every field is optional; the defaults are an ideal,
noise-free run. Schema (units in the key names or comments; angles in degrees)::

    name: s3q-hover-lab
    description: ...
    seed: 1
    duration: 20              # [s] simulated time (default: the task's duration)
    control_rate_hz: 500      # high-level control + allocation rate (paper: ~500 Hz)
    sim_rate_hz: 1000         # fixed integration step = 1/sim_rate_hz
    controller: {k_x: 20, k_r: 12, k_v: 6, eta: [1.0, 1.1, 1.2]}
    initial_error: {position: [0.1, 0, 0], attitude_deg: [5, 0, 0]}  # [m] F_W; [yaw, pitch, roll]
    sensor: {position_noise: 0.005, attitude_noise_deg: 0.5, velocity_noise: 0.02,
             rate_noise_deg: 1.0, delay: 0.02}                       # 1-sigma; delay [s]
    disturbance: {force_std: 0.3, torque_std: 0.03, correlation_time: 1.0}  # OU process [N, N m, s]
    mismatch: {mass_scale: 1.05, inertia_scale: 1.1}  # TRUE frame relative to the design
    low_level: {bandwidth: 30, damping: 0.8, thrust_lag: 0.03}  # [rad/s], [-], [s] (quadrotors plant)
    roll_damping: 0.0         # [N m s/rad] unmodelled damping about the S2Q bar (Lemma 1's b_u)
    events:                   # external wrenches (the paper's pushes, Section VI)
      - {start: 4, end: 6, force: [5, 0, 0], torque: [0, 0, 0], frame: world, point: com}
    infeasible_policy: nearest   # nearest (SOCP projection onto the feasible set) | stop
    faults:                   # quadrotors failing in flight
      - {quadrotor: q2, at: 6.0, mode: dead, detected_after: 0.1}   # dead | stuck | weak
      - {quadrotor: q3, at: 8.0, mode: weak, thrust_scale: 0.5}      # no detected_after: never detected
    payload: {mass_kg: 0.5, com_m: [0.1, 0, 0.05]}   # point mass on the TRUE frame, design coordinates
    thrust_scale: 0.9         # every TRUE rotor gives this fraction of its command (and of lambda_max)

A fault's ``quadrotor`` is ``q1`` .. ``qn`` (the design's order), ``at`` [s]
lies in [0, duration), ``detected_after`` [s] >= 0 and ``thrust_scale`` in
(0, 1] (``weak`` only). A quadrotor fails at most once. The quadrotor count
and, when the file gives no ``duration``, the task's end are checked by
:func:`check_faults` once the design and the task are known. A fault after
the end of a run shortened on the command line (``--duration``) is not an
error: it is not reached, and the metrics say so.

``point`` is ``com``, ``tool-tip`` or a position in design coordinates [m]. A
gains file holds only the ``controller`` mapping's keys.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.errors import TaskError
from smqtool.io.files import bundled_names, resolve_named_file, scenarios_dir
from smqtool.io.loader import load_yaml
from smqtool.io.schema import Reader, join, printable
from smqtool.simulation.scenario.spec import EventSpec, FaultMode, FaultSpec, GainsSpec, PayloadSpec, ScenarioSpec
from smqtool.trajectory.tasks.reader import parse_gains

FloatArray = NDArray[np.float64]

__all__ = [
    "bundled_scenarios",
    "check_faults",
    "load_gains",
    "load_scenario",
    "parse_gains",
    "parse_scenario",
    "resolve_scenario_path",
    "scenarios_dir",
]

_TOP_KEYS = (
    "name", "description", "seed", "duration", "control_rate_hz", "sim_rate_hz", "controller",
    "initial_error", "sensor", "disturbance", "mismatch", "low_level", "roll_damping", "events",
    "infeasible_policy", "faults", "payload", "thrust_scale",
)  # fmt: skip
_FAULT_KEYS = ("thrust_scale", "detected_after")
_SENSOR_KEYS = ("position_noise", "attitude_noise_deg", "velocity_noise", "rate_noise_deg", "delay")
_DISTURBANCE_KEYS = ("force_std", "torque_std", "correlation_time")
#: mismatch scales lie in [MIN_SCALE, 1 / MIN_SCALE] (the true frame is 100 times lighter or heavier at most).
MIN_SCALE = 0.01


def bundled_scenarios() -> list[str]:
    """Names of bundled scenarios."""
    return bundled_names(scenarios_dir())


def resolve_scenario_path(spec: str | Path) -> Path:
    """A scenario given by path, or by the name of a bundled scenario."""
    return resolve_named_file(spec, scenarios_dir(), "scenario", TaskError)


def load_gains(spec: str | Path) -> GainsSpec:
    """Load a gains file (the keys of a scenario's ``controller`` block)."""
    path = Path(spec)
    if not path.is_file():
        raise TaskError(str(spec), "", "no such gains file")
    r = Reader(str(path), error=TaskError)
    return parse_gains(r, load_yaml(path, TaskError), "")


def load_scenario(spec: str | Path) -> ScenarioSpec:
    """Load a scenario by path or bundled name."""
    path = resolve_scenario_path(spec)
    return parse_scenario(load_yaml(path, TaskError), str(path))


def _point(r: Reader, node: Any, path: str) -> str | FloatArray:
    if isinstance(node, str):
        if node not in ("com", "tool-tip"):
            raise r.fail(path, f"must be 'com', 'tool-tip' or a position [x, y, z], got {node!r}")
        return node
    return r.vector(node, path)


def _basics(r: Reader, top: Mapping[str, Any], kw: dict[str, Any]) -> None:
    """name, description, seed, duration, rates, controller."""
    if "name" in top:
        kw["name"] = r.name(top["name"], "name")
    if "description" in top:
        kw["description"] = r.string(top["description"], "description")
    if "seed" in top:
        s = top["seed"]
        if isinstance(s, bool) or not isinstance(s, int) or not 0 <= s < 2**63:
            shown = f"{s!r}"[:40]
            raise r.fail("seed", f"must be an integer in [0, 2^63), got {shown}")
        kw["seed"] = s
    if "duration" in top:
        kw["duration"] = r.number(top["duration"], "duration", gt=0)
    for key in ("control_rate_hz", "sim_rate_hz"):
        if key in top:
            kw[key] = r.number(top[key], key, gt=0, le=1e5)
    if "controller" in top:
        kw["gains"] = parse_gains(r, top["controller"], "controller")


def _errors_and_noise(r: Reader, top: Mapping[str, Any], kw: dict[str, Any]) -> None:
    """initial_error, sensor, disturbance."""
    if "initial_error" in top:
        ie = r.mapping(top["initial_error"], "initial_error", required=(), optional=("position", "attitude_deg"))
        if "position" in ie:
            kw["initial_position_error"] = r.vector(ie["position"], "initial_error.position")
        if "attitude_deg" in ie:
            kw["initial_attitude_error"] = np.radians(r.vector(ie["attitude_deg"], "initial_error.attitude_deg"))
    if "sensor" in top:
        sn = r.mapping(top["sensor"], "sensor", required=(), optional=_SENSOR_KEYS)
        for key in _SENSOR_KEYS:
            if key in sn:
                val = r.number(sn[key], join("sensor", key), ge=0)
                kw[key.removesuffix("_deg")] = math.radians(val) if key.endswith("_deg") else val
    if "disturbance" in top:
        dn = r.mapping(top["disturbance"], "disturbance", required=(), optional=_DISTURBANCE_KEYS)
        for key in _DISTURBANCE_KEYS:
            if key in dn:
                bound = {"gt": 0.0} if key == "correlation_time" else {"ge": 0.0}
                kw[key] = r.number(dn[key], join("disturbance", key), **bound)


def _plant(r: Reader, top: Mapping[str, Any], kw: dict[str, Any]) -> None:
    """mismatch, low_level, roll_damping."""
    if "mismatch" in top:
        mm = r.mapping(top["mismatch"], "mismatch", required=(), optional=("mass_scale", "inertia_scale"))
        for key in ("mass_scale", "inertia_scale"):
            if key in mm:
                kw[key] = r.number(mm[key], join("mismatch", key), ge=MIN_SCALE, le=1 / MIN_SCALE)
    if "low_level" in top:
        ll = r.mapping(top["low_level"], "low_level", required=(), optional=("bandwidth", "damping", "thrust_lag"))
        if "bandwidth" in ll:
            kw["low_level_bandwidth"] = r.number(ll["bandwidth"], "low_level.bandwidth", gt=0)
        if "damping" in ll:
            kw["low_level_damping"] = r.number(ll["damping"], "low_level.damping", gt=0)
        if "thrust_lag" in ll:
            kw["thrust_lag"] = r.number(ll["thrust_lag"], "low_level.thrust_lag", gt=0)
    if "roll_damping" in top:
        kw["roll_damping"] = r.number(top["roll_damping"], "roll_damping", ge=0)


def _event(r: Reader, node: Any, ep: str) -> EventSpec:
    e = r.mapping(node, ep, required=("start", "end"), optional=("force", "torque", "frame", "point"))
    start = r.number(e["start"], join(ep, "start"), ge=0)
    end = r.number(e["end"], join(ep, "end"))
    if end <= start:
        raise r.fail(join(ep, "end"), f"must be after start ({start:g} s), got {end:g}")
    frame = r.string(e.get("frame", "world"), join(ep, "frame"))
    if frame not in ("world", "body"):
        raise r.fail(join(ep, "frame"), f"must be 'world' or 'body', got {frame!r}")
    return EventSpec(
        start=start,
        end=end,
        force=r.vector(e["force"], join(ep, "force")) if "force" in e else np.zeros(3),
        torque=r.vector(e["torque"], join(ep, "torque")) if "torque" in e else np.zeros(3),
        frame=frame,
        point=_point(r, e.get("point", "com"), join(ep, "point")),
    )


def _quadrotor_name(r: Reader, node: Any, path: str) -> int:
    """``q<k>`` (k >= 1) -> the 0-based index k - 1."""
    name = r.string(node, path) if isinstance(node, str) else None
    digits = name[1:] if name is not None and name.startswith("q") else ""
    if not (digits.isdigit() and digits.isascii() and len(digits) <= 6 and int(digits) >= 1):
        raise r.fail(path, f"must name a quadrotor as q1, q2, ..., got {printable(repr(node))[:40]}")
    return int(digits) - 1


def _fault(r: Reader, node: Any, fp: str) -> FaultSpec:
    f = r.mapping(node, fp, required=("quadrotor", "at", "mode"), optional=_FAULT_KEYS)
    quad = _quadrotor_name(r, f["quadrotor"], join(fp, "quadrotor"))
    at = r.number(f["at"], join(fp, "at"), ge=0)
    mode_name = r.string(f["mode"], join(fp, "mode"))
    modes = [m.value for m in FaultMode]
    if mode_name not in modes:
        raise r.fail(join(fp, "mode"), f"must be one of {', '.join(modes)}, got {printable(repr(mode_name))[:40]}")
    mode = FaultMode(mode_name)
    scale = 1.0
    if "thrust_scale" in f:
        if mode is not FaultMode.WEAK:
            raise r.fail(join(fp, "thrust_scale"), f"is used by mode weak only, not {mode.value}")
        scale = r.number(f["thrust_scale"], join(fp, "thrust_scale"), gt=0, le=1)
    elif mode is FaultMode.WEAK:
        raise r.fail(join(fp, "thrust_scale"), "required key is missing (mode weak)")
    delay = None
    if "detected_after" in f:
        delay = r.number(f["detected_after"], join(fp, "detected_after"), ge=0)
    return FaultSpec(quadrotor=quad, at_s=at, mode=mode, thrust_scale=scale, detected_after_s=delay)


def _faults_payload_scale(r: Reader, top: Mapping[str, Any], kw: dict[str, Any]) -> None:
    """faults, payload, thrust_scale."""
    if "faults" in top:
        faults: list[FaultSpec] = []
        for k, node in enumerate(r.sequence(top["faults"], "faults")):
            fault = _fault(r, node, join("faults", k))
            for j, other in enumerate(faults):
                if other.quadrotor == fault.quadrotor:
                    raise r.fail(join(join("faults", k), "quadrotor"),
                                 f"q{fault.quadrotor + 1} already fails in faults[{j}]")  # fmt: skip
            faults.append(fault)
        kw["faults"] = tuple(faults)
    if "payload" in top:
        pl = r.mapping(top["payload"], "payload", required=("mass_kg",), optional=("com_m",))
        mass = r.number(pl["mass_kg"], "payload.mass_kg", ge=0, le=1e4)
        com = r.vector(pl["com_m"], "payload.com_m") if "com_m" in pl else np.zeros(3)
        kw["payload"] = PayloadSpec(mass_kg=mass, com_m=com)
    if "thrust_scale" in top:
        kw["thrust_scale"] = r.number(top["thrust_scale"], "thrust_scale", gt=0, le=1)
    if "duration" in kw:
        check_faults(kw.get("faults", ()), None, kw["duration"], source=r.source)


def check_faults(faults: tuple[FaultSpec, ...], n_quadrotors: int | None, duration: float | None,
                 source: str) -> None:  # fmt: skip
    """Check fault entries against the design's quadrotor count and the run's duration.

    Parameters
    ----------
    faults : tuple of FaultSpec
        In file order (``faults[k]`` in messages).
    n_quadrotors : int or None
        The design's quadrotor count (``None``: not checked).
    duration : float or None
        The run's simulated duration [s] (``None``: not checked).
    source : str
        The scenario file named in the error.

    Raises
    ------
    TaskError
        ``source: faults[k].quadrotor: ...`` for a quadrotor the design does not
        have, ``faults[k].at: ...`` for a failure at or after the run's end.
    """
    for k, fault in enumerate(faults):
        fp = join("faults", k)
        if n_quadrotors is not None and not 0 <= fault.quadrotor < n_quadrotors:
            raise TaskError(source, join(fp, "quadrotor"),
                            f"q{fault.quadrotor + 1} does not exist (the design has q1..q{n_quadrotors})")  # fmt: skip
        if duration is not None and not 0.0 <= fault.at_s < duration:
            raise TaskError(source, join(fp, "at"), f"must lie within the run [0, {duration:g}) s, got {fault.at_s:g}")


def parse_scenario(doc: Any, source: str) -> ScenarioSpec:
    """Validate a parsed scenario document (module docstring)."""
    r = Reader(source, error=TaskError)
    top = r.mapping(doc, "", required=(), optional=_TOP_KEYS)
    kw: dict[str, Any] = {"source": source}
    _basics(r, top, kw)
    _errors_and_noise(r, top, kw)
    _plant(r, top, kw)
    _faults_payload_scale(r, top, kw)
    if "events" in top:
        kw["events"] = tuple(
            _event(r, en, join("events", k)) for k, en in enumerate(r.sequence(top["events"], "events"))
        )
    if "infeasible_policy" in top:
        pol = r.string(top["infeasible_policy"], "infeasible_policy")
        if pol not in ("nearest", "stop"):
            raise r.fail("infeasible_policy", f"must be 'nearest' or 'stop', got {pol!r}")
        kw["infeasible_policy"] = pol
    sim, ctl = kw.get("sim_rate_hz", 1000.0), kw.get("control_rate_hz", 500.0)
    if sim < ctl:
        raise r.fail("control_rate_hz", f"must not exceed sim_rate_hz ({sim:g})")
    if abs(sim / ctl - round(sim / ctl)) > 1e-9:
        raise r.fail("control_rate_hz", f"sim_rate_hz ({sim:g}) must be an integer multiple of it ({ctl:g})")
    return ScenarioSpec(**kw)
