"""``smqtool check-design`` through CliRunner and a real subprocess."""

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

KEYS = {
    "name",
    "mass_kg",
    "com_m",
    "rank",
    "singular_values",
    "fully_actuated",
    "unactuated_axis",
    "hover",
    "max_payload_kg",
    "max_lateral_force_N",
    "max_torque_Nm",
    "hover_margin",
}


@pytest.fixture(scope="module")
def s3q_json():
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_json_has_stable_keys(s3q_json):
    d = s3q_json
    assert KEYS <= set(d)
    assert set(d["hover"]) >= {"feasible", "thrust_N", "tilt_deg"}
    assert set(d["max_lateral_force_N"]) >= {"north", "east", "min_over_directions"}
    assert set(d["max_torque_Nm"]) == {"roll", "pitch", "yaw"}
    assert d["rank"] == 6 and d["fully_actuated"] is True and d["unactuated_axis"] is None
    assert d["hover"]["feasible"] is True
    assert [r["figure"] for r in d["reference"]] == ["mass_kg", "max_payload_kg", "max_horizontal_force_N"]


def test_s2q_json_reports_unactuated_roll_axis():
    r = runner.invoke(app, ["check-design", "s2q-prototype", "--json"])
    d = json.loads(r.stdout)
    assert d["rank"] == 5 and d["fully_actuated"] is False
    assert d["unactuated_axis"] == pytest.approx([1.0, 0.0, 0.0], abs=1e-9)
    assert d["max_torque_Nm"]["roll"] == pytest.approx(0.0, abs=1e-6)


def test_human_output_lists_sections_and_reference():
    r = runner.invoke(app, ["check-design", "s3q-prototype"], env={"COLUMNS": "140"})
    assert r.exit_code == 0
    for words in ("full SE(3)", "FEASIBLE", "max payload at CoM [kg]", "Table I, payload", "tilt [deg]"):
        assert words in r.stdout


def test_require_gates_with_exit_1():
    r = runner.invoke(app, ["check-design", "collinear-3q", "--require", "full-actuation"])
    assert r.exit_code == 1
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--require", "full-actuation", "--require", "hover"])
    assert r.exit_code == 0


def test_require_hover_fails_for_an_overweight_design(tmp_path):
    f = tmp_path / "heavy.yaml"
    f.write_text(
        "name: heavy\nframe: {mass: 5.0, inertia: [0.1, 0.1, 0.2]}\n"
        "defaults: {mass: 0.6, inertia: [0.003, 0.003, 0.006], joint_axis: [0, 0, 1],\n"
        "           joint_range_deg: 30, max_thrust: 11.8}\n"
        "quadrotors:\n  - {position: [0.5, 0, 0]}\n  - {position: [-0.25, 0.43, 0]}\n"
        "  - {position: [-0.25, -0.43, 0]}\n"
    )
    r = runner.invoke(app, ["check-design", str(f), "--require", "hover", "--json"])
    assert r.exit_code == 1
    d = json.loads(r.stdout)
    assert d["hover"]["feasible"] is False and d["requirements"] == {"hover": False}
    assert d["hover_margin"] < 0
    # hovering figures do not exist: null, never a made-up 0
    assert d["max_lateral_force_N"]["north"] is None and d["max_torque_Nm"]["roll"] is None


def test_bad_option_value_exits_2():
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--require", "fly"])
    assert r.exit_code == 2
    assert "--require" in r.stderr


def test_real_subprocess_json_and_version():
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "check-design", "s2q-prototype", "--json"],
        capture_output=True,
        text=True,
        timeout=120,
    )
    assert r.returncode == 0
    assert json.loads(r.stdout)["name"] == "s2q-prototype"
    r = subprocess.run([sys.executable, "-m", "smqtool", "--version"], capture_output=True, text=True, timeout=60)
    assert r.returncode == 0 and r.stdout.startswith("smqtool ")


def test_unknown_bundled_name_exits_2_one_line():
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "check-design", "s9q"], capture_output=True, text=True, timeout=60
    )
    assert r.returncode == 2 and len(r.stderr.strip().splitlines()) == 1 and "s9q" in r.stderr


def test_every_registered_requirement_is_understood_by_the_library():
    from smqtool.io import load_design
    from smqtool.registry import REQUIREMENTS
    from smqtool.wrenchset.assessment import assess_design

    s2q = assess_design(load_design("s2q-prototype"))
    assert REQUIREMENTS == ("full-actuation", "hover")
    assert s2q.failed_requirements(list(REQUIREMENTS)) == ["full-actuation"]  # rank 5, hovers


def test_json_has_the_margin_bracket(s3q_json):
    d = s3q_json
    assert 0 < d["hover_margin_lower_bound"] <= d["hover_margin"]
    assert d["hover_margin_ray_check"] == pytest.approx(d["hover_margin"], rel=1e-8)
    assert 0 <= d["hover_margin_stationarity"] <= 1e-7 * d["hover_margin"]


def test_check_design_does_not_import_cvxpy_before_it_needs_the_hover_socp():
    """--help and the design loader stay light (no cvxpy, matplotlib or trimesh at start-up)."""
    code = (
        "import sys\n"
        "from typer.testing import CliRunner\n"
        "from smqtool.cli import app\n"
        "r = CliRunner().invoke(app, ['check-design', '--help'])\n"
        "assert r.exit_code == 0\n"
        "print(sorted(m for m in ('cvxpy', 'matplotlib', 'trimesh') if m in sys.modules))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "[]"
