"""check-design --uncertainty and --faults (issue 19): JSON keys, tables, thresholds, bad input."""

from __future__ import annotations

import json
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def _json(*args: str) -> dict:
    r = runner.invoke(app, ["check-design", *args, "--json"])
    assert r.exit_code == 0, r.output
    return json.loads(r.stdout)


def test_robust_object_has_the_nominal_keys_and_a_witness_per_figure():
    doc = _json("s6q-hexagon", "--uncertainty", "s3q-payload-1kg")
    rob = doc["robust"]
    for key in ("max_payload_kg", "max_lateral_force_N", "max_horizontal_force_N", "max_torque_Nm", "hover_margin"):
        assert key in rob
    assert rob["max_lateral_force_N"].keys() == doc["max_lateral_force_N"].keys() - {"min_heading_deg"}
    assert rob["hover_feasible"] is True and rob["vertices"] == 9
    assert rob["max_payload_kg"] < doc["max_payload_kg"]
    assert rob["witness"]["max_payload_kg"]["payload_kg"] == 1.0
    assert rob["uncertainty_file"].endswith("s3q-payload-1kg.yaml")


def test_faults_list_and_verdict_and_a_threshold_on_them():
    doc = _json("s3q-prototype", "--faults", "1")
    assert doc["fault_tolerant"] is False
    assert [c["rank"] for c in doc["faults"]] == [5, 5, 5]
    assert {"failed", "rank", "hover_feasible", "hover_margin", "max_payload_kg"} <= doc["faults"][0].keys()
    r = runner.invoke(app, ["check-design", "s6q-hexagon", "--faults", "1", "--require", "fault_tolerant==true"])
    assert r.exit_code == 0, r.output
    assert "fault tolerant" in r.stdout and "nothing: fully actuated" in r.stdout
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--faults", "1", "--require", "fault_tolerant==true"])
    assert r.exit_code == 1 and "requirement not met" in r.stderr


@pytest.mark.parametrize(
    ("text", "field"),
    [
        ("name: b\nmass_scale: [1.1, 0.9]\n", "mass_scale"),
        ("name: b\nthrust_scale: [0.5, .nan]\n", "thrust_scale"),
        ("name: b\npayload: {mass_kg: [0, 1], com_m: {min: [0, 0, 1], max: [0, 0, 0]}}\n", "payload.com_m.min[2]"),
        ("name: b\nfaults: {count: 2}\n", "faults.count"),  # the S2Q has 2 quadrotors
        ("name: b\nbogus: 1\n", "bogus"),
    ],
)
def test_a_bad_uncertainty_file_is_one_line_naming_the_file_and_the_field(tmp_path, text, field):
    f = tmp_path / "u.yaml"
    f.write_text(text)
    r = runner.invoke(app, ["check-design", "s2q-prototype", "--uncertainty", str(f), "--json"])
    assert r.exit_code == 2, r.output
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and "u.yaml" in lines[0] and field in lines[0], lines
    assert r.stdout == ""


def test_bad_fault_counts_exit_2_with_one_line():
    for args in (["s3q-prototype", "--faults", "3"], ["s2q-prototype", "--faults", "2"]):
        r = runner.invoke(app, ["check-design", *args])
        assert r.exit_code == 2 and len(r.stderr.strip().splitlines()) == 1 and "--faults" in r.stderr


@pytest.mark.parametrize(
    "args",
    [
        ["s2q-prototype", "--uncertainty", "s3q-payload-1kg", "--faults", "2"],  # the uncertainty line came first
        ["s2q-prototype", "--uncertainty", "s3q-payload-1kg", "--require", "no_such_figure>=1"],
    ],
)
def test_bad_input_with_an_uncertainty_file_is_one_line_on_stderr(args):
    """The human output used to say ``uncertainty file: ...`` on stderr before the options were checked,
    so bad input gave two lines."""
    r = runner.invoke(app, ["check-design", *args])
    assert r.exit_code == 2, r.output
    (line,) = r.stderr.strip().splitlines()
    assert line.startswith("error: check-design: option ") and r.stdout == ""


def test_the_uncertainty_file_is_named_on_stderr_in_the_human_output():
    r = runner.invoke(app, ["check-design", "s2q-prototype", "--uncertainty", "s3q-payload-1kg"])
    assert r.exit_code == 0, r.output
    assert r.stderr.startswith("uncertainty file: ") and r.stderr.strip().endswith("s3q-payload-1kg.yaml")


def test_as_a_real_process():
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "check-design", "s4q-square", "--faults", "1", "--json"],
        capture_output=True, text=True, timeout=120,
    )  # fmt: skip
    assert r.returncode == 0, r.stderr
    assert json.loads(r.stdout)["fault_tolerant"] is False
