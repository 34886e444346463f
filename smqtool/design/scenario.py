"""Simulation scenario and gains files (YAML): schema, strict loading into typed specs.

A scenario says *under which conditions* a task is flown in ``smqtool simulate``:
controller gains, rates, initial pose error, external wrench events, sensor noise
and delay, unmodelled disturbances, parameter mismatch, the low-level quadrotor
loop of the ``quadrotors`` plant, and the random seed. Every field is optional;
the defaults are an ideal, noise-free run. Schema (units in the key names or
comments; angles in degrees)::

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

``point`` is ``com``, ``tool-tip`` or a position in design coordinates [m]. A
gains file holds only the ``controller`` mapping's keys.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np
from numpy.typing import NDArray

from smqtool.design.loader import designs_dir, load_yaml
from smqtool.design.schema import Reader, join
from smqtool.errors import TaskError

FloatArray = NDArray[np.float64]

__all__ = [
    "EventSpec",
    "GainsSpec",
    "ScenarioSpec",
    "bundled_scenarios",
    "load_gains",
    "load_scenario",
    "parse_gains",
    "parse_scenario",
]

_GAIN_KEYS = ("k_x", "k_r", "k_v", "eta")


@dataclass(frozen=True)
class GainsSpec:
    """Gains of (20)/(37); ``None`` entries fall back to the controller's defaults."""

    k_x: float | None = None
    k_r: float | None = None
    k_v: float | None = None
    eta: FloatArray | None = None


@dataclass(frozen=True)
class EventSpec:
    """An external wrench applied over ``[start, end)``.

    Attributes
    ----------
    start, end : float
        Time window [s].
    force, torque : ndarray, shape (3,)
        [N], [N m], components in F_W (``frame='world'``) or F_O (``'body'``).
    frame : str
    point : str or ndarray
        ``'com'``, ``'tool-tip'``, or a point in design coordinates [m] (F_O axes).
    """

    start: float
    end: float
    force: FloatArray
    torque: FloatArray
    frame: str
    point: str | FloatArray


@dataclass(frozen=True)
class ScenarioSpec:
    """A validated scenario file (see the module docstring for meanings and units)."""

    name: str = "ideal"
    description: str = ""
    seed: int = 0
    duration: float | None = None
    control_rate_hz: float = 500.0
    sim_rate_hz: float = 1000.0
    gains: GainsSpec = field(default_factory=GainsSpec)
    initial_position_error: FloatArray = field(default_factory=lambda: np.zeros(3))
    initial_attitude_error: FloatArray = field(default_factory=lambda: np.zeros(3))  # [yaw, pitch, roll] rad
    position_noise: float = 0.0
    attitude_noise: float = 0.0  # rad
    velocity_noise: float = 0.0
    rate_noise: float = 0.0  # rad/s
    delay: float = 0.0
    force_std: float = 0.0
    torque_std: float = 0.0
    correlation_time: float = 1.0
    mass_scale: float = 1.0
    inertia_scale: float = 1.0
    low_level_bandwidth: float = 40.0  # rad/s
    low_level_damping: float = 0.8
    thrust_lag: float = 0.02
    roll_damping: float = 0.0
    events: tuple[EventSpec, ...] = ()
    infeasible_policy: str = "nearest"
    source: str = ""


def scenarios_dir() -> Path:
    """Folder of bundled scenarios (``designs/scenarios``)."""
    return designs_dir() / "scenarios"


def bundled_scenarios() -> list[str]:
    """Names of bundled scenarios."""
    return sorted(p.stem for p in scenarios_dir().glob("*.yaml"))


def _resolve(spec: str | Path) -> Path:
    p = Path(spec)
    if p.is_file():
        return p
    cand = scenarios_dir() / f"{spec}.yaml"
    if cand.is_file():
        return cand
    names = ", ".join(bundled_scenarios())
    raise TaskError(str(spec), "", f"no such scenario file or bundled scenario (bundled: {names})")


def parse_gains(r: Reader, node: Any, path: str) -> GainsSpec:
    """Validate a gains mapping (keys k_x, k_r, k_v, eta) at ``path``."""
    g = r.mapping(node, path, required=(), optional=_GAIN_KEYS)
    eta = None
    if "eta" in g:
        eta = r.vector(g["eta"], join(path, "eta"))
        if np.any(eta <= 0) or len(set(np.round(eta, 12))) < 3:
            raise r.fail(join(path, "eta"), "must be three distinct positive numbers (Section IV-A)")
    return GainsSpec(
        k_x=r.number(g["k_x"], join(path, "k_x"), gt=0) if "k_x" in g else None,
        k_r=r.number(g["k_r"], join(path, "k_r"), gt=0) if "k_r" in g else None,
        k_v=r.number(g["k_v"], join(path, "k_v"), gt=0) if "k_v" in g else None,
        eta=eta,
    )


