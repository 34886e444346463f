"""``certify-trajectory --time-optimal``: files, JSON, exit codes (CliRunner and a real subprocess)."""

from __future__ import annotations

import json
import subprocess
import sys
from pathlib import Path

from typer.testing import CliRunner

from smqtool.cli import app

runner = CliRunner()


def test_time_optimal_writes_a_task_that_certifies(tmp_path: Path) -> None:
    r = runner.invoke(
        app,
        [
            "certify-trajectory",
            "s3q-prototype",
            "s3q-hover-aggressive",
            "--time-optimal",
            "--grid",
            "40",
            "--samples",
            "101",
            "--json",
            "--out",
            str(tmp_path),
        ],
    )
    assert r.exit_code == 0, r.output
    doc = json.loads(r.output)
    to = doc["time_optimal"]
    assert to["retimed_certified"] is True and to["profile_infeasible_samples"] == 0
    assert to["duration_s"] < to["uniform_duration_s"]
    assert to["check_samples"] == 4 * to["grid_intervals"] + 1
    for key in ("retimed_task", "retimed_csv", "speed_profile"):
        assert Path(doc["outputs"][key]).is_file()
    # the written task is accepted by certify-trajectory itself
    r2 = runner.invoke(app, ["certify-trajectory", "s3q-prototype", doc["outputs"]["retimed_task"], "--samples", "161"])
    assert r2.exit_code == 0, r2.output


def test_bad_options_and_hover_exit_2(tmp_path: Path) -> None:
    r = runner.invoke(
        app, ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--time-optimal", "--grid", "1"]
    )
    assert r.exit_code == 2 and "--grid" in r.output
    r = runner.invoke(
        app, ["certify-trajectory", "s3q-prototype", "s3q-hover-aggressive", "--time-optimal", "--safety", "1.5"]
    )
    assert r.exit_code == 2 and "--safety" in r.output
    p = subprocess.run(
        [
            sys.executable,
            "-m",
            "smqtool",
            "certify-trajectory",
            "s3q-prototype",
            "s3q-hover",
            "--time-optimal",
            "--samples",
            "11",
            "--out",
            str(tmp_path),
        ],
        capture_output=True,
        text=True,
        check=False,
    )
    assert p.returncode == 2
    assert p.stderr.count("\n") == 1 and "hover has no path" in p.stderr and "Traceback" not in p.stderr
    assert not list(tmp_path.glob("*time-optimal*"))
