"""``--require "FIGURE<op>VALUE"``: thresholds on any number of a command's --json output (issue 12)."""

from __future__ import annotations

import json

import pytest
from typer.testing import CliRunner

from smqtool.cli import app
from smqtool.errors import ArgumentError
from smqtool.registry import flatten as flatten_figures
from smqtool.report.documents.requirements import check_requirements, parse_requirement

runner = CliRunner()

DOC = {
    "mass_kg": 2.31,
    "name": "x",
    "ok": True,
    "nothing": None,
    "max_torque_Nm": {"roll": 4.25, "yaw": 8.0},
    "peak": [0.5, 0.9],
}


def test_flatten_opens_mappings_and_lists_with_dots():
    flat = flatten_figures(DOC)
    assert flat["max_torque_Nm.yaw"] == 8.0 and flat["peak.1"] == 0.9 and flat["nothing"] is None
    assert "max_torque_Nm" not in flat and flat == flatten_figures(flat)  # a flat mapping stays as it is


@pytest.mark.parametrize(
    "expr, failed",
    [
        ("mass_kg>=2.31", []),
        ("mass_kg>2.31", ["mass_kg = 2.31 (required > 2.31)"]),
        ("mass_kg <= 2.5", []),
        ("mass_kg<2", ["mass_kg = 2.31 (required < 2)"]),
        ("mass_kg==2.31", []),
        ("max_torque_Nm.yaw>=8.5", ["max_torque_Nm.yaw = 8 (required >= 8.5)"]),
        ("peak.0<=0.5", []),
        ("peak.1<=0.5", ["peak.1 = 0.9 (required <= 0.5)"]),
        ("nothing>=0", ["nothing = n/a (required >= 0)"]),  # a figure without a value fails its threshold
        ("mass_kg>=-1e3", []),
    ],
)
def test_thresholds_against_an_independent_comparison(expr, failed):
    assert check_requirements(DOC, [expr]) == failed


@pytest.mark.parametrize(
    "expr, words",
    [
        ("mass_kg=>1", "is not FIGURE<op>VALUE"),
        ("mass_kg=1", "is not FIGURE<op>VALUE"),
        ("mass_kg>=", "is not FIGURE<op>VALUE"),
        (">=1", "is not FIGURE<op>VALUE"),
        ("mass_kg>=abc", "is not a number"),
        ("mass_kg>=nan", "finite"),
        ("mass_kg>=inf", "finite"),
        ("mass>=1", "unknown figure 'mass' (did you mean mass_kg?)"),
        ("zzz>=1", "unknown figure 'zzz'"),
        ("name>=1", "is not a number"),
        ("max_torque_Nm>=1", "unknown figure"),  # a group of figures, not one
    ],
)
def test_malformed_or_unknown_is_an_argument_error_naming_require(expr, words):
    with pytest.raises(ArgumentError) as e:
        check_requirements(DOC, [expr])
    assert e.value.name == "--require" and words in e.value.problem and "\n" not in str(e.value)


def test_yes_no_figures_compare_with_true_false_and_not_equal():
    assert check_requirements(DOC, ["ok==true"]) == ([] if DOC["ok"] else ["ok = 0 (required == 1)"])
    assert check_requirements(DOC, [f"ok!={str(DOC['ok']).lower()}"]) == [
        f"ok = {int(DOC['ok'])} (required != {int(DOC['ok'])})"
    ]
    assert check_requirements({"n": 3}, ["n!=3"]) == ["n = 3 (required != 3)"]
    assert check_requirements({"n": 3}, ["n!=2"]) == []


def test_parse_requirement_reads_every_operator():
    for op in (">=", "<=", ">", "<", "==", "!="):
        t = parse_requirement(f"a.b-c{op}1.5")
        assert (t.figure, t.op, t.value) == ("a.b-c", op, 1.5)


# ---- check-design ---------------------------------------------------------------------------------------------


def _payload() -> float:
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--json"])
    return json.loads(r.stdout)["max_payload_kg"]


def test_check_design_threshold_failed_exits_1_naming_figure_value_and_threshold():
    payload = _payload()
    assert 1.2 < payload < 1.5
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--require", "max_payload_kg>=1.5"])
    assert r.exit_code == 1, r.output
    assert r.stderr.strip() == f"requirement not met: max_payload_kg = {payload:.6g} (required >= 1.5)"
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--require", "max_payload_kg>=1.2", "--require", "hover"])
    assert r.exit_code == 0, r.output


def test_check_design_json_lists_named_and_threshold_requirements():
    args = ["check-design", "s3q-prototype", "--json", "--require", "hover", "--require", "max_torque_Nm.yaw<8"]
    r = runner.invoke(app, args)
    assert r.exit_code == 1
    doc = json.loads(r.stdout)
    assert doc["requirements"] == {"hover": True, "max_torque_Nm.yaw<8": False}
    assert doc["max_torque_Nm"]["yaw"] >= 8


@pytest.mark.parametrize("expr", ["max_payload>=1", "max_payload_kg=>1", "bogus", "name>=1"])
def test_check_design_bad_require_is_one_line_exit_2(expr):
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--require", expr])
    assert r.exit_code == 2
    lines = r.stderr.strip().splitlines()
    assert len(lines) == 1 and lines[0].startswith("error: check-design: option --require: "), r.stderr


def test_a_malformed_threshold_is_refused_before_the_design_is_read(monkeypatch):
    import smqtool.cli.check_design as cd

    monkeypatch.setattr(cd, "load_design", lambda *a: pytest.fail("the design was read"))
    r = runner.invoke(app, ["check-design", "s3q-prototype", "--require", "max_payload_kg>>1"])
    assert r.exit_code == 2 and "--require" in r.stderr


# ---- simulate and certify-trajectory ----------------------------------------------------------------------------


def test_simulate_require_on_its_metrics(tmp_path):
    base = ["simulate", "s3q-prototype", "s3q-hover", "--duration", "0.2", "--no-sets", "--out", str(tmp_path)]
    r = runner.invoke(app, [*base, "--json", "--require", "position_rms_m<=0.05"])
    assert r.exit_code == 0, r.output
    rms = json.loads(r.stdout)["position_rms_m"]
    assert rms <= 0.05
    r = runner.invoke(app, [*base, "--require", "position_rms_m<0"])  # an RMS is never negative
    assert r.exit_code == 1
    assert f"requirement not met: position_rms_m = {rms:.6g} (required < 0)" in r.stderr
    r = runner.invoke(app, [*base, "--require", "position_rms>=0"])
    assert r.exit_code == 2 and "unknown figure 'position_rms' (did you mean position_rms_m" in r.stderr


def test_certify_require_can_fail_a_certified_task():
    base = ["certify-trajectory", "s3q-prototype", "s3q-hover", "--samples", "11"]
    assert runner.invoke(app, [*base, "--require", "infeasible_samples<=0"]).exit_code == 0
    r = runner.invoke(app, [*base, "--require", "duration_s>100"])
    assert r.exit_code == 1 and "CERTIFIED" in r.stdout
    assert "requirement not met: duration_s = 30 (required > 100)" in r.stderr
    r = runner.invoke(app, [*base, "--require", "duration>1"])
    assert r.exit_code == 2 and "option --require: unknown figure" in r.stderr