def load_gains(spec: str | Path) -> GainsSpec:
    """Load a gains file (the keys of a scenario's ``controller`` block)."""
    path = Path(spec)
    if not path.is_file():
        raise TaskError(str(spec), "", "no such gains file")
    r = Reader(str(path), error=TaskError)
    return parse_gains(r, load_yaml(path, TaskError), "")


def load_scenario(spec: str | Path) -> ScenarioSpec:
    """Load a scenario by path or bundled name."""
    path = _resolve(spec)
    return parse_scenario(load_yaml(path, TaskError), str(path))


def _point(r: Reader, node: Any, path: str) -> str | FloatArray:
    if isinstance(node, str):
        if node not in ("com", "tool-tip"):
            raise r.fail(path, f"must be 'com', 'tool-tip' or a position [x, y, z], got {node!r}")
        return node
    return r.vector(node, path)


def parse_scenario(doc: Any, source: str) -> ScenarioSpec:
    """Validate a parsed scenario document."""
    r = Reader(source, error=TaskError)
    top = r.mapping(
        doc,
        "",
        required=(),
        optional=(
            "name", "description", "seed", "duration", "control_rate_hz", "sim_rate_hz", "controller",
            "initial_error", "sensor", "disturbance", "mismatch", "low_level", "roll_damping", "events",
            "infeasible_policy",
        ),
    )  # fmt: skip
    kw: dict[str, Any] = {"source": source}
    if "name" in top:
        kw["name"] = r.string(top["name"], "name")
    if "description" in top:
        kw["description"] = r.string(top["description"], "description")
    if "seed" in top:
        s = top["seed"]
        if isinstance(s, bool) or not isinstance(s, int) or s < 0:
            raise r.fail("seed", f"must be a non-negative integer, got {s!r}")
        kw["seed"] = s
    if "duration" in top:
        kw["duration"] = r.number(top["duration"], "duration", gt=0)
    for key in ("control_rate_hz", "sim_rate_hz"):
        if key in top:
            kw[key] = r.number(top[key], key, gt=0, le=1e5)
    if "controller" in top:
        kw["gains"] = parse_gains(r, top["controller"], "controller")
    if "initial_error" in top:
        ie = r.mapping(top["initial_error"], "initial_error", required=(), optional=("position", "attitude_deg"))
        if "position" in ie:
            kw["initial_position_error"] = r.vector(ie["position"], "initial_error.position")
        if "attitude_deg" in ie:
            kw["initial_attitude_error"] = np.radians(r.vector(ie["attitude_deg"], "initial_error.attitude_deg"))
    if "sensor" in top:
        skeys = ("position_noise", "attitude_noise_deg", "velocity_noise", "rate_noise_deg", "delay")
        sn = r.mapping(top["sensor"], "sensor", required=(), optional=skeys)
        for key in skeys:
            if key in sn:
                val = r.number(sn[key], join("sensor", key), ge=0)
                kw[key.removesuffix("_deg")] = math.radians(val) if key.endswith("_deg") else val
    if "disturbance" in top:
        dkeys = ("force_std", "torque_std", "correlation_time")
        dn = r.mapping(top["disturbance"], "disturbance", required=(), optional=dkeys)
        for key in dkeys:
            if key in dn:
                bound = {"gt": 0.0} if key == "correlation_time" else {"ge": 0.0}
                kw[key] = r.number(dn[key], join("disturbance", key), **bound)
    if "mismatch" in top:
        mm = r.mapping(top["mismatch"], "mismatch", required=(), optional=("mass_scale", "inertia_scale"))
        for key in ("mass_scale", "inertia_scale"):
            if key in mm:
                kw[key] = r.number(mm[key], join("mismatch", key), gt=0)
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
    if "events" in top:
        evs = []
        for k, en in enumerate(r.sequence(top["events"], "events")):
            ep = join("events", k)
            e = r.mapping(en, ep, required=("start", "end"), optional=("force", "torque", "frame", "point"))
            start = r.number(e["start"], join(ep, "start"), ge=0)
            end = r.number(e["end"], join(ep, "end"))
            if end <= start:
                raise r.fail(join(ep, "end"), f"must be after start ({start:g} s), got {end:g}")
            frame = r.string(e.get("frame", "world"), join(ep, "frame"))
            if frame not in ("world", "body"):
                raise r.fail(join(ep, "frame"), f"must be 'world' or 'body', got {frame!r}")
            evs.append(
                EventSpec(
                    start=start,
                    end=end,
                    force=r.vector(e["force"], join(ep, "force")) if "force" in e else np.zeros(3),
                    torque=r.vector(e["torque"], join(ep, "torque")) if "torque" in e else np.zeros(3),
                    frame=frame,
                    point=_point(r, e.get("point", "com"), join(ep, "point")),
                )
            )
        kw["events"] = tuple(evs)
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
