"""Scenario and gains files: bundled ones load, each bad file exits 2 naming the field."""

import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.simulation.scenario.reader import bundled_scenarios, load_gains, load_scenario

BAD = Path(__file__).parent / "bad_scenarios"
BAD_CASES = {
    "unknown-key": ("sensor.positon_noise", "unknown key"),
    "eta-not-distinct": ("controller.eta", "distinct"),
    "negative-delay": ("sensor.delay", ">= 0"),
    "event-end-before-start": ("events[0].end", "after start"),
    "event-bad-frame": ("events[0].frame", "'world' or 'body'"),
    "event-force-shape": ("events[0].force", "list of 3 numbers"),
    "rates-not-multiple": ("control_rate_hz", "integer multiple"),
    "gain-nan": ("controller.k_x", "finite"),
    "seed-not-int": ("seed", "integer"),
    "bad-policy": ("infeasible_policy", "'nearest' or 'stop'"),
    "malformed": ("line 2", "malformed YAML"),
}


def test_every_bad_case_has_a_file():
    assert {p.stem for p in BAD.glob("*.yaml")} == set(BAD_CASES)


def test_bundled_scenarios_load_with_units_converted():
    names = bundled_scenarios()
    assert {"s3q-hover-lab", "s3q-rectangle-lab", "s3q-interaction", "s2q-circle-lab", "s2q-contact"} <= set(names)
    sc = load_scenario("s3q-hover-lab")
    assert sc.attitude_noise == pytest.approx(np.radians(0.3))
    assert sc.delay == pytest.approx(0.025)
    ev = load_scenario("s3q-interaction").events
    assert len(ev) == 5 and ev[0].frame == "world" and ev[0].point == "com"
    np.testing.assert_allclose(ev[1].point, [0.577, 0, 0])


@pytest.mark.parametrize("stem", sorted(BAD_CASES))
def test_bad_scenario_raises_naming_field(stem):
    with pytest.raises(TaskError) as ei:
        load_scenario(BAD / f"{stem}.yaml")
    field, words = BAD_CASES[stem]
    assert field in str(ei.value) and words in str(ei.value)


def test_gains_file(tmp_path):
    f = tmp_path / "g.yaml"
    f.write_text("k_x: 25\nk_v: 7\n")
    g = load_gains(f)
    assert g.k_x == 25 and g.k_v == 7 and g.k_r is None
    f.write_text("k_x: 25\nk_z: 1\n")
    with pytest.raises(TaskError, match="k_z: unknown key"):
        load_gains(f)


@pytest.mark.parametrize("stem", ["unknown-key", "rates-not-multiple", "malformed"])
def test_bad_scenario_through_subprocess_exits_2_and_writes_nothing(stem, tmp_path):
    out = tmp_path / "out"
    path = BAD / f"{stem}.yaml"
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "simulate", "s3q-prototype", "s3q-hover", "--scenario", str(path),
         "--out", str(out)],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and str(path) in lines[0] and BAD_CASES[stem][0] in lines[0]
    assert not out.exists()


def test_gain_precedence_task_then_scenario(tmp_path):
    from smqtool.simulation.loop.runner import gains_for
    from smqtool.simulation.scenario.spec import ScenarioSpec
    from smqtool.trajectory.tasks.task import load_task

    t = tmp_path / "t.yaml"
    t.write_text(
        "name: t\ncontroller: {k_x: 11, k_v: 3}\ntrajectory: {primitive: hover, position: [0, 0, -1], duration_s: 2}\n"
    )
    task = load_task(t)
    g = gains_for(ScenarioSpec(), task)
    assert (g.k_x, g.k_v, g.k_r) == (11.0, 3.0, 12.0)  # k_r from the defaults
    sc = load_scenario(Path(__file__).parents[3] / "designs" / "scenarios" / "s3q-hover-lab.yaml")
    g = gains_for(sc, task)
    assert g.k_x == sc.gains.k_x and g.k_v == sc.gains.k_v  # scenario wins over the task
