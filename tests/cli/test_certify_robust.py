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


def test_a_bad_uncertainty_file_is_one_line_exit_2(tmp_path):
    f = tmp_path / "bad.yaml"
    f.write_text("name: bad\nthrust_scale: [1.0, 0.5]\n")
    r = runner.invoke(app, ["certify-trajectory", "s3q-prototype", "s3q-rectangle", "--uncertainty", str(f)])
    assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "thrust_scale" in r.stderr
