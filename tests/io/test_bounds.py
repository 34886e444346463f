"""Input bounds of the readers (issue 14): sizes, nesting, key types, number ranges, counts, control characters.

Each case is a file the readers used to crash on (OverflowError, RecursionError,
TypeError), hang on, or accept; now every one is a single-line DesignError
naming the file (and the field, with the allowed range where there is one).
"""

from __future__ import annotations

from pathlib import Path

import pytest

from smqtool.errors import DesignError, TaskError
from smqtool.io.loader import MAX_YAML_BYTES, load_design, load_yaml
from smqtool.simulation.scenario.reader import load_scenario
from smqtool.trajectory.tasks.reader import load_task_spec

_HOVER = "name: h\ntrajectory: {primitive: hover, position: [0, 0, -1], duration_s: 2}\n"


def _one_line(exc: pytest.ExceptionInfo[DesignError], path: Path) -> str:
    msg = str(exc.value)
    assert "\n" not in msg and msg.startswith(str(path))
    return msg


@pytest.mark.parametrize(
    "text, words",
    [
        ("a: " + "[" * 3000 + "]" * 3000 + "\n", "nested more than 32 levels"),
        ("a: 1\nb:\n  c: [" + "[" * 5000 + "]" * 5000 + "]\n", r"nested more than 32 levels deep at line 3, col.* 36$"),
        ("a: " + "[" * 40 + "]" * 40 + "\n", "nested more than 32 levels"),
        ("? [1, 2]\n: 3\n", "mapping keys must be strings"),
        ("? {a: 1}\n: 3\n", "mapping keys must be strings"),
        (
            "a: &a [x, x, x, x, x, x, x, x, x, x]\nb: &b [*a, *a, *a, *a, *a, *a, *a, *a, *a, *a]\n"
            "c: &c [*b, *b, *b, *b, *b, *b, *b, *b, *b, *b]\nd: &d [*c, *c, *c, *c, *c, *c, *c, *c, *c, *c]\n"
            "e: &e [*d, *d, *d, *d, *d, *d, *d, *d, *d, *d]\nf: [*e, *e, *e, *e, *e, *e, *e, *e, *e, *e]\n",
            "more than 200,000 values",
        ),
        ('"\\x1b[31mk": 1\n"\\x1b[31mk": 2\n', "duplicate key '\\\\x1b\\[31mk'"),
    ],
)
def test_malformed_yaml_is_one_line(tmp_path: Path, text: str, words: str) -> None:
    f = tmp_path / "x.yaml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(DesignError, match=words) as e:
        load_yaml(f)
    assert "\x1b" not in _one_line(e, f)


@pytest.mark.parametrize(
    "text, field",
    [
        ("defaults:\n  joint_range_deg: " + "[" * 40 + "]" * 40 + "\n", "defaults.joint_range_deg[0][0][0][0]..."),
        ("attitude: {yaw_deg: " + "[" * 33 + "]" * 33 + "}\n", "attitude.yaw_deg[0][0][0][0]..."),
        ("a: [1, {b: " + "[" * 31 + "]" * 31 + "}]\n", "a[1].b[0][0][0]..."),
    ],
)
def test_too_deep_nesting_names_the_field(tmp_path: Path, field: str, text: str) -> None:
    f = tmp_path / "x.yaml"
    f.write_text(text, encoding="utf-8")
    with pytest.raises(DesignError, match="nested more than 32 levels") as e:
        load_yaml(f)
    assert e.value.field == field
    assert _one_line(e, f).startswith(f"{f}: {field}: ")


def test_a_huge_file_is_refused_without_parsing(tmp_path: Path) -> None:
    f = tmp_path / "big.yaml"
    f.write_text("name: big\n# " + "x" * (MAX_YAML_BYTES + 10) + "\n", encoding="utf-8")
    with pytest.raises(TaskError, match="at most 1,000,000 allowed"):
        load_task_spec(f)


