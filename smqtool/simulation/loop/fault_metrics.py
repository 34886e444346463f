"""What a run with quadrotor failures did after them: the ``faults`` block of ``metrics.json``.

From the first failure on: the peak position and attitude errors, and whether the position error
came back within :data:`RECOVERY_BAND_M` and stayed there to the end (the time it took), or the
platform was lost (the run ended as diverged: non-finite, past the divergence bounds, or more than
:data:`~smqtool.simulation.loop.faults.LOST_POSITION_M` from the reference after a failure). Keys
are stable; a figure that does not exist is null, never NaN.
"""

from __future__ import annotations

import enum
from typing import Any

import numpy as np

from smqtool.model.platform import Platform
from smqtool.simulation.loop.faults import LOST_POSITION_M, FaultRun
from smqtool.simulation.result import TimeSeries
from smqtool.simulation.scenario.spec import ScenarioSpec

__all__ = ["RECOVERY_BAND_M", "Recovery", "fault_metrics", "true_plant_settings"]

#: The position band [m] a run must come back into, and stay in, to count as recovered.
RECOVERY_BAND_M = 0.05


class Recovery(enum.StrEnum):
    """How a run came out of its failures (the JSON ``faults.recovery``)."""

    RECOVERED = "recovered"
    """Back within the band after the first failure, and within it to the end."""
    NOT_RECOVERED = "not recovered"
    """Completed, but outside the band at the end."""
    LOST = "lost"
    """Diverged after a failure, or more than 1 m from the reference."""
    NOT_REACHED = "not reached"
    """The run ended before the first failure acted."""


def _finite(x: float) -> float | None:
    return float(x) if np.isfinite(x) else None


def fault_metrics(
    platform: Platform, scenario: ScenarioSpec, fr: FaultRun, series: TimeSeries, status: str
) -> dict[str, Any]:
    """The ``faults`` block (module docstring) of a run that ended with ``status`` (the loop's sentence)."""
    t, m = series.t, series.t.size
    names = [q.name for q in platform.quadrotors]
    entries = []
    for j, f in enumerate(scenario.faults):
        kf, kd = fr.plan.k_fail[j], fr.plan.k_detect[j]
        entries.append({
            "quadrotor": names[f.quadrotor], "id": f"q{f.quadrotor + 1}", "mode": f.mode.value, "at_s": f.at_s,
            "thrust_scale": f.thrust_scale if f.mode.value == "weak" else None,
            "detected_after_s": f.detected_after_s,
            "acts_at_s": float(t[kf]) if 0 <= kf < m else None,
            "detected_at_s": float(t[kd]) if 0 <= kd < m else None,
        })  # fmt: skip
    acting = [k for k in fr.plan.k_fail if 0 <= k < m]
    doc: dict[str, Any] = {"events": entries, "band_m": RECOVERY_BAND_M, "lost_m": LOST_POSITION_M}
    if not acting:
        doc.update(peak_position_error_m=None, peak_attitude_error_deg=None, recovery_time_s=None,
                   recovery=Recovery.NOT_REACHED.value, reason="the run ended before the first failure")  # fmt: skip
        return doc
    k0 = min(acting)
    ex = np.linalg.norm(series.e_x[k0:], axis=1)
    doc["peak_position_error_m"] = _finite(float(np.max(ex)))
    doc["peak_attitude_error_deg"] = _finite(float(np.degrees(np.max(series.e_att[k0:]))))
    if status.startswith("diverged"):
        far = float(ex[-1]) if np.isfinite(ex[-1]) else float("inf")
        how = f"{far:.2f} m from the reference" if np.isfinite(far) else "a non-finite state"
        why = f"lost at t = {float(t[-1]):.3f} s: {how} (the limit after a failure: {LOST_POSITION_M:g} m)"
        doc.update(recovery_time_s=None, recovery=Recovery.LOST.value, reason=why)
        return doc
    outside = np.nonzero(~(ex <= RECOVERY_BAND_M))[0]
    if outside.size and outside[-1] == ex.size - 1:
        doc.update(
            recovery_time_s=None,
            recovery=Recovery.NOT_RECOVERED.value,
            reason=f"{100 * ex[-1]:.1f} cm from the reference at the end (band {100 * RECOVERY_BAND_M:g} cm)",
        )
        return doc  # fmt: skip
    back = 0.0 if not outside.size else float(t[k0 + outside[-1] + 1] - t[k0])
    why = f"within {100 * RECOVERY_BAND_M:g} cm {back:.3f} s after the first failure, to the end"
    doc.update(recovery_time_s=back, recovery=Recovery.RECOVERED.value, reason=why)
    return doc


def true_plant_settings(scenario: ScenarioSpec) -> dict[str, Any] | None:
    """The payload and thrust scale of the true plant (``settings.true_plant``), None when neither is set."""
    pl = scenario.payload
    if pl is None and scenario.thrust_scale == 1.0:
        return None
    return {
        "thrust_scale": scenario.thrust_scale,
        "payload": None if pl is None else {"mass_kg": pl.mass_kg, "com_m": np.asarray(pl.com_m).tolist()},
    }
