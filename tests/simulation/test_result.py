"""Metrics.status: a str-valued enum with the reason and the time beside it."""

from __future__ import annotations

import dataclasses

import pytest

from smqtool.simulation.result import Metrics, Outcome, SimStatus, outcome, run_warnings


def _metrics(**kw) -> Metrics:
    base = {f.name: 0.0 for f in dataclasses.fields(Metrics) if f.default is dataclasses.MISSING}
    base.update(design="d", task="t", scenario="s", plant="rigid", controller="c", attitude_kind="k",
                roll_rms_deg=None, roll_max_deg=None, peak_thrust_use=[0.5], peak_tilt_deg=[1.0],
                joint_range_deg=[30.0], infeasible_steps=0, saturated_steps=0, control_steps=3,
                joint_stop_steps=[0], settings={"seed": 1})  # fmt: skip
    base.update(kw)
    return Metrics(**base)


@pytest.mark.parametrize(
    "given, status, reason, at",
    [
        ("completed", SimStatus.COMPLETED, "", None),
        (SimStatus.COMPLETED, SimStatus.COMPLETED, "", None),
        ("diverged at t = 1.250 s", SimStatus.DIVERGED, "diverged at t = 1.250 s", 1.25),
        ("stopped: infeasible command at t = 0.020 s (infeasible)", SimStatus.STOPPED,
         "stopped: infeasible command at t = 0.020 s (infeasible)", 0.02),
    ],
)  # fmt: skip
def test_status_sentence_is_split_into_status_reason_time(given, status, reason, at):
    m = _metrics(status=given)
    assert m.status is status and m.reason == reason and m.stopped_at_s == at
    assert m.completed == (status is SimStatus.COMPLETED)
    doc = m.to_dict()
    assert doc["status"] == status.value and isinstance(doc["status"], str) and type(doc["status"]) is str
    assert ("reason" in doc) == (not m.completed) and ("stopped_at_s" in doc) == (not m.completed)


def test_explicit_enum_reason_and_time_are_kept():
    m = _metrics(status=SimStatus.DIVERGED, reason="state became non-finite", stopped_at_s=0.5)
    assert m.to_dict()["reason"] == "state became non-finite" and m.to_dict()["stopped_at_s"] == 0.5


def test_unknown_status_is_refused():
    with pytest.raises(ValueError, match="unknown simulation status"):
        _metrics(status="exploded")


def test_to_dict_keeps_the_key_order_of_metrics_json():
    keys = list(_metrics(status="completed").to_dict())
    assert keys[:6] == ["design", "task", "scenario", "plant", "controller", "status"] and keys[-1] == "settings"


# --- the outcome at a glance (issue 12): completed / completed with warnings / diverged / stopped -----------------


def test_a_clean_run_is_completed():
    m = _metrics(status="completed", sim_rate_hz=1000.0, joint_stop_steps=[0, 0])
    assert outcome(m) == (Outcome.COMPLETED, "completed")
    assert m.to_dict()["outcome"] == "completed"
    assert m.to_dict()["warnings"] == {"infeasible_steps": 0, "saturated_steps": 0, "joint_stop_s": [0.0, 0.0]}


def test_saturation_infeasibility_and_joint_stops_are_warnings_with_counts():
    m = _metrics(status="completed", sim_rate_hz=1000.0, infeasible_steps=2, saturated_steps=460,
                 joint_stop_steps=[0, 250])  # fmt: skip
    oc, reason = outcome(m, ("q1", "q2"))
    assert oc is Outcome.WARNINGS and oc.value == "completed with warnings"
    assert reason == "completed with warnings: 2 infeasible commands, 460 saturated steps, q2 on its stop 0.25 s"
    doc = m.to_dict()
    assert doc["status"] == "completed"  # the old key keeps its meaning: the whole duration was simulated
    assert doc["outcome"] == "completed with warnings"
    assert doc["warnings"] == {"infeasible_steps": 2, "saturated_steps": 460, "joint_stop_s": [0.0, 0.25]}
    assert list(doc)[-1] == "settings"


@pytest.mark.parametrize("field, value, word", [("saturated_steps", 1, "1 saturated step"),
                                                ("infeasible_steps", 1, "1 infeasible command")])  # fmt: skip
def test_a_single_warning_is_enough(field, value, word):
    oc, reason = outcome(_metrics(status="completed", sim_rate_hz=1000.0, **{field: value}))
    assert oc is Outcome.WARNINGS and reason.endswith(word)


def test_measured_time_on_the_stop_wins_over_the_step_count():
    m = _metrics(status="completed", sim_rate_hz=1000.0, joint_stop_steps=[7], joint_time_on_stop_s=[0.5],
                 joint_peak_stop_torque_Nm=[0.1])  # fmt: skip
    assert run_warnings(m)["joint_stop_s"] == [0.5]
    assert outcome(m) == (Outcome.WARNINGS, "completed with warnings: joint 1 on its stop 0.5 s")


@pytest.mark.parametrize(
    "status, expected",
    [("diverged at t = 1.250 s", Outcome.DIVERGED), ("stopped: infeasible command at t = 0.020 s", Outcome.STOPPED)],
)
def test_runs_that_did_not_complete_keep_their_reason(status, expected):
    m = _metrics(status=status, sim_rate_hz=1000.0, saturated_steps=5)  # warnings do not soften a failure
    assert outcome(m) == (expected, status)
    assert m.to_dict()["outcome"] == expected.value
