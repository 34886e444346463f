"""Scale invariance of the capability figures (issue 22, item 3).

A design scaled in length by s, in mass by s_m and in gravity by s_g (thrust bounds scale with
weight, s_m s_g) has figures scaled by the physical laws: forces by s_m s_g, torques by
s_m s_g s, payload by s_m, the hover margin (a force in the metric ``(u_f, u_tau / L)``) by
s_m s_g; headings do not change. Checked on every bundled design for s, s_m, s_g in
{1e-3, 1, 1e3}, to 1e-6 relative: so no tolerance inside the fast path may be absolute.
"""

from __future__ import annotations

import dataclasses
import itertools

import numpy as np
import pytest

from smqtool.io import load_design
from smqtool.model.platform import Frame, Platform
from smqtool.wrenchset.assessment import assess_design

DESIGNS = ["s3q-prototype", "s2q-prototype", "s3q-tilted", "s4q-square", "s6q-hexagon", "collinear-3q"]
FACTORS = (1e-3, 1.0, 1e3)


def scaled(p: Platform, s: float, sm: float, sg: float) -> Platform:
    """The platform with lengths x s, masses x s_m, gravity x s_g (inertias x s_m s^2, thrusts x s_m s_g)."""
    quads = tuple(
        dataclasses.replace(
            q,
            position=q.position * s,
            mass=q.mass * sm,
            inertia=q.inertia * sm * s**2,
            max_thrust=q.max_thrust * sm * sg,
            joint_offset=q.joint_offset * s,
        )
        for q in p.quadrotors
    )
    frame = Frame(p.frame.mass * sm, p.frame.inertia * sm * s**2)
    tip = None if p.tool_tip is None else p.tool_tip * s
    return Platform(name=p.name, frame=frame, quadrotors=quads, gravity=p.gravity * sg, tool_tip=tip)


def _figures(p: Platform) -> dict[str, float | None]:
    return {k: v for k, v in assess_design(p).figures().items() if not isinstance(v, bool)}


#: How each figure scales: (power of s, power of s_m, power of s_g); None: not checked here.
def _law(key: str) -> tuple[int, int, int] | None:
    if key in ("max_payload_kg", "mass_kg"):
        return (0, 1, 0)
    if key == "hover_margin_length_m":
        return (1, 0, 0)
    if key.startswith(("max_lateral_force_N", "max_horizontal_force_N", "hover_margin")) and key not in (
        "max_lateral_force_N.min_heading_deg",
        "hover_margin_stationarity",
    ):
        return (0, 1, 1)
    if key.startswith(("max_torque_Nm", "max_torque_signed_Nm")):
        return (1, 1, 1)
    # not checked: min_heading_deg (the minimiser of a flat minimum, or one of several equal
    # minima of a symmetric design: ill-conditioned, while the minimum itself is checked) and
    # hover_margin_stationarity (a round-off residual, 0 in exact arithmetic)
    return None


@pytest.mark.parametrize("name", DESIGNS)
def test_capability_figures_scale_by_the_physical_laws(name):
    base = load_design(name).platform
    ref = _figures(base)
    checked = 0
    for s, sm, sg in itertools.product(FACTORS, repeat=3):
        got = _figures(scaled(base, s, sm, sg))
        assert got.keys() == ref.keys()
        for key, v0 in ref.items():
            law = _law(key)
            if law is None:
                continue
            want = v0 * s ** law[0] * sm ** law[1] * sg ** law[2]
            tol = 1e-6 * max(abs(want), 1e-9 * sm * sg * float(np.max(base.max_thrust)) * s ** law[0])
            assert abs(got[key] - want) <= tol, (key, (s, sm, sg), got[key], want)
            checked += 1
    assert checked >= 27 * 5
