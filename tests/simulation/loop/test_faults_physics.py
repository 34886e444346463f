"""Quadrotor failures in flight (scenario ``faults``): the physics checks of issue 20.

Hover runs of 4 s (6 s for s6q-hexagon) with one quadrotor failing at 1 s. Figures measured
with this code (rigid plant, compiled loop, the default gains, no noise):

* s8q-octagon (``check-design --faults 1``: fault tolerant, smallest hover margin 6.33 N): o45
  dead at 1 s, detected 0.1 s later: peak position error 4.93 cm (rigid; 4.99 cm on mujoco),
  never outside the 5 cm band; undetected: lost (1 m from the reference) 2.2 s after the failure
  (rigid; 2.9 s on mujoco).
* s6q-hexagon (0.49 N of hover margin after one failure): detected, it recovers but only
  just: peak 16.6-16.9 cm and 13 deg, back within 5 cm 3.5 s after the failure, with about 1,100
  infeasible commands and 1,400 saturated steps on the way; undetected, lost. The static figure
  predicted that it can hover, not the transient that its thin margin costs.
* s3q-prototype (rank 5 after any failure, cannot hover): lost whichever quadrotor fails,
  detected or not, as ``check-design --faults 1`` predicts (not fault tolerant).
"""

from __future__ import annotations

import dataclasses
from functools import cache

import numpy as np
import pytest

from smqtool.io import load_design
from smqtool.io.locate import designs_dir
from smqtool.robust.faults import analyse_faults
from smqtool.simulation import simulate
from smqtool.simulation.scenario.spec import FaultMode, FaultSpec, PayloadSpec, ScenarioSpec
from smqtool.trajectory.tasks.task import load_task

#: kept out of the top level of designs/ (the bundled-design parametrisations elsewhere list six designs)
OCTAGON = str(designs_dir() / "s8q-octagon.yaml")
RATE = 500.0


@cache
def _platform(design: str):
    return load_design(design).platform


@cache
def _task():
    return load_task("s3q-hover")


@cache
def run(design: str, plant: str = "rigid", faults: tuple = (), engine: str = "compiled", duration: float = 4.0,
        x0: tuple = (0.0, 0.0, 0.0), payload: tuple | None = None, thrust_scale: float = 1.0):  # fmt: skip
    """One hover run (cached: tests share runs); ``x0`` the initial position error, ``payload`` (mass, CoM)."""
    pl = None if payload is None else PayloadSpec(payload[0], np.array(payload[1], dtype=float))
    sc = ScenarioSpec(duration=duration, faults=faults, initial_position_error=np.array(x0, dtype=float),
                      payload=pl, thrust_scale=thrust_scale)  # fmt: skip
    return simulate(_platform(design), _task(), sc, plant=plant, engine=engine)


def dead(i: int, at: float = 1.0, detected: float | None = 0.1) -> tuple[FaultSpec, ...]:
    return (FaultSpec(i, at, FaultMode.DEAD, 1.0, detected),)


# ---- a fault-tolerant design: detected, it recovers; undetected, it does measurably worse ---------------------------
def test_octagon_is_fault_tolerant_with_2_newtons_of_margin():
    fa = analyse_faults(_platform(OCTAGON), 1)
    assert fa.fault_tolerant
    assert min(c.hover_margin for c in fa.cases) >= 2.0


@pytest.mark.parametrize("plant", ["rigid", "mujoco"])
def test_octagon_detected_dead_quadrotor_recovers_undetected_is_lost(plant):
    if plant == "mujoco":
        pytest.importorskip("mujoco")
    ok, bad = run(OCTAGON, plant, dead(1)).metrics, run(OCTAGON, plant, dead(1, detected=None)).metrics
    assert ok.completed and ok.faults is not None
    assert ok.faults["recovery"] == "recovered", ok.faults
    assert ok.faults["recovery_time_s"] is not None and ok.faults["recovery_time_s"] <= 1.0
    assert ok.faults["peak_position_error_m"] <= 0.05  # measured: 4.93 cm (rigid), 4.99 cm (mujoco)
    # undetected: the allocator keeps loading the dead quadrotor; lost (1 m off) within 3 s of the failure
    assert bad.faults is not None and bad.faults["recovery"] == "lost"
    assert bad.faults["peak_position_error_m"] >= 0.99 > 10 * ok.faults["peak_position_error_m"]
    assert bad.to_dict()["outcome"] == "diverged" and "lost" in bad.reason


