"""The parameters of run k of a campaign: drawn from its seed, turned into the run's scenario.

Run ``k`` has the seed ``s = base_seed + k``: the scenario's noise and gusts use ``s`` (the
scenario's ``seed``), and the drawn parameters come from their own generator seeded by
``[s, DRAW_STREAM]``, so a row depends on its seed alone (not on the run count, the order in
which runs finish or the backend). Every variable of the campaign is drawn in a fixed order,
also when its interval is a single value (``uniform(a, a) == a``): adding an uncertainty key
changes the draws of the keys after it, never the seed stream of the simulation.
"""

from __future__ import annotations

from dataclasses import dataclass, replace
from typing import Any

import numpy as np

from smqtool.campaign.spec import CampaignSpec
from smqtool.simulation.scenario.spec import EventSpec, FaultMode, FaultSpec, PayloadSpec, ScenarioSpec

__all__ = ["DRAW_STREAM", "RunDraw", "draw_run", "parameter_names"]

#: Second seed word of the parameter generator (keeps it apart from the simulation's noise, seeded by ``s``).
DRAW_STREAM = 0x5EED_CA3F


@dataclass(frozen=True)
class RunDraw:
    """What run k flies.

    Attributes
    ----------
    run : int
        Run index k (0-based).
    seed : int
        ``base_seed + k``.
    params : dict of str to float or str
        The drawn parameters by column name (:func:`parameter_names` order): floats, and the
        failing quadrotors as ``q<i>`` names (1-based, as in scenario files).
    scenario : ScenarioSpec
        The base scenario with the draws applied (``dataclasses.replace``) and ``seed`` = ``seed``.
    """

    run: int
    seed: int
    params: dict[str, float | str]
    scenario: ScenarioSpec


def _has_payload(spec: CampaignSpec) -> bool:
    u = spec.uncertainty
    return u is not None and (u.payload_mass[1] > 0.0)


def _has_wrench(spec: CampaignSpec) -> bool:
    u = spec.uncertainty
    return u is not None and bool(np.any(u.force_half_width > 0) or np.any(u.torque_half_width > 0))


def parameter_names(spec: CampaignSpec) -> list[str]:
    """Column names of the drawn parameters (only those the campaign draws)."""
    u, d = spec.uncertainty, spec.draws
    names: list[str] = []
    if _has_payload(spec):
        names += ["payload_kg", "payload_com_x_m", "payload_com_y_m", "payload_com_z_m"]
    if u is not None and u.mass_scale != (1.0, 1.0):
        names.append("mass_scale")
    if u is not None and u.inertia_scale != (1.0, 1.0):
        names.append("inertia_scale")
    if u is not None and "*" in u.thrust_scale:
        names.append("thrust_scale")
    if _has_wrench(spec):
        names += [f"{w}_{a}" for w in ("force_N", "torque_Nm") for a in "xyz"]
    if d.force_std is not None:
        names.append("gust_force_std_N")
    if d.torque_std is not None:
        names.append("gust_torque_std_Nm")
    count = u.fault_count if u is not None else 0
    for j in range(count):
        suffix = "" if count == 1 else f"_{j + 1}"
        names += [f"fault_quadrotor{suffix}", f"fault_at_s{suffix}"]
    return names


def _uniform(rng: np.random.Generator, iv: tuple[float, float]) -> float:
    x = float(rng.uniform(iv[0], iv[1]))
    return min(max(x, iv[0]), iv[1])  # rounding of lo + (hi - lo) u may step past hi


def _box(rng: np.random.Generator, lo: np.ndarray, hi: np.ndarray) -> np.ndarray:
    return np.array([_uniform(rng, (float(a), float(b))) for a, b in zip(lo, hi, strict=True)])


def draw_run(spec: CampaignSpec, k: int) -> RunDraw:
    """The seed, parameters and scenario of run ``k`` (module docstring)."""
    seed = spec.base_seed + k
    rng = np.random.default_rng([seed, DRAW_STREAM])
    u, d = spec.uncertainty, spec.draws
    names = set(parameter_names(spec))
    p: dict[str, Any] = {}
    kw: dict[str, Any] = {"seed": seed, "name": f"{spec.scenario.name}-run{k}"}
    if u is not None:
        mass = _uniform(rng, u.payload_mass)
        com = _box(rng, u.payload_com_min, u.payload_com_max)
        if "payload_kg" in names:
            p.update(
                payload_kg=mass,
                payload_com_x_m=float(com[0]),
                payload_com_y_m=float(com[1]),
                payload_com_z_m=float(com[2]),
            )
            kw["payload"] = PayloadSpec(mass_kg=mass, com_m=com)
        for key in ("mass_scale", "inertia_scale"):
            x = _uniform(rng, getattr(u, key))
            if key in names:
                p[key] = kw[key] = x
        x = _uniform(rng, u.thrust_scale.get("*", (1.0, 1.0)))
        if "thrust_scale" in names:
            p["thrust_scale"] = kw["thrust_scale"] = x
        force = _box(rng, -u.force_half_width, u.force_half_width)
        torque = _box(rng, -u.torque_half_width, u.torque_half_width)
        if _has_wrench(spec):
            p.update({f"force_N_{a}": float(v) for a, v in zip("xyz", force, strict=True)})
            p.update({f"torque_Nm_{a}": float(v) for a, v in zip("xyz", torque, strict=True)})
            event = EventSpec(0.0, spec.duration + 1.0, force, torque, u.disturbance_frame, "com")
            kw["events"] = (*spec.scenario.events, event)
    for attr, col in (("force_std", "gust_force_std_N"), ("torque_std", "gust_torque_std_Nm")):
        iv = getattr(d, attr)
        x = _uniform(rng, iv) if iv is not None else 0.0
        if iv is not None:
            p[col] = kw[attr] = x
    kw["faults"] = _faults(spec, rng, p)
    if not kw["faults"]:
        del kw["faults"]
    return RunDraw(run=k, seed=seed, params=p, scenario=replace(spec.scenario, **kw))


def _faults(spec: CampaignSpec, rng: np.random.Generator, p: dict[str, Any]) -> tuple[FaultSpec, ...]:
    u, d = spec.uncertainty, spec.draws
    count = u.fault_count if u is not None else 0
    if count == 0:
        return ()
    quads = sorted(int(q) for q in rng.choice(spec.platform.n, size=count, replace=False))
    window = d.fault_window if d.fault_window is not None else (0.0, spec.duration)
    out = []
    for j, q in enumerate(quads):
        at = _uniform(rng, window)
        if at >= spec.duration:  # the whole run [0, duration): never at its very end
            at = float(np.nextafter(spec.duration, 0.0))
        suffix = "" if count == 1 else f"_{j + 1}"
        p[f"fault_quadrotor{suffix}"] = f"q{q + 1}"
        p[f"fault_at_s{suffix}"] = at
        scale = d.fault_thrust_scale if d.fault_mode is FaultMode.WEAK else 1.0
        out.append(
            FaultSpec(quadrotor=q, at_s=at, mode=d.fault_mode, thrust_scale=scale, detected_after_s=d.detected_after)
        )
    return tuple(out)
