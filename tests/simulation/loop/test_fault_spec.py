"""Scenario ``faults``, ``payload`` and ``thrust_scale``: the strict schema and the checks against design and run."""

from functools import cache

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.io import load_design
from smqtool.simulation import simulate
from smqtool.simulation.scenario.reader import bundled_scenarios, check_faults, load_scenario, parse_scenario
from smqtool.simulation.scenario.spec import FaultMode, FaultSpec, ScenarioSpec
from smqtool.trajectory.tasks.task import load_task


def test_fault_payload_and_thrust_scale_parse():
    sc = parse_scenario(
        {"duration": 10, "thrust_scale": 0.9, "payload": {"mass_kg": 0.5, "com_m": [0.1, 0, 0.05]},
         "faults": [{"quadrotor": "q2", "at": 6.0, "mode": "weak", "thrust_scale": 0.5, "detected_after": 0.1},
                    {"quadrotor": "q3", "at": 2, "mode": "dead"}]},
        "s.yaml",
    )  # fmt: skip
    assert sc.faults == (FaultSpec(1, 6.0, FaultMode.WEAK, 0.5, 0.1), FaultSpec(2, 2.0, FaultMode.DEAD, 1.0, None))
    assert sc.thrust_scale == 0.9 and sc.payload is not None and sc.payload.mass_kg == 0.5
    np.testing.assert_array_equal(sc.payload.com_m, [0.1, 0, 0.05])
    default = parse_scenario({}, "s.yaml")
    assert default.faults == () and default.payload is None and default.thrust_scale == 1.0


def _one(**entry):
    """A scenario with one fault entry: q1 dead at 1 s, with ``entry`` changed."""
    return {"faults": [{"quadrotor": "q1", "at": 1, "mode": "dead", **entry}]}


BAD = {
    "unknown quadrotor name": (_one(quadrotor="x2"), "faults[0].quadrotor", "q1, q2"),
    "q0": (_one(quadrotor="q0"), "faults[0].quadrotor", "q1, q2"),
    "quadrotor as a number": (_one(quadrotor=2), "faults[0].quadrotor", "q1, q2"),
    "negative time": (_one(at=-1), "faults[0].at", ">= 0"),
    "after the end": ({"duration": 5, **_one(at=5)}, "faults[0].at", "[0, 5)"),
    "negative delay": (_one(detected_after=-0.1), "faults[0].detected_after", ">= 0"),
    "scale 0": (_one(mode="weak", thrust_scale=0), "faults[0].thrust_scale", "> 0"),
    "scale > 1": (_one(mode="weak", thrust_scale=1.5), "faults[0].thrust_scale", "<= 1"),
    "weak without scale": (_one(mode="weak"), "faults[0].thrust_scale", "missing"),
    "scale on dead": (_one(thrust_scale=0.5), "faults[0].thrust_scale", "weak only"),
    "bad mode": (_one(mode="broken"), "faults[0].mode", "dead, stuck, weak"),
    "twice": ({"faults": _one()["faults"] * 2}, "faults[1].quadrotor", "already fails"),
    "unknown key": (_one(when=2), "faults[0].when", "unknown key"),
    "global scale 0": ({"thrust_scale": 0.0}, "thrust_scale", "> 0"),
    "global scale > 1": ({"thrust_scale": 1.01}, "thrust_scale", "<= 1"),
    "payload negative": ({"payload": {"mass_kg": -1}}, "payload.mass_kg", ">= 0"),
    "payload com": ({"payload": {"mass_kg": 1, "com_m": [0, 0]}}, "payload.com_m", "list of 3"),
}


@pytest.mark.parametrize("case", sorted(BAD))
def test_bad_fault_entries_name_the_field(case):
    doc, field, words = BAD[case]
    with pytest.raises(TaskError) as ei:
        parse_scenario(doc, "s.yaml")
    assert str(ei.value).startswith(f"s.yaml: {field}: ") and words in str(ei.value)


def test_check_faults_against_design_and_run():
    faults = (FaultSpec(0, 1.0, FaultMode.DEAD), FaultSpec(3, 1.0, FaultMode.DEAD))
    with pytest.raises(TaskError, match=r"s.yaml: faults\[1\].quadrotor: q4 does not exist \(the design has q1..q3\)"):
        check_faults(faults, 3, 10.0, "s.yaml")
    check_faults(faults, 4, 10.0, "s.yaml")
    with pytest.raises(TaskError, match=r"faults\[0\].at: must lie within the run \[0, 1\) s"):
        check_faults(faults, 4, 1.0, "s.yaml")


@cache
def _s3q():
    return load_design("s3q-prototype").platform, load_task("s3q-hover")


def test_faults_checked_against_the_design_and_the_task_when_the_run_is_set_up():
    p, task = _s3q()  # s3q-hover lasts 30 s; the S3Q has q1..q3
    with pytest.raises(TaskError, match=r"f.yaml: faults\[0\].quadrotor: q4 does not exist \(the design has q1..q3\)"):
        simulate(p, task, ScenarioSpec(duration=1.0, faults=(FaultSpec(3, 0.5, FaultMode.DEAD),), source="f.yaml"))
    late = (FaultSpec(1, 50.0, FaultMode.DEAD),)
    with pytest.raises(TaskError, match=r"f.yaml: faults\[0\].at: must lie within the run \[0, 30\) s, got 50"):
        simulate(p, task, ScenarioSpec(faults=late, source="f.yaml"))
    # the run shortened to 0.2 s (a scenario's duration, or --duration): the fault is not reached, and said so
    m = simulate(p, task, ScenarioSpec(duration=0.2, faults=(FaultSpec(1, 0.5, FaultMode.DEAD),))).metrics
    assert m.completed and m.faults["recovery"] == "not reached" and m.faults["events"][0]["acts_at_s"] is None
    assert m.faults["peak_position_error_m"] is None


def test_bundled_fault_scenarios_load():
    names = bundled_scenarios()
    for name in ("s8q-quadrotor-loss", "s8q-quadrotor-loss-undetected", "s8q-stuck-and-weak", "s3q-quadrotor-loss",
                 "s3q-payload"):  # fmt: skip
        assert name in names
    assert load_scenario("s8q-quadrotor-loss").faults == (FaultSpec(1, 5.0, FaultMode.DEAD, 1.0, 0.1),)
    assert load_scenario("s8q-quadrotor-loss-undetected").faults[0].detected_after_s is None
    sw = load_scenario("s8q-stuck-and-weak").faults
    assert [f.mode for f in sw] == [FaultMode.STUCK, FaultMode.WEAK] and sw[1].thrust_scale == 0.6
    pl = load_scenario("s3q-payload")
    assert pl.payload is not None and pl.payload.mass_kg == 0.3 and pl.thrust_scale == 0.95
    # every bundled scenario's faults name quadrotors of the S3Q (the fuzz suite runs them on s3q-prototype)
    assert all(f.quadrotor < 3 for n in names for f in load_scenario(n).faults)