@pytest.mark.parametrize(
    "trajectory, field, words",
    [
        ("{primitive: hover, position: [0, 0, 1e400], duration_s: 2}", "position[2]", "must be finite"),
        ("{primitive: hover, position: [0, 0, " + "9" * 400 + "], duration_s: 2}", "position[2]", "too large"),
        ("{primitive: hover, position: [0, 0, -1], duration_s: 1e9}", "duration_s", r"\[-1e\+06, 1e\+06\]"),
        (
            "{primitive: circle, center: [0, 0, -1], radius: 1, duration_s: 10, laps: 5000}",
            "laps",
            "must be <= 1000",
        ),
        # tiny durations/radii used to reach 1/T**3 and 1/r**2 as RuntimeWarnings (issue 14)
        ("{primitive: hover, position: [0, 0, -1], duration_s: 1e-300}", "duration_s", "must be >= 0.001"),
        (
            "{primitive: circle, center: [0, 0, -1], radius: 1e-300, duration_s: 10}",
            "radius",
            "must be >= 1e-06, got 1e-300",
        ),
        (
            "{primitive: circle, center: [0, 0, -1], radius: 1, duration_s: 10, timing: ramp, ramp_s: 1e-300}",
            "ramp_s",
            "must be >= 0.001, got 1e-300",
        ),
        (
            "{primitive: rectangle, center: [0, 0, -1], size: [1, 1e-300], corner_radius: 1e-300, duration_s: 10}",
            "size",
            "side lengths must be >= 1e-06",
        ),
        (
            "{primitive: rectangle, center: [0, 0, -1], size: [1, 1], corner_radius: 1e-300, duration_s: 10}",
            "corner_radius",
            "must be >= 1e-06",
        ),
        (
            "{primitive: waypoints, points: [{position: [0, 0, -1]}, {position: [1, 0, -1], duration_s: 1e-300}]}",
            "points[1].duration_s",
            "must be >= 0.001",
        ),
    ],
)
def test_numbers_are_finite_and_in_range(tmp_path: Path, trajectory: str, field: str, words: str) -> None:
    f = tmp_path / "t.yaml"
    f.write_text(f"name: t\ntrajectory: {trajectory}\n", encoding="utf-8")
    with pytest.raises(TaskError, match=words) as e:
        load_task_spec(f)
    assert f"trajectory.{field}:" in _one_line(e, f)


def test_too_many_waypoints_are_refused(tmp_path: Path) -> None:
    pts = "\n".join(f"    - {{position: [{k}, 0, -1], duration_s: 1}}" for k in range(10_001))
    f = tmp_path / "w.yaml"
    f.write_text(f"name: w\ntrajectory:\n  primitive: waypoints\n  points:\n{pts}\n", encoding="utf-8")
    with pytest.raises(TaskError, match="at most 10000 allowed"):
        load_task_spec(f)


def test_control_characters_in_keys_and_names_are_escaped_or_refused(tmp_path: Path) -> None:
    f = tmp_path / "k.yaml"
    f.write_text('name: k\n"bad\\x1b[2Jkey": 1\n' + _HOVER.split("\n", 1)[1], encoding="utf-8")
    with pytest.raises(TaskError, match=r"bad\\x1b\[2Jkey: unknown key") as e:
        load_task_spec(f)
    assert "\x1b" not in _one_line(e, f)
    f.write_text('name: "evil\\x1b[2J"\n' + _HOVER.split("\n", 1)[1], encoding="utf-8")
    with pytest.raises(TaskError, match="name: must not contain control characters") as e:
        load_task_spec(f)
    assert "\x1b" not in _one_line(e, f)


def test_scenario_seed_and_design_numbers_are_bounded(tmp_path: Path) -> None:
    s = tmp_path / "s.yaml"
    s.write_text("seed: " + "9" * 30 + "\n", encoding="utf-8")
    with pytest.raises(TaskError, match=r"seed: must be an integer in \[0, 2\^63\)"):
        load_scenario(s)
    d = tmp_path / "d.yaml"
    d.write_text(
        "name: d\nframe: {mass: 1e300, inertia: [1, 1, 1]}\n"
        "quadrotors:\n  - {position: [1, 0, 0], mass: 1, inertia: [1, 1, 1], joint_axis: [0, 0, 1],"
        " joint_range_deg: 30, max_thrust: 20}\n",
        encoding="utf-8",
    )
    with pytest.raises(DesignError, match="frame.mass: must be within"):
        load_design(d)
