"""``smqtool simulate``: outputs, JSON metrics, divergence handling, bad options."""

import json
import re
import subprocess
import sys

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()

METRIC_KEYS = {
    "design", "task", "scenario", "plant", "status", "position_rms_m", "position_max_m", "attitude_rms_deg",
    "attitude_max_deg", "roll_rms_deg", "roll_max_deg", "peak_thrust_use", "peak_tilt_deg", "infeasible_steps",
    "saturated_steps", "joint_stop_steps", "wall_time_s", "real_time_factor", "settings",
}  # fmt: skip


def test_simulate_writes_report_metrics_and_timeseries(tmp_path):
    out = tmp_path / "run"
    r = runner.invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--scenario", "s3q-hover-lab", "--duration", "3",
                            "--out", str(out), "--json"])  # fmt: skip
    assert r.exit_code == 0, r.output
    m = json.loads(r.stdout)
    assert METRIC_KEYS <= set(m)
    assert m["status"] == "completed" and m["plant"] == "rigid"
    assert json.loads((out / "metrics.json").read_text()) == m
    html = (out / "report.html").read_text()
    markup = re.sub(r"<script[^>]*>.*?</script>", "", html, flags=re.S)  # the page, without inline code
    assert len(re.findall(r'<img[^>]*src="data:image/png;base64,', markup)) >= 4  # every figure embedded
    assert not re.search(r'<(script|link|img|iframe)[^>]*(src|href)="(https?:)?//', markup)  # nothing loaded
    header = (out / "timeseries.csv").read_text().splitlines()[0].split(",")
    assert header[0] == "t_s" and "q1_thrust_use" in header
    rows = (out / "timeseries.csv").read_text().splitlines()
    assert len(rows) == 1 + 3 * 500 + 1  # 500 Hz control log over 3 s, both ends


def test_s2q_quadrotors_plant_reports_roll_and_prints_report_path(tmp_path):
    out = tmp_path / "s2q"
    r = runner.invoke(app, ["simulate", "s2q-prototype", "s2q-circle", "--plant", "quadrotors", "--duration", "2",
                            "--out", str(out), "--no-sets"], env={"COLUMNS": "150"})  # fmt: skip
    assert r.exit_code == 0, r.output
    assert "roll about the bar" in r.stdout
    assert str(out / "report.html") in r.stdout.replace("\n", "")


def test_divergence_is_a_status_and_exit_1_not_a_traceback(tmp_path):
    sc = tmp_path / "bad-gains.yaml"
    # a 0.4 s measurement delay with stiff gains destabilises the loop
    sc.write_text("name: unstable\nduration: 8\ncontroller: {k_x: 200, k_r: 100, k_v: 60}\nsensor: {delay: 0.4}\n")
    out = tmp_path / "div"
    r = subprocess.run(
        [sys.executable, "-m", "smqtool", "simulate", "s3q-prototype", "s3q-hover", "--scenario", str(sc),
         "--out", str(out), "--no-sets", "--json"],
        capture_output=True, text=True, timeout=300,
    )  # fmt: skip
    assert r.returncode == 1, r.stderr
    assert "Traceback" not in r.stderr
    m = json.loads(r.stdout, parse_constant=lambda c: pytest.fail(f"non-standard JSON constant {c}"))
    assert m["status"] in ("diverged", "stopped")
    assert m["reason"].startswith(m["status"]) and 0 < m["stopped_at_s"] <= 8
    assert m["reason"] in (out / "report.html").read_text()
    assert json.loads((out / "metrics.json").read_text()) == m


@pytest.mark.parametrize(
    "args, words",
    [
        (["--plant", "spring"], "--plant"),
        (["--duration", "-1"], "--duration"),
        (["--duration", "1e308"], "option --duration: must be in (0, 1e+06] s"),  # was an OverflowError (issue 14)
        (["--duration", "nan"], "option --duration: must be in (0, 1e+06] s"),
        (["--solver", "bogus"], "'--solver': Value error, 'bogus' is not one of"),  # typer's Choice
        (["--scenario", "no-such-scenario"], "no such scenario"),
    ],
)
def test_bad_options_exit_2(args, words, tmp_path):
    r = runner.invoke(app, ["simulate", "s3q-prototype", "s3q-hover", "--out", str(tmp_path / "o"), *args])
    assert r.exit_code == 2
    assert words in r.stderr
    assert not (tmp_path / "o").exists()


def test_roll_task_for_s2q_is_rejected(tmp_path):
    task = tmp_path / "roll.yaml"
    task.write_text(
        "name: roll\nattitude: {yaw_deg: 0, pitch_deg: 0, roll_deg: 10}\n"
        "trajectory: {primitive: hover, position: [0, 0, -1.5], duration_s: 5}\n"
    )
    r = runner.invoke(app, ["simulate", "s2q-prototype", str(task), "--out", str(tmp_path / "o")])
    assert r.exit_code == 2
    assert str(task) in r.stderr and "roll" in r.stderr
    assert not (tmp_path / "o").exists()