def test_fault_and_detection_instants_exact_to_one_control_period():
    at, delay = 1.0013, 0.0517  # off the 2 ms control grid
    r = run(OCTAGON, "rigid", dead(1, at, delay))
    s = r.series
    k_f, k_d = int(np.argmax(s.failed[:, 1])), int(np.argmax(s.detected[:, 1]))
    assert s.t[k_f - 1] < at <= s.t[k_f] and s.t[k_f] - at < 1 / RATE
    assert s.t[k_d - 1] < at + delay <= s.t[k_d] and s.t[k_d] - (at + delay) < 1 / RATE
    assert not s.failed[:, [0, *range(2, 8)]].any() and not s.detected[:, [0, *range(2, 8)]].any()
    # the dead quadrotor's thrust is zero from k_f on, and was not just before
    assert np.linalg.norm(s.Lambda[k_f - 1, 1]) > 1.0 and not np.any(s.Lambda[k_f:, 1])
    ev = r.metrics.faults["events"][0]
    assert ev["acts_at_s"] == pytest.approx(s.t[k_f]) and ev["detected_at_s"] == pytest.approx(s.t[k_d])


# ---- thin margin and no margin --------------------------------------------------------------------------------------
def test_hexagon_thin_margin_recovers_slowly_with_saturation():
    """0.49 N of static margin: it can hover (as predicted), but only after a long saturated transient."""
    fa = analyse_faults(_platform("s6q-hexagon"), 1)
    assert fa.fault_tolerant and 0.3 < min(c.hover_margin for c in fa.cases) < 0.7
    m = run("s6q-hexagon", "rigid", dead(1), duration=6.0).metrics
    assert m.faults["recovery"] == "recovered"
    assert 1.0 < m.faults["recovery_time_s"] < 5.0  # measured 3.57 s
    assert 0.1 < m.faults["peak_position_error_m"] < 0.3  # measured 16.9 cm
    assert m.infeasible_steps > 500 and m.to_dict()["outcome"] == "completed with warnings"
    octagon = run(OCTAGON, "rigid", dead(1)).metrics
    assert m.faults["peak_position_error_m"] > 3 * octagon.faults["peak_position_error_m"]


@pytest.mark.parametrize("i", [0, 1, 2])
def test_s3q_loses_full_actuation_and_the_run_never_completes_clean(i):
    fa = analyse_faults(_platform("s3q-prototype"), 1)
    assert not fa.fault_tolerant and fa.cases[i].rank < 6 and not fa.cases[i].hover_feasible
    m = run("s3q-prototype", "rigid", dead(i), duration=2.5).metrics  # lost within 0.7 s of the failure
    assert m.to_dict()["outcome"] in ("diverged", "lost"), m.to_dict()["outcome"]
    assert m.faults["recovery"] == "lost"


# ---- the fault modes' physics ---------------------------------------------------------------------------------------
def test_weak_with_scale_one_reproduces_the_fault_free_run():
    base = run(OCTAGON, "rigid")
    for det in (None, 0.1):
        weak = run(OCTAGON, "rigid", (FaultSpec(1, 1.0, FaultMode.WEAK, 1.0, det),))
        for f in ("x", "e_att", "Lambda", "U_cmd"):
            np.testing.assert_allclose(getattr(weak.series, f), getattr(base.series, f), rtol=0, atol=1e-12,
                                       err_msg=f"{f}, detected_after={det}")  # fmt: skip


