"""Uncertainty files: build a :class:`~smqtool.robust.spec.Uncertainty` from the strict YAML mapping.

:mod:`smqtool.io` finds and parses the file (strict YAML: unknown and duplicate keys,
non-finite and out-of-range numbers are refused with the file and the field); this module
checks the schema. Every key but ``name`` is optional. Schema::

    name: payload-1kg
    description: an unknown payload of up to 1 kg within 5 cm of the centre, 90 % thrust
    payload: {mass_kg: [0, 1.0], com_m: {min: [-0.05, -0.05, 0.0], max: [0.05, 0.05, 0.1]}}
    mass_scale: [0.95, 1.05]          # the platform's own masses
    inertia_scale: [0.9, 1.1]         # the frame's inertia
    thrust_scale: [0.85, 1.0]         # every lambda_bar_i; or per quadrotor: {q1: [0.5, 1.0], ...}
    joint_range_deg_delta: [-2, 0]    # added to every joint range [deg]
    disturbance: {force_N: [2, 2, 1], torque_Nm: [0.2, 0.2, 0.2], frame: world}   # half-widths
    faults: {count: 1}                # every single failure (2: every pair)
    campaign: {...}                   # what a Monte Carlo campaign draws besides (smqtool.campaign.spec)

The ``campaign`` section is read and checked by :mod:`smqtool.campaign.spec` (the layer that uses
it, above this one); here it must be a mapping and is otherwise ignored, so that one file serves
``check-design --uncertainty``, ``certify-trajectory --uncertainty`` and ``simulate --runs``.

Bundled examples are in ``designs/uncertainty/``; a name is looked up like a design's.
"""

from __future__ import annotations

from collections.abc import Mapping
from pathlib import Path
from typing import Any

import numpy as np

from smqtool.errors import DesignError
from smqtool.io.loader import load_yaml
from smqtool.io.locate import bundled_names, designs_dir, resolve_named_file
from smqtool.io.schema import Reader, join
from smqtool.model.platform import Platform
from smqtool.robust.spec import Interval, Uncertainty

__all__ = ["bundled_uncertainties", "check_against", "load_uncertainty", "parse_uncertainty", "uncertainty_dir"]

_TOP = (
    "name", "description", "payload", "mass_scale", "inertia_scale", "thrust_scale",
    "joint_range_deg_delta", "disturbance", "faults", "campaign",
)  # fmt: skip
#: Bounds of the factors (the platform 100 times lighter or heavier at most).
SCALE_MIN, SCALE_MAX = 0.01, 100.0
#: Largest payload [kg] and payload offset [m].
MAX_PAYLOAD, MAX_OFFSET = 1e4, 1e4


def uncertainty_dir() -> Path:
    """Folder of the bundled uncertainty files (``designs/uncertainty``)."""
    return designs_dir() / "uncertainty"


def bundled_uncertainties() -> list[str]:
    """Names of the bundled uncertainty files."""
    return bundled_names(uncertainty_dir())


def _interval(r: Reader, node: Any, path: str, lo: float, hi: float) -> Interval:
    """``[a, b]`` with ``lo <= a <= b <= hi``."""
    if not isinstance(node, list) or len(node) != 2:
        got = f"a list of {len(node)}" if isinstance(node, list) else "not a list"
        raise r.fail(path, f"must be an interval [lo, hi] of two numbers, got {got}")
    a = r.number(node[0], join(path, 0), ge=lo, le=hi)
    b = r.number(node[1], join(path, 1), ge=lo, le=hi)
    if a > b:
        raise r.fail(path, f"is empty: lo = {a:g} > hi = {b:g}")
    return (a, b)


def _payload(r: Reader, node: Any, kw: dict[str, Any]) -> None:
    pl = r.mapping(node, "payload", required=("mass_kg",), optional=("com_m",))
    kw["payload_mass"] = _interval(r, pl["mass_kg"], "payload.mass_kg", 0.0, MAX_PAYLOAD)
    if "com_m" in pl:
        box = r.mapping(pl["com_m"], "payload.com_m", required=("min", "max"))
        lo, hi = r.vector(box["min"], "payload.com_m.min"), r.vector(box["max"], "payload.com_m.max")
        for k, (a, b) in enumerate(zip(lo, hi, strict=True)):
            if abs(a) > MAX_OFFSET or abs(b) > MAX_OFFSET:
                raise r.fail(f"payload.com_m.{'max' if abs(b) > MAX_OFFSET else 'min'}[{k}]", "beyond 10 km")
            if a > b:
                raise r.fail(f"payload.com_m.min[{k}]", f"is empty: min = {a:g} > max = {b:g}")
        kw["payload_com_min"], kw["payload_com_max"] = lo, hi


