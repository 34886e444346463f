"""``smqtool run``: check, certify, simulate in one command (the README's main job)."""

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
