"""Joint-offset study: the bundled scenario ``s3q-joint-offset`` on the ``mujoco`` plant, joint 0-3 cm off the CoM.

The design is ``s3q-prototype`` with every quadrotor's ``joint_offset`` set
(the design-file field); the scenario has the lab scenarios' gains (k_x 30,
k_r 12, k_v 8), their 25 ms measurement delay and 20 rad/s / 50 ms low-level
loop, and no noise, so the 5 cm / 3 deg initial error is the only excitation.

Criterion ("stable"): the run completes and, over its last 5 s (15-20 s), the
frame attitude error stays below 0.1 deg and no joint touches its stop. The
growth ratio (largest attitude error in 15-20 s over that in 5-10 s) tells a
decaying perturbation (< 1) from a growing one or a limit cycle (>= 1).

``python tests/simulation/test_joint_offset_study.py`` prints the tables of
``docs/mujoco.md`` (offsets -4 ... +6 cm, and hinge friction 0 ... 0.03 N m).
"""

from __future__ import annotations

import dataclasses
import sys
import time
from dataclasses import dataclass

import numpy as np
import pytest

from smqtool.io.loader import load_design
from smqtool.simulation import simulate
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.trajectory.tasks.task import load_task

STABLE_ATTITUDE_DEG = 0.1


@dataclass(frozen=True)
class Row:
    """One run of the study (angles in degrees, times in seconds)."""

    offset_cm: float
    status: str
    att_5_10: float
    att_15_20: float
    yaw_p2p_15_20: float
    tilt_15_20: float
    stop_s: float
    cpu_s: float

    @property
    def growth(self) -> float:
        return self.att_15_20 / max(self.att_5_10, 1e-12)

    @property
    def stable(self) -> bool:
        return self.status == "completed" and self.att_15_20 < STABLE_ATTITUDE_DEG and self.stop_s == 0.0


def _variant(**joint: float):
    """s3q-prototype with the design-file joint fields ``joint`` set on every quadrotor."""
    base = load_design("s3q-prototype").platform
    return dataclasses.replace(base, quadrotors=tuple(dataclasses.replace(q, **joint) for q in base.quadrotors))


def measure(offset_m: float, friction: float = 0.0) -> Row:
    """Run s3q-joint-offset on s3q-prototype, every joint ``offset_m`` off its quadrotor's CoM (+ = above).

    ``friction``: every joint hinge's dry friction [N m].
    """
    p = _variant(joint_offset=offset_m, joint_friction=friction)
    c0 = time.process_time()
    r = simulate(p, load_task("s3q-hover"), load_scenario("s3q-joint-offset"), plant="mujoco")
    cpu = time.process_time() - c0
    s = r.series
    late = s.t >= s.t[-1] - 5.0
    mid = (s.t >= 5.0) & (s.t < 10.0)
    stops = r.metrics.joint_time_on_stop_s or [0.0]
    return Row(
        offset_cm=100.0 * offset_m,
        status=r.metrics.status,
        att_5_10=float(np.degrees(s.e_att[mid].max())),
        att_15_20=float(np.degrees(s.e_att[late].max())),
        yaw_p2p_15_20=float(np.degrees(np.ptp(s.ypr[late, 0]))),
        tilt_15_20=float(np.degrees(s.tilt[late].max())),
        stop_s=float(max(stops)),
        cpu_s=cpu,
    )


@pytest.mark.parametrize(
    ("offset_m", "stable"),
    [(0.0, True), (-0.01, True), (-0.02, True), (-0.03, False), (0.03, True)],
)
def test_joint_offset_stability_at_the_bundled_gains(offset_m, stable):
    """Joint below the CoM (offset < 0): stable at 0, 1 and 2 cm, not at 3 cm; joint 3 cm above: stable."""
    pytest.importorskip("mujoco")
    row = measure(offset_m)
    assert row.status == "completed"
    assert row.stable == stable, row
    if stable:
        assert row.growth < 0.5, row  # the perturbation dies out
    else:
        assert row.growth > 1.2 and row.yaw_p2p_15_20 > 2.0, row  # it grows: the frame yaws back and forth


def _table(offsets_cm: list[float]) -> str:
    lines = [
        "| joint offset | max attitude error 5-10 s | 15-20 s | growth | frame yaw p2p 15-20 s "
        "| max tilt 15-20 s | time on stops | verdict |",
        "|---|---|---|---|---|---|---|---|",
    ]
    for h in offsets_cm:
        r = measure(h / 100.0)
        where = "at the CoM" if h == 0 else f"{abs(h):g} cm {'below' if h < 0 else 'above'} the CoM"
        lines.append(
            f"| {where} | {r.att_5_10:.3f} deg | {r.att_15_20:.3f} deg | {r.growth:.2f} | {r.yaw_p2p_15_20:.2f} deg "
            f"| {r.tilt_15_20:.1f} deg | {r.stop_s:.2f} s | {'stable' if r.stable else 'NOT stable'} |"
        )
        print(lines[-1], file=sys.stderr, flush=True)
    return "\n".join(lines)


def _friction_table(frictions: list[float]) -> str:
    lines = ["| hinge friction | frame attitude error 15-20 s (mean / max) | tool-tip position error 15-20 s (max) |",
             "|---|---|---|"]  # fmt: skip
    base = load_design("s3q-prototype").platform
    for f in frictions:
        p = dataclasses.replace(
            base, quadrotors=tuple(dataclasses.replace(q, joint_friction=f) for q in base.quadrotors)
        )
        s = simulate(p, load_task("s3q-hover"), load_scenario("s3q-joint-offset"), plant="mujoco").series
        late = s.t >= s.t[-1] - 5.0
        att = np.degrees(s.e_att[late])
        ex = 100.0 * np.linalg.norm(s.e_x[late], axis=1).max()
        lines.append(f"| {f:g} N m | {att.mean():.3f} / {att.max():.3f} deg | {ex:.2f} cm |")
    return "\n".join(lines)


if __name__ == "__main__":
    print(_table([0.0, -1.0, -2.0, -2.5, -3.0, -4.0, 1.0, 2.0, 3.0, 6.0]))
    print()
    print(_friction_table([0.0, 0.003, 0.01, 0.03]))