def test_weak_delivers_its_fraction_and_stuck_keeps_its_last_command():
    # hover with a 2 cm initial offset, so that the commands change over the run
    kw = {"x0": (0.02, 0.0, 0.0)}
    weak = run(OCTAGON, "rigid", (FaultSpec(1, 1.0, FaultMode.WEAK, 0.5, None),), **kw)
    k = int(np.argmax(weak.series.failed[:, 1]))
    free = run(OCTAGON, "rigid", **kw)
    # the same run up to step k; from k on (the period after it) q2 delivers half of its command
    np.testing.assert_allclose(weak.series.Lambda[:k], free.series.Lambda[:k], rtol=0, atol=1e-12)
    np.testing.assert_allclose(weak.series.Lambda[k, 1], 0.5 * free.series.Lambda[k, 1], rtol=0, atol=1e-12)
    assert not np.allclose(weak.series.x[k + 2 :], free.series.x[k + 2 :], atol=1e-6)
    stuck = run(OCTAGON, "rigid", (FaultSpec(1, 1.0, FaultMode.STUCK, 1.0, 0.1),), **kw)
    s = stuck.series
    k = int(np.argmax(s.failed[:, 1]))
    cmd_before = free.series.Lambda[k - 1, 1]  # the same run up to k - 1
    np.testing.assert_allclose(s.Lambda[k:, 1], np.broadcast_to(cmd_before, s.Lambda[k:, 1].shape), atol=1e-12)
    assert stuck.metrics.faults["recovery"] == "recovered"


def test_payload_and_thrust_scale_act_on_the_true_plant_only():
    """A payload at the CoM and a thrust scale both leave a steady height error (no integral action), 12 s runs."""
    m_p, scale, T = 0.5, 0.9, 12.0
    p = _platform(OCTAGON)
    base = run(OCTAGON, "rigid", duration=T)
    pl = run(OCTAGON, "rigid", duration=T, payload=(m_p, tuple(p.x_c)))
    ts = run(OCTAGON, "rigid", duration=T, thrust_scale=scale)
    k_x = base.metrics.settings["gains"]["k_x"]
    # NED: down is +z; the platform sags by m_p g / k_x (measured 0.2447 m of 0.2453 after 12 s)
    assert pl.series.e_x[-1, 2] == pytest.approx(m_p * p.gravity / k_x, rel=0.01)
    # the frame gets scale (m g + k_x e) = m g  ->  e = m g (1 - scale) / (scale k_x)  (measured 0.3313 of 0.3324)
    assert ts.series.e_x[-1, 2] == pytest.approx(p.mbar * p.gravity * (1 - scale) / (scale * k_x), rel=0.01)
    assert pl.metrics.settings["true_plant"]["payload"]["mass_kg"] == m_p
    assert "true_plant" not in base.metrics.settings and base.metrics.faults is None
    np.testing.assert_allclose(base.series.e_x, 0.0, atol=1e-12)


def test_payload_off_the_com_tilts_the_frame_on_rigid_and_mujoco():
    """0.5 kg 0.3 m off the CoM along x: the frame pitches until k_r e_R balances the moment, on both plants."""
    pytest.importorskip("mujoco")
    p = _platform(OCTAGON)
    com = tuple(p.x_c + np.array([0.3, 0.0, 0.0]))
    rig = run(OCTAGON, "rigid", duration=2.0, payload=(0.5, com)).series
    mjc = run(OCTAGON, "mujoco", duration=2.0, payload=(0.5, com)).series
    assert np.degrees(rig.e_att[-1]) > 1.0  # a moment of 1.47 N m against k_r = 12
    assert np.degrees(mjc.e_att[-1]) == pytest.approx(np.degrees(rig.e_att[-1]), rel=0.1)  # 6.81 vs 6.60 deg
    assert mjc.e_x[-1, 2] == pytest.approx(rig.e_x[-1, 2], rel=0.1)  # 0.353 vs 0.348 m
    # a thrust scale of 0.9 on both plants: the same sag (measured 0.474 m rigid, 0.482 m mujoco after 2 s)
    rig, mjc = (
        run(OCTAGON, "rigid", duration=2.0, thrust_scale=0.9),
        run(OCTAGON, "mujoco", duration=2.0, thrust_scale=0.9),
    )
    assert mjc.series.e_x[-1, 2] == pytest.approx(rig.series.e_x[-1, 2], rel=0.1) and rig.series.e_x[-1, 2] > 0.05


def test_compiled_and_python_engines_agree_on_a_fault_run():
    """Dead (detected) then stuck: the Python allocations after detection are the same in both; to 1e-9."""
    faults = (FaultSpec(1, 1.0, FaultMode.DEAD, 1.0, 0.1), FaultSpec(4, 2.0, FaultMode.STUCK, 1.0, 0.05))
    kw = {"x0": (0.02, 0.0, 0.0)}
    for plant in ("rigid", "quadrotors"):
        a = run(OCTAGON, plant, faults, engine="python", duration=3.0, **kw)
        b = run(OCTAGON, plant, faults, engine="compiled", duration=3.0, **kw)
        assert a.metrics.status == b.metrics.status
        for f in dataclasses.fields(a.series):
            xa, xb = getattr(a.series, f.name), getattr(b.series, f.name)
            if xa is None:
                assert xb is None
                continue
            np.testing.assert_allclose(xb, xa, rtol=1e-9, atol=1e-9, err_msg=f"{plant}: {f.name}")


