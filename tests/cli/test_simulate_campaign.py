"""``smqtool simulate ... --runs N`` in real processes: outputs, --require, bad options, Ctrl-C and resume."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from typer.testing import CliRunner

from smqtool.cli import app

BASE = ["simulate", "s3q-prototype", "s3q-hover", "--scenario", "s3q-hover-lab", "--duration", "0.5"]
SERIAL = ["--workers", "0"]


def _smqtool(args: list[str], **kw: object) -> subprocess.CompletedProcess[str]:
    env = {**os.environ, "SMQTOOL_COMPILE_NOTICE": "0", "MPLBACKEND": "Agg"}
    return subprocess.run([sys.executable, "-m", "smqtool", *args], capture_output=True, text=True, env=env,
                          timeout=300, **kw)  # type: ignore[call-overload]  # fmt: skip


def test_campaign_json_outputs_and_require(tmp_path: Path) -> None:
    out = tmp_path / "c"
    r = _smqtool([*BASE, *SERIAL, "--runs", "3", "--out", str(out), "--json", "--success", "position_max_m<=1",
                  "--require", "success_rate>=1", "--require", "metrics.position_max_m.max<=1"])  # fmt: skip
    assert r.returncode == 0, r.stderr
    doc = json.loads(r.stdout)
    assert doc["runs"] == 3 and doc["success_rate"] == 1.0 and doc["criterion"] == "completed and position_max_m<=1"
    assert sorted(p.name for p in out.iterdir()) == ["report.html", "results.csv", "summary.json", "worst"]
    # a failed --require (exit 1) and the rerun that resumes every row: tests/campaign/test_cli_campaign.py


@pytest.mark.parametrize(
    ("extra", "needle"),
    [
        (["--runs", "0"], "option --runs: must be in [1, 1,000,000], got 0"),
        (["--runs", "2", "--success", "position_max_m=<1"], "option --success:"),
        (["--success", "position_max_m<=1"], "option --success: only with --runs"),
        (["--uncertainty", "s3q-payload-1kg"], "option --uncertainty: only with --runs"),
        (["--workers", "2"], "option --workers: only with --runs"),
        (["--runs", "2", "--uncertainty", "no-such-file"], "no-such-file"),
    ],
)
def test_bad_campaign_options_exit_2_with_one_line(tmp_path: Path, extra: list[str], needle: str) -> None:
    """In-process through the CLI's boundary (the subprocess tests above and below cover the entry point)."""
    out = tmp_path / "c"
    r = CliRunner().invoke(app, [*BASE, "--out", str(out), *extra])
    assert r.exit_code == 2, r.output
    (line,) = r.stderr.strip().splitlines()
    assert line.startswith("error: simulate: ") and needle in line, line
    assert r.stdout == "" and not out.exists()


def test_ctrl_c_keeps_the_finished_rows_and_a_rerun_resumes(tmp_path: Path) -> None:
    out = tmp_path / "c"
    args = [*BASE, *SERIAL, "--runs", "3000", "--out", str(out)]
    env = {**os.environ, "SMQTOOL_COMPILE_NOTICE": "0", "MPLBACKEND": "Agg"}
    p = subprocess.Popen([sys.executable, "-m", "smqtool", *args], stdout=subprocess.PIPE, stderr=subprocess.PIPE,
                         text=True, env=env)  # fmt: skip
    table = out / "results.csv"
    t0 = time.monotonic()
    while not (table.exists() and table.read_text().count("\n") > 30) and time.monotonic() - t0 < 120:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    _, err = p.communicate(timeout=120)
    assert p.returncode == 130, err
    (line,) = [ln for ln in err.splitlines() if ln.startswith("interrupted")]
    kept = int(line.split()[1])
    assert 30 <= kept < 3000 and line.endswith("rerun the same command to resume")
    assert table.read_text().count("\n") == kept + 1
    assert not (out / "summary.json").exists()
    r = _smqtool([*BASE, *SERIAL, "--runs", str(kept + 5), "--out", str(out)])
    assert r.returncode == 0, r.stderr
    assert f"{kept + 5} runs (5 simulated, {kept} resumed)" in r.stdout
