"""Task files: strict loading with one-line errors, bundled tasks, round trip and retiming."""

from __future__ import annotations

from pathlib import Path

import numpy as np
import pytest

from smqtool.errors import TaskError
from smqtool.trajectory.tasks.reader import bundled_tasks, load_task_spec, parse_task
from smqtool.trajectory.tasks.spec import HoverSpec, SampledSpec, WaypointsSpec
from smqtool.trajectory.tasks.task import build_task
from smqtool.trajectory.tasks.writer import dump_task

BAD = Path(__file__).parents[1] / "bad_tasks"

# file -> (field named in the message, words of the problem)
YAML_CASES = {
    "malformed.yaml": ("", "malformed YAML at line"),
    "unknown-primitive.yaml": ("trajectory.primitive", "unknown primitive 'spiral'"),
    "unknown-key.yaml": ("speed", "unknown key"),
    "no-trajectory.yaml": ("trajectory", "required key is missing"),
    "negative-duration.yaml": ("trajectory.duration_s", "must be >= 0.001"),
    "wrong-shape.yaml": ("trajectory.position", "list of 3 numbers"),
    "nan.yaml": ("trajectory.position[1]", "finite"),
    "ramp-too-long.yaml": ("trajectory.ramp_s", "do not fit"),
    "corner-too-big.yaml": ("trajectory.corner_radius", "half the shorter side"),
    "pointing-and-angles.yaml": ("attitude", "not both"),
    "pitch-90.yaml": ("attitude.pitch_deg", "singular"),
    "unknown-timing.yaml": ("trajectory.timing", "must be one of"),
    "waypoint-no-duration.yaml": ("trajectory.points[1].duration_s", "required key is missing"),
}
CSV_CASES = {
    "csv-duplicate-times.yaml": ("duplicate-times.csv: line 5, t", "duplicate time"),
    "csv-non-monotone.yaml": ("non-monotone.csv: line 5, t", "backwards"),
    "csv-nan.yaml": ("nan.csv: line 4, east", "finite"),
    "csv-malformed.yaml": ("malformed.csv: line 1", "lacks column"),
}


@pytest.mark.parametrize("name", list(YAML_CASES))
def test_bad_task_yaml_is_one_line_naming_file_field_problem(name):
    field, words = YAML_CASES[name]
    with pytest.raises(TaskError) as ei:
        load_task_spec(BAD / name)
    msg = str(ei.value)
    assert msg.startswith(str(BAD / name)) and "\n" not in msg
    assert ei.value.field == field
    assert words in msg


@pytest.mark.parametrize("name", list(CSV_CASES))
def test_bad_csv_of_a_task_is_reported_at_build_time(name):
    where, words = CSV_CASES[name]
    spec = load_task_spec(BAD / name)
    with pytest.raises(TaskError) as ei:
        build_task(spec)
    assert where in str(ei.value) and words in str(ei.value) and "\n" not in str(ei.value)


def test_bundled_tasks_are_the_paper_tasks_and_their_aggressive_versions():
    names = set(bundled_tasks())
    for base in ("s3q-hover", "s3q-rectangle", "s2q-circle"):
        assert base in names and f"{base}-aggressive" in names


@pytest.mark.parametrize("name", bundled_tasks())
def test_dump_round_trips_and_retiming_scales_every_duration(name, tmp_path):
    import yaml

    spec = load_task_spec(name)
    text = dump_task(spec, header="round trip")
    again = parse_task(yaml.safe_load(text), "again.yaml", tmp_path)
    assert dump_task(again, header="round trip") == text
    tk, tk2 = build_task(spec), build_task(spec.retimed(2.5))
    assert tk2.duration == pytest.approx(2.5 * tk.duration, rel=1e-15)
    t = np.linspace(0, tk.duration, 17)
    np.testing.assert_allclose(tk2.kinematics(2.5 * t).position, tk.kinematics(t).position, atol=1e-12)


def test_paper_task_attitudes():
    assert np.allclose(load_task_spec("s3q-rectangle").attitude.ypr, 0.0)
    circ = load_task_spec("s2q-circle")
    assert circ.attitude.pointing and circ.point == "tool-tip"
    np.testing.assert_allclose(np.degrees(circ.attitude.ypr), [45.0, 0.0, 0.0])


def test_defaults_and_relative_csv_path(tmp_path):
    spec = parse_task(
        {"name": "h", "trajectory": {"primitive": "hover", "position": [0, 0, 0], "duration_s": 2}}, "h.yaml"
    )
    assert isinstance(spec.trajectory, HoverSpec) and spec.point == "com" and not spec.attitude.given
    s = parse_task({"name": "c", "trajectory": {"primitive": "sampled", "csv": "x.csv"}}, "c.yaml", tmp_path)
    assert isinstance(s.trajectory, SampledSpec) and s.trajectory.csv == tmp_path / "x.csv"
    assert isinstance(s.retimed(3.0).trajectory, SampledSpec) and s.retimed(3.0).trajectory.time_scale == 3.0
    w = parse_task(
        {
            "name": "w",
            "attitude": {"yaw_deg": 10},
            "trajectory": {
                "primitive": "waypoints",
                "points": [{"position": [0, 0, 0]}, {"position": [1, 0, 0], "duration_s": 2, "roll_deg": 5}],
            },
        },
        "w.yaml",
    )
    assert isinstance(w.trajectory, WaypointsSpec)
    np.testing.assert_allclose(np.degrees(w.trajectory.points[1].ypr), [10, 0, 5])
    assert w.trajectory.points[1].roll_field == "trajectory.points[1].roll_deg"


def test_unknown_task_name_lists_the_bundled_ones():
    with pytest.raises(TaskError, match="bundled: .*s3q-hover"):
        load_task_spec("no-such-task")
