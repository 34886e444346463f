"""certify-trajectory --uncertainty (issue 19, item 4): the robust verdict, its witness and the robust alpha."""

from __future__ import annotations

import json

from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def test_the_issue_example_is_not_certified_and_no_alpha_helps():
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", "s3q-payload-1kg",
                            "--json"])  # fmt: skip
    assert r.exit_code == 1, r.output
    rob = json.loads(r.stdout)["robust"]
    assert rob["certified"] is False and rob["exact"] is True and rob["verdict"] == "not certified"
    assert rob["witness"]["payload_kg"] == 1.0 and rob["witness"]["quadrotor"].startswith("q")


def test_a_disturbance_box_certifies_and_gives_the_robust_alpha(tmp_path):
    f = tmp_path / "box.yaml"
    f.write_text("name: box\ndisturbance: {force_N: [1, 1, 0.5], torque_Nm: [0.1, 0.1, 0.1]}\n")
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", str(f),
                            "--time-scale", "--out", str(tmp_path / "o"), "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)
    rob = doc["robust"]
    assert rob["certified"] is True and rob["vertices"] == 64
    assert rob["time_scale"]["alpha"] > doc["time_scale"]["alpha"]  # the box needs a slower flight
    assert rob["time_scale"]["retimed_certified"] is True
    human = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", str(f)])
    assert "robust (box, 64 vertices): certified" in human.stdout


def test_the_robust_line_shows_the_uncertainty_name_as_written(tmp_path):
    """The robust line used to be printed as rich markup: a name such as ``[bold]m`` lost its brackets."""
    f = tmp_path / "m.yaml"
    f.write_text('name: "[bold]m"\nmass_scale: [1.0, 1.02]\n')
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-hover", "--samples", "5", "--uncertainty",
                            str(f)])  # fmt: skip
    assert r.exit_code in (0, 1), r.output
    assert "robust ([bold]m, 2 vertices): " in r.stdout, r.stdout


def test_a_bad_uncertainty_file_is_one_line_exit_2(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("name: bad\nthrust_scale: [1.0, 0.5]\n")
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", str(f)])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "thrust_scale" in r.stderr


BOX = """name: box
payload: {mass_kg: [0, 0.3], com_m: {min: [-0.03, -0.03, 0.0], max: [0.03, 0.03, 0.05]}}
mass_scale: [0.95, 1.05]
thrust_scale: [0.9, 1.0]
joint_range_deg_delta: [-2, 0]
"""


def test_time_optimal_against_the_set_writes_a_robust_task_that_certifies(tmp_path, monkeypatch):
    from smqtool.report.robust import robust_time_optimal_line

    monkeypatch.chdir(tmp_path)  # no --out: the retimed tasks go to the working folder
    f = tmp_path / "box.yaml"
    f.write_text(BOX)
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", str(f),
                            "--time-optimal", "--grid", "12", "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)  # strict JSON: no NaN
    rto = doc["robust"]["time_optimal"]
    assert rto["retimed"] is True and rto["exact"] is True and rto["vertices"] == 18
    assert rto["duration_s"] > doc["time_optimal"]["duration_s"] == rto["nominal_duration_s"]
    assert rto["retimed_certified"] is True and rto["retimed_verdict"] == "certified"
    assert rto["robust_retimed_task"] == str(tmp_path / "s3q-rectangle-robust-time-optimal.yaml")
    assert (tmp_path / "s3q-rectangle-robust-time-optimal.csv").is_file()
    assert robust_time_optimal_line(rto).startswith("robust time optimal (box, 18 vertices, exact): ")


def test_time_optimal_of_the_issue_example_has_no_robust_retiming(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    argv = ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", "s3q-payload-1kg",
            "--time-optimal", "--grid", "10"]  # fmt: skip
    r = runner.invoke(app, [*argv, "--json"])
    assert r.exit_code == 1, r.output
    rto = json.loads(r.stdout)["robust"]["time_optimal"]
    assert rto["retimed"] is False and rto["duration_s"] is None and "cannot be held at rest" in rto["reason"]
    assert not (tmp_path / "s3q-rectangle-robust-time-optimal.yaml").exists()
    human = runner.invoke(app, argv)
    assert human.exit_code == 1 and "robust time optimal (s3q-payload-1kg): no robust retiming" in human.stdout


def test_time_optimal_of_a_rotating_task_with_a_payload_is_refused_in_one_line(tmp_path):
    f = tmp_path / "box.yaml"
    f.write_text(BOX)
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-figure-eight", "--uncertainty", str(f),
                            "--time-optimal", "--grid", "10", "--out", str(tmp_path / "o")])  # fmt: skip
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "rotates" in r.stderr
    assert not (tmp_path / "o").exists()