def test_mujoco_dead_quadrotor_with_a_joint_offset_swings_to_its_stop():
    """Joints 5 cm below the quadrotors' CoMs: a dead one (no thrust, no attitude torques) tips over on its joint
    and rests on its cone's stop, which puts a torque on the frame (measured: on the stop from 0.83 s after the
    failure, peak 6.25 N m); the others never touch theirs, and the platform still recovers within 5 cm."""
    pytest.importorskip("mujoco")
    p = _platform(OCTAGON)
    quads = tuple(dataclasses.replace(q, joint_offset=-0.05) for q in p.quadrotors)
    po = dataclasses.replace(p, quadrotors=quads)
    sc = ScenarioSpec(duration=3.0, faults=dead(1, at=0.5))
    r = simulate(po, _task(), sc, plant="mujoco")
    s, m = r.series, r.metrics
    # the reference loop agrees (a dead quadrotor's torques are off in the compiled MuJoCo step too)
    ref = simulate(po, _task(), sc, plant="mujoco", engine="python").series
    for f in ("x", "e_att", "Lambda", "stop_torque"):
        np.testing.assert_allclose(getattr(s, f), getattr(ref, f), rtol=1e-9, atol=1e-9, err_msg=f)
    k = int(np.argmax(s.failed[:, 1]))
    assert not s.on_stop[:k].any() and s.on_stop[k:, 1].any()
    assert not s.on_stop[:, [0, *range(2, 8)]].any()
    assert m.joint_peak_stop_torque_Nm[1] > 1.0 and m.joint_time_on_stop_s[1] > 0.5
    assert m.faults["recovery"] == "recovered" and m.to_dict()["outcome"] == "completed with warnings"


def test_report_marks_the_failure_and_gives_the_fault_figures():
    """The outputs' parts (the figures' PNGs are not drawn here: the marks are checked where they are made)."""
    import json

    from smqtool.report.simulation.figures import _fault_marks
    from smqtool.report.simulation.outputs import _timeseries_csv, metrics_json
    from smqtool.report.simulation.tables import fault_section, metric_rows

    r = run(OCTAGON, "rigid", dead(1))
    names = r.quadrotor_names
    header = _timeseries_csv(r.series, names).splitlines()[0].split(",")
    assert header[-16:-14] == ["o0_failed", "o0_detected"] and header[-14:-12] == ["o45_failed", "o45_detected"]
    doc = json.loads(metrics_json(r.metrics), parse_constant=lambda c: pytest.fail(f"{c} in metrics.json"))
    f = doc["faults"]
    assert set(f) == {"events", "band_m", "lost_m", "peak_position_error_m", "peak_attitude_error_deg",
                      "recovery_time_s", "recovery", "reason"}  # fmt: skip
    ev = dict(f["events"][0])
    assert ev.pop("detected_at_s") == pytest.approx(1.1)
    assert ev == {"quadrotor": "o45", "id": "q2", "mode": "dead", "at_s": 1.0, "thrust_scale": None,
                  "detected_after_s": 0.1, "acts_at_s": 1.0}  # fmt: skip
    marks = _fault_marks(r.series, names)
    assert [(round(t, 6), label) for t, label, *_ in marks] == [(1.0, "q2 (o45) fails"), (1.1, "q2 (o45) detected")]
    sec = fault_section(r.metrics)
    assert sec is not None and sec.rows == (("q2 (o45)", "dead", "1", "1.1"),)
    assert ("failure of q2 (o45)", "dead at 1 s, detected at 1.1 s", "") in metric_rows(r.metrics, names)
    free = run(OCTAGON, "rigid")
    assert "faults" not in free.metrics.to_dict() and fault_section(free.metrics) is None  # metrics.json unchanged
    assert _fault_marks(free.series, names) == [] and "o45_failed" not in _timeseries_csv(free.series, names)