def _thrust(r: Reader, node: Any) -> dict[str, Interval]:
    if isinstance(node, list):
        return {"*": _interval(r, node, "thrust_scale", SCALE_MIN, SCALE_MAX)}
    if not isinstance(node, Mapping):
        raise r.fail("thrust_scale", "must be an interval [lo, hi], or quadrotor names mapped to intervals")
    per = r.mapping(node, "thrust_scale", required=(), optional=tuple(k for k in node if isinstance(k, str)))
    if not per:
        raise r.fail("thrust_scale", "is empty: give an interval, or one per quadrotor name")
    return {k: _interval(r, v, join("thrust_scale", k), SCALE_MIN, SCALE_MAX) for k, v in per.items()}


def _disturbance(r: Reader, node: Any, kw: dict[str, Any]) -> None:
    dn = r.mapping(node, "disturbance", required=(), optional=("force_N", "torque_Nm", "frame"))
    for key, attr in (("force_N", "force_half_width"), ("torque_Nm", "torque_half_width")):
        if key in dn:
            v = r.vector(dn[key], join("disturbance", key))
            for k, x in enumerate(v):
                if x < 0:
                    raise r.fail(f"disturbance.{key}[{k}]", f"a half-width must be >= 0, got {x:g}")
            kw[attr] = v
    if "frame" in dn:
        frame = r.name(dn["frame"], "disturbance.frame")
        if frame not in ("world", "body"):
            raise r.fail("disturbance.frame", f"must be 'world' or 'body', got {frame!r}")
        kw["disturbance_frame"] = frame


def parse_uncertainty(doc: Any, source: str) -> Uncertainty:
    """Validate a parsed uncertainty file and build its spec (module docstring)."""
    r = Reader(source)
    top: Mapping[str, Any] = r.mapping(doc, "", required=("name",), optional=_TOP[1:])
    kw: dict[str, Any] = {"name": r.name(top["name"], "name"), "source": source}
    if "description" in top:
        kw["description"] = r.string(top["description"], "description")
    if "payload" in top:
        _payload(r, top["payload"], kw)
    for key in ("mass_scale", "inertia_scale"):
        if key in top:
            kw[key] = _interval(r, top[key], key, SCALE_MIN, SCALE_MAX)
    if "thrust_scale" in top:
        kw["thrust_scale"] = _thrust(r, top["thrust_scale"])
    if "joint_range_deg_delta" in top:
        lo, hi = _interval(r, top["joint_range_deg_delta"], "joint_range_deg_delta", -89.0, 89.0)
        kw["joint_range_delta"] = (float(np.radians(lo)), float(np.radians(hi)))
    if "disturbance" in top:
        _disturbance(r, top["disturbance"], kw)
    if "campaign" in top and not isinstance(top["campaign"], Mapping):
        raise r.fail("campaign", "must be a mapping (see docs/campaigns.md)")
    if "faults" in top:
        fl = r.mapping(top["faults"], "faults", required=("count",))
        c = fl["count"]
        if isinstance(c, bool) or not isinstance(c, int) or c not in (0, 1, 2):
            raise r.fail("faults.count", f"must be 0, 1 or 2 (quadrotors failed at once), got {c!r}"[:120])
        kw["fault_count"] = c
    return Uncertainty(**kw)


def load_uncertainty(spec: str | Path) -> Uncertainty:
    """Load an uncertainty file by path, or by name (``./designs/uncertainty/`` first, then bundled)."""
    path = resolve_named_file(spec, uncertainty_dir(), "uncertainty file", DesignError)
    return parse_uncertainty(load_yaml(path, DesignError), str(path))


def check_against(u: Uncertainty, platform: Platform) -> None:
    """The parts of an uncertainty file that depend on the design: quadrotor names, ranges, fault count.

    Raises
    ------
    DesignError
        Naming the uncertainty file and the field.
    """
    names = [q.name for q in platform.quadrotors]
    for key in u.thrust_scale:
        if key != "*" and key not in names:
            raise DesignError(u.source, f"thrust_scale.{key}", f"no quadrotor {key!r} in {platform.name} ({names})")
    lo = float(np.min(platform.joint_range)) + u.joint_range_delta[0]
    hi = float(np.max(platform.joint_range)) + u.joint_range_delta[1]
    if lo <= 0 or hi >= np.pi / 2:
        raise DesignError(
            u.source, "joint_range_deg_delta", f"takes a joint range of {platform.name} out of (0, 90) degrees"
        )
    if u.fault_count >= platform.n:
        raise DesignError(
            u.source,
            "faults.count",
            f"must be below the {platform.n} quadrotors of {platform.name}, got {u.fault_count}",
        )
