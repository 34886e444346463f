"""``smqtool run``: check, certify, simulate in one command (the README's main job)."""

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def test_run_main_job_writes_report_and_prints_path(tmp_path):
    out = tmp_path / "main"
    r = runner.invoke(app, ["run", "s2q-prototype", "s2q-circle", "--out", str(out)], env={"COLUMNS": "200"})
    assert r.exit_code == 0, r.output
    for step in ("1. check-design", "2. certify-trajectory", "CERTIFIED", "3. simulate", "completed"):
        assert step in r.stdout
    assert f"report: {out / 'report.html'}" in r.stdout
    assert (out / "report.html").is_file() and (out / "metrics.json").is_file()


def test_run_stops_with_exit_1_on_an_uncertified_task(tmp_path):
    out = tmp_path / "agg"
    r = runner.invoke(app, ["run", "s3q-prototype", "s3q-rectangle-aggressive", "--out", str(out)])
    assert r.exit_code == 1
    assert "NOT CERTIFIED" in r.stdout and "--time-scale" in r.stderr
    assert not out.exists()


def test_run_bad_option_exits_2():
    r = runner.invoke(app, ["run", "s3q-prototype", "s3q-hover", "--plant", "jet"])
    assert r.exit_code == 2 and "--plant" in r.stderr


GAINS = "k_x: 30\nk_r: 12\nk_v: 8\neta: [1.0, 1.1, 1.2]\n"


def test_run_json_duration_solver_gains_and_a_report_with_all_three_steps(tmp_path):
    import hashlib
    import json

    gains = tmp_path / "gains.yaml"
    gains.write_text(GAINS)
    out = tmp_path / "o"
    argv = ["run", "s3q-prototype", "s3q-hover", "--duration", "0.5", "--solver", "dual", "--gains", str(gains),
            "--out", str(out), "--json"]  # fmt: skip
    r = runner.invoke(app, argv)
    assert r.exit_code == 0, r.output
    doc = json.loads(r.stdout)  # stdout is the JSON document alone
    assert list(doc) == ["check_design", "certification", "simulation", "report"]
    assert doc["check_design"]["name"] == "s3q-prototype" and doc["check_design"]["hover"]["feasible"]
    assert doc["certification"]["certified"] and doc["certification"]["solver"] == "dual"
    sim = doc["simulation"]
    assert sim["simulated_s"] == pytest.approx(0.5, abs=1e-9)
    assert sim["settings"]["gains"]["k_x"] == 30.0 and sim["outcome"] == "completed"
    assert sim["provenance"]["files"]["gains"]["sha256"] == hashlib.sha256(GAINS.encode()).hexdigest()
    assert doc["report"] == str(out / "report.html")
    assert json.loads((out / "metrics.json").read_text())["simulated_s"] == sim["simulated_s"]
    html = (out / "report.html").read_text()
    for part in ("Before the simulation", "1. check-design: s3q-prototype", "2. certify-trajectory: s3q-hover",
                 "max payload at CoM", "CERTIFIED", "Provenance", 'class="status ok"'):  # fmt: skip
        assert part in html, part


def test_run_json_stops_at_an_uncertified_task_with_the_steps_so_far(tmp_path):
    import json

    r = runner.invoke(app, ["run", "s3q-prototype", "s3q-rectangle-aggressive", "--out", str(tmp_path / "x"), "--json"])
    assert r.exit_code == 1
    doc = json.loads(r.stdout)
    assert doc["check_design"]["hover"]["feasible"] and doc["certification"]["certified"] is False
    assert doc["simulation"] is None and doc["report"] is None


@pytest.mark.parametrize(
    "option, value",
    [("--duration", "0"), ("--duration", "nan"), ("--solver", "bogus"), ("--gains", "/nonexistent/gains.yaml")],
)
def test_run_bad_new_options_exit_2_and_name_the_option(tmp_path, option, value):
    r = runner.invoke(app, ["run", "s3q-prototype", "s3q-hover", option, value, "--out", str(tmp_path / "o")])
    assert r.exit_code == 2, r.output
    assert (option if option != "--gains" else "gains") in r.stderr
    assert not (tmp_path / "o").exists()


PUSH = (
    "name: hard-push\nevents:\n"
    "  - {start: 0.05, end: 0.4, force: [25, 0, 0], torque: [0, 0, 0], frame: world, point: com}\n"
)


def test_a_run_with_warnings_is_amber_not_green_and_exits_0(tmp_path):
    import json

    scenario = tmp_path / "push.yaml"
    scenario.write_text(PUSH)  # a 25 N push on the hover: the commanded wrench leaves the feasible set
    out = tmp_path / "o"
    r = runner.invoke(app, ["run", "s3q-prototype", "s3q-hover", "--scenario", str(scenario), "--duration", "0.6",
                            "--out", str(out)], env={"COLUMNS": "200"})  # fmt: skip
    assert r.exit_code == 0, r.output
    doc = json.loads((out / "metrics.json").read_text())
    n = doc["warnings"]["infeasible_steps"]
    assert n > 0 and doc["status"] == "completed" and doc["outcome"] == "completed with warnings"
    assert f"completed with warnings: {n} infeasible commands" in r.stdout
    html = (out / "report.html").read_text()
    assert '<p class="status warn">' in html and 'class="status ok"' not in html
    assert doc["provenance"]["files"]["scenario"]["path"] == str(scenario.resolve())
